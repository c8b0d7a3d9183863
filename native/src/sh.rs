//! Environment light: each texel's measured response projected once onto real spherical harmonics
//! (L2: 9 coefficients per channel), so that a sky, an HDRI's ambient probe or a light probe lights the
//! material too — not only the scene's measured lights. `shaders/abtf_sh.hlsl` mirrors
//! [`shade_ambient`]; tests/gpu-shader holds the two together on lavapipe.
//!
//! # What is projected
//! The material's value f(ω) at a texel (linear RGB, cosine included: π · BRDF · cos θ, viewed along the
//! normal) is a function of the light direction ω over the upper hemisphere (0 below it), defined by the
//! bilinear lookup ([`crate::lookup`]). Its coefficients are
//!
//! F_j = ∫ f(ω) Y_j(ω) dω  (over the sphere; ω in tangent space: x along u, y along v, z the normal)
//!
//! with no extra weighting: the cosine is already in f. Bilinear is linear in the measured images, so the
//! projection is one weighted sum of the nodes per texel: F_j(texel) = Σ_nodes W[node][j] · image(texel),
//! W computed once from a quadrature that follows the lookup's cells (Gauss–Legendre in θ and φ within
//! each cell between neighbouring nodes, where the lookup is a bilinear polynomial), so it integrates
//! the lookup's own interpolant, not a resampling of it. Catmull-Rom clamps per tap (not linear) and is
//! not projected; the ambient term is the bilinear material's whatever order the lights use.
//!
//! # Shading (Unity's conventions)
//! Unity lights a Lambertian albedo a under its ambient probe as a · SH(n), where SH(n) is the
//! polynomial its shader constants `unity_SHAr … unity_SHC` encode (`SampleSH`, `ShadeSH9`): the sky's
//! radiance convolved with the clamped cosine and divided by π, in world space. The same scene light
//! reaches our material as (1/π) ∫ f(ω) L(ω) dω. [`shade_ambient`] recovers the radiance L from the
//! constants (undoing the cosine convolution band by band: × 1, × 3/2, × 4), turns it into the
//! texel's tangent space, and returns (1/π) Σ_j F_j L_j. For a constant sky of radiance 1 that is
//! (1/π) ∫ f dω; for a Lambertian material, a · SH(n) exactly. Reflection probes are not used: they
//! hold the sky's radiance for mirror directions of smooth materials, and the measured response
//! already contains the material's whole angular behaviour; what it lacks from them (sharp
//! reflections of nearby objects) an L2 projection cannot show either.
//!
//! # Layout
//! 27 values per texel (9 coefficients × RGB) as [`SH_SLICES`] = 7 RGBA slices: value k = 3j + c
//! (coefficient j, channel c) sits in slice k / 4, component k % 4; slice 6's alpha is 0.

use crate::error::{Error, Result};
use crate::grid::AngleGrid;
use crate::lookup::Interpolation;
use crate::reader::MaterialFile;
use crate::source::NodeSource;

/// Real SH coefficients of L2.
pub const SH_COUNT: usize = 9;
/// One texel's coefficients: 9 RGB triples.
pub type ShTexel = [[f32; 3]; SH_COUNT];
/// A projected mip: width, height and its texels (rows bottom first).
pub type ShImage = (u32, u32, Vec<ShTexel>);
/// RGBA slices holding a texel's 27 values.
pub const SH_SLICES: u32 = 7;
/// Gauss–Legendre points per cell and axis.
const CELL_POINTS: usize = 8;

// The real SH basis constants (Sloan, "Stupid Spherical Harmonics (SH) Tricks", 2008, appendix A10).
const K0: f64 = 0.282_094_791_773_878_14; // 1 / (2 √π)
const K1: f64 = 0.488_602_511_902_919_9; // √3 / (2 √π)
const K2: f64 = 1.092_548_430_592_079_2; // √15 / (2 √π)
const K3: f64 = 0.315_391_565_252_520_05; // √5 / (4 √π)
const K4: f64 = 0.546_274_215_296_039_6; // √15 / (4 √π)

/// Y_j(d) for a unit direction, j = 0 … 8: 1; y, z, x; xy, yz, 3z² − 1, xz, x² − y² (times the
/// constants).
pub fn basis(d: [f64; 3]) -> [f64; SH_COUNT] {
    let [x, y, z] = d;
    [
        K0,
        K1 * y,
        K1 * z,
        K1 * x,
        K2 * x * y,
        K2 * y * z,
        K3 * (3.0 * z * z - 1.0),
        K2 * x * z,
        K4 * (x * x - y * y),
    ]
}

