//! `shaders/abtf_sh.hlsl` on lavapipe: the environment light of every texel of the harness's materials
//! (every grid shape, all three texel formats) and of a Lambertian one, under three Unity probes and
//! three tangent frames, through the coefficients `abtf_sh_project` writes (RGBA16F), against
//! - the CPU specification (`abtf::sh::shade_ambient` on the same half-precision coefficients), within
//!   1e-4;
//! - for a constant sky of radiance 1, the CPU integral of the material over the hemisphere
//!   (`abtf::sh::reference_ambient`: the material's own evaluation, an independent quadrature), within
//!   1e-3;
//! - for the Lambertian material, Unity's own ambient term (albedo × SH(n)), within 2e-3.
//!
//! The validation layer must stay silent.

use abtf::sh::{self, ShTexel, UnitySh, SH_COUNT, SH_SLICES};
use abtf::{AngleGrid, LinearImage, Material, TexelFormat, WriteOptions};
use abtf_shader_tests::compile::compile_compute;
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::materials;
use abtf_shader_tests::sh::{sh_entry, ShGpuImage, ShItem, ShPipeline};
use std::path::Path;

const SPEC_TOLERANCE: f32 = 1e-4;
const INTEGRAL_TOLERANCE: f64 = 1e-3;
const LAMBERT_TOLERANCE: f64 = 2e-3;

/// The coefficients as the GPU gets them (abtf_sh_project) and decoded back for the CPU.
fn project(path: &Path) -> (u32, u32, Vec<u8>, Vec<ShTexel>) {
    let m = Material::open(path).unwrap();
    let (w, h) = (m.width(), m.height());
    let mut bytes = vec![0u8; SH_SLICES as usize * (w * h) as usize * 8];
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let mut handle = std::ptr::null_mut();
    // SAFETY: a NUL-terminated path, a writable out pointer, a buffer of bytes.len() bytes.
    unsafe {
        assert_eq!(
            abtf_ffi::ffi::abtf_open(c.as_ptr(), &mut handle),
            abtf_ffi::ffi::AbtfStatus::Ok
        );
        assert_eq!(
            abtf_ffi::ffi::abtf_sh_project(handle, 0, bytes.as_mut_ptr().cast(), bytes.len()),
            abtf_ffi::ffi::AbtfStatus::Ok
        );
        abtf_ffi::ffi::abtf_close(handle);
    }
    let n = (w * h) as usize;
    let half = |i: usize| half::f16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]).to_f32();
    let texels = (0..n)
        .map(|t| {
            let mut f = [[0.0f32; 3]; SH_COUNT];
            for k in 0..3 * SH_COUNT {
                f[k / 3][k % 3] = half(((k / 4) * n + t) * 4 + k % 4);
            }
            f
        })
        .collect();
    (w, h, bytes, texels)
}

fn frames() -> Vec<[[f64; 3]; 3]> {
    let (ct, st, cp, sp) = (0.6f64.cos(), 0.6f64.sin(), 1.1f64.cos(), 1.1f64.sin());
    let n = [st * cp, st * sp, ct];
    let t = [ct * cp, ct * sp, -st];
    let b = [-sp, cp, 0.0];
    vec![
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [t, b, n],
        // A mirrored frame (bitangent sign −1) facing world −y.
        [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
    ]
}

fn probes() -> Vec<UnitySh> {
    vec![
        sh::unity_sh_constant([1.0; 3]),
        sh::unity_sh_constant([0.9, 0.6, 0.3]),
        [
            [0.1, -0.05, 0.2, 0.9],
            [0.05, 0.1, 0.15, 0.8],
            [-0.02, 0.03, 0.3, 1.1],
            [0.02, -0.03, 0.05, 0.01],
            [0.01, 0.02, -0.04, 0.03],
            [-0.03, 0.01, 0.02, -0.02],
            [0.04, -0.01, 0.02, 1.0],
        ],
    ]
}

fn f4(v: [f64; 3]) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, 0.0]
}

