//! The GPU path: Unity's render thread uploads a material into its texture arrays through Vulkan. These
//! functions exist in every build; without the `vulkan` feature, or on any renderer but Vulkan, they
//! answer ABTF_STATUS_UNSUPPORTED and C# takes the CPU path (abtf_read_layer).

use super::boundary::{boundary, non_null, status_boundary, AbtfStatus, Failure, FfiResult};
use super::material::{material_ref, AbtfMaterial};
use std::ffi::c_void;

/// Which upload path the renderer Unity reported supports.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfRenderPath {
    /// Decode with `abtf_read_layer` into `Texture2DArray.GetPixelData`, then `Apply` (every graphics
    /// API; the only path outside Unity, on Direct3D 11/12, Metal, OpenGL, and in builds without the
    /// `vulkan` feature).
    Cpu = 0,
    /// Unity runs on Vulkan and the plugin holds its device: `abtf_upload_begin` works.
    Vulkan = 1,
}

/// Where an upload job stands (`abtf_upload_progress`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfUploadState {
    /// Decoding and copying; keep issuing the render event every frame.
    Running = 0,
    /// Every layer and mip is in the arrays; stop issuing the event and free the job.
    Done = 1,
    /// Cancelled, and nothing of the job is in flight any more; free it.
    Cancelled = 2,
    /// Failed; the status of `abtf_upload_progress` and the last-error message say why. Free it.
    Failed = 3,
}

/// What Vulkan offers the GPU path (`abtf_gpu_caps`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AbtfGpuCaps {
    /// maxImageArrayLayers: the most layers one Texture2DArray may have on this device. A material with
    /// more layers is split over several arrays (`abtf_array_split`).
    pub max_array_layers: u32,
    /// maxImageDimension2D, texels.
    pub max_image_dimension_2d: u32,
    /// 1 when BC (DXT/BCn) formats may be used on the device, else 0. The uploader never hands BC data
    /// to a device without it.
    pub texture_compression_bc: u32,
}

/// How a material's layers are spread over texture arrays (`abtf_array_split`): layer `l` is in array
/// `l / layers_per_array` at slice `l % layers_per_array`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AbtfArraySplit {
    /// Layers in every array but the last.
    pub layers_per_array: u32,
    /// Number of arrays to create.
    pub array_count: u32,
    /// Layers in the last array (1..=layers_per_array).
    pub last_array_layers: u32,
}

/// What to upload into (`abtf_upload_begin`). Zero a field to get its default.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AbtfUploadDesc {
    /// `texture_count` native texture pointers (`Texture2DArray.GetNativeTexturePtr()`), one per array
    /// of the split, in array order. Each array has the file's width, height, mip count (all of the
    /// file's mips) and format (RGBA32 sRGB or linear for RGBA8 files, RGBAHalf for RGBA16F; for a
    /// BC7 / BC6H file BC7 / BC6H when `AbtfGpuCaps::texture_compression_bc` is 1 and width and height
    /// are multiples of 4 — the blocks are copied as stored — otherwise its decoded format, RGBA32 for
    /// BC7, RGBAHalf for BC6H), and at least the split's layers. Unity owns them; the library never destroys them. The pointer array
    /// is copied.
    pub textures: *const *mut c_void,
    /// Number of entries in `textures` (= `AbtfArraySplit::array_count`).
    pub texture_count: u32,
    /// Layers per array, as passed to `abtf_array_split`; 0 = `AbtfGpuCaps::max_array_layers`.
    pub layers_per_array: u32,
    /// Most bytes of host-visible staging memory the job may use; 0 = 256 MiB. One row of mip 0 must
    /// fit one slot (staging_bytes / staging_slots).
    pub staging_bytes: u64,
    /// Staging slots (≥ 2 overlaps decoding with copying); 0 = 4.
    pub staging_slots: u32,
    /// Decode threads; 0 = one per core (at most one per slot).
    pub worker_threads: u32,
}

/// An upload job (`abtf_upload_begin`), owned by the caller and freed with `abtf_upload_free`. It keeps
/// its material alive, so the material may be closed while the job runs.
pub struct AbtfUpload {
    #[cfg(feature = "vulkan")]
    job: std::sync::Arc<crate::unity::plugin::vulkan::UnityJob>,
}

/// The render-thread callback type of `CommandBuffer.IssuePluginEventAndData`.
pub type AbtfRenderEventFunc =
    Option<unsafe extern "system" fn(event_id: std::ffi::c_int, data: *mut c_void)>;