/// Gauss–Legendre points and weights on [0, 1].
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // Newton on P_n from the Chebyshev guess.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0f64, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / dp;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push(((x + 1.0) / 2.0, w / 2.0));
    }
    out
}

/// The quadrature of the upper hemisphere that follows the bilinear lookup's cells: directions and
/// solid-angle weights (they sum to 2π).
pub fn hemisphere_quadrature(grid: &AngleGrid) -> Vec<([f32; 3], f64)> {
    // θ breakpoints: the pole, every ring above 0°, the horizon (the lookup is linear between them).
    let mut theta = vec![0.0f64];
    for &t in grid.theta_deg() {
        let t = t as f64;
        if t > *theta.last().expect("not empty") && t < 90.0 {
            theta.push(t);
        }
    }
    theta.push(90.0);
    // φ breakpoints: every azimuth and the first again 360° on (the seam cell); one azimuth: a full turn.
    let mut phi: Vec<f64> = grid.phi_deg().iter().map(|&p| p as f64).collect();
    phi.push(phi[0] + 360.0);
    let gl = gauss_legendre(CELL_POINTS);
    let rad = std::f64::consts::PI / 180.0;
    let mut out = Vec::new();
    for tc in theta.windows(2) {
        for pc in phi.windows(2) {
            let (dt, dp) = ((tc[1] - tc[0]) * rad, (pc[1] - pc[0]) * rad);
            for &(a, wa) in &gl {
                let t = (tc[0] + a * (tc[1] - tc[0])) * rad;
                for &(b, wb) in &gl {
                    let p = (pc[0] + b * (pc[1] - pc[0])) * rad;
                    let d = [
                        (t.sin() * p.cos()) as f32,
                        (t.sin() * p.sin()) as f32,
                        t.cos() as f32,
                    ];
                    out.push((d, wa * wb * dt * dp * t.sin()));
                }
            }
        }
    }
    out
}

/// The projection of a grid's nodes: F_j(texel) = Σ_node weights[node][j] · image_node(texel).
#[derive(Clone, Debug)]
pub struct ShProjector {
    weights: Vec<[f64; SH_COUNT]>,
}

impl ShProjector {
    /// The bilinear lookup's projection weights for `grid`.
    pub fn new(grid: &AngleGrid) -> Result<Self> {
        let mut weights = vec![[0.0f64; SH_COUNT]; grid.node_count() as usize];
        for (d, w) in hemisphere_quadrature(grid) {
            // z > 0 inside every cell (Gauss points avoid θ = 90°).
            let taps = grid.lookup(d, Interpolation::Bilinear)?;
            let y = basis([d[0] as f64, d[1] as f64, d[2] as f64]);
            for (node, tw) in taps.iter() {
                let row = &mut weights[node as usize];
                for j in 0..SH_COUNT {
                    row[j] += w * tw as f64 * y[j];
                }
            }
        }
        Ok(ShProjector { weights })
    }

    /// The weights of one node.
    pub fn node_weights(&self, node: u32) -> &[f64; SH_COUNT] {
        &self.weights[node as usize]
    }

    /// Nodes the projection reads (weight not all zero), ascending.
    pub fn nodes(&self) -> impl Iterator<Item = u32> + '_ {
        self.weights
            .iter()
            .enumerate()
            .filter(|(_, w)| w.iter().any(|&x| x != 0.0))
            .map(|(n, _)| n as u32)
    }
}

