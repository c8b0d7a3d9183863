//! What the plugin does when Unity calls it: load, unload, the graphics-device events and the
//! render-thread event. The exported C entry points (`UnityPluginLoad`, `UnityPluginUnload`, the
//! device-event callback and the render-event function) are thin wrappers in `crate::ffi::unity`,
//! inside the C ABI's panic boundary; nothing here depends on the C ABI.
//!
//! Unity calls `UnityPluginLoad` once (on the main thread) with its interface registry; we register a
//! device-event callback and also run the Initialize handler by hand, since the device may already
//! exist (the event fired before we were loaded). On Vulkan, Initialize wraps Unity's instance and
//! device in a borrowed [`crate::vulkan::Gpu`] (nothing of Unity's is ever destroyed by us) and
//! configures our render event to run outside a render pass. Shutdown ends every upload while the
//! device still exists. The render event (`CommandBuffer.IssuePluginEventAndData(func, id, job)`)
//! records the job's filled staging slots into Unity's command buffer.

use super::interfaces::*;
use std::ffi::c_int;
use std::sync::Mutex;

/// What Unity gave us at load time.
struct Host {
    interfaces: *mut IUnityInterfaces,
    graphics: *mut IUnityGraphics,
    renderer: UnityGfxRenderer,
    event_id: c_int,
    /// Why the GPU path is off on this renderer (a message for `abtf_gpu_caps`).
    gpu_path_off: String,
    #[cfg(feature = "vulkan")]
    vulkan: Option<vulkan::VulkanHost>,
}

// SAFETY: the pointers are Unity's interface tables, valid from UnityPluginLoad until UnityPluginUnload
// and callable from any thread (Unity's documentation); the state is behind a Mutex.
unsafe impl Send for Host {}

static HOST: Mutex<Option<Host>> = Mutex::new(None);

fn host() -> std::sync::MutexGuard<'static, Option<Host>> {
    HOST.lock().unwrap_or_else(|p| p.into_inner())
}

/// The renderer Unity reported (0 before `UnityPluginLoad` or when it gave no IUnityGraphics).
pub fn renderer() -> UnityGfxRenderer {
    host().as_ref().map_or(0, |h| h.renderer)
}

/// The event id C# passes with the render-event function (from `ReserveEventIDRange`; 0 before load).
pub fn event_id() -> c_int {
    host().as_ref().map_or(0, |h| h.event_id)
}

/// Whether uploads can go through Vulkan now.
pub fn gpu_path_available() -> bool {
    #[cfg(feature = "vulkan")]
    {
        host().as_ref().is_some_and(|h| h.vulkan.is_some())
    }
    #[cfg(not(feature = "vulkan"))]
    {
        false
    }
}

/// Why the GPU path is not available (for error messages).
pub fn gpu_path_off_reason() -> String {
    if !cfg!(feature = "vulkan") {
        return "this libabtf was built without the Vulkan path (feature `vulkan`): use the CPU path \
                (abtf_read_layer into Texture2DArray.GetPixelData)"
            .into();
    }
    match host().as_ref() {
        None => {
            "UnityPluginLoad has not been called (outside Unity, or the plugin is not loaded as a \
                 native plugin): use the CPU path (abtf_read_layer)"
                .into()
        }
        Some(h) if h.gpu_path_off.is_empty() => "the GPU path is not ready".into(),
        Some(h) => h.gpu_path_off.clone(),
    }
}

/// What `UnityPluginUnload` does (the C entry point is in `crate::ffi::unity`): unregisters
/// `callback` (the device-event callback [`load`] registered), ends every upload and forgets Unity.
pub fn unload(callback: IUnityGraphicsDeviceEventCallback) {
    let graphics = host().as_ref().map(|h| h.graphics);
    if let Some(g) = graphics.filter(|g| !g.is_null()) {
        // SAFETY: Unity's table, valid until UnityPluginUnload returns.
        if let Some(unregister) = unsafe { (*g).unregister_device_event_callback } {
            // SAFETY: Unity's function; `load` registered this callback.
            unsafe { unregister(callback) };
        }
    }
    device_event(DEVICE_EVENT_SHUTDOWN);
    *host() = None;
}

