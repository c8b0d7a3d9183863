//! The Vulkan instance and device on lavapipe, with the Khronos validation layer (synchronisation
//! validation on) and a debug-utils messenger that records every warning and error.

use crate::Result;
use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::Mutex;

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// What to install when a piece of the Vulkan stack is missing (Debian package names).
pub const VULKAN_PACKAGES: &str = "mesa-vulkan-drivers libvulkan1 vulkan-validationlayers";

/// Makes lavapipe filter 8-bit UNORM textures in float (`GALLIVM_PERF=no_aos_sampling`) instead of
/// its default fast path, which returns filtered RGBA8 UNORM results truncated to 8 bits (errors up
/// to 1/255, measured 4.1e-3) — a driver shortcut, not the shader's error. Call it before the first
/// [`Gpu::new`] of the process: it is process-wide, and read once when the driver loads. Concurrent
/// callers wait for the first, so no Vulkan code reads the environment while it is written.
pub fn use_float_filtering_on_lavapipe() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let v = match std::env::var("GALLIVM_PERF") {
            Ok(old) if !old.is_empty() => format!("{old},no_aos_sampling"),
            _ => "no_aos_sampling".to_string(),
        };
        std::env::set_var("GALLIVM_PERF", v);
    });
}

/// Instance, lavapipe device, one compute queue and a command pool. Everything created from it borrows
/// it, so it is destroyed last.
pub struct Gpu {
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub command_pool: vk::CommandPool,
    pub memory: vk::PhysicalDeviceMemoryProperties,
    pub properties: vk::PhysicalDeviceProperties,
    /// e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub device_name: String,
    /// Dropped after the device (fields drop after `Gpu::drop`).
    pub validated: ValidatedInstance,
}

/// The instance with validation and the messenger; destroys both when dropped.
pub struct ValidatedInstance {
    _entry: ash::Entry,
    pub instance: ash::Instance,
    debug_utils: ash::ext::debug_utils::Instance,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Validation messages, written by the messenger callback through a raw pointer to this box.
    messages: Box<Mutex<Vec<String>>>,
}

impl Drop for ValidatedInstance {
    fn drop(&mut self) {
        // SAFETY: the device made from this instance is gone (Gpu::drop ran first).
        unsafe {
            self.debug_utils
                .destroy_debug_utils_messenger(self.messenger, None);
            self.instance.destroy_instance(None);
        }
    }
}

unsafe extern "system" fn record_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes a valid callback-data pointer for the call's duration; `user` is the
    // Box<Mutex<Vec<String>>> owned by Gpu, alive until the messenger is destroyed.
    let (data, messages) = unsafe { (&*data, &*(user as *const Mutex<Vec<String>>)) };
    let text = if data.p_message.is_null() {
        String::from("(no message)")
    } else {
        // SAFETY: a NUL-terminated string from the layer.
        unsafe { CStr::from_ptr(data.p_message) }
            .to_string_lossy()
            .into_owned()
    };
    if let Ok(mut m) = messages.lock() {
        m.push(format!("[{severity:?} {types:?}] {text}"));
    }
    vk::FALSE
}

impl Gpu {
    /// Opens lavapipe with validation. Fails, naming the Debian packages to install, when the Vulkan
    /// loader, the validation layer or lavapipe is missing.
    pub fn new() -> Result<Gpu> {
        // SAFETY: loading the system Vulkan loader; nothing else runs during the load.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| {
            format!("cannot load the Vulkan loader ({e}): install the Debian packages {VULKAN_PACKAGES}")
        })?;
        // SAFETY: plain queries on a loaded entry.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }
            .map_err(|e| format!("vkEnumerateInstanceLayerProperties: {e}"))?;
        let has_validation = layers
            .iter()
            .any(|l| l.layer_name_as_c_str().ok() == Some(VALIDATION_LAYER));
        if !has_validation {
            return Err(format!(
                "the Vulkan validation layer is missing: install the Debian package vulkan-validationlayers \
                 (all of: {VULKAN_PACKAGES})"
            ));
        }

        let messages: Box<Mutex<Vec<String>>> = Box::default();
        let user = &*messages as *const Mutex<Vec<String>> as *mut c_void;
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(record_message))
            .user_data(user);
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let app = vk::ApplicationInfo::default()
            .application_name(c"abtf-shader-tests")
            .api_version(vk::API_VERSION_1_1);
        let layer_names = [VALIDATION_LAYER.as_ptr()];
        let extensions = [
            ash::ext::debug_utils::NAME.as_ptr(),
            ash::ext::validation_features::NAME.as_ptr(),
        ];
        let info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&extensions)
            .push_next(&mut messenger_info)
            .push_next(&mut features);
        // SAFETY: every pointer in `info` outlives the call.
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|e| {
            format!("vkCreateInstance with validation failed ({e}): install the Debian packages {VULKAN_PACKAGES}")
        })?;
        let debug_utils = ash::ext::debug_utils::Instance::new(&entry, &instance);
        // SAFETY: the create info is valid; `user` stays alive in `messages` (moved into Gpu below).
        let messenger =
            match unsafe { debug_utils.create_debug_utils_messenger(&messenger_info, None) } {
                Ok(m) => m,
                Err(e) => {
                    // SAFETY: nothing else was created from the instance.
                    unsafe { instance.destroy_instance(None) };
                    return Err(format!("vkCreateDebugUtilsMessengerEXT: {e}"));
                }
            };
        let validated = ValidatedInstance {
            _entry: entry,
            instance,
            debug_utils,
            messenger,
            messages,
        };
        open_lavapipe(validated)
    }
}

