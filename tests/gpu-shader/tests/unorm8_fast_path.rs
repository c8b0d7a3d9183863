//! lavapipe's default sampling path for RGBA8 UNORM (its own process, so the float-filtering switch of
//! the main test is not set): the filtered result comes back truncated to 8 bits, so RGB differs from
//! the CPU reference by up to 1/255 — the driver's precision, not the shader's. The taps stay exact,
//! and the RGB bound below is 1/255 plus the 8-bit filter-weight error.

use abtf::TexelFormat;
use abtf_shader_tests::compare::run_material;
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::context::Gpu;
use abtf_shader_tests::materials;
use abtf_shader_tests::pipeline::LookupPipeline;

/// 1/255 (truncation of the filtered value) + 5e-4 (8-bit sub-texel weights on our smooth layers).
const FAST_PATH_RGB_TOLERANCE: f32 = 1.0 / 255.0 + 5e-4;

#[test]
fn rgba8_unorm_on_lavapipes_default_path_is_within_one_code_value() {
    assert!(
        std::env::var("GALLIVM_PERF").map_or(true, |v| !v.contains("no_aos_sampling")),
        "this test measures lavapipe's default path: unset GALLIVM_PERF=no_aos_sampling"
    );
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("{e}"));
    let spirv = compile_compute(&lookup_entry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = LookupPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    // An RGBA8 UNORM material, and a BC7 (linear) one: blocks decode to the same 8-bit texels, and
    // the bound for BC7 bilinear lookups is 1/255 of the CPU decoder's.
    let specs = materials::specs();
    let picks = [
        specs
            .iter()
            .find(|s| s.format == TexelFormat::Rgba8Unorm && s.block.is_none())
            .expect("an RGBA8 UNORM material"),
        specs
            .iter()
            .find(|s| s.block == Some(abtf::BlockFormat::Bc7Unorm))
            .expect("a BC7 material"),
    ];
    for spec in picks {
        let run = run_material(
            &gpu,
            &pipeline,
            spec,
            dir.path(),
            3000,
            FAST_PATH_RGB_TOLERANCE,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        for (mode, s) in &run.per_mode {
            eprintln!(
                "{} {mode} on lavapipe's default 8-bit path: max |Δw| {:.1e}, max |ΔRGB| {:.1e}",
                spec.name, s.max_weight_err, s.max_rgb_err
            );
        }
        assert!(
            run.failures.is_empty(),
            "{}: {} disagreements:\n{}",
            spec.name,
            run.failures.len(),
            run.failures[..run.failures.len().min(12)].join("\n")
        );
    }
    gpu.check_validation("the fast-path run")
        .unwrap_or_else(|e| panic!("{e}"));
}
