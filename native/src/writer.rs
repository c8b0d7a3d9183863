//! Writing a file — the one writer of every representation: raw layers (RGBA8 sRGB / RGBA8 / RGBA16F),
//! BC7 / BC6H blocks, PCA coefficient slices (with their basis) and Wang atlases (by their metadata).
//! Slices stream to a temporary file next to the target ([`AtomicFile`]), then the tables, then an
//! atomic rename. A crash or an error never leaves a partial file under the final name, and a file the
//! reader's [`Limits`] would refuse is refused before anything is written.

use crate::atomic_file::AtomicFile;
use crate::block::{BlockFormat, BlockQuality};
use crate::compression::compress;
use crate::error::{Error, Result};
use crate::grid::AngleGrid;
use crate::image::{full_mip_count, mip_size, LinearImage};
use crate::layout::*;
use crate::limits::{Limits, Shape};
use crate::metadata::Metadata;
use crate::pca::PcaBasis;
use crate::texel::TexelFormat;
use crate::tiling::written_minor;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

/// How a file is written.
#[derive(Clone, Debug)]
pub struct WriteOptions {
    pub texel_format: TexelFormat,
    /// Store BC7 / BC6H blocks instead of texels (format 1.2); `texel_format` is then ignored (a
    /// block format decodes to its own, [`BlockFormat::decoded`]).
    pub block: Option<BlockFormat>,
    /// How hard the block encoder searches.
    pub block_quality: BlockQuality,
    /// Write a full mip chain per layer (box-filtered in linear space), or only mip 0.
    pub mips: bool,
    /// Compression of every blob; a blob that would not shrink is stored raw.
    pub compression: Compression,
    pub metadata: Metadata,
    /// The reader limits the file must pass: a file they would refuse is not written.
    pub limits: Limits,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            texel_format: TexelFormat::Rgba8Srgb,
            block: None,
            block_quality: BlockQuality::Default,
            mips: false,
            compression: Compression::None,
            metadata: Metadata::default(),
            limits: Limits::default(),
        }
    }
}

/// What the file's slices are.
enum Slices {
    /// One layer per grid node (raw texels or blocks); the pole layer is computed from ring 0.
    Nodes {
        /// Running sum of ring 0's images (linear), for the pole layer.
        pole_sum: Vec<[f64; 4]>,
    },
    /// PCA coefficient slices (format 1.1) reconstructed with `basis` (the PCAB chunk).
    Pca { basis: PcaBasis, pcab: Vec<u8> },
}

/// Streams a material to disk. Raw or block files ([`Writer::create`]): push the grid layers in
/// layer order (θ-major: all φ of ring 0 first), then call [`Writer::finish`]; the pole layer is
/// computed from ring 0. PCA files ([`Writer::create_pca`]): push the coefficient slices in order.
/// Dropping a writer before `finish` deletes the temporary file.
pub struct Writer {
    out: AtomicFile,
    grid: AngleGrid,
    width: u32,
    height: u32,
    mip_count: u32,
    opts: WriteOptions,
    meta_json: Vec<u8>,
    entries: Vec<LayerEntry>,
    next_offset: u64,
    pushed: u32,
    slices: Slices,
    /// The minor version declared (1.3 for a Wang atlas, 1.2 for blocks, 1.1 for a PCA, 1.0
    /// otherwise).
    version_minor: u16,
}

impl Writer {
    /// Starts a file of `width × height` layers on `grid`. Refuses (before creating anything) a file
    /// that `opts.limits` would refuse to read.
    pub fn create(
        path: impl AsRef<Path>,
        grid: AngleGrid,
        width: u32,
        height: u32,
        opts: WriteOptions,
    ) -> Result<Writer> {
        let pole_sum = vec![[0.0; 4]; width as usize * height as usize];
        Writer::start(
            path.as_ref(),
            grid,
            width,
            height,
            opts,
            Slices::Nodes { pole_sum },
        )
    }

    /// Starts a PCA file (format 1.1) of `width × height` coefficient slices on `grid`, reconstructed
    /// with `basis`. `opts.texel_format` and `opts.block` are ignored: the slices are stored in the
    /// basis's coefficient format. Push the `basis.slice_count()` slices with
    /// [`Writer::push_layer`], each in the stored domain
    /// ([`Projection::stored_slice`](crate::pca_fit::Projection::stored_slice): what the texel format
    /// encodes, not the decoded coefficients).
    pub fn create_pca(
        path: impl AsRef<Path>,
        grid: AngleGrid,
        width: u32,
        height: u32,
        basis: PcaBasis,
        mut opts: WriteOptions,
    ) -> Result<Writer> {
        opts.block = None;
        opts.texel_format = basis.format().storage();
        let pcab = basis.to_bytes();
        Writer::start(
            path.as_ref(),
            grid,
            width,
            height,
            opts,
            Slices::Pca { basis, pcab },
        )
    }

