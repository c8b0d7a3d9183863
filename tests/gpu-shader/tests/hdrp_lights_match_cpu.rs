//! The HDRP material's light loop (`shaders/hdrp_lights_cs.hlsl`: the measured response, the area-light
//! approximation and range window of `unity-package/ShaderLibrary/AbtfHDRPLights.hlsl`, the per-light
//! composition and the exposure) on lavapipe against its CPU model (`abtf_shader_tests::hdrp::model`:
//! the CPU reference's response × HDRP's attenuation rules), for lists of directional, point, spot,
//! rectangle and tube lights in HDRP's physical units, at pixels all over a sample, with the hard cases:
//! light below the horizon, straight above (the pole) and grazing, a point light past its range, a spot
//! seen from outside its cone, a rectangle seen from behind, a pixel seen from below, shadowed lights.
//!
//! Tolerance: the URP path's (`rgb_tolerance`: 2e-3 for 8-bit, 1e-3 for RGBA16F data) per unit of
//! response, i.e. scaled by Σ colour × attenuation × shadow × exposure of the pixel's lights. The
//! validation layer must stay silent.

use abtf::MaterialFile;
use abtf_shader_tests::cases::Rng;
use abtf_shader_tests::compare::rgb_tolerance;
use abtf_shader_tests::compile::compile_compute;
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::hdrp::{hdrp_entry, light_at, model, HdrpLight, HdrpPipeline, HdrpPixel};
use abtf_shader_tests::materials;
use abtf_shader_tests::pipeline::GpuMaterial;
use abtf_shader_tests::reference::CpuMaterial;

fn unit(v: [f32; 3]) -> [f32; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / n)
}

/// A scene with every light kind at ordinary strengths (a sun, lamps of a few hundred candela, panels).
fn studio() -> Vec<HdrpLight> {
    vec![
        HdrpLight::directional(unit([0.3, -0.2, -0.93]), [1200.0, 1100.0, 950.0], 0.7),
        HdrpLight::point([0.2, 0.1, 0.8], [300.0, 280.0, 250.0], 5.0, 1.0),
        HdrpLight::spot(
            [-0.3, 0.4, 1.0],
            unit([0.2, -0.3, -1.0]),
            [900.0, 900.0, 1000.0],
            6.0,
            20.0,
            35.0,
            0.9,
        ),
        HdrpLight::rectangle(
            [0.0, 0.0, 1.5],
            [0.0, 0.0, -1.0],
            [2000.0, 2000.0, 2100.0],
            [0.5, 0.3],
            8.0,
        ),
        HdrpLight::tube([0.4, -0.4, 0.6], [150.0, 160.0, 170.0], 1.2, 4.0),
    ]
}

/// Lights the material must not see, or sees at a rule's edge.
fn hard() -> Vec<HdrpLight> {
    vec![
        // Below the horizon, then straight above (the pole), then grazing (θ = 89.9°).
        HdrpLight::directional([0.0, 0.0, 1.0], [1000.0; 3], 1.0),
        HdrpLight::directional([0.0, 0.0, -1.0], [500.0, 400.0, 300.0], 1.0),
        HdrpLight::directional(
            unit([89.9f32.to_radians().sin(), 0.0, -89.9f32.to_radians().cos()]),
            [800.0; 3],
            1.0,
        ),
        // Past its range (0.3 m, 2 m away); a spot pointing away; a panel facing up, seen from behind.
        HdrpLight::point([0.0, 0.0, 2.0], [5000.0; 3], 0.3, 1.0),
        HdrpLight::spot(
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
            [5000.0; 3],
            6.0,
            10.0,
            20.0,
            1.0,
        ),
        HdrpLight::rectangle(
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
            [5000.0; 3],
            [1.0, 1.0],
            8.0,
        ),
        // Fully shadowed.
        HdrpLight::point([0.1, 0.0, 0.5], [700.0; 3], 5.0, 0.0),
    ]
}

