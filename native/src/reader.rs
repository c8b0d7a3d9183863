//! Opening a file: every size, offset and checksum of the header and tables is checked once, here,
//! with checked arithmetic and against [`Limits`], before anything sized by the file is allocated.
//! Afterwards layers are read by offset, one at a time, straight into the caller's buffer.

use crate::block::BlockFormat;
use crate::error::{Error, Result};
use crate::grid::AngleGrid;
use crate::image::{full_mip_count, mip_size};
use crate::layout::*;
use crate::limits::Limits;
use crate::metadata::Metadata;
use crate::pca::{CoefficientFormat, PcaBasis, Representation, TAG_PCA};
use crate::texel::TexelFormat;
use crate::tiling::Tiling;
use std::fs::File;
use std::path::Path;

/// Where the bytes come from: a file read with positional reads (safe to share between threads, and
/// unlike a memory map it cannot crash the host process if someone truncates the file), or memory.
#[derive(Debug)]
enum Source {
    File(File),
    Memory(Vec<u8>),
}

impl Source {
    fn read_exact_at(&self, offset: u64, buf: &mut [u8]) -> std::io::Result<()> {
        match self {
            Source::File(f) => read_exact_at(f, offset, buf),
            Source::Memory(m) => {
                let start =
                    usize::try_from(offset).map_err(|_| std::io::ErrorKind::UnexpectedEof)?;
                let end = start
                    .checked_add(buf.len())
                    .filter(|&e| e <= m.len())
                    .ok_or(std::io::ErrorKind::UnexpectedEof)?;
                buf.copy_from_slice(&m[start..end]);
                Ok(())
            }
        }
    }
}

#[cfg(unix)]
fn read_exact_at(f: &File, offset: u64, buf: &mut [u8]) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(f, buf, offset)
}

