//! Device-memory allocation: one `vkAllocateMemory` per staging ring and per array image (few, large
//! objects), with out-of-memory reported as a GPU error naming what was being allocated.

use super::device::Gpu;
use super::error::{GpuError, GpuResult};
use ash::vk;

/// The index of a memory type allowed by `type_bits` with all of `required`, preferring one that also
/// has `preferred`.
pub(crate) fn find_type(
    props: &vk::PhysicalDeviceMemoryProperties,
    type_bits: u32,
    required: vk::MemoryPropertyFlags,
    preferred: vk::MemoryPropertyFlags,
) -> Option<u32> {
    let types = &props.memory_types[..props.memory_type_count as usize];
    let fits = |want: vk::MemoryPropertyFlags| {
        types
            .iter()
            .enumerate()
            .position(|(i, t)| type_bits & (1 << i) != 0 && t.property_flags.contains(want))
            .map(|i| i as u32)
    };
    fits(required | preferred).or_else(|| fits(required))
}

/// Allocates memory for `reqs` with the `required` properties.
///
/// # Safety
/// `gpu` is live; the caller frees the memory exactly once with `free_memory`.
pub(crate) unsafe fn allocate(
    gpu: &Gpu,
    reqs: vk::MemoryRequirements,
    required: vk::MemoryPropertyFlags,
    preferred: vk::MemoryPropertyFlags,
    what: &str,
) -> GpuResult<vk::DeviceMemory> {
    let index = find_type(
        gpu.memory_properties(),
        reqs.memory_type_bits,
        required,
        preferred,
    )
    .ok_or_else(|| {
        GpuError::unsupported(format!(
            "no memory type with {required:?} for {what} (allowed types 0b{:b})",
            reqs.memory_type_bits
        ))
    })?;
    // An allocation larger than its heap is invalid usage, not an error the driver must report: answer
    // what the driver would (out of device memory) without making the call.
    let props = gpu.memory_properties();
    let heap = props.memory_heaps[props.memory_types[index as usize].heap_index as usize].size;
    if reqs.size > heap {
        return Err(GpuError::vk(
            format!(
                "allocating {} for {what} (larger than the device's {} heap)",
                mib(reqs.size),
                mib(heap)
            ),
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        ));
    }
    let info = vk::MemoryAllocateInfo::default()
        .allocation_size(reqs.size)
        .memory_type_index(index);
    // SAFETY: valid allocate info on a live device.
    unsafe { gpu.device().allocate_memory(&info, None) }
        .map_err(|r| GpuError::vk(format!("allocating {} for {what}", mib(reqs.size)), r))
}

/// "3072.0 MiB".
pub(crate) fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / (1u64 << 20) as f64)
}
