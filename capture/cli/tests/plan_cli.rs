//! `abtf plan` end to end: the JSON report matches the library's plan, the text report reads, bad scene
//! specs exit 1 saying what is wrong; `abtf render --mode catmull-rom` renders.

mod cli_support;

use cli_support::{abtf, ok};

use abtf::{AngleGrid, Interpolation, LayerPlan, LinearImage, Material, Scene, WriteOptions};
use std::path::{Path, PathBuf};

/// A 20 × 24 material of 4 × 4 texels.
fn material(dir: &Path) -> PathBuf {
    let grid = AngleGrid::uniform(20, 24).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| LinearImage::filled(4, 4, [(l % 7) as f32 / 7.0, 0.5, 0.25, 1.0]))
        .collect();
    let path = dir.join("rig.abtf");
    abtf::write_material(&path, grid, &layers, WriteOptions::default()).unwrap();
    path
}

#[test]
fn plan_json_is_the_librarys_plan_and_the_key_light_loads_under_5_percent() {
    let dir = tempfile::tempdir().unwrap();
    let file = material(dir.path());
    let f = file.to_str().unwrap();
    let spec = "key:theta=30,phi=45,cone=5";
    let out = ok(&["plan", f, "--scene", spec, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("plan --json is JSON");
    let m = Material::open(&file).unwrap();
    let scene = Scene {
        lights: Scene::parse_lights(spec).unwrap(),
        ..Scene::default()
    };
    let p = LayerPlan::for_material(&m, &scene).unwrap();
    assert_eq!(v["slice_count"], p.subset.len());
    assert_eq!(v["material_slice_count"], 481);
    assert_eq!(v["node_count"], p.nodes.len());
    assert_eq!(v["grid_node_count"], 481);
    assert_eq!(v["representation"], "rgba8-srgb");
    assert_eq!(v["loads_every_slice"], false);
    let nodes: Vec<u32> = serde_json::from_value(v["nodes"].clone()).unwrap();
    assert_eq!(
        nodes,
        p.subset.layers(),
        "a raw file loads the nodes' own layers"
    );
    assert_eq!(v["interpolation"], "bilinear");
    assert!(v["fraction"].as_f64().unwrap() <= 0.05);
    let slices: Vec<u32> = serde_json::from_value(v["slices"].clone()).unwrap();
    assert_eq!(slices, p.subset.layers());
    let remap: Vec<i32> = serde_json::from_value(v["remap"].clone()).unwrap();
    assert_eq!(remap, p.subset.remap());
    let kw: Vec<String> = serde_json::from_value(v["keywords"].clone()).unwrap();
    assert_eq!(
        kw,
        ["ABTF_BILINEAR", "ABTF_OBSERVER_FALLOFF", "ABTF_LAYER_REMAP"]
    );

    // Catmull-Rom, isotropic, several lights, text output.
    let out = ok(&[
        "plan",
        f,
        "--scene",
        "key:theta=30,phi=45,cone=5;orbit:theta=60",
        "--mode",
        "catmull-rom",
        "--isotropic",
        "--no-falloff",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("ABTF_CATMULL_ROM ABTF_ISOTROPIC ABTF_ADDITIONAL_LIGHTS"),
        "{text}"
    );
    assert!(text.contains("region: θ 25.00°..35.00°"), "{text}");
    let scene = Scene {
        lights: Scene::parse_lights("key:theta=30,phi=45,cone=5;orbit:theta=60").unwrap(),
        interpolation: Interpolation::CatmullRom,
        anisotropy: false,
        observer_falloff: false,
        ..Scene::default()
    };
    let p = LayerPlan::for_material(&m, &scene).unwrap();
    assert!(
        text.contains(&format!("loads {} of 481 stored layers", p.subset.len())),
        "{text}"
    );
}

#[test]
fn bad_scene_specs_exit_1_saying_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let file = material(dir.path());
    for (spec, says) in [
        ("spot:theta=1", "unknown light"),
        ("key:theta=30", "needs phi="),
        ("key:theta=120,phi=0", "[0, 90]"),
    ] {
        let out = abtf(&["plan", file.to_str().unwrap(), "--scene", spec]);
        assert_eq!(out.status.code(), Some(1), "{spec}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{spec}: {err}");
    }
}

#[test]
fn render_takes_catmull_rom() {
    let dir = tempfile::tempdir().unwrap();
    let file = material(dir.path());
    let png = dir.path().join("cr.png");
    ok(&[
        "render",
        file.to_str().unwrap(),
        "--light",
        "40,100",
        "--size",
        "16",
        "--mode",
        "catmull-rom",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(png.exists());
}
