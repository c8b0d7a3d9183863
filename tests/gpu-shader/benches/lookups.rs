//! Lookups per second of shaders/abtf.hlsl on the Vulkan device (lavapipe), per mode, timed with
//! timestamp queries around one dispatch of 1M queries: the lookup alone (taps written) and the full
//! evaluation (lookup + texture sampling from one array and from four + fall-off).
//!
//! `cargo bench -p abtf-shader-tests` (a plain binary: criterion's statistics add nothing to a GPU
//! timestamp; each figure is the best of a few runs).

use abtf::{write_material, AngleGrid, TexelFormat, WriteOptions};
use abtf_shader_tests::cases::{self, Case, Rng};
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::context::Gpu;
use abtf_shader_tests::materials::layer_image;
use abtf_shader_tests::pipeline::{GpuMaterial, LookupPipeline};
use std::time::Duration;

const QUERIES: usize = 1 << 20;
const RUNS: usize = 3;

fn main() {
    if let Err(e) = run() {
        eprintln!("bench failed: {e}");
        std::process::exit(1);
    }
}

fn run() -> abtf_shader_tests::Result<()> {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing useful either: always run.
    let gpu = Gpu::new()?;
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    // The rig's grid (20 rings × 24 azimuths, 481 layers) at 64 × 64 texels, RGBA8 sRGB.
    let grid = AngleGrid::uniform(20, 24).map_err(|e| e.to_string())?;
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = layer_image(l, TexelFormat::Rgba8Srgb);
            // Stretch the 16 × 8 pattern to 64 × 64 (nearest) so sampling touches more memory.
            let mut big = abtf::LinearImage::filled(64, 64, [0.0; 4]);
            for y in 0..64 {
                for x in 0..64 {
                    big.texels[y * 64 + x] = img.get(x as u32 / 4, y as u32 / 8);
                }
            }
            img = big;
            img
        })
        .collect();
    let path = dir.path().join("bench.abtf");
    write_material(&path, grid, &layers, WriteOptions::default()).map_err(|e| e.to_string())?;
    let file = abtf::MaterialFile::open(&path).map_err(|e| e.to_string())?;
    let material = GpuMaterial::upload(&gpu, &file)?;

    let full = compile_compute(&lookup_entry(), &[])?;
    let lookup_only = compile_compute(&lookup_entry(), &["ABTF_BENCH_LOOKUP_ONLY"])?;
    let mut rng = Rng::new(20261);
    let lights: Vec<Case> = (0..QUERIES)
        .map(|_| Case {
            what: String::new(),
            light: cases::random_direction(&mut rng, 1.0),
        })
        .collect();

    println!(
        "device: {} ({} queries per dispatch, best of {RUNS})",
        gpu.device_name, QUERIES
    );
    println!("| shader | mode | time per dispatch | lookups/s |");
    println!("| --- | --- | --- | --- |");
    for (name, spirv) in [("lookup only", &lookup_only), ("lookup + evaluate", &full)] {
        let pipeline = LookupPipeline::new(&gpu, spirv)?;
        // The first dispatch of a pipeline pays one-time costs on lavapipe (~2× slower): not timed.
        pipeline.run(&material, &cases::items(&lights, 1, &mut rng), 0.0)?;
        for (mode, mode_name) in [(0u32, "nearest"), (1, "bilinear")] {
            let items = cases::items(&lights, mode, &mut rng);
            let mut best = Duration::MAX;
            for _ in 0..RUNS {
                let (_, t) = pipeline.run(&material, &items, 0.0)?;
                best = best.min(t);
            }
            let rate = QUERIES as f64 / best.as_secs_f64();
            println!(
                "| {name} | {mode_name} | {:.1} ms | {:.1} M |",
                best.as_secs_f64() * 1e3,
                rate / 1e6
            );
        }
    }
    // Catmull-Rom (lookup16_cs.hlsl): "lookup + evaluate" samples the taps twice (AbtfSampleTaps16 and
    // AbtfEvaluate16), the four-tap entry three times (one array, four arrays, AbtfEvaluate).
    let wide_entry =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/lookup16_cs.hlsl");
    let wide_full = compile_compute(&wide_entry, &[])?;
    let wide_lookup = compile_compute(&wide_entry, &["ABTF_BENCH_LOOKUP_ONLY"])?;
    for (name, spirv) in [
        ("lookup only", &wide_lookup),
        ("lookup + evaluate", &wide_full),
    ] {
        let pipeline = LookupPipeline::new(&gpu, spirv)?;
        let items = cases::items(&lights, 2, &mut rng);
        pipeline.run_wide(&material, &items, 0.0)?;
        let mut best = Duration::MAX;
        for _ in 0..RUNS {
            let (_, t) = pipeline.run_wide(&material, &items, 0.0)?;
            best = best.min(t);
        }
        println!(
            "| {name} | catmull-rom | {:.1} ms | {:.1} M |",
            best.as_secs_f64() * 1e3,
            QUERIES as f64 / best.as_secs_f64() / 1e6
        );
    }
    drop(material);
    gpu.check_validation("the benchmark")
}
