//! A test-only stand-in for Unity's native-plugin host, driving libabtf's Vulkan upload path the way
//! Unity does:
//!
//! - creates a Vulkan 1.1 instance (validation layer + debug messenger on: every warning or error is
//!   recorded) and a device with one graphics queue, as Unity's Vulkan renderer does;
//! - fills `IUnityInterfaces`, `IUnityGraphics` and `IUnityGraphicsVulkanV2` with its own functions;
//! - loads the real cdylib (`libabtf.so`, built with `--features vulkan`) and calls `UnityPluginLoad`;
//! - creates `Texture2DArray`s as `VkImage`s (the native texture pointer is a `VkImage*`), tracks their
//!   layouts, and implements `AccessTexture` by recording a barrier into the frame's command buffer;
//! - runs frames: one command buffer per frame, two frames in flight, `currentFrameNumber` and
//!   `safeFrameNumber` as Unity reports them, with the plugin's render event called inside the frame.
//!
//! The host's state is global (Unity's interface functions carry no context); callers serialise
//! scenarios with [`serial`].

use abtf::unity::interfaces::*;
use abtf::unity::vulkan_interface::*;
use ash::vk;
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

pub mod plugin;

/// The first event id our `ReserveEventIDRange` hands out.
pub const EVENT_ID_BASE: c_int = 7000;
const FRAMES_IN_FLIGHT: usize = 2;

/// Serialises scenarios (the host and the loaded plugin are process-wide).
pub fn serial() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|p| p.into_inner())
}

/// Validation messages seen by the host's messenger.
#[derive(Default)]
pub struct Log(Mutex<Vec<String>>);

impl Log {
    pub fn messages(&self) -> Vec<String> {
        self.0.lock().unwrap().clone()
    }
}

/// A Texture2DArray Unity created.
struct Texture {
    image: vk::Image,
    memory: vk::DeviceMemory,
    layout: vk::ImageLayout,
    format: vk::Format,
    extent: (u32, u32),
    layers: u32,
    mips: u32,
    usage: vk::ImageUsageFlags,
    /// What GetNativeTexturePtr returns on Vulkan: a `VkImage*`.
    native: Box<vk::Image>,
}

struct Frame {
    cmd: vk::CommandBuffer,
    /// Where recording continues after a resource access split the frame (see `access_texture`).
    after_access: vk::CommandBuffer,
    fence: vk::Fence,
    number: u64,
}

struct Host {
    entry: ash::Entry,
    instance: ash::Instance,
    debug: ash::ext::debug_utils::Instance,
    messenger: vk::DebugUtilsMessengerEXT,
    physical: vk::PhysicalDevice,
    device: ash::Device,
    queue: vk::Queue,
    queue_family: u32,
    pool: vk::CommandPool,
    frames: Vec<Frame>,
    renderer: UnityGfxRenderer,
    callback: IUnityGraphicsDeviceEventCallback,
    next_event_id: c_int,
    configured: Vec<(c_int, UnityVulkanPluginEventConfig)>,
    textures: HashMap<usize, Texture>,
    /// The command buffer being recorded, while a frame is open.
    recording: Option<vk::CommandBuffer>,
    current_frame: u64,
    safe_frame: u64,
    in_render_pass: bool,
}

// SAFETY: Vulkan handles are plain values; the host is only touched under its Mutex.
unsafe impl Send for Host {}

static HOST: Mutex<Option<Host>> = Mutex::new(None);
static LOG: OnceLock<Arc<Log>> = OnceLock::new();

fn host() -> MutexGuard<'static, Option<Host>> {
    HOST.lock().unwrap_or_else(|p| p.into_inner())
}

fn with_host<T>(f: impl FnOnce(&mut Host) -> T) -> T {
    f(host().as_mut().expect("the Unity stand-in is running"))
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the loader passes valid data.
    let msg = unsafe { CStr::from_ptr((*data).p_message) }
        .to_string_lossy()
        .into_owned();
    if let Some(log) = LOG.get() {
        log.0.lock().unwrap().push(format!("{severity:?}: {msg}"));
    }
    vk::FALSE
}

/// The Unity stand-in: a Vulkan device, the interface tables, the frame loop.
pub struct Unity {
    pub log: Arc<Log>,
}

