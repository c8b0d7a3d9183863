//! The `abtf` binary end to end: synthesize → assemble → inspect → validate → render → contact sheet,
//! and every bad manifest exits 1 naming the row and leaves no output behind.

mod cli_support;

use cli_support::{abtf, fails, ok, s};

use abtf::{MaterialFile, TexelFormat};
use abtf_cli::contact_sheet::SheetLayout;
use std::path::{Path, PathBuf};

/// A synthetic sample: 32 px, 3 θ × 4 φ, in `dir`; returns the manifest.
fn synth(dir: &Path) -> PathBuf {
    ok(&[
        "synthesize",
        "--out",
        s(dir),
        "--size",
        "32",
        "--thetas",
        "3",
        "--phis",
        "4",
    ]);
    dir.join("frames.csv")
}

fn assembled(dir: &Path, extra: &[&str]) -> PathBuf {
    let manifest = synth(dir);
    let out = dir.join("m.abtf");
    let mut args = vec!["assemble", "--manifest", s(&manifest), "--out", s(&out)];
    args.extend_from_slice(extra);
    ok(&args);
    out
}

fn read_png(path: &Path) -> image::RgbImage {
    image::open(path).expect("a PNG").to_rgb8()
}

fn write_png(path: &Path, w: u32, h: u32, value: u8) {
    image::RgbImage::from_pixel(w, h, image::Rgb([value; 3]))
        .save(path)
        .unwrap();
}

/// Files in `dir` that an aborted assembly could have left: any .abtf or temporary file.
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".abtf") || n.contains(".partial") || n.starts_with('.'))
        .collect()
}

#[test]
fn every_texel_format_assembles_inspects_and_validates() {
    for (texel, extra, mips) in [
        ("rgba8-srgb", &[][..], 1),
        ("rgba8", &["--mips", "--compress", "lz4"][..], 6),
        ("rgba16f", &["--mips", "--compress", "zstd"][..], 6),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut args = vec!["--texel", texel];
        args.extend_from_slice(extra);
        let file = assembled(dir.path(), &args);

        let json = ok(&["inspect", s(&file), "--json"]).stdout;
        let v: serde_json::Value = serde_json::from_slice(&json).expect("inspect --json is JSON");
        assert_eq!(v["texel_format"], texel);
        assert_eq!(v["width"], 32);
        assert_eq!(v["theta_count"], 3);
        assert_eq!(v["phi_count"], 4);
        assert_eq!(v["measured_node_count"], 12);
        assert_eq!(v["node_count"], 13);
        assert_eq!(v["slice_count"], 13, "a raw file stores one layer per node");
        assert_eq!(v["pole_node"], 12);
        assert_eq!(v["representation"], texel);
        assert_eq!(v["basis_count"], 0);
        assert_eq!(v["mip_count"], mips);
        assert_eq!(v["theta_uniform"], true);
        let c = &v["compression"];
        assert_eq!(c["blobs"], 13 * mips);
        let counted = ["none", "lz4", "zstd"]
            .iter()
            .map(|k| c[k].as_u64().unwrap())
            .sum::<u64>();
        assert_eq!(counted, 13 * mips as u64);
        assert_eq!(v["metadata"]["name"], "m");
        assert_eq!(v["metadata"]["cosine_included"], true);
        assert!(v["metadata"]["software"]
            .as_str()
            .unwrap()
            .starts_with("abtf-capture "));
        assert_eq!(v["file_bytes"], std::fs::metadata(&file).unwrap().len());

        let text = String::from_utf8(ok(&["inspect", s(&file)]).stdout).unwrap();
        assert!(text.contains("13 = 3 θ × 4 φ + 1 pole node"), "{text}");
        assert!(text.contains("13 stored layers, one per node"), "{text}");

        let out = String::from_utf8(ok(&["validate", s(&file)]).stdout).unwrap();
        assert_eq!(
            out.trim(),
            format!("OK: 13 slices × {mips} mips ({texel}), 13 nodes, all checksums match")
        );
    }
}

