//! The analytic material that `abtf fit` produces from a measured one, and its CPU reference: glTF 2.0's
//! metallic-roughness BRDF at metallic 0 with `KHR_materials_specular` (the specular colour, F0) and
//! `KHR_materials_anisotropy` (an anisotropic GGX lobe), per texel.
//!
//! The parameters are glTF's own, so the maps `abtf fit` writes are these numbers and nothing is
//! converted on the way to a glTF viewer:
//!
//! - `diffuse`: `baseColor` (metallic 0: all of it is the diffuse albedo), linear RGB.
//! - `f0`: the dielectric F0, `0.04 · specularColor` (`ior` 1.5), linear RGB, each at most 1.
//! - `specular`: `specular` (the lobe's weight, 0 for a Lambertian fit, else 1).
//! - `roughness`: glTF's perceptual roughness; α = roughness².
//! - `anisotropy`: `anisotropyStrength`; α_t = mix(α, 1, strength²) along the anisotropy direction,
//!   α_b = α across it (KHR_materials_anisotropy, "Individual Roughness").
//! - `anisotropy_angle`: the anisotropy direction in the tangent plane, radians counter-clockwise
//!   from +u toward +v (the direction `anisotropyTexture`'s red and green channels encode).
//! - `normal`: the shading normal in tangent space (+x = +u, +y = +v, +z out of the surface): glTF's
//!   normal-map convention (OpenGL, +Y up).
//!
//! The BRDF (glTF 2.0 Appendix B's lobes, summed as three.js's `MeshPhysicalMaterial` sums them for a
//! direct light — `RE_Direct_Physical`: the diffuse term is *not* scaled by (1 − max F) as
//! KHR_materials_specular's `fresnel_mix` writes it; three.js is the web viewer the test command
//! renders the `.glb` in, and a spec-exact viewer differs by F·diffuse, 4 % of a dielectric's diffuse):
//!
//! ```text
//! F    = f0 + (1 − f0)·(1 − |V·H|)⁵                    (per channel, f90 = 1)
//! f    = diffuse/π + specular·F·D·Vis
//! D    = α_t α_b · w² / π,  w = α_t α_b / |(α_b T·H, α_t B·H, α_t α_b N·H)|²
//! Vis  = 0.5 / (N·L·|(α_t T·V, α_b B·V, N·V)| + N·V·|(α_t T·L, α_b B·L, N·L)|)
//! ```
//!
//! with N the shading normal, T the anisotropy direction in the surface's tangent plane and B = +z × T
//! (both from the geometric frame, [`frame`]). Values are
//! what an .abtf file stores: π · f · (N·L), the radiance ratio against a white diffuser lit along the
//! normal, for unit light L and view V in the sample's tangent frame. A light or view at or below the
//! sample's plane (z ≤ 0), or at or below the shading normal's horizon, gives 0, as do NaN inputs.

use std::f64::consts::PI;

/// Which analytic model a fit uses (`abtf fit --model`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AnalyticModel {
    /// Diffuse albedo and a shading normal only (photometric stereo).
    Lambert,
    /// Lambert plus an isotropic GGX lobe (F0, roughness).
    Ggx,
    /// Lambert plus an anisotropic GGX lobe (F0, roughness, anisotropy strength and direction).
    GgxAniso,
}

impl AnalyticModel {
    /// The model's name as `abtf fit --model` and the JSON report spell it.
    pub fn name(self) -> &'static str {
        match self {
            AnalyticModel::Lambert => "lambert",
            AnalyticModel::Ggx => "ggx",
            AnalyticModel::GgxAniso => "ggx-aniso",
        }
    }

    /// The model named `name` (`lambert`, `ggx`, `ggx-aniso`), or `None`.
    pub fn from_name(name: &str) -> Option<AnalyticModel> {
        match name {
            "lambert" => Some(AnalyticModel::Lambert),
            "ggx" => Some(AnalyticModel::Ggx),
            "ggx-aniso" => Some(AnalyticModel::GgxAniso),
            _ => None,
        }
    }
}

