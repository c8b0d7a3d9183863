//! The Vulkan objects every compute entry of the harness needs — shader module, descriptor set layout
//! and set, pipeline layout and pipeline, a timestamp query pool — and one timed dispatch. The lookup
//! and PCA pipelines differ only in their bindings and in what they write into the set.

use crate::context::Gpu;
use crate::resources::{buffer_info, bytes_of, HostBuffer};
use crate::Result;
use ash::vk;
use std::time::Duration;

/// A compiled compute pipeline with one descriptor set of `bindings`.
pub struct ComputeObjects<'g> {
    pub gpu: &'g Gpu,
    module: vk::ShaderModule,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    /// The descriptor set; its contents are written by the caller before each [`Self::dispatch`].
    pub set: vk::DescriptorSet,
    timestamps: vk::QueryPool,
}

impl<'g> ComputeObjects<'g> {
    /// Builds the pipeline from SPIR-V words with entry `main` and a set of `bindings` = (binding,
    /// type), one descriptor each; the pool holds exactly those descriptors.
    pub fn new(
        gpu: &'g Gpu,
        spirv: &[u32],
        bindings: &[(u32, vk::DescriptorType)],
    ) -> Result<Self> {
        let d = &gpu.device;
        let mut p = ComputeObjects {
            gpu,
            module: vk::ShaderModule::null(),
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            timestamps: vk::QueryPool::null(),
        };
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for &(_, ty) in bindings {
            match sizes.iter_mut().find(|s| s.ty == ty) {
                Some(s) => s.descriptor_count += 1,
                None => sizes.push(vk::DescriptorPoolSize {
                    ty,
                    descriptor_count: 1,
                }),
            }
        }
        // SAFETY: valid create infos on a live device; on error Drop destroys what exists.
        unsafe {
            p.module = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(spirv), None)
                .map_err(|e| format!("vkCreateShaderModule: {e}"))?;
            let bindings: Vec<_> = bindings
                .iter()
                .map(|&(b, t)| {
                    vk::DescriptorSetLayoutBinding::default()
                        .binding(b)
                        .descriptor_type(t)
                        .descriptor_count(1)
                        .stage_flags(vk::ShaderStageFlags::COMPUTE)
                })
                .collect();
            p.set_layout = d
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                    None,
                )
                .map_err(|e| format!("vkCreateDescriptorSetLayout: {e}"))?;
            let layouts = [p.set_layout];
            p.layout = d
                .create_pipeline_layout(
                    &vk::PipelineLayoutCreateInfo::default().set_layouts(&layouts),
                    None,
                )
                .map_err(|e| format!("vkCreatePipelineLayout: {e}"))?;
            let stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(p.module)
                .name(c"main");
            let info = vk::ComputePipelineCreateInfo::default()
                .stage(stage)
                .layout(p.layout);
            p.pipeline = d
                .create_compute_pipelines(vk::PipelineCache::null(), &[info], None)
                .map_err(|(_, e)| format!("vkCreateComputePipelines: {e}"))?[0];
            p.pool = d
                .create_descriptor_pool(
                    &vk::DescriptorPoolCreateInfo::default()
                        .max_sets(1)
                        .pool_sizes(&sizes),
                    None,
                )
                .map_err(|e| format!("vkCreateDescriptorPool: {e}"))?;
            p.set = d
                .allocate_descriptor_sets(
                    &vk::DescriptorSetAllocateInfo::default()
                        .descriptor_pool(p.pool)
                        .set_layouts(&layouts),
                )
                .map_err(|e| format!("vkAllocateDescriptorSets: {e}"))?[0];
            p.timestamps = d
                .create_query_pool(
                    &vk::QueryPoolCreateInfo::default()
                        .query_type(vk::QueryType::TIMESTAMP)
                        .query_count(2),
                    None,
                )
                .map_err(|e| format!("vkCreateQueryPool: {e}"))?;
        }
        Ok(p)
    }

    /// Writes `writes` into the set, dispatches `groups` workgroups, waits, and returns the dispatch's
    /// GPU time from timestamp queries. Shader writes are visible to the host afterwards.
    /// The writes of a set whose `bindings` take buffers and images in binding order: uniform and
    /// storage buffers from `buffers`, every other type (sampled images, samplers) from `images`.
    pub fn writes<'a>(
        &self,
        bindings: &[(u32, vk::DescriptorType)],
        buffers: &'a [vk::DescriptorBufferInfo],
        images: &'a [vk::DescriptorImageInfo],
    ) -> Vec<vk::WriteDescriptorSet<'a>> {
        let (mut b, mut i) = (0, 0);
        bindings
            .iter()
            .map(|&(binding, ty)| {
                let w = vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(binding)
                    .descriptor_type(ty);
                match ty {
                    vk::DescriptorType::UNIFORM_BUFFER | vk::DescriptorType::STORAGE_BUFFER => {
                        b += 1;
                        w.buffer_info(std::slice::from_ref(&buffers[b - 1]))
                    }
                    _ => {
                        i += 1;
                        w.image_info(std::slice::from_ref(&images[i - 1]))
                    }
                }
            })
            .collect()
    }

    pub fn dispatch(&self, writes: &[vk::WriteDescriptorSet], groups: u32) -> Result<Duration> {
        let gpu = self.gpu;
        let d = &gpu.device;
        // SAFETY: the set is not in use by any pending submission (every dispatch waits).
        unsafe { d.update_descriptor_sets(writes, &[]) };
        gpu.submit_and_wait(|cb| {
            let to_host = vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ);
            // SAFETY: recording into a live command buffer; every bound resource outlives the wait.
            unsafe {
                d.cmd_reset_query_pool(cb, self.timestamps, 0, 2);
                d.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, self.pipeline);
                d.cmd_bind_descriptor_sets(
                    cb,
                    vk::PipelineBindPoint::COMPUTE,
                    self.layout,
                    0,
                    &[self.set],
                    &[],
                );
                d.cmd_write_timestamp(cb, vk::PipelineStageFlags::TOP_OF_PIPE, self.timestamps, 0);
                if groups > 0 {
                    d.cmd_dispatch(cb, groups, 1, 1);
                }
                d.cmd_write_timestamp(
                    cb,
                    vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                    self.timestamps,
                    1,
                );
                d.cmd_pipeline_barrier(
                    cb,
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::PipelineStageFlags::HOST,
                    vk::DependencyFlags::empty(),
                    &[to_host],
                    &[],
                    &[],
                );
            }
        })?;
        let mut ticks = [0u64; 2];
        // SAFETY: both queries were written by the submission waited for above.
        unsafe {
            d.get_query_pool_results(
                self.timestamps,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .map_err(|e| format!("vkGetQueryPoolResults: {e}"))?;
        let ns = ticks[1].saturating_sub(ticks[0]) as f64
            * gpu.properties.limits.timestamp_period as f64;
        Ok(Duration::from_nanos(ns as u64))
    }
}

