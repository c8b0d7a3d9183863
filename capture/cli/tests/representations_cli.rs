//! One writer for every representation (issue 24): every representation × mips × compression ×
//! tiling (a plain file, and the Wang atlas `abtf tile --method wang` makes of it), written by
//! `abtf convert` / `abtf tile` from one source, round-trips through the file commands — `validate`
//! passes, `inspect` reports the representation, mips, compression and tiling asked for, `diff`
//! against the source (a plain file) or against itself converted to RGBA16F (an atlas: `convert`
//! keeps the atlas) stays within the representation's bound — and a wrapped tile of a BC file copies
//! the blocks no cut runs through.

mod cli_support;

use abtf::{AngleGrid, WriteOptions};
use abtf_testkit::materials::GroundTruth;
use cli_support::{json, ok, s};
use std::path::{Path, PathBuf};

/// Side of the source, texels (a multiple of 4: whole BC blocks).
const SIDE: u32 = 32;

/// Every representation `abtf convert` writes, with the least PSNR (dB, against the RGBA16F source,
/// over every node) its conversion keeps on this material.
const REPRESENTATIONS: [(&str, f64); 8] = [
    ("rgba16f", 60.0),
    ("rgba8", 40.0),
    ("rgba8-srgb", 40.0),
    ("bc7", 30.0),
    ("bc7-srgb", 30.0),
    ("bc6h", 20.0),
    ("pca8-f16", 25.0),
    ("pca4-u8", 20.0),
];

const COMPRESSIONS: [&str; 3] = ["none", "lz4", "zstd"];

/// The matte-fabric ground truth on a 2 × 4 grid (9 nodes: enough for the PCAs' 8 basis functions),
/// RGBA16F, with or without a mip chain.
fn source(dir: &Path, mips: bool) -> PathBuf {
    let grid = AngleGrid::uniform(2, 4).unwrap();
    let layers = GroundTruth::MatteFabric.model(SIDE).capture(&grid);
    let path = dir.join(format!("source-mips{mips}.abtf"));
    let opts = WriteOptions {
        texel_format: abtf::TexelFormat::Rgba16Float,
        mips,
        ..WriteOptions::default()
    };
    abtf::write_material(&path, grid, &layers, opts).unwrap();
    path
}

/// `inspect --json` agrees with what was asked: the representation, the mip count and the
/// compression (every blob compressed that way or, where that would not shrink it, stored raw).
/// Returns the report.
fn check_inspect(
    path: &Path,
    representation: &str,
    mips: u32,
    compression: &str,
) -> serde_json::Value {
    let r = json(&["inspect", "--json", s(path)]);
    assert_eq!(r["mip_count"], mips, "{}", path.display());
    // inspect names a PCA "pca K, F coefficients" and a raw or block format by its own name first
    // ("rgba8-srgb", "bc7 blocks (…)").
    let name = r["representation"].as_str().unwrap();
    let named = match representation
        .strip_prefix("pca")
        .and_then(|p| p.split_once('-'))
    {
        Some((k, coefficients)) => name == format!("pca {k}, {coefficients} coefficients"),
        None => name.split(' ').next() == Some(representation),
    };
    assert!(
        named,
        "{}: representation {name}, asked for {representation}",
        path.display()
    );
    let c = &r["compression"];
    let blobs = c["blobs"].as_u64().unwrap();
    let count = |k: &str| c[k].as_u64().unwrap();
    assert_eq!(count("none") + count("lz4") + count("zstd"), blobs);
    for other in COMPRESSIONS
        .iter()
        .filter(|&&k| k != compression && k != "none")
    {
        assert_eq!(count(other), 0, "{}: {other} blobs", path.display());
    }
    r
}

/// How many blobs of `path` are stored with `compression` (a blob that would not shrink is stored
/// raw, so a file may have none; the test asks that some file of each compression has some).
fn compressed_blobs(r: &serde_json::Value, compression: &str) -> u64 {
    r["compression"][compression].as_u64().unwrap()
}