/// Roughness below this is raised to it: α = 0.001 is the floor glTF viewers clamp α_b to, and the
/// lobe of a smaller α is narrower than any measured grid can resolve.
pub const MIN_ROUGHNESS: f32 = 0.0316;

/// One texel of the analytic material (module docs: the glTF parameter each field is).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticTexel {
    /// glTF `baseColor` at metallic 0: the diffuse albedo, linear RGB.
    pub diffuse: [f32; 3],
    /// The specular colour at normal incidence, linear RGB (`0.04 · specularColor`).
    pub f0: [f32; 3],
    /// The specular lobe's weight (`KHR_materials_specular`'s `specular`): 0 or 1 from a fit.
    pub specular: f32,
    /// glTF perceptual roughness, [`MIN_ROUGHNESS`]..=1 (α = roughness²).
    pub roughness: f32,
    /// `anisotropyStrength`, 0..=1.
    pub anisotropy: f32,
    /// The anisotropy direction, radians counter-clockwise from +u.
    pub anisotropy_angle: f32,
    /// The shading normal, tangent space, unit, z > 0.
    pub normal: [f32; 3],
}

impl Default for AnalyticTexel {
    /// A mid-grey Lambertian texel with the geometric normal.
    fn default() -> Self {
        AnalyticTexel {
            diffuse: [0.5; 3],
            f0: [0.0; 3],
            specular: 0.0,
            roughness: 1.0,
            anisotropy: 0.0,
            anisotropy_angle: 0.0,
            normal: [0.0, 0.0, 1.0],
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn length(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = length(a);
    (l.is_finite() && l > 0.0).then(|| [a[0] / l, a[1] / l, a[2] / l])
}

fn f64s(a: [f32; 3]) -> [f64; 3] {
    a.map(f64::from)
}

/// The texel's lobe frame: the shading normal N, the anisotropy direction T in the surface's tangent
/// plane and B = +z × T, also in that plane. T is not made orthogonal to N: KHR_materials_anisotropy's
/// reference implementation (glTF Sample Viewer: `anisotropicT = TBN · (direction, 0)`, `anisotropicB =
/// ng × anisotropicT` with the geometric normal) and three.js (`anisotropyT = tbn[0]·x + tbn[1]·y` with
/// the vertex tangent frame) both build it from the geometric frame. `None` for a normal that is not a
/// direction above the plane.
pub fn frame(texel: &AnalyticTexel) -> Option<([f64; 3], [f64; 3], [f64; 3])> {
    let n = unit(f64s(texel.normal))?;
    if n[2] <= 0.0 {
        return None;
    }
    let (s, c) = f64::from(texel.anisotropy_angle).sin_cos();
    Some((n, [c, s, 0.0], [-s, c, 0.0]))
}

/// α_t and α_b of a texel (module docs), each at least 0.001.
pub fn alphas(texel: &AnalyticTexel) -> (f64, f64) {
    let r = f64::from(texel.roughness.clamp(MIN_ROUGHNESS, 1.0));
    let a = r * r;
    let s = f64::from(texel.anisotropy.clamp(0.0, 1.0));
    let at = a + (1.0 - a) * s * s;
    (at.max(0.001), a.clamp(0.001, 1.0))
}

/// The specular lobe without its Fresnel factor, D · Vis, for unit `l` and `v` in the lobe's frame
/// (`frame`): 0 where N·L or N·V is not positive.
pub fn lobe(
    n: [f64; 3],
    t: [f64; 3],
    b: [f64; 3],
    at: f64,
    ab: f64,
    l: [f64; 3],
    v: [f64; 3],
) -> f64 {
    let nl = dot(n, l);
    let nv = dot(n, v);
    if nl <= 0.0 || nv <= 0.0 {
        return 0.0;
    }
    let Some(h) = unit([l[0] + v[0], l[1] + v[1], l[2] + v[2]]) else {
        return 0.0;
    };
    let a2 = at * ab;
    let f = [ab * dot(t, h), at * dot(b, h), a2 * dot(n, h)];
    let w2 = a2 / dot(f, f);
    let d = a2 * w2 * w2 / PI;
    let gv = nl * length([at * dot(t, v), ab * dot(b, v), nv]);
    let gl = nv * length([at * dot(t, l), ab * dot(b, l), nl]);
    let vis = 0.5 / (gv + gl);
    let r = d * vis;
    if r.is_finite() {
        r
    } else {
        0.0
    }
}

/// Schlick's Fresnel weight (1 − |V·H|)⁵ for unit `l` and `v`.
pub fn schlick_weight(l: [f64; 3], v: [f64; 3]) -> f64 {
    match unit([l[0] + v[0], l[1] + v[1], l[2] + v[2]]) {
        Some(h) => (1.0 - dot(v, h).abs().min(1.0)).powi(5),
        None => 0.0,
    }
}

/// π · BRDF · (N·L) of `texel` for unit tangent-space `light` and `view` (module docs): the value an
/// .abtf file stores for that light, seen from `view`. 0 below either horizon and for NaN inputs.
pub fn reflectance(texel: &AnalyticTexel, light: [f64; 3], view: [f64; 3]) -> [f64; 3] {
    let (Some(l), Some(v)) = (unit(light), unit(view)) else {
        return [0.0; 3];
    };
    if l[2] <= 0.0 || v[2] <= 0.0 {
        return [0.0; 3];
    }
    let Some((n, t, b)) = frame(texel) else {
        return [0.0; 3];
    };
    let nl = dot(n, l);
    if nl <= 0.0 || dot(n, v) <= 0.0 {
        return [0.0; 3];
    }
    let weight = f64::from(texel.specular.clamp(0.0, 1.0));
    let (at, ab) = alphas(texel);
    let spec = if weight > 0.0 {
        lobe(n, t, b, at, ab, l, v)
    } else {
        0.0
    };
    let s = schlick_weight(l, v);
    let fres = texel
        .f0
        .map(|f0| f64::from(f0.clamp(0.0, 1.0)))
        .map(|f0| f0 + (1.0 - f0) * s);
    let mut out = [0.0; 3];
    for c in 0..3 {
        let diffuse = f64::from(texel.diffuse[c].max(0.0));
        let f = diffuse / PI + weight * fres[c] * spec;
        out[c] = PI * f * nl;
    }
    out
}

/// The unit light direction of a grid node at (θ, φ) degrees in the sample's tangent frame (the
/// lookup's convention: φ = atan2(y, x), θ from +z).
pub fn light_direction(theta_deg: f32, phi_deg: f32) -> [f64; 3] {
    let (st, ct) = f64::from(theta_deg).to_radians().sin_cos();
    let (sp, cp) = f64::from(phi_deg).to_radians().sin_cos();
    [st * cp, st * sp, ct]
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOWN: [f64; 3] = [0.0, 0.0, 1.0];

    fn metal() -> AnalyticTexel {
        AnalyticTexel {
            diffuse: [0.05, 0.05, 0.05],
            f0: [0.9, 0.8, 0.6],
            specular: 1.0,
            roughness: 0.3,
            anisotropy: 0.8,
            anisotropy_angle: 0.5,
            normal: [0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn a_lambertian_texel_is_albedo_times_cosine() {
        let t = AnalyticTexel {
            diffuse: [0.8, 0.4, 0.2],
            ..AnalyticTexel::default()
        };
        for theta in [0.0f32, 30.0, 60.0, 89.0] {
            let r = reflectance(&t, light_direction(theta, 40.0), DOWN);
            let c = f64::from(theta).to_radians().cos();
            for k in 0..3 {
                assert!(
                    (r[k] - f64::from(t.diffuse[k]) * c).abs() < 1e-12,
                    "{theta}: {r:?}"
                );
            }
        }
    }

    #[test]
    fn below_the_horizon_at_grazing_and_for_nan_or_zero_inputs_it_is_zero() {
        let t = metal();
        assert_eq!(reflectance(&t, [0.0, 0.3, -0.1], DOWN), [0.0; 3]);
        assert_eq!(reflectance(&t, [1.0, 0.0, 0.0], DOWN), [0.0; 3]);
        assert_eq!(reflectance(&t, [f64::NAN, 0.0, 1.0], DOWN), [0.0; 3]);
        assert_eq!(reflectance(&t, [0.0; 3], DOWN), [0.0; 3]);
        assert_eq!(reflectance(&t, DOWN, [0.0, 0.0, -1.0]), [0.0; 3]);
        let tilted = AnalyticTexel {
            normal: [0.6, 0.0, 0.8],
            ..t
        };
        // Above the plane but below the shading normal's horizon.
        assert_eq!(
            reflectance(&tilted, light_direction(80.0, 180.0), DOWN),
            [0.0; 3]
        );
        let flat = AnalyticTexel {
            normal: [1.0, 0.0, 0.0],
            ..t
        };
        assert_eq!(reflectance(&flat, DOWN, DOWN), [0.0; 3]);
        for theta in [0.0f32, 45.0, 89.9] {
            for phi in [0.0f32, 90.0, 359.9] {
                let r = reflectance(&t, light_direction(theta, phi), DOWN);
                assert!(r.iter().all(|x| x.is_finite() && *x >= 0.0), "{r:?}");
            }
        }
    }

    #[test]
    fn the_lobe_is_symmetric_under_the_half_turn_and_stretched_along_the_anisotropy_direction() {
        let t = metal();
        let a = f64::from(t.anisotropy_angle).to_degrees() as f32;
        let along = reflectance(&t, light_direction(20.0, a), DOWN);
        let back = reflectance(&t, light_direction(20.0, a + 180.0), DOWN);
        let across = reflectance(&t, light_direction(20.0, a + 90.0), DOWN);
        for c in 0..3 {
            assert!((along[c] - back[c]).abs() < 1e-9 * along[c].max(1.0));
            assert!(along[c] > 2.0 * across[c], "{along:?} vs {across:?}");
        }
        // Isotropic: every azimuth the same.
        let iso = AnalyticTexel {
            anisotropy: 0.0,
            ..t
        };
        let r0 = reflectance(&iso, light_direction(25.0, 0.0), DOWN);
        let r1 = reflectance(&iso, light_direction(25.0, 137.0), DOWN);
        assert!((r0[0] - r1[0]).abs() < 1e-9);
    }

    /// The GGX lobe is a distribution: D integrates to 1 over the projected hemisphere of half
    /// vectors (∫ D(h) (N·H) dω_h = 1), anisotropic or not.
    #[test]
    fn the_distribution_is_normalised() {
        for (r, s) in [(0.5f32, 0.0f32), (0.4, 0.7), (0.8, 0.3)] {
            let t = AnalyticTexel {
                roughness: r,
                anisotropy: s,
                anisotropy_angle: 0.3,
                ..metal()
            };
            let (n, tt, b) = frame(&t).unwrap();
            let (at, ab) = alphas(&t);
            let steps = 400;
            let mut sum = 0.0;
            for i in 0..steps {
                let theta = (i as f64 + 0.5) / steps as f64 * PI / 2.0;
                for j in 0..steps {
                    let phi = (j as f64 + 0.5) / steps as f64 * 2.0 * PI;
                    let h = [
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ];
                    let a2 = at * ab;
                    let f = [ab * dot(tt, h), at * dot(b, h), a2 * dot(n, h)];
                    let w2 = a2 / dot(f, f);
                    let d = a2 * w2 * w2 / PI;
                    sum += d * dot(n, h) * theta.sin();
                }
            }
            sum *= (PI / 2.0 / steps as f64) * (2.0 * PI / steps as f64);
            assert!(
                (sum - 1.0).abs() < 0.01,
                "roughness {r} strength {s}: {sum}"
            );
        }
    }

    #[test]
    fn model_names_round_trip() {
        for m in [
            AnalyticModel::Lambert,
            AnalyticModel::Ggx,
            AnalyticModel::GgxAniso,
        ] {
            assert_eq!(AnalyticModel::from_name(m.name()), Some(m));
        }
        assert_eq!(AnalyticModel::from_name("phong"), None);
    }
}
