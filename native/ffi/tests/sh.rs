//! The environment-light projection (native/src/sh.rs) against what it stands for: under a constant sky
//! the SH response equals an independent quadrature of the material's own evaluation over the
//! hemisphere; for a Lambertian material it is Unity's own ambient term times the albedo; a PCA
//! projects through its reconstruction; the GPU layout and the half encoding are what the C ABI writes.

use abtf_core::convert::{convert, ConvertOptions};
use abtf_core::sh::{self, UnitySh, SH_COUNT, SH_SLICES};
use abtf_core::{
    AngleGrid, CoefficientFormat, LinearImage, Material, MaterialFile, Metadata, Representation,
    TexelFormat, WriteOptions,
};
use std::path::Path;

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A raw RGBA16F material on `grid` whose node images are `f(θ°, φ°, u, v)`.
fn write(
    path: &Path,
    grid: AngleGrid,
    size: u32,
    f: impl Fn(f64, f64, f64, f64) -> [f32; 3],
) -> Material {
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|node| {
            let (t, p) = grid.node_angles(node).unwrap();
            let mut img = LinearImage::filled(size, size, [0.0; 4]);
            for y in 0..size {
                for x in 0..size {
                    let (u, v) = (
                        (x as f64 + 0.5) / size as f64,
                        (y as f64 + 0.5) / size as f64,
                    );
                    let c = f(t as f64, p as f64, u, v);
                    img.texels[(y * size + x) as usize] = [c[0], c[1], c[2], 1.0];
                }
            }
            img
        })
        .collect();
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        metadata: Metadata::default(),
        ..WriteOptions::default()
    };
    abtf_core::write_material(path, grid, &layers, opts).unwrap();
    Material::open(path).unwrap()
}

/// A glossy, anisotropic, texture-varying response (cosine included).
fn glossy(t: f64, p: f64, u: f64, v: f64) -> [f32; 3] {
    let (tr, pr) = (t.to_radians(), p.to_radians());
    let cos = tr.cos();
    let lobe = (-(tr / 0.5).powi(2)).exp() * (1.0 + 0.6 * (2.0 * pr).cos());
    [
        (cos * (0.3 + 0.5 * u) + 0.4 * lobe) as f32,
        (cos * (0.2 + 0.3 * v) + 0.2 * lobe) as f32,
        (cos * 0.5 * (1.0 - u * v) + 0.1 * lobe * (pr.sin() + 1.0)) as f32,
    ]
}

fn uniform_grid() -> AngleGrid {
    AngleGrid::uniform(8, 12).unwrap()
}

fn texel_uv(x: u32, y: u32, size: u32) -> (f32, f32) {
    (
        (x as f32 + 0.5) / size as f32,
        (y as f32 + 0.5) / size as f32,
    )
}

#[test]
fn a_constant_sky_shows_the_hemisphere_integral_of_the_material() {
    let dir = tempfile::tempdir().unwrap();
    let grids = [
        uniform_grid(),
        // Non-uniform, a θ = 0 ring, a last ring at 90° (no horizon fade), one azimuth off 0.
        AngleGrid::new(
            vec![0.0, 20.0, 45.0, 70.0, 90.0],
            vec![10.0, 100.0, 200.0, 300.0],
        )
        .unwrap(),
        // One azimuth (isotropic).
        AngleGrid::new(vec![15.0, 40.0, 65.0, 85.0], vec![0.0]).unwrap(),
    ];
    let sky = sh::unity_sh_constant([1.0; 3]);
    for (g, grid) in grids.into_iter().enumerate() {
        let path = dir.path().join(format!("g{g}.abtf"));
        let m = write(&path, grid, 4, glossy);
        let (w, h, f) = sh::project(&m, 0, |_, _| {}).unwrap();
        assert_eq!((w, h, f.len()), (4, 4, 16));
        let mut worst = 0.0f64;
        for (x, y) in [(0, 0), (3, 1), (2, 3)] {
            let (u, v) = texel_uv(x, y, 4);
            let want = sh::reference_ambient(&m, u, v, 180, 360).unwrap();
            let got = sh::shade_ambient(&f[(y * 4 + x) as usize], &sky, IDENTITY);
            for c in 0..3 {
                worst = worst.max((got[c] as f64 - want[c]).abs());
            }
        }
        eprintln!("grid {g}: |SH response − hemisphere integral| ≤ {worst:.2e}");
        assert!(worst < 1e-4, "grid {g}: {worst}");
    }
}