#[cfg(windows)]
fn read_exact_at(f: &File, mut offset: u64, mut buf: &mut [u8]) -> std::io::Result<()> {
    use std::os::windows::fs::FileExt;
    while !buf.is_empty() {
        match f.seek_read(buf, offset) {
            Ok(0) => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            Ok(n) => {
                buf = &mut buf[n..];
                offset += n as u64;
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// An open ABTF file. Reading methods take `&self` and may be called from several threads at once.
#[derive(Debug)]
pub struct MaterialFile {
    source: Source,
    name: String,
    file_len: u64,
    header: Header,
    /// The texel format a layer reads as ([`MaterialFile::read_layer`]): for block formats the one
    /// the blocks decode to.
    texel: TexelFormat,
    /// The block format of a file of BC7 / BC6H layers (format 1.2); `None` for texel layers.
    block: Option<BlockFormat>,
    grid: AngleGrid,
    metadata: Metadata,
    layers: Vec<LayerEntry>,
    /// The basis of a PCA file (format 1.1); `None` for raw layers.
    pca: Option<PcaBasis>,
    /// How the material covers a larger surface (META `tiling`, checked against the size).
    tiling: Tiling,
}

impl MaterialFile {
    /// Opens and validates a file with the default [`Limits`].
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        Self::open_with_limits(path, Limits::default())
    }

    /// Opens and validates a file.
    pub fn open_with_limits(path: impl AsRef<Path>, limits: Limits) -> Result<Self> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| Error::io(format!("cannot open {name}"), e))?;
        let file_len = file
            .metadata()
            .map_err(|e| Error::io(format!("cannot stat {name}"), e))?
            .len();
        Self::parse(Source::File(file), name, file_len, limits)
    }

    /// Validates a file held in memory (tests, fuzzing, embedded assets).
    pub fn from_bytes(bytes: Vec<u8>, limits: Limits) -> Result<Self> {
        let len = bytes.len() as u64;
        Self::parse(Source::Memory(bytes), "<memory>".into(), len, limits)
    }

    fn parse(source: Source, name: String, file_len: u64, limits: Limits) -> Result<Self> {
        let read = |offset: u64, len: u64, what: &str| -> Result<Vec<u8>> {
            let end = offset
                .checked_add(len)
                .ok_or_else(|| Error::format(format!("{what} offset overflows")))?;
            if end > file_len {
                return Err(Error::format(format!(
                    "{what} (bytes {offset}..{end}) runs past the end of the {file_len}-byte file"
                )));
            }
            let mut buf = vec![0u8; len as usize];
            source
                .read_exact_at(offset, &mut buf)
                .map_err(|e| Error::io(format!("reading {what} of {name}"), e))?;
            Ok(buf)
        };

        if file_len < HEADER_LEN as u64 {
            return Err(Error::format(format!(
                "the file is {file_len} bytes, shorter than the {HEADER_LEN}-byte header"
            )));
        }
        let hb: [u8; HEADER_LEN] = read(0, HEADER_LEN as u64, "the header")?
            .try_into()
            .unwrap();
        if hb[..8] != MAGIC {
            return Err(Error::format(
                "not an ABTF file (the signature does not match)",
            ));
        }
        let h = Header::parse(&hb);
        if h.version_major != VERSION_MAJOR {
            return Err(Error::Unsupported(format!(
                "format version {}.{}; this reader reads {VERSION_MAJOR}.x",
                h.version_major, h.version_minor
            )));
        }
        if h.header_len as usize != HEADER_LEN {
            return Err(Error::format(format!(
                "header length {} (v1 headers are {HEADER_LEN} bytes)",
                h.header_len
            )));
        }
        if h.flags != 0 {
            return Err(Error::Unsupported(format!(
                "header flags 0x{:08x} (v1 defines none)",
                h.flags
            )));
        }
        if h.chunk_count == 0 {
            return Err(Error::format("the file has no chunks"));
        }
        if h.chunk_count > limits.max_chunks {
            return Err(Error::Limit(format!(
                "{} chunks (allowed {})",
                h.chunk_count, limits.max_chunks
            )));
        }
        if h.chunk_table_offset != HEADER_LEN as u64 {
            return Err(Error::format(format!(
                "the chunk table starts at {} (v1: right after the header, at {HEADER_LEN})",
                h.chunk_table_offset
            )));
        }
        let table = read(
            h.chunk_table_offset,
            h.chunk_count as u64 * CHUNK_ENTRY_LEN as u64,
            "the chunk table",
        )?;
        if header_crc(&hb, &table) != h.header_crc32 {
            return Err(Error::Checksum("the header and chunk table".into()));
        }

        // The header is intact; now check what it claims.
        // Texel formats 16 and 17 (format 1.1) are PCA coefficient slices stored as RGBA16F / RGBA8.
        // Texel formats 4–6 (format 1.2) are BC7 / BC6H blocks.
        let pca_format = CoefficientFormat::from_code(h.texel_format);
        let block = BlockFormat::from_code(h.texel_format);
        let texel = match (pca_format, block) {
            (Some(c), _) => c.storage(),
            (None, Some(b)) => b.decoded(),
            (None, None) => TexelFormat::from_code(h.texel_format).ok_or_else(|| {
                Error::Unsupported(format!("texel format code {}", h.texel_format))
            })?,
        };
        for (what, v) in [("width", h.width), ("height", h.height)] {
            if v == 0 || v > limits.max_dimension {
                return Err(Error::Limit(format!(
                    "{what} {v} (allowed 1..={})",
                    limits.max_dimension
                )));
            }
        }
        if h.theta_count == 0 || h.phi_count == 0 {
            return Err(Error::format("the grid has no θ or no φ"));
        }
        limits.check_grid(h.theta_count, h.phi_count)?;
        let expected_layers = match pca_format {
            // Checked against the PCAB chunk below.
            Some(_) => h.layer_count.max(1) as u64,
            None => (h.theta_count as u64 * h.phi_count as u64) + 1,
        };
        if h.layer_count as u64 != expected_layers {
            return Err(Error::format(format!(
                "layer count {} ≠ θ count {} × φ count {} + 1 pole layer",
                h.layer_count, h.theta_count, h.phi_count
            )));
        }
        if h.layer_count > limits.max_layers {
            return Err(Error::Limit(format!(
                "{} layers (allowed {})",
                h.layer_count, limits.max_layers
            )));
        }
        let full = full_mip_count(h.width, h.height);
        if h.mip_count == 0 || h.mip_count > full {
            return Err(Error::format(format!(
                "mip count {} (a {}×{} image has 1..={full})",
                h.mip_count, h.width, h.height
            )));
        }
        let layer0_bytes = h.width as u64 * h.height as u64 * texel.bytes_per_texel() as u64;
        if layer0_bytes > limits.max_layer_bytes {
            return Err(Error::Limit(format!(
                "one layer is {layer0_bytes} bytes (allowed {})",
                limits.max_layer_bytes
            )));
        }

        // Chunks: in range, not overlapping, checksummed; unknown required ones refused.
        let mut ranges: Vec<(u64, u64, String)> = vec![
            (0, HEADER_LEN as u64, "the header".into()),
            (
                h.chunk_table_offset,
                h.chunk_table_offset + table.len() as u64,
                "the chunk table".into(),
            ),
        ];
        let (mut angles, mut layer_table, mut meta, mut pcab) = (None, None, None, None);
        for i in 0..h.chunk_count as usize {
            let c = ChunkEntry::parse(&table[i * CHUNK_ENTRY_LEN..(i + 1) * CHUNK_ENTRY_LEN]);
            let tag = c.tag_name();
            let slot = match c.tag {
                TAG_ANGLES => &mut angles,
                TAG_LAYERS => &mut layer_table,
                TAG_META => &mut meta,
                TAG_PCA if pca_format.is_some() => &mut pcab,
                TAG_PCA => {
                    return Err(Error::format(
                        "a PCAB chunk in a file of raw layers (texel format below 16)",
                    ))
                }
                _ if c.flags & CHUNK_REQUIRED != 0 => {
                    return Err(Error::Unsupported(format!("required chunk {tag}")))
                }
                _ => continue, // unknown optional chunk: skipped
            };
            if slot.is_some() {
                return Err(Error::format(format!("chunk {tag} appears twice")));
            }
            let max_len = match c.tag {
                TAG_META => limits.max_metadata_bytes,
                TAG_ANGLES => 4 * (h.theta_count as u64 + h.phi_count as u64),
                TAG_PCA => pca_chunk_bound(h.theta_count, h.phi_count),
                _ => expected_layers * h.mip_count as u64 * LAYER_ENTRY_LEN as u64,
            };
            if c.length > max_len {
                let kind = if c.tag == TAG_META {
                    "limit"
                } else {
                    "expected"
                };
                let msg = format!("chunk {tag} is {} bytes ({kind} {max_len})", c.length);
                return Err(if c.tag == TAG_META {
                    Error::Limit(msg)
                } else {
                    Error::format(msg)
                });
            }
            let bytes = read(c.offset, c.length, &format!("chunk {tag}"))?;
            if crc32fast::hash(&bytes) != c.crc32 {
                return Err(Error::Checksum(format!("chunk {tag}")));
            }
            ranges.push((c.offset, c.offset + c.length, format!("chunk {tag}")));
            *slot = Some(bytes);
        }
        let angles = angles.ok_or_else(|| Error::format("the ANGL chunk is missing"))?;
        let layer_table = layer_table.ok_or_else(|| Error::format("the LAYR chunk is missing"))?;

        let floats = |b: &[u8]| -> Vec<f32> {
            b.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                .collect()
        };
        if angles.len() as u64 != 4 * (h.theta_count as u64 + h.phi_count as u64) {
            return Err(Error::format(format!(
                "the ANGL chunk is {} bytes; {} θ + {} φ need {}",
                angles.len(),
                h.theta_count,
                h.phi_count,
                4 * (h.theta_count as u64 + h.phi_count as u64)
            )));
        }
        let split = 4 * h.theta_count as usize;
        let grid = AngleGrid::new(floats(&angles[..split]), floats(&angles[split..]))?;

        let pca = match (pca_format, pcab) {
            (Some(f), Some(b)) => Some(PcaBasis::parse(&b, &grid, h.layer_count, f)?),
            (Some(_), None) => {
                return Err(Error::format(
                    "the PCAB chunk is missing (texel format 16/17 is a PCA)",
                ))
            }
            (None, _) => None,
        };

        let metadata = match meta {
            Some(m) => Metadata::from_json(&m)?,
            None => Metadata::default(),
        };
        let tiling = Tiling::from_meta(metadata.extra.get("tiling"), [h.width, h.height])?;

        let entries = expected_layers as usize * h.mip_count as usize;
        if layer_table.len() != entries * LAYER_ENTRY_LEN {
            return Err(Error::format(format!(
                "the LAYR chunk is {} bytes; {} layers × {} mips need {}",
                layer_table.len(),
                expected_layers,
                h.mip_count,
                entries * LAYER_ENTRY_LEN
            )));
        }
        let mut layers = Vec::with_capacity(entries);
        let mut total: u64 = 0;
        for (i, raw) in layer_table.chunks_exact(LAYER_ENTRY_LEN).enumerate() {
            let e = LayerEntry::parse(raw);
            let (layer, mip) = (i as u32 / h.mip_count, i as u32 % h.mip_count);
            let what = format!("layer {layer} mip {mip}");
            let (w, hh) = mip_size(h.width, h.height, mip);
            let expected = match block {
                Some(b) => b.stored_len(w, hh),
                None => w as u64 * hh as u64 * texel.bytes_per_texel() as u64,
            };
            if e.decoded_len != expected {
                return Err(Error::format(match block {
                    Some(b) => format!(
                        "{what}: decoded length {} ≠ {} blocks of {w}×{hh} texels × 16 bytes",
                        e.decoded_len,
                        b.stored_len(w, hh) / 16
                    ),
                    None => format!(
                        "{what}: decoded length {} ≠ {w}×{hh} texels × {} bytes",
                        e.decoded_len,
                        texel.bytes_per_texel()
                    ),
                }));
            }
            let compression = Compression::from_code(e.compression).ok_or_else(|| {
                Error::Unsupported(format!("{what}: compression code {}", e.compression))
            })?;
            let size_ok = match compression {
                Compression::None => e.stored_len == e.decoded_len,
                _ => e.stored_len > 0 && e.stored_len < e.decoded_len,
            };
            if !size_ok {
                return Err(Error::format(format!(
                    "{what}: stored length {} does not fit {} compression of {} bytes",
                    e.stored_len,
                    compression.name(),
                    e.decoded_len
                )));
            }
            if e.offset % BLOB_ALIGN != 0 {
                return Err(Error::format(format!(
                    "{what}: offset {} is not a multiple of {BLOB_ALIGN}",
                    e.offset
                )));
            }
            let end = e
                .offset
                .checked_add(e.stored_len)
                .filter(|&end| end <= file_len)
                .ok_or_else(|| {
                    Error::format(format!(
                        "{what} (offset {}, {} bytes) runs past the end of the {file_len}-byte file",
                        e.offset, e.stored_len
                    ))
                })?;
            total = total.saturating_add(e.decoded_len);
            ranges.push((e.offset, end, what));
            layers.push(e);
        }
        if total > limits.max_total_bytes {
            return Err(Error::Limit(format!(
                "the layers decode to {total} bytes (allowed {})",
                limits.max_total_bytes
            )));
        }
        ranges.sort_unstable_by_key(|r| (r.0, r.1));
        for pair in ranges.windows(2) {
            if pair[1].0 < pair[0].1 {
                return Err(Error::format(format!(
                    "{} (bytes {}..{}) overlaps {} (bytes {}..{})",
                    pair[1].2, pair[1].0, pair[1].1, pair[0].2, pair[0].0, pair[0].1
                )));
            }
        }

        Ok(MaterialFile {
            source,
            name,
            file_len,
            header: h,
            texel,
            block,
            grid,
            metadata,
            layers,
            pca,
            tiling,
        })
    }

    /// The basis of a PCA file (format 1.1), or `None` for raw layers. In a PCA file the layers are
    /// the coefficient slices ([`crate::pca`]) and [`MaterialFile::texel_format`] is their storage.
    pub fn pca(&self) -> Option<&PcaBasis> {
        self.pca.as_ref()
    }

    /// What the file stores: raw layers or a PCA.
    pub fn representation(&self) -> Representation {
        match &self.pca {
            None if self.block.is_some() => Representation::Block(self.block.unwrap()),
            None => Representation::Raw(self.texel),
            Some(p) => Representation::Pca {
                basis: p.basis_count(),
                coefficients: p.format(),
            },
        }
    }

    /// The block format of a file of BC7 / BC6H layers (format 1.2), or `None`. Such a file's layers
    /// read ([`MaterialFile::read_layer`]) as [`MaterialFile::texel_format`], decoded; the blocks
    /// themselves, for a GPU, come from [`MaterialFile::read_stored`].
    pub fn block_format(&self) -> Option<BlockFormat> {
        self.block
    }

    /// The texel-format code in the header (1–3 raw layers, 4–6 BC7 / BC6H blocks, 16–17 PCA
    /// coefficients).
    pub fn texel_format_code(&self) -> u32 {
        self.header.texel_format
    }

    /// Width of mip 0, texels.
    pub fn width(&self) -> u32 {
        self.header.width
    }
    /// Height of mip 0, texels.
    pub fn height(&self) -> u32 {
        self.header.height
    }
    pub fn mip_count(&self) -> u32 {
        self.header.mip_count
    }
    /// The stored slices (the header's `layer_count`): a raw file's layers, one per node including
    /// the pole node, or a PCA file's coefficient slices. Nodes are [`crate::AngleGrid::node_count`].
    pub fn slice_count(&self) -> u32 {
        self.header.layer_count
    }
    /// The format of the texels [`MaterialFile::read_layer`] gives: the stored one, or for a block
    /// format the one its blocks decode to (BC7 → RGBA8, BC6H → RGBA16F).
    pub fn texel_format(&self) -> TexelFormat {
        self.texel
    }
    pub fn grid(&self) -> &AngleGrid {
        &self.grid
    }
    pub fn metadata(&self) -> &Metadata {
        &self.metadata
    }

    /// How the material covers a surface larger than itself (FORMAT.md § 14): repeated, or laid out
    /// from a Wang tile atlas.
    pub fn tiling(&self) -> &Tiling {
        &self.tiling
    }
    /// Format version (major, minor) the file declares.
    pub fn version(&self) -> (u16, u16) {
        (self.header.version_major, self.header.version_minor)
    }
    /// Size of the file in bytes.
    pub fn file_len(&self) -> u64 {
        self.file_len
    }
    /// What the file was opened from (its path, or "<memory>").
    pub fn source_name(&self) -> &str {
        &self.name
    }

    /// The layer-table entry of (layer, mip): offset, sizes, compression, checksum.
    pub fn entry(&self, layer: u32, mip: u32) -> Result<LayerEntry> {
        if layer >= self.slice_count() {
            return Err(Error::invalid(format!(
                "layer {layer} is out of range (the file has {} layers)",
                self.slice_count()
            )));
        }
        if mip >= self.mip_count() {
            return Err(Error::invalid(format!(
                "mip {mip} is out of range (the file has {} mips)",
                self.mip_count()
            )));
        }
        Ok(self.layers[(layer * self.mip_count() + mip) as usize])
    }

    /// Size in bytes of one layer at `mip` as [`MaterialFile::read_layer`] gives it: width × height ×
    /// bytes per texel of [`MaterialFile::texel_format`].
    pub fn layer_len(&self, mip: u32) -> Result<usize> {
        match self.block {
            None => self.stored_layer_len(mip),
            Some(_) => {
                self.entry(0, mip)?;
                let (w, h) = mip_size(self.width(), self.height(), mip);
                Ok(w as usize * h as usize * self.texel.bytes_per_texel())
            }
        }
    }

    /// Size in bytes of one layer at `mip` as stored once decompressed ([`MaterialFile::read_stored`]):
    /// the texels, or for a block format the blocks — what a GPU texture of the file's own format holds.
    pub fn stored_layer_len(&self, mip: u32) -> Result<usize> {
        Ok(self.entry(0, mip)?.decoded_len as usize)
    }

    /// Reads (layer, mip) as texels of [`MaterialFile::texel_format`] (rows bottom first, tightly packed)
    /// into the start of `dst`, which must hold at least [`MaterialFile::layer_len`] bytes: GPU-ready
    /// texels, or a block format's blocks decoded (the CPU reference). Checks the layer's checksum.
    pub fn read_layer(&self, layer: u32, mip: u32, dst: &mut [u8]) -> Result<()> {
        let Some(block) = self.block else {
            return self.read_stored(layer, mip, dst);
        };
        let n = self.layer_len(mip)?;
        if dst.len() < n {
            return Err(Error::invalid(format!(
                "the buffer for layer {layer} mip {mip} is {} bytes; it needs {n}",
                dst.len()
            )));
        }
        let blocks = self.read_stored_vec(layer, mip)?;
        let (w, h) = mip_size(self.width(), self.height(), mip);
        block.decode(&blocks, w, h, &mut dst[..n]);
        Ok(())
    }

    /// Reads (layer, mip) as stored, once decompressed, into the start of `dst` (at least
    /// [`MaterialFile::stored_layer_len`] bytes): texels, or BC7 / BC6H blocks as a GPU uploads them.
    /// Checks the layer's checksum.
    pub fn read_stored(&self, layer: u32, mip: u32, dst: &mut [u8]) -> Result<()> {
        let e = self.entry(layer, mip)?;
        let n = e.decoded_len as usize;
        if dst.len() < n {
            return Err(Error::invalid(format!(
                "the buffer for layer {layer} mip {mip} is {} bytes; it needs {n}",
                dst.len()
            )));
        }
        let dst = &mut dst[..n];
        let what = || format!("layer {layer} mip {mip}");
        let io = |e| Error::io(format!("reading {} of {}", what(), self.name), e);
        match Compression::from_code(e.compression).expect("checked at open") {
            Compression::None => {
                self.source.read_exact_at(e.offset, dst).map_err(io)?;
                if crc32fast::hash(dst) != e.crc32 {
                    return Err(Error::Checksum(what()));
                }
            }
            c => crate::compression::with_scratch(e.stored_len as usize, |stored| {
                let stored =
                    stored.map_err(|n| Error::OutOfMemory(format!("{n} bytes for {}", what())))?;
                self.source.read_exact_at(e.offset, stored).map_err(io)?;
                if crc32fast::hash(stored) != e.crc32 {
                    return Err(Error::Checksum(what()));
                }
                crate::compression::decompress(c, stored, dst)
                    .map_err(|m| Error::format(format!("{}: {m}", what())))
            })?,
        }
        Ok(())
    }

    /// A reader of (layer, mip) a band of rows at a time, when the blob is stored uncompressed as
    /// texels (`None` when it is compressed or block-encoded: read it whole with
    /// [`MaterialFile::read_layer`]). For bounded memory: a consumer that needs every slice at once
    /// reads a band of each instead of each whole ([`crate::source::NodeSource`]).
    pub(crate) fn blob_rows(&self, layer: u32, mip: u32) -> Result<Option<BlobRows<'_>>> {
        let entry = self.entry(layer, mip)?;
        if self.block.is_some() || entry.compression != Compression::None as u32 {
            return Ok(None);
        }
        let (w, _) = mip_size(self.width(), self.height(), mip);
        Ok(Some(BlobRows {
            file: self,
            layer,
            mip,
            entry,
            row_len: w as u64 * self.texel.bytes_per_texel() as u64,
            next: 0,
            crc: crc32fast::Hasher::new(),
        }))
    }

    /// Reads (layer, mip) into a new vector ([`MaterialFile::read_layer`]).
    pub fn read_layer_vec(&self, layer: u32, mip: u32) -> Result<Vec<u8>> {
        let mut v = alloc_bytes(self.layer_len(mip)?, &format!("layer {layer} mip {mip}"))?;
        self.read_layer(layer, mip, &mut v)?;
        Ok(v)
    }

    /// Reads (layer, mip) as stored into a new vector ([`MaterialFile::read_stored`]).
    pub fn read_stored_vec(&self, layer: u32, mip: u32) -> Result<Vec<u8>> {
        let mut v = alloc_bytes(
            self.stored_layer_len(mip)?,
            &format!("layer {layer} mip {mip}"),
        )?;
        self.read_stored(layer, mip, &mut v)?;
        Ok(v)
    }
}