#[test]
fn plane_and_sphere_renders_have_the_asked_size_and_light() {
    let dir = tempfile::tempdir().unwrap();
    let file = assembled(dir.path(), &["--texel", "rgba16f"]);
    let plane = dir.path().join("plane.png");
    ok(&[
        "render",
        s(&file),
        "--light",
        "45,30",
        "--size",
        "24",
        "--out",
        s(&plane),
    ]);
    let img = read_png(&plane);
    assert_eq!(img.dimensions(), (24, 24));
    assert!(img.pixels().any(|p| p.0 != [0, 0, 0]));

    let sphere = dir.path().join("sphere.png");
    ok(&[
        "render",
        s(&file),
        "--light",
        "30,60",
        "--shape",
        "sphere",
        "--size",
        "24",
        "--mode",
        "nearest",
        "--exposure",
        "2",
        "--out",
        s(&sphere),
    ]);
    let img = read_png(&sphere);
    assert_eq!(img.dimensions(), (24, 24));
    let brightness = |x, y| img.get_pixel(x, y).0.iter().map(|&c| c as u32).sum::<u32>();
    assert!(
        brightness(12, 12) > brightness(0, 0),
        "the sphere is brighter than the background"
    );
    assert!(img.pixels().any(|p| p.0.iter().any(|&c| c > 40)));

    let below = dir.path().join("below.png");
    ok(&[
        "render",
        s(&file),
        "--light",
        "120,0",
        "--size",
        "16",
        "--out",
        s(&below),
    ]);
    assert!(read_png(&below).pixels().all(|p| p.0 == [0, 0, 0]));
    assert_eq!(leftovers(dir.path()), ["m.abtf"]);
}

#[test]
fn contact_sheet_has_one_cell_per_layer_plus_the_pole_row() {
    let dir = tempfile::tempdir().unwrap();
    let file = assembled(dir.path(), &["--mips"]);
    let sheet = dir.path().join("sheet.png");
    ok(&[
        "contact-sheet",
        s(&file),
        "--out",
        s(&sheet),
        "--thumb",
        "20",
    ]);
    let grid = MaterialFile::open(&file).unwrap().grid().clone();
    let layout = SheetLayout::new(32, 32, 20, &grid);
    assert_eq!((layout.rows, layout.cols), (4, 4));
    assert_eq!(read_png(&sheet).dimensions(), layout.size());
    // Thumbnails 20 px wide, two label lines of 9 px + 2, 6 px padding.
    assert_eq!(layout.size(), (6 + 4 * (20 + 6), 6 + 4 * (20 + 20 + 6)));
}

/// A 2 θ × 2 φ capture of 8 × 8 grey PNGs in `dir/frames`; returns the manifest rows (no header).
fn small_capture(dir: &Path) -> Vec<String> {
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    let mut rows = Vec::new();
    for (t, theta) in [20, 60].iter().enumerate() {
        for (p, phi) in [0, 180].iter().enumerate() {
            let name = format!("frames/t{theta}_p{phi}.png");
            write_png(&dir.join(&name), 8, 8, (40 + 50 * t + 20 * p) as u8);
            rows.push(format!("{name},{theta},{phi}"));
        }
    }
    rows
}

