//! The compute pipeline of `shaders/lookup_cs.hlsl`: its bindings, the item and result layouts (mirrors
//! of the HLSL structs), and one dispatch over a batch of items.

use crate::compute::ComputeObjects;
use crate::context::Gpu;
use crate::resources::{bytes_of, HostBuffer, LayerImage, LayerSampler};
use crate::Result;
use abtf::MaterialFile;
use ash::vk;
use std::time::Duration;

/// One query: `Item` in lookup_cs.hlsl (64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Item {
    /// Tangent-space light, xyz (w unused).
    pub light: [f32; 4],
    /// Tangent-space view, xyz (w unused).
    pub view: [f32; 4],
    /// u, v, fall-off strength, fall-off exponent.
    pub uv_falloff: [f32; 4],
    /// x: interpolation mode (0 nearest, 1 bilinear).
    pub mode: [u32; 4],
}

/// One answer: `Result` in lookup_cs.hlsl (80 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuResult {
    pub layer: [u32; 4],
    pub weight: [f32; 4],
    /// Evaluated linear RGB from one array (w is 0).
    pub rgb: [f32; 4],
    /// The same from the four-array variant.
    pub rgb_split: [f32; 4],
    /// x: tap count; y: 1 when `AbtfEvaluate` agreed bit for bit with the pieces.
    pub count: [u32; 4],
}

/// `AbtfGrid` in abtf.hlsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfGrid {
    pub theta_count: u32,
    pub phi_count: u32,
    pub pole_layer: u32,
    pub layers_per_array: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
struct Params {
    grid: AbtfGrid,
    split_grid: AbtfGrid,
    item_count: u32,
    lod: f32,
    pad: [u32; 2],
}

/// One Catmull-Rom answer: `WideResult` in lookup16_cs.hlsl (128 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WideResult {
    /// rows, cols, pole-row mask, 1 when `AbtfEvaluate16` agreed bit for bit with the pieces.
    pub head: [u32; 4],
    /// `layers[row * 4 + col]`.
    pub layers: [u32; 16],
    pub row_weights: [f32; 4],
    pub col_weights: [f32; 4],
    /// Evaluated RGB, then the scale.
    pub rgb_scale: [f32; 4],
}

const _: () = {
    assert!(std::mem::size_of::<WideResult>() == 128);
    assert!(std::mem::size_of::<Item>() == 64);
    assert!(std::mem::size_of::<GpuResult>() == 80);
    assert!(std::mem::size_of::<Params>() == 48);
};

/// A material on the GPU: its layers, the sampler, the angle lists and both grids.
pub struct GpuMaterial<'g> {
    pub image: LayerImage<'g>,
    pub sampler: LayerSampler<'g>,
    pub(crate) theta: HostBuffer<'g>,
    pub(crate) phi: HostBuffer<'g>,
    /// The remap table (binding 11): the identity for a whole material.
    remap: HostBuffer<'g>,
    pub grid: AbtfGrid,
    pub split_grid: AbtfGrid,
}

impl<'g> GpuMaterial<'g> {
    /// Uploads `file`; the split views use ⌈layers / 4⌉ layers per array, so all four arrays are used
    /// whenever there are at least four layers.
    pub fn upload(gpu: &'g Gpu, file: &MaterialFile) -> Result<Self> {
        let all = abtf::LayerSubset::all(file.slice_count()).map_err(|e| e.to_string())?;
        GpuMaterial::upload_subset(gpu, file, &all)
    }

    /// Uploads only `subset`'s layers, compacted, with its remap table at binding 11 (for shaders
    /// compiled with `ABTF_LAYER_REMAP`).
    pub fn upload_subset(
        gpu: &'g Gpu,
        file: &MaterialFile,
        subset: &abtf::LayerSubset,
    ) -> Result<Self> {
        let g = file.grid();
        let n = subset.len() as u32;
        let per = n.div_ceil(4).max(1);
        let remap: Vec<u8> = subset
            .remap()
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        let floats = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let grid = AbtfGrid {
            theta_count: g.theta_count(),
            phi_count: g.phi_count(),
            pole_layer: g.pole_node(),
            layers_per_array: file.slice_count(),
        };
        Ok(GpuMaterial {
            image: LayerImage::upload_layers(gpu, file, subset.layers(), per)?,
            remap: HostBuffer::with_bytes(gpu, &remap, usage)?,
            sampler: LayerSampler::new(gpu)?,
            theta: HostBuffer::with_bytes(gpu, &floats(g.theta_deg()), usage)?,
            phi: HostBuffer::with_bytes(gpu, &floats(g.phi_deg()), usage)?,
            grid,
            split_grid: AbtfGrid {
                layers_per_array: per,
                ..grid
            },
        })
    }
}

