//! The HDRP light loop on one pixel (`shaders/hdrp_lights_cs.hlsl`) and its CPU model: what
//! `unity-package/Shaders/AbtfHDRP.shader` computes for a light list — directional, point, spot,
//! rectangle and tube lights in HDRP's physical units, each light's measured response (the CPU
//! reference, `abtf_evaluate_with_falloff`) × colour × attenuation × shadow, summed, × the exposure.
//!
//! The model's parts and where the shader gets each:
//! - the response: ours (AbtfShadeLight → the lookup of shaders/abtf.hlsl);
//! - directional lights: L = −forward, no attenuation (HDRP's EvaluateLight_Directional, cookies aside);
//! - point and spot lights: HDRP's EvaluateLight_Punctual — the range window
//!   saturate(bias − (d² · scale)²)² over d², and for a cone spot saturate(cos · angleScale +
//!   angleOffset)² (CommonLighting.hlsl PunctualLightAttenuation, HDRP 17.0.3 lines 123-141);
//! - rectangle and tube lights: ours (AbtfHDRPLights.hlsl `AbtfAreaLightIntensity`: a point at the
//!   emitter's centre sending L·w·h·cos (rectangle, one-sided) or L·ℓ (tube)), with HDRP's range window;
//! - the exposure: × GetCurrentExposureMultiplier() after the loop (ShaderPassForward.hlsl).

use crate::compute::{rgb_records, ComputeObjects};
use crate::context::Gpu;
use crate::pipeline::{AbtfGrid, GpuMaterial};
use crate::reference::CpuMaterial;
use crate::resources::{image_info, sampler_info};
use crate::Result;
use ash::vk;
use std::path::Path;

/// Lights per dispatch (HDRP_MAX_LIGHTS in hdrp_lights_cs.hlsl).
pub const MAX_LIGHTS: usize = 8;

/// HDRP's GPULIGHTTYPE_* (LightDefinition.cs.hlsl lines 42-49) for the kinds modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightKind {
    Directional = 0,
    Point = 1,
    Spot = 2,
    Tube = 5,
    Rectangle = 6,
}

/// One HDRP light, in HDRP's units (colour: lux for a directional light, candela for punctual ones,
/// nits for area lights; metres).
#[derive(Clone, Copy, Debug)]
pub struct HdrpLight {
    pub kind: LightKind,
    pub position: [f32; 3],
    /// Where a directional light travels; a spot's or rectangle's axis.
    pub forward: [f32; 3],
    pub color: [f32; 3],
    /// HDRP's range attenuation: 1 / range², and 1 (HDRP's LightData rangeAttenuationScale / Bias).
    pub range_scale: f32,
    pub range_bias: f32,
    /// A spot's angleScale / angleOffset (HDRP: 1 / (cos inner − cos outer), −cos outer × scale).
    pub angle_scale: f32,
    pub angle_offset: f32,
    /// Rectangle: width, height; tube: length, 0.
    pub size: [f32; 2],
    /// The shadow factor HDRP's shadow maps give at the pixel, [0, 1].
    pub shadow: f32,
}

impl HdrpLight {
    pub fn directional(forward: [f32; 3], lux: [f32; 3], shadow: f32) -> Self {
        HdrpLight {
            kind: LightKind::Directional,
            position: [0.0; 3],
            forward,
            color: lux,
            range_scale: 0.0,
            range_bias: 1.0,
            angle_scale: 0.0,
            angle_offset: 1.0,
            size: [0.0; 2],
            shadow,
        }
    }

    /// A point light at `position` with HDRP's range attenuation for `range` metres.
    pub fn point(position: [f32; 3], candela: [f32; 3], range: f32, shadow: f32) -> Self {
        HdrpLight {
            kind: LightKind::Point,
            position,
            forward: [0.0, 0.0, -1.0],
            color: candela,
            range_scale: 1.0 / (range * range),
            range_bias: 1.0,
            angle_scale: 0.0,
            angle_offset: 1.0,
            size: [0.0; 2],
            shadow,
        }
    }