impl ComputeObjects<'_> {
    /// The common batch: `params` in a uniform buffer (the first binding), then the `before` storage
    /// buffers, the `items`, a result buffer of `items.len() × result_bytes`, then `images` (images and
    /// samplers in binding order); one dispatch in groups of 64. Returns the results' bytes and the
    /// dispatch's GPU time.
    pub fn run_batch<P: Copy, I: Copy>(
        &self,
        bindings: &[(u32, vk::DescriptorType)],
        params: &P,
        before: &[&HostBuffer<'_>],
        items: &[I],
        result_bytes: usize,
        images: &[vk::DescriptorImageInfo],
    ) -> Result<(Vec<u8>, Duration)> {
        let gpu = self.gpu;
        let ubo = HostBuffer::with_bytes(
            gpu,
            bytes_of(std::slice::from_ref(params)),
            vk::BufferUsageFlags::UNIFORM_BUFFER,
        )?;
        let input =
            HostBuffer::with_bytes(gpu, bytes_of(items), vk::BufferUsageFlags::STORAGE_BUFFER)?;
        let output = HostBuffer::new(
            gpu,
            (items.len() * result_bytes).max(result_bytes) as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
        )?;
        let mut buffers = vec![buffer_info(&ubo)];
        buffers.extend(before.iter().map(|b| buffer_info(b)));
        buffers.push(buffer_info(&input));
        buffers.push(buffer_info(&output));
        let writes = self.writes(bindings, &buffers, images);
        let t = self.dispatch(&writes, (items.len() as u32).div_ceil(64))?;
        Ok((output.read(items.len() * result_bytes), t))
    }
}

/// The first three floats of each `stride`-byte record of `bytes` (an RGB result, little-endian f32).
pub fn rgb_records(bytes: &[u8], stride: usize) -> Vec<[f32; 3]> {
    bytes
        .chunks_exact(stride)
        .map(|c| {
            std::array::from_fn(|i| {
                f32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])
            })
        })
        .collect()
}

impl Drop for ComputeObjects<'_> {
    fn drop(&mut self) {
        // SAFETY: not in use (every dispatch waits); null handles are ignored.
        unsafe {
            let d = &self.gpu.device;
            d.destroy_query_pool(self.timestamps, None);
            d.destroy_descriptor_pool(self.pool, None);
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
            d.destroy_shader_module(self.module, None);
        }
    }
}
