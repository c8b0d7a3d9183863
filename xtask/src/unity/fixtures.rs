//! Fixture files for the package's checks, and the values the Rust library itself gives on them
//! (`expected.txt`), which the mono test compares the C# bindings against.
//!
//! The C ABI test's five fixtures (xtask/src/c_abi.rs) plus `gradient.abtf`: texels that vary over
//! (u, v) and layer, a non-uniform grid, RGBA8 sRGB, mips, Zstandard — so that evaluation at different
//! texture coordinates and the angle-table path are exercised too — and `pca.abtf` / `pca-u8.abtf`,
//! PCAs (8 basis functions, RGBA16F / RGBA8 coefficients: `abtf convert --representation pca8-f16` /
//! `pca8-u8`) of a raw material whose texels vary with the node in a way no single function of (u, v)
//! does.
//!
//! Besides the raw files' answers, expected.txt holds the PCA's tables (info, decode tables, basis
//! values at named texels), Catmull-Rom taps (`abtf_lookup_wide`'s), and scene plans (`abtf_plan`'s
//! slices and remap), all computed by the Rust crate.

use abtf::analytic::AnalyticModel;
use abtf::convert::{convert, ConvertOptions};
use abtf::{
    AngleGrid, CoefficientFormat, Compression, Interpolation, LayerPlan, LinearImage, Material,
    MaterialFile, Metadata, ObserverFalloff, Representation, Scene, SceneLight, TexelFormat,
    WriteOptions,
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
    // The gradient as BC7 sRGB blocks (16 × 8 with mips to 1 × 1, zstd): what `abtf convert
    // --representation bc7-srgb` writes; C# reads its blocks and its decoded texels.
    let bc7 = dir.join("bc7.abtf");
    let opts = abtf::convert::ConvertOptions {
        compression: Some(Compression::Zstd),
        ..Default::default()
    };
    let g = abtf::MaterialFile::open(&gradient).map_err(|e| format!("{e}"))?;
    abtf::convert::convert(
        &g,
        &bc7,
        abtf::Representation::Block(abtf::BlockFormat::Bc7Srgb),
        &opts,
    )
    .map_err(|e| format!("writing {}: {e}", bc7.display()))?;
    let pca_source = dir.join("pca-source.abtf");
    let pca = dir.join("pca.abtf");
    let pca_u8 = dir.join("pca-u8.abtf");
    write_pca(&pca_source, &pca, &pca_u8)?;
    let wang = dir.join("wang.abtf");
    write_wang(&gradient, &wang)?;
    let mut text = String::new();
    expected(&c_fixtures[0], "valid", &mut text)?;
    expected(&c_fixtures[1], "lz4-mips", &mut text)?;
    expected(&gradient, "gradient", &mut text)?;
    expected(&bc7, "bc7", &mut text)?;
    expected(&pca, "pca", &mut text)?;
    pca_tables(&pca, "pca", &mut text)?;
    expected(&pca_u8, "pca-u8", &mut text)?;
    pca_tables(&pca_u8, "pca-u8", &mut text)?;
    plans(&c_fixtures[0], "valid", &mut text)?;
    plans(&gradient, "gradient", &mut text)?;
    plans(&pca, "pca", &mut text)?;
    plans(&pca_u8, "pca-u8", &mut text)?;
    let open = |p: &Path| Material::open(p).map_err(|e| format!("{}: {e}", p.display()));
    let (source, pca_m, pca_u8_m) = (open(&pca_source)?, open(&pca)?, open(&pca_u8)?);
    let gradient_m = open(&gradient)?;
    let (nodes, mid) = (
        node_directions(source.grid()),
        mid_directions(source.grid()),
    );
    let gradient_mid = mid_directions(gradient_m.grid());
    use Interpolation::{Bilinear as BL, CatmullRom as CR, Nearest as NE};
    // (test, its mode, reference, its mode, direction set): node sets against the raw source in the same
    // mode, mid sets against the file itself in Catmull-Rom.
    let src = (&source, "pca-source");
    for ((test, test_name), test_mode, (reference, reference_name), reference_mode, (set, dirs)) in [
        ((&pca_m, "pca"), BL, src, BL, ("nodes", &nodes)),
        ((&pca_u8_m, "pca-u8"), BL, src, BL, ("nodes", &nodes)),
        (src, BL, src, BL, ("nodes", &nodes)),
        (
            (&gradient_m, "gradient"),
            BL,
            (&gradient_m, "gradient"),
            CR,
            ("mid", &gradient_mid),
        ),
        (
            (&gradient_m, "gradient"),
            NE,
            (&gradient_m, "gradient"),
            CR,
            ("mid", &gradient_mid),
        ),
        (src, BL, src, CR, ("mid", &mid)),
    ] {
        accuracy(
            test,
            (test_name, test_mode),
            reference,
            (reference_name, reference_mode),
            set,
            dirs,
            &mut text,
        )?;
    }
    for (path, name) in [
        (&c_fixtures[0], "valid"),
        (&gradient, "gradient"),
        (&pca, "pca"),
    ] {
        sh_lines(path, name, &mut text)?;
    }
    // The fit job (abtf_fit_begin): an anisotropic fit of the gradient at full size and reduced to 8
    // texels, an isotropic one of the PCA through its decoder.
    fit_lines(
        &gradient,
        "gradient",
        AnalyticModel::GgxAniso,
        0,
        0,
        &mut text,
    )?;
    fit_lines(
        &gradient,
        "gradient",
        AnalyticModel::GgxAniso,
        0,
        8,
        &mut text,
    )?;
    fit_lines(&pca, "pca", AnalyticModel::Ggx, 0, 0, &mut text)?;
    for map in abtf::analytic_maps::FitMap::ALL {
        text.push_str(&format!(
            "fitmap - {} {}\n",
            map as u32,
            u32::from(map.srgb())
        ));
    }
    for k in abtf::keyword::ALL.iter().filter(|k| k.plan_bit != 0) {
        text.push_str(&format!("keyword - {} {}\n", k.plan_bit, k.name));
    }
    tiling_lines(
        &[
            (&c_fixtures[0], "valid"),
            (&gradient, "gradient"),
            (&bc7, "bc7"),
            (&pca, "pca"),
            (&wang, "wang"),
        ],
        &mut text,
    )?;
    let path = dir.join("expected.txt");
    std::fs::write(&path, text).map_err(|e| format!("writing {}: {e}", path.display()))?;
    Ok(c_fixtures)
}