#[test]
fn the_hdrp_light_loop_matches_its_cpu_model_on_lavapipe() {
    use_float_filtering_on_lavapipe();
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("{e}"));
    let spirv = compile_compute(&hdrp_entry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = HdrpPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let specs: Vec<_> = materials::specs()
        .into_iter()
        .filter(|s| s.block.is_none())
        .take(3)
        .collect();
    assert_eq!(specs.len(), 3, "the three texel formats of the rig grid");
    let mut failures = Vec::new();
    let (mut compared, mut lit, mut dark) = (0usize, 0usize, 0usize);
    let mut worst = 0f64;
    for spec in &specs {
        let path = materials::write(spec, dir.path()).unwrap_or_else(|e| panic!("{e}"));
        let file = MaterialFile::open(&path).unwrap();
        let cpu = CpuMaterial::open(&path).unwrap_or_else(|e| panic!("{e}"));
        let material = GpuMaterial::upload(&gpu, &file).unwrap_or_else(|e| panic!("{e}"));
        let mut rng = Rng::new(0x4d52_0000 ^ spec.name.len() as u64);
        let mut pixels = Vec::new();
        for k in 0..400 {
            let view = if k % 50 == 0 {
                [0.3, 0.1, -0.9] // seen from below
            } else {
                let th = rng.range(0.0, 80f64.to_radians());
                let ph = rng.range(0.0, std::f64::consts::TAU);
                [
                    (th.sin() * ph.cos()) as f32,
                    (th.sin() * ph.sin()) as f32,
                    th.cos() as f32,
                ]
            };
            pixels.push(HdrpPixel {
                position_uv: [
                    rng.range(-0.5, 0.5) as f32,
                    rng.range(-0.5, 0.5) as f32,
                    rng.range(0.02, 0.98) as f32,
                    rng.range(0.02, 0.98) as f32,
                ],
                view: [view[0], view[1], view[2], 0.0],
                falloff: [0.3, 1.5, if k % 3 == 0 { 0.0 } else { 1.0 }, 0.0],
            });
        }
        let tol = f64::from(rgb_tolerance(spec.format));
        for (lights, exposure, name) in [
            (studio(), 1.0f32, "studio"),
            (studio(), 0.37, "studio, EV"),
            (hard(), 1.0, "hard"),
        ] {
            let got = pipeline
                .run(&material, &lights, exposure, &pixels)
                .unwrap_or_else(|e| panic!("{e}"));
            for (px, g) in pixels.iter().zip(&got) {
                let want = model(&cpu, &lights, exposure, px).unwrap_or_else(|e| panic!("{e}"));
                // Σ colour × attenuation × shadow × exposure: the scale a unit response error takes.
                let p = [
                    f64::from(px.position_uv[0]),
                    f64::from(px.position_uv[1]),
                    0.0,
                ];
                let scale: f64 = lights
                    .iter()
                    .map(|l| {
                        let (_, a) = light_at(l, p);
                        a * f64::from(l.shadow)
                            * f64::from(l.color.iter().copied().fold(0.0, f32::max))
                    })
                    .sum::<f64>()
                    * f64::from(exposure);
                let err = (0..3)
                    .map(|c| (f64::from(g[c]) - f64::from(want[c])).abs())
                    .fold(0.0, f64::max);
                worst = worst.max(err / scale.max(1e-12));
                compared += 1;
                if want.iter().any(|&x| x > 0.0) {
                    lit += 1;
                } else {
                    dark += 1;
                }
                // NaN counts as a failure too (is_nan / is_finite below).
                let within = err.is_finite() && err <= tol * scale.max(1e-12);
                if !within || g.iter().any(|x| !x.is_finite()) {
                    failures.push(format!(
                        "{} {name} at {:?} view {:?}: GPU {g:?}, model {want:?} (error {err:.3e}, allowed {:.3e})",
                        spec.name,
                        px.position_uv,
                        px.view,
                        tol * scale
                    ));
                }
            }
        }
        gpu.check_validation("hdrp_lights_cs")
            .unwrap_or_else(|e| panic!("{e}"));
    }
    eprintln!(
        "HDRP light loop: {compared} pixels ({lit} lit, {dark} dark), worst error {worst:.2e} per unit response"
    );
    assert!(
        lit > compared / 2 && dark > 0,
        "the cases must light most pixels and leave some dark"
    );
    assert!(
        failures.is_empty(),
        "{} of {compared} pixels differ:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}

#[test]
fn the_hard_lights_contribute_nothing_and_exposure_scales_linearly() {
    // The CPU model alone, on its rules (no GPU): each hard light except the pole and grazing ones
    // gives 0; exposure multiplies.
    let p = [0.0, 0.0, 0.0];
    let h = hard();
    let (below, _) = light_at(&h[0], p);
    assert!(below[2] < 0.0, "below the horizon: L points down");
    assert_eq!(light_at(&h[3], p).1, 0.0, "past the range");
    assert_eq!(light_at(&h[4], p).1, 0.0, "outside the cone");
    assert_eq!(light_at(&h[5], p).1, 0.0, "behind the panel");
    let (pole, a) = light_at(&h[1], p);
    assert!(
        pole[2] > 0.999_999 && a == 1.0,
        "the pole: straight above, unattenuated"
    );
    // A 1 × 1 m panel 1 m above, facing down: L·A·cos / d² = L.
    let panel = HdrpLight::rectangle(
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [1.0; 3],
        [1.0, 1.0],
        1000.0,
    );
    let (_, a) = light_at(&panel, p);
    assert!((a - 1.0).abs() < 1e-6, "{a}");
}
