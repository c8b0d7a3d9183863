//! The PCA representation: round trips, the version rule, hostile coefficients and decode tables, and
//! every hard case of the lookup (pole, φ seam, grazing, below the horizon, NaN / zero vectors, one φ,
//! one θ, a θ = 0 ring, a last ring at 90°) against every representation × interpolation order.

use abtf_core::convert::{convert, ConvertOptions};
use abtf_core::layout::{header_crc, ChunkEntry, Header, CHUNK_ENTRY_LEN, HEADER_LEN};
use abtf_core::pca::{CoefficientFormat, Representation, TEXEL_PCA_HALF, TEXEL_PCA_UNORM8};
use abtf_core::source::PcaImage;
use abtf_core::{
    write_material, AngleGrid, Error, Interpolation, LinearImage, Material, MaterialFile,
    TexelFormat, WriteOptions,
};
use std::path::{Path, PathBuf};

const W: u32 = 12;
const H: u32 = 8;
/// Every interpolation order the library knows (Nearest, Bilinear, and whatever follows).
fn modes() -> Vec<Interpolation> {
    (0..).map_while(Interpolation::from_code).collect()
}

/// A low-rank material: three spatial patterns times three smooth functions of the direction, so a
/// PCA with k ≥ 4 reproduces it to half-float precision.
fn layer(grid: &AngleGrid, l: u32) -> LinearImage {
    let (t, p) = grid.node_angles(l).unwrap();
    let (t, p) = (t.to_radians(), p.to_radians());
    let f = [
        t.cos(),
        t.sin() * p.cos() * 0.5 + 0.5,
        (t.sin() * p.sin()).powi(2),
    ];
    let mut img = LinearImage::filled(W, H, [0.0; 4]);
    for y in 0..H {
        for x in 0..W {
            let (u, v) = (x as f32 / W as f32, y as f32 / H as f32);
            let a = [0.4 + 0.2 * u, 0.3 * v, 0.2 + 0.1 * (u * 6.0).sin()];
            let r = a[0] * f[0] + a[1] * f[1] + a[2] * f[2];
            let g = 0.8 * a[0] * f[0] + 0.5 * a[2] * f[2];
            let b = 0.3 * a[1] * f[1] + 0.2 * f[0];
            img.texels[(y * W + x) as usize] = [r, g, b, 1.0];
        }
    }
    img
}

fn raw_file(dir: &Path, name: &str, grid: &AngleGrid, format: TexelFormat) -> PathBuf {
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| layer(grid, l))
        .collect();
    let path = dir.join(format!("{name}.abtf"));
    let opts = WriteOptions {
        texel_format: format,
        ..WriteOptions::default()
    };
    write_material(&path, grid.clone(), &layers, opts).unwrap();
    path
}

fn convert_to(src: &Path, dst: &Path, r: Representation) {
    let m = MaterialFile::open(src).unwrap();
    convert(&m, dst, r, &ConvertOptions::default()).unwrap();
}

fn grids() -> Vec<(&'static str, AngleGrid)> {
    let g = |t: &[f32], p: &[f32]| AngleGrid::new(t.to_vec(), p.to_vec()).unwrap();
    vec![
        ("rig-6x8", AngleGrid::uniform(6, 8).unwrap()),
        (
            "theta0-ring",
            g(&[0.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]),
        ),
        (
            "nonuniform",
            g(&[7.5, 20.0, 41.0, 80.0], &[15.0, 40.0, 100.0, 290.5]),
        ),
        ("one-phi", g(&[10.0, 35.0, 70.0], &[42.0])),
        ("one-theta", g(&[50.0], &[0.0, 45.0, 120.0, 240.0])),
        ("last-ring-90", g(&[15.0, 45.0, 90.0], &[0.0, 120.0, 240.0])),
        ("pole-only", g(&[0.0], &[0.0, 120.0, 240.0])),
    ]
}

fn dir(theta_deg: f64, phi_deg: f64) -> [f32; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    ]
}

