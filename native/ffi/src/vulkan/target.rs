//! Array images the plugin creates and owns (standalone mode): one 2D array image per
//! [`ArraySplit`] array, with the material's mips, in a format the device may use.

use super::device::Gpu;
use super::error::{GpuError, GpuResult};
use super::format::{is_block_compressed, upload_format};
use super::memory::{allocate, mib};
use abtf_core::array_split::ArraySplit;
use abtf_core::reader::MaterialFile;
use ash::vk;
use std::sync::Arc;

/// The shape of the arrays a material uploads into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetDesc {
    /// Mip 0 width and height, texels.
    pub width: u32,
    pub height: u32,
    /// Mips per layer.
    pub mip_count: u32,
    pub format: vk::Format,
    pub split: ArraySplit,
}

impl TargetDesc {
    /// The arrays for `file` on `gpu`: the file's extent, mips and format, at most
    /// `max_layers_per_array` layers per array (0: the device's `maxImageArrayLayers`).
    pub fn for_material(
        file: &MaterialFile,
        gpu: &Gpu,
        max_layers_per_array: u32,
    ) -> GpuResult<Self> {
        let device_max = gpu.caps().max_array_layers;
        let per = if max_layers_per_array == 0 {
            device_max
        } else {
            max_layers_per_array.min(device_max)
        };
        Ok(TargetDesc {
            width: file.width(),
            height: file.height(),
            mip_count: file.mip_count(),
            format: upload_format(file.texel_format(), file.block_format(), gpu.caps()),
            split: ArraySplit::new(file.slice_count(), per)?,
        })
    }
}

impl TargetDesc {
    /// The arrays for `layers` layers of `file` (a scene's subset, [`abtf_core::LayerSubset::len`]), as
    /// [`TargetDesc::for_material`] otherwise.
    pub fn for_subset(
        file: &MaterialFile,
        gpu: &Gpu,
        layers: u32,
        max_layers_per_array: u32,
    ) -> GpuResult<Self> {
        let full = TargetDesc::for_material(file, gpu, max_layers_per_array)?;
        Ok(TargetDesc {
            split: ArraySplit::new(layers, full.split.layers_per_array)?,
            ..full
        })
    }
}

/// 2D array images created on a [`Gpu`] and destroyed on drop (after any upload into them: an upload
/// holds an `Arc<TargetArrays>`). After a completed upload every image is in
/// `SHADER_READ_ONLY_OPTIMAL`.
pub struct TargetArrays {
    gpu: Arc<Gpu>,
    desc: TargetDesc,
    images: Vec<vk::Image>,
    memories: Vec<vk::DeviceMemory>,
}

impl std::fmt::Debug for TargetArrays {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TargetArrays")
            .field("desc", &self.desc)
            .field("images", &self.images)
            .finish()
    }
}

impl TargetArrays {
    /// Creates the arrays of `desc`. A failure (out of device memory on the third array, ...) destroys
    /// whatever was created before it.
    pub fn create(gpu: &Arc<Gpu>, desc: TargetDesc) -> GpuResult<Arc<Self>> {
        let caps = gpu.caps();
        if is_block_compressed(desc.format) && !caps.texture_compression_bc {
            return Err(GpuError::unsupported(format!(
                "format {:?} is block-compressed and the device has textureCompressionBC off",
                desc.format
            )));
        }
        let max_dim = caps.max_image_dimension_2d;
        if desc.width > max_dim || desc.height > max_dim {
            return Err(GpuError::unsupported(format!(
                "{}×{} texels exceed the device's maxImageDimension2D {max_dim}",
                desc.width, desc.height
            )));
        }
        if desc.split.layers_per_array > caps.max_array_layers {
            return Err(GpuError::invalid(format!(
                "{} layers per array exceed the device's maxImageArrayLayers {}",
                desc.split.layers_per_array, caps.max_array_layers
            )));
        }
        // SAFETY: live instance and physical device.
        let fp = unsafe {
            gpu.instance()
                .get_physical_device_format_properties(gpu.physical_device(), desc.format)
        };
        let needed = vk::FormatFeatureFlags::TRANSFER_DST | vk::FormatFeatureFlags::SAMPLED_IMAGE;
        if !fp.optimal_tiling_features.contains(needed) {
            return Err(GpuError::unsupported(format!(
                "format {:?} cannot be a sampled, copied-into optimal-tiling image on this device",
                desc.format
            )));
        }
        let mut t = TargetArrays {
            gpu: gpu.clone(),
            desc,
            images: Vec::new(),
            memories: Vec::new(),
        };
        let dev = gpu.device();
        for array in 0..desc.split.array_count {
            let info = vk::ImageCreateInfo::default()
                .image_type(vk::ImageType::TYPE_2D)
                .format(desc.format)
                .extent(vk::Extent3D {
                    width: desc.width,
                    height: desc.height,
                    depth: 1,
                })
                .mip_levels(desc.mip_count)
                .array_layers(desc.split.layers_in(array))
                .samples(vk::SampleCountFlags::TYPE_1)
                .tiling(vk::ImageTiling::OPTIMAL)
                .usage(
                    vk::ImageUsageFlags::TRANSFER_DST
                        | vk::ImageUsageFlags::TRANSFER_SRC
                        | vk::ImageUsageFlags::SAMPLED,
                )
                .sharing_mode(vk::SharingMode::EXCLUSIVE)
                .initial_layout(vk::ImageLayout::UNDEFINED);
            // SAFETY: valid create info on a live device; destroyed in Drop (also on the error paths
            // below, since `t` owns it from here).
            let image = unsafe { dev.create_image(&info, None) }
                .map_err(|r| GpuError::vk(format!("creating array image {array}"), r))?;
            t.images.push(image);
            // SAFETY: a live image of this device.
            let reqs = unsafe { dev.get_image_memory_requirements(image) };
            // SAFETY: freed in Drop.
            let memory = unsafe {
                allocate(
                    gpu,
                    reqs,
                    vk::MemoryPropertyFlags::empty(),
                    vk::MemoryPropertyFlags::DEVICE_LOCAL,
                    &format!(
                        "array image {array} ({} layers, {})",
                        info.array_layers,
                        mib(reqs.size)
                    ),
                )?
            };
            t.memories.push(memory);
            // SAFETY: fresh image and memory of the right type and size.
            unsafe { dev.bind_image_memory(image, memory, 0) }
                .map_err(|r| GpuError::vk(format!("binding memory to array image {array}"), r))?;
        }
        Ok(Arc::new(t))
    }

    pub fn desc(&self) -> &TargetDesc {
        &self.desc
    }
    /// One image per array, in array order.
    pub fn images(&self) -> &[vk::Image] {
        &self.images
    }
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }
}

impl Drop for TargetArrays {
    fn drop(&mut self) {
        // SAFETY: created in `create` and destroyed once, here; no upload into them is running (an
        // upload holds an Arc<TargetArrays> until its last submission has completed).
        unsafe {
            for &image in &self.images {
                self.gpu.device().destroy_image(image, None);
            }
            for &memory in &self.memories {
                self.gpu.device().free_memory(memory, None);
            }
        }
    }
}