/// Every texel's coefficients at `mip`: `width × height` entries (rows bottom first, as the layers),
/// each 9 RGB triples. Reads one node image at a time (memory: the result plus one image); `progress`
/// gets (nodes done, nodes read).
pub fn project(
    file: &MaterialFile,
    mip: u32,
    mut progress: impl FnMut(u32, u32),
) -> Result<ShImage> {
    if mip >= file.mip_count() {
        return Err(Error::invalid(format!(
            "mip {mip} is out of range: the file has {} mips",
            file.mip_count()
        )));
    }
    let source = NodeSource::at_mip(file, mip)?;
    let (w, h) = source.size();
    let projector = ShProjector::new(file.grid())?;
    let nodes: Vec<u32> = projector.nodes().collect();
    let mut acc = vec![[[0.0f64; 3]; SH_COUNT]; w as usize * h as usize];
    // Texels split over the cores; each texel sums its nodes in node order whatever the split, so the
    // result does not depend on the thread count.
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    let chunk = acc.len().div_ceil(threads).max(4096);
    for (done, &node) in nodes.iter().enumerate() {
        let image = source.node(node)?;
        let wn = projector.node_weights(node);
        std::thread::scope(|s| {
            for (a, t) in acc.chunks_mut(chunk).zip(image.texels.chunks(chunk)) {
                s.spawn(move || accumulate(a, t, wn));
            }
        });
        progress(done as u32 + 1, nodes.len() as u32);
    }
    let out = acc
        .iter()
        .map(|a| {
            let mut f = [[0.0f32; 3]; SH_COUNT];
            for j in 0..SH_COUNT {
                for c in 0..3 {
                    f[j][c] = a[j][c] as f32;
                }
            }
            f
        })
        .collect();
    Ok((w, h, out))
}

/// Adds one node's image times its weights to the accumulators.
fn accumulate(acc: &mut [[[f64; 3]; SH_COUNT]], texels: &[[f32; 4]], wn: &[f64; SH_COUNT]) {
    for (a, t) in acc.iter_mut().zip(texels) {
        for (aj, &w) in a.iter_mut().zip(wn) {
            for c in 0..3 {
                aj[c] += w * t[c] as f64;
            }
        }
    }
}

/// The coefficients at (u, v) of a projected mip as a GPU's bilinear filter with repeat addressing reads
/// them (texel centres at ((i + 0.5) / width, (j + 0.5) / height), rows bottom first): the projection
/// is linear in the texels, so this is the projection of the bilinearly filtered material.
pub fn sample(image: &ShImage, u: f32, v: f32) -> ShTexel {
    let (w, h, texels) = (image.0 as i64, image.1 as i64, &image.2);
    let x = u as f64 * w as f64 - 0.5;
    let y = v as f64 * h as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let at = |i: i64, j: i64| &texels[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize];
    let (x0, y0) = (x0 as i64, y0 as i64);
    let mut out = [[0.0f32; 3]; SH_COUNT];
    for (i, j, wt) in [
        (x0, y0, (1.0 - fx) * (1.0 - fy)),
        (x0 + 1, y0, fx * (1.0 - fy)),
        (x0, y0 + 1, (1.0 - fx) * fy),
        (x0 + 1, y0 + 1, fx * fy),
    ] {
        let t = at(i, j);
        for k in 0..3 * SH_COUNT {
            out[k / 3][k % 3] += (wt * t[k / 3][k % 3] as f64) as f32;
        }
    }
    out
}

/// The coefficients as the GPU takes them: [`SH_SLICES`] slices of `width × height` RGBA texels, slice
/// after slice, value k = 3j + c in slice k / 4 component k % 4 (see the module's Layout).
pub fn slices_f32(texels: &[ShTexel]) -> Vec<[f32; 4]> {
    let mut out = vec![[0.0f32; 4]; texels.len() * SH_SLICES as usize];
    for_each_slot(texels, |slot, v| out[slot / 4][slot % 4] = v);
    out
}

/// Calls `f(slot, value)` for every stored value, `slot` = its float index in the slices laid end to end
/// (value k = 3j + c of texel i of n: ((k / 4) · n + i) · 4 + k % 4). The one statement of the layout.
fn for_each_slot(texels: &[ShTexel], mut f: impl FnMut(usize, f32)) {
    let n = texels.len();
    for (i, t) in texels.iter().enumerate() {
        for (j, rgb) in t.iter().enumerate() {
            for (c, &v) in rgb.iter().enumerate() {
                let k = 3 * j + c;
                f(((k / 4) * n + i) * 4 + k % 4, v);
            }
        }
    }
}

/// [`slices_f32`] as RGBA16F little-endian bytes (Vulkan `R16G16B16A16_SFLOAT`, Unity `RGBAHalf`): what
/// `abtf_sh_project` writes and a Texture2DArray of [`SH_SLICES`] slices takes. Rounds to nearest;
/// a value beyond the half range saturates to ±65504 (never infinite).
pub fn slices_f16_bytes(texels: &[ShTexel]) -> Vec<u8> {
    // Zero-initialised: slice 6's alpha stays +0.0 (half 0x0000).
    let mut out = vec![0u8; texels.len() * SH_SLICES as usize * 8];
    for_each_slot(texels, |slot, v| {
        let h = half::f16::from_f32(v.clamp(-65504.0, 65504.0)).to_le_bytes();
        out[2 * slot..2 * slot + 2].copy_from_slice(&h);
    });
    out
}

