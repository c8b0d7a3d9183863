//! Layer read throughput, decoded bytes per second, for one material stored three ways (uncompressed,
//! LZ4, zstd), next to a plain memcpy of the same bytes and to decoding the same layers from a folder
//! of PNGs with the `image` crate (how stacks are loaded without this format).
//!
//! The material: a 4 × 12 grid (+ the pole layer) of 1024² RGBA8 sRGB layers rendered from a synthetic
//! textured surface (woven height field, value-noise albedo, per-layer sensor noise) lit from each grid
//! direction, so compression sees photo-like data rather than constant colour. Files are written to a
//! temporary folder once; after the first pass every read comes from the page cache.
//!
//! `read/*` reads on one thread; `read-parallel/*` reads the whole material across layers on every
//! core (layer i on thread i mod n, each thread into its own buffer), next to a parallel memcpy and a
//! parallel PNG decode on the same threads, and the CRC-32 pass alone (the part of a read that is not a
//! copy). `lz4-decoder/*` decodes the same LZ4 layer blobs with lz4_flex (the crate the writer
//! compresses with) and with the reference C decoder (the `lz4` crate's `LZ4_decompress_safe`, which
//! the reader uses: the faster of the two here).

use abtf_core::{AngleGrid, Compression, LinearImage, MaterialFile, WriteOptions, Writer};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

const SIZE: u32 = 1024;
const THETA: u32 = 4;
const PHI: u32 = 12;

fn hash(x: u32, y: u32, seed: u32) -> f32 {
    let mut h =
        x.wrapping_mul(0x27d4_eb2d) ^ y.wrapping_mul(0x1656_67b1) ^ seed.wrapping_mul(0x9e37_79b9);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    (h & 0x00ff_ffff) as f32 / 0x0100_0000 as f32
}

/// Smooth value noise in [0, 1): a hashed lattice, smoothstep-interpolated.
fn value_noise(x: f32, y: f32, seed: u32) -> f32 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let (xi, yi) = (xi as i32 as u32, yi as i32 as u32);
    let a = hash(xi, yi, seed);
    let b = hash(xi + 1, yi, seed);
    let c = hash(xi, yi + 1, seed);
    let d = hash(xi + 1, yi + 1, seed);
    let bottom = a + (b - a) * sx;
    let top = c + (d - c) * sx;
    bottom + (top - bottom) * sy
}

/// Albedo and unit normal of every texel of the synthetic sample.
struct Surface {
    albedo: Vec<[f32; 3]>,
    normal: Vec<[f32; 3]>,
}

fn surface() -> Surface {
    let n = SIZE as usize;
    let tau = std::f32::consts::TAU;
    let height: Vec<f32> = (0..n * n)
        .map(|i| {
            let (x, y) = ((i % n) as f32 / n as f32, (i / n) as f32 / n as f32);
            let warp = 0.5 * (tau * 40.0 * x + 2.0 * (tau * 3.0 * y).sin()).sin();
            let weft = 0.5 * (tau * 40.0 * y).sin();
            let weave = if ((x * 40.0) as u32 + (y * 40.0) as u32) % 2 == 0 {
                warp
            } else {
                weft
            };
            weave + 0.6 * value_noise(x * 96.0, y * 96.0, 1)
        })
        .collect();
    let mut normal = Vec::with_capacity(n * n);
    let mut albedo = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let h = |x: usize, y: usize| height[(y % n) * n + (x % n)];
            let dx = h(x + 1, y) - h(x + n - 1, y);
            let dy = h(x, y + 1) - h(x, y + n - 1);
            let v = [-dx * 2.0, -dy * 2.0, 1.0];
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            normal.push(v.map(|c| c / len));
            let (u, w) = (x as f32 / n as f32, y as f32 / n as f32);
            let tone = 0.65 + 0.35 * value_noise(u * 12.0, w * 12.0, 2);
            let grain = 0.97 + 0.06 * hash(x as u32, y as u32, 3);
            albedo.push([
                0.55 * tone * grain,
                0.35 * tone * grain,
                0.22 * tone * grain,
            ]);
        }
    }
    Surface { albedo, normal }
}

