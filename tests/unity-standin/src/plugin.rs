//! The real plugin: `libabtf.so` loaded with libloading, as Unity loads a native plugin, and the
//! functions of its C ABI and plugin interface looked up by name.

use abtf::ffi::{
    AbtfArraySplit, AbtfGpuCaps, AbtfInfo, AbtfMaterial, AbtfRenderEventFunc, AbtfRenderPath,
    AbtfStatus, AbtfUpload, AbtfUploadDesc, AbtfUploadState,
};
use abtf::unity::interfaces::IUnityInterfaces;
use std::ffi::{c_char, c_void};

macro_rules! plugin_fns {
    ($($name:ident: $ty:ty;)*) => {
        /// The plugin's exported functions.
        #[allow(non_snake_case)]
        pub struct Plugin {
            _lib: libloading::Library,
            $(pub $name: $ty,)*
        }

        impl Plugin {
            /// Loads the library at `path` and looks up every function.
            #[allow(non_snake_case)]
            pub fn load(path: &std::path::Path) -> Plugin {
                // SAFETY: libabtf's initialisers are Rust statics with no load-time side effects.
                let lib = unsafe { libloading::Library::new(path) }
                    .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
                // SAFETY: each symbol has the type the header (and native/ffi/src/ffi/) gives it; the library
                // stays loaded as long as `Plugin` lives.
                unsafe {
                    $(let $name: $ty = *lib
                        .get::<$ty>(concat!(stringify!($name), "\0").as_bytes())
                        .unwrap_or_else(|e| panic!("{} is not exported: {e}", stringify!($name)));)*
                    Plugin { _lib: lib, $($name,)* }
                }
            }
        }
    };
}

plugin_fns! {
    UnityPluginLoad: unsafe extern "system" fn(*mut IUnityInterfaces);
    UnityPluginUnload: unsafe extern "system" fn();
    abtf_open: unsafe extern "C" fn(*const c_char, *mut *mut AbtfMaterial) -> AbtfStatus;
    abtf_close: unsafe extern "C" fn(*mut AbtfMaterial);
    abtf_get_info: unsafe extern "C" fn(*const AbtfMaterial, *mut AbtfInfo) -> AbtfStatus;
    abtf_read_layer: unsafe extern "C" fn(*const AbtfMaterial, u32, u32, *mut c_void, usize) -> AbtfStatus;
    abtf_last_error_message: unsafe extern "C" fn(*mut c_char, usize) -> usize;
    abtf_render_path: unsafe extern "C" fn() -> AbtfRenderPath;
    abtf_gpu_caps: unsafe extern "C" fn(*mut AbtfGpuCaps) -> AbtfStatus;
    abtf_array_split: unsafe extern "C" fn(*const AbtfMaterial, u32, *mut AbtfArraySplit) -> AbtfStatus;
    abtf_layer_location: unsafe extern "C" fn(*const AbtfMaterial, u32, u32, *mut u32, *mut u32) -> AbtfStatus;
    abtf_upload_begin: unsafe extern "C" fn(*const AbtfMaterial, *const AbtfUploadDesc, *mut *mut AbtfUpload) -> AbtfStatus;
    abtf_upload_begin_subset: unsafe extern "C" fn(*const AbtfMaterial, *const AbtfUploadDesc, *const u32, u32, *mut *mut AbtfUpload) -> AbtfStatus;
    abtf_upload_progress: unsafe extern "C" fn(*const AbtfUpload, *mut f32, *mut AbtfUploadState) -> AbtfStatus;
    abtf_upload_cancel: unsafe extern "C" fn(*const AbtfUpload) -> AbtfStatus;
    abtf_upload_free: unsafe extern "C" fn(*mut AbtfUpload);
    abtf_get_render_event_func: unsafe extern "C" fn() -> AbtfRenderEventFunc;
    abtf_render_event_id: unsafe extern "C" fn() -> i32;
}

impl Plugin {
    /// This thread's last error message from the plugin.
    pub fn last_error(&self) -> String {
        let mut buf = vec![0 as c_char; 1024];
        // SAFETY: a writable buffer of that length.
        unsafe { (self.abtf_last_error_message)(buf.as_mut_ptr(), buf.len()) };
        crate::from_c(&buf)
    }

    /// (fraction, state, status) of a job.
    ///
    /// # Safety
    /// `job` is NULL or a live job of this plugin.
    pub unsafe fn progress(&self, job: *const AbtfUpload) -> (f32, AbtfUploadState, AbtfStatus) {
        let (mut f, mut s) = (0.0, AbtfUploadState::Failed);
        // SAFETY: a live job by contract; writable outputs.
        let st = unsafe { (self.abtf_upload_progress)(job, &mut f, &mut s) };
        (f, s, st)
    }
}