/// Hard-case lights for `grid` (valid ones; invalid and below-horizon ones are checked separately).
fn hard_lights(grid: &AngleGrid) -> Vec<(String, [f32; 3])> {
    let mut v = Vec::new();
    for l in [
        [0.0, 0.0, 1.0],
        [-0.0, -0.0, 1.0],
        [0.0, 0.0, 1e-30],
        [1e-7, 0.0, 1.0],
    ] {
        v.push((format!("pole {l:?}"), l));
    }
    let t_last = *grid.theta_deg().last().unwrap() as f64;
    let thetas = [0.01, 3.0, 33.0, 0.5 * (t_last + 90.0), 89.9, 89.9999];
    for &t in &thetas {
        for p in [0.0, 359.999, 1e-4, 90.0, 180.0, 270.5] {
            v.push((format!("θ {t} φ {p}"), dir(t, p)));
        }
        for &p in grid.phi_deg() {
            v.push((format!("grid φ {p} at θ {t}"), dir(t, p as f64)));
        }
    }
    for &t in grid.theta_deg() {
        v.push((format!("on ring {t}"), dir(t as f64, 17.0)));
    }
    v.push(("grazing z 1e-6".into(), [1.0, 0.0, 1e-6]));
    v.push(("huge".into(), [-3e38, 1e38, 3.4e38]));
    v.push(("tiny".into(), [1e-37, 2e-37, 3e-37]));
    v
}

