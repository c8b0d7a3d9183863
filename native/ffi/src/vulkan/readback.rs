//! Copying an array image back to host memory: what tests, benchmarks and the Unity stand-in compare
//! with `abtf_read_layer`. Not on any upload path.

use super::device::Gpu;
use super::error::{GpuError, GpuResult};
use super::memory::allocate;
use super::target::TargetArrays;
use abtf_core::image::mip_size;
use ash::vk;

/// The shape of an image to read back.
#[derive(Clone, Copy, Debug)]
pub struct ImageShape {
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub mips: u32,
    /// Bytes per texel; ignored for `blocks`.
    pub bytes_per_texel: u32,
    /// A BC image: each mip reads back as its 4 × 4 blocks of 16 bytes (FORMAT.md § 13 order).
    pub blocks: bool,
}

impl ImageShape {
    /// Bytes of mip `mip` read back.
    pub fn mip_bytes(&self, mip: u32) -> u64 {
        let (w, h) = mip_size(self.width, self.height, mip);
        if self.blocks {
            w.div_ceil(4) as u64 * h.div_ceil(4) as u64 * 16
        } else {
            w as u64 * h as u64 * self.bytes_per_texel as u64
        }
    }
}

/// Vulkan objects of one readback, destroyed on every path.
struct Scratch<'a> {
    dev: &'a ash::Device,
    pool: vk::CommandPool,
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    fence: vk::Fence,
}

impl Drop for Scratch<'_> {
    fn drop(&mut self) {
        // SAFETY: created by `read_image` (or NULL, which Vulkan ignores); the fence was waited for or
        // nothing was submitted.
        unsafe {
            self.dev.destroy_fence(self.fence, None);
            self.dev.destroy_buffer(self.buffer, None);
            self.dev.free_memory(self.memory, None);
            self.dev.destroy_command_pool(self.pool, None);
        }
    }
}

