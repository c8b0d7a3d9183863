//! `abtf diff`: PSNR and max abs error between two materials, per grid node and overall, and a heatmap.

use abtf::{write_material, AngleGrid, LinearImage, Metadata, TexelFormat, WriteOptions};
use std::path::Path;
use std::process::Command;

fn write(path: &Path, grid: &AngleGrid, value: impl Fn(u32, u32, u32) -> f32) {
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(8, 4, [0.0; 4]);
            for y in 0..4 {
                for x in 0..8 {
                    let v = value(l, x, y);
                    img.texels[(y * 8 + x) as usize] = [v, v * 0.5, v * 0.25, 1.0];
                }
            }
            img
        })
        .collect();
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        metadata: Metadata::default(),
        ..WriteOptions::default()
    };
    write_material(path, grid.clone(), &layers, opts).unwrap();
}

fn abtf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_abtf"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_known_offset_in_one_texel_gives_the_expected_psnr_max_abs_and_worst_node() {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::new(vec![20.0, 50.0], vec![0.0, 180.0]).unwrap();
    let (a, b) = (dir.path().join("a.abtf"), dir.path().join("b.abtf"));
    write(&a, &grid, |l, x, y| 0.25 + 0.01 * (l + x + y) as f32);
    // b differs by +0.125 (exact in binary16) in the red channel of texel (3, 1) of layer 2 only.
    write(&b, &grid, |l, x, y| {
        0.25 + 0.01 * (l + x + y) as f32 + if (l, x, y) == (2, 3, 1) { 0.125 } else { 0.0 }
    });
    let heat = dir.path().join("heat.png");
    let out = abtf(&[
        "diff",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--json",
        "--heatmap",
        heat.to_str().unwrap(),
        "-q",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The offset hits R, G (×0.5) and B (×0.25) of one texel of layer 2 — but the pole layer is the
    // mean of ring 0 (layers 0 and 1), so it is unaffected. Values are exact halves: compare exactly
    // up to half-float rounding of the stored values.
    let d = [0.125f64, 0.0625, 0.03125];
    let sq: f64 = d.iter().map(|x| x * x).sum();
    let texels = 8.0 * 4.0 * 3.0;
    let layer_mse = sq / texels;
    let all_mse = sq / (texels * 5.0);
    let close = |got: f64, want: f64| (got - want).abs() < 0.05;
    assert!(
        close(j["psnr_db"].as_f64().unwrap(), -10.0 * all_mse.log10()),
        "{j}"
    );
    assert!((j["max_abs"].as_f64().unwrap() - 0.125).abs() < 2e-3, "{j}");
    assert_eq!(j["worst_node"], 2);
    let l2 = &j["nodes"][2];
    assert!(
        close(l2["psnr_db"].as_f64().unwrap(), -10.0 * layer_mse.log10()),
        "{l2}"
    );
    assert_eq!(l2["theta_deg"], 50.0);
    assert!(
        j["nodes"][0]["psnr_db"].is_null(),
        "identical nodes have infinite PSNR (null in JSON)"
    );
    let img = image::open(&heat).unwrap().into_rgb8();
    assert_eq!(img.dimensions(), (8, 4));
    // Texel (3, 1) counted from the bottom is image row 4 − 1 − 1 = 2.
    assert!(img.get_pixel(3, 2).0[0] > 0);
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
}

#[test]
fn materials_on_different_grids_or_sizes_are_refused_with_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.abtf"), dir.path().join("b.abtf"));
    write(
        &a,
        &AngleGrid::new(vec![20.0, 50.0], vec![0.0, 180.0]).unwrap(),
        |_, _, _| 0.5,
    );
    write(
        &b,
        &AngleGrid::new(vec![20.0, 60.0], vec![0.0, 180.0]).unwrap(),
        |_, _, _| 0.5,
    );
    let out = abtf(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("different angle grids"), "{err}");
    let out = abtf(&["diff", a.to_str().unwrap(), "/nonexistent.abtf"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent.abtf"));
}
