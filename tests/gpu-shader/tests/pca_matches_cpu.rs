//! `shaders/abtf_pca.hlsl` on lavapipe agrees with the CPU reference (`abtf_evaluate_with_falloff` on a
//! PCA file) on every hard case — pole, φ seam, grazing, below the horizon, NaN / zero / infinite and
//! denormal vectors, one φ, one θ, a θ = 0 ring, a last ring at 90° — and on seeded random queries,
//! in both interpolation orders, with f16 and 8-bit coefficients, within the 2e-3 the raw path is held
//! to; both with the one hardware-bilinear basis sample and with per-tap point loads. The validation
//! layer must stay silent.

use abtf::convert::{convert, ConvertOptions};
use abtf::{CoefficientFormat, MaterialFile, Representation};
use abtf_shader_tests::compile::compile_compute;
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::materials;
use abtf_shader_tests::pca::{pca_entry, run_pca_material, PcaPipeline, MAX_BASIS_64};

const RANDOM_PER_MODE: usize = 3000;
const TOLERANCE: f32 = 2e-3;

#[test]
fn the_pca_shader_matches_the_cpu_reference_on_lavapipe() {
    use_float_filtering_on_lavapipe();
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("{e}"));
    let spirv = compile_compute(&pca_entry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = PcaPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    // The variant for up to 64 functions, for the materials with more than 16.
    let spirv64 = compile_compute(&pca_entry(), &[MAX_BASIS_64]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline64 = PcaPipeline::new(&gpu, &spirv64).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let reps = [
        (4, CoefficientFormat::Half),
        (8, CoefficientFormat::Unorm8),
        (16, CoefficientFormat::Half),
        (12, CoefficientFormat::Unorm8),
        (32, CoefficientFormat::Unorm8),
        (64, CoefficientFormat::Half),
    ];
    let mut failures = Vec::new();
    for (i, spec) in materials::specs().iter().enumerate() {
        let raw = materials::write(spec, dir.path()).unwrap_or_else(|e| panic!("{e}"));
        let (basis, coefficients) = reps[i % reps.len()];
        let r = Representation::Pca {
            basis,
            coefficients,
        };
        let path = dir.path().join(format!("{}-{}.abtf", spec.name, r.name()));
        let src = MaterialFile::open(&raw).unwrap();
        convert(&src, &path, r, &ConvertOptions::default()).unwrap();
        let p = if basis > 16 { &pipeline64 } else { &pipeline };
        let s = run_pca_material(&gpu, p, &path, RANDOM_PER_MODE, TOLERANCE)
            .unwrap_or_else(|e| panic!("{e}"));
        eprintln!(
            "{:<15} {:<9} {:>5} compared; max |ΔRGB| {:.1e} (filtered basis), {:.1e} (point loads)",
            spec.name,
            r.name(),
            s.compared,
            s.max_rgb_err,
            s.max_load_err
        );
        failures.extend(
            s.failures
                .into_iter()
                .map(|f| format!("{} {}: {f}", spec.name, r.name())),
        );
    }
    gpu.check_validation("the PCA comparison run")
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        failures.is_empty(),
        "{} disagreements; first ones:\n{}",
        failures.len(),
        failures[..failures.len().min(12)].join("\n")
    );
}