/// The compiled compute pipeline and its descriptor set.
pub struct LookupPipeline<'g> {
    c: ComputeObjects<'g>,
}

/// (binding, type) of lookup_cs.hlsl and lookup16_cs.hlsl, in binding order (11: the remap table).
const BINDINGS: [(u32, vk::DescriptorType); 12] = [
    (0, vk::DescriptorType::UNIFORM_BUFFER),
    (1, vk::DescriptorType::STORAGE_BUFFER),
    (2, vk::DescriptorType::STORAGE_BUFFER),
    (3, vk::DescriptorType::STORAGE_BUFFER),
    (4, vk::DescriptorType::STORAGE_BUFFER),
    (5, vk::DescriptorType::SAMPLED_IMAGE),
    (6, vk::DescriptorType::SAMPLER),
    (7, vk::DescriptorType::SAMPLED_IMAGE),
    (8, vk::DescriptorType::SAMPLED_IMAGE),
    (9, vk::DescriptorType::SAMPLED_IMAGE),
    (10, vk::DescriptorType::SAMPLED_IMAGE),
    (11, vk::DescriptorType::STORAGE_BUFFER),
];

/// Threads per workgroup (numthreads in lookup_cs.hlsl).
const GROUP: u32 = 64;

impl<'g> LookupPipeline<'g> {
    /// Builds the pipeline from SPIR-V words of lookup_cs.hlsl.
    pub fn new(gpu: &'g Gpu, spirv: &[u32]) -> Result<Self> {
        Ok(LookupPipeline {
            c: ComputeObjects::new(gpu, spirv, &BINDINGS)?,
        })
    }