const BELOW: [[f32; 3]; 5] = [
    [1.0, 0.0, 0.0],
    [1.0, 0.0, -0.0],
    [1.0, 0.0, -1e-7],
    [0.3, -0.2, -0.9],
    [0.0, 0.0, -1.0],
];
const INVALID: [[f32; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [f32::NAN, 0.0, 1.0],
    [0.0, f32::INFINITY, 1.0],
    [0.0, 0.0, f32::NEG_INFINITY],
    [f32::NAN, f32::NAN, f32::NAN],
];

#[test]
fn every_hard_case_runs_against_every_representation_and_order() {
    let dir_ = tempfile::tempdir().unwrap();
    let view = [0.1, -0.2, 1.0];
    for (name, grid) in grids() {
        let src = raw_file(dir_.path(), name, &grid, TexelFormat::Rgba16Float);
        let reps = [
            Representation::Raw(TexelFormat::Rgba8Srgb),
            Representation::Raw(TexelFormat::Rgba8Unorm),
            Representation::Raw(TexelFormat::Rgba16Float),
            Representation::Pca {
                basis: 4,
                coefficients: CoefficientFormat::Half,
            },
            Representation::Pca {
                basis: 8,
                coefficients: CoefficientFormat::Half,
            },
            Representation::Pca {
                basis: 8,
                coefficients: CoefficientFormat::Unorm8,
            },
        ];
        for r in reps {
            // With 8 functions (4 for chroma) the rank-3 material is reproduced exactly, so nothing is
            // clamped and the PCA equals its reconstruction everywhere. Otherwise a few reconstructed
            // texels are negative and clamped to 0 *before* the reference blends them, while the PCA
            // clamps after blending: max(0, ·) is convex, so the PCA is at most the reference, and equal
            // where only one texel of one node counts (Nearest at a texel centre).
            let exact = r
                == Representation::Pca {
                    basis: 8,
                    coefficients: CoefficientFormat::Half,
                };
            let path = dir_.path().join(format!("{name}-{}.abtf", r.name()));
            convert_to(&src, &path, r);
            let m = Material::open(&path).unwrap();
            assert_eq!(m.representation(), r);
            // The PCA's own reconstruction as raw RGBA16F layers: evaluating the PCA must give what the
            // lookup gives on those layers (the PCA changes the data, never the rules).
            let recon = dir_.path().join(format!("{name}-{}-recon.abtf", r.name()));
            convert_to(&path, &recon, Representation::Raw(TexelFormat::Rgba16Float));
            let reference = Material::open(&recon).unwrap();
            for mode in modes() {
                for (what, l) in hard_lights(&grid) {
                    let centre = (4.5 / W as f32, 2.5 / H as f32);
                    for (u, v) in [(0.3, 0.6), (-1.25, 7.5), (0.0, 0.0), centre] {
                        let got = m.evaluate(u, v, l, view, mode).unwrap();
                        assert!(
                            got.iter().all(|c| c.is_finite() && *c >= 0.0),
                            "{name} {} {mode:?} [{what}]: {got:?}",
                            r.name()
                        );
                        if matches!(r, Representation::Pca { .. }) {
                            let want = reference.evaluate(u, v, l, view, mode).unwrap();
                            // Orders beyond Bilinear (Catmull-Rom) blend clamped node values like the
                            // reference, so at a texel centre (no spatial filter) they agree too;
                            // between texels their clamped stages bound nothing: finite and ≥ 0 only.
                            let at_centre = (u, v) == centre;
                            let wide = mode as u32 > 1;
                            let strict =
                                exact || (at_centre && (wide || mode == Interpolation::Nearest));
                            for c in 0..3 {
                                let ok = if strict {
                                    (got[c] - want[c]).abs() < 2e-3
                                } else if wide {
                                    true
                                } else {
                                    got[c] < want[c] + 2e-3
                                };
                                assert!(
                                    ok,
                                    "{name} {} {mode:?} [{what}] uv ({u}, {v}): PCA {got:?}, \
                                     its reconstruction {want:?}",
                                    r.name()
                                );
                            }
                        }
                    }
                }
                for l in BELOW {
                    assert_eq!(m.evaluate(0.3, 0.6, l, view, mode).unwrap(), [0.0; 3]);
                }
                for l in INVALID {
                    let e = m.evaluate(0.3, 0.6, l, view, mode).unwrap_err();
                    assert!(matches!(e, Error::InvalidArgument(_)), "{e}");
                }
                // Seam and pole continuity survive the representation.
                let t = 0.5 * (*grid.theta_deg().last().unwrap() as f64 + 90.0).min(80.0);
                let a = m.evaluate(0.3, 0.6, dir(t, 0.0), view, mode).unwrap();
                let b = m.evaluate(0.3, 0.6, dir(t, 359.99999), view, mode).unwrap();
                if mode == Interpolation::Bilinear {
                    for c in 0..3 {
                        assert!((a[c] - b[c]).abs() < 1e-3, "{name} seam {a:?} {b:?}");
                    }
                    let p0 = m.evaluate(0.3, 0.6, dir(1e-5, 10.0), view, mode).unwrap();
                    let p1 = m.evaluate(0.3, 0.6, dir(1e-5, 250.0), view, mode).unwrap();
                    for c in 0..3 {
                        assert!((p0[c] - p1[c]).abs() < 1e-3, "{name} pole {p0:?} {p1:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn a_low_rank_material_round_trips_through_pca() {
    let dir_ = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(6, 8).unwrap();
    let src = raw_file(dir_.path(), "src", &grid, TexelFormat::Rgba16Float);
    let raw = Material::open(&src).unwrap();
    for (r, tol) in [
        (
            Representation::Pca {
                basis: 8,
                coefficients: CoefficientFormat::Half,
            },
            3e-3,
        ),
        (
            Representation::Pca {
                basis: 8,
                coefficients: CoefficientFormat::Unorm8,
            },
            1e-2,
        ),
    ] {
        let path = dir_.path().join(format!("{}.abtf", r.name()));
        convert_to(&src, &path, r);
        let m = Material::open(&path).unwrap();
        assert_eq!(m.version(), (1, 1));
        assert_eq!(m.slice_count(), 4, "k / 2 coefficient slices");
        let mut worst = 0f32;
        for i in 0..500 {
            let t = (i as f64 * 0.618_034).fract() * 89.0;
            let p = (i as f64 * 0.414_213_5).fract() * 360.0;
            let (u, v) = ((i % 12) as f32 / 12.0 + 0.04, (i % 8) as f32 / 8.0 + 0.06);
            let a = raw
                .evaluate(u, v, dir(t, p), [0.0, 0.0, 1.0], Interpolation::Bilinear)
                .unwrap();
            let b = m
                .evaluate(u, v, dir(t, p), [0.0, 0.0, 1.0], Interpolation::Bilinear)
                .unwrap();
            for c in 0..3 {
                worst = worst.max((a[c] - b[c]).abs());
            }
        }
        assert!(worst < tol, "{}: max error {worst}", r.name());
        // And back to raw layers: every layer close to the source's.
        let back = dir_.path().join(format!("{}-back.abtf", r.name()));
        convert_to(&path, &back, Representation::Raw(TexelFormat::Rgba16Float));
        let back = MaterialFile::open(&back).unwrap();
        assert_eq!(back.slice_count(), grid.node_count());
        for l in [0, 7, 20, grid.pole_node()] {
            let a = abtf_core::source::decode_slice(raw.file(), l, 0).unwrap();
            let b = abtf_core::source::decode_slice(&back, l, 0).unwrap();
            for (x, y) in a.texels.iter().zip(&b.texels) {
                for c in 0..3 {
                    assert!((x[c] - y[c]).abs() < tol, "layer {l}: {x:?} vs {y:?}");
                }
            }
        }
    }
}

#[test]
fn raw_representations_convert_among_themselves() {
    let dir_ = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(3, 4).unwrap();
    let src = raw_file(dir_.path(), "src", &grid, TexelFormat::Rgba16Float);
    let srgb = dir_.path().join("srgb.abtf");
    convert_to(&src, &srgb, Representation::Raw(TexelFormat::Rgba8Srgb));
    let lin = dir_.path().join("lin.abtf");
    convert_to(&srgb, &lin, Representation::Raw(TexelFormat::Rgba8Unorm));
    let (a, b) = (Material::open(&src).unwrap(), Material::open(&lin).unwrap());
    assert_eq!(b.texel_format(), TexelFormat::Rgba8Unorm);
    for l in [[0.2, 0.1, 0.9], [0.0, 0.0, 1.0], [-0.7, 0.3, 0.2]] {
        let x = a
            .evaluate(0.4, 0.4, l, [0.0, 0.0, 1.0], Interpolation::Bilinear)
            .unwrap();
        let y = b
            .evaluate(0.4, 0.4, l, [0.0, 0.0, 1.0], Interpolation::Bilinear)
            .unwrap();
        for c in 0..3 {
            assert!((x[c] - y[c]).abs() < 8e-3, "{x:?} vs {y:?}");
        }
    }
}

/// PCA → PCA keeps the source's mips (it goes through a one-mip raw intermediate), and `mips: Some(false)`
/// still drops them (issue 24: the mips were dropped).
#[test]
fn pca_to_pca_keeps_the_mips() {
    let dir_ = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(3, 4).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| layer(&grid, l))
        .collect();
    let src = dir_.path().join("mipped.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        mips: true,
        ..WriteOptions::default()
    };
    write_material(&src, grid.clone(), &layers, opts).unwrap();
    let pca8 = dir_.path().join("pca8.abtf");
    let pca4 = dir_.path().join("pca4.abtf");
    let flat = dir_.path().join("pca4-flat.abtf");
    let p = |basis| Representation::Pca {
        basis,
        coefficients: CoefficientFormat::Half,
    };
    convert_to(&src, &pca8, p(8));
    let m8 = MaterialFile::open(&pca8).unwrap();
    assert!(
        m8.mip_count() > 1,
        "raw → PCA keeps mips: {}",
        m8.mip_count()
    );
    convert_to(&pca8, &pca4, p(4));
    let m4 = MaterialFile::open(&pca4).unwrap();
    assert_eq!(
        m4.mip_count(),
        m8.mip_count(),
        "PCA → PCA keeps the source's mips"
    );
    let no_mips = ConvertOptions {
        mips: Some(false),
        ..ConvertOptions::default()
    };
    convert(&m8, &flat, p(4), &no_mips).unwrap();
    assert_eq!(
        MaterialFile::open(&flat).unwrap().mip_count(),
        1,
        "unless told not to"
    );
}

/// Rewrites chunk `tag`'s bytes with `edit` and fixes its CRC and the header CRC (the file must stay
/// self-consistent so the reader reaches the content check).
fn edit_chunk(path: &Path, tag: [u8; 4], mut edit: impl FnMut(&mut [u8])) {
    let mut b = std::fs::read(path).unwrap();
    let h = Header::parse(b[..HEADER_LEN].try_into().unwrap());
    for i in 0..h.chunk_count as usize {
        let at = HEADER_LEN + i * CHUNK_ENTRY_LEN;
        let mut c = ChunkEntry::parse(&b[at..at + CHUNK_ENTRY_LEN]);
        if c.tag == tag {
            let (o, n) = (c.offset as usize, c.length as usize);
            edit(&mut b[o..o + n]);
            c.crc32 = crc32fast::hash(&b[o..o + n]);
            b[at..at + CHUNK_ENTRY_LEN].copy_from_slice(&c.to_bytes());
        }
    }
    let table_end = HEADER_LEN + h.chunk_count as usize * CHUNK_ENTRY_LEN;
    let mut h2 = h;
    h2.header_crc32 = header_crc(
        b[..HEADER_LEN].try_into().unwrap(),
        &b[HEADER_LEN..table_end],
    );
    b[..HEADER_LEN].copy_from_slice(&h2.to_bytes());
    std::fs::write(path, b).unwrap();
}

#[test]
fn a_one_zero_reader_refuses_pca_files_as_unsupported_and_this_reader_checks_the_basis() {
    let dir_ = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(3, 4).unwrap();
    let src = raw_file(dir_.path(), "src", &grid, TexelFormat::Rgba16Float);
    for (c, code) in [
        (CoefficientFormat::Half, TEXEL_PCA_HALF),
        (CoefficientFormat::Unorm8, TEXEL_PCA_UNORM8),
    ] {
        let path = dir_.path().join(format!("{}.abtf", c.name()));
        convert_to(
            &src,
            &path,
            Representation::Pca {
                basis: 4,
                coefficients: c,
            },
        );
        let bytes = std::fs::read(&path).unwrap();
        let h = Header::parse(bytes[..HEADER_LEN].try_into().unwrap());
        assert_eq!(
            (h.version_major, h.version_minor, h.texel_format),
            (1, 1, code)
        );
        // A 1.0 reader knows texel formats 1–3 only: it stops at the code with UNSUPPORTED.
        assert!(TexelFormat::from_code(code).is_none());
        // And the PCAB chunk is required, so a reader that skipped the code check would still refuse.
        let pcab = (0..h.chunk_count as usize)
            .map(|i| ChunkEntry::parse(&bytes[HEADER_LEN + i * CHUNK_ENTRY_LEN..]))
            .find(|e| &e.tag == b"PCAB")
            .expect("a PCAB chunk");
        assert_eq!(pcab.flags & 1, 1);
    }
    // A corrupt decode table is a format error naming the chunk.
    let path = dir_.path().join("u8.abtf");
    edit_chunk(&path, *b"PCAB", |b| {
        b[24..28].copy_from_slice(&f32::NAN.to_le_bytes())
    });
    let e = MaterialFile::open(&path).unwrap_err();
    assert!(
        matches!(e, Error::Format(_)) && e.to_string().contains("PCAB"),
        "{e}"
    );
    // An unknown colour transform is UNSUPPORTED.
    let path = dir_.path().join("f16.abtf");
    edit_chunk(&path, *b"PCAB", |b| {
        b[8..12].copy_from_slice(&7u32.to_le_bytes())
    });
    let e = MaterialFile::open(&path).unwrap_err();
    assert!(matches!(e, Error::Unsupported(_)), "{e}");
}

#[test]
fn hostile_coefficients_and_basis_never_give_negative_or_nan_values() {
    let dir_ = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(3, 4).unwrap();
    let src = raw_file(dir_.path(), "src", &grid, TexelFormat::Rgba16Float);
    let path = dir_.path().join("pca.abtf");
    convert_to(
        &src,
        &path,
        Representation::Pca {
            basis: 8,
            coefficients: CoefficientFormat::Half,
        },
    );
    // Basis halves: NaN, ±∞, ±65504, denormal, −0 — in a repeating pattern over the whole texture.
    let hostile: [u16; 7] = [0x7E00, 0x7C00, 0xFC00, 0x7BFF, 0xFBFF, 0x0001, 0x8000];
    edit_chunk(&path, *b"PCAB", |b| {
        let start = 24 + 16 * 8;
        for (i, h) in b[start..].chunks_exact_mut(2).enumerate() {
            h.copy_from_slice(&hostile[i % hostile.len()].to_le_bytes());
        }
    });
    // Coefficient texels: the same pattern, with the layers' CRCs fixed.
    let m = MaterialFile::open(&path).unwrap();
    let mut b = std::fs::read(&path).unwrap();
    let mut entries = Vec::new();
    for s in 0..m.slice_count() {
        let e = m.entry(s, 0).unwrap();
        let (o, n) = (e.offset as usize, e.stored_len as usize);
        for (i, h) in b[o..o + n].chunks_exact_mut(2).enumerate() {
            h.copy_from_slice(&hostile[(i + s as usize) % hostile.len()].to_le_bytes());
        }
        entries.push((s, crc32fast::hash(&b[o..o + n])));
    }
    std::fs::write(&path, &b).unwrap();
    // Fix the layer table's CRCs (entry crc32 at byte 28 of each 32-byte entry).
    edit_chunk(&path, *b"LAYR", |t| {
        for (s, crc) in &entries {
            let at = *s as usize * 32 + 28;
            t[at..at + 4].copy_from_slice(&crc.to_le_bytes());
        }
    });
    let m = Material::open(&path).unwrap();
    let mut nonzero = 0;
    for mode in modes() {
        for (what, l) in hard_lights(&grid) {
            for i in 0..24 {
                let (u, v) = (i as f32 * 0.137, i as f32 * 0.291);
                let c = m.evaluate(u, v, l, [0.0, 0.0, 1.0], mode).unwrap();
                assert!(
                    c.iter()
                        .all(|x| x.is_finite() && *x >= 0.0 && *x <= 65504.0),
                    "{mode:?} [{what}]: {c:?}"
                );
                nonzero += c.iter().filter(|&&x| x > 0.0).count();
            }
        }
    }
    assert!(nonzero > 0, "the hostile file still evaluates to something");
    // The reconstruction used by `convert` is clamped too.
    let img = PcaImage::read(m.file()).unwrap();
    for l in 0..grid.node_count() {
        assert!(img
            .node(l)
            .texels
            .iter()
            .all(|t| t.iter().all(|x| x.is_finite() && *x >= 0.0)));
    }
}
