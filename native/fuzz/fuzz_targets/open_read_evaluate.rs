//! Any bytes: open them as a material; if that works, read every stored slice and mip, turn every grid
//! node into values (a PCA reconstructs them) and evaluate awkward directions. An error is fine; a
//! panic, a hang, an out-of-memory or a sanitizer report is a bug. The oracle holds for every
//! representation: lookups name grid nodes (< node_count), which for a PCA are not stored slices.
//!
//! Each input is tried twice: as given, and *resealed* — every checksum whose part lies inside the input
//! recomputed — because a mutation almost never keeps a CRC-32 right, and without resealing the fuzzer
//! would spend its time on the checksum checks and never reach the checks behind them.
#![no_main]

use abtf::layout::{
    header_crc, ChunkEntry, Header, LayerEntry, CHUNK_ENTRY_LEN, HEADER_LEN, LAYER_ENTRY_LEN,
    TAG_LAYERS,
};
use abtf::{Interpolation, Limits, Material, MaterialFile, NodeSource};
use libfuzzer_sys::fuzz_target;

/// Small caps so a hostile header cannot make the fuzzer allocate gigabytes (libFuzzer's -rss_limit_mb
/// would report that as a crash and hide real findings).
const LIMITS: Limits = Limits {
    max_dimension: 512,
    max_layers: 512,
    max_layer_bytes: 1 << 20,
    max_total_bytes: 32 << 20,
    max_metadata_bytes: 64 << 10,
    max_chunks: 16,
    max_grid_nodes: 4096,
};

/// Pole, both sides of the φ seam, grazing, horizontal, below the horizon, tiny and huge vectors.
const LIGHTS: [[f32; 3]; 9] = [
    [0.0, 0.0, 1.0],
    [1.0, -1e-7, 0.5],
    [1.0, 1e-7, 0.5],
    [1.0, 0.0, 0.2],
    [0.0, 1.0, 1e-4],
    [1.0, 1.0, 0.0],
    [0.2, 0.3, -1.0],
    [1e-30, 1e-30, 1e-30],
    [3e38, -3e38, 3e38],
];

fuzz_target!(|data: &[u8]| {
    open_read_evaluate(data.to_vec());
    let mut sealed = data.to_vec();
    if reseal(&mut sealed) {
        open_read_evaluate(sealed);
    }
});

/// The byte range `offset..offset + len` of `b`, if it lies inside.
fn range(b: &[u8], offset: u64, len: u64) -> Option<std::ops::Range<usize>> {
    let end = offset.checked_add(len)?;
    (end <= b.len() as u64).then(|| offset as usize..end as usize)
}

/// Recomputes the layer, chunk and header CRCs that cover bytes inside `b`; false if nothing changed.
fn reseal(b: &mut [u8]) -> bool {
    let before = b.to_vec();
    if b.len() < HEADER_LEN {
        return false;
    }
    let h = Header::parse(b[..HEADER_LEN].try_into().unwrap());
    let Some(table) = range(
        b,
        HEADER_LEN as u64,
        h.chunk_count as u64 * CHUNK_ENTRY_LEN as u64,
    ) else {
        return false;
    };
    for at in table.clone().step_by(CHUNK_ENTRY_LEN) {
        let mut c = ChunkEntry::parse(&b[at..at + CHUNK_ENTRY_LEN]);
        let Some(body) = range(b, c.offset, c.length) else {
            continue;
        };
        if c.tag == TAG_LAYERS {
            for e_at in body.clone().step_by(LAYER_ENTRY_LEN) {
                if e_at + LAYER_ENTRY_LEN > body.end {
                    break;
                }
                let mut e = LayerEntry::parse(&b[e_at..e_at + LAYER_ENTRY_LEN]);
                if let Some(blob) = range(b, e.offset, e.stored_len) {
                    e.crc32 = crc32fast::hash(&b[blob]);
                    b[e_at..e_at + LAYER_ENTRY_LEN].copy_from_slice(&e.to_bytes());
                }
            }
        }
        c.crc32 = crc32fast::hash(&b[body]);
        b[at..at + CHUNK_ENTRY_LEN].copy_from_slice(&c.to_bytes());
    }
    let crc = header_crc(b[..HEADER_LEN].try_into().unwrap(), &b[table]);
    b[60..64].copy_from_slice(&crc.to_le_bytes());
    b != before.as_slice()
}

fn open_read_evaluate(data: Vec<u8>) {
    let Ok(file) = MaterialFile::from_bytes(data, LIMITS) else {
        return;
    };
    let mut buf = vec![0u8; file.layer_len(0).unwrap_or(0)];
    for layer in 0..file.slice_count() {
        for mip in 0..file.mip_count() {
            // The buffer for mip 0 holds every smaller mip too.
            let _ = file.read_layer(layer, mip, &mut buf);
        }
    }
    if let Ok(source) = NodeSource::new(&file) {
        for node in 0..source.node_count() {
            if let Ok(img) = source.node(node) {
                let (w, h) = source.size();
                assert_eq!(img.texels.len() as u64, w as u64 * h as u64);
                if file.pca().is_some() {
                    // Reconstructions are clamped: never negative, NaN or infinite.
                    assert!(
                        img.texels
                            .iter()
                            .all(|t| t.iter().all(|c| c.is_finite() && *c >= 0.0)),
                        "node {node}"
                    );
                }
            }
        }
        assert!(source.node(source.node_count()).is_err());
    }
    let nodes = file.grid().node_count();
    // The SH projection of the smallest mip (what abtf_sh_project runs): an error or finite values.
    if let Some(mip) = file.mip_count().checked_sub(1) {
        if let Ok((w, h, texels)) = abtf::sh::project(&file, mip, |_, _| {}) {
            assert_eq!(texels.len() as u64, w as u64 * h as u64);
            assert!(
                texels.iter().flatten().flatten().all(|c| c.is_finite()),
                "SH of mip {mip}"
            );
        }
    }
    let material = Material::from(file);
    for light in LIGHTS {
        for mode in [
            Interpolation::Nearest,
            Interpolation::Bilinear,
            Interpolation::CatmullRom,
        ] {
            if let Ok(taps) = material.lookup(light, mode) {
                let sum = taps.weight_sum();
                assert!(
                    taps.count <= 4 && sum.is_finite() && sum <= 1.0 + 1e-5,
                    "{taps:?}"
                );
                assert!(taps.iter().all(|(n, w)| n < nodes && w >= 0.0), "{taps:?}");
            }
            if let Ok(w) = material.grid().lookup_wide(light) {
                assert!(
                    w.rows <= 4 && w.cols <= 4 && w.scale >= 0.0 && w.scale <= 1.0,
                    "{w:?}"
                );
                assert!(w.iter_nodes().all(|n| n < nodes), "{w:?}");
            }
            for (u, v) in [(0.5, 0.5), (0.0, 1.0), (-3.25, 1e7)] {
                if let Ok(rgb) = material.evaluate(u, v, light, [0.1, -0.2, 1.0], mode) {
                    assert!(rgb.iter().all(|c| c.is_finite()), "{rgb:?}");
                }
            }
        }
    }
}