/// `sh` lines: each mip's SH projection as the C ABI writes it (`abtf::sh::project` +
/// `slices_f16_bytes`): name, mip, byte count, FNV-1a of the bytes.
fn sh_lines(path: &Path, name: &str, out: &mut String) -> Result<(), String> {
    let m = Material::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    for mip in 0..m.mip_count() {
        let (_, _, texels) = abtf::sh::project(&m, mip, |_, _| {})
            .map_err(|e| format!("{}: SH projection: {e}", path.display()))?;
        let bytes = abtf::sh::slices_f16_bytes(&texels);
        out.push_str(&format!(
            "sh {name} {mip} {} {:016x}\n",
            bytes.len(),
            fnv1a64(&bytes)
        ));
    }
    Ok(())
}

/// `fit` lines: the analytic fit as `abtf_fit_begin` runs it (`abtf::fitted::fit_file`, the statistics
/// and every map's encoding): name, model asked, mip, max side, width, height, model fitted, PSNR, then
/// each map's FNV-1a in `AbtfFitMap` order.
fn fit_lines(
    path: &Path,
    name: &str,
    model: AnalyticModel,
    mip: u32,
    max_side: u32,
    out: &mut String,
) -> Result<(), String> {
    use abtf::analytic_maps::{encode, FitMap, MapScales};
    use abtf::fitted;
    let m = Material::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (fitted_as, _) = fitted::fitted_model(&m, model, &[]);
    let opts = fitted::FitFileOptions {
        mip,
        max_side,
        scratch_dir: None,
        exclude_nodes: Vec::new(),
    };
    let maps = fitted::fit_file(&m, fitted_as, &opts, &fitted::Unobserved)
        .map_err(|e| format!("{}: fit: {e}", path.display()))?;
    let stats = fitted::error_stats(&maps, m.grid().measured_node_count());
    let scales = MapScales::for_fit(&maps.texels, stats.p99);
    let code = |m: AnalyticModel| match m {
        AnalyticModel::Lambert => 0,
        AnalyticModel::Ggx => 1,
        AnalyticModel::GgxAniso => 2,
    };
    out.push_str(&format!(
        "fit {name} {} {mip} {max_side} {} {} {} {:e}",
        code(model),
        maps.width,
        maps.height,
        code(fitted_as),
        stats.psnr_db
    ));
    for map in FitMap::ALL {
        let texels = encode(map, &maps.texels, &maps.rms, &scales);
        let bytes: Vec<u8> = texels.iter().flatten().copied().collect();
        out.push_str(&format!(" {:016x}", fnv1a64(&bytes)));
    }
    out.push('\n');
    Ok(())
}