/// Writes `header` + `rows` as the manifest and assembles into a separate folder; must fail.
fn assemble_fails(dir: &Path, header: &str, rows: &[String]) -> String {
    let manifest = dir.join("frames.csv");
    std::fs::write(&manifest, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let err = fails(&[
        "assemble",
        "--manifest",
        s(&manifest),
        "--out",
        s(&out_dir.join("x.abtf")),
    ]);
    assert!(
        leftovers(&out_dir).is_empty(),
        "left behind: {:?}",
        leftovers(&out_dir)
    );
    err
}

const HEADER: &str = "path,theta_deg,phi_deg";

#[test]
fn the_small_capture_itself_assembles() {
    let dir = tempfile::tempdir().unwrap();
    let rows = small_capture(dir.path());
    let manifest = dir.path().join("frames.csv");
    std::fs::write(&manifest, format!("{HEADER}\n{}\n", rows.join("\n"))).unwrap();
    let out = dir.path().join("ok.abtf");
    ok(&["assemble", "--manifest", s(&manifest), "--out", s(&out)]);
    assert_eq!(MaterialFile::open(&out).unwrap().slice_count(), 5);
}

#[test]
fn a_missing_grid_cell_names_the_rows_of_its_angles() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = small_capture(dir.path());
    rows.remove(3); // θ 60, φ 180
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(err.contains("no row for θ 60°, φ 180°"), "{err}");
    assert!(err.contains("row(s) 4"), "{err}");
}

#[test]
fn a_duplicate_cell_names_both_rows() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = small_capture(dir.path());
    rows.push(rows[1].clone());
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(err.contains("row 6:"), "{err}");
    assert!(err.contains("already given by row 3"), "{err}");
}

#[test]
fn a_size_mismatch_names_the_row_and_both_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let rows = small_capture(dir.path());
    write_png(&dir.path().join("frames/t60_p0.png"), 8, 6, 10);
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(
        err.contains("row 4: image frames/t60_p0.png is 8×6 but row 2"),
        "{err}"
    );
    assert!(err.contains("all images must be the same size"), "{err}");
}

#[test]
fn an_unreadable_or_missing_image_names_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let rows = small_capture(dir.path());
    std::fs::write(
        dir.path().join("frames/t20_p180.png"),
        b"not an image at all",
    )
    .unwrap();
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(err.contains("row 3:"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let rows = small_capture(dir.path());
    std::fs::remove_file(dir.path().join("frames/t60_p180.png")).unwrap();
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(
        err.contains("row 5: cannot read image frames/t60_p180.png"),
        "{err}"
    );
}

#[test]
fn an_image_that_breaks_while_streaming_leaves_no_partial_file() {
    // The header reads fine (so the writer has started), the pixel data is cut off.
    let dir = tempfile::tempdir().unwrap();
    let rows = small_capture(dir.path());
    let path = dir.path().join("frames/t60_p180.png");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 16]).unwrap();
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(err.contains("row 5: cannot decode image"), "{err}");
}

#[test]
fn a_bad_header_line_is_row_1() {
    let dir = tempfile::tempdir().unwrap();
    let rows = small_capture(dir.path());
    let err = assemble_fails(dir.path(), "path,theta,phi", &rows);
    assert!(err.contains("row 1:"), "{err}");
    assert!(err.contains("path,theta_deg,phi_deg"), "{err}");
}

#[test]
fn an_angle_out_of_range_or_not_a_number_names_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = small_capture(dir.path());
    rows[2] = "frames/t60_p0.png,95,0".into();
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(
        err.contains("row 4: theta_deg 95 is outside [0, 90]"),
        "{err}"
    );

    rows[2] = "frames/t60_p0.png,60,-30".into();
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(err.contains("row 4: phi_deg -30"), "{err}");

    rows[2] = "frames/t60_p0.png,sixty,0".into();
    let err = assemble_fails(dir.path(), HEADER, &rows);
    assert!(
        err.contains("row 4:") && err.contains("not a number"),
        "{err}"
    );
}

