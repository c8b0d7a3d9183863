//! Every file command on a PCA file: a PCA stores coefficient slices, not one layer per node, and each
//! command must work through the reconstructed nodes (abtf::NodeSource) — diff gives the conversion's
//! real PSNR, the contact sheet shows reconstructed nodes, inspect names the representation, plan says
//! that a PCA loads every slice, validate reconstructs every node.

mod cli_support;

use abtf::{AngleGrid, MaterialFile};
use abtf_testkit::materials::GroundTruth;
use cli_support::{fails, json, ok, s, write_rgba16f_mips};
use std::path::{Path, PathBuf};

/// The brushed-metal ground truth captured perfectly on the 8 × 12 grid of issue 9, 32 × 32 texels,
/// RGBA16F: the source every PCA here is converted from.
fn brushed_metal(dir: &Path) -> PathBuf {
    let grid = AngleGrid::uniform(8, 12).unwrap();
    let layers = GroundTruth::BrushedMetal.model(32).capture(&grid);
    let path = dir.join("u.abtf");
    write_rgba16f_mips(&path, grid, &layers);
    path
}

fn converted(dir: &Path, src: &Path, representation: &str) -> PathBuf {
    let out = dir.join(format!("{representation}.abtf"));
    ok(&[
        "convert",
        s(src),
        s(&out),
        "--representation",
        representation,
    ]);
    out
}

fn text(args: &[&str]) -> String {
    String::from_utf8(ok(args).stdout).unwrap()
}

#[test]
fn diff_of_a_pca16_f16_conversion_against_its_source_is_at_least_30_db_node_by_node() {
    let dir = tempfile::tempdir().unwrap();
    let u = brushed_metal(dir.path());
    let p = converted(dir.path(), &u, "pca16-f16");
    let v = json(&["diff", s(&p), s(&u), "--json"]);
    let psnr = v["psnr_db"].as_f64().unwrap();
    assert!(psnr >= 30.0, "pca16-f16 vs its source: {psnr} dB");
    assert_eq!(
        v["nodes"].as_array().unwrap().len(),
        97,
        "8 × 12 nodes + the pole"
    );
    assert_eq!(v["a_representation"], "pca 16, f16 coefficients");
    assert_eq!(v["b_representation"], "rgba16f");
    // Node by node, each reconstruction stays close to its measured image; the pole node too.
    for n in v["nodes"].as_array().unwrap() {
        let db = n["psnr_db"].as_f64().unwrap_or(f64::INFINITY);
        assert!(db >= 20.0, "{n}");
    }
    assert!(v["nodes"][96]["theta_deg"].is_null(), "node 96 is the pole");
    // Symmetric, and a PCA compared with itself is exact.
    let back = json(&["diff", s(&u), s(&p), "--json"]);
    assert!((back["psnr_db"].as_f64().unwrap() - psnr).abs() < 1e-9);
    let same = json(&["diff", s(&p), s(&p), "--json"]);
    assert!(same["psnr_db"].is_null(), "identical: infinite PSNR (null)");
    // Fewer basis functions lose more: the figure measures the reconstruction, not the slices.
    let p4 = converted(dir.path(), &u, "pca4-u8");
    let coarse = json(&["diff", s(&p4), s(&u), "--json"])["psnr_db"]
        .as_f64()
        .unwrap();
    assert!(coarse < psnr, "pca4-u8 {coarse} dB vs pca16-f16 {psnr} dB");
    eprintln!("brushed metal 8 × 12, 32 px: pca16-f16 {psnr:.2} dB, pca4-u8 {coarse:.2} dB");
    let t = text(&["diff", s(&p), s(&u)]);
    assert!(t.contains("97 nodes") && t.contains("worst nodes:"), "{t}");
}

#[test]
fn inspect_and_validate_name_the_pca_representation_and_its_slices() {
    let dir = tempfile::tempdir().unwrap();
    let u = brushed_metal(dir.path());
    for (repr, name, k, storage) in [
        ("pca16-f16", "pca 16, f16 coefficients", 16, "rgba16f"),
        ("pca8-u8", "pca 8, u8 coefficients", 8, "rgba8"),
    ] {
        let p = converted(dir.path(), &u, repr);
        let v = json(&["inspect", s(&p), "--json"]);
        assert_eq!(v["representation"], name);
        assert_eq!(v["texel_format"], storage, "the slices' storage");
        assert_eq!(v["basis_count"], k);
        assert_eq!(v["slice_count"], k / 2, "coefficient slices, not nodes");
        assert_eq!(v["node_count"], 97);
        assert_eq!(v["pole_node"], 96);
        let t = text(&["inspect", s(&p)]);
        assert!(t.contains(name), "{t}");
        assert!(t.contains("97 = 8 θ × 12 φ + 1 pole node"), "{t}");
        assert!(
            t.contains(&format!("{} coefficient slices + a basis of {k}", k / 2)),
            "{t}"
        );
        let mips = MaterialFile::open(&p).unwrap().mip_count();
        assert_eq!(
            text(&["validate", s(&p)]).trim(),
            format!(
                "OK: {} slices × {mips} mips ({name}), 97 nodes, all checksums match",
                k / 2
            )
        );
    }
}