    /// A cone spot with HDRP's angle attenuation between `inner_deg` and `outer_deg` (half angles).
    pub fn spot(
        position: [f32; 3],
        forward: [f32; 3],
        candela: [f32; 3],
        range: f32,
        inner_deg: f32,
        outer_deg: f32,
        shadow: f32,
    ) -> Self {
        let (ci, co) = (inner_deg.to_radians().cos(), outer_deg.to_radians().cos());
        let scale = 1.0 / (ci - co).max(1e-4);
        HdrpLight {
            kind: LightKind::Spot,
            angle_scale: scale,
            angle_offset: -co * scale,
            forward,
            ..HdrpLight::point(position, candela, range, shadow)
        }
    }

    pub fn rectangle(
        position: [f32; 3],
        forward: [f32; 3],
        nits: [f32; 3],
        size: [f32; 2],
        range: f32,
    ) -> Self {
        HdrpLight {
            kind: LightKind::Rectangle,
            forward,
            size,
            ..HdrpLight::point(position, nits, range, 1.0)
        }
    }

    pub fn tube(position: [f32; 3], nits: [f32; 3], length: f32, range: f32) -> Self {
        HdrpLight {
            kind: LightKind::Tube,
            size: [length, 0.0],
            ..HdrpLight::point(position, nits, range, 1.0)
        }
    }

    fn gpu(&self) -> GpuLight {
        GpuLight {
            position_type: [
                self.position[0],
                self.position[1],
                self.position[2],
                self.kind as u32 as f32,
            ],
            forward_scale: [
                self.forward[0],
                self.forward[1],
                self.forward[2],
                self.range_scale,
            ],
            color_bias: [self.color[0], self.color[1], self.color[2], self.range_bias],
            shape: [
                self.angle_scale,
                self.angle_offset,
                self.size[0],
                self.size[1],
            ],
            shadow: [self.shadow, 0.0, 0.0, 0.0],
        }
    }
}

/// `Light` in hdrp_lights_cs.hlsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
struct GpuLight {
    position_type: [f32; 4],
    forward_scale: [f32; 4],
    color_bias: [f32; 4],
    shape: [f32; 4],
    shadow: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
struct Params {
    grid: AbtfGrid,
    item_count: u32,
    light_count: u32,
    exposure: f32,
    lod: f32,
    lights: [GpuLight; MAX_LIGHTS],
}

const _: () = assert!(std::mem::size_of::<Params>() == 32 + 80 * MAX_LIGHTS);

/// One pixel: `Item` in hdrp_lights_cs.hlsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HdrpPixel {
    /// x, y on the sample plane (z = 0, metres); u, v.
    pub position_uv: [f32; 4],
    /// Toward the camera (w unused).
    pub view: [f32; 4],
    /// Fall-off strength, exponent, interpolation mode (0 nearest, 1 bilinear), unused.
    pub falloff: [f32; 4],
}

const BINDINGS: [(u32, vk::DescriptorType); 7] = [
    (0, vk::DescriptorType::UNIFORM_BUFFER),
    (1, vk::DescriptorType::STORAGE_BUFFER),
    (2, vk::DescriptorType::STORAGE_BUFFER),
    (3, vk::DescriptorType::STORAGE_BUFFER),
    (4, vk::DescriptorType::STORAGE_BUFFER),
    (5, vk::DescriptorType::SAMPLED_IMAGE),
    (6, vk::DescriptorType::SAMPLER),
];

/// The compiled hdrp_lights_cs.hlsl pipeline.
pub struct HdrpPipeline<'g> {
    c: ComputeObjects<'g>,
}

impl<'g> HdrpPipeline<'g> {
    pub fn new(gpu: &'g Gpu, spirv: &[u32]) -> Result<Self> {
        Ok(HdrpPipeline {
            c: ComputeObjects::new(gpu, spirv, &BINDINGS)?,
        })
    }

