//! `abtf tile --method wrap` on a photo-like material: the plain repeat shows a seam, the tile does not
//! (seam visibility ≤ 1.1), every tile texel is a copy of one source texel under every light, and hard
//! inputs (one φ, a band too wide for the material, a PCA file) give correct output or a clear error;
//! `--method wang` on real photographs of textures and a synthetic grain: no seams, no repetition, only
//! measured texels; hostile Wang inputs refused clearly.

mod cli_support;

use abtf::{AngleGrid, LinearImage, MaterialFile, NodeSource, TexelFormat};
use cli_support::{fails, json, ok, s, write_rgba16f_mips};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// A `size²` crop of a real photograph (not periodic), lit differently per node: each node scales the
/// albedo by its own factor and tints it, so the layers differ but share the texture. RGBA16F, mips.
fn photo_material(dir: &Path, grid: AngleGrid, size: u32, x0: u32, y0: u32) -> PathBuf {
    photo_crop(dir, grid, "coffee.png", size, x0, y0)
}

/// [`photo_material`] of any photograph in tests/photos.
fn photo_crop(dir: &Path, grid: AngleGrid, name: &str, size: u32, x0: u32, y0: u32) -> PathBuf {
    let photo = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/photos")
        .join(name);
    let rgb = image::open(photo).unwrap().to_rgb8();
    let lin = |v: u8| (v as f32 / 255.0).powf(2.2);
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|n| {
            let k = 0.3 + 0.7 * ((n as f32 * 0.7).sin().abs());
            let tint = [1.0, 0.9 + 0.02 * n as f32 % 0.2, 0.8];
            let mut img = LinearImage::filled(size, size, [0.0; 4]);
            for y in 0..size {
                for x in 0..size {
                    let p = rgb.get_pixel(x0 + x, y0 + y).0;
                    img.texels[(y * size + x) as usize] = [
                        lin(p[0]) * k * tint[0],
                        lin(p[1]) * k * tint[1],
                        lin(p[2]) * k * tint[2],
                        1.0,
                    ];
                }
            }
            img
        })
        .collect();
    let path = dir.join(format!("{name}-{size}-{x0}-{y0}-{}.abtf", grid.phi_count()));
    write_rgba16f_mips(&path, grid, &layers);
    path
}

/// Every texel's values over all measured nodes, as bits (the pole layer is not measured: a writer
/// computes it from ring 0, FORMAT.md § 6, so the tile's is the mean of the copied texels' ring 0 at
/// stored precision).
fn lobes(file: &MaterialFile) -> Vec<Vec<u32>> {
    let src = NodeSource::new(file).unwrap();
    let measured = file.grid().measured_node_count();
    let images: Vec<LinearImage> = (0..measured).map(|n| src.node(n).unwrap()).collect();
    let texels = (file.width() * file.height()) as usize;
    (0..texels)
        .map(|i| {
            images
                .iter()
                .flat_map(|img| img.texels[i].map(f32::to_bits))
                .collect()
        })
        .collect()
}

