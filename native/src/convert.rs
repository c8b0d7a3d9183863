//! Converting a material between representations (`abtf convert`): raw RGBA8 sRGB / RGBA8 linear /
//! RGBA16F layers among themselves, raw → PCA (fit + projection), PCA → raw (reconstruction), and
//! PCA → PCA (through reconstructed layers). Outputs are written by the one [`Writer`].
//! Converting needs the `write` feature; decoding a source's layers (also used by the runtime) does not.

#[cfg(feature = "write")]
use crate::error::{Error, Result};
use crate::grid::AngleGrid;
#[cfg(feature = "write")]
use crate::image::LinearImage;
#[cfg(feature = "write")]
use crate::layout::*;
#[cfg(feature = "write")]
use crate::metadata::Metadata;
use crate::pca::{CoefficientFormat, Representation};
#[cfg(feature = "write")]
use crate::pca_fit::{self as fit, FitOptions, Projection};
#[cfg(feature = "write")]
use crate::reader::MaterialFile;
#[cfg(feature = "write")]
use crate::source::NodeSource;
#[cfg(feature = "write")]
use crate::texel::TexelFormat;
#[cfg(feature = "write")]
use crate::writer::{WriteOptions, Writer};
#[cfg(feature = "write")]
use std::io::{Seek, SeekFrom, Write};
#[cfg(feature = "write")]
use std::path::Path;

#[cfg(feature = "write")]
/// How a conversion writes its output.
#[derive(Clone, Debug, Default)]
pub struct ConvertOptions {
    /// Compression of every blob (a blob that would not shrink is stored raw).
    pub compression: Option<Compression>,
    /// How hard a BC7 / BC6H encoder searches (conversions to a block format).
    pub block_quality: crate::block::BlockQuality,
    /// Write a full mip chain (default: as the source has).
    pub mips: Option<bool>,
    pub fit: FitOptions,
}

#[cfg(feature = "write")]
/// Converts `src` into `dst` in representation `to`.
pub fn convert(
    src: &MaterialFile,
    dst: &Path,
    to: Representation,
    opts: &ConvertOptions,
) -> Result<()> {
    let mips = opts.mips.unwrap_or(src.mip_count() > 1);
    let compression = opts.compression.unwrap_or(Compression::None);
    match (src.pca().is_some(), to) {
        (_, Representation::Raw(_) | Representation::Block(_)) => {
            let (texel_format, block) = match to {
                Representation::Block(b) => (b.decoded(), Some(b)),
                Representation::Raw(f) => (f, None),
                Representation::Pca { .. } => unreachable!(),
            };
            let w = WriteOptions {
                texel_format,
                block,
                block_quality: opts.block_quality,
                mips,
                compression,
                metadata: src.metadata().clone(),
                ..WriteOptions::default()
            };
            let mut out = Writer::create(dst, src.grid().clone(), src.width(), src.height(), w)?;
            let source = NodeSource::new(src)?;
            for node in 0..src.grid().measured_node_count() {
                out.push_layer(&source.node(node)?)?;
            }
            out.finish()
        }
        (
            false,
            Representation::Pca {
                basis,
                coefficients,
            },
        ) => {
            let f = fit::fit(src, basis, &opts.fit)?;
            project_to_file(src, &f, dst, basis, coefficients, opts, mips, compression)
        }
        (true, Representation::Pca { .. }) => {
            // Through reconstructed RGBA16F layers in a temporary file next to the output (removed
            // when `tmp` drops, whatever happens).
            let folder = match dst.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            let tmp = tempfile::Builder::new()
                .prefix(".abtf-raw-")
                .tempfile_in(folder)
                .map_err(|e| {
                    Error::io(
                        format!("cannot create a temporary file in {}", folder.display()),
                        e,
                    )
                })?
                .into_temp_path();
            let raw = ConvertOptions {
                compression: Some(Compression::None),
                mips: Some(false),
                fit: opts.fit.clone(),
                ..ConvertOptions::default()
            };
            let result = convert(
                src,
                &tmp,
                Representation::Raw(TexelFormat::Rgba16Float),
                &raw,
            )
            .and_then(|_| MaterialFile::open(&tmp))
            // The intermediate has one mip: the output's mips follow the source (or the options), not it.
            .and_then(|m| {
                let keep = ConvertOptions {
                    mips: Some(mips),
                    ..opts.clone()
                };
                convert(&m, dst, to, &keep)
            });
            drop(tmp);
            result
        }
    }
}

/// The PCA coefficients at one point: lives in [`crate::source`] (its one user), re-exported here where
/// it used to be, so `source` no longer depends on `convert` (issue 24: the convert ↔ source cycle).
pub use crate::source::sample_coefficients;