#[test]
fn a_roi_outside_the_images_is_refused_and_one_inside_crops() {
    let dir = tempfile::tempdir().unwrap();
    // One image, a horizontal ramp in red and a vertical one in green (top row = green 0).
    let img = image::RgbImage::from_fn(8, 8, |x, y| image::Rgb([x as u8 * 30, y as u8 * 30, 0]));
    img.save(dir.path().join("a.png")).unwrap();
    let manifest = dir.path().join("frames.csv");
    std::fs::write(&manifest, format!("{HEADER}\na.png,30,0\n")).unwrap();
    let out = dir.path().join("crop.abtf");
    let err = fails(&[
        "assemble",
        "--manifest",
        s(&manifest),
        "--out",
        s(&out),
        "--roi",
        "4,4,8,2",
    ]);
    assert!(err.contains("outside the 8×8 images"), "{err}");
    assert!(!out.exists());

    ok(&[
        "assemble",
        "--manifest",
        s(&manifest),
        "--out",
        s(&out),
        "--roi",
        "2,1,4,3",
        "--color",
        "linear",
        "--texel",
        "rgba16f",
        "--size-mm",
        "40,30",
    ]);
    let f = MaterialFile::open(&out).unwrap();
    assert_eq!((f.width(), f.height()), (4, 3));
    assert_eq!(f.metadata().size_mm, [40.0, 30.0]);
    let layer = f.read_layer_vec(0, 0).unwrap();
    // Stored row 0 is the bottom of the crop: image row 1 + 3 - 1 = 3; column 0 is image column 2.
    let t = TexelFormat::Rgba16Float.decode(&layer, 0);
    assert!((t[0] - 60.0 / 255.0).abs() < 1e-3, "{t:?}");
    assert!((t[1] - 90.0 / 255.0).abs() < 1e-3, "{t:?}");
}

#[test]
fn the_default_physical_size_is_100_mm_wide_with_height_by_aspect() {
    let dir = tempfile::tempdir().unwrap();
    write_png(&dir.path().join("a.png"), 8, 4, 100);
    let manifest = dir.path().join("frames.csv");
    std::fs::write(&manifest, format!("{HEADER}\na.png,30,0\n")).unwrap();
    let out = dir.path().join("wide.abtf");
    ok(&[
        "assemble",
        "--manifest",
        s(&manifest),
        "--out",
        s(&out),
        "--name",
        "Wide one",
    ]);
    let f = MaterialFile::open(&out).unwrap();
    assert_eq!(f.metadata().size_mm, [100.0, 50.0]);
    assert_eq!(f.metadata().name, "Wide one");
    assert_eq!(f.metadata().capture_date, None);
}

#[test]
fn srgb_188_decodes_to_linear_0_503_and_linear_188_to_188_over_255() {
    let dir = tempfile::tempdir().unwrap();
    write_png(&dir.path().join("g.png"), 4, 4, 188);
    let manifest = dir.path().join("frames.csv");
    std::fs::write(&manifest, format!("{HEADER}\ng.png,45,0\n")).unwrap();
    for (color, expected) in [("srgb", 0.5029f32), ("linear", 188.0 / 255.0)] {
        let out = dir.path().join(format!("{color}.abtf"));
        ok(&[
            "assemble",
            "--manifest",
            s(&manifest),
            "--out",
            s(&out),
            "--color",
            color,
            "--texel",
            "rgba16f",
        ]);
        let f = MaterialFile::open(&out).unwrap();
        let layer = f.read_layer_vec(0, 0).unwrap();
        let t = f.texel_format().decode(&layer, 0);
        for c in &t[..3] {
            assert!(
                (c - expected).abs() < 1e-3,
                "{color}: {t:?}, expected {expected}"
            );
        }
        assert_eq!(t[3], 1.0);
    }
}

#[test]
fn validate_names_the_layer_with_a_flipped_byte() {
    let dir = tempfile::tempdir().unwrap();
    let file = assembled(dir.path(), &[]);
    let offset = MaterialFile::open(&file)
        .unwrap()
        .entry(7, 0)
        .unwrap()
        .offset as usize;
    let mut bytes = std::fs::read(&file).unwrap();
    bytes[offset + 10] ^= 0x40;
    std::fs::write(&file, bytes).unwrap();
    let err = fails(&["validate", s(&file)]);
    assert!(err.contains("checksum mismatch in layer 7 mip 0"), "{err}");
}

