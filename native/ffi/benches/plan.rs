//! What scene-driven loading saves (issue 6): for three scenes on the rig's 20 × 24 grid — a fixed key
//! light, a light orbiting at fixed elevation, free lights over the hemisphere — the layers and bytes
//! each interpolation's plan uploads, and the load time of the plan against the whole file: the CPU
//! path (every listed layer read, checked and decoded into RAM, as `abtf_read_layer` does for
//! `GetPixelData`) and, built with `--features vulkan`, the Vulkan upload on the default device
//! (`Upload::standalone_subset`: read, decode, stage, copy). Printed as markdown tables for
//! docs/benchmarks.md. Run: `cargo bench -p abtf-ffi --features vulkan --bench plan`.

use abtf_core::{AngleGrid, Compression, Interpolation, LayerPlan, LinearImage, Material, Scene};
use abtf_core::{LayerSubset, SceneLight, TexelFormat, WriteOptions};
use std::sync::Arc;
use std::time::{Duration, Instant};

const RUNS: usize = 3;
const SIZE: u32 = 256;

fn scenes() -> [(&'static str, Vec<SceneLight>); 3] {
    [
        (
            "fixed key light (key:theta=30,phi=45,cone=5)",
            vec![SceneLight::Key {
                theta_deg: 30.0,
                phi_deg: 45.0,
                cone_deg: 5.0,
            }],
        ),
        (
            "orbit at fixed elevation (orbit:theta=40)",
            vec![SceneLight::Orbit {
                theta_deg: 40.0,
                cone_deg: 0.0,
            }],
        ),
        (
            "free over the hemisphere (hemisphere)",
            vec![SceneLight::Hemisphere],
        ),
    ]
}

fn write(dir: &std::path::Path) -> Arc<Material> {
    let grid = AngleGrid::uniform(20, 24).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(SIZE, SIZE, [0.0; 4]);
            for y in 0..SIZE {
                for x in 0..SIZE {
                    let fx = x as f32 / SIZE as f32;
                    let fy = y as f32 / SIZE as f32;
                    let weave = (((x / 3) ^ (y / 3)) & 1) as f32 * 0.05;
                    let lit = 0.2 + 0.6 * (fx * 3.0 + l as f32 * 0.3).sin().abs() * fy;
                    img.texels[(y * SIZE + x) as usize] = [lit + weave, lit * 0.8, lit * 0.6, 1.0];
                }
            }
            img
        })
        .collect();
    let path = dir.join("rig-20x24.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba8Srgb,
        mips: true,
        compression: Compression::Lz4,
        ..WriteOptions::default()
    };
    abtf_core::write_material(&path, grid, &layers, opts).unwrap();
    Arc::new(Material::open(&path).unwrap())
}

fn best(mut f: impl FnMut() -> Duration) -> Duration {
    (0..RUNS).map(|_| f()).min().unwrap()
}

/// Reads every mip of every listed layer into RAM (what the CPU path hands Unity).
fn cpu_load(m: &Material, subset: &LayerSubset) -> Duration {
    let t = Instant::now();
    let mut bytes = 0usize;
    for &l in subset.layers() {
        for mip in 0..m.mip_count() {
            bytes += m.read_layer_vec(l, mip).unwrap().len();
        }
    }
    std::hint::black_box(bytes);
    t.elapsed()
}

#[cfg(feature = "vulkan")]
fn gpu_load(gpu: &Arc<abtf::vulkan::Gpu>, m: &Arc<Material>, subset: &LayerSubset) -> Duration {
    use abtf::vulkan::{TargetArrays, TargetDesc, Upload, UploadOptions, UploadPhase};
    let desc = TargetDesc::for_subset(m, gpu, subset.len() as u32, 0).unwrap();
    let targets = TargetArrays::create(gpu, desc).unwrap();
    let t = Instant::now();
    let up =
        Upload::standalone_subset(m.clone(), targets, subset, &UploadOptions::default()).unwrap();
    let p = up.wait();
    assert_eq!(p.phase, UploadPhase::Done);
    t.elapsed()
}

