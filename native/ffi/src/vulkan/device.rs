//! The device the uploader works on: ours (standalone: instance, device and queue created here and
//! destroyed on drop) or someone else's (Unity's: the handles are borrowed and never destroyed).

use super::error::{GpuError, GpuResult};
use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::{Arc, Mutex};

/// What the uploader needs to know about a device.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeviceCaps {
    /// `maxImageArrayLayers` (possibly lowered by [`StandaloneOptions::max_array_layers`]): a material
    /// with more layers is split over several arrays.
    pub max_array_layers: u32,
    /// `maxImageDimension2D`, texels.
    pub max_image_dimension_2d: u32,
    /// Whether BC formats may be used: the `textureCompressionBC` feature is enabled on our own device,
    /// or (borrowed device) supported by the physical device — Unity enables what the device supports.
    pub texture_compression_bc: bool,
    /// The driver's name for the device ("llvmpipe (LLVM 15.0.6, 256 bits)").
    pub device_name: String,
}

/// Options for a device the plugin creates itself (tests, benchmarks, tools without Unity).
#[derive(Clone, Debug)]
pub struct StandaloneOptions {
    /// Enable VK_LAYER_KHRONOS_validation and a debug messenger that records every warning and error
    /// into [`Gpu::validation_log`] (including object leaks reported when the device is destroyed).
    pub validation: bool,
    /// Enable `textureCompressionBC` when the device supports it. `false` creates a device with the
    /// feature off, so [`DeviceCaps::texture_compression_bc`] is false.
    pub enable_bc: bool,
    /// Report at most this many array layers (tests of the array split on a device whose real limit is
    /// large); `None` keeps the device's own limit.
    pub max_array_layers: Option<u32>,
}

impl Default for StandaloneOptions {
    fn default() -> Self {
        StandaloneOptions {
            validation: false,
            enable_bc: true,
            max_array_layers: None,
        }
    }
}

/// Validation-layer messages (warnings and errors) seen by a standalone device's debug messenger.
#[derive(Debug, Default)]
pub struct ValidationLog {
    messages: Mutex<Vec<String>>,
}

impl ValidationLog {
    /// Every message so far.
    pub fn messages(&self) -> Vec<String> {
        self.messages
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    fn push(&self, m: String) {
        self.messages
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(m);
    }
}

/// Handles only a standalone device holds: the loader, the messenger and the log it writes.
struct Owned {
    _entry: ash::Entry,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    log: Arc<ValidationLog>,
}

/// An instance, a physical device, a device and one queue.
///
/// Ownership: a standalone `Gpu` created its handles and destroys them on drop (after waiting for the
/// device to be idle); a borrowed one (Unity's) destroys nothing. Every object the uploader creates on
/// either holds an `Arc<Gpu>`, so the device outlives them.
pub struct Gpu {
    instance: ash::Instance,
    device: ash::Device,
    physical: vk::PhysicalDevice,
    queue: vk::Queue,
    queue_family: u32,
    /// `vkQueueSubmit` needs the queue externally synchronised; jobs on one standalone device share it.
    queue_lock: Mutex<()>,
    memory: vk::PhysicalDeviceMemoryProperties,
    caps: DeviceCaps,
    owned: Option<Owned>,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu")
            .field("device", &self.device.handle())
            .field("owned", &self.owned.is_some())
            .field("caps", &self.caps)
            .finish()
    }
}

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // No panic may unwind into the driver.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the loader passes valid callback data; `user` is the Arc<ValidationLog> kept alive
        // by the Gpu until after the messenger is destroyed.
        let (msg, log) = unsafe {
            let d = &*data;
            let msg = if d.p_message.is_null() {
                "(no message)".into()
            } else {
                CStr::from_ptr(d.p_message).to_string_lossy().into_owned()
            };
            (msg, &*(user as *const ValidationLog))
        };
        log.push(format!("{severity:?} {types:?}: {msg}"));
    });
    vk::FALSE
}

/// Destroys an instance (and its messenger) unless disarmed: creation steps after the instance may fail.
struct InstanceGuard {
    instance: ash::Instance,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    armed: bool,
}

