//! The byte layout of an ABTF v1 file (native/FORMAT.md is the normative description).
//!
//! Little-endian throughout. `header (64 B) | chunk table (32 B × n) | chunks ... | layer blobs ...`.

/// The 8-byte signature: 0x89 'A' 'B' 'T' 'F' CR LF 0x1A (binary-safe, like PNG's).
pub const MAGIC: [u8; 8] = [0x89, b'A', b'B', b'T', b'F', 0x0D, 0x0A, 0x1A];
/// The major version this crate reads and writes; a different major is refused.
pub const VERSION_MAJOR: u16 = 1;
/// The minor version this crate writes; higher minors are read (they only add optional parts).
pub const VERSION_MINOR: u16 = 0;
/// The minor version of files in the PCA representation (texel formats 16 and 17, chunk `PCAB`; a
/// 1.0 reader refuses them as UNSUPPORTED because it does not know those texel-format codes).
pub const VERSION_MINOR_PCA: u16 = 1;
/// The minor version of files of block-compressed layers (texel formats 4–6, BC7 / BC6H; a 1.0 or 1.1
/// reader refuses them as UNSUPPORTED because it does not know those texel-format codes).
pub const VERSION_MINOR_BLOCK: u16 = 2;
/// The minor version of files whose META holds a Wang tiling (FORMAT.md § 14: the layers are a 4 × 4
/// atlas of Wang tiles). An older reader shows the atlas as an ordinary material, which wraps
/// seamlessly (Wei's packing), so nothing it shows is wrong; it only repeats with the atlas' period.
pub const VERSION_MINOR_WANG: u16 = 3;
/// Size of the fixed header in bytes.
pub const HEADER_LEN: usize = 64;
/// Size of one chunk-table entry in bytes.
pub const CHUNK_ENTRY_LEN: usize = 32;
/// Size of one layer-table entry in bytes.
pub const LAYER_ENTRY_LEN: usize = 32;
/// Every layer blob starts at a multiple of this many bytes (fits Vulkan's copy-offset alignment and
/// lets a memory map hand blobs to a staging buffer without realignment).
pub const BLOB_ALIGN: u64 = 256;
/// Chunk flag bit 0: a reader that does not know this chunk must refuse the file.
pub const CHUNK_REQUIRED: u32 = 1;

pub const TAG_ANGLES: [u8; 4] = *b"ANGL";
pub const TAG_LAYERS: [u8; 4] = *b"LAYR";
pub const TAG_META: [u8; 4] = *b"META";

/// Compression codes of a layer blob.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Compression {
    /// Stored as is: the blob is the GPU-ready texels.
    None = 0,
    /// LZ4 block format (no frame), decoded size from the layer table.
    Lz4 = 1,
    /// A Zstandard frame.
    Zstd = 2,
}

impl Compression {
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            0 => Some(Compression::None),
            1 => Some(Compression::Lz4),
            2 => Some(Compression::Zstd),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Compression::None => "none",
            Compression::Lz4 => "lz4",
            Compression::Zstd => "zstd",
        }
    }
}

/// The fixed header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    pub version_major: u16,
    pub version_minor: u16,
    pub header_len: u32,
    pub width: u32,
    pub height: u32,
    pub theta_count: u32,
    pub phi_count: u32,
    pub layer_count: u32,
    pub mip_count: u32,
    pub texel_format: u32,
    pub chunk_count: u32,
    pub chunk_table_offset: u64,
    pub flags: u32,
    /// CRC-32 of header bytes 0..60 followed by the whole chunk table.
    pub header_crc32: u32,
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}
pub(crate) fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}
pub(crate) fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

impl Header {
    /// Parses the 64 header bytes; the caller has checked the magic.
    pub fn parse(b: &[u8; HEADER_LEN]) -> Header {
        Header {
            version_major: u16_at(b, 8),
            version_minor: u16_at(b, 10),
            header_len: u32_at(b, 12),
            width: u32_at(b, 16),
            height: u32_at(b, 20),
            theta_count: u32_at(b, 24),
            phi_count: u32_at(b, 28),
            layer_count: u32_at(b, 32),
            mip_count: u32_at(b, 36),
            texel_format: u32_at(b, 40),
            chunk_count: u32_at(b, 44),
            chunk_table_offset: u64_at(b, 48),
            flags: u32_at(b, 56),
            header_crc32: u32_at(b, 60),
        }
    }