#[test]
fn usage_errors_and_missing_files_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = abtf(&[
        "assemble",
        "--manifest",
        "x.csv",
        "--out",
        "y.abtf",
        "--texel",
        "rgb9",
    ]);
    assert_eq!(out.status.code(), Some(1));
    // The cause named once: not "cannot open X: cannot open X: No such file or directory".
    let nope = dir.path().join("nope.abtf");
    let png = dir.path().join("x.png");
    let cases: [Vec<&str>; 3] = [
        vec!["inspect", s(&nope)],
        vec!["validate", s(&nope)],
        vec!["render", s(&nope), "--light", "30,0", "--out", s(&png)],
    ];
    for args in &cases {
        let cmd = args[0];
        let err = fails(args);
        assert!(err.contains("nope.abtf"), "{cmd}: {err}");
        assert_eq!(err.matches("cannot open").count(), 1, "{cmd}: {err}");
    }
    let junk = dir.path().join("junk.abtf");
    std::fs::write(
        &junk,
        b"definitely not a material file, but long enough for a header....",
    )
    .unwrap();
    let err = fails(&[
        "render",
        s(&junk),
        "--light",
        "10,0",
        "--out",
        s(&dir.path().join("r.png")),
    ]);
    assert!(err.contains("not an ABTF file"), "{err}");
    assert!(!dir.path().join("r.png").exists());
    let err = fails(&[
        "assemble",
        "--manifest",
        s(&dir.path().join("none.csv")),
        "--out",
        s(&dir.path().join("z.abtf")),
    ]);
    assert!(err.contains("cannot read the manifest"), "{err}");
}

#[test]
fn a_sky_lights_the_render_by_the_materials_hemisphere_integral() {
    let dir = tempfile::tempdir().unwrap();
    let file = assembled(dir.path(), &["--texel", "rgba16f"]);
    // The light below the horizon: what remains is the sky, (1/π) ∫ f dω per pixel for a sky of 1.
    let out = dir.path().join("sky.png");
    ok(&[
        "render",
        s(&file),
        "--light",
        "120,0",
        "--size",
        "32",
        "--sky",
        "1,1,1",
        "--out",
        s(&out),
    ]);
    let img = read_png(&out);
    assert_eq!(img.dimensions(), (32, 32));
    let m = abtf::Material::open(&file).unwrap();
    let mut worst = 0.0f64;
    for (x, y) in [(3, 5), (16, 16), (30, 2), (8, 27)] {
        let (u, v) = ((x as f32 + 0.5) / 32.0, 1.0 - (y as f32 + 0.5) / 32.0);
        let want = abtf::sh::reference_ambient(&m, u, v, 90, 180).unwrap();
        let got = img.get_pixel(x, y).0;
        for c in 0..3 {
            let w = abtf_capture::output::srgb8(want[c] as f32, 1.0) as f64;
            worst = worst.max((got[c] as f64 - w).abs());
        }
    }
    assert!(
        worst <= 1.0,
        "sRGB codes differ by {worst} from the hemisphere integral"
    );
    // A dimmer, coloured sky scales each channel.
    let tinted = dir.path().join("tinted.png");
    ok(&[
        "render",
        s(&file),
        "--light",
        "120,0",
        "--size",
        "32",
        "--sky",
        "0.25,0.5,0",
        "--out",
        s(&tinted),
    ]);
    let t = read_png(&tinted);
    assert!(t.pixels().all(|p| p.0[2] == 0));
    assert!(t
        .pixels()
        .zip(img.pixels())
        .all(|(a, b)| a.0[0] <= b.0[0] && a.0[1] <= b.0[1]));
    let e = fails(&[
        "render",
        s(&file),
        "--light",
        "0,0",
        "--sky=-1,0,0",
        "--out",
        s(&tinted),
    ]);
    assert!(e.contains("--sky") && e.contains("[0, 1e6]"), "{e}");
}
