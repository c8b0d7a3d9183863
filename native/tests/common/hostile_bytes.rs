//! Building small valid files and patching them into hostile ones: each patch rewrites one field and
//! recomputes the checksums around it, so the check a test aims at is the one that fires.

use abtf_core::layout::*;
use abtf_core::*;

/// A textured (not constant) linear image, so layers differ and compression has real work to do.
pub fn pattern(w: u32, h: u32, seed: u32) -> LinearImage {
    let mut img = LinearImage::filled(w, h, [0.0; 4]);
    for y in 0..h {
        for x in 0..w {
            let k = (x * 7 + y * 13 + seed * 31) % 97;
            img.texels[(y * w + x) as usize] = [
                k as f32 / 97.0,
                ((x + seed) % 5) as f32 / 4.0,
                (y % 3) as f32 * 0.5,
                1.0,
            ];
        }
    }
    img
}

/// Writes a material through the public writer and returns the file's bytes.
pub fn write_bytes(
    grid: &AngleGrid,
    w: u32,
    h: u32,
    mips: bool,
    compression: Compression,
    flat: bool,
) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.abtf");
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|i| {
            if flat {
                LinearImage::filled(w, h, [0.25, 0.5, 0.75, 1.0])
            } else {
                pattern(w, h, i)
            }
        })
        .collect();
    let opts = WriteOptions {
        mips,
        compression,
        ..WriteOptions::default()
    };
    write_material(&path, grid.clone(), &layers, opts).unwrap();
    std::fs::read(&path).unwrap()
}

/// The standard small file: θ {30, 60} × φ {0, 180} (5 layers with the pole), 8 × 8 RGBA8 sRGB, no
/// mips, uncompressed. Every blob is one 256-byte block, so offsets are easy to reason about.
pub fn small_file() -> Vec<u8> {
    write_bytes(&small_grid(), 8, 8, false, Compression::None, false)
}

pub fn small_grid() -> AngleGrid {
    AngleGrid::new(vec![30.0, 60.0], vec![0.0, 180.0]).unwrap()
}

/// The header as stored.
pub fn header(b: &[u8]) -> Header {
    Header::parse(b[..HEADER_LEN].try_into().unwrap())
}

/// Writes `h` into the header and recomputes the header CRC.
pub fn set_header(b: &mut [u8], h: Header) {
    b[..HEADER_LEN].copy_from_slice(&h.to_bytes());
    reseal(b);
}

/// Changes one header field (through a closure) and recomputes the header CRC.
pub fn patch_header(b: &mut [u8], f: impl FnOnce(&mut Header)) {
    let mut h = header(b);
    f(&mut h);
    set_header(b, h);
}

/// Recomputes the header CRC over the header and the chunk table it declares.
pub fn reseal(b: &mut [u8]) {
    let h = header(b);
    let start = HEADER_LEN;
    let end = (start + h.chunk_count as usize * CHUNK_ENTRY_LEN).min(b.len());
    let crc = header_crc(b[..HEADER_LEN].try_into().unwrap(), &b[start..end]);
    b[60..64].copy_from_slice(&crc.to_le_bytes());
}

pub fn chunk_entries(b: &[u8]) -> Vec<ChunkEntry> {
    let n = header(b).chunk_count as usize;
    (0..n)
        .map(|i| {
            let at = HEADER_LEN + i * CHUNK_ENTRY_LEN;
            ChunkEntry::parse(&b[at..at + CHUNK_ENTRY_LEN])
        })
        .collect()
}

/// Rewrites chunk-table entry `i` and recomputes the header CRC (the chunk's own CRC is left alone).
pub fn set_chunk_entry(b: &mut [u8], i: usize, e: ChunkEntry) {
    let at = HEADER_LEN + i * CHUNK_ENTRY_LEN;
    b[at..at + CHUNK_ENTRY_LEN].copy_from_slice(&e.to_bytes());
    reseal(b);
}

/// The index and entry of the chunk tagged `tag`.
pub fn find_chunk(b: &[u8], tag: [u8; 4]) -> (usize, ChunkEntry) {
    chunk_entries(b)
        .into_iter()
        .enumerate()
        .find(|(_, e)| e.tag == tag)
        .expect("chunk present")
}

pub fn chunk_data(b: &[u8], tag: [u8; 4]) -> Vec<u8> {
    let (_, e) = find_chunk(b, tag);
    b[e.offset as usize..(e.offset + e.length) as usize].to_vec()
}

/// Replaces a chunk's contents: in place when they fit, else appended at the end of the file. The
/// chunk's length and CRC and the header CRC are recomputed.
pub fn set_chunk_data(b: &mut Vec<u8>, tag: [u8; 4], data: &[u8]) {
    let (i, mut e) = find_chunk(b, tag);
    if data.len() as u64 <= e.length {
        let at = e.offset as usize;
        b[at..at + data.len()].copy_from_slice(data);
    } else {
        e.offset = b.len() as u64;
        b.extend_from_slice(data);
    }
    e.length = data.len() as u64;
    e.crc32 = crc32fast::hash(data);
    set_chunk_entry(b, i, e);
}