#[test]
fn a_wrapped_photo_tiles_without_a_seam_and_every_texel_is_a_measured_one() {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(3, 4).unwrap();
    let src = photo_material(dir.path(), grid, 96, 40, 30);
    let out = dir.path().join("tile.abtf");
    let r = json(&[
        "tile",
        s(&src),
        "--out",
        s(&out),
        "--method",
        "wrap",
        "--json",
    ]);
    let plain = r["seam_visibility_plain"].as_f64().unwrap();
    let tiled = r["seam_visibility"].as_f64().unwrap();
    let rep = r["repetition"].as_f64().unwrap();
    let hex = r["repetition_stochastic"].as_f64().unwrap();
    eprintln!(
        "seam visibility: plain repeat {plain:.3}, wrapped tile {tiled:.3}; repetition {rep:.3}, \
         under hex tiling {hex:.3}"
    );
    assert!(rep > 0.999, "a wrapped tile repeats: {rep}");
    assert!(
        hex <= 0.3,
        "stochastic hex tiling breaks the repetition: {hex}"
    );
    // Hex tiling blends lobes: stated, non-zero, well below the material's own spread.
    let lobe = r["stochastic_lobe_error"].as_f64().unwrap();
    eprintln!("hex tiling lobe error {lobe:.3} of the spread");
    assert!(lobe > 0.0 && lobe < 0.8, "{lobe}");
    assert!(
        plain > 2.0,
        "a photo repeated as it is shows its borders: {plain}"
    );
    assert!(
        tiled <= 1.1,
        "the wrapped tile's borders look like any neighbours: {tiled}"
    );
    // Default band: chosen between half and twice 96 / 8 = 12 texels, the same on both axes.
    let band = r["band"][0].as_u64().unwrap() as u32;
    assert!((6..=24).contains(&band), "{r}");
    assert_eq!(r["band"][1], band);
    let side = 96 - band;
    assert_eq!(r["tile_size"], serde_json::json!([side, side]));

    let a = MaterialFile::open(&src).unwrap();
    let b = MaterialFile::open(&out).unwrap();
    assert_eq!((b.width(), b.height()), (side, side));
    assert_eq!(b.mip_count(), 32 - side.leading_zeros());
    assert_eq!(b.texel_format(), TexelFormat::Rgba16Float);
    // Angular consistency: every tile texel's response over all lights is one source texel's, exactly.
    let source: HashSet<Vec<u32>> = lobes(&a).into_iter().collect();
    let tile = lobes(&b);
    assert!(
        tile.iter().all(|l| source.contains(l)),
        "a tile texel is not a copy of any source texel"
    );
    // The physical size shrinks with the texels, and the metadata says how the tile was made.
    let mm = |f: &MaterialFile| f.metadata().size_mm;
    assert!((mm(&b)[0] - mm(&a)[0] * side as f64 / 96.0).abs() < 1e-9);
    assert_eq!(b.metadata().extra["tiling"]["method"], "wrap");
    // Every command reads it.
    ok(&["validate", s(&out)]);
    ok(&["inspect", s(&out)]);
}

#[test]
fn one_phi_a_narrow_band_and_bc_files_tile_and_bad_inputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // One rotation (φ count 1): fine.
    let one = photo_material(
        dir.path(),
        AngleGrid::new(vec![20.0, 50.0], vec![0.0]).unwrap(),
        40,
        10,
        10,
    );
    let out = dir.path().join("one.abtf");
    let r = json(&["tile", s(&one), "--out", s(&out), "--band", "2", "--json"]);
    assert_eq!(r["tile_size"], serde_json::json!([38, 38]));
    assert!(r["seam_visibility"].as_f64().unwrap() <= 1.1, "{r}");
    // A band too wide for the material, and a band below 2: clear errors, nothing written.
    let bad = dir.path().join("bad.abtf");
    let e = fails(&["tile", s(&one), "--out", s(&bad), "--band", "20"]);
    assert!(e.contains("overlap band of 20 texels"), "{e}");
    let e = fails(&["tile", s(&one), "--out", s(&bad), "--band", "1"]);
    assert!(e.contains("at least 2"), "{e}");
    assert!(!bad.exists());
    // The source's compression is kept.
    let lz4 = dir.path().join("one-lz4.abtf");
    ok(&[
        "convert",
        s(&one),
        s(&lz4),
        "--representation",
        "rgba16f",
        "--compress",
        "lz4",
    ]);
    let lz4_tile = dir.path().join("lz4-tile.abtf");
    ok(&["tile", s(&lz4), "--out", s(&lz4_tile), "--band", "3"]);
    let t = MaterialFile::open(&lz4_tile).unwrap();
    assert_eq!(
        t.entry(0, 0).unwrap().compression,
        abtf::Compression::Lz4 as u32
    );
    // BC7 blocks in, BC7 blocks out.
    let bc7 = dir.path().join("one-bc7.abtf");
    ok(&[
        "convert",
        s(&one),
        s(&bc7),
        "--representation",
        "bc7-srgb",
        "--quality",
        "fast",
    ]);
    let bc7_tile = dir.path().join("bc7-tile.abtf");
    ok(&["tile", s(&bc7), "--out", s(&bc7_tile)]);
    let t = MaterialFile::open(&bc7_tile).unwrap();
    assert_eq!(t.block_format(), Some(abtf::BlockFormat::Bc7Srgb));
    // A PCA: its coefficient slices are mapped (every tile texel keeps a source texel's coefficients,
    // so its reconstruction under every light), the basis is kept — both methods.
    let pca = dir.path().join("one-pca.abtf");
    ok(&["convert", s(&one), s(&pca), "--representation", "pca4-u8"]);
    let src_pca = MaterialFile::open(&pca).unwrap();
    let texels = |f: &MaterialFile| -> Vec<HashSet<Vec<u8>>> {
        let bpt = f.texel_format().bytes_per_texel();
        (0..f.slice_count())
            .map(|sl| {
                let b = f.read_layer_vec(sl, 0).unwrap();
                b.chunks(bpt).map(|c| c.to_vec()).collect()
            })
            .collect()
    };
    let source = texels(&src_pca);
    for (name, extra) in [("wrap", vec!["--band", "3"]), ("wang", vec!["--tile", "8"])] {
        let out = dir.path().join(format!("pca-{name}.abtf"));
        let mut args = vec!["tile", s(&pca), "--out", s(&out), "--method", name];
        args.extend(extra);
        ok(&args);
        let t = MaterialFile::open(&out).unwrap();
        assert_eq!(t.representation(), src_pca.representation(), "{name}");
        assert_eq!(t.pca(), src_pca.pca(), "{name}: the basis is kept");
        for (sl, set) in texels(&t).iter().enumerate() {
            assert!(
                set.is_subset(&source[sl]),
                "{name}: slice {sl} holds a texel not in the source"
            );
        }
        ok(&["validate", s(&out)]);
    }
    assert!(!bad.exists());
}

