//! Buffers and the layer texture array. Each resource borrows the [`Gpu`] and destroys itself on drop.

use crate::context::Gpu;
use crate::Result;
use abtf::{MaterialFile, TexelFormat};
use ash::vk;

/// A host-visible, host-coherent buffer, mapped for its whole life.
pub struct HostBuffer<'g> {
    gpu: &'g Gpu,
    pub buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    ptr: *mut u8,
    pub size: u64,
}

impl<'g> HostBuffer<'g> {
    /// A buffer of `size` bytes (at least 4) for `usage`.
    pub fn new(gpu: &'g Gpu, size: u64, usage: vk::BufferUsageFlags) -> Result<Self> {
        let size = size.max(4);
        let d = &gpu.device;
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info on a live device.
        let buffer = unsafe { d.create_buffer(&info, None) }
            .map_err(|e| format!("vkCreateBuffer ({size} bytes): {e}"))?;
        let mut b = HostBuffer {
            gpu,
            buffer,
            memory: vk::DeviceMemory::null(),
            ptr: std::ptr::null_mut(),
            size,
        };
        // SAFETY: the buffer is live.
        let req = unsafe { d.get_buffer_memory_requirements(buffer) };
        let ty = gpu.memory_type(
            req.memory_type_bits,
            vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
        )?;
        let alloc = vk::MemoryAllocateInfo::default()
            .allocation_size(req.size)
            .memory_type_index(ty);
        // SAFETY: valid allocation info. On error, Drop frees what exists.
        b.memory = unsafe { d.allocate_memory(&alloc, None) }
            .map_err(|e| format!("vkAllocateMemory ({} bytes): {e}", req.size))?;
        // SAFETY: fresh memory bound once at offset 0, mapped whole.
        unsafe {
            d.bind_buffer_memory(buffer, b.memory, 0)
                .map_err(|e| format!("vkBindBufferMemory: {e}"))?;
            b.ptr = d
                .map_memory(b.memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                .map_err(|e| format!("vkMapMemory: {e}"))?
                .cast();
        }
        Ok(b)
    }

    /// A buffer holding `bytes`.
    pub fn with_bytes(gpu: &'g Gpu, bytes: &[u8], usage: vk::BufferUsageFlags) -> Result<Self> {
        let b = Self::new(gpu, bytes.len() as u64, usage)?;
        b.write(0, bytes);
        Ok(b)
    }

    /// Copies `bytes` to offset `at`. Panics when out of range.
    pub fn write(&self, at: usize, bytes: &[u8]) {
        assert!(at + bytes.len() <= self.size as usize, "write out of range");
        // SAFETY: in range of the mapped allocation; the GPU is not using it (callers wait).
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), self.ptr.add(at), bytes.len()) };
    }

    /// A copy of the first `len` bytes.
    pub fn read(&self, len: usize) -> Vec<u8> {
        assert!(len <= self.size as usize, "read out of range");
        let mut v = vec![0u8; len];
        // SAFETY: in range; the GPU finished writing (callers wait on a fence after a barrier).
        unsafe { std::ptr::copy_nonoverlapping(self.ptr, v.as_mut_ptr(), len) };
        v
    }
}

impl Drop for HostBuffer<'_> {
    fn drop(&mut self) {
        // SAFETY: not in use (every submission is waited for); null handles are ignored by Vulkan.
        unsafe {
            self.gpu.device.destroy_buffer(self.buffer, None);
            self.gpu.device.free_memory(self.memory, None);
        }
    }
}

/// The Vulkan format that samples a file's texels as linear values (sRGB through an *_SRGB format, so
/// the hardware decodes before filtering).
pub fn vk_format(format: TexelFormat) -> vk::Format {
    match format {
        TexelFormat::Rgba8Srgb => vk::Format::R8G8B8A8_SRGB,
        TexelFormat::Rgba8Unorm => vk::Format::R8G8B8A8_UNORM,
        TexelFormat::Rgba16Float => vk::Format::R16G16B16A16_SFLOAT,
    }
}

/// The Vulkan block format of a BC7 / BC6H file.
pub fn vk_block_format(format: abtf::BlockFormat) -> vk::Format {
    match format {
        abtf::BlockFormat::Bc7Unorm => vk::Format::BC7_UNORM_BLOCK,
        abtf::BlockFormat::Bc7Srgb => vk::Format::BC7_SRGB_BLOCK,
        abtf::BlockFormat::Bc6hUfloat => vk::Format::BC6H_UFLOAT_BLOCK,
    }
}

/// A whole host buffer as a descriptor.
pub fn buffer_info(b: &HostBuffer<'_>) -> vk::DescriptorBufferInfo {
    vk::DescriptorBufferInfo {
        buffer: b.buffer,
        offset: 0,
        range: vk::WHOLE_SIZE,
    }
}

