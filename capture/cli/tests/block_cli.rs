//! BC7 / BC6H files (format 1.2) through every command: `convert`, `assemble` and `process` write them;
//! `inspect`, `validate`, `diff`, `contact-sheet`, `render`, `plan` and `convert` read them (the CPU
//! reference decodes the blocks to the texels a GPU decodes them to). The photo-like material is a
//! simulated scan of a real photograph with relief (capture/tests/photos); the analytic one is the
//! brushed-metal ground truth at a size that is not a multiple of 4 (padded blocks).

mod cli_support;

use abtf::{AngleGrid, MaterialFile};
use abtf_testkit::materials::GroundTruth;
use cli_support::{fails, json, ok, s, write_rgba16f_mips};
use std::path::{Path, PathBuf};

fn text(args: &[&str]) -> String {
    String::from_utf8(ok(args).stdout).unwrap()
}

fn converted(dir: &Path, src: &Path, representation: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(format!(
        "{}-{representation}.abtf",
        src.file_stem().unwrap().to_str().unwrap()
    ));
    let mut args = vec![
        "convert",
        s(src),
        s(&out),
        "--representation",
        representation,
    ];
    args.extend_from_slice(extra);
    ok(&args);
    out
}

/// A simulated scan of coffee.png with relief (4 LEDs × 8 rotations, noise-free): the session folder;
/// its truth.abtf (144² RGBA16F) is the photo-like material.
fn photo_session(dir: &Path) -> PathBuf {
    let session = dir.join("session");
    let photo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/photos/coffee.png");
    ok(&[
        "simulate",
        "--session",
        s(&session),
        "--rotations",
        "8",
        "--leds",
        "4",
        "--size",
        "320",
        "--effects",
        "none",
        "--sample",
        s(&photo),
        "--relief",
        "3",
    ]);
    session
}

/// The brushed-metal ground truth on a 4 × 6 grid, 30 × 30 texels (not a multiple of 4) with mips,
/// RGBA16F.
fn brushed_metal(dir: &Path) -> PathBuf {
    let grid = AngleGrid::uniform(4, 6).unwrap();
    let layers = GroundTruth::BrushedMetal.model(30).capture(&grid);
    let path = dir.join("metal.abtf");
    write_rgba16f_mips(&path, grid, &layers);
    path
}

fn psnr(a: &Path, b: &Path) -> f64 {
    json(&["diff", s(a), s(b), "--json"])["psnr_db"]
        .as_f64()
        .expect("a finite PSNR")
}

#[test]
fn bc7_of_a_photo_like_material_is_at_least_38_db_and_a_quarter_of_rgba8() {
    let dir = tempfile::tempdir().unwrap();
    let truth = photo_session(dir.path()).join("truth.abtf");
    let rgba8 = converted(dir.path(), &truth, "rgba8-srgb", &[]);
    let mut figures = Vec::new();
    for (repr, floor) in [("bc7-srgb", 38.0), ("bc7", 38.0), ("bc6h", 35.0)] {
        let bc = converted(dir.path(), &truth, repr, &[]);
        let db = psnr(&bc, &truth);
        figures.push(format!("{repr} {db:.2} dB"));
        assert!(db >= floor, "{repr} of the photo-like material: {db:.2} dB");
        let f = MaterialFile::open(&bc).unwrap();
        assert_eq!(f.version(), (1, 2));
        // 16 bytes per 4 × 4 block: 1 byte a texel, a quarter of RGBA8's layers (144 is a multiple of 4).
        let r = MaterialFile::open(&rgba8).unwrap();
        assert_eq!(4 * f.stored_layer_len(0).unwrap(), r.layer_len(0).unwrap());
        assert_eq!(
            f.layer_len(0).unwrap(),
            144 * 144 * f.texel_format().bytes_per_texel()
        );
    }
    // The widest search is at least as good as the fastest.
    let fast = converted(dir.path(), &truth, "bc7-srgb", &["--quality", "fast"]);
    let fast_db = psnr(&fast, &truth);
    let default_db = psnr(&converted(dir.path(), &truth, "bc7-srgb", &[]), &truth);
    assert!(
        fast_db <= default_db + 0.05,
        "fast {fast_db} vs default {default_db}"
    );
    eprintln!(
        "coffee 144², 4 × 8: {}; bc7-srgb fast {fast_db:.2} dB; rgba8-srgb {:.2} dB",
        figures.join(", "),
        psnr(&rgba8, &truth)
    );
}