/// The status of a GPU-path error.
#[cfg(feature = "vulkan")]
fn gpu_status(kind: crate::vulkan::GpuErrorKind) -> AbtfStatus {
    use crate::vulkan::GpuErrorKind as K;
    match kind {
        K::Gpu => AbtfStatus::Gpu,
        K::InvalidArgument => AbtfStatus::InvalidArgument,
        K::Unsupported => AbtfStatus::Unsupported,
        K::Io => AbtfStatus::Io,
        K::Format => AbtfStatus::Format,
        K::Checksum => AbtfStatus::Checksum,
        K::Limit => AbtfStatus::Limit,
        K::OutOfMemory => AbtfStatus::OutOfMemory,
    }
}

#[cfg(feature = "vulkan")]
impl From<crate::vulkan::GpuError> for Failure {
    fn from(e: crate::vulkan::GpuError) -> Self {
        Failure::new(gpu_status(e.kind), e.message)
    }
}

fn cpu_path_only() -> Failure {
    Failure::new(
        AbtfStatus::Unsupported,
        crate::unity::plugin::gpu_path_off_reason(),
    )
}

/// The upload path for the renderer Unity reported: ABTF_RENDER_PATH_VULKAN once `UnityPluginLoad`
/// has seen a Vulkan device (and the library was built with the `vulkan` feature), else
/// ABTF_RENDER_PATH_CPU.
#[no_mangle]
pub extern "C" fn abtf_render_path() -> AbtfRenderPath {
    boundary("abtf_render_path", AbtfRenderPath::Cpu, || {
        if crate::unity::plugin::gpu_path_available() {
            AbtfRenderPath::Vulkan
        } else {
            AbtfRenderPath::Cpu
        }
    })
}

/// Writes the Vulkan device's capabilities to `*out_caps` (zeroed on failure). On the CPU path this is
/// ABTF_STATUS_UNSUPPORTED with a message saying why (renderer, build).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `out_caps` is NULL or points at a writable `AbtfGpuCaps`.
#[no_mangle]
pub unsafe extern "C" fn abtf_gpu_caps(out_caps: *mut AbtfGpuCaps) -> AbtfStatus {
    status_boundary("abtf_gpu_caps", || {
        let out = non_null(out_caps, "out_caps")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfGpuCaps::default()) };
        #[cfg(feature = "vulkan")]
        {
            let caps = crate::unity::plugin::vulkan::caps().ok_or_else(cpu_path_only)?;
            // SAFETY: as above.
            unsafe {
                out.write(AbtfGpuCaps {
                    max_array_layers: caps.max_array_layers,
                    max_image_dimension_2d: caps.max_image_dimension_2d,
                    texture_compression_bc: caps.texture_compression_bc as u32,
                })
            };
            Ok(())
        }
        #[cfg(not(feature = "vulkan"))]
        Err(cpu_path_only())
    })
}

/// How the material's layers split over arrays of at most `max_layers_per_array` layers (0 = all in
/// one array). Works on every path: the CPU path splits the same way when a material has more layers
/// than `SystemInfo.maxTextureArraySlices`. `*out_split` is zeroed on failure.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_split` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_array_split(
    material: *const AbtfMaterial,
    max_layers_per_array: u32,
    out_split: *mut AbtfArraySplit,
) -> AbtfStatus {
    status_boundary("abtf_array_split", || {
        let out = non_null(out_split, "out_split")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfArraySplit::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let s = abtf_core::array_split::ArraySplit::new(m.slice_count(), max_layers_per_array)?;
        // SAFETY: as above.
        unsafe {
            out.write(AbtfArraySplit {
                layers_per_array: s.layers_per_array,
                array_count: s.array_count,
                last_array_layers: s.layers_in(s.array_count - 1),
            })
        };
        Ok(())
    })
}

/// Where stored slice `layer` lives when the material is split at `max_layers_per_array` (as given to
/// `abtf_array_split`): `*out_array` is the array, `*out_slice` the slice inside it. For a raw file a
/// slice is a node (an index from `abtf_lookup`); a PCA file's slices are its coefficient slices. A layer out of range is ABTF_STATUS_INVALID_ARGUMENT; both outputs are 0 on failure.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_array` and `out_slice` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_layer_location(
    material: *const AbtfMaterial,
    layer: u32,
    max_layers_per_array: u32,
    out_array: *mut u32,
    out_slice: *mut u32,
) -> AbtfStatus {
    status_boundary("abtf_layer_location", || {
        let out_a = non_null(out_array, "out_array")?;
        let out_s = non_null(out_slice, "out_slice")?;
        // SAFETY: writable by contract.
        unsafe {
            out_a.write(0);
            out_s.write(0);
        }
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let s = abtf_core::array_split::ArraySplit::new(m.slice_count(), max_layers_per_array)?;
        let (a, sl) = s.locate(layer)?;
        // SAFETY: as above.
        unsafe {
            out_a.write(a);
            out_s.write(sl);
        }
        Ok(())
    })
}

