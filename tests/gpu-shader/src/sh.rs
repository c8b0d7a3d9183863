//! The environment-light compute pipeline (`shaders/sh_cs.hlsl` over `shaders/abtf_sh.hlsl`): a
//! material's SH coefficients (what `abtf_sh_project` writes: 7 RGBA16F slices) on the GPU, one dispatch
//! over a batch of texels and frames under one Unity probe.

use crate::compute::{rgb_records, ComputeObjects};
use crate::context::Gpu;
use crate::resources::{image_info, sampler_info, LayerImage, LayerSampler};
use crate::Result;
use abtf::sh::{UnitySh, SH_SLICES};
use ash::vk;
use std::path::Path;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
struct Params {
    probe: [[f32; 4]; 7],
    item_count: u32,
    pad: [u32; 3],
}

const _: () = assert!(std::mem::size_of::<Params>() == 128);

/// One texel to shade: `Item` in sh_cs.hlsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShItem {
    /// u, v, lod, unused.
    pub uv_lod: [f32; 4],
    /// Tangent, bitangent, normal in world space (w unused).
    pub t: [f32; 4],
    pub b: [f32; 4],
    pub n: [f32; 4],
}

const BINDINGS: [(u32, vk::DescriptorType); 5] = [
    (0, vk::DescriptorType::UNIFORM_BUFFER),
    (1, vk::DescriptorType::STORAGE_BUFFER),
    (2, vk::DescriptorType::STORAGE_BUFFER),
    (3, vk::DescriptorType::SAMPLED_IMAGE),
    (4, vk::DescriptorType::SAMPLER),
];

/// A material's SH coefficients on the GPU.
pub struct ShGpuImage<'g> {
    image: LayerImage<'g>,
    sampler: LayerSampler<'g>,
}

impl<'g> ShGpuImage<'g> {
    /// `bytes`: `abtf_sh_project`'s output for a `w × h` mip.
    pub fn upload(gpu: &'g Gpu, w: u32, h: u32, bytes: &[u8]) -> Result<Self> {
        Ok(ShGpuImage {
            image: LayerImage::upload_bytes(
                gpu,
                w,
                h,
                SH_SLICES,
                vk::Format::R16G16B16A16_SFLOAT,
                bytes,
                SH_SLICES,
            )?,
            sampler: LayerSampler::new(gpu)?,
        })
    }
}

/// The compiled sh_cs.hlsl pipeline.
pub struct ShPipeline<'g> {
    c: ComputeObjects<'g>,
}

impl<'g> ShPipeline<'g> {
    pub fn new(gpu: &'g Gpu, spirv: &[u32]) -> Result<Self> {
        Ok(ShPipeline {
            c: ComputeObjects::new(gpu, spirv, &BINDINGS)?,
        })
    }

    /// The ambient RGB of every item under `probe`.
    pub fn run(
        &self,
        m: &ShGpuImage<'_>,
        probe: &UnitySh,
        items: &[ShItem],
    ) -> Result<Vec<[f32; 3]>> {
        let params = Params {
            probe: *probe,
            item_count: items.len() as u32,
            pad: [0; 3],
        };
        let images = [image_info(m.image.whole), sampler_info(m.sampler.sampler)];
        let (raw, _) = self
            .c
            .run_batch(&BINDINGS, &params, &[], items, 16, &images)?;
        Ok(rgb_records(&raw, 16))
    }
}

/// The compute entry of the SH harness.
pub fn sh_entry() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/sh_cs.hlsl")
}