/// `diff --json`'s PSNR, dB (identical files: infinite, which JSON writes as null).
fn psnr(a: &Path, b: &Path) -> f64 {
    json(&["diff", "--json", s(a), s(b)])["psnr_db"]
        .as_f64()
        .unwrap_or(f64::INFINITY)
}

fn validate(path: &Path) {
    let out = String::from_utf8(ok(&["validate", s(path)]).stdout).unwrap();
    assert!(out.starts_with("OK:"), "{}: {out}", path.display());
}

#[test]
fn every_representation_mips_compression_and_tiling_round_trips_through_the_file_commands() {
    let dir = tempfile::tempdir().unwrap();
    let sources = [false, true].map(|mips| (mips, source(dir.path(), mips)));
    // The 16 (mips, representation) cases run side by side: each is its own processes and files.
    let results: Vec<Case> = std::thread::scope(|scope| {
        let cases: Vec<_> = sources
            .iter()
            .flat_map(|(mips, src)| REPRESENTATIONS.map(|r| (*mips, src, r)))
            .map(|(mips, src, (representation, bound))| {
                let dir = dir.path();
                scope.spawn(move || round_trip(dir, src, mips, representation, bound))
            })
            .collect();
        cases.into_iter().map(|c| c.join().unwrap()).collect()
    });
    assert_eq!(
        results.iter().map(|c| c.files).sum::<usize>(),
        2 * 8 * 3 * 2
    );
    for (k, compression) in COMPRESSIONS.iter().enumerate().skip(1) {
        let blobs: u64 = results.iter().map(|c| c.compressed[k]).sum();
        assert!(blobs > 0, "no file stores any blob with {compression}");
    }
}

/// What one (mips, representation) case wrote: its files, and their blobs stored with each
/// compression it asked for (index as [`COMPRESSIONS`]).
struct Case {
    files: usize,
    compressed: [u64; 3],
}

/// One representation from one source in every compression, plain and as a Wang atlas (and, once,
/// wrapped).
fn round_trip(dir: &Path, src: &Path, mips: bool, representation: &str, bound: f64) -> Case {
    let mip_count = if mips { 6 } else { 1 }; // 32 × 32: 32 → 1
    let mut case = Case {
        files: 0,
        compressed: [0; 3],
    };
    for (k, compression) in COMPRESSIONS.iter().enumerate() {
        let name =
            |what: &str| dir.join(format!("{representation}-{compression}-{mips}{what}.abtf"));
        let out = name("");
        ok(&[
            "convert",
            s(src),
            s(&out),
            "--representation",
            representation,
            "--compress",
            compression,
        ]);
        validate(&out);
        let r = check_inspect(&out, representation, mip_count, compression);
        assert_eq!(r["tiling"]["method"], "repeat", "{}", out.display());
        case.compressed[k] += compressed_blobs(&r, compression);
        let kept = psnr(src, &out);
        assert!(
            kept >= bound,
            "{}: PSNR {kept:.1} dB < {bound}",
            out.display()
        );
        case.files += 1;

        // The Wang atlas of it: same representation, its own full mip chain, same compression.
        let atlas = name("-wang");
        let report = json(&[
            "tile",
            s(&out),
            "--out",
            s(&atlas),
            "--method",
            "wang",
            "--json",
        ]);
        validate(&atlas);
        let tile_mips = if mips { full_mips(&report) } else { 1 };
        let r = check_inspect(&atlas, representation, tile_mips, compression);
        assert_eq!(r["tiling"]["method"], "wang", "{}", atlas.display());
        check_blocks(&atlas, representation, "wang", &report, &r);
        case.compressed[k] += compressed_blobs(&r, compression);
        // Converted to RGBA16F it stays the same atlas, node for node (the pole within 40 dB: the
        // writer computes it anew from ring 0, where the atlas stored it in its own encoding). Once
        // per representation and mips: the conversion reads the atlas whatever its compression.
        if *compression == "none" {
            let back = name("-wang-rgba16f");
            ok(&[
                "convert",
                s(&atlas),
                s(&back),
                "--representation",
                "rgba16f",
            ]);
            assert_eq!(
                json(&["inspect", "--json", s(&back)])["tiling"]["method"],
                "wang"
            );
            let again = psnr(&atlas, &back);
            assert!(again >= 40.0, "{}: PSNR {again:.1} dB", back.display());
        }
        case.files += 1;

        if *compression == "none" {
            let wrapped = name("-wrap");
            let report = json(&[
                "tile",
                s(&out),
                "--out",
                s(&wrapped),
                "--method",
                "wrap",
                "--json",
            ]);
            validate(&wrapped);
            let tile_mips = if mips { full_mips(&report) } else { 1 };
            let r = check_inspect(&wrapped, representation, tile_mips, compression);
            check_blocks(&wrapped, representation, "wrap", &report, &r);
        }
    }
    case
}

