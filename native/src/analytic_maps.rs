//! The fitted analytic material ([`crate::analytic`]) as 8-bit texture maps: one definition of each
//! map's encoding, shared by `abtf fit` (PNG files, glTF) and the Unity importer (through the C ABI's
//! `abtf_fit_read_map`), so a map reads the same wherever it is used.
//!
//! Every map is RGBA8, one texel per fitted texel, rows bottom first (the material's v = 0 edge first,
//! as the layers and Unity's `Texture2D.SetPixelData`; a PNG writer flips them). "sRGB" channels are
//! IEC 61966-2-1 encoded; the others are linear unorm.
//!
//! | map | R | G | B | A | used by |
//! |---|---|---|---|---|---|
//! | [`FitMap::BaseColor`] | diffuse albedo (sRGB) | 〃 | 〃 | 1 | glTF `baseColorTexture` (metallic 0), HDRP Lit `_BaseColorMap` |
//! | [`FitMap::Normal`] | tangent-space normal x · ½ + ½ (+x = +u) | y (+y = +v: OpenGL, Unity) | z | 1 | glTF `normalTexture`, Unity `_BumpMap` / `_NormalMap` |
//! | [`FitMap::MetallicRoughness`] | 1 | perceptual roughness | metallic 0 | 1 | glTF `metallicRoughnessTexture` |
//! | [`FitMap::SpecularColor`] | F0 / (0.04 · `specular_color_factor`) (sRGB) | 〃 | 〃 | 1 | `KHR_materials_specular.specularColorTexture` |
//! | [`FitMap::Anisotropy`] | direction cos · ½ + ½ | direction sin · ½ + ½ | strength | 1 | `KHR_materials_anisotropy.anisotropyTexture` |
//! | [`FitMap::Residual`] | RMS error / `residual_scale` | 〃 | 〃 | 1 | — (where the model fails) |
//! | [`FitMap::SpecularSmoothness`] | F0 (sRGB) | 〃 | 〃 | smoothness = 1 − roughness | URP Lit Specular workflow and Built-in Standard (Specular setup) `_SpecGlossMap`, HDRP Lit `_SpecularColorMap` (RGB) |
//! | [`FitMap::HdrpMask`] | metallic 0 | occlusion 1 | detail mask 1 | smoothness | HDRP Lit `_MaskMap` |
//! | [`FitMap::EnergyConservingBaseColor`] | diffuse / (1 − max F0) (sRGB) | 〃 | 〃 | 1 | URP Lit / Built-in Standard `_BaseMap` / `_MainTex`, HDRP Lit Specular Color `_BaseColorMap` |
//! | [`FitMap::HdrpAnisoBaseColor`] | metallic-workflow base colour b (sRGB) | 〃 | 〃 | 1 | HDRP Lit Anisotropy `_BaseColorMap` |
//! | [`FitMap::HdrpAnisoMask`] | metallic m | occlusion 1 | detail mask 1 | smoothness of the mean α | HDRP Lit Anisotropy `_MaskMap` |
//! | [`FitMap::HdrpTangent`] | direction cos · ½ + ½ | direction sin · ½ + ½ | ½ (z = 0) | 1 | HDRP Lit `_TangentMap` |
//! | [`FitMap::HdrpAnisotropy`] | HDRP anisotropy a | a | a | 1 | HDRP Lit `_AnisotropyMap` (× `_Anisotropy` = 1) |
//!
//! The last one exists because URP's and Built-in's specular workflow scale the albedo by one minus
//! the specular colour's largest channel (URP `BRDF.hlsl` `InitializeBRDFData`: `oneMinusReflectivity
//! = 1 − ReflectivitySpecular(specular)`; Built-in `UnityStandardUtils.cginc`
//! `EnergyConservationBetweenDiffuseAndSpecular`), and the fitted model does not (three.js's
//! `RE_Direct_Physical`, [`crate::analytic`]): dividing by it first gives the fitted diffuse back
//! (clamped to 1 where max F0 is close to 1).
//!
//! HDRP Lit's Anisotropy material type is a metallic workflow (diffuse = b · (1 − m), F0 = lerp(0.04,
//! b, m): HDRP Lit.hlsl `ComputeDiffuseColor`, `ComputeFresnel0` with `DEFAULT_SPECULAR_VALUE`) with
//! Imageworks' parametrisation of the lobe (SRP core CommonMaterial.hlsl `ConvertValueAnisotropyToValueTB`:
//! α_T = α (1 + a), α_B = α (1 − a), α = perceptual roughness²). The fit's lobe (glTF: α_t = mix(α, 1,
//! s²) along the direction, α_b = α) maps onto it exactly — α = (α_t + α_b) / 2, a = (α_t − α_b) /
//! (α_t + α_b) ≥ 0, the tangent along the direction — and its colours in the least-squares sense:
//! [`metallic_workflow`].

