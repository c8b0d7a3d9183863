//! `shaders/abtf_tiling.hlsl` on lavapipe agrees with the CPU specification (`abtf::tiling`): for
//! surface points all over the plane — cell corners, points a hair below a cell border, negative cells,
//! far-away cells — and three layout seeds,
//! - a Wang atlas: `AbtfWangUV` gives the atlas uv of `tiling::wang_atlas_uv` bit for bit, and the
//!   tiled evaluation (the layers sampled at it) matches `abtf_evaluate_with_falloff` there;
//! - stochastic hex tiling: `AbtfHexTiling`'s weights match `tiling::hex_taps` and the blended
//!   evaluation matches the CPU's Σ weight × `abtf_evaluate_with_falloff(uv_k)`.
//!
//! Bilinear lookups only (the angular lookup's own rules are held by shader_matches_cpu.rs; the
//! tiling does not touch it). The validation layer must stay silent.

use abtf::tiling::{hex_taps, wang_atlas_uv};
use abtf::MaterialFile;
use abtf_shader_tests::cases::{self, Rng};
use abtf_shader_tests::compare::rgb_tolerance;
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::materials;
use abtf_shader_tests::pipeline::{GpuMaterial, Item, LookupPipeline};
use abtf_shader_tests::reference::CpuMaterial;

const SEEDS: [u32; 3] = [0, 7, 0xdead_beef];
const RANDOM_POINTS: usize = 1500;
/// Hex weights: the same float operations, but lavapipe's sampler-free ALU may still differ by an ulp.
const WEIGHT_TOLERANCE: f32 = 1e-5;

/// Surface points (tile units) that probe the layout's hard cases, then seeded random ones.
fn points(rng: &mut Rng) -> Vec<[f32; 2]> {
    let mut p = Vec::new();
    for &c in &[0.0f32, 1.0, -1.0, 3.0, -17.0, 1024.0] {
        for &d in &[0.0f32, 0.5, 0.999_999_94, 1e-7] {
            p.push([c + d, c - d]);
            p.push([-c - d, c + 0.25]);
        }
        // A hair below the border: the float just under c.
        let below = f32::from_bits(c.to_bits().wrapping_sub(1));
        if c > 0.0 {
            p.push([below, 0.5]);
            p.push([0.5, below]);
        }
    }
    p.push([10_000.5, -10_000.25]);
    p.push([-123_456.0, 654_321.0]);
    for _ in 0..RANDOM_POINTS {
        p.push([rng.range(-40.0, 40.0) as f32, rng.range(-40.0, 40.0) as f32]);
    }
    p
}

fn max_abs(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn tiled_lookups_match_the_cpu_reference_on_lavapipe() {
    use_float_filtering_on_lavapipe();
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("{e}"));
    let spirv =
        compile_compute(&lookup_entry(), &["ABTF_TILING_TEST"]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = LookupPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut compared = 0usize;
    let (mut max_rgb_wang, mut max_rgb_hex, mut max_w) = (0f32, 0f32, 0f32);
    let specs: Vec<_> = materials::specs()
        .into_iter()
        .filter(|s| s.block.is_none())
        .take(3)
        .collect();
    assert_eq!(specs.len(), 3, "the three texel formats of the rig grid");
    for spec in &specs {
        let path = materials::write(spec, dir.path()).unwrap_or_else(|e| panic!("{e}"));
        let file = MaterialFile::open(&path).unwrap();
        let cpu = CpuMaterial::open(&path).unwrap_or_else(|e| panic!("{e}"));
        let material = GpuMaterial::upload(&gpu, &file).unwrap_or_else(|e| panic!("{e}"));
        let mut rng = Rng::new(0x7111_0000 ^ spec.name.len() as u64);
        let pts = points(&mut rng);
        let tol = rgb_tolerance(spec.format);
        for tiling in [1u32, 2] {
            let mut items = Vec::new();
            for &seed in &SEEDS {
                for p in &pts {
                    let light = cases::random_direction(&mut rng, 0.9);
                    let view = cases::random_direction(&mut rng, 0.95);
                    items.push(Item {
                        light: [light[0], light[1], light[2], 0.0],
                        view: [view[0], view[1], view[2], 0.0],
                        uv_falloff: [p[0], p[1], 0.25, 1.0],
                        mode: [1, seed, tiling, 0],
                    });
                }
            }
            let (results, _) = pipeline
                .run(&material, &items, 0.0)
                .unwrap_or_else(|e| panic!("{e}"));
            for (item, r) in items.iter().zip(&results) {
                let p = [item.uv_falloff[0], item.uv_falloff[1]];
                let seed = item.mode[1];
                let light = [item.light[0], item.light[1], item.light[2]];
                let view = [item.view[0], item.view[1], item.view[2]];
                let falloff = [item.uv_falloff[2], item.uv_falloff[3]];
                let eval = |uv: [f32; 2]| {
                    let (st, rgb) = cpu.evaluate(uv, light, view, 1, falloff);
                    assert_eq!(st, abtf_ffi::ffi::AbtfStatus::Ok, "{uv:?}");
                    rgb
                };
                let what = format!("{} seed {seed} p {p:?}", spec.name);
                if tiling == 1 {
                    let uv = wang_atlas_uv(p, seed);
                    let g = [r.rgb_split[0], r.rgb_split[1]];
                    if g.map(f32::to_bits) != uv.map(f32::to_bits) {
                        failures.push(format!("{what}: Wang uv GPU {g:?} CPU {uv:?}"));
                        continue;
                    }
                    let e = max_abs(&eval(uv), &r.rgb[..3]);
                    max_rgb_wang = max_rgb_wang.max(e);
                    if e > tol {
                        failures.push(format!("{what}: Wang RGB off by {e:e}"));
                    }
                } else {
                    let taps = hex_taps(p, seed);
                    let w = [taps[0].1, taps[1].1, taps[2].1];
                    let we = max_abs(&w, &r.rgb_split[..3]);
                    max_w = max_w.max(we);
                    if we > WEIGHT_TOLERANCE {
                        failures.push(format!(
                            "{what}: hex weights GPU {:?} CPU {w:?}",
                            &r.rgb_split[..3]
                        ));
                        continue;
                    }
                    let mut rgb = [0f32; 3];
                    for (uv, wk) in taps {
                        let v = eval(uv);
                        for c in 0..3 {
                            rgb[c] += wk * v[c];
                        }
                    }
                    let e = max_abs(&rgb, &r.rgb[..3]);
                    max_rgb_hex = max_rgb_hex.max(e);
                    if e > tol {
                        failures.push(format!("{what}: hex RGB off by {e:e}"));
                    }
                }
                compared += 1;
            }
        }
    }
    gpu.check_validation("the tiling run")
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{compared} tiled lookups on {}: Wang uv bit-exact, max |ΔRGB| {max_rgb_wang:.1e}; hex max \
         |Δw| {max_w:.1e}, max |ΔRGB| {max_rgb_hex:.1e}",
        gpu.device_name
    );
    assert!(
        failures.is_empty(),
        "{} disagreements; first ones:\n{}",
        failures.len(),
        failures[..failures.len().min(12)].join("\n")
    );
}