/// A synthetic, stationary photo-like material: a leather-like grain (value noise at three scales plus
/// seeded pores) as a height field, lit per node by its own light direction (Lambert on the height's
/// normal, a warm albedo that varies with the grain), so every layer differs and the texture is what a
/// user tiles (not one photograph's single object). RGBA16F, mips.
fn grain_material(dir: &Path, grid: AngleGrid, size: u32, seed: u64) -> PathBuf {
    let mut state = seed;
    let mut rnd = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let n = size as usize;
    let mut height = vec![0f32; n * n];
    for (cells, amp) in [(6usize, 1.0f32), (14, 0.5), (36, 0.25)] {
        let lattice: Vec<f32> = (0..(cells + 1) * (cells + 1)).map(|_| rnd()).collect();
        for y in 0..n {
            for x in 0..n {
                let (fx, fy) = (
                    x as f32 * cells as f32 / n as f32,
                    y as f32 * cells as f32 / n as f32,
                );
                let (ix, iy) = (fx as usize, fy as usize);
                let (tx, ty) = (fx - ix as f32, fy - iy as f32);
                let l = |i: usize, j: usize| lattice[j * (cells + 1) + i];
                let top = l(ix, iy + 1) + (l(ix + 1, iy + 1) - l(ix, iy + 1)) * tx;
                let bottom = l(ix, iy) + (l(ix + 1, iy) - l(ix, iy)) * tx;
                height[y * n + x] += amp * (bottom + (top - bottom) * ty);
            }
        }
    }
    for _ in 0..n * n / 40 {
        let (px, py) = (
            (rnd() * n as f32) as usize % n,
            (rnd() * n as f32) as usize % n,
        );
        height[py * n + px] -= 0.8;
    }
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|node| {
            let (t, p) = grid.node_angles(node).unwrap();
            let (t, p) = (t.to_radians(), p.to_radians());
            let light = [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()];
            let mut img = LinearImage::filled(size, size, [0.0; 4]);
            for y in 0..n {
                for x in 0..n {
                    let hgt = |i: usize, j: usize| height[j.min(n - 1) * n + i.min(n - 1)];
                    let dx = hgt(x + 1, y) - hgt(x.saturating_sub(1), y);
                    let dy = hgt(x, y + 1) - hgt(x, y.saturating_sub(1));
                    let nrm = [-dx * 4.0, -dy * 4.0, 1.0];
                    let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + 1.0).sqrt();
                    let lambert =
                        ((nrm[0] * light[0] + nrm[1] * light[1] + light[2]) / len).max(0.0);
                    let g = height[y * n + x];
                    let albedo = [0.35 + 0.1 * g, 0.18 + 0.06 * g, 0.08 + 0.02 * g];
                    img.texels[y * n + x] = [
                        albedo[0] * lambert,
                        albedo[1] * lambert,
                        albedo[2] * lambert,
                        1.0,
                    ];
                }
            }
            img
        })
        .collect();
    let path = dir.join(format!("grain-{size}-{seed}.abtf"));
    write_rgba16f_mips(&path, grid, &layers);
    path
}