/// A sampled image view as a descriptor (shader-read-only layout).
pub fn image_info(view: vk::ImageView) -> vk::DescriptorImageInfo {
    vk::DescriptorImageInfo {
        sampler: vk::Sampler::null(),
        image_view: view,
        image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    }
}

/// A sampler as a descriptor.
pub fn sampler_info(sampler: vk::Sampler) -> vk::DescriptorImageInfo {
    vk::DescriptorImageInfo {
        sampler,
        image_view: vk::ImageView::null(),
        image_layout: vk::ImageLayout::UNDEFINED,
    }
}

/// The bytes of `items`, for buffers. Only for the harness's plain `#[repr(C)]` structs of u32 / f32
/// without padding (each asserts its size next to its definition).
pub fn bytes_of<T: Copy>(items: &[T]) -> &[u8] {
    // SAFETY: the callers' T are padding-free #[repr(C)] structs of u32/f32 (sizes asserted), so every
    // byte is initialised.
    unsafe { std::slice::from_raw_parts(items.as_ptr().cast::<u8>(), std::mem::size_of_val(items)) }
}

/// All layers of a material (mip 0) in one 2D array image, plus views: the whole array and the same
/// layers split into up to four arrays of `layers_per_array` slices (the `AbtfSampleTaps4` layout).
pub struct LayerImage<'g> {
    gpu: &'g Gpu,
    image: vk::Image,
    memory: vk::DeviceMemory,
    pub whole: vk::ImageView,
    /// Four views; past the last needed array they repeat view 0.
    pub split: [vk::ImageView; 4],
    owned_split: Vec<vk::ImageView>,
    pub layer_count: u32,
    pub layers_per_array: u32,
}

impl<'g> LayerImage<'g> {
    /// Uploads every layer of `file` (read with `MaterialFile::read_layer`) through a staging buffer.
    pub fn upload(gpu: &'g Gpu, file: &MaterialFile, layers_per_array: u32) -> Result<Self> {
        let all: Vec<u32> = (0..file.slice_count()).collect();
        LayerImage::upload_layers(gpu, file, &all, layers_per_array)
    }

    /// Uploads `layers` of `file` compacted: slice i holds layer `layers[i]` (a scene's subset).
    pub fn upload_layers(
        gpu: &'g Gpu,
        file: &MaterialFile,
        layers: &[u32],
        layers_per_array: u32,
    ) -> Result<Self> {
        let (w, h, n) = (file.width(), file.height(), layers.len() as u32);
        // The layers back to back as stored (row 0 = v = 0 = the bottom row): texels, or BC7 / BC6H
        // blocks uploaded as they are and decoded by the GPU's sampler.
        let layer_len = file.stored_layer_len(0).map_err(|e| e.to_string())?;
        let mut all = vec![0u8; layer_len * n as usize];
        for (texels, &layer) in all.chunks_exact_mut(layer_len).zip(layers) {
            file.read_stored(layer, 0, texels)
                .map_err(|e| format!("reading layer {layer}: {e}"))?;
        }
        let format = match file.block_format() {
            Some(b) => vk_block_format(b),
            None => vk_format(file.texel_format()),
        };
        Self::upload_bytes(gpu, w, h, n, format, &all, layers_per_array)
    }