    /// The exposed linear RGB of every pixel under `lights` (at most [`MAX_LIGHTS`]).
    pub fn run(
        &self,
        material: &GpuMaterial<'_>,
        lights: &[HdrpLight],
        exposure: f32,
        pixels: &[HdrpPixel],
    ) -> Result<Vec<[f32; 3]>> {
        if lights.len() > MAX_LIGHTS {
            return Err(format!(
                "{} lights: the harness takes {MAX_LIGHTS}",
                lights.len()
            ));
        }
        let mut params = Params {
            grid: material.grid,
            item_count: pixels.len() as u32,
            light_count: lights.len() as u32,
            exposure,
            lod: 0.0,
            lights: [GpuLight::default(); MAX_LIGHTS],
        };
        for (slot, l) in params.lights.iter_mut().zip(lights) {
            *slot = l.gpu();
        }
        let images = [
            image_info(material.image.whole),
            sampler_info(material.sampler.sampler),
        ];
        let (raw, _) = self.c.run_batch(
            &BINDINGS,
            &params,
            &[&material.theta, &material.phi],
            pixels,
            16,
            &images,
        )?;
        Ok(rgb_records(&raw, 16))
    }
}

/// HDRP's range window (SRP core CommonLighting.hlsl SmoothDistanceWindowing, lines 82-97).
fn range_window(dist_sq: f64, scale: f64, bias: f64) -> f64 {
    let x = dist_sq * scale;
    let f = (bias - x * x).clamp(0.0, 1.0);
    f * f
}

/// The direction to `l` from `p` and the light's attenuation there (the module docs' rules), in f64.
pub fn light_at(l: &HdrpLight, p: [f64; 3]) -> ([f64; 3], f64) {
    let f = l.forward.map(f64::from);
    if l.kind == LightKind::Directional {
        return ([-f[0], -f[1], -f[2]], 1.0);
    }
    let d = [
        f64::from(l.position[0]) - p[0],
        f64::from(l.position[1]) - p[1],
        f64::from(l.position[2]) - p[2],
    ];
    let dist_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let inv = 1.0 / dist_sq.max(1e-12).sqrt();
    let dir = d.map(|x| x * inv);
    let window = range_window(dist_sq, f64::from(l.range_scale), f64::from(l.range_bias));
    let attenuation = match l.kind {
        LightKind::Point | LightKind::Spot => {
            let mut a = window / dist_sq.max(1e-4);
            if l.kind == LightKind::Spot {
                let cos = -(dir[0] * f[0] + dir[1] * f[1] + dir[2] * f[2]);
                let c =
                    (cos * f64::from(l.angle_scale) + f64::from(l.angle_offset)).clamp(0.0, 1.0);
                a *= c * c;
            }
            a
        }
        LightKind::Rectangle => {
            let facing = (-(dir[0] * f[0] + dir[1] * f[1] + dir[2] * f[2])).max(0.0);
            let area = f64::from(l.size[0].max(0.0)) * f64::from(l.size[1].max(0.0));
            area * facing * window / dist_sq.max(1e-12)
        }
        LightKind::Tube => f64::from(l.size[0].max(0.0)) * window / dist_sq.max(1e-12),
        LightKind::Directional => unreachable!("handled above"),
    };
    (dir, attenuation)
}

/// What the HDRP shader computes at `pixel` (the module docs): Σ response × colour × attenuation ×
/// shadow, × `exposure`, with the response from the CPU reference.
pub fn model(
    cpu: &CpuMaterial,
    lights: &[HdrpLight],
    exposure: f32,
    pixel: &HdrpPixel,
) -> Result<[f32; 3]> {
    let p = [
        f64::from(pixel.position_uv[0]),
        f64::from(pixel.position_uv[1]),
        0.0,
    ];
    let uv = [pixel.position_uv[2], pixel.position_uv[3]];
    let view = [pixel.view[0], pixel.view[1], pixel.view[2]];
    let mut sum = [0f64; 3];
    for l in lights {
        let (dir, attenuation) = light_at(l, p);
        let (st, rgb) = cpu.evaluate(
            uv,
            dir.map(|x| x as f32),
            view,
            pixel.falloff[2] as u32,
            [pixel.falloff[0], pixel.falloff[1]],
        );
        if st != abtf_ffi::ffi::AbtfStatus::Ok {
            return Err(format!("abtf_evaluate_with_falloff: {st:?}"));
        }
        for c in 0..3 {
            sum[c] += f64::from(rgb[c]) * f64::from(l.color[c]) * attenuation * f64::from(l.shadow);
        }
    }
    Ok(sum.map(|x| (x * f64::from(exposure)) as f32))
}

/// The compute entry of the HDRP harness.
pub fn hdrp_entry() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/hdrp_lights_cs.hlsl")
}