/// Mean absolute difference of two same-sized PNGs, 0..255.
fn mean_abs(a: &Path, b: &Path) -> f64 {
    let (a, b) = (
        image::open(a).unwrap().to_rgb8(),
        image::open(b).unwrap().to_rgb8(),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| (x as i32 - y as i32).unsigned_abs() as u64)
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

#[test]
fn the_contact_sheet_and_the_render_of_a_pca_show_its_reconstructed_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let u = brushed_metal(dir.path());
    let p = converted(dir.path(), &u, "pca16-f16");
    let (sheet_u, sheet_p) = (dir.path().join("u.png"), dir.path().join("p.png"));
    ok(&[
        "contact-sheet",
        s(&u),
        "--out",
        s(&sheet_u),
        "--thumb",
        "16",
    ]);
    ok(&[
        "contact-sheet",
        s(&p),
        "--out",
        s(&sheet_p),
        "--thumb",
        "16",
    ]);
    // One thumbnail per node (8 rings + the pole row), like the source's sheet, and the same pictures
    // up to the reconstruction error: coefficient slices shown as colours would differ wildly.
    let d = mean_abs(&sheet_u, &sheet_p);
    assert!(d < 3.0, "sheets differ by {d} on average");
    let p4 = converted(dir.path(), &u, "pca4-u8");
    let sheet_p4 = dir.path().join("p4.png");
    ok(&[
        "contact-sheet",
        s(&p4),
        "--out",
        s(&sheet_p4),
        "--thumb",
        "16",
    ]);
    assert!(
        mean_abs(&sheet_u, &sheet_p4) >= d,
        "fewer functions, further off"
    );

    let (ru, rp) = (dir.path().join("ru.png"), dir.path().join("rp.png"));
    for (file, out) in [(&u, &ru), (&p, &rp)] {
        ok(&[
            "render",
            s(file),
            "--light",
            "40,30",
            "--size",
            "32",
            "--out",
            s(out),
        ]);
    }
    let d = mean_abs(&ru, &rp);
    assert!(d < 4.0, "renders differ by {d} on average");
}

#[test]
fn plan_of_a_pca_lists_nodes_and_says_every_slice_and_the_basis_load() {
    let dir = tempfile::tempdir().unwrap();
    let u = brushed_metal(dir.path());
    let p = converted(dir.path(), &u, "pca16-f16");
    let spec = "key:theta=30,phi=45,cone=5";
    let v = json(&["plan", s(&p), "--scene", spec, "--json"]);
    let raw = json(&["plan", s(&u), "--scene", spec, "--json"]);
    assert_eq!(v["loads_every_slice"], true);
    assert_eq!(v["slice_count"], 8);
    assert_eq!(v["material_slice_count"], 8);
    assert_eq!(v["slices"], serde_json::json!([0, 1, 2, 3, 4, 5, 6, 7]));
    assert_eq!(v["grid_node_count"], 97);
    // The nodes are the grid's, the same a raw file of that grid plans.
    assert_eq!(v["nodes"], raw["nodes"]);
    assert!(v["node_count"].as_u64().unwrap() < 97);
    assert_eq!(raw["slices"], raw["nodes"], "raw: node i is stored layer i");
    assert!(v["basis_bytes"].as_u64().unwrap() > 0);
    let kw: Vec<String> = serde_json::from_value(v["keywords"].clone()).unwrap();
    assert!(!kw.iter().any(|k| k == "ABTF_LAYER_REMAP"), "{kw:?}");
    let t = text(&["plan", s(&p), "--scene", spec]);
    assert!(
        t.contains("always loads all 8 coefficient slices and the basis"),
        "{t}"
    );
    assert!(
        t.contains(&format!("reads {} of 97 nodes", v["node_count"])),
        "{t}"
    );
}

#[test]
fn a_pca_file_converts_back_to_raw_layers_close_to_its_source() {
    let dir = tempfile::tempdir().unwrap();
    let u = brushed_metal(dir.path());
    let p = converted(dir.path(), &u, "pca16-f16");
    let back = converted(dir.path(), &p, "rgba16f");
    let a = json(&["diff", s(&p), s(&u), "--json"])["psnr_db"]
        .as_f64()
        .unwrap();
    let b = json(&["diff", s(&back), s(&u), "--json"])["psnr_db"]
        .as_f64()
        .unwrap();
    // The raw file holds the reconstruction (rounded to binary16): the same figure, within rounding.
    assert!((a - b).abs() < 0.5, "{a} dB vs {b} dB");
    assert!(fails(&["diff", s(&p), "/nonexistent/x.abtf"]).contains("x.abtf"));
}