impl Unity {
    /// Starts "Unity" on `renderer` (a Vulkan device is created either way, as the player would for
    /// its own use; only with RENDERER_VULKAN is the Vulkan interface offered).
    pub fn start(renderer: UnityGfxRenderer) -> Unity {
        let log = LOG.get_or_init(Default::default).clone();
        log.0.lock().unwrap().clear();
        // SAFETY (whole block): plain Vulkan setup with valid create infos; everything is destroyed in
        // `Unity::drop`.
        unsafe {
            let entry = ash::Entry::load().expect("libvulkan");
            let app = vk::ApplicationInfo::default()
                .application_name(c"Unity stand-in")
                .engine_name(c"Unity")
                .api_version(vk::API_VERSION_1_1);
            let layers = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
            let exts = [ash::ext::debug_utils::NAME.as_ptr()];
            let mut mi = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                        | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(debug_callback));
            let info = vk::InstanceCreateInfo::default()
                .application_info(&app)
                .enabled_layer_names(&layers)
                .enabled_extension_names(&exts)
                .push_next(&mut mi);
            let instance = entry.create_instance(&info, None).expect("instance");
            let debug = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let messenger = debug.create_debug_utils_messenger(&mi, None).unwrap();
            let physical = instance.enumerate_physical_devices().unwrap()[0];
            let queue_family = instance
                .get_physical_device_queue_family_properties(physical)
                .iter()
                .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
                .unwrap() as u32;
            // Unity enables the optional features the device has; BC among them.
            let supported = instance.get_physical_device_features(physical);
            let features = vk::PhysicalDeviceFeatures::default()
                .texture_compression_bc(supported.texture_compression_bc == vk::TRUE);
            let prio = [1.0];
            let queues = [vk::DeviceQueueCreateInfo::default()
                .queue_family_index(queue_family)
                .queue_priorities(&prio)];
            let device = instance
                .create_device(
                    physical,
                    &vk::DeviceCreateInfo::default()
                        .queue_create_infos(&queues)
                        .enabled_features(&features),
                    None,
                )
                .unwrap();
            let queue = device.get_device_queue(queue_family, 0);
            let pool = device
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(queue_family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .unwrap();
            let cmds = device
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(pool)
                        .level(vk::CommandBufferLevel::PRIMARY)
                        .command_buffer_count(2 * FRAMES_IN_FLIGHT as u32),
                )
                .unwrap();
            let frames = cmds
                .chunks(2)
                .map(|pair| Frame {
                    cmd: pair[0],
                    after_access: pair[1],
                    fence: device
                        .create_fence(
                            &vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED),
                            None,
                        )
                        .unwrap(),
                    number: 0,
                })
                .collect();
            *host() = Some(Host {
                entry,
                instance,
                debug,
                messenger,
                physical,
                device,
                queue,
                queue_family,
                pool,
                frames,
                renderer,
                callback: None,
                next_event_id: EVENT_ID_BASE,
                configured: Vec::new(),
                textures: HashMap::new(),
                recording: None,
                current_frame: 0,
                safe_frame: 0,
                in_render_pass: false,
            });
        }
        Unity { log }
    }

    /// The `IUnityInterfaces*` Unity passes to `UnityPluginLoad`.
    pub fn interfaces(&self) -> *mut IUnityInterfaces {
        &INTERFACES as *const IUnityInterfaces as *mut IUnityInterfaces
    }

    /// Sends a graphics-device event to the plugin's registered callback (if any).
    pub fn device_event(&self, event: UnityGfxDeviceEventType) {
        let cb = with_host(|h| h.callback);
        if let Some(cb) = cb {
            // SAFETY: the plugin's callback, registered through our IUnityGraphics.
            unsafe { cb(event) };
        }
    }

    /// Whether the plugin has a device-event callback registered.
    pub fn has_device_callback(&self) -> bool {
        with_host(|h| h.callback.is_some())
    }

    /// The configuration the plugin gave its event id through `ConfigureEvent`.
    pub fn event_config(&self, id: c_int) -> Option<UnityVulkanPluginEventConfig> {
        with_host(|h| h.configured.iter().find(|c| c.0 == id).map(|c| c.1))
    }

    /// `new Texture2DArray(w, h, layers, format, mips)`; returns `GetNativeTexturePtr()`.
    pub fn create_texture_array(
        &self,
        (w, h): (u32, u32),
        layers: u32,
        mips: u32,
        format: vk::Format,
    ) -> *mut c_void {
        with_host(|host| {
            let usage = vk::ImageUsageFlags::TRANSFER_SRC
                | vk::ImageUsageFlags::TRANSFER_DST
                | vk::ImageUsageFlags::SAMPLED;
            // SAFETY: valid create info; destroyed in Unity::drop.
            unsafe {
                let image = host
                    .device
                    .create_image(
                        &vk::ImageCreateInfo::default()
                            .image_type(vk::ImageType::TYPE_2D)
                            .format(format)
                            .extent(vk::Extent3D {
                                width: w,
                                height: h,
                                depth: 1,
                            })
                            .mip_levels(mips)
                            .array_layers(layers)
                            .samples(vk::SampleCountFlags::TYPE_1)
                            .tiling(vk::ImageTiling::OPTIMAL)
                            .usage(usage)
                            .initial_layout(vk::ImageLayout::UNDEFINED),
                        None,
                    )
                    .unwrap();
                let reqs = host.device.get_image_memory_requirements(image);
                let memory = host
                    .device
                    .allocate_memory(
                        &vk::MemoryAllocateInfo::default()
                            .allocation_size(reqs.size)
                            .memory_type_index(memory_type(
                                host,
                                reqs.memory_type_bits,
                                vk::MemoryPropertyFlags::DEVICE_LOCAL,
                            )),
                        None,
                    )
                    .unwrap();
                host.device.bind_image_memory(image, memory, 0).unwrap();
                let native = Box::new(image);
                let key = &*native as *const vk::Image as usize;
                host.textures.insert(
                    key,
                    Texture {
                        image,
                        memory,
                        layout: vk::ImageLayout::UNDEFINED,
                        format,
                        extent: (w, h),
                        layers,
                        mips,
                        usage,
                        native,
                    },
                );
                key as *mut c_void
            }
        })
    }

    /// The layout Unity tracks for a texture.
    pub fn tracked_layout(&self, native: *mut c_void) -> vk::ImageLayout {
        with_host(|h| h.textures[&(native as usize)].layout)
    }

    /// One frame: record a command buffer, call `during` inside it (where C# would have issued
    /// `CommandBuffer.IssuePluginEventAndData`), submit. Returns (current, safe) frame numbers.
    pub fn frame(&self, during: impl FnOnce()) -> (u64, u64) {
        with_host(|h| {
            h.current_frame += 1;
            let slot = (h.current_frame as usize) % FRAMES_IN_FLIGHT;
            // SAFETY: the slot's previous frame was submitted with this fence (or it starts signalled).
            unsafe {
                let (fence, cmd, number) = {
                    let f = &h.frames[slot];
                    (f.fence, f.cmd, f.number)
                };
                h.device.wait_for_fences(&[fence], true, u64::MAX).unwrap();
                h.safe_frame = h.safe_frame.max(number);
                // Frames complete in submission order: any signalled fence bounds the safe frame.
                for other in &h.frames {
                    if h.device.get_fence_status(other.fence) == Ok(true) {
                        h.safe_frame = h.safe_frame.max(other.number);
                    }
                }
                h.device.reset_fences(&[fence]).unwrap();
                h.device
                    .begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
                    .unwrap();
                h.frames[slot].number = h.current_frame;
                h.recording = Some(cmd);
            }
        });
        during();
        with_host(|h| {
            let slot = (h.current_frame as usize) % FRAMES_IN_FLIGHT;
            let (first, last) = (h.frames[slot].cmd, h.recording.take().unwrap());
            // SAFETY: recorded above (`last` is `first`, or the buffer a resource access switched
            // to); submitted in order with the slot's fence.
            unsafe {
                h.device.end_command_buffer(last).unwrap();
                let both = [first, last];
                let cmds = if first == last { &both[..1] } else { &both[..] };
                h.device
                    .queue_submit(
                        h.queue,
                        &[vk::SubmitInfo::default().command_buffers(cmds)],
                        h.frames[slot].fence,
                    )
                    .unwrap();
            }
            (h.current_frame, h.safe_frame)
        })
    }

    /// Waits for the GPU to finish every frame (as Unity does before reading a texture back).
    pub fn wait_idle(&self) {
        with_host(|h| {
            // SAFETY: no frame is being recorded.
            unsafe { h.device.device_wait_idle().unwrap() };
            h.safe_frame = h.current_frame;
        })
    }

    /// Reads a texture back (every layer and mip, `layer × mips + mip`), leaving its layout as Unity
    /// tracks it.
    pub fn read_texture(&self, native: *mut c_void, bytes_per_texel: u32) -> Vec<Vec<u8>> {
        self.wait_idle();
        with_host(|h| {
            let t = &h.textures[&(native as usize)];
            let shape = abtf::vulkan::readback::ImageShape {
                width: t.extent.0,
                height: t.extent.1,
                layers: t.layers,
                mips: t.mips,
                bytes_per_texel,
                blocks: abtf::vulkan::is_block_compressed(t.format),
            };
            let dev = h.device.clone();
            let alloc = |reqs: vk::MemoryRequirements| {
                // SAFETY: freed by the readback.
                Ok(unsafe {
                    dev.allocate_memory(
                        &vk::MemoryAllocateInfo::default()
                            .allocation_size(reqs.size)
                            .memory_type_index(memory_type(
                                h,
                                reqs.memory_type_bits,
                                vk::MemoryPropertyFlags::HOST_VISIBLE
                                    | vk::MemoryPropertyFlags::HOST_COHERENT,
                            )),
                        None,
                    )
                }
                .unwrap())
            };
            // SAFETY: our image, idle, in its tracked layout; the queue is ours and idle.
            unsafe {
                abtf::vulkan::readback::read_image(
                    &alloc,
                    &h.device,
                    h.queue,
                    h.queue_family,
                    t.image,
                    t.layout,
                    shape,
                )
            }
            .unwrap()
        })
    }
}