use crate::analytic::{AnalyticModel, AnalyticTexel};
use crate::texel::{linear_to_srgb, srgb_to_linear};

/// One fitted map (module docs' table). The numbers are the C ABI's `AbtfFitMap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum FitMap {
    BaseColor = 0,
    Normal = 1,
    MetallicRoughness = 2,
    SpecularColor = 3,
    Anisotropy = 4,
    Residual = 5,
    SpecularSmoothness = 6,
    HdrpMask = 7,
    EnergyConservingBaseColor = 8,
    HdrpAnisoBaseColor = 9,
    HdrpAnisoMask = 10,
    HdrpTangent = 11,
    HdrpAnisotropy = 12,
}

impl FitMap {
    /// Every map, in code order.
    pub const ALL: [FitMap; 13] = [
        FitMap::BaseColor,
        FitMap::Normal,
        FitMap::MetallicRoughness,
        FitMap::SpecularColor,
        FitMap::Anisotropy,
        FitMap::Residual,
        FitMap::SpecularSmoothness,
        FitMap::HdrpMask,
        FitMap::EnergyConservingBaseColor,
        FitMap::HdrpAnisoBaseColor,
        FitMap::HdrpAnisoMask,
        FitMap::HdrpTangent,
        FitMap::HdrpAnisotropy,
    ];

    /// The map of a C ABI code.
    pub fn from_code(code: u32) -> Option<FitMap> {
        FitMap::ALL.get(code as usize).copied()
    }

    /// Whether R, G and B are sRGB-encoded (the texture is imported as sRGB; A stays linear).
    pub fn srgb(self) -> bool {
        matches!(
            self,
            FitMap::BaseColor
                | FitMap::SpecularColor
                | FitMap::SpecularSmoothness
                | FitMap::EnergyConservingBaseColor
                | FitMap::HdrpAnisoBaseColor
        )
    }
}

/// The scales two maps are encoded with (stored beside the maps: `fit.json`, `AbtfFitInfo`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapScales {
    /// `KHR_materials_specular.specularColorFactor` (R = G = B): [`FitMap::SpecularColor`] holds F0 /
    /// (0.04 · this). At least 1.
    pub specular_color_factor: f64,
    /// The RMS error [`FitMap::Residual`]'s white stands for.
    pub residual_scale: f64,
}

impl MapScales {
    /// The scales `abtf fit` uses: the factor that makes the largest F0 reachable (≥ 1, so a
    /// dielectric's 0.04 keeps full precision) and the residual's 99th percentile.
    pub fn for_fit(texels: &[AnalyticTexel], residual_p99: f64) -> MapScales {
        let f0_max = texels.iter().flat_map(|t| t.f0).fold(0.0f32, f32::max);
        MapScales {
            specular_color_factor: (f64::from(f0_max) / 0.04).max(1.0),
            residual_scale: residual_p99.max(1e-6),
        }
    }
}