    /// Runs every item against `material` and returns one result per item, plus the GPU time of the
    /// dispatch measured with timestamp queries.
    pub fn run(
        &self,
        material: &GpuMaterial<'_>,
        items: &[Item],
        lod: f32,
    ) -> Result<(Vec<GpuResult>, Duration)> {
        let (raw, t) = self.dispatch(material, items, lod, 80)?;
        let results = raw
            .chunks_exact(80)
            .map(|c| {
                let word = |i: usize| {
                    u32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])
                };
                let f = |i: usize| f32::from_bits(word(i));
                GpuResult {
                    layer: [word(0), word(1), word(2), word(3)],
                    weight: [f(4), f(5), f(6), f(7)],
                    rgb: [f(8), f(9), f(10), f(11)],
                    rgb_split: [f(12), f(13), f(14), f(15)],
                    count: [word(16), word(17), word(18), word(19)],
                }
            })
            .collect();
        Ok((results, t))
    }

    /// [`LookupPipeline::run`] for a pipeline of lookup16_cs.hlsl: one [`WideResult`] per item.
    pub fn run_wide(
        &self,
        material: &GpuMaterial<'_>,
        items: &[Item],
        lod: f32,
    ) -> Result<(Vec<WideResult>, Duration)> {
        let (raw, t) = self.dispatch(material, items, lod, 128)?;
        let results = raw
            .chunks_exact(128)
            .map(|c| {
                let word = |i: usize| {
                    u32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])
                };
                let f = |i: usize| f32::from_bits(word(i));
                WideResult {
                    head: [word(0), word(1), word(2), word(3)],
                    layers: std::array::from_fn(|k| word(4 + k)),
                    row_weights: [f(20), f(21), f(22), f(23)],
                    col_weights: [f(24), f(25), f(26), f(27)],
                    rgb_scale: [f(28), f(29), f(30), f(31)],
                }
            })
            .collect();
        Ok((results, t))
    }

    /// Dispatches over every item; returns `result_bytes` per item and the GPU time. A batch too big
    /// for one storage-buffer binding (`maxStorageBufferRange`, 128 MiB on lavapipe: a Full HD frame of
    /// 80-byte results is 166 MB) goes in several dispatches, their GPU times summed.
    fn dispatch(
        &self,
        material: &GpuMaterial<'_>,
        items: &[Item],
        lod: f32,
        result_bytes: usize,
    ) -> Result<(Vec<u8>, Duration)> {
        let range = self.c.gpu.properties.limits.max_storage_buffer_range as usize;
        let per_item = result_bytes.max(std::mem::size_of::<Item>());
        let batch = ((range / per_item) / GROUP as usize * GROUP as usize).max(GROUP as usize);
        if items.len() <= batch {
            return self.dispatch_one(material, items, lod, result_bytes);
        }
        let mut out = Vec::with_capacity(items.len() * result_bytes);
        let mut total = Duration::ZERO;
        for chunk in items.chunks(batch) {
            let (bytes, t) = self.dispatch_one(material, chunk, lod, result_bytes)?;
            out.extend_from_slice(&bytes);
            total += t;
        }
        Ok((out, total))
    }

    /// One dispatch of at most one binding's worth of items.
    fn dispatch_one(
        &self,
        material: &GpuMaterial<'_>,
        items: &[Item],
        lod: f32,
        result_bytes: usize,
    ) -> Result<(Vec<u8>, Duration)> {
        let gpu = self.c.gpu;
        let params = Params {
            grid: material.grid,
            split_grid: material.split_grid,
            item_count: items.len() as u32,
            lod,
            pad: [0; 2],
        };
        let ubo = HostBuffer::with_bytes(
            gpu,
            bytes_of(std::slice::from_ref(&params)),
            vk::BufferUsageFlags::UNIFORM_BUFFER,
        )?;
        let input =
            HostBuffer::with_bytes(gpu, bytes_of(items), vk::BufferUsageFlags::STORAGE_BUFFER)?;
        let out_len = (items.len() * result_bytes).max(result_bytes);
        let output = HostBuffer::new(gpu, out_len as u64, vk::BufferUsageFlags::STORAGE_BUFFER)?;

        let buffer = |b: &HostBuffer<'_>| vk::DescriptorBufferInfo {
            buffer: b.buffer,
            offset: 0,
            range: vk::WHOLE_SIZE,
        };
        let buffers = [
            buffer(&ubo),
            buffer(&material.theta),
            buffer(&material.phi),
            buffer(&input),
            buffer(&output),
        ];
        let remap = [buffer(&material.remap)];
        let image = |v: vk::ImageView| vk::DescriptorImageInfo {
            sampler: vk::Sampler::null(),
            image_view: v,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        };
        let img = &material.image;
        let images = [
            image(img.whole),
            image(img.split[0]),
            image(img.split[1]),
            image(img.split[2]),
            image(img.split[3]),
        ];
        let sampler = [vk::DescriptorImageInfo {
            sampler: material.sampler.sampler,
            image_view: vk::ImageView::null(),
            image_layout: vk::ImageLayout::UNDEFINED,
        }];
        let mut writes = Vec::new();
        for (i, &(binding, ty)) in BINDINGS.iter().enumerate() {
            let w = vk::WriteDescriptorSet::default()
                .dst_set(self.c.set)
                .dst_binding(binding)
                .descriptor_type(ty);
            writes.push(match ty {
                vk::DescriptorType::STORAGE_BUFFER if binding == 11 => w.buffer_info(&remap),
                vk::DescriptorType::UNIFORM_BUFFER | vk::DescriptorType::STORAGE_BUFFER => {
                    w.buffer_info(std::slice::from_ref(&buffers[i]))
                }
                vk::DescriptorType::SAMPLER => w.image_info(&sampler),
                _ => {
                    let k = if binding == 5 {
                        0
                    } else {
                        binding as usize - 6
                    };
                    w.image_info(std::slice::from_ref(&images[k]))
                }
            });
        }
        let groups = (items.len() as u32).div_ceil(GROUP);
        let t = self.c.dispatch(&writes, groups)?;

        Ok((output.read(items.len() * result_bytes), t))
    }
}