fn memory_type(h: &Host, bits: u32, want: vk::MemoryPropertyFlags) -> u32 {
    // SAFETY: live handles.
    let props = unsafe { h.instance.get_physical_device_memory_properties(h.physical) };
    (0..props.memory_type_count)
        .find(|&i| {
            bits & (1 << i) != 0 && props.memory_types[i as usize].property_flags.contains(want)
        })
        .expect("a memory type")
}

impl Drop for Unity {
    fn drop(&mut self) {
        let h = host().take().expect("the stand-in is running");
        // SAFETY: everything below was created in `start` / `create_texture_array`; destroyed once,
        // after the device is idle. The plugin must not have destroyed any of it (validation would
        // report a double destroy), and whatever the plugin left on the device is reported as a leak
        // by vkDestroyDevice.
        unsafe {
            h.device.device_wait_idle().unwrap();
            for (_, t) in h.textures {
                h.device.destroy_image(t.image, None);
                h.device.free_memory(t.memory, None);
                drop(t.native);
            }
            for f in &h.frames {
                h.device.destroy_fence(f.fence, None);
            }
            h.device.destroy_command_pool(h.pool, None);
            h.device.destroy_device(None);
            h.debug.destroy_debug_utils_messenger(h.messenger, None);
            h.instance.destroy_instance(None);
        }
        drop(h.entry);
    }
}

