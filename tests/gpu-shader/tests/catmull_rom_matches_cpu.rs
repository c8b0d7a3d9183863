//! The Catmull-Rom lookup of `shaders/abtf.hlsl` (`AbtfLookup16` / `AbtfSampleTaps16`, compiled with
//! `ABTF_CATMULL_ROM`) agrees with the C ABI (`abtf_lookup_wide`, `abtf_evaluate` mode 2) on lavapipe
//! on every hard case and thousands of random directions, with the same bounds as the other modes; and
//! a scene's compacted subset read through `ABTF_LAYER_REMAP` shades bit for bit like the full array,
//! in all three modes. Under the validation layer, which must stay silent.

use abtf::{Interpolation, LayerPlan, MaterialFile, Scene, SceneLight};
use abtf_shader_tests::cases::{dir, items, Case, Rng};
use abtf_shader_tests::compare::{rgb_tolerance, run_material_wide, Stats};
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::materials;
use abtf_shader_tests::pipeline::{GpuMaterial, LookupPipeline};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const RANDOM: usize = 6000;

fn gpu() -> Gpu {
    use_float_filtering_on_lavapipe();
    Gpu::new().unwrap_or_else(|e| panic!("{e}"))
}

fn wide_entry() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/lookup16_cs.hlsl")
}

#[test]
fn the_catmull_rom_shader_matches_the_cpu_reference_on_lavapipe() {
    let gpu = gpu();
    let spirv = compile_compute(&wide_entry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = LookupPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let mut by_format: BTreeMap<&str, Stats> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut total = 0;
    for spec in materials::specs() {
        let run = run_material_wide(
            &gpu,
            &pipeline,
            &spec,
            dir.path(),
            RANDOM,
            rgb_tolerance(spec.format),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        for (_, s) in &run.per_mode {
            eprintln!(
                "{:<15} catmull-rom {:>5} compared, {} flushed denormals; max |Δw| {:.1e}, max |ΔRGB| {:.1e}",
                spec.name, s.compared, s.flushed_denormals, s.max_weight_err, s.max_rgb_err
            );
            by_format.entry(spec.format_name()).or_default().merge(s);
        }
        failures.extend(run.failures);
        total += run.items;
    }
    gpu.check_validation("the Catmull-Rom run")
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("\nsummary on {} ({total} items):", gpu.device_name);
    eprintln!("| format | mode | compared | max abs weight error | max abs RGB error |");
    eprintln!("| --- | --- | --- | --- | --- |");
    for (format, s) in &by_format {
        eprintln!(
            "| {format} | catmull-rom | {} | {:.1e} | {:.1e} |",
            s.compared, s.max_weight_err, s.max_rgb_err
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {total} items disagree with the CPU reference; first ones:\n{}",
        failures.len(),
        failures[..failures.len().min(12)].join("\n")
    );
}

#[test]
fn a_remapped_subset_on_the_gpu_shades_bit_for_bit_like_the_whole_array_in_every_mode() {
    let gpu = gpu();
    let tmp = tempfile::tempdir().unwrap();
    let spec = materials::specs()
        .into_iter()
        .find(|s| s.name == "rig-8x12-f16")
        .unwrap();
    let path = materials::write(&spec, tmp.path()).unwrap();
    let file = MaterialFile::open(&path).unwrap();
    let four = compile_compute(&lookup_entry(), &["ABTF_LAYER_REMAP"]).unwrap();
    let wide = compile_compute(&wide_entry(), &["ABTF_LAYER_REMAP"]).unwrap();
    let four = LookupPipeline::new(&gpu, &four).unwrap();
    let wide = LookupPipeline::new(&gpu, &wide).unwrap();
    let full = GpuMaterial::upload(&gpu, &file).unwrap();
    let lights = vec![
        SceneLight::Key {
            theta_deg: 35.0,
            phi_deg: 80.0,
            cone_deg: 6.0,
        },
        SceneLight::Orbit {
            theta_deg: 70.0,
            cone_deg: 1.0,
        },
    ];
    let mut rng = Rng::new(99);
    for (code, mode) in [
        (0u32, Interpolation::Nearest),
        (1, Interpolation::Bilinear),
        (2, Interpolation::CatmullRom),
    ] {
        let scene = Scene {
            lights: lights.clone(),
            interpolation: mode,
            ..Scene::default()
        };
        let plan = LayerPlan::compute(file.grid(), &scene, 1, true).unwrap();
        assert!(plan.subset.len() < file.slice_count() as usize);
        let sub = GpuMaterial::upload_subset(&gpu, &file, &plan.subset).unwrap();
        let mut cases = Vec::new();
        for region in &plan.regions {
            let (t0, t1) = region.theta_deg;
            let (p0, len) = region.phi_arc.unwrap_or((0.0, 360.0));
            for _ in 0..3000 {
                let light = dir(rng.range(t0, t1), p0 + rng.range(0.0, len));
                cases.push(Case {
                    what: "in plan".into(),
                    light,
                });
            }
            for k in 0..=40 {
                let f = k as f64 / 40.0;
                cases.push(Case {
                    what: "boundary".into(),
                    light: dir(t0, p0 + f * len),
                });
                cases.push(Case {
                    what: "boundary".into(),
                    light: dir(t1, p0 + f * len),
                });
            }
        }
        let it = items(&cases, code, &mut rng);
        let (a, b): (Vec<[f32; 3]>, Vec<[f32; 3]>) = if code == 2 {
            let a = wide.run_wide(&full, &it, 0.0).unwrap().0;
            let b = wide.run_wide(&sub, &it, 0.0).unwrap().0;
            let rgb = |r: &abtf_shader_tests::pipeline::WideResult| {
                [r.rgb_scale[0], r.rgb_scale[1], r.rgb_scale[2]]
            };
            (a.iter().map(rgb).collect(), b.iter().map(rgb).collect())
        } else {
            let a = four.run(&full, &it, 0.0).unwrap().0;
            let b = four.run(&sub, &it, 0.0).unwrap().0;
            let rgb = |r: &abtf_shader_tests::pipeline::GpuResult| [r.rgb[0], r.rgb[1], r.rgb[2]];
            // The four-array variant splits the compacted slices the same way.
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.rgb_split.map(f32::to_bits), y.rgb_split.map(f32::to_bits));
            }
            (a.iter().map(rgb).collect(), b.iter().map(rgb).collect())
        };
        let mut nonzero = 0;
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(
                x.map(f32::to_bits),
                y.map(f32::to_bits),
                "{mode:?} item {i} light {:?}: full {x:?} vs subset {y:?}",
                it[i].light
            );
            nonzero += x.iter().any(|&c| c != 0.0) as usize;
        }
        assert!(nonzero > a.len() / 2, "{mode:?}: {nonzero} of {}", a.len());
        eprintln!(
            "{mode:?}: {} of {} layers on the GPU, {} directions bit-identical",
            plan.subset.len(),
            file.slice_count(),
            a.len()
        );
    }
    gpu.check_validation("the remap run")
        .unwrap_or_else(|e| panic!("{e}"));
}