/// Samples per side of AbtfAccuracy's (u, v) grid (unity-package/Runtime/Core/AbtfAccuracy.cs).
const ACCURACY_SIDE: u32 = 16;

/// AbtfAccuracy.Direction: computed in f64 as the C# does, rounded once.
fn accuracy_direction(theta_deg: f64, phi_deg: f64) -> [f32; 3] {
    let t = theta_deg * std::f64::consts::PI / 180.0;
    let p = phi_deg * std::f64::consts::PI / 180.0;
    [
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    ]
}

/// AbtfAccuracy.NodeDirections: every ring at every azimuth, then the pole.
fn node_directions(grid: &AngleGrid) -> Vec<[f32; 3]> {
    let mut d = Vec::new();
    for &t in grid.theta_deg() {
        for &p in grid.phi_deg() {
            d.push(accuracy_direction(t as f64, p as f64));
        }
    }
    d.push([0.0, 0.0, 1.0]);
    d
}

/// AbtfAccuracy.MidDirections: half-way between neighbouring rings (and the pole and a first ring
/// above 0°) and azimuths (across the seam for the last).
fn mid_directions(grid: &AngleGrid) -> Vec<[f32; 3]> {
    let (th, ph) = (grid.theta_deg(), grid.phi_deg());
    let mut rings: Vec<f64> = Vec::new();
    if th[0] > 0.0 {
        rings.push(th[0] as f64 / 2.0);
    }
    for i in 0..th.len() - 1 {
        rings.push((th[i] as f64 + th[i + 1] as f64) / 2.0);
    }
    let mut d = Vec::new();
    for t in rings {
        for j in 0..ph.len() {
            let p = if ph.len() == 1 {
                ph[0] as f64
            } else if j + 1 < ph.len() {
                (ph[j] as f64 + ph[j + 1] as f64) / 2.0
            } else {
                (ph[j] as f64 + (ph[0] as f64 + 360.0)) / 2.0
            };
            d.push(accuracy_direction(t, p));
        }
    }
    d
}