#[cfg(feature = "write")]
/// Raw → PCA in memory that does not grow with k: the coefficients are projected a band of rows at a
/// time ([`fit::project_bands`], at most [`FitOptions::band_bytes`] of accumulators) into a temporary
/// file of f32 slices next to `dst` (k / 2 × 16 bytes a texel on disk, removed when done, whatever
/// happens), then written one slice at a time ([`write_pca_slices`]: one slice image and its mips in
/// memory). The same bytes as [`fit::project`] + [`write_projection`], which hold every slice and every
/// texel's accumulators at once.
#[allow(clippy::too_many_arguments)]
fn project_to_file(
    src: &MaterialFile,
    f: &fit::Fit,
    dst: &Path,
    basis: u32,
    coefficients: crate::pca::CoefficientFormat,
    opts: &ConvertOptions,
    mips: bool,
    compression: Compression,
) -> Result<()> {
    use std::io::Read;
    let folder = match dst.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let spill_error = |e| {
        Error::io(
            format!("cannot use a temporary file in {}", folder.display()),
            e,
        )
    };
    let mut spill = tempfile::tempfile_in(folder).map_err(spill_error)?;
    let n = src.width() as u64 * src.height() as u64;
    let texel = 16u64; // four f32
    let mut bytes = Vec::new();
    let b = fit::project_bands(
        src,
        f,
        basis,
        coefficients,
        opts.fit.band_bytes,
        |first, band| {
            for (s, texels) in band.iter().enumerate() {
                bytes.clear();
                bytes.extend(texels.iter().flatten().flat_map(|c| c.to_le_bytes()));
                spill
                    .seek(SeekFrom::Start((s as u64 * n + first as u64) * texel))
                    .and_then(|_| spill.write_all(&bytes))
                    .map_err(spill_error)?;
            }
            Ok(())
        },
    )?;
    drop(bytes);
    let (width, height) = (src.width(), src.height());
    let slice = |s: usize| -> Result<LinearImage> {
        let mut texels = Vec::new();
        texels
            .try_reserve_exact(n as usize)
            .map_err(|_| Error::OutOfMemory(format!("{n} texels of coefficient slice {s}")))?;
        spill
            .seek(SeekFrom::Start(s as u64 * n * texel))
            .map_err(spill_error)?;
        let mut chunk = vec![0u8; 1 << 16];
        let mut left = n as usize;
        while left > 0 {
            let m = left.min(chunk.len() / texel as usize);
            let part = &mut chunk[..m * texel as usize];
            (&spill).read_exact(part).map_err(spill_error)?;
            texels.extend(part.chunks_exact(texel as usize).map(|t| {
                let c = |i: usize| f32::from_le_bytes([t[i], t[i + 1], t[i + 2], t[i + 3]]);
                fit::stored_texel(&b, s, [c(0), c(4), c(8), c(12)])
            }));
            left -= m;
        }
        Ok(LinearImage {
            width,
            height,
            texels,
        })
    };
    write_pca_slices(
        dst,
        src.grid(),
        src.metadata(),
        &b,
        (width, height),
        slice,
        mips,
        compression,
    )
}

#[cfg(feature = "write")]
/// Writes a PCA file (format 1.1) through the one [`Writer`]: the basis (PCAB), then the projection's
/// coefficient slices (with a mip chain when `mips`).
pub fn write_projection(
    path: &Path,
    grid: &AngleGrid,
    metadata: &Metadata,
    p: &Projection,
    mips: bool,
    compression: Compression,
) -> Result<()> {
    metadata.validate()?;
    let first = p
        .slices
        .first()
        .ok_or_else(|| Error::invalid("no coefficient slices"))?;
    write_pca_slices(
        path,
        grid,
        metadata,
        &p.basis,
        (first.width, first.height),
        |s| Ok(p.stored_slice(s)),
        mips,
        compression,
    )
}

#[cfg(feature = "write")]
/// [`write_projection`] from slices made one at a time: `stored_slice(s)` gives slice `s` as stored (before
/// the decode table, [`Projection::stored_slice`]), `width × height`; memory is one slice and its mips.
#[allow(clippy::too_many_arguments)]
pub fn write_pca_slices(
    path: &Path,
    grid: &AngleGrid,
    metadata: &Metadata,
    basis: &crate::pca::PcaBasis,
    (width, height): (u32, u32),
    mut stored_slice: impl FnMut(usize) -> Result<LinearImage>,
    mips: bool,
    compression: Compression,
) -> Result<()> {
    let opts = WriteOptions {
        mips,
        compression,
        metadata: metadata.clone(),
        ..WriteOptions::default()
    };
    let mut out = Writer::create_pca(path, grid.clone(), width, height, basis.clone(), opts)?;
    for s in 0..basis.slice_count() as usize {
        let img = stored_slice(s)?;
        if (img.width, img.height) != (width, height) {
            return Err(Error::invalid(format!(
                "coefficient slice {s} is {}×{}, the file is {width}×{height}",
                img.width, img.height
            )));
        }
        out.push_layer(&img)?;
    }
    out.finish()
}

/// The GPU memory a material takes in representation `r` at `width × height` on `grid` (mip 0 only):
/// texture arrays plus, for PCA, the basis texture.
pub fn gpu_bytes(r: Representation, grid: &AngleGrid, width: u32, height: u32) -> u64 {
    let texels = width as u64 * height as u64;
    match r {
        Representation::Raw(f) => grid.node_count() as u64 * texels * f.bytes_per_texel() as u64,
        Representation::Block(b) => grid.node_count() as u64 * b.stored_len(width, height),
        Representation::Pca {
            basis,
            coefficients,
        } => {
            let slices = basis as u64 / 2;
            let bpt = coefficients.storage().bytes_per_texel() as u64;
            let basis_texels = (basis as u64 / 4)
                * crate::pca::basis_rows(grid) as u64
                * (grid.phi_count() as u64 + 1);
            slices * texels * bpt + 8 * basis_texels
        }
    }
}

impl CoefficientFormat {
    /// Both coefficient formats.
    pub const ALL: [CoefficientFormat; 2] = [CoefficientFormat::Half, CoefficientFormat::Unorm8];
}