    fn start(
        path: &Path,
        grid: AngleGrid,
        width: u32,
        height: u32,
        mut opts: WriteOptions,
        slices: Slices,
    ) -> Result<Writer> {
        if width == 0 || height == 0 {
            return Err(Error::invalid(format!("image size {width}×{height}")));
        }
        if let Some(b) = opts.block {
            opts.texel_format = b.decoded();
        }
        opts.metadata.validate()?;
        let minor = match (&slices, opts.block) {
            (Slices::Pca { .. }, _) => VERSION_MINOR_PCA,
            (Slices::Nodes { .. }, Some(_)) => VERSION_MINOR_BLOCK,
            (Slices::Nodes { .. }, None) => VERSION_MINOR,
        };
        let version_minor = written_minor(&opts.metadata, [width, height], minor)?;
        let mip_count = if opts.mips {
            full_mip_count(width, height)
        } else {
            1
        };
        let meta_json = opts.metadata.to_json();
        let layer_count = match &slices {
            Slices::Nodes { .. } => grid.node_count(),
            Slices::Pca { basis, .. } => basis.slice_count(),
        };
        let chunk_count = Writer::chunk_count_of(&slices);
        opts.limits.check(&Shape {
            width,
            height,
            theta_count: grid.theta_count(),
            phi_count: grid.phi_count(),
            slice_count: layer_count,
            mip_count,
            bytes_per_texel: opts.texel_format.bytes_per_texel() as u32,
            metadata_bytes: meta_json.len() as u64,
            chunk_count,
        })?;
        let out = AtomicFile::create(path)?;
        let mut w = Writer {
            out,
            width,
            height,
            mip_count,
            meta_json,
            entries: Vec::with_capacity((layer_count * mip_count) as usize),
            next_offset: 0,
            pushed: 0,
            slices,
            grid,
            opts,
            version_minor,
        };
        // Reserve room for the header and tables; they are written last, once offsets are known.
        let tables_end = w.tables_len();
        w.next_offset = align_up(tables_end);
        let len = w.next_offset;
        let res = w.file().set_len(len);
        res.map_err(|e| w.io(e))?;
        Ok(w)
    }

    /// ANGL, META, LAYR, and for a PCA its PCAB.
    fn chunk_count_of(slices: &Slices) -> u32 {
        match slices {
            Slices::Nodes { .. } => 3,
            Slices::Pca { .. } => 4,
        }
    }

    fn chunk_count(&self) -> u32 {
        Writer::chunk_count_of(&self.slices)
    }

    /// The slices the file stores: every grid node (the pole included), or the PCA's slices.
    fn slice_count(&self) -> u32 {
        match &self.slices {
            Slices::Nodes { .. } => self.grid.node_count(),
            Slices::Pca { basis, .. } => basis.slice_count(),
        }
    }

    /// The slices a caller pushes: the measured nodes (the writer adds the pole), or every PCA slice.
    fn pushable(&self) -> u32 {
        match &self.slices {
            Slices::Nodes { .. } => self.grid.measured_node_count(),
            Slices::Pca { basis, .. } => basis.slice_count(),
        }
    }

    fn tables_len(&self) -> u64 {
        let angles = 4 * (self.grid.theta_count() + self.grid.phi_count()) as u64;
        let layers = (self.slice_count() * self.mip_count) as u64 * LAYER_ENTRY_LEN as u64;
        let pcab = match &self.slices {
            Slices::Pca { pcab, .. } => pcab.len() as u64,
            Slices::Nodes { .. } => 0,
        };
        HEADER_LEN as u64
            + self.chunk_count() as u64 * CHUNK_ENTRY_LEN as u64
            + angles
            + self.meta_json.len() as u64
            + pcab
            + layers
    }

    fn file(&mut self) -> &mut File {
        self.out.file()
    }

    fn io(&self, e: std::io::Error) -> Error {
        self.out.io_error(e)
    }

    /// Layers pushed so far.
    pub fn pushed(&self) -> u32 {
        self.pushed
    }