/// Moves a chunk to the end of the file at a multiple of 256 (so a blob may be pointed at it).
pub fn move_chunk_to_aligned_end(b: &mut Vec<u8>, tag: [u8; 4]) -> u64 {
    let data = chunk_data(b, tag);
    let (i, mut e) = find_chunk(b, tag);
    let at = (b.len() as u64).div_ceil(BLOB_ALIGN) * BLOB_ALIGN;
    b.resize(at as usize, 0);
    b.extend_from_slice(&data);
    e.offset = at;
    set_chunk_entry(b, i, e);
    at
}

/// Appends a chunk: its data goes after everything else, and so do the old chunks' data, so the grown
/// chunk table (still right after the header) overwrites nothing that is referenced.
pub fn append_chunk(b: &mut Vec<u8>, tag: [u8; 4], flags: u32, data: &[u8]) {
    let mut entries = chunk_entries(b);
    for e in entries.iter_mut() {
        let old = b[e.offset as usize..(e.offset + e.length) as usize].to_vec();
        e.offset = b.len() as u64;
        b.extend_from_slice(&old);
    }
    entries.push(ChunkEntry {
        tag,
        flags,
        offset: b.len() as u64,
        length: data.len() as u64,
        crc32: crc32fast::hash(data),
    });
    b.extend_from_slice(data);
    let mut h = header(b);
    h.chunk_count = entries.len() as u32;
    for (i, e) in entries.iter().enumerate() {
        let at = HEADER_LEN + i * CHUNK_ENTRY_LEN;
        b[at..at + CHUNK_ENTRY_LEN].copy_from_slice(&e.to_bytes());
    }
    set_header(b, h);
}

pub fn layer_entries(b: &[u8]) -> Vec<LayerEntry> {
    chunk_data(b, TAG_LAYERS)
        .chunks_exact(LAYER_ENTRY_LEN)
        .map(LayerEntry::parse)
        .collect()
}

/// Rewrites layer-table entry `i` (layer × mip_count + mip) with the LAYR and header CRCs recomputed.
pub fn patch_layer_entry(b: &mut Vec<u8>, i: usize, f: impl FnOnce(&mut LayerEntry)) {
    let mut entries = layer_entries(b);
    f(&mut entries[i]);
    let data: Vec<u8> = entries.iter().flat_map(|e| e.to_bytes()).collect();
    set_chunk_data(b, TAG_LAYERS, &data);
}

/// Replaces the angle lists (and the header's θ/φ counts) with the CRCs recomputed. The layer count is
/// left alone, so a test can make the grid and the layers disagree.
pub fn set_angles(b: &mut Vec<u8>, theta: &[f32], phi: &[f32]) {
    let data: Vec<u8> = theta
        .iter()
        .chain(phi)
        .flat_map(|a| a.to_le_bytes())
        .collect();
    set_chunk_data(b, TAG_ANGLES, &data);
    patch_header(b, |h| {
        h.theta_count = theta.len() as u32;
        h.phi_count = phi.len() as u32;
    });
}

/// Limits small enough that a fuzzer or a hostile test never allocates much.
pub fn small_limits() -> Limits {
    Limits {
        max_dimension: 256,
        max_layers: 256,
        max_grid_nodes: 4096,
        max_layer_bytes: 1 << 20,
        max_total_bytes: 16 << 20,
        max_metadata_bytes: 64 << 10,
        max_chunks: 16,
    }
}

/// Opens `bytes` and, when that works, reads every layer and mip and evaluates a few awkward
/// directions. Returns the first error; panics only if the crate does.
pub fn open_read_evaluate(bytes: Vec<u8>, limits: Limits) -> Result<Vec<Vec<u8>>> {
    let file = MaterialFile::from_bytes(bytes, limits)?;
    let mut layers = Vec::new();
    for layer in 0..file.slice_count() {
        for mip in 0..file.mip_count() {
            layers.push(file.read_layer_vec(layer, mip)?);
        }
    }
    // Every node through the one source (a PCA reconstructs it).
    let source = NodeSource::new(&file)?;
    for node in 0..source.node_count() {
        source.node(node)?;
    }
    let material = Material::from(file);
    for light in AWKWARD_DIRECTIONS {
        for mode in [
            Interpolation::Nearest,
            Interpolation::Bilinear,
            Interpolation::CatmullRom,
        ] {
            material.evaluate(0.3, 0.7, light, [0.0, 0.0, 1.0], mode)?;
            material.evaluate(-2.5, 1e6, light, [0.3, -0.2, 0.1], mode)?;
        }
    }
    Ok(layers)
}

/// Pole, seam (both sides), grazing, exactly horizontal, below the horizon, tiny and huge vectors.
pub const AWKWARD_DIRECTIONS: [[f32; 3]; 9] = [
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 0.2],
    [1.0, -1e-7, 0.5],
    [1.0, 1e-7, 0.5],
    [0.0, 1.0, 1e-4],
    [1.0, 1.0, 0.0],
    [0.2, 0.3, -1.0],
    [1e-30, 1e-30, 1e-30],
    [3e38, -3e38, 3e38],
];
