//! What environment light costs at import and load: projecting a material onto L2 spherical harmonics
//! (`abtf_core::sh::project`, what `abtf_sh_project` runs) next to only decoding every node of the same
//! material (what the projection reads) — side by side in one run, so the ratio is what counts on a
//! noisy machine. The material: the rig-like 8 × 12 grid (+ pole) of 512² RGBA16F layers of smooth,
//! texture-varying data, written once to a temporary folder (page cache after the first pass).

use abtf_core::sh;
use abtf_core::{AngleGrid, LinearImage, Material, NodeSource, TexelFormat, WriteOptions};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use std::hint::black_box;
use std::time::Duration;

const SIZE: u32 = 512;

fn material(dir: &std::path::Path) -> Material {
    let grid = AngleGrid::uniform(8, 12).unwrap();
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|node| {
            let (t, p) = grid.node_angles(node).unwrap();
            let (c, s) = (t.to_radians().cos(), p.to_radians().sin());
            let mut img = LinearImage::filled(SIZE, SIZE, [0.0; 4]);
            for (i, texel) in img.texels.iter_mut().enumerate() {
                let (x, y) = (
                    (i as u32 % SIZE) as f32 / SIZE as f32,
                    (i as u32 / SIZE) as f32 / SIZE as f32,
                );
                *texel = [
                    c * (0.3 + 0.5 * x),
                    c * (0.2 + 0.4 * y) + 0.1 * s * s,
                    c * 0.4,
                    1.0,
                ];
            }
            img
        })
        .collect();
    let path = dir.join("sh-bench.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        ..WriteOptions::default()
    };
    abtf_core::write_material(&path, grid, &layers, opts).unwrap();
    Material::open(&path).unwrap()
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let m = material(dir.path());
    let nodes = m.grid().node_count() as u64;
    let mut g = c.benchmark_group("sh");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(nodes * (SIZE * SIZE) as u64));
    g.bench_function("decode-every-node", |b| {
        b.iter(|| {
            let source = NodeSource::new(&m).unwrap();
            for node in 0..source.node_count() {
                black_box(source.node(node).unwrap());
            }
        })
    });
    g.bench_function("sh-project", |b| {
        b.iter(|| black_box(sh::project(&m, 0, |_, _| {}).unwrap()))
    });
    g.bench_function("sh-project-and-encode-f16", |b| {
        b.iter(|| {
            let (_, _, t) = sh::project(&m, 0, |_, _| {}).unwrap();
            black_box(sh::slices_f16_bytes(&t))
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