#[test]
fn the_sh_shader_matches_the_cpu_on_lavapipe() {
    use_float_filtering_on_lavapipe();
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("{e}"));
    let spirv = compile_compute(&sh_entry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let pipeline = ShPipeline::new(&gpu, &spirv).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let mut paths: Vec<(String, std::path::PathBuf)> = materials::specs()
        .iter()
        .map(|s| (s.name.to_string(), materials::write(s, dir.path()).unwrap()))
        .collect();
    // A Lambertian material on a dense grid: f = albedo · cos θ.
    let albedo = [0.8f64, 0.5, 0.25];
    let grid = AngleGrid::uniform(45, 8).unwrap();
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|node| {
            let c = (grid.node_angles(node).unwrap().0 as f64)
                .to_radians()
                .cos();
            LinearImage::filled(
                4,
                4,
                [
                    (albedo[0] * c) as f32,
                    (albedo[1] * c) as f32,
                    (albedo[2] * c) as f32,
                    1.0,
                ],
            )
        })
        .collect();
    let lambert = dir.path().join("lambert.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        ..WriteOptions::default()
    };
    abtf::write_material(&lambert, grid, &layers, opts).unwrap();
    paths.push(("lambert".into(), lambert.clone()));

    let mut failures = Vec::new();
    let (mut spec_err, mut integral_err, mut lambert_err) = (0.0f32, 0.0f64, 0.0f64);
    let mut compared = 0usize;
    let frames = frames();
    for (name, path) in &paths {
        let (w, h, bytes, texels) = project(path);
        let image = ShGpuImage::upload(&gpu, w, h, &bytes).unwrap_or_else(|e| panic!("{e}"));
        let m = Material::open(path).unwrap();
        let mut items = Vec::new();
        let mut which = Vec::new();
        for &frame in &frames {
            for y in 0..h {
                for x in 0..w {
                    let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                    items.push(ShItem {
                        uv_lod: [u, v, 0.0, 0.0],
                        t: f4(frame[0]),
                        b: f4(frame[1]),
                        n: f4(frame[2]),
                    });
                    which.push(((y * w + x) as usize, frame, u, v));
                }
            }
        }
        for (p, probe) in probes().iter().enumerate() {
            let got = pipeline
                .run(&image, probe, &items)
                .unwrap_or_else(|e| panic!("{e}"));
            for (g, &(texel, frame, u, v)) in got.iter().zip(&which) {
                let want = sh::shade_ambient(&texels[texel], probe, frame);
                let e = (0..3).map(|c| (g[c] - want[c]).abs()).fold(0.0, f32::max);
                let scale = want.iter().fold(1.0f32, |a, &b| a.max(b.abs()));
                spec_err = spec_err.max(e / scale);
                compared += 1;
                if e > SPEC_TOLERANCE * scale || g.iter().any(|x| !x.is_finite() || *x < 0.0) {
                    failures.push(format!(
                        "{name} probe {p} texel {texel}: GPU {g:?}, CPU {want:?}"
                    ));
                }
                let sky_one = p == 0;
                if sky_one && frame == frames[0] && texel % 61 == 0 && name != "lambert" {
                    let integral = sh::reference_ambient(&m, u, v, 180, 360).unwrap();
                    let e = (0..3)
                        .map(|c| (g[c] as f64 - integral[c]).abs())
                        .fold(0.0, f64::max);
                    integral_err = integral_err.max(e);
                    if e > INTEGRAL_TOLERANCE {
                        failures.push(format!(
                            "{name} texel {texel}: GPU {g:?} vs the hemisphere integral {integral:?}"
                        ));
                    }
                }
                if name == "lambert" {
                    let want = (0..3).map(|c| albedo[c] * sh::unity_sh_eval(probe, frame[2], c));
                    let e = want
                        .zip(g)
                        .map(|(w, &g)| (g as f64 - w).abs())
                        .fold(0.0, f64::max);
                    lambert_err = lambert_err.max(e);
                    if e > LAMBERT_TOLERANCE {
                        failures.push(format!("lambert probe {p} texel {texel}: GPU {g:?}"));
                    }
                }
            }
        }
    }
    eprintln!(
        "{compared} GPU ambient answers: max relative |GPU − CPU spec| {spec_err:.1e}, max |GPU − \
         hemisphere integral| (sky of radiance 1) {integral_err:.1e}, max |GPU − albedo × SH(n)| \
         (Lambertian) {lambert_err:.1e}"
    );
    gpu.check_validation("the SH comparison run")
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        failures.is_empty(),
        "{} disagreements; first ones:\n{}",
        failures.len(),
        failures[..failures.len().min(12)].join("\n")
    );
}