/// The integral the projection stands for, computed independently: (1/π) ∫ f(ω) dω over the upper
/// hemisphere of the material's own bilinear evaluation (`Material::evaluate`, view along the normal,
/// the file's fall-off — 1 there) at (u, v), by the midpoint rule on `n_theta × n_phi` cells with
/// sin θ weights: what a texel shows under a constant sky of radiance 1 (tests compare the SH response
/// with it).
pub fn reference_ambient(
    material: &crate::Material,
    u: f32,
    v: f32,
    n_theta: u32,
    n_phi: u32,
) -> Result<[f64; 3]> {
    let (dt, dp) = (
        std::f64::consts::FRAC_PI_2 / n_theta as f64,
        2.0 * std::f64::consts::PI / n_phi as f64,
    );
    let mut sum = [0.0f64; 3];
    for i in 0..n_theta {
        let t = (i as f64 + 0.5) * dt;
        for j in 0..n_phi {
            let p = (j as f64 + 0.5) * dp;
            let d = [
                (t.sin() * p.cos()) as f32,
                (t.sin() * p.sin()) as f32,
                t.cos() as f32,
            ];
            let rgb = material.evaluate(u, v, d, [0.0, 0.0, 1.0], Interpolation::Bilinear)?;
            for c in 0..3 {
                sum[c] += rgb[c] as f64 * t.sin() * dt * dp;
            }
        }
    }
    Ok(sum.map(|s| s / std::f64::consts::PI))
}

/// Unity's ambient-probe shader constants: `unity_SHAr`, `unity_SHAg`, `unity_SHAb`, `unity_SHBr`,
/// `unity_SHBg`, `unity_SHBb`, `unity_SHC` (world space). SH(n) = dot(SHA, (n, 1)) + dot(SHB,
/// (n.x n.y, n.y n.z, n.z², n.z n.x)) + SHC · (n.x² − n.y²), per channel (UnityCG.cginc `ShadeSH9`,
/// URP's `SampleSH` through SRP Core's `SampleSH9`).
pub type UnitySh = [[f32; 4]; 7];

/// The constants of a sky of constant radiance `rgb`: SH(n) = rgb for every n.
pub fn unity_sh_constant(rgb: [f32; 3]) -> UnitySh {
    let mut c = [[0.0f32; 4]; 7];
    for ch in 0..3 {
        c[ch][3] = rgb[ch];
    }
    c
}

/// Unity's SH(n) for one channel (what a Lambertian albedo of 1 shows under the probe).
pub fn unity_sh_eval(sh: &UnitySh, n: [f64; 3], ch: usize) -> f64 {
    let [x, y, z] = n;
    let a = sh[ch];
    let b = sh[3 + ch];
    let c = sh[6][ch] as f64;
    a[0] as f64 * x
        + a[1] as f64 * y
        + a[2] as f64 * z
        + a[3] as f64
        + b[0] as f64 * x * y
        + b[1] as f64 * y * z
        + b[2] as f64 * z * z
        + b[3] as f64 * z * x
        + c * (x * x - y * y)
}