#[test]
fn every_command_reads_block_files_of_any_size() {
    let dir = tempfile::tempdir().unwrap();
    let metal = brushed_metal(dir.path());
    for (repr, decoded) in [
        ("bc7-srgb", "rgba8-srgb"),
        ("bc7", "rgba8"),
        ("bc6h", "rgba16f"),
    ] {
        let bc = converted(dir.path(), &metal, repr, &[]);
        // inspect names the blocks and what they decode to.
        let v = json(&["inspect", s(&bc), "--json"]);
        assert_eq!(v["version"], "1.2");
        assert_eq!(v["texel_format"], repr);
        assert_eq!(
            v["representation"],
            format!("{repr} blocks (4 × 4, decode to {decoded})")
        );
        assert_eq!(v["mip_count"], 5, "30 → 15 → 7 → 3 → 1");
        assert!(text(&["inspect", s(&bc)]).contains(&format!("{repr} blocks")));
        // validate reads every block of every mip, down to 1 × 1.
        assert_eq!(
            text(&["validate", s(&bc)]).trim(),
            format!(
                "OK: 25 slices × 5 mips ({repr} blocks (4 × 4, decode to {decoded})), 25 nodes, \
                 all checksums match"
            )
        );
        // diff decodes: the conversion's real error, close but not exact; a file against itself is.
        let db = psnr(&bc, &metal);
        assert!(db > 28.0 && db.is_finite(), "{repr} vs its source: {db} dB");
        assert!(json(&["diff", s(&bc), s(&bc), "--json"])["psnr_db"].is_null());
        // contact sheet and render show the decoded texels (pictures close to the source's).
        for (what, args) in [
            ("sheet", vec!["contact-sheet", "--thumb", "16"]),
            ("render", vec!["render", "--light", "40,30", "--size", "32"]),
        ] {
            let (a, b) = (
                dir.path().join(format!("{repr}-{what}-src.png")),
                dir.path().join(format!("{repr}-{what}-bc.png")),
            );
            for (file, out) in [(&metal, &a), (&bc, &b)] {
                let mut full = vec![args[0], s(file), "--out", s(out)];
                full.extend_from_slice(&args[1..]);
                ok(&full);
            }
            let d = mean_abs(&a, &b);
            assert!(d < 4.0, "{repr} {what}: pictures differ by {d} on average");
        }
        // plan: a block file is raw layers; node i is stored layer i.
        let spec = "key:theta=30,phi=45,cone=5";
        let p = json(&["plan", s(&bc), "--scene", spec, "--json"]);
        let raw = json(&["plan", s(&metal), "--scene", spec, "--json"]);
        assert_eq!(p["slices"], raw["slices"]);
        assert_eq!(p["loads_every_slice"], false);
        // convert from blocks: back to texels (the decoded blocks; only the pole node, recomputed as
        // ring 0's mean, differs) and to a PCA.
        let back = converted(dir.path(), &bc, "rgba16f", &[]);
        let nodes = json(&["diff", s(&back), s(&bc), "--json"])["nodes"].clone();
        for n in nodes.as_array().unwrap().iter().take(24) {
            assert!(
                n["psnr_db"].is_null() || n["psnr_db"].as_f64().unwrap() > 45.0,
                "{n}"
            );
        }
        let pca = converted(dir.path(), &bc, "pca8-f16", &[]);
        assert!(psnr(&pca, &bc) > 25.0);
    }
}

#[test]
fn assemble_and_process_write_block_files() {
    let dir = tempfile::tempdir().unwrap();
    // assemble: the synthetic board, 32 px, BC7 sRGB with mips.
    ok(&[
        "synthesize",
        "--out",
        s(&dir.path().join("syn")),
        "--size",
        "32",
        "--thetas",
        "3",
        "--phis",
        "4",
    ]);
    let assembled = dir.path().join("assembled.abtf");
    ok(&[
        "assemble",
        "--manifest",
        s(&dir.path().join("syn/frames.csv")),
        "--out",
        s(&assembled),
        "--texel",
        "bc7-srgb",
        "--quality",
        "fast",
        "--mips",
    ]);
    let plain = dir.path().join("plain.abtf");
    ok(&[
        "assemble",
        "--manifest",
        s(&dir.path().join("syn/frames.csv")),
        "--out",
        s(&plain),
    ]);
    let f = MaterialFile::open(&assembled).unwrap();
    assert_eq!(f.block_format(), Some(abtf::BlockFormat::Bc7Srgb));
    assert_eq!(f.mip_count(), 6);
    assert!(psnr(&assembled, &plain) > 30.0);
    // process: the photo session straight to BC6H.
    let session = photo_session(dir.path());
    let processed = dir.path().join("processed.abtf");
    ok(&[
        "process",
        s(&session),
        "--out",
        s(&processed),
        "--texel",
        "bc6h",
    ]);
    let f = MaterialFile::open(&processed).unwrap();
    assert_eq!(f.block_format(), Some(abtf::BlockFormat::Bc6hUfloat));
    let db = psnr(&processed, &session.join("truth.abtf"));
    assert!(db > 30.0, "processed to BC6H vs the truth: {db} dB");
}

#[test]
fn bad_block_arguments_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let metal = brushed_metal(dir.path());
    let out = dir.path().join("x.abtf");
    let e = fails(&["convert", s(&metal), s(&out), "--representation", "bc5"]);
    assert!(
        e.contains("unknown representation `bc5`") && e.contains("bc6h"),
        "{e}"
    );
    let e = fails(&[
        "convert",
        s(&metal),
        s(&out),
        "--representation",
        "bc7",
        "--quality",
        "best",
    ]);
    assert!(e.contains("best") && e.contains("slow"), "{e}");
    assert!(!out.exists());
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
