//! The worked example of native/FORMAT.md § 11, built byte by byte from the spec (not with the writer):
//! a third party following the document produces a file this reader opens.

use abtf_core::{Interpolation, Limits, MaterialFile, TexelFormat};

fn le32(v: u32) -> [u8; 4] {
    v.to_le_bytes()
}
fn le64(v: u64) -> [u8; 8] {
    v.to_le_bytes()
}

fn example_file() -> Vec<u8> {
    let mut f = vec![0u8; 0x610];
    // Layers: constant sRGB codes so the pole layer's mean is easy to state.
    let codes: [[u8; 4]; 5] = [
        [0, 0, 0, 255],
        [255, 255, 255, 255],
        [10, 20, 30, 255],
        [40, 50, 60, 255],
        [188, 188, 188, 255], // mean of linear 0 and 1 is 0.5 → sRGB code 188
    ];
    let mut table = Vec::new();
    for (k, code) in codes.iter().enumerate() {
        let off = 0x200 + 0x100 * k;
        for t in 0..4 {
            f[off + 4 * t..off + 4 * t + 4].copy_from_slice(code);
        }
        table.extend_from_slice(&le64(off as u64));
        table.extend_from_slice(&le64(16));
        table.extend_from_slice(&le64(16));
        table.extend_from_slice(&le32(0));
        table.extend_from_slice(&le32(crc32fast::hash(&f[off..off + 16])));
    }
    assert_eq!(table.len(), 0xA0);
    f[0x90..0x130].copy_from_slice(&table);
    let mut angles = Vec::new();
    for a in [0.0f32, 45.0, 0.0, 180.0] {
        angles.extend_from_slice(&a.to_le_bytes());
    }
    f[0x80..0x90].copy_from_slice(&angles);
    let chunk = |tag: &[u8; 4], off: u64, len: u64, bytes: &[u8]| {
        let mut e = Vec::new();
        e.extend_from_slice(tag);
        e.extend_from_slice(&le32(1));
        e.extend_from_slice(&le64(off));
        e.extend_from_slice(&le64(len));
        e.extend_from_slice(&le32(crc32fast::hash(bytes)));
        e.extend_from_slice(&le32(0));
        e
    };
    let mut chunks = chunk(b"ANGL", 0x80, 16, &angles);
    chunks.extend(chunk(b"LAYR", 0x90, 0xA0, &table));
    f[0x40..0x80].copy_from_slice(&chunks);
    let mut h = Vec::new();
    h.extend_from_slice(&[0x89, b'A', b'B', b'T', b'F', 0x0D, 0x0A, 0x1A]);
    h.extend_from_slice(&1u16.to_le_bytes());
    h.extend_from_slice(&0u16.to_le_bytes());
    for v in [64u32, 2, 2, 2, 2, 5, 1, 1, 2] {
        h.extend_from_slice(&le32(v));
    }
    h.extend_from_slice(&le64(64));
    h.extend_from_slice(&le32(0));
    assert_eq!(h.len(), 60);
    let mut crc = crc32fast::Hasher::new();
    crc.update(&h);
    crc.update(&chunks);
    h.extend_from_slice(&le32(crc.finalize()));
    f[..64].copy_from_slice(&h);
    f
}

#[test]
fn the_worked_example_opens_and_gives_the_documented_taps() {
    let m = MaterialFile::from_bytes(example_file(), Limits::default()).unwrap();
    assert_eq!(
        (m.width(), m.height(), m.slice_count(), m.mip_count()),
        (2, 2, 5, 1)
    );
    assert_eq!(m.texel_format(), TexelFormat::Rgba8Srgb);
    assert_eq!(m.grid().theta_deg(), &[0.0, 45.0]);
    assert_eq!(m.grid().phi_deg(), &[0.0, 180.0]);
    assert_eq!(
        m.metadata().size_mm,
        [100.0, 100.0],
        "defaults apply without META"
    );
    assert_eq!(
        m.read_layer_vec(4, 0).unwrap(),
        [188, 188, 188, 255].repeat(4)
    );

    // θ = 22.5°, φ = 90°.
    let t = 22.5f32.to_radians();
    let light = [0.0, t.sin(), t.cos()];
    let taps = m.grid().lookup(light, Interpolation::Bilinear).unwrap();
    let mut got: Vec<(u32, f32)> = taps.iter().collect();
    got.sort_by_key(|&(l, _)| l);
    assert_eq!(got.len(), 3);
    for ((layer, w), (el, ew)) in got.iter().zip([(2, 0.25), (3, 0.25), (4, 0.5)]) {
        assert_eq!(*layer, el);
        assert!((w - ew).abs() < 1e-6, "layer {layer}: {w} ≠ {ew}");
    }
}
