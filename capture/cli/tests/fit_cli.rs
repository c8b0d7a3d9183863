//! `abtf fit` end to end (issue 27): a ground-truth brushed aluminium (anisotropic Ward, four tiles
//! brushed at 0°, 45°, 90°, 135°) fitted with the glTF model gives each tile's anisotropy direction
//! (across the brush, where Ward's lobe is wide), writes every map, a report and a .glb; `render --fit`
//! draws the fit from the maps close to the measured material; a one-rotation file is fitted
//! isotropic and says so; a PCA file is fitted through its decoder; bad input is refused naming the
//! problem, leaving nothing behind.

mod cli_support;

use abtf::{write_material, AngleGrid, TexelFormat, WriteOptions};
use abtf_testkit::materials::GroundTruth;
use cli_support::{fails, json, ok, s};
use std::path::{Path, PathBuf};

const SIZE: u32 = 32;

fn material(dir: &Path, truth: GroundTruth, grid: AngleGrid, name: &str) -> PathBuf {
    let path = dir.join(name);
    let layers = truth.model(SIZE).capture(&grid);
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        ..WriteOptions::default()
    };
    write_material(&path, grid, &layers, opts).unwrap();
    path
}

/// The rig's elevations thinned to 10 rings (4.5° … 85.5°), 12 azimuths.
fn grid() -> AngleGrid {
    let theta: Vec<f32> = (0..10).map(|t| 4.5 + 9.0 * t as f32).collect();
    let phi: Vec<f32> = (0..12).map(|p| 30.0 * p as f32).collect();
    AngleGrid::new(theta, phi).unwrap()
}

fn png(path: &Path) -> image::RgbImage {
    image::open(path).expect("a PNG").to_rgb8()
}

/// Directions are lines: the difference modulo 180°, degrees.
fn line_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(180.0);
    d.min(180.0 - d)
}

fn psnr(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    let mse = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| (f64::from(x) - f64::from(y)).powi(2))
        .sum::<f64>()
        / a.as_raw().len() as f64;
    10.0 * (255.0f64 * 255.0 / mse.max(1e-12)).log10()
}