fn unorm8(x: f32) -> u8 {
    let x = if x.is_finite() { x } else { 0.0 };
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn srgb8(x: f32) -> u8 {
    (linear_to_srgb(x) * 255.0 + 0.5) as u8
}

/// The metallic-workflow colours closest to a texel's diffuse and F0 (HDRP Lit's Anisotropy type):
/// (base colour b, metallic m) minimising Σ_c (b_c (1 − m) − diffuse_c)² + (0.04 (1 − m) + m b_c −
/// F0_c)², b in [0, 1], m on a grid of 1/64 — for each m the b_c are a one-variable least squares.
/// A dielectric (F0 0.04) gives m = 0 and b = the diffuse; a bare metal (diffuse 0) m = 1 and b = F0.
pub fn metallic_workflow(diffuse: [f32; 3], f0: [f32; 3]) -> ([f32; 3], f32) {
    let mut best = (f64::INFINITY, [0.0f32; 3], 0.0f32);
    for step in 0..=64 {
        let m = f64::from(step) / 64.0;
        let (a, c) = (1.0 - m, 0.04 * (1.0 - m));
        let denom = a * a + m * m;
        let mut b = [0.0f32; 3];
        let mut cost = 0.0;
        for ch in 0..3 {
            let (d, f) = (f64::from(diffuse[ch]), f64::from(f0[ch]));
            let bc = if denom > 0.0 {
                ((a * d + m * (f - c)) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            cost += (bc * a - d).powi(2) + (c + m * bc - f).powi(2);
            b[ch] = bc as f32;
        }
        if cost < best.0 {
            best = (cost, b, m as f32);
        }
    }
    (best.1, best.2)
}

/// HDRP's (α, a) for a texel's lobe (module docs): the mean of the two α, and the anisotropy.
pub fn hdrp_anisotropy(t: &AnalyticTexel) -> (f64, f64) {
    let (at, ab) = crate::analytic::alphas(t);
    let alpha = 0.5 * (at + ab);
    let a = if at + ab > 0.0 {
        (at - ab) / (at + ab)
    } else {
        0.0
    };
    (alpha, a)
}

/// One texel of `map`. `rms` is the texel's RMS error (only [`FitMap::Residual`] reads it).
pub fn encode_texel(map: FitMap, t: &AnalyticTexel, rms: f32, scales: &MapScales) -> [u8; 4] {
    let smooth = unorm8(1.0 - t.roughness);
    match map {
        FitMap::BaseColor => {
            let c = t.diffuse.map(srgb8);
            [c[0], c[1], c[2], 255]
        }
        FitMap::Normal => {
            let n = t.normal.map(|c| unorm8(c * 0.5 + 0.5));
            [n[0], n[1], n[2], 255]
        }
        FitMap::MetallicRoughness => [255, unorm8(t.roughness), 0, 255],
        FitMap::SpecularColor => {
            let s = (0.04 * scales.specular_color_factor) as f32;
            let c = t.f0.map(|c| srgb8(c / s));
            [c[0], c[1], c[2], 255]
        }
        FitMap::Anisotropy => {
            let (s, c) = t.anisotropy_angle.sin_cos();
            [
                unorm8(c * 0.5 + 0.5),
                unorm8(s * 0.5 + 0.5),
                unorm8(t.anisotropy),
                255,
            ]
        }
        FitMap::Residual => {
            let r = unorm8((f64::from(rms) / scales.residual_scale) as f32);
            [r, r, r, 255]
        }
        FitMap::SpecularSmoothness => {
            let c = t.f0.map(srgb8);
            [c[0], c[1], c[2], smooth]
        }
        FitMap::HdrpMask => [0, 255, 255, smooth],
        FitMap::EnergyConservingBaseColor => {
            let reflectivity = t.f0.iter().fold(0.0f32, |m, &c| m.max(c));
            let keep = (1.0 - reflectivity).max(1e-3);
            let c = t.diffuse.map(|d| srgb8(d / keep));
            [c[0], c[1], c[2], 255]
        }
        FitMap::HdrpAnisoBaseColor => {
            let c = metallic_workflow(t.diffuse, t.f0).0.map(srgb8);
            [c[0], c[1], c[2], 255]
        }
        FitMap::HdrpAnisoMask => {
            let m = metallic_workflow(t.diffuse, t.f0).1;
            let (alpha, _) = hdrp_anisotropy(t);
            [unorm8(m), 255, 255, unorm8(1.0 - alpha.sqrt() as f32)]
        }
        FitMap::HdrpTangent => {
            let (s, c) = t.anisotropy_angle.sin_cos();
            [unorm8(c * 0.5 + 0.5), unorm8(s * 0.5 + 0.5), 128, 255]
        }
        FitMap::HdrpAnisotropy => {
            let a = unorm8(hdrp_anisotropy(t).1 as f32);
            [a, a, a, 255]
        }
    }
}

/// The glTF maps' pixels of one texel (RGB of [`FitMap::BaseColor`], [`FitMap::Normal`],
/// [`FitMap::MetallicRoughness`], [`FitMap::SpecularColor`], [`FitMap::Anisotropy`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GltfPixels {
    pub base_color: [u8; 3],
    pub normal: [u8; 3],
    pub metallic_roughness: [u8; 3],
    pub specular_color: [u8; 3],
    pub anisotropy: [u8; 3],
}

/// The texel a glTF viewer reads from those maps: the inverse of [`encode_texel`] for the five glTF
/// maps, up to their 8-bit rounding (the normal renormalised, F0 at most 1). `abtf render --fit` draws
/// the fitted model through it, as the files carry it.
pub fn decode_gltf_texel(
    model: AnalyticModel,
    specular_color_factor: f64,
    p: &GltfPixels,
) -> AnalyticTexel {
    let lin = |v: u8| f32::from(v) / 255.0;
    let srgb = |v: u8| srgb_to_linear(lin(v));
    let n = p.normal.map(|c| lin(c) * 2.0 - 1.0);
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-6);
    let a = p.anisotropy;
    let (dc, ds) = (lin(a[0]) * 2.0 - 1.0, lin(a[1]) * 2.0 - 1.0);
    AnalyticTexel {
        diffuse: p.base_color.map(srgb),
        f0: p
            .specular_color
            .map(|c| (f64::from(srgb(c)) * 0.04 * specular_color_factor).min(1.0) as f32),
        specular: if model == AnalyticModel::Lambert {
            0.0
        } else {
            1.0
        },
        roughness: lin(p.metallic_roughness[1]),
        anisotropy: if model == AnalyticModel::GgxAniso {
            lin(a[2])
        } else {
            0.0
        },
        anisotropy_angle: ds.atan2(dc),
        normal: n.map(|c| c / len),
    }
}

/// The whole `map`, texel for texel (the texels' order: rows bottom first).
pub fn encode(
    map: FitMap,
    texels: &[AnalyticTexel],
    rms: &[f32],
    scales: &MapScales,
) -> Vec<[u8; 4]> {
    texels
        .iter()
        .enumerate()
        .map(|(i, t)| encode_texel(map, t, rms.get(i).copied().unwrap_or(0.0), scales))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texel::srgb_to_linear;

    fn texel() -> AnalyticTexel {
        AnalyticTexel {
            diffuse: [0.2, 0.3, 0.05],
            f0: [0.5, 0.6, 0.7],
            specular: 1.0,
            roughness: 0.25,
            anisotropy: 0.8,
            anisotropy_angle: 1.0,
            normal: [0.6, 0.0, 0.8],
        }
    }

    #[test]
    fn each_map_decodes_back_to_the_texel_it_encodes() {
        let t = texel();
        let scales = MapScales::for_fit(&[t], 0.1);
        let lin = |v: u8| f32::from(v) / 255.0;
        let srgb = |v: u8| srgb_to_linear(lin(v));
        let near = |a: f32, b: f32, tol: f32| assert!((a - b).abs() <= tol, "{a} vs {b}");
        let base = encode_texel(FitMap::BaseColor, &t, 0.0, &scales);
        near(srgb(base[0]), 0.2, 0.003);
        let n = encode_texel(FitMap::Normal, &t, 0.0, &scales);
        near(lin(n[0]) * 2.0 - 1.0, 0.6, 0.005);
        near(lin(n[2]) * 2.0 - 1.0, 0.8, 0.005);
        let s = encode_texel(FitMap::SpecularColor, &t, 0.0, &scales);
        near(
            srgb(s[2]) * 0.04 * scales.specular_color_factor as f32,
            0.7,
            0.003,
        );
        let a = encode_texel(FitMap::Anisotropy, &t, 0.0, &scales);
        near(
            (lin(a[1]) * 2.0 - 1.0).atan2(lin(a[0]) * 2.0 - 1.0),
            1.0,
            0.01,
        );
        near(lin(a[2]), 0.8, 0.003);
        let ss = encode_texel(FitMap::SpecularSmoothness, &t, 0.0, &scales);
        near(srgb(ss[1]), 0.6, 0.003);
        near(lin(ss[3]), 0.75, 0.003);
        assert_eq!(encode_texel(FitMap::HdrpMask, &t, 0.0, &scales)[3], ss[3]);
        // URP / Built-in scale the albedo by 1 − max F0 again: the map undoes it.
        let ec = encode_texel(FitMap::EnergyConservingBaseColor, &t, 0.0, &scales);
        near(srgb(ec[1]) * (1.0 - 0.7), 0.3, 0.003);
        let r = encode_texel(FitMap::Residual, &t, 0.05, &scales);
        near(lin(r[0]), 0.5, 0.003);
    }

    #[test]
    fn hdrps_anisotropic_lobe_is_the_fits_and_its_metallic_colours_fit_both_ends() {
        let t = texel();
        let (at, ab) = crate::analytic::alphas(&t);
        let (alpha, a) = hdrp_anisotropy(&t);
        // Imageworks: α_T = α (1 + a), α_B = α (1 − a).
        assert!((alpha * (1.0 + a) - at).abs() < 1e-9 && (alpha * (1.0 - a) - ab).abs() < 1e-9);
        assert!(a > 0.0);
        let (b, m) = metallic_workflow([0.3, 0.2, 0.1], [0.04; 3]);
        assert_eq!(m, 0.0);
        assert!((b[0] - 0.3).abs() < 1e-6 && (b[2] - 0.1).abs() < 1e-6);
        let (b, m) = metallic_workflow([0.0; 3], [0.9, 0.6, 0.3]);
        assert_eq!(m, 1.0);
        assert!((b[0] - 0.9).abs() < 1e-6 && (b[2] - 0.3).abs() < 1e-6);
        let scales = MapScales::for_fit(&[t], 0.1);
        let tangent = encode_texel(FitMap::HdrpTangent, &t, 0.0, &scales);
        let anis = encode_texel(FitMap::Anisotropy, &t, 0.0, &scales);
        assert_eq!(
            (tangent[0], tangent[1], tangent[2]),
            (anis[0], anis[1], 128)
        );
    }

    #[test]
    fn the_gltf_maps_decode_to_the_texel_they_encode() {
        let t = texel();
        let scales = MapScales::for_fit(&[t], 0.1);
        let rgb = |m: FitMap| {
            let p = encode_texel(m, &t, 0.0, &scales);
            [p[0], p[1], p[2]]
        };
        let d = decode_gltf_texel(
            AnalyticModel::GgxAniso,
            scales.specular_color_factor,
            &GltfPixels {
                base_color: rgb(FitMap::BaseColor),
                normal: rgb(FitMap::Normal),
                metallic_roughness: rgb(FitMap::MetallicRoughness),
                specular_color: rgb(FitMap::SpecularColor),
                anisotropy: rgb(FitMap::Anisotropy),
            },
        );
        let near = |a: f32, b: f32| assert!((a - b).abs() < 0.01, "{a} vs {b}: {d:?}");
        for c in 0..3 {
            near(d.diffuse[c], t.diffuse[c]);
            near(d.f0[c], t.f0[c]);
            near(d.normal[c], t.normal[c]);
        }
        near(d.roughness, t.roughness);
        near(d.anisotropy, t.anisotropy);
        near(d.anisotropy_angle, t.anisotropy_angle);
        assert_eq!(d.specular, 1.0);
    }

    #[test]
    fn codes_round_trip_and_nan_encodes_as_zero() {
        for m in FitMap::ALL {
            assert_eq!(FitMap::from_code(m as u32), Some(m));
        }
        assert_eq!(FitMap::from_code(FitMap::ALL.len() as u32), None);
        let mut t = texel();
        t.roughness = f32::NAN;
        let scales = MapScales::for_fit(&[t], 0.1);
        assert_eq!(
            encode_texel(FitMap::MetallicRoughness, &t, 0.0, &scales)[1],
            0
        );
    }
}
