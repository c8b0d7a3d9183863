//! Fixture files for the package's checks, and the values the Rust library itself gives on them
//! (`expected.txt`), which the mono test compares the C# bindings against.
//!
//! The C ABI test's five fixtures (xtask/src/c_abi.rs) plus `gradient.abtf`: texels that vary over
//! (u, v) and layer, a non-uniform grid, RGBA8 sRGB, mips, Zstandard — so that evaluation at different
//! texture coordinates and the angle-table path are exercised too.

use abtf::{
    AngleGrid, Compression, Interpolation, LinearImage, Material, Metadata, ObserverFalloff,
    TexelFormat, WriteOptions,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Layers per array used for the split checks (the fixture has 10 layers: arrays of 4, 4, 2).
const SPLIT_LAYERS: u32 = 4;

/// Writes the fixtures and `expected.txt` into `dir`; returns the C test's five fixture paths.
pub fn write(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let c_fixtures = crate::c_abi::write_fixtures(dir)?;
    let gradient = dir.join("gradient.abtf");
    write_gradient(&gradient)?;
    let mut text = String::new();
    expected(&c_fixtures[0], "valid", &mut text)?;
    expected(&c_fixtures[1], "lz4-mips", &mut text)?;
    expected(&gradient, "gradient", &mut text)?;
    let path = dir.join("expected.txt");
    std::fs::write(&path, text).map_err(|e| format!("writing {}: {e}", path.display()))?;
    Ok(c_fixtures)
}

fn write_gradient(path: &Path) -> Result<(), String> {
    let grid = AngleGrid::new(vec![10.0, 35.0, 70.0], vec![0.0, 90.0, 180.0, 300.0])
        .map_err(|e| format!("grid: {e}"))?;
    let (w, h) = (16u32, 8u32);
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for y in 0..h {
                for x in 0..w {
                    img.texels[(y * w + x) as usize] = [
                        (x as f32 + 0.5) / w as f32,
                        (y as f32 + 0.5) / h as f32,
                        (l as f32 + 1.0) / 13.0,
                        1.0,
                    ];
                }
            }
            img
        })
        .collect();
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba8Srgb,
        mips: true,
        compression: Compression::Zstd,
        metadata: Metadata {
            name: "unity-gradient".into(),
            size_mm: [64.0, 32.0],
            observer_falloff: ObserverFalloff {
                strength: 0.25,
                exponent: 1.5,
            },
            ..Metadata::default()
        },
        ..WriteOptions::default()
    };
    abtf::write_material(path, grid, &layers, opts).map_err(|e| format!("writing gradient: {e}"))
}

/// A unit direction from (θ, φ) in degrees, as the C test builds them.
fn direction(theta: f64, phi: f64) -> [f32; 3] {
    let (t, p) = (theta.to_radians(), phi.to_radians());
    [
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    ]
}