    /// Uploads `n` layers of `w × h` texels of `format` given back to back in `bytes` (a PCA basis, or
    /// any layers not read from a file).
    pub fn upload_bytes(
        gpu: &'g Gpu,
        w: u32,
        h: u32,
        n: u32,
        format: vk::Format,
        bytes: &[u8],
        layers_per_array: u32,
    ) -> Result<Self> {
        let d = &gpu.device;
        // SAFETY: a query on a live physical device.
        let fp = unsafe {
            gpu.validated
                .instance
                .get_physical_device_format_properties(gpu.physical, format)
        };
        let need = vk::FormatFeatureFlags::SAMPLED_IMAGE
            | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR
            | vk::FormatFeatureFlags::TRANSFER_DST;
        if !fp.optimal_tiling_features.contains(need) {
            return Err(format!("{format:?} lacks {need:?} on {}", gpu.device_name));
        }
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: w,
                height: h,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(n)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info.
        let image = unsafe { d.create_image(&info, None) }
            .map_err(|e| format!("vkCreateImage {w}×{h}×{n} {format:?}: {e}"))?;
        let mut img = LayerImage {
            gpu,
            image,
            memory: vk::DeviceMemory::null(),
            whole: vk::ImageView::null(),
            split: [vk::ImageView::null(); 4],
            owned_split: Vec::new(),
            layer_count: n,
            layers_per_array,
        };
        // SAFETY: the image is live.
        let req = unsafe { d.get_image_memory_requirements(image) };
        let ty = gpu.memory_type(req.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL)?;
        let alloc = vk::MemoryAllocateInfo::default()
            .allocation_size(req.size)
            .memory_type_index(ty);
        // SAFETY: valid allocation; bound once. On error Drop frees what exists.
        unsafe {
            img.memory = d
                .allocate_memory(&alloc, None)
                .map_err(|e| format!("vkAllocateMemory ({} bytes): {e}", req.size))?;
            d.bind_image_memory(image, img.memory, 0)
                .map_err(|e| format!("vkBindImageMemory: {e}"))?;
        }

        let staging = HostBuffer::with_bytes(gpu, bytes, vk::BufferUsageFlags::TRANSFER_SRC)?;
        let range = vk::ImageSubresourceRange {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            base_mip_level: 0,
            level_count: 1,
            base_array_layer: 0,
            layer_count: n,
        };
        gpu.submit_and_wait(|cb| {
            let to_dst = vk::ImageMemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::empty())
                .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .old_layout(vk::ImageLayout::UNDEFINED)
                .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .image(image)
                .subresource_range(range);
            let region = vk::BufferImageCopy::default()
                .image_subresource(vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: n,
                })
                .image_extent(vk::Extent3D {
                    width: w,
                    height: h,
                    depth: 1,
                });
            let to_read = vk::ImageMemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(vk::AccessFlags::SHADER_READ)
                .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
                .new_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .image(image)
                .subresource_range(range);
            // SAFETY: recording into a live command buffer; all handles are live until the wait.
            unsafe {
                d.cmd_pipeline_barrier(
                    cb,
                    vk::PipelineStageFlags::TOP_OF_PIPE,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &[to_dst],
                );
                d.cmd_copy_buffer_to_image(
                    cb,
                    staging.buffer,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                );
                d.cmd_pipeline_barrier(
                    cb,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &[to_read],
                );
            }
        })?;
        drop(staging);

        img.whole = img.view(format, 0, n)?;
        let per = layers_per_array.max(1);
        let arrays = n.div_ceil(per);
        if arrays > 4 {
            return Err(format!(
                "{n} layers in arrays of {per} need {arrays} arrays; AbtfSampleTaps4 takes 4"
            ));
        }
        for a in 0..arrays {
            let base = a * per;
            let v = img.view(format, base, per.min(n - base))?;
            img.owned_split.push(v);
        }
        for (i, s) in img.split.iter_mut().enumerate() {
            *s = img.owned_split[i.min(img.owned_split.len() - 1)];
        }
        Ok(img)
    }

    fn view(&self, format: vk::Format, base: u32, count: u32) -> Result<vk::ImageView> {
        let info = vk::ImageViewCreateInfo::default()
            .image(self.image)
            .view_type(vk::ImageViewType::TYPE_2D_ARRAY)
            .format(format)
            .subresource_range(vk::ImageSubresourceRange {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                base_mip_level: 0,
                level_count: 1,
                base_array_layer: base,
                layer_count: count,
            });
        // SAFETY: valid create info for a live image.
        unsafe { self.gpu.device.create_image_view(&info, None) }
            .map_err(|e| format!("vkCreateImageView: {e}"))
    }
}

impl Drop for LayerImage<'_> {
    fn drop(&mut self) {
        // SAFETY: not in use (every submission is waited for); null handles are ignored.
        unsafe {
            let d = &self.gpu.device;
            for &v in &self.owned_split {
                d.destroy_image_view(v, None);
            }
            d.destroy_image_view(self.whole, None);
            d.destroy_image(self.image, None);
            d.free_memory(self.memory, None);
        }
    }
}

/// The sampler the shader contract asks for: linear min/mag, REPEAT, no anisotropy, mip LOD 0 only,
/// normalised coordinates.
pub struct LayerSampler<'g> {
    gpu: &'g Gpu,
    pub sampler: vk::Sampler,
}

impl<'g> LayerSampler<'g> {
    pub fn new(gpu: &'g Gpu) -> Result<Self> {
        Self::with_address(gpu, vk::SamplerAddressMode::REPEAT)
    }

    /// The same with another addressing mode (CLAMP_TO_EDGE for a PCA basis texture).
    pub fn with_address(gpu: &'g Gpu, address: vk::SamplerAddressMode) -> Result<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(address)
            .address_mode_v(address)
            .address_mode_w(address)
            .anisotropy_enable(false)
            .min_lod(0.0)
            .max_lod(0.0)
            .unnormalized_coordinates(false);
        // SAFETY: valid create info.
        let sampler = unsafe { gpu.device.create_sampler(&info, None) }
            .map_err(|e| format!("vkCreateSampler: {e}"))?;
        Ok(LayerSampler { gpu, sampler })
    }
}

impl Drop for LayerSampler<'_> {
    fn drop(&mut self) {
        // SAFETY: not in use.
        unsafe { self.gpu.device.destroy_sampler(self.sampler, None) };
    }
}