/// The radiance of the sky in tangent space as SH coefficients L_j for one channel: the constants'
/// polynomial c0 + c1·n + nᵀQn, split into bands (Q's trace belongs to band 0), deconvolved (× 1,
/// × 3/2, × 4), rotated by the frame (rows: tangent, bitangent, normal in world space; orthonormal),
/// and projected onto the basis (closed-form moments of the sphere).
pub fn radiance_coefficients(sh: &UnitySh, frame: [[f64; 3]; 3], ch: usize) -> [f64; SH_COUNT] {
    let a = sh[ch];
    let b = sh[3 + ch];
    let c = sh[6][ch] as f64;
    let c0 = a[3] as f64;
    let c1 = [a[0] as f64, a[1] as f64, a[2] as f64];
    // Q symmetric: xy, yz, zz, zx from SHB, x² − y² from SHC.
    let q = [
        [c, b[0] as f64 / 2.0, b[3] as f64 / 2.0],
        [b[0] as f64 / 2.0, -c, b[1] as f64 / 2.0],
        [b[3] as f64 / 2.0, b[1] as f64 / 2.0, b[2] as f64],
    ];
    let tr = q[0][0] + q[1][1] + q[2][2];
    // Radiance: a0 + a1·ω + ωᵀ M ω (M traceless), world space.
    let a0 = c0 + tr / 3.0;
    let a1 = c1.map(|v| 1.5 * v);
    let mut m = [[0.0f64; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = 4.0 * (q[i][j] - if i == j { tr / 3.0 } else { 0.0 });
        }
    }
    // Tangent space: b_ts[i] = frame[i] · a1, M_ts[i][j] = frame[i]ᵀ M frame[j].
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let bt = [dot(frame[0], a1), dot(frame[1], a1), dot(frame[2], a1)];
    let mv = |v: [f64; 3]| [dot(m[0], v), dot(m[1], v), dot(m[2], v)];
    let mut mt = [[0.0f64; 3]; 3];
    for i in 0..3 {
        let row = mv(frame[i]);
        for j in 0..3 {
            mt[i][j] = dot(frame[j], row);
        }
    }
    let pi = std::f64::consts::PI;
    let s1 = 4.0 * pi / 3.0; // ∫ ω_i²
    let s22 = 4.0 * pi / 15.0; // ∫ ω_i² ω_j², i ≠ j
    [
        K0 * 4.0 * pi * a0,
        K1 * s1 * bt[1],
        K1 * s1 * bt[2],
        K1 * s1 * bt[0],
        K2 * 2.0 * mt[0][1] * s22,
        K2 * 2.0 * mt[1][2] * s22,
        K3 * (8.0 * pi / 5.0) * mt[2][2],
        K2 * 2.0 * mt[0][2] * s22,
        K4 * (8.0 * pi / 15.0) * (mt[0][0] - mt[1][1]),
    ]
}