/// What `UnityPluginLoad` does (the C entry point is in `crate::ffi::unity`): records Unity's
/// interfaces, reserves our event id, registers `callback` for device events (it must call
/// [`device_event`]) and runs the Initialize handler, since the device may already exist.
///
/// # Safety
/// `interfaces` is NULL or Unity's registry, valid until `UnityPluginUnload`.
pub unsafe fn load(interfaces: *mut IUnityInterfaces, callback: IUnityGraphicsDeviceEventCallback) {
    let mut h = Host {
        interfaces,
        graphics: std::ptr::null_mut(),
        renderer: 0,
        event_id: 0,
        gpu_path_off: String::new(),
        #[cfg(feature = "vulkan")]
        vulkan: None,
    };
    // SAFETY: NULL or Unity's registry by contract.
    let get = (!interfaces.is_null())
        .then(|| unsafe { (*interfaces).get_interface_split })
        .flatten();
    if let Some(get) = get {
        // SAFETY: Unity's function; returns NULL for an unknown interface.
        h.graphics = unsafe { get(IUNITY_GRAPHICS_GUID.high, IUNITY_GRAPHICS_GUID.low) }.cast();
    }
    if h.graphics.is_null() {
        h.gpu_path_off = "Unity provided no IUnityGraphics interface: CPU path only".into();
        *host() = Some(h);
        return;
    }
    let graphics = h.graphics;
    *host() = Some(h);
    // No lock is held while Unity runs: it may call on_device_event from inside.
    // SAFETY: Unity's table.
    let g = unsafe { &*graphics };
    if let Some(reserve) = g.reserve_event_id_range {
        // SAFETY: Unity's function.
        let id = unsafe { reserve(1) };
        if let Some(h) = host().as_mut() {
            h.event_id = id;
        }
    }
    if let Some(register) = g.register_device_event_callback {
        // SAFETY: Unity's function; the callback is a static function.
        unsafe { register(callback) };
    }
    // The device may already exist: the Initialize event would then never reach us.
    device_event(DEVICE_EVENT_INITIALIZE);
}

/// A graphics-device event from Unity (Initialize, Shutdown; the Direct3D 9 reset events are
/// ignored).
pub fn device_event(event: UnityGfxDeviceEventType) {
    match event {
        DEVICE_EVENT_INITIALIZE => initialize(),
        DEVICE_EVENT_SHUTDOWN => {
            #[cfg(feature = "vulkan")]
            {
                let v = host().as_mut().and_then(|h| h.vulkan.take());
                if let Some(v) = v {
                    vulkan::shutdown(v);
                }
            }
            if let Some(h) = host().as_mut() {
                h.renderer = 0;
            }
        }
        _ => {} // BeforeReset / AfterReset: Direct3D 9 only.
    }
}

fn initialize() {
    let (graphics, interfaces, event_id) = match host().as_ref() {
        Some(h) if !h.graphics.is_null() => (h.graphics, h.interfaces, h.event_id),
        _ => return,
    };
    // SAFETY: Unity's table, valid while loaded.
    let renderer = match unsafe { (*graphics).get_renderer } {
        // SAFETY: Unity's function.
        Some(f) => unsafe { f() },
        None => 0,
    };
    let mut off = String::new();
    if renderer != RENDERER_VULKAN {
        off = format!(
            "the renderer is {} ({renderer}): the GPU path is Vulkan only, use the CPU path \
             (abtf_read_layer)",
            renderer_name(renderer)
        );
    }
    #[cfg(feature = "vulkan")]
    let vulkan = if renderer == RENDERER_VULKAN {
        // SAFETY: Unity's registry, valid while loaded.
        match unsafe { vulkan::VulkanHost::new(interfaces, event_id) } {
            Ok(v) => Some(v),
            Err(e) => {
                off = format!("the Vulkan path could not start: {e}");
                None
            }
        }
    } else {
        None
    };
    #[cfg(not(feature = "vulkan"))]
    {
        let _ = (interfaces, event_id);
        if renderer == RENDERER_VULKAN {
            off = gpu_path_off_reason();
        }
    }
    if let Some(h) = host().as_mut() {
        h.renderer = renderer;
        h.gpu_path_off = off;
        #[cfg(feature = "vulkan")]
        {
            h.vulkan = vulkan;
        }
    }
}

/// A render-thread event (`crate::ffi::unity::on_render_event`) with its data: an `AbtfUpload*`
/// as an address, or anything (an unknown job, or a renderer without the GPU path, does nothing).
pub fn render_event(data: usize) {
    #[cfg(feature = "vulkan")]
    vulkan::render_event(data);
    #[cfg(not(feature = "vulkan"))]
    let _ = data;
}

