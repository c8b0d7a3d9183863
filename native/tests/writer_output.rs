//! How files are written: through one atomic writer (a symlink at the target is replaced, never
//! followed; a failure leaves no temporary file and the old file intact), and only files the reader's
//! limits accept.

use abtf_core::convert::{convert, ConvertOptions};
use abtf_core::*;
use std::path::Path;

fn grid() -> AngleGrid {
    AngleGrid::uniform(2, 3).unwrap()
}

fn layers(w: u32, h: u32) -> Vec<LinearImage> {
    (0..grid().measured_node_count())
        .map(|i| LinearImage::filled(w, h, [i as f32 / 8.0, 0.25, 0.5, 1.0]))
        .collect()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_writer_refuses_a_file_the_readers_limits_would_refuse_and_creates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.abtf");
    let limits = Limits {
        max_dimension: 16,
        ..Limits::default()
    };
    let opts = WriteOptions {
        limits,
        ..WriteOptions::default()
    };
    let e = Writer::create(&path, grid(), 17, 4, opts.clone())
        .err()
        .expect("17 > max_dimension 16");
    assert!(matches!(e, Error::Limit(_)), "{e}");
    assert!(e.to_string().contains("width 17"), "{e}");
    assert!(names(dir.path()).is_empty());

    // At the limit it writes, and the reader with the same limits reads it back.
    write_material(&path, grid(), &layers(16, 4), opts).unwrap();
    let m = MaterialFile::open_with_limits(&path, limits).unwrap();
    assert_eq!(m.width(), 16);
}

#[test]
fn a_writer_refuses_a_grid_above_the_grid_limit_and_a_reader_refuses_it_too() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.abtf");
    write_material(&path, grid(), &layers(4, 4), WriteOptions::default()).unwrap();
    let five = Limits {
        max_grid_nodes: 5,
        ..Limits::default()
    };
    let e = MaterialFile::open_with_limits(&path, five).unwrap_err();
    assert!(matches!(e, Error::Limit(_)), "{e}");
    assert!(e.to_string().contains("2 × 3 grid has 6 nodes"), "{e}");
    let opts = WriteOptions {
        limits: five,
        ..WriteOptions::default()
    };
    let e = Writer::create(dir.path().join("g2.abtf"), grid(), 4, 4, opts)
        .err()
        .expect("6 nodes > 5");
    assert!(e.to_string().contains("6 nodes"), "{e}");
}

#[test]
fn a_writer_refuses_a_total_size_the_reader_would_refuse() {
    let dir = tempfile::tempdir().unwrap();
    // 7 slices × 8×8 texels × 4 bytes = 1792 bytes decoded.
    let exact = Limits {
        max_total_bytes: 1792,
        ..Limits::default()
    };
    let opts = |limits| WriteOptions {
        limits,
        ..WriteOptions::default()
    };
    let ok = dir.path().join("ok.abtf");
    write_material(&ok, grid(), &layers(8, 8), opts(exact)).unwrap();
    MaterialFile::open_with_limits(&ok, exact).unwrap();
    let less = Limits {
        max_total_bytes: 1791,
        ..exact
    };
    assert!(matches!(
        MaterialFile::open_with_limits(&ok, less),
        Err(Error::Limit(_))
    ));
    let e = write_material(
        dir.path().join("no.abtf"),
        grid(),
        &layers(8, 8),
        opts(less),
    )
    .unwrap_err();
    assert!(matches!(e, Error::Limit(_)), "{e}");
}

#[test]
fn a_failed_write_leaves_the_old_file_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.abtf");
    write_material(&path, grid(), &layers(4, 4), WriteOptions::default()).unwrap();
    let before = std::fs::read(&path).unwrap();
    let mut w = Writer::create(&path, grid(), 4, 4, WriteOptions::default()).unwrap();
    w.push_layer(&layers(4, 4)[0]).unwrap();
    let wrong = LinearImage::filled(5, 4, [0.0; 4]);
    assert!(w.push_layer(&wrong).is_err());
    assert!(w.finish().is_err(), "1 of 6 layers");
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(names(dir.path()), ["m.abtf"]);
}