/// An `accuracy` line: AbtfAccuracy.Compare's figures computed through the Rust API (the same samples,
/// order of summation and PSNR): test name and mode, reference name and mode, the direction set, then
/// PSNR, worst direction's PSNR, its index and the direction count.
fn accuracy(
    test: &Material,
    (test_name, test_mode): (&str, Interpolation),
    reference: &Material,
    (reference_name, reference_mode): (&str, Interpolation),
    set: &str,
    lights: &[[f32; 3]],
    out: &mut String,
) -> Result<(), String> {
    let psnr = |mse: f64| {
        if mse <= 0.0 {
            f64::INFINITY
        } else {
            -10.0 * mse.log10()
        }
    };
    let n = ACCURACY_SIDE;
    let view = [0.0, 0.0, 1.0];
    let (mut total, mut worst, mut worst_at) = (0.0f64, f64::INFINITY, 0usize);
    for (l, &light) in lights.iter().enumerate() {
        let mut sum = 0.0f64;
        for y in 0..n {
            let v = (y as f32 + 0.5) / n as f32;
            for x in 0..n {
                let u = (x as f32 + 0.5) / n as f32;
                let e = |err: abtf::Error| format!("accuracy {test_name}: {err}");
                let a = test.evaluate(u, v, light, view, test_mode).map_err(e)?;
                let b = reference
                    .evaluate(u, v, light, view, reference_mode)
                    .map_err(e)?;
                for c in 0..3 {
                    let d = a[c] as f64 - b[c] as f64;
                    sum += d * d;
                }
            }
        }
        let p = psnr(sum / (3 * n * n) as f64);
        if p < worst || l == 0 {
            worst = p;
            worst_at = l;
        }
        total += sum;
    }
    let all = psnr(total / (3.0 * (n * n) as f64 * lights.len() as f64));
    out.push_str(&format!(
        "accuracy {test_name} {} {reference_name} {} {set} {all:?} {worst:?} {worst_at} {}\n",
        test_mode as u32,
        reference_mode as u32,
        lights.len()
    ));
    Ok(())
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

/// The gradient's layers as a Wang atlas of 4 × 4 tiles of 4 × 2 texels (META tiling, format 1.3): what
/// `abtf tile --method wang` writes, for the bindings' TilingInfo.
fn write_wang(gradient: &Path, wang: &Path) -> Result<(), String> {
    let g = Material::open(gradient).map_err(|e| format!("{e}"))?;
    let src = abtf::NodeSource::new(g.file()).map_err(|e| format!("{e}"))?;
    let grid = g.grid().clone();
    let layers = (0..grid.measured_node_count())
        .map(|n| src.node(n).map_err(|e| format!("{e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let mut metadata = g.metadata().clone();
    metadata.name = "unity-wang".into();
    metadata.extra.insert(
        "tiling".into(),
        serde_json::Value::Object(abtf::Tiling::wang_meta([4, 2])),
    );
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba8Srgb,
        metadata,
        ..WriteOptions::default()
    };
    abtf::write_material(wang, grid, &layers, opts).map_err(|e| format!("writing wang: {e}"))
}

/// `tiling NAME method atlas_tiles tile_width tile_height` for each file, and `wanguv - px py seed u v`:
/// the Wang atlas uv of surface points (cell corners, a hair below a border, negative and far cells).
fn tiling_lines(files: &[(&PathBuf, &str)], out: &mut String) -> Result<(), String> {
    for (path, name) in files {
        let f = abtf::MaterialFile::open(path).map_err(|e| format!("{e}"))?;
        let (method, atlas, tile) = match f.tiling() {
            abtf::Tiling::Wang { tile } => (1, 4, *tile),
            abtf::Tiling::Repeat => (0, 1, [f.width(), f.height()]),
        };
        out.push_str(&format!(
            "tiling {name} {method} {atlas} {} {}\n",
            tile[0], tile[1]
        ));
    }
    let below = f32::from_bits(3.0f32.to_bits() - 1);
    for (i, p) in [
        [0.0f32, 0.0],
        [0.5, 0.25],
        [below, 1.0],
        [-0.25, -3.75],
        [17.5, -2.0],
        [10_000.5, 123.25],
    ]
    .iter()
    .enumerate()
    {
        for seed in [0u32, 7, 0xdead_beef] {
            let uv = abtf::tiling::wang_atlas_uv(*p, seed ^ i as u32);
            out.push_str(&format!(
                "wanguv - {:?} {:?} {} {:?} {:?}\n",
                p[0],
                p[1],
                seed ^ i as u32,
                uv[0],
                uv[1]
            ));
        }
    }
    Ok(())
}

/// A raw RGBA16F material on a grid with a θ = 0 ring (which the PCA basis folds into its pole row),
/// whose texels are smooth, non-separable functions of (u, v) and the node, and its PCA with 8 basis
/// functions in RGBA16F coefficients (as `abtf convert --representation pca8-f16` writes it) and in
/// RGBA8 ones (`pca8-u8`: the decode tables are not the identity).
fn write_pca(source: &Path, pca: &Path, pca_u8: &Path) -> Result<(), String> {
    let grid = AngleGrid::new(
        vec![0.0, 25.0, 50.0, 75.0],
        vec![0.0, 60.0, 120.0, 180.0, 240.0, 300.0],
    )
    .map_err(|e| format!("grid: {e}"))?;
    let (w, h) = (16u32, 8u32);
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|l| {
            let n = l as f32;
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for y in 0..h {
                for x in 0..w {
                    let (u, v) = (x as f32 / w as f32, y as f32 / h as f32);
                    img.texels[(y * w + x) as usize] = [
                        0.5 + 0.4 * (6.0 * u + 1.3 * n).sin() * (3.0 * v + 0.4 * n).cos(),
                        0.4 + 0.3 * (5.0 * v - 0.7 * n).sin(),
                        0.3 + 0.25 * (4.0 * (u + v) + 0.9 * n).cos(),
                        1.0,
                    ];
                }
            }
            img
        })
        .collect();
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        metadata: Metadata {
            name: "unity-pca".into(),
            size_mm: [40.0, 20.0],
            observer_falloff: ObserverFalloff {
                strength: 0.5,
                exponent: 2.0,
            },
            ..Metadata::default()
        },
        ..WriteOptions::default()
    };
    abtf::write_material(source, grid, &layers, opts)
        .map_err(|e| format!("writing {}: {e}", source.display()))?;
    let src = MaterialFile::open(source).map_err(|e| format!("{}: {e}", source.display()))?;
    for (out, coefficients) in [
        (pca, CoefficientFormat::Half),
        (pca_u8, CoefficientFormat::Unorm8),
    ] {
        let to = Representation::Pca {
            basis: 8,
            coefficients,
        };
        convert(&src, out, to, &ConvertOptions::default())
            .map_err(|e| format!("converting {} to {}: {e}", source.display(), to.name()))?;
    }
    Ok(())
}

/// The PCA's tables as the Rust crate parsed them: `pcainfo`, `pcadecode` (scale then offset),
/// `pcabasis` (the whole texture's FNV-1a) and `pcavalue` lines (basis function j at texel (row, col),
/// the f32 the Rust reconstruction uses, with the texture index the header's layout puts it at).
fn pca_tables(path: &Path, name: &str, out: &mut String) -> Result<(), String> {
    let m = Material::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let p = m
        .pca()
        .ok_or_else(|| format!("{}: not a PCA", path.display()))?;
    let t = p.texture();
    out.push_str(&format!(
        "pcainfo {name} {} {} {} {} {} {} {}\n",
        p.basis_count(),
        p.slice_count(),
        p.format().storage().code(),
        p.basis_slices(),
        p.cols(),
        p.rows(),
        t.len()
    ));
    let floats = |v: &[f32]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    out.push_str(&format!(
        "pcadecode {name} {} {} {}\n",
        p.decode_scale().len(),
        floats(p.decode_scale()),
        floats(p.decode_offset())
    ));
    out.push_str(&format!(
        "pcabasis {name} {} {:016x}\n",
        t.len(),
        fnv1a64(t)
    ));
    for j in 0..p.basis_count() {
        for row in 0..p.rows() {
            for col in 0..p.cols() {
                if (j + 2 * row + 3 * col) % 5 != 0 {
                    continue; // a spread of texels, every function, row and column among them
                }
                let index = (((j / 4) * p.rows() + row) * p.cols() + col) * 4 + j % 4;
                out.push_str(&format!(
                    "pcavalue {name} {j} {row} {col} {index} {:?}\n",
                    p.value(j, row, col)
                ));
            }
        }
    }
    Ok(())
}

/// Scenes for `plans`: (interpolation, anisotropy, observer fall-off, normal cone, surface frame (all
/// zeros: identity), lights as (kind, θ, φ, cone, direction)).
#[allow(clippy::type_complexity)]
fn scenes() -> Vec<(
    Interpolation,
    bool,
    bool,
    f32,
    [f32; 9],
    Vec<(u32, f32, f32, f32, [f32; 3])>,
)> {
    // A frame tilted 30° about u: the world light below reaches the surface off its normal.
    let (c, s) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
    let tilted = [1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c];
    let none = [0.0; 9];
    vec![
        (
            Interpolation::Bilinear,
            true,
            true,
            0.0,
            none,
            vec![(0, 30.0, 45.0, 5.0, [0.0; 3])],
        ),
        (
            Interpolation::Nearest,
            true,
            false,
            2.0,
            none,
            vec![(0, 60.0, 200.0, 10.0, [0.0; 3])],
        ),
        (
            Interpolation::CatmullRom,
            true,
            true,
            0.0,
            none,
            vec![(0, 40.0, 100.0, 3.0, [0.0; 3])],
        ),
        (
            Interpolation::Bilinear,
            false,
            true,
            0.0,
            none,
            vec![(1, 50.0, 0.0, 8.0, [0.0; 3])],
        ),
        (
            Interpolation::Bilinear,
            true,
            true,
            0.0,
            tilted,
            vec![(3, 0.0, 0.0, 4.0, [0.2, 0.3, 0.9])],
        ),
        (
            Interpolation::Bilinear,
            true,
            true,
            1.0,
            none,
            vec![
                (0, 10.0, 300.0, 6.0, [0.0; 3]),
                (1, 75.0, 0.0, 2.0, [0.0; 3]),
            ],
        ),
        (
            Interpolation::Nearest,
            true,
            true,
            0.0,
            none,
            vec![(2, 0.0, 0.0, 0.0, [0.0; 3])],
        ),
    ]
}

/// `plan` lines: the scene as the C# passes it, then what `LayerPlan::for_material` decides — the
/// counts, bytes and keywords of `AbtfPlanInfo`, the slices to load and the remap — for the scene as
/// the C ABI reads it (f32 inputs widened to f64, an all-zero frame meaning the identity).
fn plans(path: &Path, name: &str, out: &mut String) -> Result<(), String> {
    let e = |err: abtf::Error| format!("{}: {err}", path.display());
    let m = Material::open(path).map_err(e)?;
    for (mode, aniso, falloff, cone, frame, lights) in scenes() {
        let mut line = format!(
            "plan {name} {} {} {} {cone:?} {}",
            mode as u32,
            aniso as u32,
            falloff as u32,
            frame
                .iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let _ = write!(line, " {}", lights.len());
        let mut scene_lights = Vec::new();
        for &(kind, t, p, c, d) in &lights {
            let _ = write!(
                line,
                " {kind} {t:?} {p:?} {c:?} {:?} {:?} {:?}",
                d[0], d[1], d[2]
            );
            let (t, p, c) = (t as f64, p as f64, c as f64);
            scene_lights.push(match kind {
                0 => SceneLight::Key {
                    theta_deg: t,
                    phi_deg: p,
                    cone_deg: c,
                },
                1 => SceneLight::Orbit {
                    theta_deg: t,
                    cone_deg: c,
                },
                2 => SceneLight::Hemisphere,
                _ => SceneLight::World {
                    direction: d.map(f64::from),
                    cone_deg: c,
                },
            });
        }
        let f = frame.map(f64::from);
        let scene = Scene {
            lights: scene_lights,
            normal_cone_deg: cone as f64,
            interpolation: mode,
            anisotropy: aniso,
            observer_falloff: falloff,
            surface_frame: if frame.iter().all(|&x| x == 0.0) {
                Scene::default().surface_frame
            } else {
                [[f[0], f[1], f[2]], [f[3], f[4], f[5]], [f[6], f[7], f[8]]]
            },
        };
        let plan = LayerPlan::for_material(&m, &scene).map_err(e)?;
        let _ = write!(
            line,
            " {} {} {} {} {} {}",
            plan.subset.len(),
            plan.subset.slice_count(),
            plan.keywords.0,
            plan.nodes.len(),
            plan.bytes,
            plan.full_bytes
        );
        for l in plan.subset.layers() {
            let _ = write!(line, " {l}");
        }
        for r in plan.subset.remap() {
            let _ = write!(line, " {r}");
        }
        out.push_str(&line);
        out.push('\n');
    }
    Ok(())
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
            f.texel_format_code(),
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
            // As stored (a block file's blocks; otherwise the same bytes) and the format `read_layer`
            // gives.
            let stored = f.read_stored_vec(layer, mip).map_err(e)?;
            w(
                out,
                format!(
                    "stored {name} {layer} {mip} {} {:016x} {}",
                    stored.len(),
                    fnv1a64(&stored),
                    f.texel_format().code()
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
    let is_pca = m.pca().is_some();
    for mode in [
        Interpolation::Nearest,
        Interpolation::Bilinear,
        Interpolation::CatmullRom,
    ] {
        let code = mode as u32;
        for (i, l) in lights().into_iter().enumerate() {
            let view = views[i % views.len()];
            let (u, v) = uvs[i % uvs.len()];
            if mode == Interpolation::CatmullRom {
                let t = m.grid().lookup_wide(l).map_err(e)?;
                let mut line = format!(
                    "wide {name} {:?} {:?} {:?} {} {} {}",
                    l[0], l[1], l[2], t.rows, t.cols, t.pole_rows
                );
                for n in t.nodes {
                    let _ = write!(line, " {n}");
                }
                for x in t.row_weights.iter().chain(&t.col_weights) {
                    let _ = write!(line, " {x:?}");
                }
                let _ = write!(line, " {:?}", t.scale);
                w(out, line);
                evaluations(&m, name, code, u, v, l, view, &override_falloff, out).map_err(e)?;
                continue;
            }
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
            if !is_pca {
                let mut split = format!(
                    "split {name} {code} {per} {:?} {:?} {:?} {}",
                    l[0], l[1], l[2], t.count
                );
                for s in 0..4 {
                    let used = s < t.count as usize;
                    let _ = write!(split, " {}", if used { t.nodes[s] / per } else { 0 });
                }
                for s in 0..4 {
                    let used = s < t.count as usize;
                    let _ = write!(split, " {}", if used { t.nodes[s] % per } else { 0 });
                }
                for s in 0..4 {
                    let _ = write!(split, " {:?}", t.weights[s]);
                }
                w(out, split);
            }
            evaluations(&m, name, code, u, v, l, view, &override_falloff, out).map_err(e)?;
        }
    }
    Ok(())
}

/// `evaluate` (the file's fall-off) and `evaluatef` (an override) lines for one light and view.
#[allow(clippy::too_many_arguments)]
fn evaluations(
    m: &Material,
    name: &str,
    code: u32,
    u: f32,
    v: f32,
    l: [f32; 3],
    view: [f32; 3],
    falloff: &ObserverFalloff,
    out: &mut String,
) -> abtf::Result<()> {
    let mode = Interpolation::from_code(code).expect("a mode of the loop");
    let rgb = m.evaluate(u, v, l, view, mode)?;
    out.push_str(&format!(
        "evaluate {name} {code} {u:?} {v:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}\n",
        l[0], l[1], l[2], view[0], view[1], view[2], rgb[0], rgb[1], rgb[2]
    ));
    let rgb = m.evaluate_with(u, v, l, view, mode, falloff)?;
    out.push_str(&format!(
        "evaluatef {name} {code} {u:?} {v:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}\n",
        l[0],
        l[1],
        l[2],
        view[0],
        view[1],
        view[2],
        falloff.strength,
        falloff.exponent,
        rgb[0],
        rgb[1],
        rgb[2]
    ));
    Ok(())
}
