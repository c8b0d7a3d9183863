//! Write → read gives identical texels for every texel format, mip setting and compression.

use abtf_core::image::mip_size;
use abtf_core::writer::encode;
use abtf_core::*;

fn pattern(w: u32, h: u32, seed: u32) -> LinearImage {
    let mut img = LinearImage::filled(w, h, [0.0; 4]);
    for y in 0..h {
        for x in 0..w {
            let k = (x * 7 + y * 13 + seed * 31) % 97;
            img.texels[(y * w + x) as usize] = [
                k as f32 / 97.0,
                ((x + seed) % 5) as f32 / 4.0,
                (y % 3) as f32 * 0.5,
                1.0 - (seed % 4) as f32 / 4.0,
            ];
        }
    }
    img
}

#[test]
fn every_format_mip_setting_and_compression_round_trips_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::new(vec![0.0, 30.0, 60.0], vec![0.0, 90.0, 200.0]).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|i| pattern(13, 6, i))
        .collect();
    for format in TexelFormat::ALL {
        for mips in [false, true] {
            for compression in [Compression::None, Compression::Lz4, Compression::Zstd] {
                let path = dir.path().join(format!(
                    "{}-{mips}-{}.abtf",
                    format.name(),
                    compression.name()
                ));
                let opts = WriteOptions {
                    texel_format: format,
                    mips,
                    compression,
                    metadata: Metadata {
                        name: "pattern".into(),
                        size_mm: [26.0, 12.0],
                        ..Metadata::default()
                    },
                    ..WriteOptions::default()
                };
                write_material(&path, grid.clone(), &layers, opts).unwrap();
                let m = MaterialFile::open(&path).unwrap();
                assert_eq!(m.texel_format(), format);
                assert_eq!(m.mip_count(), if mips { 4 } else { 1 });
                assert_eq!(m.slice_count(), 10);
                assert_eq!(m.grid(), &grid);
                assert_eq!(m.metadata().size_mm, [26.0, 12.0]);
                for (i, l) in layers.iter().enumerate() {
                    let mut img = l.clone();
                    for mip in 0..m.mip_count() {
                        if mip > 0 {
                            img = img.downsample();
                        }
                        assert_eq!((img.width, img.height), mip_size(13, 6, mip));
                        let got = m.read_layer_vec(i as u32, mip).unwrap();
                        assert_eq!(got, encode(&img, format), "{path:?} layer {i} mip {mip}");
                    }
                }
                // The pole layer is the mean of ring 0 (θ = 0 here), in linear space.
                let pole = m.read_layer_vec(grid.pole_node(), 0).unwrap();
                let mut mean = LinearImage::filled(13, 6, [0.0; 4]);
                for (t, acc) in mean.texels.iter_mut().enumerate() {
                    for layer in &layers[..3] {
                        for (a, v) in acc.iter_mut().zip(layer.texels[t]) {
                            *a += v / 3.0;
                        }
                    }
                }
                let expected = encode(&mean, format);
                let close = pole.iter().zip(&expected).all(|(a, b)| a.abs_diff(*b) <= 1);
                assert!(
                    close || format == TexelFormat::Rgba16Float,
                    "pole layer of {path:?}"
                );
            }
        }
    }
}

#[test]
fn an_unfinished_writer_leaves_no_file_behind() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("never.abtf");
    let grid = AngleGrid::uniform(2, 2).unwrap();
    let mut w = Writer::create(&path, grid, 4, 4, WriteOptions::default()).unwrap();
    w.push_layer(&pattern(4, 4, 0)).unwrap();
    assert!(w.push_layer(&pattern(5, 4, 0)).is_err());
    let err = w.finish().unwrap_err();
    assert!(err.to_string().contains("1 of 4 grid layers"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