/// The ambient light a texel with coefficients `f` reflects toward the normal under Unity's probe
/// `sh`, in the tangent frame `frame` (rows tangent, bitangent, normal in world space): (1/π) Σ_j F_j
/// L_j per channel, never negative (as Unity's SampleSH clamps). Multiply by the observer fall-off for
/// other views, as the lights are.
pub fn shade_ambient(f: &ShTexel, sh: &UnitySh, frame: [[f64; 3]; 3]) -> [f32; 3] {
    let mut out = [0.0f32; 3];
    for (ch, o) in out.iter_mut().enumerate() {
        let l = radiance_coefficients(sh, frame, ch);
        let s: f64 = (0..SH_COUNT).map(|j| f[j][ch] as f64 * l[j]).sum();
        *o = (s / std::f64::consts::PI).max(0.0) as f32;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    #[test]
    fn the_basis_is_orthonormal_under_the_sphere_quadrature() {
        // Upper hemisphere quadrature plus its mirror image below: the whole sphere.
        let grid = AngleGrid::new(vec![20.0, 50.0, 80.0], vec![0.0, 100.0, 250.0]).unwrap();
        let q = hemisphere_quadrature(&grid);
        let total: f64 = q.iter().map(|(_, w)| w).sum();
        assert!(
            (total - 2.0 * std::f64::consts::PI).abs() < 1e-12,
            "{total}"
        );
        let mut gram = [[0.0f64; SH_COUNT]; SH_COUNT];
        for (d, w) in &q {
            for s in [1.0, -1.0] {
                let y = basis([d[0] as f64, d[1] as f64, s * d[2] as f64]);
                for i in 0..SH_COUNT {
                    for j in 0..SH_COUNT {
                        gram[i][j] += w * y[i] * y[j];
                    }
                }
            }
        }
        for (i, row) in gram.iter().enumerate() {
            for (j, &g) in row.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((g - want).abs() < 1e-6, "⟨Y{i}, Y{j}⟩ = {g}");
            }
        }
    }

    #[test]
    fn radiance_round_trips_through_unitys_constants() {
        // Build Unity's constants from a radiance polynomial by convolving it (× 1, × 2/3, × 1/4), and
        // check that radiance_coefficients recovers that polynomial's own projection.
        let (a0, a1) = (0.7f64, [0.2f64, -0.1, 0.3]);
        let m = [
            [0.05f64, 0.02, -0.03],
            [0.02, -0.08, 0.04],
            [-0.03, 0.04, 0.03],
        ];
        let mut sh = [[0.0f32; 4]; 7];
        let q = |i: usize, j: usize| m[i][j] / 4.0;
        for ch in 0..3 {
            sh[ch] = [
                (a1[0] / 1.5) as f32,
                (a1[1] / 1.5) as f32,
                (a1[2] / 1.5) as f32,
                0.0,
            ];
            // c0 + nᵀQn with Q = M/4: SHB = (2Qxy, 2Qyz, Qzz − Qyy... ) written so the polynomial matches.
            let c = (q(0, 0) - q(1, 1)) / 2.0;
            // x² coefficient c + s, y² coefficient −c + s with s = (Qxx + Qyy) / 2; z² = Qzz; and
            // x² + y² = 1 − z² moves s into the constant and z².
            let s = (q(0, 0) + q(1, 1)) / 2.0;
            sh[ch][3] = (a0 + s) as f32;
            sh[3 + ch] = [
                (2.0 * q(0, 1)) as f32,
                (2.0 * q(1, 2)) as f32,
                (q(2, 2) - s) as f32,
                (2.0 * q(0, 2)) as f32,
            ];
            sh[6][ch] = c as f32;
        }
        let l = radiance_coefficients(&sh, IDENTITY, 1);
        // Project a0 + a1·ω + ωᵀMω directly with a fine quadrature.
        let grid = AngleGrid::new(vec![30.0, 60.0], vec![0.0, 90.0, 180.0, 270.0]).unwrap();
        let mut want = [0.0f64; SH_COUNT];
        for (d, w) in hemisphere_quadrature(&grid) {
            for s in [1.0, -1.0] {
                let v = [d[0] as f64, d[1] as f64, s * d[2] as f64];
                let mut f = a0 + a1[0] * v[0] + a1[1] * v[1] + a1[2] * v[2];
                for i in 0..3 {
                    for j in 0..3 {
                        f += v[i] * m[i][j] * v[j];
                    }
                }
                let y = basis(v);
                for k in 0..SH_COUNT {
                    want[k] += w * f * y[k];
                }
            }
        }
        for k in 0..SH_COUNT {
            assert!(
                (l[k] - want[k]).abs() < 1e-6,
                "L{k} {} vs {}",
                l[k],
                want[k]
            );
        }
    }

    #[test]
    fn a_lambertian_texel_shows_unitys_own_ambient_in_any_frame() {
        // f = a cos θ projected with the quadrature (no grid interpolation involved).
        let grid =
            AngleGrid::new(vec![15.0, 35.0, 55.0, 75.0], vec![0.0, 45.0, 135.0, 270.0]).unwrap();
        let albedo = [0.8f64, 0.5, 0.25];
        let mut f = [[0.0f32; 3]; SH_COUNT];
        let mut acc = [[0.0f64; 3]; SH_COUNT];
        for (d, w) in hemisphere_quadrature(&grid) {
            let y = basis([d[0] as f64, d[1] as f64, d[2] as f64]);
            for j in 0..SH_COUNT {
                for c in 0..3 {
                    acc[j][c] += w * albedo[c] * d[2] as f64 * y[j];
                }
            }
        }
        for j in 0..SH_COUNT {
            for c in 0..3 {
                f[j][c] = acc[j][c] as f32;
            }
        }
        let sh: UnitySh = [
            [0.1, -0.05, 0.2, 0.9],
            [0.05, 0.1, 0.15, 0.8],
            [-0.02, 0.03, 0.3, 1.1],
            [0.02, -0.03, 0.05, 0.01],
            [0.01, 0.02, -0.04, 0.03],
            [-0.03, 0.01, 0.02, -0.02],
            [0.04, -0.01, 0.02, 1.0],
        ];
        // A tilted, rotated frame.
        let (ct, st) = (0.6f64.cos(), 0.6f64.sin());
        let (cp, sp) = (1.1f64.cos(), 1.1f64.sin());
        let n = [st * cp, st * sp, ct];
        let t0 = [ct * cp, ct * sp, -st];
        let b0 = [-sp, cp, 0.0];
        for frame in [IDENTITY, [t0, b0, n]] {
            let got = shade_ambient(&f, &sh, frame);
            for c in 0..3 {
                let want = albedo[c] * unity_sh_eval(&sh, frame[2], c);
                assert!(
                    (got[c] as f64 - want).abs() < 1e-5,
                    "channel {c}: {} vs {want}",
                    got[c]
                );
            }
        }
        // A constant sky of radiance 1: the albedo itself.
        let one = shade_ambient(&f, &unity_sh_constant([1.0; 3]), IDENTITY);
        for c in 0..3 {
            assert!((one[c] as f64 - albedo[c]).abs() < 1e-6, "{one:?}");
        }
    }
}