// ---------------------------------------------------------------------------------------------------
// The interface tables Unity hands the plugin.

static INTERFACES: IUnityInterfaces = IUnityInterfaces {
    get_interface: Some(get_interface),
    register_interface: None,
    get_interface_split: Some(get_interface_split),
    register_interface_split: None,
};

static GRAPHICS: IUnityGraphics = IUnityGraphics {
    get_renderer: Some(get_renderer),
    register_device_event_callback: Some(register_callback),
    unregister_device_event_callback: Some(unregister_callback),
    reserve_event_id_range: Some(reserve_event_id_range),
};

static VULKAN: IUnityGraphicsVulkanV2 = IUnityGraphicsVulkanV2 {
    v1: IUnityGraphicsVulkan {
        intercept_initialization: None,
        intercept_vulkan_api: None,
        configure_event: Some(configure_event),
        instance: Some(vulkan_instance),
        command_recording_state: Some(command_recording_state),
        access_texture: Some(access_texture),
        access_render_buffer_texture: None,
        access_render_buffer_resolve_texture: None,
        access_buffer: None,
        ensure_outside_render_pass: Some(ensure_outside_render_pass),
        ensure_inside_render_pass: None,
        access_queue: None,
        configure_swapchain: None,
    },
    access_texture_by_id: None,
    add_intercept_initialization: None,
    remove_intercept_initialization: None,
};