/// The sample lit from (θ, φ) degrees: albedo × max(0, n·l) (cos θ included) plus sensor noise.
fn render(s: &Surface, theta: f32, phi: f32, seed: u32) -> LinearImage {
    let (t, p) = (theta.to_radians(), phi.to_radians());
    let l = [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()];
    let mut img = LinearImage::filled(SIZE, SIZE, [0.0, 0.0, 0.0, 1.0]);
    for (i, px) in img.texels.iter_mut().enumerate() {
        let n = s.normal[i];
        let shade = (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]).max(0.0);
        let noise = (hash(i as u32, seed, 4) - 0.5) * 0.008;
        let a = s.albedo[i];
        *px = [
            a[0] * shade + noise,
            a[1] * shade + noise,
            a[2] * shade + noise,
            1.0,
        ];
    }
    img
}

struct Fixture {
    _dir: tempfile::TempDir,
    files: Vec<(&'static str, PathBuf)>,
    pngs: Vec<PathBuf>,
    layer_bytes: usize,
    layers: u32,
}

fn fixture() -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let grid = AngleGrid::uniform(THETA, PHI).unwrap();
    let s = surface();
    let kinds = [
        ("uncompressed", Compression::None),
        ("lz4", Compression::Lz4),
        ("zstd", Compression::Zstd),
    ];
    let files: Vec<_> = kinds
        .iter()
        .map(|(name, _)| (*name, dir.path().join(format!("{name}.abtf"))))
        .collect();
    let mut writers: Vec<Writer> = kinds
        .iter()
        .zip(&files)
        .map(|((_, c), (_, path))| {
            let opts = WriteOptions {
                compression: *c,
                ..WriteOptions::default()
            };
            Writer::create(path, grid.clone(), SIZE, SIZE, opts).unwrap()
        })
        .collect();
    for layer in 0..grid.measured_node_count() {
        let (theta, phi) = grid.node_angles(layer).unwrap();
        let img = render(&s, theta, phi, layer);
        for w in writers.iter_mut() {
            w.push_layer(&img).unwrap();
        }
    }
    for w in writers {
        w.finish().unwrap();
    }

    // The same layers as the folder of PNGs a user would have today (8-bit sRGB RGBA, like the file).
    let raw = MaterialFile::open(&files[0].1).unwrap();
    let png_dir = dir.path().join("png");
    std::fs::create_dir(&png_dir).unwrap();
    let mut pngs = Vec::new();
    for layer in 0..raw.slice_count() {
        let path = png_dir.join(format!("layer_{layer:03}.png"));
        let bytes = raw.read_layer_vec(layer, 0).unwrap();
        image::save_buffer(&path, &bytes, SIZE, SIZE, image::ExtendedColorType::Rgba8).unwrap();
        pngs.push(path);
    }

    let layer_bytes = raw.layer_len(0).unwrap();
    let decoded = layer_bytes as f64 * raw.slice_count() as f64;
    let size = |p: &Path| std::fs::metadata(p).unwrap().len() as f64;
    for (name, path) in &files {
        eprintln!(
            "{name}: {:.0} MiB on disk, compression ratio {:.2}",
            size(path) / (1 << 20) as f64,
            decoded / size(path)
        );
    }
    let png_total: f64 = pngs.iter().map(|p| size(p)).sum();
    eprintln!(
        "png folder: {:.0} MiB on disk, compression ratio {:.2}",
        png_total / (1 << 20) as f64,
        decoded / png_total
    );
    Fixture {
        _dir: dir,
        files,
        pngs,
        layer_bytes,
        layers: raw.slice_count(),
    }
}