#[cfg(feature = "vulkan")]
pub(crate) mod vulkan {
    //! The Vulkan half: Unity's device, the job registry, the render event.

    use super::super::interfaces::*;
    use super::super::vulkan_interface::*;
    use crate::vulkan::{
        is_block_compressed, Gpu, GpuError, GpuErrorKind, GpuResult, Upload, UploadOptions,
        UploadPhase, UploadProgress,
    };
    use abtf_core::array_split::ArraySplit;
    use abtf_core::material::Material;
    use ash::vk;
    use std::ffi::c_int;
    use std::sync::{Arc, Mutex, MutexGuard};

    pub(crate) struct VulkanHost {
        iface: *const IUnityGraphicsVulkan,
        pub gpu: Arc<Gpu>,
    }

    impl VulkanHost {
        /// # Safety
        /// `interfaces` is Unity's live registry.
        pub unsafe fn new(interfaces: *mut IUnityInterfaces, event_id: c_int) -> GpuResult<Self> {
            // SAFETY: by contract.
            let get = unsafe { (*interfaces).get_interface_split }.ok_or_else(|| {
                GpuError::unsupported("IUnityInterfaces has no GetInterfaceSplit")
            })?;
            // V2 starts with V1's table, so either serves as V1.
            let mut iface: *const IUnityGraphicsVulkan = std::ptr::null();
            for g in [IUNITY_GRAPHICS_VULKAN_V2_GUID, IUNITY_GRAPHICS_VULKAN_GUID] {
                // SAFETY: Unity's function.
                iface = unsafe { get(g.high, g.low) }.cast();
                if !iface.is_null() {
                    break;
                }
            }
            if iface.is_null() {
                return Err(GpuError::unsupported(
                    "the renderer is Vulkan but Unity provided no IUnityGraphicsVulkan",
                ));
            }
            // SAFETY: Unity's table, valid while loaded.
            let t = unsafe { &*iface };
            let (Some(instance), Some(_), Some(_), Some(_)) = (
                t.instance,
                t.command_recording_state,
                t.access_texture,
                t.ensure_outside_render_pass,
            ) else {
                return Err(GpuError::unsupported(
                    "IUnityGraphicsVulkan lacks a function we need",
                ));
            };
            // SAFETY: Unity's function.
            let inst = unsafe { instance() };
            let gipa = inst.get_instance_proc_addr.ok_or_else(|| {
                GpuError::unsupported("Unity's UnityVulkanInstance has no vkGetInstanceProcAddr")
            })?;
            // SAFETY: Unity's instance, device and queue live until the Shutdown device event, when
            // `shutdown` drops everything made on them.
            let gpu = unsafe {
                Gpu::borrowed(
                    gipa,
                    inst.instance,
                    inst.physical_device,
                    inst.device,
                    inst.graphics_queue,
                    inst.queue_family_index,
                )?
            };
            if let Some(configure) = t.configure_event {
                // Copies cannot be recorded inside a render pass; we do not touch the queue.
                let cfg = UnityVulkanPluginEventConfig {
                    render_pass_precondition: RENDER_PASS_ENSURE_OUTSIDE,
                    graphics_queue_access: QUEUE_ACCESS_DONT_CARE,
                    flags: 0,
                };
                // SAFETY: Unity's function; the config is copied.
                unsafe { configure(event_id, &cfg) };
            }
            Ok(VulkanHost { iface, gpu })
        }
    }

    /// An upload into Unity's texture arrays. `upload` is taken (dropped) when the job is freed or the
    /// device shuts down; `ended` then keeps its last progress.
    pub(crate) struct UnityJob {
        upload: Mutex<Option<Upload>>,
        ended: Mutex<Option<UploadProgress>>,
        textures: Vec<usize>,
        split: ArraySplit,
        width: u32,
        height: u32,
        mips: u32,
        texel: abtf_core::TexelFormat,
        /// The block format copied as blocks (`external_uploads_blocks`), or `None`: decoded texels.
        blocks: Option<abtf_core::BlockFormat>,
        bc_allowed: bool,
    }

    impl UnityJob {
        fn lock(&self) -> MutexGuard<'_, Option<Upload>> {
            self.upload.lock().unwrap_or_else(|p| p.into_inner())
        }