#[test]
fn brushed_metal_fits_with_each_tiles_direction_and_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let m = material(
        dir.path(),
        GroundTruth::BrushedMetal,
        grid(),
        "brushed.abtf",
    );
    let out = dir.path().join("fit");
    let report = json(&["fit", s(&m), "--out", s(&out), "--json"]);
    assert_eq!(report["model"], "ggx-aniso");
    assert_eq!(report["requested_model"], "ggx-aniso");
    assert_eq!(report["directions"], 120);
    assert_eq!(
        (report["width"].as_u64(), report["height"].as_u64()),
        (Some(32), Some(32))
    );
    assert!(report["notes"].as_array().unwrap().is_empty(), "{report}");
    let psnr_db = report["residual"]["psnr_db"].as_f64().unwrap();
    assert!(psnr_db > 28.0, "{report}");
    for f in report["files"].as_array().unwrap() {
        let p = out.join(f.as_str().unwrap());
        assert!(p.is_file(), "{} missing", p.display());
    }
    // An anisotropic fit also carries HDRP Lit's Anisotropy maps; its tangent map is the
    // anisotropy map's direction (RG) with z = 0.
    let files = report["files"].to_string();
    for f in [
        "unity/hdrp_tangent.png",
        "unity/hdrp_anisotropy.png",
        "unity/hdrp_aniso_mask.png",
    ] {
        assert!(files.contains(f), "{f} not in {files}");
    }
    let tangent = image::open(out.join("unity/hdrp_tangent.png"))
        .unwrap()
        .to_rgba8();
    let direction = image::open(out.join("anisotropy.png")).unwrap().to_rgb8();
    for (t, d) in tangent.pixels().zip(direction.pixels()) {
        assert_eq!((t[0], t[1], t[2]), (d[0], d[1], 128));
    }
    // No scratch left beside the output.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".abtf-fit"))
        .collect();
    assert!(left.is_empty());

    // The anisotropy map: each tile's direction across its brush (Ward's wide axis, KHR's α_t).
    let aniso = png(&out.join("anisotropy.png"));
    // Quadrant centres in picture coordinates (row 0 at the top = the sample's +v edge) and the
    // brush angle of the tile there: bottom-left 0°, bottom-right 45°, top-left 90°, top-right 135°.
    for (x, y, brush) in [
        (8u32, 24u32, 0.0f64),
        (24, 24, 45.0),
        (8, 8, 90.0),
        (24, 8, 135.0),
    ] {
        let mut angles = Vec::new();
        for dy in 0..4 {
            for dx in 0..4 {
                let p = aniso.get_pixel(x - 2 + dx, y - 2 + dy).0;
                let c = f64::from(p[0]) / 255.0 * 2.0 - 1.0;
                let sn = f64::from(p[1]) / 255.0 * 2.0 - 1.0;
                angles.push(line_diff(sn.atan2(c).to_degrees(), brush + 90.0));
                assert!(p[2] > 100, "strength {} at ({x}, {y})", p[2]);
            }
        }
        angles.sort_by(f64::total_cmp);
        let median = angles[angles.len() / 2];
        assert!(median < 10.0, "tile brushed at {brush}°: {angles:?}");
    }
    // Near-flat normals and a dark, metallic-looking base (Ward's aluminium has little diffuse).
    let normal = png(&out.join("normal.png"));
    let n = normal.get_pixel(8, 24).0;
    assert!(n[2] > 240 && (i32::from(n[0]) - 128).abs() < 20, "{n:?}");

    // The fitted model drawn from the maps against the measured material, same light and view.
    for light in ["30,0", "30,90", "50,45"] {
        let measured = dir.path().join("measured.png");
        let fitted = dir.path().join("fitted.png");
        ok(&[
            "render",
            s(&m),
            "--light",
            light,
            "--size",
            "64",
            "--out",
            s(&measured),
        ]);
        ok(&[
            "render",
            "--fit",
            s(&out),
            "--light",
            light,
            "--size",
            "64",
            "--out",
            s(&fitted),
        ]);
        let p = psnr(&png(&measured), &png(&fitted));
        // Measured here: 26.8, 28.5 and 21.8 dB (Ward's lobe is not GGX's). A convention error
        // shows: the same fit lit from the mirror image of 50,45 gives 15.8 dB.
        assert!(
            p > 20.0,
            "light {light}: render --fit against the measured material: {p:.1} dB"
        );
        let (t, ph) = light.split_once(',').unwrap();
        let mirror = format!("{t},-{ph}");
        // (φ = 0 and 90 are their own mirror images up to the lobe's half-turn symmetry.)
        if ph == "45" {
            let w = dir.path().join("mirror.png");
            ok(&[
                "render",
                "--fit",
                s(&out),
                "--light",
                &mirror,
                "--size",
                "64",
                "--out",
                s(&w),
            ]);
            let q = psnr(&png(&measured), &png(&w));
            assert!(
                q < p - 4.0,
                "light {light}: the mirror {mirror} agrees as well ({q:.1} vs {p:.1} dB)"
            );
        }
    }

    // The .glb: a binary glTF 2.0 with the material's extensions and five embedded PNGs.
    let glb = std::fs::read(out.join("material.glb")).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes(glb[4..8].try_into().unwrap()), 2);
    assert_eq!(
        u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
        glb.len()
    );
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    assert_eq!(&glb[16..20], b"JSON");
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(
        doc["extensionsUsed"],
        serde_json::json!(["KHR_materials_specular", "KHR_materials_anisotropy"])
    );
    assert_eq!(doc["images"].as_array().unwrap().len(), 5);
    assert_eq!(doc["meshes"].as_array().unwrap().len(), 2);
    let ext = &doc["materials"][0]["extensions"];
    assert_eq!(ext["KHR_materials_anisotropy"]["anisotropyStrength"], 1.0);
    let f = report["specular_color_factor"].as_f64().unwrap();
    assert_eq!(
        ext["KHR_materials_specular"]["specularColorFactor"][0]
            .as_f64()
            .unwrap(),
        f
    );

    // A second fit into the same folder replaces the files.
    let again = json(&["fit", s(&m), "--out", s(&out), "--model", "ggx", "--json"]);
    assert_eq!(again["model"], "ggx");
    let doc2 = std::fs::read(out.join("material.glb")).unwrap();
    assert_ne!(doc2, glb);

    // --max-side fits a box-filtered copy (the Unity importer's Fit resolution): the least integer
    // factor that brings 32 to at most 12 texels is 3, which gives ceil(32 / 3) = 11.
    let small = json(&["fit", s(&m), "--out", s(&out), "--max-side", "12", "--json"]);
    assert_eq!(
        (small["width"].as_u64(), small["height"].as_u64()),
        (Some(11), Some(11)),
        "{small}"
    );
    let base = png(&out.join("base_color.png"));
    assert_eq!(base.dimensions(), (11, 11));
}