/// `abtf tile --method wang --json` on `src`.
fn wang_json(src: &Path, out: &Path, seed: u32, extra: &[&str]) -> serde_json::Value {
    let seed = seed.to_string();
    let mut args = vec![
        "tile",
        s(src),
        "--out",
        s(out),
        "--method",
        "wang",
        "--seed",
        &seed,
        "--json",
    ];
    args.extend(extra);
    json(&args)
}

#[test]
fn a_wang_set_has_no_seams_no_repeats_and_only_measured_texels() {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(3, 4).unwrap();
    // A synthetic grain, two real photographs of stationary textures (gravel, grass), several search
    // seeds each: the measures hold for every one, not for one tuned case.
    let materials = [
        ("grain", grain_material(dir.path(), grid.clone(), 96, 1)),
        ("grain", grain_material(dir.path(), grid.clone(), 128, 2)),
        (
            "gravel",
            photo_crop(dir.path(), grid.clone(), "gravel.png", 128, 200, 150),
        ),
        (
            "grass",
            photo_crop(dir.path(), grid.clone(), "grass.png", 128, 30, 300),
        ),
    ];
    for (name, src) in &materials {
        let size = MaterialFile::open(src).unwrap().width();
        // wrap on the same material: seamless, and hex tiling of it does not repeat.
        let wrapped = dir.path().join(format!("wrap-{name}-{size}.abtf"));
        let r = json(&[
            "tile",
            s(src),
            "--out",
            s(&wrapped),
            "--method",
            "wrap",
            "--json",
        ]);
        let (seam, hex) = (
            r["seam_visibility"].as_f64().unwrap(),
            r["repetition_stochastic"].as_f64().unwrap(),
        );
        eprintln!(
            "{name} {size}² wrap: seam {seam:.3} (band {}), hex repetition {hex:.3}",
            r["band"][0]
        );
        assert!(
            seam <= 1.1,
            "{name}: wrap borders look like any neighbours: {seam}"
        );
        assert!(hex <= 0.3, "{name}: hex tiling does not repeat: {hex}");
        for seed in 1..=3u32 {
            let out = dir.path().join(format!("wang-{name}-{size}-{seed}.abtf"));
            let r = wang_json(src, &out, seed, &[]);
            let seam = r["seam_visibility"].as_f64().unwrap();
            let rep = r["repetition"].as_f64().unwrap();
            eprintln!(
                "{name} {size}² seed {seed}: seam {seam:.3} (plain {:.3}), repetition {rep:.3} \
                 (plain {:.3})",
                r["seam_visibility_plain"].as_f64().unwrap(),
                r["repetition_plain"].as_f64().unwrap()
            );
            assert!(
                seam <= 1.1,
                "{name}: tile borders look like any neighbours: {seam}"
            );
            assert!(rep <= 0.3, "{name}: the layout does not repeat: {rep}");
            assert!(
                r["seam_visibility_plain"].as_f64().unwrap() > 1.5,
                "{name} repeated as it is shows its borders: {r}"
            );
            assert!(r["repetition_plain"].as_f64().unwrap() > 0.999);
        }
    }
    // The photograph too (not stationary: a board and a corner), default tile a quarter of 96.
    let photo = photo_material(dir.path(), grid, 96, 40, 30);
    let out = dir.path().join("wang.abtf");
    let r = wang_json(&photo, &out, 5, &[]);
    assert!(r["seam_visibility"].as_f64().unwrap() <= 1.1, "{r}");
    assert_eq!(r["tile_size"], serde_json::json!([24, 24]));
    assert_eq!(r["tiles"], 16);
    let a = MaterialFile::open(&photo).unwrap();
    let b = MaterialFile::open(&out).unwrap();
    assert_eq!((b.width(), b.height(), b.mip_count()), (96, 96, 7));
    assert_eq!(b.version(), (1, 3));
    assert_eq!(*b.tiling(), abtf::Tiling::Wang { tile: [24, 24] });
    // The atlas is 4 tiles of the source's mm per texel.
    assert!((b.metadata().size_mm[0] - a.metadata().size_mm[0]).abs() < 1e-9);
    assert_eq!(
        b.metadata().extra["tiling"]["tile_regions"]
            .as_array()
            .unwrap()
            .len(),
        16
    );
    // Angular consistency: every texel's response over all lights is one source texel's, exactly.
    let source: HashSet<Vec<u32>> = lobes(&a).into_iter().collect();
    assert!(
        lobes(&b).iter().all(|l| source.contains(l)),
        "a Wang tile texel is not a copy of any source texel"
    );
    // The same seed gives the same file; another seed another set.
    let again = dir.path().join("again.abtf");
    wang_json(&photo, &again, 5, &[]);
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
    let other = dir.path().join("other.abtf");
    wang_json(&photo, &other, 6, &[]);
    assert_ne!(std::fs::read(&out).unwrap(), std::fs::read(&other).unwrap());
    // Every command reads it.
    ok(&["validate", s(&out)]);
    let inspect = json(&["inspect", s(&out), "--json"]);
    assert_eq!(inspect["tiling"]["method"], "wang", "{inspect}");
}