        pub fn progress(&self) -> UploadProgress {
            if let Some(up) = self.lock().as_ref() {
                return up.progress();
            }
            self.ended
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .clone()
                .expect("a job without an upload has ended")
        }

        pub fn cancel(&self) {
            if let Some(up) = self.lock().as_ref() {
                up.cancel();
            }
        }

        /// Drops the upload (it must have nothing in flight), keeping its last progress.
        fn end(&self, why: Option<&str>) {
            let mut up = self.lock();
            if let Some(u) = up.take() {
                let mut p = u.progress();
                if p.phase == UploadPhase::Running {
                    p.phase = UploadPhase::Failed;
                    p.error = Some(GpuError::new(
                        GpuErrorKind::Gpu,
                        why.unwrap_or("the upload ended early"),
                    ));
                }
                *self.ended.lock().unwrap_or_else(|p| p.into_inner()) = Some(p);
                drop(u);
            }
        }

        fn in_flight(&self) -> bool {
            self.lock().as_ref().is_some_and(|u| u.in_flight())
        }

        /// One render-thread step: retire what Unity has finished, record what the workers filled.
        ///
        /// # Safety
        /// On Unity's render thread inside our plugin event, with `t` Unity's live table and `state`
        /// just read from it (used only to retire and to decide whether to record; the command
        /// buffer is read again after the texture accesses).
        unsafe fn pump(&self, t: &IUnityGraphicsVulkan, state: &UnityVulkanRecordingState) {
            let guard = self.lock();
            let Some(up) = guard.as_ref() else { return };
            up.retire(state.safe_frame_number);
            if !up.has_filled()
                || state.render_pass != vk::RenderPass::null()
                || state.command_buffer == vk::CommandBuffer::null()
            {
                return;
            }
            let access = t.access_texture.expect("checked at initialisation");
            let mut images = Vec::with_capacity(self.textures.len());
            for (a, &tex) in self.textures.iter().enumerate() {
                // SAFETY: zeroed is a valid bit pattern for this plain C struct.
                let mut img: UnityVulkanImage = unsafe { std::mem::zeroed() };
                // SAFETY: Unity's function on its render thread; `tex` is the native pointer C# gave.
                // Unity records the barrier into TRANSFER_DST and from now on tracks that layout.
                let ok = unsafe {
                    access(
                        tex as *mut std::ffi::c_void,
                        std::ptr::null(),
                        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                        vk::PipelineStageFlags::TRANSFER,
                        vk::AccessFlags::TRANSFER_WRITE,
                        ACCESS_PIPELINE_BARRIER,
                        &mut img,
                    )
                };
                if !ok || img.image == vk::Image::null() {
                    up.fail(GpuError::invalid(format!(
                        "Unity refused AccessTexture for array {a} (pass \
                         Texture2DArray.GetNativeTexturePtr() of a texture on this device)"
                    )));
                    return;
                }
                if let Err(e) = self.check_image(a as u32, &img) {
                    up.fail(e);
                    return;
                }
                images.push(img.image);
            }
            // AccessTexture "may record commands, so the current UnityVulkanRecordingState is
            // invalidated" (IUnityGraphicsVulkan.h): read the state again after the last access, as
            // Unity's own sample does (NativeRenderingPlugin, RenderAPI_Vulkan.cpp: AccessTexture,
            // then CommandRecordingState), and record into that command buffer.
            let fresh = t
                .command_recording_state
                .expect("checked at initialisation");
            // SAFETY: zeroed is a valid bit pattern for this plain C struct.
            let mut now: UnityVulkanRecordingState = unsafe { std::mem::zeroed() };
            // SAFETY: Unity's function on its render thread, inside our plugin event.
            if !unsafe { fresh(&mut now, QUEUE_ACCESS_DONT_CARE) }
                || now.render_pass != vk::RenderPass::null()
                || now.command_buffer == vk::CommandBuffer::null()
            {
                // Nothing recorded: the filled slots stay filled and the next event retries.
                return;
            }
            // SAFETY: Unity's command buffer (read after the last resource access) is recording
            // outside a render pass and will be submitted; it completes by the time the safe frame
            // number reaches the current one. The images were just checked and are in
            // TRANSFER_DST_OPTIMAL at this point of the command buffer.
            unsafe { up.record(now.command_buffer, &images, now.current_frame_number) };
        }