    /// Appends the next slice (RGBA, bottom row first): a grid layer in linear radiance, or a PCA
    /// coefficient slice in the stored domain ([`Writer::create_pca`]). NaN or infinite values are
    /// refused; a layer's negative values (noise after dark subtraction) are clamped to 0.
    pub fn push_layer(&mut self, image: &LinearImage) -> Result<()> {
        self.push(image, None)
    }

    /// [`Writer::push_layer`] for a slice whose mip 0 is already encoded in this file's format
    /// (`mip0`: tightly packed texels or BC blocks, rows bottom first, as
    /// [`MaterialFile::read_stored`](crate::MaterialFile::read_stored) gives them): those bytes are
    /// stored as they are — copied, not re-encoded — and `image`, the same slice decoded, gives the
    /// mips (and, for a grid layer, its share of the pole).
    pub fn push_layer_encoded(&mut self, image: &LinearImage, mip0: Vec<u8>) -> Result<()> {
        let want = match self.opts.block {
            Some(b) => b.stored_len(self.width, self.height),
            None => {
                self.width as u64
                    * self.height as u64
                    * self.opts.texel_format.bytes_per_texel() as u64
            }
        };
        if mip0.len() as u64 != want {
            return Err(Error::invalid(format!(
                "slice {}'s encoded mip 0 is {} bytes; a {}×{} slice of this file is {want}",
                self.pushed,
                mip0.len(),
                self.width,
                self.height
            )));
        }
        self.push(image, Some(mip0))
    }

    fn push(&mut self, image: &LinearImage, mip0: Option<Vec<u8>>) -> Result<()> {
        let layer = self.pushed;
        if layer >= self.pushable() {
            return Err(Error::invalid(format!(
                "all {} slices are already written",
                self.pushable()
            )));
        }
        if (image.width, image.height) != (self.width, self.height)
            || image.texels.len() != self.width as usize * self.height as usize
        {
            return Err(Error::invalid(format!(
                "layer {layer} is {}×{}, the file is {}×{}",
                image.width, image.height, self.width, self.height
            )));
        }
        if let Some(i) = image
            .texels
            .iter()
            .position(|t| t.iter().any(|c| !c.is_finite()))
        {
            return Err(Error::invalid(format!(
                "layer {layer} has a NaN or infinite value at texel ({}, {})",
                i % self.width as usize,
                i / self.width as usize
            )));
        }
        let phi_count = self.grid.phi_count();
        let image = match &mut self.slices {
            Slices::Pca { .. } => image.clone(),
            Slices::Nodes { pole_sum } => {
                let clamped = LinearImage {
                    width: image.width,
                    height: image.height,
                    texels: image.texels.iter().map(|t| t.map(|c| c.max(0.0))).collect(),
                };
                if layer < phi_count {
                    for (acc, t) in pole_sum.iter_mut().zip(&clamped.texels) {
                        for c in 0..4 {
                            acc[c] += t[c] as f64;
                        }
                    }
                }
                clamped
            }
        };
        self.write_layer(image, mip0)?;
        self.pushed += 1;
        Ok(())
    }

    /// Writes one slice's mips: mip 0 from `mip0` when given (already encoded), every other level
    /// encoded from `image` box-filtered down.
    fn write_layer(&mut self, mut image: LinearImage, mut mip0: Option<Vec<u8>>) -> Result<()> {
        for mip in 0..self.mip_count {
            if mip > 0 {
                image = image.downsample();
            }
            debug_assert_eq!(
                (image.width, image.height),
                mip_size(self.width, self.height, mip)
            );
            let raw = match (mip0.take(), self.opts.block) {
                (Some(bytes), _) => bytes,
                (None, Some(b)) => {
                    crate::block::encode::encode_image(&image, b, self.opts.block_quality)
                }
                (None, None) => encode(&image, self.opts.texel_format),
            };
            let (stored, compression) = match compress(self.opts.compression, &raw) {
                Some(c) => (c, self.opts.compression),
                None => (raw.clone(), Compression::None),
            };
            let offset = self.next_offset;
            let entry = LayerEntry {
                offset,
                stored_len: stored.len() as u64,
                decoded_len: raw.len() as u64,
                compression: compression as u32,
                crc32: crc32fast::hash(&stored),
            };
            let padded = align_up(offset + stored.len() as u64);
            let pad = (padded - offset - stored.len() as u64) as usize;
            let f = self.file();
            let res = f
                .seek(SeekFrom::Start(offset))
                .and_then(|_| f.write_all(&stored))
                .and_then(|_| f.write_all(&vec![0u8; pad]));
            res.map_err(|e| self.io(e))?;
            self.next_offset = padded;
            self.entries.push(entry);
        }
        Ok(())
    }