/// Light directions: on and between nodes, the pole, the φ seam, grazing, below the horizon, odd
/// lengths, and a seeded scatter.
fn lights() -> Vec<[f32; 3]> {
    let mut v: Vec<[f32; 3]> = [
        (0.0, 0.0),
        (0.0001, 77.0),
        (5.0, 10.0),
        (30.0, 120.0),
        (40.0, 150.0),
        (45.0, 359.9),
        (60.0, 0.0),
        (62.0, 245.0),
        (75.0, 300.0),
        (89.9, 200.0),
    ]
    .iter()
    .map(|&(t, p)| direction(t, p))
    .collect();
    v.push([0.3, -0.2, -0.5]); // below the horizon: no taps, black
    v.push([30.0, 40.0, 50.0]); // not unit length
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..24 {
        let (t, p) = (next() * 90.0, next() * 360.0);
        v.push(direction(t, p));
    }
    v
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

fn expected(path: &Path, name: &str, out: &mut String) -> Result<(), String> {
    let e = |err: abtf::Error| format!("{}: {err}", path.display());
    let m = Material::open(path).map_err(e)?;
    let f = m.file();
    let grid = f.grid();
    let md = f.metadata();
    let w = |out: &mut String, s: String| {
        out.push_str(&s);
        out.push('\n');
    };
    let layer_bytes = f.layer_len(0).map_err(e)?;
    let all_mips: usize = (0..f.mip_count())
        .map(|mip| f.layer_len(mip))
        .sum::<Result<usize, _>>()
        .map_err(e)?;
    w(
        out,
        format!(
            "info {name} {} {} {} {} {} {} {} {} {} {} {} {} {:?} {:?} {:?} {:?}",
            f.width(),
            f.height(),
            grid.theta_count(),
            grid.phi_count(),
            f.slice_count(),
            f.mip_count(),
            f.texel_format().code(),
            f.texel_format().bytes_per_texel(),
            grid.pole_node(),
            md.cosine_included as u32,
            layer_bytes,
            all_mips,
            md.size_mm[0] as f32,
            md.size_mm[1] as f32,
            md.observer_falloff.strength,
            md.observer_falloff.exponent,
        ),
    );
    let list = |v: &[f32]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    w(out, format!("theta {name} {}", list(grid.theta_deg())));
    w(out, format!("phi {name} {}", list(grid.phi_deg())));
    w(out, format!("name {name} {}", md.name));
    for mip in 0..f.mip_count() {
        for layer in 0..f.slice_count() {
            let bytes = f.read_layer_vec(layer, mip).map_err(e)?;
            w(
                out,
                format!(
                    "layer {name} {layer} {mip} {} {:016x}",
                    bytes.len(),
                    fnv1a64(&bytes)
                ),
            );
        }
    }
    let per = SPLIT_LAYERS;
    let arrays = f.slice_count().div_ceil(per);
    let last = f.slice_count() - (arrays - 1) * per;
    w(
        out,
        format!("arraysplit {name} {per} {per} {arrays} {last}"),
    );
    let views = [
        [0.0f32, 0.0, 1.0],
        direction(60.0, 0.0),
        direction(35.0, 210.0),
    ];
    let uvs = [(0.5f32, 0.5f32), (0.1, 0.8), (-0.3, 2.7)];
    let override_falloff = ObserverFalloff {
        strength: 0.75,
        exponent: 3.0,
    };
    for mode in [Interpolation::Nearest, Interpolation::Bilinear] {
        let code = mode as u32;
        for (i, l) in lights().into_iter().enumerate() {
            let t = m.lookup(l, mode).map_err(e)?;
            let mut line = format!(
                "lookup {name} {code} {:?} {:?} {:?} {}",
                l[0], l[1], l[2], t.count
            );
            for s in 0..4 {
                let _ = write!(line, " {}", t.nodes[s]);
            }
            for s in 0..4 {
                let _ = write!(line, " {:?}", t.weights[s]);
            }
            w(out, line);
            let mut split = format!(
                "split {name} {code} {per} {:?} {:?} {:?} {}",
                l[0], l[1], l[2], t.count
            );
            for s in 0..4 {
                let _ = write!(
                    split,
                    " {}",
                    if s < t.count as usize {
                        t.nodes[s] / per
                    } else {
                        0
                    }
                );
            }
            for s in 0..4 {
                let _ = write!(
                    split,
                    " {}",
                    if s < t.count as usize {
                        t.nodes[s] % per
                    } else {
                        0
                    }
                );
            }
            for s in 0..4 {
                let _ = write!(split, " {:?}", t.weights[s]);
            }
            w(out, split);
            let view = views[i % views.len()];
            let (u, v) = uvs[i % uvs.len()];
            let rgb = m.evaluate(u, v, l, view, mode).map_err(e)?;
            w(
                out,
                format!(
                    "evaluate {name} {code} {u:?} {v:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
                    l[0], l[1], l[2], view[0], view[1], view[2], rgb[0], rgb[1], rgb[2]
                ),
            );
            let rgb = m
                .evaluate_with(u, v, l, view, mode, &override_falloff)
                .map_err(e)?;
            w(
                out,
                format!(
                    "evaluatef {name} {code} {u:?} {v:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
                    l[0],
                    l[1],
                    l[2],
                    view[0],
                    view[1],
                    view[2],
                    override_falloff.strength,
                    override_falloff.exponent,
                    rgb[0],
                    rgb[1],
                    rgb[2]
                ),
            );
        }
    }
    Ok(())
}
