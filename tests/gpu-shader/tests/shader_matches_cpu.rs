//! `shaders/abtf.hlsl` on lavapipe agrees with the CPU reference (the C ABI) on every hard case and on
//! thousands of seeded random queries, in both modes and all three texel formats — under the Khronos
//! validation layer, which must stay silent.
//!
//! This binary has lavapipe filter in float (see `use_float_filtering_on_lavapipe`);
//! `unorm8_fast_path.rs` runs the driver's default 8-bit path in its own process.

use abtf_shader_tests::compare::{rgb_tolerance, run_material, Stats};
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::materials;
use abtf_shader_tests::pipeline::LookupPipeline;
use std::collections::BTreeMap;
use std::path::Path;

/// Random lights per material and mode.
const RANDOM_PER_MODE: usize = 6000;

fn gpu() -> Gpu {
    use_float_filtering_on_lavapipe();
    Gpu::new().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_shader_matches_the_cpu_reference_on_lavapipe() {
    let gpu = gpu();
    let spirv = compile_compute(&lookup_entry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = LookupPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let mut by_format_mode: BTreeMap<(&str, &str), Stats> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut total = 0;
    for spec in materials::specs() {
        let run = run_material(
            &gpu,
            &pipeline,
            &spec,
            dir.path(),
            RANDOM_PER_MODE,
            rgb_tolerance(spec.format),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        for (mode, s) in &run.per_mode {
            eprintln!(
                "{:<15} {:<8} {:>5} compared, {:>2} near-tie skipped, {:>2} exact ties, {} flushed \
                 denormals; max |Δw| {:.1e}, max |ΔRGB| {:.1e} (4 arrays {:.1e})",
                spec.name,
                mode,
                s.compared,
                s.near_tie_skipped,
                s.exact_ties,
                s.flushed_denormals,
                s.max_weight_err,
                s.max_rgb_err,
                s.max_rgb_split_err
            );
            // Skips near a tie must stay rare: under 1 % of the random lights.
            assert!(
                s.near_tie_skipped * 100 < RANDOM_PER_MODE,
                "{} {mode}: {} near-tie skips",
                spec.name,
                s.near_tie_skipped
            );
            by_format_mode
                .entry((spec.format_name(), mode))
                .or_default()
                .merge(s);
        }
        failures.extend(run.failures);
        total += run.items;
    }
    gpu.check_validation("the comparison run")
        .unwrap_or_else(|e| panic!("{e}"));

    eprintln!("\nsummary on {} ({total} items):", gpu.device_name);
    eprintln!(
        "| format | mode | compared | near-tie skipped | exact ties | max abs weight error | \
         max abs RGB error | 4-array RGB error |"
    );
    eprintln!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    for ((format, mode), s) in &by_format_mode {
        eprintln!(
            "| {format} | {mode} | {} | {} | {} | {:.1e} | {:.1e} | {:.1e} |",
            s.compared,
            s.near_tie_skipped,
            s.exact_ties,
            s.max_weight_err,
            s.max_rgb_err,
            s.max_rgb_split_err
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {total} items disagree with the CPU reference; first ones:\n{}",
        failures.len(),
        failures[..failures.len().min(12)].join("\n")
    );
    let exact: usize = by_format_mode
        .iter()
        .filter(|((_, m), _)| *m == "nearest")
        .map(|(_, s)| s.exact_ties)
        .sum();
    assert!(exact > 0, "no exact nearest-mode ties were exercised");
}

#[test]
fn the_include_refuses_to_compile_without_the_angle_accessors() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("no_accessors.hlsl");
    std::fs::write(
        &src,
        "#include \"abtf.hlsl\"\n[numthreads(1,1,1)] void main() {}\n",
    )
    .unwrap();
    let e = compile_compute(&src, &[]).expect_err("must not compile");
    assert!(e.contains("define ABTF_THETA(i) and ABTF_PHI(i)"), "{e}");
}

#[test]
fn the_include_compiles_with_constant_buffer_accessors_as_unity_would_bind_them() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/cbuffer_accessors_cs.hlsl");
    let spirv = compile_compute(&src, &[]).unwrap_or_else(|e| panic!("{e}"));
    let gpu = gpu();
    let info = ash::vk::ShaderModuleCreateInfo::default().code(&spirv);
    // SAFETY: SPIR-V words from glslang; the module is destroyed right away.
    unsafe {
        let m = gpu
            .device
            .create_shader_module(&info, None)
            .unwrap_or_else(|e| panic!("vkCreateShaderModule: {e}"));
        gpu.device.destroy_shader_module(m, None);
    }
    gpu.check_validation("creating the module")
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_validation_layer_is_live_and_its_messages_are_recorded() {
    let gpu = gpu();
    // Anisotropy without the samplerAnisotropy feature: a validation error the driver survives.
    let info = ash::vk::SamplerCreateInfo::default()
        .anisotropy_enable(true)
        .max_anisotropy(4.0);
    // SAFETY: valid handles; the sampler (if any) is destroyed right away.
    unsafe {
        if let Ok(s) = gpu.device.create_sampler(&info, None) {
            gpu.device.destroy_sampler(s, None);
        }
    }
    let messages = gpu.take_messages();
    assert!(
        messages.iter().any(|m| m.contains("anisotropy")),
        "expected a validation error about anisotropy, got {messages:?}"
    );
}