/// The fixture, written once for all three groups.
fn shared_fixture() -> &'static Fixture {
    static F: std::sync::OnceLock<Fixture> = std::sync::OnceLock::new();
    F.get_or_init(fixture)
}

fn read(c: &mut Criterion) {
    let f = shared_fixture();
    let total = f.layer_bytes as u64 * f.layers as u64;
    let mut g = c.benchmark_group("read");
    g.throughput(Throughput::Bytes(total));
    g.sampling_mode(SamplingMode::Flat);
    let mut buf = vec![0u8; f.layer_bytes];

    // The floor: the decoded stack already in memory, copied layer by layer into the same buffer.
    let stack = {
        let m = MaterialFile::open(&f.files[0].1).unwrap();
        let mut v = vec![0u8; total as usize];
        for (layer, dst) in v.chunks_exact_mut(f.layer_bytes).enumerate() {
            m.read_layer(layer as u32, 0, dst).unwrap();
        }
        v
    };
    g.bench_function("memcpy", |b| {
        b.iter(|| {
            for src in stack.chunks_exact(f.layer_bytes) {
                buf.copy_from_slice(black_box(src));
            }
            black_box(&mut buf);
        })
    });

    for (name, path) in &f.files {
        let m = MaterialFile::open(path).unwrap();
        g.bench_function(format!("abtf-{name}"), |b| {
            b.iter(|| {
                for layer in 0..m.slice_count() {
                    m.read_layer(layer, 0, &mut buf).unwrap();
                }
                black_box(&mut buf);
            })
        });
    }

    g.bench_function("png-folder-image-crate", |b| {
        b.iter(|| {
            for p in &f.pngs {
                let img = image::open(p).unwrap().into_rgba8();
                buf.copy_from_slice(img.as_raw());
            }
            black_box(&mut buf);
        })
    });
    g.finish();
}

/// Runs `work(thread, buffer)` on `n` scoped threads, each with a buffer of `len` bytes.
fn on_threads(n: usize, len: usize, work: impl Fn(usize, &mut [u8]) + Sync) {
    std::thread::scope(|scope| {
        for t in 0..n {
            let work = &work;
            scope.spawn(move || {
                let mut buf = vec![0u8; len];
                work(t, &mut buf);
                black_box(&mut buf);
            });
        }
    });
}

fn read_parallel(c: &mut Criterion) {
    let f = shared_fixture();
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    eprintln!("read-parallel: {n} threads");
    let total = f.layer_bytes as u64 * f.layers as u64;
    let mut g = c.benchmark_group("read-parallel");
    g.throughput(Throughput::Bytes(total));
    g.sampling_mode(SamplingMode::Flat);
    let m = MaterialFile::open(&f.files[0].1).unwrap();
    let mut stack = vec![0u8; total as usize];
    for (layer, dst) in stack.chunks_exact_mut(f.layer_bytes).enumerate() {
        m.read_layer(layer as u32, 0, dst).unwrap();
    }
    // Thread buffers are allocated inside each iteration on both sides alike (a fresh buffer's first
    // touch is part of what a loader pays).
    g.bench_function("memcpy", |b| {
        b.iter(|| {
            on_threads(n, f.layer_bytes, |t, buf| {
                for src in stack.chunks_exact(f.layer_bytes).skip(t).step_by(n) {
                    buf.copy_from_slice(black_box(src));
                }
            })
        })
    });
    // Where an uncompressed read's time goes beyond the copy: the CRC-32 every read checks, alone.
    g.bench_function("crc32-only", |b| {
        b.iter(|| {
            on_threads(n, 0, |t, _| {
                for src in stack.chunks_exact(f.layer_bytes).skip(t).step_by(n) {
                    black_box(crc32fast::hash(black_box(src)));
                }
            })
        })
    });
    for (name, path) in &f.files {
        let m = MaterialFile::open(path).unwrap();
        g.bench_function(format!("abtf-{name}"), |b| {
            b.iter(|| {
                on_threads(n, f.layer_bytes, |t, buf| {
                    for layer in (t as u32..m.slice_count()).step_by(n) {
                        m.read_layer(layer, 0, buf).unwrap();
                    }
                })
            })
        });
    }
    g.bench_function("png-folder-image-crate", |b| {
        b.iter(|| {
            on_threads(n, f.layer_bytes, |t, buf| {
                for p in f.pngs.iter().skip(t).step_by(n) {
                    let img = image::open(p).unwrap().into_rgba8();
                    buf.copy_from_slice(img.as_raw());
                }
            })
        })
    });
    g.finish();
}