unsafe extern "system" fn get_interface(guid: UnityInterfaceGuid) -> *mut IUnityInterface {
    // SAFETY: forwarding.
    unsafe { get_interface_split(guid.high, guid.low) }
}

unsafe extern "system" fn get_interface_split(high: u64, low: u64) -> *mut IUnityInterface {
    let g = UnityInterfaceGuid { high, low };
    let vulkan = with_host(|h| h.renderer == RENDERER_VULKAN);
    if g == IUNITY_GRAPHICS_GUID {
        &GRAPHICS as *const IUnityGraphics as *mut c_void
    } else if vulkan && (g == IUNITY_GRAPHICS_VULKAN_V2_GUID || g == IUNITY_GRAPHICS_VULKAN_GUID) {
        &VULKAN as *const IUnityGraphicsVulkanV2 as *mut c_void
    } else {
        std::ptr::null_mut()
    }
}

unsafe extern "system" fn get_renderer() -> UnityGfxRenderer {
    with_host(|h| h.renderer)
}

unsafe extern "system" fn register_callback(cb: IUnityGraphicsDeviceEventCallback) {
    with_host(|h| h.callback = cb);
}

unsafe extern "system" fn unregister_callback(cb: IUnityGraphicsDeviceEventCallback) {
    with_host(|h| {
        if h.callback.map(|f| f as usize) == cb.map(|f| f as usize) {
            h.callback = None;
        }
    });
}

unsafe extern "system" fn reserve_event_id_range(count: c_int) -> c_int {
    with_host(|h| {
        let id = h.next_event_id;
        h.next_event_id += count;
        id
    })
}

unsafe extern "system" fn configure_event(id: c_int, cfg: *const UnityVulkanPluginEventConfig) {
    // SAFETY: the plugin passes a readable config.
    let cfg = unsafe { *cfg };
    with_host(|h| h.configured.push((id, cfg)));
}

unsafe extern "system" fn vulkan_instance() -> UnityVulkanInstance {
    with_host(|h| UnityVulkanInstance {
        pipeline_cache: vk::PipelineCache::null(),
        instance: h.instance.handle(),
        physical_device: h.physical,
        device: h.device.handle(),
        graphics_queue: h.queue,
        get_instance_proc_addr: Some(h.entry.static_fn().get_instance_proc_addr),
        queue_family_index: h.queue_family,
        reserved: [std::ptr::null_mut(); 8],
    })
}

unsafe extern "system" fn command_recording_state(
    out: *mut UnityVulkanRecordingState,
    _queue_access: c_int,
) -> bool {
    with_host(|h| {
        let Some(cmd) = h.recording else {
            return false;
        };
        // SAFETY: the plugin passes a writable state.
        unsafe {
            out.write(UnityVulkanRecordingState {
                command_buffer: cmd,
                command_buffer_level: vk::CommandBufferLevel::PRIMARY,
                render_pass: vk::RenderPass::null(),
                framebuffer: vk::Framebuffer::null(),
                sub_pass_index: -1,
                current_frame_number: h.current_frame,
                safe_frame_number: h.safe_frame,
                reserved: [std::ptr::null_mut(); 4],
            })
        };
        true
    })
}

unsafe extern "system" fn ensure_outside_render_pass() {
    with_host(|h| h.in_render_pass = false);
}