/// Reads every layer and mip of `image` (currently in `layout`, left in `layout` afterwards): the result
/// is indexed `layer × mips + mip`, each tightly packed, rows in image order.
///
/// # Safety
/// - `image` is a live colour image of `dev` with `shape`, usage TRANSFER_SRC, in `layout`, not used by
///   any other queue operation while this runs.
/// - `queue` (of `queue_family`) is externally synchronised by the caller for the duration.
pub unsafe fn read_image(
    gpu_memory: &(impl Fn(vk::MemoryRequirements) -> GpuResult<vk::DeviceMemory> + ?Sized),
    dev: &ash::Device,
    queue: vk::Queue,
    queue_family: u32,
    image: vk::Image,
    layout: vk::ImageLayout,
    shape: ImageShape,
) -> GpuResult<Vec<Vec<u8>>> {
    let mut s = Scratch {
        dev,
        pool: vk::CommandPool::null(),
        buffer: vk::Buffer::null(),
        memory: vk::DeviceMemory::null(),
        fence: vk::Fence::null(),
    };
    let mut regions = Vec::new();
    let mut spans = Vec::new();
    let mut offset = 0u64;
    for layer in 0..shape.layers {
        for mip in 0..shape.mips {
            let (w, h) = mip_size(shape.width, shape.height, mip);
            let len = shape.mip_bytes(mip);
            regions.push(
                vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(vk::ImageSubresourceLayers {
                        aspect_mask: vk::ImageAspectFlags::COLOR,
                        mip_level: mip,
                        base_array_layer: layer,
                        layer_count: 1,
                    })
                    .image_extent(vk::Extent3D {
                        width: w,
                        height: h,
                        depth: 1,
                    }),
            );
            spans.push((offset as usize, len as usize));
            offset = (offset + len).div_ceil(16) * 16;
        }
    }
    let err = |what: &'static str| move |r| GpuError::vk(what, r);
    // SAFETY (whole block): valid create infos on a live device; every object is owned by `s` and
    // destroyed when it drops, after the fence wait.
    unsafe {
        s.buffer = dev
            .create_buffer(
                &vk::BufferCreateInfo::default()
                    .size(offset.max(16))
                    .usage(vk::BufferUsageFlags::TRANSFER_DST),
                None,
            )
            .map_err(err("creating the readback buffer"))?;
        s.memory = gpu_memory(dev.get_buffer_memory_requirements(s.buffer))?;
        dev.bind_buffer_memory(s.buffer, s.memory, 0)
            .map_err(err("binding the readback buffer"))?;
        s.pool = dev
            .create_command_pool(
                &vk::CommandPoolCreateInfo::default().queue_family_index(queue_family),
                None,
            )
            .map_err(err("creating the readback command pool"))?;
        let cmd = dev
            .allocate_command_buffers(
                &vk::CommandBufferAllocateInfo::default()
                    .command_pool(s.pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1),
            )
            .map_err(err("allocating the readback command buffer"))?[0];
        s.fence = dev
            .create_fence(&vk::FenceCreateInfo::default(), None)
            .map_err(err("creating the readback fence"))?;
        dev.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
            .map_err(err("recording the readback"))?;
        let range = vk::ImageSubresourceRange {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            base_mip_level: 0,
            level_count: vk::REMAINING_MIP_LEVELS,
            base_array_layer: 0,
            layer_count: vk::REMAINING_ARRAY_LAYERS,
        };
        let to_src = vk::ImageMemoryBarrier::default()
            .old_layout(layout)
            .new_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            .src_access_mask(vk::AccessFlags::MEMORY_WRITE)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range);
        dev.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::ALL_COMMANDS,
            vk::PipelineStageFlags::TRANSFER,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &[to_src],
        );
        dev.cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            s.buffer,
            &regions,
        );
        let back = vk::ImageMemoryBarrier::default()
            .old_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            .new_layout(layout)
            .src_access_mask(vk::AccessFlags::TRANSFER_READ)
            .dst_access_mask(vk::AccessFlags::SHADER_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range);
        let host = vk::BufferMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(s.buffer)
            .size(vk::WHOLE_SIZE);
        dev.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::ALL_COMMANDS | vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            &[host],
            &[back],
        );
        dev.end_command_buffer(cmd)
            .map_err(err("recording the readback"))?;
        let cmds = [cmd];
        dev.queue_submit(
            queue,
            &[vk::SubmitInfo::default().command_buffers(&cmds)],
            s.fence,
        )
        .map_err(err("submitting the readback"))?;
        dev.wait_for_fences(&[s.fence], true, u64::MAX)
            .map_err(err("waiting for the readback"))?;
        let ptr = dev
            .map_memory(s.memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
            .map_err(err("mapping the readback buffer"))?
            .cast::<u8>();
        let out = spans
            .iter()
            .map(|&(o, n)| std::slice::from_raw_parts(ptr.add(o), n).to_vec())
            .collect();
        dev.unmap_memory(s.memory);
        Ok(out)
    }
}

/// Host-visible, coherent memory for a readback buffer on `gpu`.
pub fn host_memory(
    gpu: &Gpu,
) -> impl Fn(vk::MemoryRequirements) -> GpuResult<vk::DeviceMemory> + '_ {
    move |reqs| {
        // SAFETY: freed by the readback's scratch objects.
        unsafe {
            allocate(
                gpu,
                reqs,
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
                vk::MemoryPropertyFlags::HOST_CACHED,
                "a readback buffer",
            )
        }
    }
}

/// Reads back every layer and mip of arrays we uploaded into (in SHADER_READ_ONLY_OPTIMAL, no upload
/// running): indexed `material layer × mips + mip`. Block arrays read back as their blocks
/// (`bytes_per_texel` is then ignored).
pub fn read_targets(targets: &TargetArrays, bytes_per_texel: u32) -> GpuResult<Vec<Vec<u8>>> {
    let gpu = targets.gpu();
    let d = targets.desc();
    let mut out = Vec::new();
    for (a, &image) in targets.images().iter().enumerate() {
        let shape = ImageShape {
            width: d.width,
            height: d.height,
            layers: d.split.layers_in(a as u32),
            mips: d.mip_count,
            bytes_per_texel,
            blocks: super::format::is_block_compressed(d.format),
        };
        let mem = host_memory(gpu);
        // SAFETY: our own image with that shape and TRANSFER_SRC usage, in SHADER_READ_ONLY_OPTIMAL
        // after a completed upload; the queue is held for the duration.
        let part = gpu.with_queue(|q| unsafe {
            read_image(
                &mem,
                gpu.device(),
                q,
                gpu.queue_family(),
                image,
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                shape,
            )
        })?;
        out.extend(part);
    }
    Ok(out)
}
