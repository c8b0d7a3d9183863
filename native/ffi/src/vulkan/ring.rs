//! The staging ring: one host-visible, host-coherent buffer of `slots × slot_bytes`, mapped once.
//! Slot `i` is bytes `i × slot_bytes ..`; at any time a slot belongs to one worker (filling it), or to
//! the GPU (a copy in flight), or to nobody — the upload's slot states say which (native/ffi/src/vulkan/
//! upload.rs), and only the owner touches the bytes.

use super::device::Gpu;
use super::error::{GpuError, GpuResult};
use super::memory::{allocate, mib};
use ash::vk;
use std::sync::Arc;

pub(crate) struct Ring {
    gpu: Arc<Gpu>,
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    mapped: *mut u8,
    pub slot_bytes: u64,
    pub slots: u32,
}

// SAFETY: the mapped pointer is only dereferenced through `slot_mut`, whose contract gives each slot a
// single user at a time; the Vulkan handles are plain values.
unsafe impl Send for Ring {}
// SAFETY: as above.
unsafe impl Sync for Ring {}

impl Ring {
    /// Creates and maps the ring. On failure nothing is left behind (Drop copes with partly made rings).
    pub fn create(gpu: &Arc<Gpu>, slot_bytes: u64, slots: u32) -> GpuResult<Ring> {
        let size = slot_bytes * slots as u64;
        let mut ring = Ring {
            gpu: gpu.clone(),
            buffer: vk::Buffer::null(),
            memory: vk::DeviceMemory::null(),
            mapped: std::ptr::null_mut(),
            slot_bytes,
            slots,
        };
        let dev = gpu.device();
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(vk::BufferUsageFlags::TRANSFER_SRC)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let what = format!("the staging ring ({slots} slots × {})", mib(slot_bytes));
        // SAFETY: valid create info; destroyed in Drop.
        ring.buffer = unsafe { dev.create_buffer(&info, None) }
            .map_err(|r| GpuError::vk(format!("creating {what}"), r))?;
        // SAFETY: a live buffer.
        let reqs = unsafe { dev.get_buffer_memory_requirements(ring.buffer) };
        // SAFETY: freed in Drop. Coherent memory: host writes become visible at vkQueueSubmit without a
        // flush (every desktop driver offers it for staging).
        ring.memory = unsafe {
            allocate(
                gpu,
                reqs,
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
                vk::MemoryPropertyFlags::empty(),
                &what,
            )?
        };
        // SAFETY: fresh buffer and memory of a suitable type and size.
        unsafe { dev.bind_buffer_memory(ring.buffer, ring.memory, 0) }
            .map_err(|r| GpuError::vk(format!("binding memory to {what}"), r))?;
        // SAFETY: host-visible memory, mapped once for the ring's life and unmapped in Drop.
        ring.mapped =
            unsafe { dev.map_memory(ring.memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty()) }
                .map_err(|r| GpuError::vk(format!("mapping {what}"), r))?
                .cast();
        Ok(ring)
    }

    pub fn buffer(&self) -> vk::Buffer {
        self.buffer
    }

    /// Byte offset of `slot` in the buffer.
    pub fn slot_offset(&self, slot: usize) -> u64 {
        slot as u64 * self.slot_bytes
    }

    /// The bytes of `slot`.
    ///
    /// # Safety
    /// The caller owns the slot (it is `Filling` and claimed by this thread), so no other reference to
    /// these bytes exists and the GPU is not reading them.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slot_mut(&self, slot: usize) -> &mut [u8] {
        assert!(slot < self.slots as usize, "slot {slot} out of range");
        // SAFETY: in bounds of the mapping; exclusive by contract. Mapped memory is host memory the
        // driver gave us: its bytes are initialised as far as the host is concerned.
        unsafe {
            std::slice::from_raw_parts_mut(
                self.mapped.add(self.slot_offset(slot) as usize),
                self.slot_bytes as usize,
            )
        }
    }
}

impl Drop for Ring {
    fn drop(&mut self) {
        let dev = self.gpu.device();
        // SAFETY: created in `create` (or NULL, which Vulkan ignores), destroyed once; the upload drops
        // the ring only after its last copy out of it has completed.
        unsafe {
            if !self.mapped.is_null() {
                dev.unmap_memory(self.memory);
            }
            dev.destroy_buffer(self.buffer, None);
            dev.free_memory(self.memory, None);
        }
    }
}
