//! Mirrors of `IUnityGraphicsVulkan` (V1) and `IUnityGraphicsVulkanV2` and the structures they pass
//! (Unity's IUnityGraphicsVulkan.h defines them; these are our own declarations of the same public
//! layout). Vulkan handles and enums are ash's, which are layout-identical to the C types. `bool` is
//! C++'s one-byte bool.

use super::interfaces::UnityRenderingEventAndData;
use ash::vk;
use std::ffi::{c_int, c_void};

/// `UnityVulkanInstance`: what `Instance()` returns by value.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct UnityVulkanInstance {
    pub pipeline_cache: vk::PipelineCache,
    pub instance: vk::Instance,
    pub physical_device: vk::PhysicalDevice,
    pub device: vk::Device,
    pub graphics_queue: vk::Queue,
    pub get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
    pub queue_family_index: u32,
    pub reserved: [*mut c_void; 8],
}

/// `UnityVulkanMemory`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct UnityVulkanMemory {
    pub memory: vk::DeviceMemory,
    pub offset: vk::DeviceSize,
    pub size: vk::DeviceSize,
    pub mapped: *mut c_void,
    pub flags: vk::MemoryPropertyFlags,
    pub memory_type_index: u32,
    pub reserved: [*mut c_void; 4],
}

/// `UnityVulkanImage`: what `AccessTexture` reports about a texture.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct UnityVulkanImage {
    pub memory: UnityVulkanMemory,
    pub image: vk::Image,
    pub layout: vk::ImageLayout,
    pub aspect: vk::ImageAspectFlags,
    pub usage: vk::ImageUsageFlags,
    pub format: vk::Format,
    pub extent: vk::Extent3D,
    pub tiling: vk::ImageTiling,
    pub image_type: vk::ImageType,
    pub samples: vk::SampleCountFlags,
    pub layers: c_int,
    pub mip_count: c_int,
    pub reserved: [*mut c_void; 4],
}

/// `UnityVulkanBuffer`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct UnityVulkanBuffer {
    pub memory: UnityVulkanMemory,
    pub buffer: vk::Buffer,
    pub size_in_bytes: usize,
    pub usage: vk::BufferUsageFlags,
    pub reserved: [*mut c_void; 4],
}

/// `UnityVulkanRecordingState`: the command buffer Unity is recording on the render thread.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct UnityVulkanRecordingState {
    pub command_buffer: vk::CommandBuffer,
    pub command_buffer_level: vk::CommandBufferLevel,
    pub render_pass: vk::RenderPass,
    pub framebuffer: vk::Framebuffer,
    pub sub_pass_index: c_int,
    /// The frame being recorded.
    pub current_frame_number: u64,
    /// Every frame up to this one has completed on the GPU.
    pub safe_frame_number: u64,
    pub reserved: [*mut c_void; 4],
}

/// `UnityVulkanEventRenderPassPreCondition`.
pub const RENDER_PASS_DONT_CARE: c_int = 0;
pub const RENDER_PASS_ENSURE_INSIDE: c_int = 1;
pub const RENDER_PASS_ENSURE_OUTSIDE: c_int = 2;
/// `UnityVulkanGraphicsQueueAccess`.
pub const QUEUE_ACCESS_DONT_CARE: c_int = 0;
pub const QUEUE_ACCESS_ALLOW: c_int = 1;
/// `UnityVulkanEventConfigFlagBits`.
pub const EVENT_ENSURE_PREVIOUS_FRAME_SUBMISSION: u32 = 1 << 0;
pub const EVENT_FLUSH_COMMAND_BUFFERS: u32 = 1 << 1;
pub const EVENT_SYNC_WORKER_THREADS: u32 = 1 << 2;
pub const EVENT_MODIFIES_COMMAND_BUFFERS_STATE: u32 = 1 << 3;
/// `UnityVulkanResourceAccessMode`.
pub const ACCESS_OBSERVE_ONLY: c_int = 0;
pub const ACCESS_PIPELINE_BARRIER: c_int = 1;
pub const ACCESS_RECREATE: c_int = 2;

/// `UnityVulkanPluginEventConfig`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UnityVulkanPluginEventConfig {
    pub render_pass_precondition: c_int,
    pub graphics_queue_access: c_int,
    pub flags: u32,
}

/// `UnityVulkanInitCallback`.
pub type UnityVulkanInitCallback = Option<
    unsafe extern "system" fn(
        get_instance_proc_addr: Option<vk::PFN_vkGetInstanceProcAddr>,
        user_data: *mut c_void,
    ) -> Option<vk::PFN_vkGetInstanceProcAddr>,
>;