/// Starts uploading every layer and mip of `material` into Unity's texture arrays `desc->textures`
/// (Vulkan only). Decoding starts at once on worker threads into a bounded staging ring; the copies
/// are recorded on Unity's render thread each time the render event runs: issue
/// `CommandBuffer.IssuePluginEventAndData(abtf_get_render_event_func(), abtf_render_event_id(), job)`
/// every frame until `abtf_upload_progress` reports a state other than RUNNING.
///
/// On success `*out_job` is a new job the caller owns and frees with `abtf_upload_free`; on failure it
/// is NULL. On the CPU path this is ABTF_STATUS_UNSUPPORTED; a desc that does not fit the material
/// or device is ABTF_STATUS_INVALID_ARGUMENT; no room for the staging ring is ABTF_STATUS_GPU.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `desc` is NULL or readable, its `textures` NULL or `texture_count`
/// readable pointers that stay valid textures until the job ends; `out_job` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_upload_begin(
    material: *const AbtfMaterial,
    desc: *const AbtfUploadDesc,
    out_job: *mut *mut AbtfUpload,
) -> AbtfStatus {
    status_boundary("abtf_upload_begin", || {
        // SAFETY: forwarded contract.
        unsafe { upload_begin(material, desc, None, out_job) }
    })
}

/// `abtf_upload_begin` for a scene's subset (`abtf_plan`): only `layers[0..layer_count]` (strictly
/// increasing, each < layer_count of the file; the plan's list) are decoded and copied, layer
/// `layers[i]` into position i of the arrays (array i / layers_per_array, slice i % layers_per_array).
/// The arrays are sized for `layer_count` layers (split as `abtf_array_split` would split that many);
/// the shader reads them through the plan's remap table (`ABTF_LAYER_REMAP`). An empty, unsorted,
/// repeated or out-of-range list is ABTF_STATUS_INVALID_ARGUMENT. The list is copied.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// As `abtf_upload_begin`; `layers` is NULL or points at `layer_count` readable values.
#[no_mangle]
pub unsafe extern "C" fn abtf_upload_begin_subset(
    material: *const AbtfMaterial,
    desc: *const AbtfUploadDesc,
    layers: *const u32,
    layer_count: u32,
    out_job: *mut *mut AbtfUpload,
) -> AbtfStatus {
    status_boundary("abtf_upload_begin_subset", || {
        if !out_job.is_null() {
            // SAFETY: writable by contract.
            unsafe { out_job.write(std::ptr::null_mut()) };
        }
        let l = non_null(layers, "layers")?;
        if layer_count == 0 {
            return Err(Failure::invalid(
                "layer_count is 0: upload at least one layer",
            ));
        }
        // SAFETY: layer_count readable values by contract.
        let list = unsafe { std::slice::from_raw_parts(l, layer_count as usize) }.to_vec();
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        if let Some(i) = (0..list.len())
            .find(|&i| list[i] >= m.slice_count() || (i > 0 && list[i] <= list[i - 1]))
        {
            return Err(Failure::invalid(format!(
                "layers[{i}] = {}: the list must be strictly increasing layers below {}",
                list[i],
                m.slice_count()
            )));
        }
        // SAFETY: forwarded contract.
        unsafe { upload_begin(material, desc, Some(list), out_job) }
    })
}

/// The body of `abtf_upload_begin` / `abtf_upload_begin_subset`.
///
/// # Safety
/// As `abtf_upload_begin`.
unsafe fn upload_begin(
    material: *const AbtfMaterial,
    desc: *const AbtfUploadDesc,
    layers: Option<Vec<u32>>,
    out_job: *mut *mut AbtfUpload,
) -> FfiResult {
    {
        let out = non_null(out_job, "out_job")?;
        // SAFETY: writable by contract.
        unsafe { out.write(std::ptr::null_mut()) };
        let d = non_null(desc, "desc")?;
        // SAFETY: live or NULL by contract.
        let _ = unsafe { material_ref(material)? };
        // SAFETY: readable by contract.
        let d = unsafe { d.read_unaligned() };
        let textures: Vec<usize> = if d.texture_count == 0 {
            Vec::new()
        } else {
            let t = non_null(d.textures, "desc->textures")?;
            // SAFETY: texture_count readable pointers by contract.
            unsafe { std::slice::from_raw_parts(t, d.texture_count as usize) }
                .iter()
                .map(|&p| p as usize)
                .collect()
        };
        #[cfg(feature = "vulkan")]
        {
            use crate::unity::plugin::vulkan as uv;
            // SAFETY: non-NULL (checked above) and live by contract.
            let material = unsafe { (*material).inner.clone() };
            let job = uv::begin(
                material,
                uv::UnityUploadDesc {
                    textures,
                    layers_per_array: d.layers_per_array,
                    options: crate::vulkan::UploadOptions {
                        staging_bytes: d.staging_bytes,
                        slots: d.staging_slots,
                        workers: d.worker_threads,
                    },
                    layers,
                },
            )?;
            let boxed = Box::into_raw(Box::new(AbtfUpload { job: job.clone() }));
            uv::register(boxed as usize, job);
            // SAFETY: as above.
            unsafe { out.write(boxed) };
            Ok(())
        }
        #[cfg(not(feature = "vulkan"))]
        {
            let _ = (textures, layers);
            Err(cpu_path_only())
        }
    }
}