    /// Writes the pole layer (a grid's) and the tables, syncs, and renames the file into place.
    pub fn finish(mut self) -> Result<()> {
        let expected = self.pushable();
        if self.pushed != expected {
            let what = match self.slices {
                Slices::Nodes { .. } => "grid layers",
                Slices::Pca { .. } => "coefficient slices",
            };
            return Err(Error::invalid(format!(
                "{} of {expected} {what} were written",
                self.pushed
            )));
        }
        if let Slices::Nodes { pole_sum } = &self.slices {
            let n = self.grid.phi_count() as f64;
            let pole = LinearImage {
                width: self.width,
                height: self.height,
                texels: pole_sum.iter().map(|a| a.map(|c| (c / n) as f32)).collect(),
            };
            self.write_layer(pole, None)?;
        }

        let mut angles = Vec::new();
        for a in self.grid.theta_deg().iter().chain(self.grid.phi_deg()) {
            angles.extend_from_slice(&a.to_le_bytes());
        }
        let layers: Vec<u8> = self.entries.iter().flat_map(|e| e.to_bytes()).collect();
        let chunks_start = (HEADER_LEN + self.chunk_count() as usize * CHUNK_ENTRY_LEN) as u64;
        let mut chunks: Vec<([u8; 4], u32, &[u8])> = vec![
            (TAG_ANGLES, CHUNK_REQUIRED, &angles),
            (TAG_META, 0, &self.meta_json),
        ];
        if let Slices::Pca { pcab, .. } = &self.slices {
            chunks.push((crate::pca::TAG_PCA, CHUNK_REQUIRED, pcab));
        }
        chunks.push((TAG_LAYERS, CHUNK_REQUIRED, &layers));
        let (table, body) = ChunkEntry::table_and_body(chunks_start, &chunks);
        let mut header = Header {
            version_major: VERSION_MAJOR,
            version_minor: self.version_minor,
            header_len: HEADER_LEN as u32,
            width: self.width,
            height: self.height,
            theta_count: self.grid.theta_count(),
            phi_count: self.grid.phi_count(),
            layer_count: self.slice_count(),
            mip_count: self.mip_count,
            texel_format: match (&self.slices, self.opts.block) {
                (Slices::Pca { basis, .. }, _) => basis.format().code(),
                (Slices::Nodes { .. }, Some(b)) => b.code(),
                (Slices::Nodes { .. }, None) => self.opts.texel_format.code(),
            },
            chunk_count: self.chunk_count(),
            chunk_table_offset: HEADER_LEN as u64,
            flags: 0,
            header_crc32: 0,
        };
        header.header_crc32 = header_crc(&header.to_bytes(), &table);
        let hb = header.to_bytes();
        let f = self.file();
        let res = f
            .seek(SeekFrom::Start(0))
            .and_then(|_| f.write_all(&hb))
            .and_then(|_| f.write_all(&table))
            .and_then(|_| f.write_all(&body))
            .and_then(|_| f.flush());
        res.map_err(|e| self.io(e))?;
        self.out.commit()
    }
}

fn align_up(x: u64) -> u64 {
    x.div_ceil(BLOB_ALIGN) * BLOB_ALIGN
}

/// Encodes an image into tightly packed texels of `format`, rows bottom first.
pub fn encode(image: &LinearImage, format: TexelFormat) -> Vec<u8> {
    let bpt = format.bytes_per_texel();
    let mut out = vec![0u8; image.texels.len() * bpt];
    for (t, o) in image.texels.iter().zip(out.chunks_exact_mut(bpt)) {
        format.encode(*t, o);
    }
    out
}

/// Writes a whole material held in memory (tests, small files): `layers` in layer order.
pub fn write_material(
    path: impl AsRef<Path>,
    grid: AngleGrid,
    layers: &[LinearImage],
    opts: WriteOptions,
) -> Result<()> {
    let first = layers
        .first()
        .ok_or_else(|| Error::invalid("no layers to write"))?;
    let mut w = Writer::create(path, grid, first.width, first.height, opts)?;
    for l in layers {
        w.push_layer(l)?;
    }
    w.finish()
}