/// An uncompressed blob read in order, a band of whole rows at a time ([`MaterialFile::blob_rows`]).
/// The checksum is kept up over the bands and checked when the last row is read, so a blob read to
/// its end this way is checked as a whole read is (FORMAT.md § 9); the read that finishes the blob
/// is the one that fails with [`Error::Checksum`].
pub(crate) struct BlobRows<'a> {
    file: &'a MaterialFile,
    layer: u32,
    mip: u32,
    entry: LayerEntry,
    row_len: u64,
    /// Bytes of the blob read so far.
    next: u64,
    crc: crc32fast::Hasher,
}

impl BlobRows<'_> {
    /// Reads the next `dst.len()` bytes (whole rows, rows bottom first) into `dst`.
    pub(crate) fn read(&mut self, dst: &mut [u8]) -> Result<()> {
        let (layer, mip) = (self.layer, self.mip);
        let end = self.next + dst.len() as u64;
        if dst.len() as u64 % self.row_len != 0 || end > self.entry.decoded_len {
            return Err(Error::invalid(format!(
                "{} bytes from byte {} are not whole rows inside layer {layer} mip {mip}",
                dst.len(),
                self.next
            )));
        }
        self.file
            .source
            .read_exact_at(self.entry.offset + self.next, dst)
            .map_err(|e| {
                Error::io(
                    format!("reading layer {layer} mip {mip} of {}", self.file.name),
                    e,
                )
            })?;
        self.crc.update(dst);
        self.next = end;
        if end == self.entry.decoded_len
            && std::mem::take(&mut self.crc).finalize() != self.entry.crc32
        {
            return Err(Error::Checksum(format!("layer {layer} mip {mip}")));
        }
        Ok(())
    }
}

/// The largest PCAB chunk a T × P grid can need (checked arithmetic: T and P come from the file).
fn pca_chunk_bound(theta_count: u32, phi_count: u32) -> u64 {
    let k = crate::pca::MAX_BASIS as u64;
    (theta_count as u64 + 1)
        .checked_mul(phi_count as u64 + 1)
        .and_then(|t| t.checked_mul(2 * k))
        .and_then(|t| t.checked_add(crate::pca::PCA_HEADER_LEN as u64 + 16 * k))
        .unwrap_or(u64::MAX)
}

/// A zeroed buffer of `n` bytes, or [`Error::OutOfMemory`] instead of an abort when it cannot be had.
fn alloc_bytes(n: usize, what: &str) -> Result<Vec<u8>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| Error::OutOfMemory(format!("{n} bytes for {what}")))?;
    v.resize(n, 0);
    Ok(v)
}