fn ms(d: Duration) -> String {
    format!("{:.1} ms", d.as_secs_f64() * 1e3)
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path());
    let per_layer: u64 = (0..m.mip_count())
        .map(|mip| m.entry(0, mip).unwrap().decoded_len)
        .sum();
    println!(
        "material: 20 × 24 grid + pole = {} layers of {SIZE}² RGBA8 sRGB with {} mips, LZ4; {:.1} MiB \
         per layer, {:.1} MiB decoded in all\n",
        m.slice_count(),
        m.mip_count(),
        per_layer as f64 / 1048576.0,
        (per_layer * m.slice_count() as u64) as f64 / 1048576.0
    );
    println!("| scene | interpolation | layers | fraction of layers and bytes | keywords |");
    println!("| --- | --- | --- | --- | --- |");
    let mut plans = Vec::new();
    for (name, lights) in scenes() {
        for mode in [
            Interpolation::Nearest,
            Interpolation::Bilinear,
            Interpolation::CatmullRom,
        ] {
            let scene = Scene {
                lights: lights.clone(),
                interpolation: mode,
                ..Scene::default()
            };
            let p = LayerPlan::for_material(&m, &scene).unwrap();
            println!(
                "| {name} | {mode:?} | {} / {} | {:.1} % | {} |",
                p.subset.len(),
                m.slice_count(),
                100.0 * p.fraction(),
                p.keywords.names().join(" ")
            );
            plans.push((name, mode, p));
        }
    }
    let full = LayerSubset::all(m.slice_count()).unwrap();
    #[cfg(feature = "vulkan")]
    let gpu = abtf::vulkan::Gpu::standalone(&abtf::vulkan::StandaloneOptions::default()).unwrap();
    // The machine is shared and noisy: the whole file is loaded again before every row, and every
    // ratio is against the best whole-file load of the run.
    let mut rows = Vec::new();
    let mut cpu_full = Duration::MAX;
    #[cfg_attr(not(feature = "vulkan"), allow(unused_mut))]
    let mut gpu_full = Duration::MAX;
    for (name, mode, p) in &plans {
        if p.subset.is_empty() {
            continue;
        }
        cpu_full = cpu_full.min(best(|| cpu_load(&m, &full)));
        let c = best(|| cpu_load(&m, &p.subset));
        #[cfg(feature = "vulkan")]
        let g = {
            gpu_full = gpu_full.min(best(|| gpu_load(&gpu, &m, &full)));
            Some(best(|| gpu_load(&gpu, &m, &p.subset)))
        };
        #[cfg(not(feature = "vulkan"))]
        let g: Option<Duration> = None;
        rows.push((name, mode, c, g));
    }
    println!("\nload time, best of {RUNS} (file in the page cache):\n");
    #[cfg(feature = "vulkan")]
    println!(
        "| scene | interpolation | CPU load | vs full | Vulkan upload ({}) | vs full |\n| --- | --- | --- | --- | --- | --- |",
        gpu.caps().device_name
    );
    #[cfg(not(feature = "vulkan"))]
    println!("| scene | interpolation | CPU load | vs full |\n| --- | --- | --- | --- |");
    let gpu_cell = |g: Option<Duration>| match g {
        Some(g) => format!(
            " {} | {:.3} |",
            ms(g),
            g.as_secs_f64() / gpu_full.as_secs_f64()
        ),
        None => String::new(),
    };
    let full_gpu = (gpu_full != Duration::MAX).then_some(gpu_full);
    println!(
        "| whole file | — | {} | 1 |{}",
        ms(cpu_full),
        gpu_cell(full_gpu)
    );
    for (name, mode, c, g) in rows {
        println!(
            "| {name} | {mode:?} | {} | {:.3} |{}",
            ms(c),
            c.as_secs_f64() / cpu_full.as_secs_f64(),
            gpu_cell(g)
        );
    }
}