#[test]
fn a_lambertian_material_shows_unitys_ambient_times_its_albedo() {
    let dir = tempfile::tempdir().unwrap();
    // Dense rings: the lookup's linear-in-θ interpolation of cos θ is within 1e-4 of it.
    let grid = AngleGrid::uniform(45, 8).unwrap();
    let albedo = [0.8, 0.5, 0.25];
    let m = write(&dir.path().join("lambert.abtf"), grid, 2, |t, _, _, _| {
        let c = t.to_radians().cos();
        [
            (albedo[0] * c) as f32,
            (albedo[1] * c) as f32,
            (albedo[2] * c) as f32,
        ]
    });
    let (_, _, f) = sh::project(&m, 0, |_, _| {}).unwrap();
    let skies: [UnitySh; 2] = [
        sh::unity_sh_constant([1.0, 0.7, 0.4]),
        [
            [0.1, -0.05, 0.2, 0.9],
            [0.05, 0.1, 0.15, 0.8],
            [-0.02, 0.03, 0.3, 1.1],
            [0.02, -0.03, 0.05, 0.01],
            [0.01, 0.02, -0.04, 0.03],
            [-0.03, 0.01, 0.02, -0.02],
            [0.04, -0.01, 0.02, 1.0],
        ],
    ];
    let (ct, st, cp, sp) = (0.6f64.cos(), 0.6f64.sin(), 1.1f64.cos(), 1.1f64.sin());
    let tilted = [
        [ct * cp, ct * sp, -st],
        [-sp, cp, 0.0],
        [st * cp, st * sp, ct],
    ];
    let mut worst = 0.0f64;
    for sky in &skies {
        for frame in [IDENTITY, tilted] {
            let got = sh::shade_ambient(&f[0], sky, frame);
            for c in 0..3 {
                let want = albedo[c] * sh::unity_sh_eval(sky, frame[2], c);
                worst = worst.max((got[c] as f64 - want).abs());
            }
        }
    }
    eprintln!("Lambertian: |SH response − albedo × Unity's SH(n)| ≤ {worst:.2e}");
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn a_pca_projects_through_its_reconstruction() {
    let dir = tempfile::tempdir().unwrap();
    let raw = dir.path().join("raw.abtf");
    let m = write(&raw, uniform_grid(), 8, glossy);
    let pca = dir.path().join("pca.abtf");
    let r = Representation::Pca {
        basis: 16,
        coefficients: CoefficientFormat::Half,
    };
    convert(
        &MaterialFile::open(&raw).unwrap(),
        &pca,
        r,
        &ConvertOptions::default(),
    )
    .unwrap();
    let p = Material::open(&pca).unwrap();
    let (_, _, fr) = sh::project(&m, 0, |_, _| {}).unwrap();
    let (_, _, fp) = sh::project(&p, 0, |_, _| {}).unwrap();
    let sky = sh::unity_sh_constant([1.0; 3]);
    let mut worst = 0.0f64;
    let mut worst_fit = 0.0f64;
    for (x, y) in [(0, 0), (5, 2), (7, 7)] {
        let i = (y * 8 + x) as usize;
        let (u, v) = texel_uv(x, y, 8);
        let want = sh::reference_ambient(&p, u, v, 180, 360).unwrap();
        let got = sh::shade_ambient(&fp[i], &sky, IDENTITY);
        let raw_got = sh::shade_ambient(&fr[i], &sky, IDENTITY);
        for c in 0..3 {
            worst = worst.max((got[c] as f64 - want[c]).abs());
            worst_fit = worst_fit.max((got[c] - raw_got[c]).abs() as f64);
        }
    }
    eprintln!("PCA-16: vs its own integral {worst:.2e}, vs the raw source's SH {worst_fit:.2e}");
    // The PCA's evaluation clamps each reconstruction at 0 after interpolating; the projection clamps
    // the nodes: they agree to the quadrature's resolution where nothing is clamped.
    assert!(worst < 2e-3, "{worst}");
    assert!(worst_fit < 2e-2, "{worst_fit}");
}

#[test]
fn the_gpu_layout_and_half_encoding_match_the_c_abi() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.abtf");
    let m = write(&path, uniform_grid(), 4, glossy);
    let (w, h, f) = sh::project(&m, 0, |_, _| {}).unwrap();
    let slices = sh::slices_f32(&f);
    assert_eq!(slices.len(), SH_SLICES as usize * 16);
    for (i, t) in f.iter().enumerate() {
        for k in 0..3 * SH_COUNT {
            assert_eq!(slices[(k / 4) * 16 + i][k % 4], t[k / 3][k % 3]);
        }
        assert_eq!(slices[6 * 16 + i][3], 0.0);
    }
    let bytes = sh::slices_f16_bytes(&f);
    let mut via_abi = vec![0u8; bytes.len()];
    let cpath = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let mut handle = std::ptr::null_mut();
    // SAFETY: a NUL-terminated path and a writable out pointer; the buffer holds bytes.len() bytes.
    unsafe {
        assert_eq!(
            abtf::ffi::abtf_open(cpath.as_ptr(), &mut handle),
            abtf::ffi::AbtfStatus::Ok
        );
        assert_eq!(
            abtf::ffi::abtf_sh_project(handle, 0, via_abi.as_mut_ptr().cast(), via_abi.len()),
            abtf::ffi::AbtfStatus::Ok
        );
        abtf::ffi::abtf_close(handle);
    }
    assert_eq!(bytes, via_abi);
    assert_eq!(bytes.len(), 7 * w as usize * h as usize * 8);
    // Half rounding: within 2^-11 relative of the f32 value.
    for (k, t) in slices.iter().flatten().enumerate() {
        let hv = half::f16::from_le_bytes([bytes[2 * k], bytes[2 * k + 1]]).to_f32();
        assert!((hv - t).abs() <= t.abs() * 4.9e-4 + 6e-8, "{hv} vs {t}");
    }
}

#[test]
fn a_corrupt_layer_is_an_error_naming_it_not_a_projection() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.abtf");
    write(&path, uniform_grid(), 4, glossy);
    let at = MaterialFile::open(&path)
        .unwrap()
        .entry(5, 0)
        .unwrap()
        .offset as usize;
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[at + 3] ^= 0x40; // a texel of layer 5

    std::fs::write(&path, &bytes).unwrap();
    let m = Material::open(&path).unwrap();
    let e = sh::project(&m, 0, |_, _| {}).unwrap_err().to_string();
    assert!(e.contains("checksum"), "{e}");
    let e = sh::project(&m, 3, |_, _| {}).unwrap_err().to_string();
    assert!(e.contains("mip 3 is out of range"), "{e}");
}
