//! Converting a material between representations (`abtf convert`): raw RGBA8 sRGB / RGBA8 linear /
//! RGBA16F layers among themselves, raw → PCA (fit + projection), PCA → raw (reconstruction), and
//! PCA → PCA (through reconstructed layers). Outputs are written by the one [`Writer`].
//! Converting needs the `write` feature; decoding a source's layers (also used by the runtime) does not.

#[cfg(feature = "write")]
use crate::error::{Error, Result};
use crate::grid::AngleGrid;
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
            let p = fit::project(src, &f, basis, coefficients)?;
            write_projection(dst, src.grid(), src.metadata(), &p, mips, compression)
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
    let first = p
        .slices
        .first()
        .ok_or_else(|| Error::invalid("no coefficient slices"))?;
    let opts = WriteOptions {
        mips,
        compression,
        metadata: metadata.clone(),
        ..WriteOptions::default()
    };
    let mut out = Writer::create_pca(
        path,
        grid.clone(),
        first.width,
        first.height,
        p.basis.clone(),
        opts,
    )?;
    for s in 0..p.slices.len() {
        out.push_layer(&p.stored_slice(s))?;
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