/// Writes the job's progress: `*out_fraction` = bytes whose copies completed / all bytes, in [0, 1];
/// `*out_state` its state. Returns ABTF_STATUS_OK while the job is fine (RUNNING, DONE, CANCELLED);
/// for a FAILED job it returns the failure's status (ABTF_STATUS_GPU, _CHECKSUM, ...) and sets the
/// last-error message, with the outputs still written.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `job` is NULL or a live job; `out_fraction` and `out_state` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_upload_progress(
    job: *const AbtfUpload,
    out_fraction: *mut f32,
    out_state: *mut AbtfUploadState,
) -> AbtfStatus {
    status_boundary("abtf_upload_progress", || {
        let f = non_null(out_fraction, "out_fraction")?;
        let s = non_null(out_state, "out_state")?;
        // SAFETY: writable by contract.
        unsafe {
            f.write(0.0);
            s.write(AbtfUploadState::Failed);
        }
        let job = non_null(job, "job")?;
        #[cfg(feature = "vulkan")]
        {
            use crate::vulkan::UploadPhase;
            // SAFETY: live by contract.
            let p = unsafe { &(*job).job }.progress();
            let state = match p.phase {
                UploadPhase::Running => AbtfUploadState::Running,
                UploadPhase::Done => AbtfUploadState::Done,
                UploadPhase::Cancelled => AbtfUploadState::Cancelled,
                UploadPhase::Failed => AbtfUploadState::Failed,
            };
            // SAFETY: as above.
            unsafe {
                f.write(p.fraction());
                s.write(state);
            }
            match p.error {
                Some(e) if state == AbtfUploadState::Failed => Err(e.into()),
                _ => Ok(()),
            }
        }
        #[cfg(not(feature = "vulkan"))]
        {
            let _ = job;
            Err(cpu_path_only())
        }
    })
}

/// Cancels the job: no new layers are decoded or copied; copies already recorded finish. The state
/// becomes CANCELLED once they have (keep issuing the render event until then, or just free the job:
/// a freed job's staging memory is released once Unity's frames have passed it).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `job` is NULL or a live job.
#[no_mangle]
pub unsafe extern "C" fn abtf_upload_cancel(job: *const AbtfUpload) -> AbtfStatus {
    status_boundary("abtf_upload_cancel", || {
        let job = non_null(job, "job")?;
        #[cfg(feature = "vulkan")]
        // SAFETY: live by contract.
        unsafe { &(*job).job }.cancel();
        #[cfg(not(feature = "vulkan"))]
        let _ = job;
        Ok(())
    })
}

/// Frees a job from `abtf_upload_begin` (cancelling it if it still runs). NULL is a no-op. Render
/// events that still name it afterwards do nothing. Staging memory still read by frames in flight is
/// released on a later render event, or at the latest when the graphics device shuts down.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `job` is NULL or a live job, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn abtf_upload_free(job: *mut AbtfUpload) {
    boundary("abtf_upload_free", (), || {
        if job.is_null() {
            return;
        }
        #[cfg(feature = "vulkan")]
        crate::unity::plugin::vulkan::unregister(job as usize);
        // SAFETY: a live Box from abtf_upload_begin by contract, freed exactly once.
        drop(unsafe { Box::from_raw(job) });
    })
}

/// The function C# passes to `CommandBuffer.IssuePluginEventAndData` (with `abtf_render_event_id()`
/// and the `AbtfUpload*` as data). Unity calls it on the render thread. Never NULL; it does nothing on
/// the CPU path or for a freed job.
#[no_mangle]
pub extern "C" fn abtf_get_render_event_func() -> AbtfRenderEventFunc {
    boundary("abtf_get_render_event_func", None, || {
        Some(super::unity::on_render_event as _)
    })
}

/// The event id to pass with the render-event function: the id Unity reserved for this plugin in
/// `UnityPluginLoad` (0 before it was loaded).
#[no_mangle]
pub extern "C" fn abtf_render_event_id() -> i32 {
    boundary("abtf_render_event_id", 0, crate::unity::plugin::event_id)
}