/// Picks lavapipe and creates the device; on failure `validated` is dropped (instance destroyed).
fn open_lavapipe(validated: ValidatedInstance) -> Result<Gpu> {
    let instance = &validated.instance;
    {
        // SAFETY: queries on a live instance.
        let physicals = unsafe { instance.enumerate_physical_devices() }
            .map_err(|e| format!("vkEnumeratePhysicalDevices: {e}"))?;
        let mut names = Vec::new();
        let mut chosen = None;
        for &p in &physicals {
            // SAFETY: as above.
            let props = unsafe { instance.get_physical_device_properties(p) };
            let name = props
                .device_name_as_c_str()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if chosen.is_none() && name.starts_with("llvmpipe") {
                chosen = Some((p, props, name.clone()));
            }
            names.push(name);
        }
        let (physical, properties, name) = chosen.ok_or_else(|| {
            format!(
                "no lavapipe (llvmpipe) Vulkan device among {names:?}: install the Debian packages {VULKAN_PACKAGES}"
            )
        })?;
        // SAFETY: as above.
        let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let family = families
            .iter()
            .position(|f| {
                f.queue_flags.contains(vk::QueueFlags::COMPUTE) && f.timestamp_valid_bits > 0
            })
            .ok_or("lavapipe has no compute queue with timestamps")? as u32;
        let priorities = [1.0f32];
        let queue_info = vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities);
        // BC7 / BC6H layers are sampled as the GPU's own block formats where it has them (lavapipe
        // does: textureCompressionBC).
        // SAFETY: a query on a live physical device.
        let supported = unsafe { instance.get_physical_device_features(physical) };
        let features = vk::PhysicalDeviceFeatures::default()
            .texture_compression_bc(supported.texture_compression_bc == vk::TRUE);
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(std::slice::from_ref(&queue_info))
            .enabled_features(&features);
        // SAFETY: valid create info; the physical device belongs to this instance.
        let device = unsafe { instance.create_device(physical, &info, None) }
            .map_err(|e| format!("vkCreateDevice on {name}: {e}"))?;
        // SAFETY: the family was requested with one queue.
        let queue = unsafe { device.get_device_queue(family, 0) };
        // SAFETY: as above.
        let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create info on a live device.
        let command_pool = match unsafe { device.create_command_pool(&pool_info, None) } {
            Ok(p) => p,
            Err(e) => {
                // SAFETY: nothing else was created from the device.
                unsafe { device.destroy_device(None) };
                return Err(format!("vkCreateCommandPool: {e}"));
            }
        };
        Ok(Gpu {
            physical,
            device,
            queue,
            queue_family: family,
            command_pool,
            memory,
            properties,
            device_name: name,
            validated,
        })
    }
}

impl Gpu {
    /// A memory type allowed by `type_bits` with all of `flags`.
    pub fn memory_type(&self, type_bits: u32, flags: vk::MemoryPropertyFlags) -> Result<u32> {
        (0..self.memory.memory_type_count)
            .find(|&i| {
                type_bits & (1 << i) != 0
                    && self.memory.memory_types[i as usize]
                        .property_flags
                        .contains(flags)
            })
            .ok_or_else(|| format!("no memory type with {flags:?} in bits {type_bits:#b}"))
    }

    /// Records commands with `record`, submits them and waits for completion.
    pub fn submit_and_wait(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let d = &self.device;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used from this thread only.
        let cb = unsafe { d.allocate_command_buffers(&alloc) }
            .map_err(|e| format!("vkAllocateCommandBuffers: {e}"))?[0];
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: a fresh command buffer.
            unsafe { d.begin_command_buffer(cb, &begin) }
                .map_err(|e| format!("vkBeginCommandBuffer: {e}"))?;
            record(cb);
            // SAFETY: recording was begun above.
            unsafe { d.end_command_buffer(cb) }.map_err(|e| format!("vkEndCommandBuffer: {e}"))?;
            // SAFETY: valid create info.
            let fence = unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) }
                .map_err(|e| format!("vkCreateFence: {e}"))?;
            let cbs = [cb];
            let submit = vk::SubmitInfo::default().command_buffers(&cbs);
            // SAFETY: the command buffer is executable; the fence is unsignalled. We wait before
            // destroying anything it uses.
            let waited = unsafe {
                d.queue_submit(self.queue, &[submit], fence)
                    .and_then(|_| d.wait_for_fences(&[fence], true, u64::MAX))
            };
            // SAFETY: the fence is no longer in use (waited, or the submit failed).
            unsafe { d.destroy_fence(fence, None) };
            waited.map_err(|e| format!("vkQueueSubmit / vkWaitForFences: {e}"))
        })();
        // SAFETY: the command buffer is not pending (waited above or never submitted).
        unsafe { d.free_command_buffers(self.command_pool, &[cb]) };
        result
    }

    /// Takes the validation messages recorded so far.
    pub fn take_messages(&self) -> Vec<String> {
        std::mem::take(
            &mut *self
                .validated
                .messages
                .lock()
                .unwrap_or_else(|p| p.into_inner()),
        )
    }

    /// Fails with every recorded validation warning or error.
    pub fn check_validation(&self, what: &str) -> Result<()> {
        let m = self.take_messages();
        if m.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "{} validation message(s) during {what}:\n{}",
                m.len(),
                m.join("\n")
            ))
        }
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        // SAFETY: everything made from the device borrowed Gpu and is gone; wait for idle first.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
            self.device.destroy_device(None);
        }
    }
}