#[test]
fn wang_inputs_that_cannot_work_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::new(vec![20.0, 50.0], vec![0.0]).unwrap();
    // One φ: fine, and an explicit tile side.
    let one = photo_material(dir.path(), grid, 40, 10, 10);
    let out = dir.path().join("one.abtf");
    let r = wang_json(&one, &out, 1, &["--tile", "8"]);
    assert_eq!(r["output_size"], serde_json::json!([32, 32]));
    let bad = dir.path().join("bad.abtf");
    // A material smaller than the tile, an odd tile, too small a tile; options of the other method,
    // the 8-tile subset; a Wang atlas as input.
    for (input, extra, what) in [
        (
            &one,
            ["--tile", "48"],
            "at most the material's smaller side",
        ),
        (&one, ["--tile", "9"], "even"),
        (&one, ["--tile", "2"], "at least 4"),
        (&one, ["--band", "3"], "--band is the wrap overlap"),
        (&one, ["--tiles", "8"], "16 Wang tiles"),
        (&out, ["--seed", "1"], "already a Wang tile atlas"),
    ] {
        let mut args = vec!["tile", s(input), "--out", s(&bad), "--method", "wang"];
        args.extend(extra);
        let e = fails(&args);
        assert!(e.contains(what), "{extra:?}: {e}");
    }
    assert!(!bad.exists());
}

#[test]
fn render_draws_tiled_surfaces_and_refuses_what_cannot_be_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(2, 3).unwrap();
    let src = grain_material(dir.path(), grid, 64, 3);
    let wang = dir.path().join("wang.abtf");
    wang_json(&src, &wang, 2, &[]);
    let png = |name: &str, args: &[&str]| -> image::RgbImage {
        let out = dir.path().join(name);
        let mut a = vec![
            "render",
            args[0],
            "--light",
            "40,30",
            "--size",
            "64",
            "--out",
            s(&out),
        ];
        a.extend(&args[1..]);
        ok(&a);
        image::open(&out).unwrap().to_rgb8()
    };
    // The atlas as stored, and a 4 × 4 surface laid out from it: different pictures (the layout is not
    // the atlas), and another seed another layout.
    let atlas = png("atlas.png", &[s(&wang)]);
    let surface = png("surface.png", &[s(&wang), "--tiles", "4", "--seed", "1"]);
    let other = png("other.png", &[s(&wang), "--tiles", "4", "--seed", "2"]);
    assert_ne!(atlas, surface);
    assert_ne!(surface, other);
    // A plain material: --tiles repeats it, so a 2 × 2 surface's quadrants are the same picture
    // (64 px: 32 px per tile, texel-exact at this size).
    let plain = png("plain.png", &[s(&src), "--tiles", "2"]);
    let q = |x0: u32, y0: u32| {
        (0..32)
            .flat_map(|y| (0..32).map(move |x| (x, y)))
            .map(|(x, y)| plain.get_pixel(x0 + x, y0 + y).0)
            .collect::<Vec<_>>()
    };
    assert_eq!(q(0, 0), q(32, 32));
    // Hex tiling breaks that repetition.
    let hex = png("hex.png", &[s(&src), "--tiles", "2", "--stochastic"]);
    assert_ne!(plain, hex);
    let bad = dir.path().join("bad.png");
    let e = fails(&[
        "render",
        s(&wang),
        "--light",
        "40,30",
        "--stochastic",
        "--tiles",
        "2",
        "--out",
        s(&bad),
    ]);
    assert!(
        e.contains("Wang tile atlas") && e.contains("--stochastic"),
        "{e}"
    );
    let e = fails(&[
        "render",
        s(&src),
        "--light",
        "40,30",
        "--tiles",
        "0",
        "--out",
        s(&bad),
    ]);
    assert!(e.contains("--tiles 0"), "{e}");
    assert!(!bad.exists());
}