        fn check_image(&self, a: u32, img: &UnityVulkanImage) -> GpuResult<()> {
            let what = format!("array {a} (Unity's VkImage {:?})", img.image);
            if is_block_compressed(img.format) && !self.bc_allowed {
                return Err(GpuError::unsupported(format!(
                    "{what} is {:?}, block-compressed, and the device has no BC support",
                    img.format
                )));
            }
            // Blocks are copied into block images only, decoded texels into uncompressed ones
            // (`external_uploads_blocks` chose which when the job began).
            // (`accepts` without a block format only takes uncompressed images.)
            let fits = crate::vulkan::format::accepts(img.format, self.texel, self.blocks)
                && (self.blocks.is_none() || is_block_compressed(img.format));
            if !fits {
                return Err(GpuError::invalid(format!(
                    "{what} is {:?}; the upload copies {} (create the Texture2DArray as RGBA32 for \
                     RGBA8 files, RGBAHalf for RGBA16F, BC7 / BC6H for block files whose mip 0 is a \
                     multiple of 4 texels)",
                    img.format,
                    match self.blocks {
                        Some(b) => format!("{} blocks", b.name()),
                        None => format!("{:?} texels", self.texel),
                    }
                )));
            }
            if (img.extent.width, img.extent.height, img.extent.depth)
                != (self.width, self.height, 1)
            {
                return Err(GpuError::invalid(format!(
                    "{what} is {}×{}×{}; the file is {}×{}",
                    img.extent.width, img.extent.height, img.extent.depth, self.width, self.height
                )));
            }
            let need = self.split.layers_in(a);
            if (img.layers as i64) < need as i64 || img.mip_count as i64 != self.mips as i64 {
                return Err(GpuError::invalid(format!(
                    "{what} has {} layers and {} mips; it needs {need} layers and {} mips",
                    img.layers, img.mip_count, self.mips
                )));
            }
            if !img.usage.contains(vk::ImageUsageFlags::TRANSFER_DST) {
                return Err(GpuError::unsupported(format!(
                    "{what} cannot be copied into (no TRANSFER_DST usage)"
                )));
            }
            Ok(())
        }
    }

    #[derive(Default)]
    struct Jobs {
        /// (AbtfUpload address, job).
        live: Vec<(usize, Arc<UnityJob>)>,
        /// Freed by C# while copies were in flight: kept until Unity's safe frame passes them.
        graveyard: Vec<Arc<UnityJob>>,
    }

    static JOBS: Mutex<Option<Jobs>> = Mutex::new(None);

    fn jobs() -> MutexGuard<'static, Option<Jobs>> {
        JOBS.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The capabilities of Unity's Vulkan device, once initialised.
    pub(crate) fn caps() -> Option<crate::vulkan::DeviceCaps> {
        super::host()
            .as_ref()
            .and_then(|h| h.vulkan.as_ref().map(|v| v.gpu.caps().clone()))
    }

    /// What C# asks for in `abtf_upload_begin`.
    pub(crate) struct UnityUploadDesc {
        pub textures: Vec<usize>,
        pub layers_per_array: u32,
        pub options: UploadOptions,
        /// A scene's subset (`abtf_upload_begin_subset`): these layers, compacted; `None`: all.
        pub layers: Option<Vec<u32>>,
    }

    /// Starts an upload into Unity's arrays (decoding starts now; copies go in with render events).
    pub(crate) fn begin(
        material: Arc<Material>,
        desc: UnityUploadDesc,
    ) -> GpuResult<Arc<UnityJob>> {
        let gpu = super::host()
            .as_ref()
            .and_then(|h| h.vulkan.as_ref().map(|v| v.gpu.clone()));
        // (The host lock is released here: the reason below takes it again.)
        let gpu = gpu.ok_or_else(|| GpuError::unsupported(super::gpu_path_off_reason()))?;
        let caps = gpu.caps();
        if desc.layers_per_array > caps.max_array_layers {
            return Err(GpuError::invalid(format!(
                "layers_per_array {} exceeds the device's maxImageArrayLayers {}",
                desc.layers_per_array, caps.max_array_layers
            )));
        }
        let per = if desc.layers_per_array == 0 {
            caps.max_array_layers
        } else {
            desc.layers_per_array
        };
        let layers: Vec<u32> = desc
            .layers
            .clone()
            .unwrap_or_else(|| (0..material.slice_count()).collect());
        let split = ArraySplit::new(layers.len() as u32, per)?;
        if desc.textures.len() != split.array_count as usize {
            return Err(GpuError::invalid(format!(
                "{} textures for {} layers at {} per array; the split needs {} arrays",
                desc.textures.len(),
                split.layer_count,
                split.layers_per_array,
                split.array_count
            )));
        }
        if let Some(i) = desc.textures.iter().position(|&t| t == 0) {
            return Err(GpuError::invalid(format!("texture {i} is NULL")));
        }
        let (width, height, mips, texel) = (
            material.width(),
            material.height(),
            material.mip_count(),
            material.texel_format(),
        );
        let bc_allowed = caps.texture_compression_bc;
        let blocks = if crate::vulkan::external_uploads_blocks(&material, caps) {
            material.block_format()
        } else {
            None
        };
        let upload = Upload::external_layers(&gpu, material, &layers, split, &desc.options)?;
        Ok(Arc::new(UnityJob {
            upload: Mutex::new(Some(upload)),
            ended: Mutex::new(None),
            textures: desc.textures,
            split,
            width,
            height,
            mips,
            texel,
            blocks,
            bc_allowed,
        }))
    }

    /// Makes `job` reachable from render events whose data is `key` (the AbtfUpload address).
    pub(crate) fn register(key: usize, job: Arc<UnityJob>) {
        jobs()
            .get_or_insert_with(Jobs::default)
            .live
            .push((key, job));
    }

    /// C# freed the job: cancel it; drop it now, or once Unity has finished its copies in flight.
    pub(crate) fn unregister(key: usize) {
        let mut g = jobs();
        let Some(j) = g.as_mut() else { return };
        let Some(i) = j.live.iter().position(|(k, _)| *k == key) else {
            return;
        };
        let (_, job) = j.live.swap_remove(i);
        job.cancel();
        if job.in_flight() {
            j.graveyard.push(job);
        } else {
            job.end(Some("the upload was freed"));
        }
    }

    pub(crate) fn render_event(key: usize) {
        let (iface, _gpu) = match super::host().as_ref().and_then(|h| h.vulkan.as_ref()) {
            Some(v) => (v.iface, v.gpu.clone()),
            None => return,
        };
        // The registry stays locked for the whole step, so C# cannot free a job mid-record.
        let mut g = jobs();
        let Some(j) = g.as_mut() else { return };
        // SAFETY: Unity's table, valid while the Vulkan host exists (until the Shutdown event).
        let t = unsafe { &*iface };
        // SAFETY: Unity's functions on its render thread (we are inside a plugin event).
        let state = unsafe {
            (t.ensure_outside_render_pass
                .expect("checked at initialisation"))();
            let mut state: UnityVulkanRecordingState = std::mem::zeroed();
            if !(t
                .command_recording_state
                .expect("checked at initialisation"))(
                &mut state, QUEUE_ACCESS_DONT_CARE
            ) {
                return;
            }
            state
        };
        j.graveyard.retain(|job| {
            if let Some(up) = job.lock().as_ref() {
                up.retire(state.safe_frame_number);
            }
            if job.in_flight() {
                true
            } else {
                job.end(Some("the upload was freed"));
                false
            }
        });
        if let Some((_, job)) = j.live.iter().find(|(k, _)| *k == key) {
            // SAFETY: on the render thread inside our event, with Unity's table and fresh state.
            unsafe { job.pump(t, &state) };
        }
    }

    /// The Shutdown device event: end every job while Unity's device still exists.
    pub(crate) fn shutdown(v: VulkanHost) {
        let mut g = jobs();
        if let Some(j) = g.as_mut() {
            for job in j.live.iter().map(|(_, j)| j).chain(j.graveyard.iter()) {
                job.cancel();
            }
            // Unity is tearing the device down on this (the render) thread: no other use of its
            // queue is running, and our staging buffers must go before the device does.
            // SAFETY: Unity's live device.
            let _ = unsafe { v.gpu.device().device_wait_idle() };
            for job in j.live.iter().map(|(_, j)| j).chain(j.graveyard.iter()) {
                if let Some(up) = job.lock().as_ref() {
                    up.retire(u64::MAX);
                }
                job.end(Some(
                    "the graphics device shut down before the upload finished",
                ));
            }
            j.graveyard.clear();
        }
        drop(g);
        drop(v);
    }
}