/// A full mip chain's length for the tile `report` describes.
fn full_mips(report: &serde_json::Value) -> u32 {
    let size = &report["output_size"];
    let side = size[0].as_u64().unwrap().max(size[1].as_u64().unwrap());
    64 - side.leading_zeros()
}

/// A tile of a BC file says how many blocks it copied and re-encoded: together every mip-0 block of
/// every layer; a wrap (a shifted copy cut along two seams) copies most of them. Raw and PCA tiles
/// copy every texel, so they report no blocks.
fn check_blocks(
    tiled: &Path,
    representation: &str,
    method: &str,
    report: &serde_json::Value,
    r: &serde_json::Value,
) {
    let copied = report["blocks"]["copied"].as_u64().unwrap();
    let reencoded = report["blocks"]["reencoded"].as_u64().unwrap();
    if !representation.starts_with("bc") {
        assert_eq!((copied, reencoded), (0, 0), "{}", tiled.display());
        return;
    }
    let (w, h) = (r["width"].as_u64().unwrap(), r["height"].as_u64().unwrap());
    let layers = r["measured_node_count"].as_u64().unwrap();
    assert_eq!(
        copied + reencoded,
        layers * w.div_ceil(4) * h.div_ceil(4),
        "{}",
        tiled.display()
    );
    if method == "wrap" {
        assert!(
            copied > reencoded,
            "{}: {copied} blocks copied, {reencoded} re-encoded",
            tiled.display()
        );
    }
}

/// Where a wrap copies a block, the tile's block is the source's, byte for byte: "every tile texel is
/// a measured texel" holds for BC files too.
#[test]
fn a_wrapped_bc7_file_keeps_the_source_blocks_it_does_not_cut() {
    let dir = tempfile::tempdir().unwrap();
    let src = source(dir.path(), false);
    let bc7 = dir.path().join("bc7.abtf");
    ok(&["convert", s(&src), s(&bc7), "--representation", "bc7"]);
    let tiled = dir.path().join("tiled.abtf");
    let report = json(&[
        "tile",
        s(&bc7),
        "--out",
        s(&tiled),
        "--method",
        "wrap",
        "--json",
    ]);
    let (a, b) = (
        abtf::MaterialFile::open(&bc7).unwrap(),
        abtf::MaterialFile::open(&tiled).unwrap(),
    );
    let source_blocks: std::collections::HashSet<Vec<u8>> = a
        .read_stored_vec(0, 0)
        .unwrap()
        .chunks_exact(16)
        .map(<[u8]>::to_vec)
        .collect();
    let tile = b.read_stored_vec(0, 0).unwrap();
    let kept = tile
        .chunks_exact(16)
        .filter(|blk| source_blocks.contains(*blk))
        .count() as u64;
    let copied_per_layer =
        report["blocks"]["copied"].as_u64().unwrap() / a.grid().measured_node_count() as u64;
    assert!(copied_per_layer > 0);
    assert!(
        kept >= copied_per_layer,
        "{kept} of the tile's blocks are source blocks; the report says {copied_per_layer} copied"
    );
}
