//! BC7 / BC6H encoder and decoder throughput in texels per second.
//!
//! `encode/<format>/<quality>`: `block::encode::encode_image_on(.., 1)`, one core, on a 256 × 256 crop
//! of a real photograph (capture/tests/photos/coffee.png, linear light, so BC6H sees the same content
//! as BC7). `encode-all-cores/<format>/default`: `encode_image`, bands of block rows on every core
//! (what `abtf convert` does per layer).
//! `decode/<format>`: `BlockFormat::decode` of the blocks the default quality wrote (what the CPU
//! reference and `abtf_read_layer` do for every block layer). Figures: docs/benchmarks.md.

use abtf_core::block::encode::{encode_image, encode_image_on};
use abtf_core::{BlockFormat, BlockQuality, LinearImage};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

const SIZE: u32 = 256;

/// The photo's centre 256² crop, sRGB-decoded to linear light.
fn photo() -> LinearImage {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../capture/tests/photos/coffee.png"
    );
    let rgb = image::open(path)
        .expect("capture/tests/photos/coffee.png")
        .to_rgba8();
    let (x0, y0) = ((rgb.width() - SIZE) / 2, (rgb.height() - SIZE) / 2);
    let lin = |v: u8| {
        let c = v as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let mut img = LinearImage::filled(SIZE, SIZE, [0.0; 4]);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let p = rgb.get_pixel(x0 + x, y0 + y).0;
            img.texels[(y * SIZE + x) as usize] = [lin(p[0]), lin(p[1]), lin(p[2]), 1.0];
        }
    }
    img
}

fn encode(c: &mut Criterion) {
    let img = photo();
    let mut g = c.benchmark_group("encode");
    g.throughput(Throughput::Elements((SIZE * SIZE) as u64));
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    for format in BlockFormat::ALL {
        for quality in BlockQuality::ALL {
            g.bench_function(BenchmarkId::new(format.name(), quality.name()), |b| {
                b.iter(|| encode_image_on(black_box(&img), format, quality, 1))
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("encode-all-cores");
    g.throughput(Throughput::Elements((SIZE * SIZE) as u64));
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    for format in BlockFormat::ALL {
        let quality = BlockQuality::Default;
        g.bench_function(BenchmarkId::new(format.name(), quality.name()), |b| {
            b.iter(|| encode_image(black_box(&img), format, quality))
        });
    }
    g.finish();
}

fn decode(c: &mut Criterion) {
    let img = photo();
    let mut g = c.benchmark_group("decode");
    g.throughput(Throughput::Elements((SIZE * SIZE) as u64));
    for format in BlockFormat::ALL {
        let blocks = encode_image(&img, format, BlockQuality::Default);
        let mut out = vec![0u8; (SIZE * SIZE) as usize * format.decoded().bytes_per_texel()];
        g.bench_function(format.name(), |b| {
            b.iter(|| format.decode(black_box(&blocks), SIZE, SIZE, &mut out))
        });
    }
    g.finish();
}

criterion_group!(benches, encode, decode);
criterion_main!(benches);