#[test]
fn a_one_rotation_file_is_fitted_isotropic_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let g = AngleGrid::new((0..10).map(|t| 4.5 + 9.0 * t as f32).collect(), vec![0.0]).unwrap();
    let m = material(dir.path(), GroundTruth::CoatedPaint, g, "one.abtf");
    let out = dir.path().join("fit");
    let report = json(&["fit", s(&m), "--out", s(&out), "--json"]);
    assert_eq!(report["requested_model"], "ggx-aniso");
    assert_eq!(report["model"], "ggx");
    assert!(
        !report["files"].to_string().contains("hdrp_tangent"),
        "an isotropic fit has no HDRP anisotropy maps: {report}"
    );
    let notes = report["notes"].to_string();
    assert!(
        notes.contains("one rotation") && notes.contains("isotropic"),
        "{notes}"
    );
    // No anisotropy in the .glb.
    let glb = std::fs::read(out.join("material.glb")).unwrap();
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(
        doc["extensionsUsed"],
        serde_json::json!(["KHR_materials_specular"])
    );
    // The text report says it too.
    let text = String::from_utf8(ok(&["fit", s(&m), "--out", s(&out)]).stdout).unwrap();
    assert!(text.contains("note: the file has one rotation"), "{text}");
}

#[test]
fn a_pca_file_is_fitted_through_its_decoder() {
    let dir = tempfile::tempdir().unwrap();
    let m = material(dir.path(), GroundTruth::MatteFabric, grid(), "fabric.abtf");
    let pca = dir.path().join("fabric-pca.abtf");
    ok(&["convert", "--representation", "pca8-f16", s(&m), s(&pca)]);
    let raw = json(&[
        "fit",
        s(&m),
        "--out",
        s(&dir.path().join("a")),
        "--model",
        "lambert",
        "--json",
    ]);
    let from_pca = json(&[
        "fit",
        s(&pca),
        "--out",
        s(&dir.path().join("b")),
        "--model",
        "lambert",
        "--json",
    ]);
    assert!(
        from_pca["notes"].to_string().contains("decoder"),
        "{from_pca}"
    );
    assert_eq!(from_pca["representation"], "pca8-f16");
    // The fabric is nearly Lambertian: both fits are close, the PCA's a little worse at most.
    let (a, b) = (
        raw["residual"]["psnr_db"].as_f64().unwrap(),
        from_pca["residual"]["psnr_db"].as_f64().unwrap(),
    );
    assert!(a > 20.0 && b > 20.0 && (a - b).abs() < 6.0, "{a} vs {b}");
    let ba = png(&dir.path().join("a/base_color.png"));
    let bb = png(&dir.path().join("b/base_color.png"));
    assert!(psnr(&ba, &bb) > 30.0);
}

#[test]
fn bad_input_is_refused_naming_the_problem_and_nothing_is_left_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fit");
    let err = fails(&["fit", s(&dir.path().join("missing.abtf")), "--out", s(&out)]);
    assert!(
        err.contains("cannot open") && err.contains("missing.abtf"),
        "{err}"
    );
    let junk = dir.path().join("junk.abtf");
    std::fs::write(&junk, b"not a material").unwrap();
    let err = fails(&["fit", s(&junk), "--out", s(&out)]);
    assert!(err.contains("junk.abtf"), "{err}");
    let m = material(dir.path(), GroundTruth::MatteFabric, grid(), "m.abtf");
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let err = fails(&["fit", s(&m), "--out", s(&file)]);
    assert!(err.contains("is a file"), "{err}");
    assert!(!out.exists());
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| !n.starts_with(".abtf-fit") && !n.starts_with(".tmp")),
        "{names:?}"
    );
    // render --fit of a folder that is not a fit.
    let err = fails(&[
        "render",
        "--fit",
        s(dir.path()),
        "--light",
        "30,0",
        "--out",
        s(&dir.path().join("r.png")),
    ]);
    assert!(err.contains("fit.json"), "{err}");
}