type AccessImage<T> = Option<
    unsafe extern "system" fn(
        T,
        sub_resource: *const vk::ImageSubresource,
        layout: vk::ImageLayout,
        pipeline_stage_flags: vk::PipelineStageFlags,
        access_flags: vk::AccessFlags,
        access_mode: c_int,
        out_image: *mut UnityVulkanImage,
    ) -> bool,
>;

/// `IUnityGraphicsVulkan` (V1), functions in Unity's order.
#[repr(C)]
pub struct IUnityGraphicsVulkan {
    pub intercept_initialization:
        Option<unsafe extern "system" fn(UnityVulkanInitCallback, *mut c_void) -> bool>,
    // `PFN_vkVoidFunction (*InterceptVulkanAPI)(const char* name, PFN_vkVoidFunction func)`
    // (IUnityGraphicsVulkan.h): both the argument and the result may be NULL, and ash's
    // `vk::PFN_vkVoidFunction` is an `Option` of a function pointer, so NULL is representable.
    pub intercept_vulkan_api: Option<
        unsafe extern "system" fn(
            name: *const std::ffi::c_char,
            func: vk::PFN_vkVoidFunction,
        ) -> vk::PFN_vkVoidFunction,
    >,
    pub configure_event: Option<
        unsafe extern "system" fn(event_id: c_int, config: *const UnityVulkanPluginEventConfig),
    >,
    pub instance: Option<unsafe extern "system" fn() -> UnityVulkanInstance>,
    pub command_recording_state: Option<
        unsafe extern "system" fn(
            out_state: *mut UnityVulkanRecordingState,
            queue_access: c_int,
        ) -> bool,
    >,
    /// `nativeTexture` is `Texture.GetNativeTexturePtr()`; `sub_resource` NULL means every subresource.
    pub access_texture: AccessImage<*mut c_void>,
    pub access_render_buffer_texture: AccessImage<*mut c_void>,
    pub access_render_buffer_resolve_texture: AccessImage<*mut c_void>,
    pub access_buffer: Option<
        unsafe extern "system" fn(
            native_buffer: *mut c_void,
            pipeline_stage_flags: vk::PipelineStageFlags,
            access_flags: vk::AccessFlags,
            access_mode: c_int,
            out_buffer: *mut UnityVulkanBuffer,
        ) -> bool,
    >,
    pub ensure_outside_render_pass: Option<unsafe extern "system" fn()>,
    pub ensure_inside_render_pass: Option<unsafe extern "system" fn()>,
    pub access_queue: Option<
        unsafe extern "system" fn(
            callback: UnityRenderingEventAndData,
            event_id: c_int,
            user_data: *mut c_void,
            flush: bool,
        ),
    >,
    /// Takes a `UnityVulkanSwapchainConfiguration*` (not mirrored: the plugin never calls it).
    pub configure_swapchain: Option<unsafe extern "system" fn(config: *const c_void) -> bool>,
}

/// `IUnityGraphicsVulkanV2`: V1's functions, then three more.
#[repr(C)]
pub struct IUnityGraphicsVulkanV2 {
    pub v1: IUnityGraphicsVulkan,
    /// Takes a `UnityTextureID` (uint32).
    pub access_texture_by_id: AccessImage<u32>,
    pub add_intercept_initialization: Option<
        unsafe extern "system" fn(UnityVulkanInitCallback, *mut c_void, priority: c_int) -> bool,
    >,
    pub remove_intercept_initialization:
        Option<unsafe extern "system" fn(UnityVulkanInitCallback) -> bool>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn the_vulkan_structures_have_unitys_64_bit_layout() {
        if size_of::<usize>() != 8 {
            return;
        }
        assert_eq!(size_of::<UnityVulkanInstance>(), 120);
        assert_eq!(offset_of!(UnityVulkanInstance, queue_family_index), 48);
        assert_eq!(size_of::<UnityVulkanMemory>(), 72);
        assert_eq!(size_of::<UnityVulkanImage>(), 160);
        assert_eq!(offset_of!(UnityVulkanImage, format), 92);
        assert_eq!(offset_of!(UnityVulkanImage, layers), 120);
        assert_eq!(size_of::<UnityVulkanRecordingState>(), 88);
        assert_eq!(
            offset_of!(UnityVulkanRecordingState, current_frame_number),
            40
        );
        assert_eq!(size_of::<UnityVulkanPluginEventConfig>(), 12);
        assert_eq!(size_of::<IUnityGraphicsVulkan>(), 13 * 8);
        assert_eq!(offset_of!(IUnityGraphicsVulkan, access_texture), 5 * 8);
        assert_eq!(
            offset_of!(IUnityGraphicsVulkan, ensure_outside_render_pass),
            9 * 8
        );
        assert_eq!(size_of::<IUnityGraphicsVulkanV2>(), 16 * 8);
    }
}