impl Drop for InstanceGuard {
    fn drop(&mut self) {
        if self.armed {
            // SAFETY: created by Gpu::standalone, no child object is alive (device creation failed).
            unsafe {
                if let Some((du, m)) = &self.messenger {
                    du.destroy_debug_utils_messenger(*m, None);
                }
                self.instance.destroy_instance(None);
            }
        }
    }
}

impl Gpu {
    /// Creates an instance, picks the first device with a graphics queue and creates a device with one
    /// queue (Vulkan 1.1).
    pub fn standalone(opts: &StandaloneOptions) -> GpuResult<Arc<Gpu>> {
        // SAFETY: loading the system's Vulkan loader; its entry points stay valid while `entry` lives
        // (kept in `Owned` until after the instance is destroyed).
        let entry = unsafe { ash::Entry::load() }.map_err(|e| {
            GpuError::unsupported(format!("cannot load the Vulkan loader (libvulkan): {e}"))
        })?;
        let log = Arc::new(ValidationLog::default());
        let app = vk::ApplicationInfo::default()
            .application_name(c"libabtf")
            .api_version(vk::API_VERSION_1_1);
        let layers = [VALIDATION_LAYER.as_ptr()];
        let extensions = [ash::ext::debug_utils::NAME.as_ptr()];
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
            .pfn_user_callback(Some(debug_callback))
            .user_data(Arc::as_ptr(&log) as *mut c_void);
        let mut info = vk::InstanceCreateInfo::default().application_info(&app);
        if opts.validation {
            info = info
                .enabled_layer_names(&layers)
                .enabled_extension_names(&extensions)
                // Also catches messages of vkCreateInstance / vkDestroyInstance themselves.
                .push_next(&mut messenger_info);
        }
        // SAFETY: valid create info; the instance is destroyed in Drop (or by the guard below).
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|r| {
            let what = if opts.validation {
                "creating a Vulkan instance with VK_LAYER_KHRONOS_validation (is the package \
                 vulkan-validationlayers installed?)"
            } else {
                "creating a Vulkan instance"
            };
            GpuError::vk(what, r)
        })?;
        let mut guard = InstanceGuard {
            instance: instance.clone(),
            messenger: None,
            armed: true,
        };
        let messenger = if opts.validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            // SAFETY: valid create info; the callback's user data outlives the messenger (see Drop).
            let m = unsafe { du.create_debug_utils_messenger(&messenger_info, None) }
                .map_err(|r| GpuError::vk("creating the debug messenger", r))?;
            Some((du, m))
        } else {
            None
        };
        guard.messenger = messenger.clone();

        // SAFETY: a live instance.
        let physicals = unsafe { instance.enumerate_physical_devices() }
            .map_err(|r| GpuError::vk("enumerating physical devices", r))?;
        let (physical, queue_family) = physicals
            .iter()
            .find_map(|&p| {
                // SAFETY: p comes from this instance.
                let families = unsafe { instance.get_physical_device_queue_family_properties(p) };
                families
                    .iter()
                    .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
                    .map(|i| (p, i as u32))
            })
            .ok_or_else(|| GpuError::unsupported("no Vulkan device with a graphics queue"))?;
        // SAFETY: physical comes from this instance.
        let supported = unsafe { instance.get_physical_device_features(physical) };
        let bc = opts.enable_bc && supported.texture_compression_bc == vk::TRUE;
        let features = vk::PhysicalDeviceFeatures::default().texture_compression_bc(bc);
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let dinfo = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&features);
        // SAFETY: valid create info for a device of this instance; destroyed in Drop.
        let device = unsafe { instance.create_device(physical, &dinfo, None) }
            .map_err(|r| GpuError::vk("creating the Vulkan device", r))?;
        guard.armed = false;
        drop(guard);
        // SAFETY: family and index 0 were requested above.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        // SAFETY: live handles.
        let mut gpu =
            unsafe { Self::assemble(instance, device, physical, queue, queue_family, bc) };
        if let Some(cap) = opts.max_array_layers {
            gpu.caps.max_array_layers = gpu.caps.max_array_layers.min(cap.max(1));
        }
        gpu.owned = Some(Owned {
            _entry: entry,
            messenger,
            log,
        });
        Ok(Arc::new(gpu))
    }

    /// Wraps a device someone else created (Unity's, from `IUnityGraphicsVulkan::Instance`). Nothing is
    /// destroyed when the `Gpu` drops.
    ///
    /// # Safety
    /// - `get_instance_proc_addr` is the loader entry that created `instance`; `physical`, `device` and
    ///   `queue` (of `queue_family`) belong to it.
    /// - All of them stay valid for as long as this `Gpu` and everything created on it live.
    pub unsafe fn borrowed(
        get_instance_proc_addr: vk::PFN_vkGetInstanceProcAddr,
        instance: vk::Instance,
        physical: vk::PhysicalDevice,
        device: vk::Device,
        queue: vk::Queue,
        queue_family: u32,
    ) -> GpuResult<Arc<Gpu>> {
        if instance == vk::Instance::null() || device == vk::Device::null() {
            return Err(GpuError::invalid(
                "the host's Vulkan instance or device is NULL (not initialised yet?)",
            ));
        }
        let static_fn = ash::StaticFn {
            get_instance_proc_addr,
        };
        // SAFETY: by the contract above.
        let instance = unsafe { ash::Instance::load(&static_fn, instance) };
        // SAFETY: by the contract above.
        let device = unsafe { ash::Device::load(instance.fp_v1_0(), device) };
        // SAFETY: physical belongs to the instance.
        let bc = unsafe { instance.get_physical_device_features(physical) }.texture_compression_bc
            == vk::TRUE;
        // SAFETY: live handles by contract.
        Ok(Arc::new(unsafe {
            Self::assemble(instance, device, physical, queue, queue_family, bc)
        }))
    }

    /// # Safety
    /// Live handles of one instance.
    unsafe fn assemble(
        instance: ash::Instance,
        device: ash::Device,
        physical: vk::PhysicalDevice,
        queue: vk::Queue,
        queue_family: u32,
        bc: bool,
    ) -> Gpu {
        // SAFETY: physical belongs to instance.
        let (props, memory) = unsafe {
            (
                instance.get_physical_device_properties(physical),
                instance.get_physical_device_memory_properties(physical),
            )
        };
        let device_name = props
            .device_name_as_c_str()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Gpu {
            instance,
            device,
            physical,
            queue,
            queue_family,
            queue_lock: Mutex::new(()),
            memory,
            caps: DeviceCaps {
                max_array_layers: props.limits.max_image_array_layers,
                max_image_dimension_2d: props.limits.max_image_dimension2_d,
                texture_compression_bc: bc,
                device_name,
            },
            owned: None,
        }
    }

    pub fn caps(&self) -> &DeviceCaps {
        &self.caps
    }
    pub fn device(&self) -> &ash::Device {
        &self.device
    }
    pub fn instance(&self) -> &ash::Instance {
        &self.instance
    }
    pub fn physical_device(&self) -> vk::PhysicalDevice {
        self.physical
    }
    pub fn queue_family(&self) -> u32 {
        self.queue_family
    }
    pub fn memory_properties(&self) -> &vk::PhysicalDeviceMemoryProperties {
        &self.memory
    }
    /// Whether this `Gpu` created (and will destroy) its instance and device.
    pub fn owns_device(&self) -> bool {
        self.owned.is_some()
    }
    /// The validation messages of a standalone device created with validation (empty otherwise).
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.owned
            .as_ref()
            .map_or_else(Default::default, |o| o.log.clone())
    }

    /// Runs `f` with the queue held (its submissions are externally synchronised).
    pub(crate) fn with_queue<T>(&self, f: impl FnOnce(vk::Queue) -> T) -> T {
        let _held = self.queue_lock.lock().unwrap_or_else(|p| p.into_inner());
        f(self.queue)
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        if let Some(owned) = self.owned.take() {
            // SAFETY: we created these; every object created on the device holds an Arc<Gpu>, so none
            // is alive now. The messenger goes after the device so it reports leaked objects; the log
            // it writes to (in `owned`) is dropped last.
            unsafe {
                let _ = self.device.device_wait_idle();
                self.device.destroy_device(None);
                if let Some((du, m)) = &owned.messenger {
                    du.destroy_debug_utils_messenger(*m, None);
                }
                self.instance.destroy_instance(None);
            }
            drop(owned);
        }
    }
}