/// Unity's AccessTexture with PipelineBarrier: a barrier from the tracked layout to the requested one
/// in the frame's command buffer, then the image's description.
unsafe extern "system" fn access_texture(
    native: *mut c_void,
    sub: *const vk::ImageSubresource,
    layout: vk::ImageLayout,
    stages: vk::PipelineStageFlags,
    access: vk::AccessFlags,
    mode: c_int,
    out: *mut UnityVulkanImage,
) -> bool {
    with_host(|h| {
        let (Some(cmd), false) = (h.recording, h.in_render_pass) else {
            return false;
        };
        let dev = h.device.clone();
        let Some(t) = h.textures.get_mut(&(native as usize)) else {
            return false;
        };
        assert!(sub.is_null(), "the plugin asks for every subresource");
        if mode == ACCESS_PIPELINE_BARRIER && t.layout != layout {
            let b = vk::ImageMemoryBarrier::default()
                .old_layout(t.layout)
                .new_layout(layout)
                .src_access_mask(vk::AccessFlags::MEMORY_WRITE)
                .dst_access_mask(access)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .image(t.image)
                .subresource_range(vk::ImageSubresourceRange {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    base_mip_level: 0,
                    level_count: vk::REMAINING_MIP_LEVELS,
                    base_array_layer: 0,
                    layer_count: vk::REMAINING_ARRAY_LAYERS,
                });
            // SAFETY: the frame's command buffer is recording, outside a render pass.
            unsafe {
                dev.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::ALL_COMMANDS,
                    stages,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &[b],
                )
            };
            t.layout = layout;
            // Unity's resource access "may record commands, so the current
            // UnityVulkanRecordingState is invalidated" (IUnityGraphicsVulkan.h, NativeRenderingPlugin):
            // model the worst case — the frame's command buffer ends here and recording goes on in
            // another one. A plugin that records into the buffer of a state it read before this call
            // now records into an ended command buffer, which the validation layer reports.
            let slot = (h.current_frame as usize) % FRAMES_IN_FLIGHT;
            let next = h.frames[slot].after_access;
            if cmd != next {
                // SAFETY: `cmd` is recording (checked above); `next` is this frame's idle spare.
                unsafe {
                    dev.end_command_buffer(cmd).unwrap();
                    dev.begin_command_buffer(next, &vk::CommandBufferBeginInfo::default())
                        .unwrap();
                }
                h.recording = Some(next);
            }
        }
        // SAFETY: zeroed is valid for this C struct; the plugin passes a writable one.
        unsafe {
            let mut img: UnityVulkanImage = std::mem::zeroed();
            img.image = t.image;
            img.layout = t.layout;
            img.aspect = vk::ImageAspectFlags::COLOR;
            img.usage = t.usage;
            img.format = t.format;
            img.extent = vk::Extent3D {
                width: t.extent.0,
                height: t.extent.1,
                depth: 1,
            };
            img.tiling = vk::ImageTiling::OPTIMAL;
            img.image_type = vk::ImageType::TYPE_2D;
            img.samples = vk::SampleCountFlags::TYPE_1;
            img.layers = t.layers as c_int;
            img.mip_count = t.mips as c_int;
            out.write(img);
        }
        true
    })
}

/// Where the plugin is: `ABTF_CDYLIB` if set, else a `cargo build -p abtf-ffi --features vulkan --lib` into
/// `<target>/unity-standin` (its own target directory, so it never waits for the lock of the build
/// that runs this test).
pub fn cdylib_path() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        if let Some(p) = std::env::var_os("ABTF_CDYLIB") {
            return PathBuf::from(p);
        }
        let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let root = manifest.parent().unwrap().parent().unwrap().to_path_buf();
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| root.join("target"))
            .join("unity-standin");
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let status = std::process::Command::new(cargo)
            .current_dir(&root)
            .args([
                "build",
                "--quiet",
                "-p",
                "abtf-ffi",
                "--features",
                "vulkan",
                "--lib",
            ])
            .arg("--target-dir")
            .arg(&target)
            .status()
            .expect("running cargo to build libabtf");
        assert!(
            status.success(),
            "cargo build -p abtf-ffi --features vulkan failed"
        );
        target
            .join("debug")
            .join(libloading::library_filename("abtf"))
    })
    .clone()
}

/// A NUL-terminated path for the C ABI.
pub fn c_path(p: &std::path::Path) -> std::ffi::CString {
    std::ffi::CString::new(p.to_str().unwrap()).unwrap()
}

/// A C string buffer → String.
pub fn from_c(buf: &[c_char]) -> String {
    // SAFETY: the library NUL-terminates what it writes.
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}
