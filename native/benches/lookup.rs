//! Lookups and CPU-reference evaluations per second, per interpolation mode.
//!
//! `lookup/*`: `AngleGrid::lookup` for random upper-hemisphere directions over the rig's 20 × 24 grid.
//! `evaluate/*`: `Material::evaluate` at random (u, v) and light on a small file with every layer already
//! decoded in the cache, so the figure is the lookup plus 2–4 bilinear texel fetches, not I/O.

use abtf_core::{AngleGrid, Interpolation, LinearImage, Material, WriteOptions};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

const DIRECTIONS: usize = 4096;

use abtf_testkit::Rng;

/// Uniform directions on the upper hemisphere (z > 0), unnormalised lengths in [0.5, 1.5).
fn directions(rng: &mut Rng) -> Vec<[f32; 3]> {
    (0..DIRECTIONS)
        .map(|_| {
            let z = (rng.unit() as f32).max(1e-3);
            let phi = (rng.unit() as f32) * std::f32::consts::TAU;
            let r = (1.0 - z * z).sqrt();
            let len = 0.5 + (rng.unit() as f32);
            [r * phi.cos() * len, r * phi.sin() * len, z * len]
        })
        .collect()
}

const MODES: [(&str, Interpolation); 3] = [
    ("nearest", Interpolation::Nearest),
    ("bilinear", Interpolation::Bilinear),
    ("catmull-rom", Interpolation::CatmullRom),
];

fn lookup(c: &mut Criterion) {
    let grid = AngleGrid::uniform(20, 24).unwrap();
    let dirs = directions(&mut Rng::new(0x9e37_79b9_7f4a_7c15));
    let mut g = c.benchmark_group("lookup");
    g.throughput(Throughput::Elements(DIRECTIONS as u64));
    for (name, mode) in MODES {
        g.bench_function(BenchmarkId::new("20x24", name), |b| {
            b.iter(|| {
                let mut acc = 0.0f32;
                for d in &dirs {
                    acc += match grid.lookup_any(black_box(*d), mode).unwrap() {
                        abtf_core::AnyTaps::Four(t) => t.weights[0],
                        abtf_core::AnyTaps::Wide(w) => w.row_weights[0],
                    };
                }
                acc
            })
        });
    }
    g.finish();
}

fn evaluate(c: &mut Criterion) {
    let (w, h) = (32, 32);
    let grid = AngleGrid::uniform(20, 24).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("small.abtf");
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|i| {
            let mut img = LinearImage::filled(w, h, [0.0, 0.0, 0.0, 1.0]);
            for (t, px) in img.texels.iter_mut().enumerate() {
                let k = ((t as u32 * 2_654_435_761) ^ (i * 40_503)) % 251;
                *px = [k as f32 / 251.0, 0.5, (t % 7) as f32 / 7.0, 1.0];
            }
            img
        })
        .collect();
    abtf_core::write_material(&path, grid.clone(), &layers, WriteOptions::default()).unwrap();
    let m = Material::open(&path).unwrap();
    for layer in 0..m.slice_count() {
        m.cached_layer(layer).unwrap();
    }
    let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
    let dirs = directions(&mut rng);
    let uvs: Vec<(f32, f32)> = (0..DIRECTIONS)
        .map(|_| {
            (
                (rng.unit() as f32) * 4.0 - 2.0,
                (rng.unit() as f32) * 4.0 - 2.0,
            )
        })
        .collect();
    let view = [0.2, -0.1, 1.0];
    let mut g = c.benchmark_group("evaluate");
    g.throughput(Throughput::Elements(DIRECTIONS as u64));
    for (name, mode) in MODES {
        g.bench_function(BenchmarkId::new("20x24-32px-cached", name), |b| {
            b.iter(|| {
                let mut acc = 0.0f32;
                for (d, (u, v)) in dirs.iter().zip(&uvs) {
                    acc += m.evaluate(*u, *v, black_box(*d), view, mode).unwrap()[0];
                }
                acc
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = lookup, evaluate
}
criterion_main!(benches);