    pub fn to_bytes(&self) -> [u8; HEADER_LEN] {
        let mut b = [0u8; HEADER_LEN];
        b[0..8].copy_from_slice(&MAGIC);
        b[8..10].copy_from_slice(&self.version_major.to_le_bytes());
        b[10..12].copy_from_slice(&self.version_minor.to_le_bytes());
        for (at, v) in [
            (12, self.header_len),
            (16, self.width),
            (20, self.height),
            (24, self.theta_count),
            (28, self.phi_count),
            (32, self.layer_count),
            (36, self.mip_count),
            (40, self.texel_format),
            (44, self.chunk_count),
            (56, self.flags),
            (60, self.header_crc32),
        ] {
            b[at..at + 4].copy_from_slice(&v.to_le_bytes());
        }
        b[48..56].copy_from_slice(&self.chunk_table_offset.to_le_bytes());
        b
    }
}

/// The header CRC: bytes 0..60 of the header, then the chunk table.
pub fn header_crc(header: &[u8; HEADER_LEN], chunk_table: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(&header[..60]);
    h.update(chunk_table);
    h.finalize()
}

/// One chunk-table entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChunkEntry {
    pub tag: [u8; 4],
    pub flags: u32,
    pub offset: u64,
    pub length: u64,
    /// CRC-32 of the chunk's `length` bytes.
    pub crc32: u32,
}

impl ChunkEntry {
    /// The chunk table and the chunks' bytes for `chunks` = (tag, flags, bytes) laid out one after
    /// another from file offset `start`: each entry with its offset, length and CRC-32.
    pub fn table_and_body(start: u64, chunks: &[([u8; 4], u32, &[u8])]) -> (Vec<u8>, Vec<u8>) {
        let mut table = Vec::with_capacity(chunks.len() * CHUNK_ENTRY_LEN);
        let mut body = Vec::new();
        let mut offset = start;
        for &(tag, flags, bytes) in chunks {
            let e = ChunkEntry {
                tag,
                flags,
                offset,
                length: bytes.len() as u64,
                crc32: crc32fast::hash(bytes),
            };
            table.extend_from_slice(&e.to_bytes());
            body.extend_from_slice(bytes);
            offset += bytes.len() as u64;
        }
        (table, body)
    }

    pub fn parse(b: &[u8]) -> ChunkEntry {
        ChunkEntry {
            tag: b[0..4].try_into().unwrap(),
            flags: u32_at(b, 4),
            offset: u64_at(b, 8),
            length: u64_at(b, 16),
            crc32: u32_at(b, 24),
        }
    }

    pub fn to_bytes(&self) -> [u8; CHUNK_ENTRY_LEN] {
        let mut b = [0u8; CHUNK_ENTRY_LEN];
        b[0..4].copy_from_slice(&self.tag);
        b[4..8].copy_from_slice(&self.flags.to_le_bytes());
        b[8..16].copy_from_slice(&self.offset.to_le_bytes());
        b[16..24].copy_from_slice(&self.length.to_le_bytes());
        b[24..28].copy_from_slice(&self.crc32.to_le_bytes());
        b
    }

    /// The tag as text for messages ("ANGL", or hex when not printable).
    pub fn tag_name(&self) -> String {
        if self.tag.iter().all(|c| c.is_ascii_graphic()) {
            String::from_utf8_lossy(&self.tag).into_owned()
        } else {
            format!(
                "0x{}",
                self.tag
                    .iter()
                    .map(|c| format!("{c:02x}"))
                    .collect::<String>()
            )
        }
    }
}

/// One layer-table entry: where one (layer, mip) blob lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerEntry {
    pub offset: u64,
    pub stored_len: u64,
    pub decoded_len: u64,
    pub compression: u32,
    /// CRC-32 of the `stored_len` stored bytes.
    pub crc32: u32,
}

impl LayerEntry {
    pub fn parse(b: &[u8]) -> LayerEntry {
        LayerEntry {
            offset: u64_at(b, 0),
            stored_len: u64_at(b, 8),
            decoded_len: u64_at(b, 16),
            compression: u32_at(b, 24),
            crc32: u32_at(b, 28),
        }
    }

    pub fn to_bytes(&self) -> [u8; LAYER_ENTRY_LEN] {
        let mut b = [0u8; LAYER_ENTRY_LEN];
        b[0..8].copy_from_slice(&self.offset.to_le_bytes());
        b[8..16].copy_from_slice(&self.stored_len.to_le_bytes());
        b[16..24].copy_from_slice(&self.decoded_len.to_le_bytes());
        b[24..28].copy_from_slice(&self.compression.to_le_bytes());
        b[28..32].copy_from_slice(&self.crc32.to_le_bytes());
        b
    }
}