#[cfg(unix)]
#[test]
fn material_files_and_conversions_replace_a_symlink_at_the_target_instead_of_following_it() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, b"not yours").unwrap();
    let src = dir.path().join("src.abtf");
    std::os::unix::fs::symlink(&victim, &src).unwrap();
    write_material(&src, grid(), &layers(4, 4), WriteOptions::default()).unwrap();
    assert_eq!(std::fs::read(&victim).unwrap(), b"not yours");
    assert!(!std::fs::symlink_metadata(&src).unwrap().is_symlink());

    let m = MaterialFile::open(&src).unwrap();
    for (name, to) in [
        ("raw.abtf", Representation::Raw(TexelFormat::Rgba16Float)),
        (
            "pca.abtf",
            Representation::Pca {
                basis: 4,
                coefficients: CoefficientFormat::Half,
            },
        ),
    ] {
        let dst = dir.path().join(name);
        std::os::unix::fs::symlink(&victim, &dst).unwrap();
        convert(&m, &dst, to, &ConvertOptions::default()).unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"not yours");
        assert!(!std::fs::symlink_metadata(&dst).unwrap().is_symlink());
        MaterialFile::open(&dst).unwrap();
    }
    // PCA → PCA goes through a temporary raw file: it is gone afterwards.
    let pca = MaterialFile::open(dir.path().join("pca.abtf")).unwrap();
    let to = Representation::Pca {
        basis: 4,
        coefficients: CoefficientFormat::Unorm8,
    };
    convert(
        &pca,
        &dir.path().join("pca8.abtf"),
        to,
        &ConvertOptions::default(),
    )
    .unwrap();
    assert_eq!(
        names(dir.path()),
        ["pca.abtf", "pca8.abtf", "raw.abtf", "src.abtf", "victim"]
    );
}

/// The one writer writes every representation and copies what it is given encoded: the slices of a
/// converted PCA, BC7 or RGBA8 file, pushed again with their stored bytes (`push_layer_encoded`) into
/// `Writer::create_pca` / `Writer::create` with the same basis and options, are stored unchanged.
#[test]
fn the_writer_copies_encoded_slices_of_every_representation_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (16, 12);
    let layers: Vec<LinearImage> = (0..grid().measured_node_count())
        .map(|i| {
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for (t, px) in img.texels.iter_mut().enumerate() {
                let x = (t % w as usize) as f32 / w as f32;
                *px = [x * (i + 1) as f32 / 8.0, 0.5 - 0.3 * x, 0.2, 1.0];
            }
            img
        })
        .collect();
    let raw = dir.path().join("raw.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        mips: true,
        ..WriteOptions::default()
    };
    write_material(&raw, grid(), &layers, opts).unwrap();
    let src = MaterialFile::open(&raw).unwrap();
    for rep in ["pca4-f16", "pca4-u8", "bc7", "rgba8-srgb"] {
        let out = dir.path().join(format!("{rep}.abtf"));
        let opts = ConvertOptions {
            compression: Some(Compression::Lz4),
            ..ConvertOptions::default()
        };
        convert(&src, &out, Representation::parse(rep).unwrap(), &opts).unwrap();
        let f = MaterialFile::open(&out).unwrap();
        let again = dir.path().join(format!("{rep}-again.abtf"));
        let wopts = WriteOptions {
            texel_format: f.texel_format(),
            block: f.block_format(),
            mips: true,
            compression: Compression::Lz4,
            metadata: f.metadata().clone(),
            ..WriteOptions::default()
        };
        let (mut writer, slices) = match f.pca() {
            Some(basis) => (
                Writer::create_pca(&again, f.grid().clone(), w, h, basis.clone(), wopts).unwrap(),
                basis.slice_count(),
            ),
            None => (
                Writer::create(&again, f.grid().clone(), w, h, wopts).unwrap(),
                f.grid().measured_node_count(),
            ),
        };
        let source = NodeSource::new(&f).unwrap();
        for s in 0..slices {
            let bytes = f.read_stored_vec(s, 0).unwrap();
            let decoded = match f.pca() {
                Some(basis) => {
                    let mut img = LinearImage::filled(w, h, [0.0; 4]);
                    basis
                        .format()
                        .storage()
                        .decode_into(&bytes, &mut img.texels);
                    img
                }
                None => source.node(s).unwrap(),
            };
            writer.push_layer_encoded(&decoded, bytes).unwrap();
        }
        writer.finish().unwrap();
        let copy = MaterialFile::open(&again).unwrap();
        for s in 0..slices {
            assert_eq!(
                copy.read_stored_vec(s, 0).unwrap(),
                f.read_stored_vec(s, 0).unwrap(),
                "{rep}: slice {s}"
            );
        }
    }
}

#[test]
fn an_encoded_slice_of_the_wrong_size_or_one_slice_too_many_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let opts = WriteOptions {
        block: Some(BlockFormat::Bc7Unorm),
        ..WriteOptions::default()
    };
    let mut w = Writer::create(dir.path().join("a.abtf"), grid(), 8, 8, opts).unwrap();
    let img = LinearImage::filled(8, 8, [0.5; 4]);
    let e = w
        .push_layer_encoded(&img, vec![0; 16])
        .unwrap_err()
        .to_string();
    assert!(e.contains("16 bytes") && e.contains("64"), "{e}");
    for _ in 0..grid().measured_node_count() {
        w.push_layer_encoded(&img, vec![0; 64]).unwrap();
    }
    let e = w.push_layer(&img).unwrap_err().to_string();
    assert!(e.contains("already written"), "{e}");
    w.finish().unwrap();
}