/// The reader's checked read (positional read + CRC-32) two ways, side by side on one thread, over
/// the uncompressed file in layer-sized spans: the whole span read then hashed (what `MaterialFile`
/// does), or hashed 256 KiB at a time right after each step is read, while it is cache-hot (tried
/// for the parallel-read target and not kept: no faster here, docs/benchmarks.md).
fn checked_read(c: &mut Criterion) {
    use std::os::unix::fs::FileExt;
    let f = shared_fixture();
    let file = std::fs::File::open(&f.files[0].1).unwrap();
    let spans = (file.metadata().unwrap().len() as usize / f.layer_bytes) as u64;
    let mut g = c.benchmark_group("checked-read");
    g.throughput(Throughput::Bytes(spans * f.layer_bytes as u64));
    g.sampling_mode(SamplingMode::Flat);
    let mut buf = vec![0u8; f.layer_bytes];
    g.bench_function("pread-then-crc32", |b| {
        b.iter(|| {
            for i in 0..spans {
                file.read_exact_at(&mut buf, i * f.layer_bytes as u64)
                    .unwrap();
                black_box(crc32fast::hash(&buf));
            }
        })
    });
    g.bench_function("pread-crc32-per-256k", |b| {
        b.iter(|| {
            for i in 0..spans {
                let mut h = crc32fast::Hasher::new();
                let mut at = i * f.layer_bytes as u64;
                for step in buf.chunks_mut(256 << 10) {
                    file.read_exact_at(step, at).unwrap();
                    h.update(step);
                    at += step.len() as u64;
                }
                black_box(h.finalize());
            }
        })
    });
    g.finish();
}

fn lz4_decoder(c: &mut Criterion) {
    let f = shared_fixture();
    let m = MaterialFile::open(&f.files[0].1).unwrap();
    let blobs: Vec<Vec<u8>> = (0..m.slice_count())
        .map(|l| lz4_flex::block::compress(&m.read_layer_vec(l, 0).unwrap()))
        .collect();
    let total = f.layer_bytes as u64 * f.layers as u64;
    let mut g = c.benchmark_group("lz4-decoder");
    g.throughput(Throughput::Bytes(total));
    g.sampling_mode(SamplingMode::Flat);
    let mut buf = vec![0u8; f.layer_bytes];
    g.bench_function("lz4_flex", |b| {
        b.iter(|| {
            for blob in &blobs {
                let n = lz4_flex::block::decompress_into(black_box(blob), &mut buf).unwrap();
                assert_eq!(n, buf.len());
            }
        })
    });
    let size = Some(f.layer_bytes as i32);
    g.bench_function("lz4-c-reference", |b| {
        b.iter(|| {
            for blob in &blobs {
                let n = lz4::block::decompress_to_buffer(black_box(blob), size, &mut buf).unwrap();
                assert_eq!(n, buf.len());
            }
        })
    });
    // Both decoders give the same bytes.
    let mut other = vec![0u8; f.layer_bytes];
    lz4_flex::block::decompress_into(&blobs[0], &mut buf).unwrap();
    lz4::block::decompress_to_buffer(&blobs[0], size, &mut other).unwrap();
    assert!(buf == other, "the two LZ4 decoders disagree");
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = read, read_parallel, checked_read, lz4_decoder
}
criterion_main!(benches);
