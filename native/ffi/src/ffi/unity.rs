//! The entry points Unity itself calls: `UnityPluginLoad` / `UnityPluginUnload` (found by name when
//! Unity loads a native plugin), the graphics-device callback we register, and the render-thread
//! function C# hands to `CommandBuffer.IssuePluginEventAndData`. Each is a panic boundary over
//! [`crate::unity::plugin`]; none is in abtf.h (Unity declares them in IUnityInterface.h, and the
//! render-event function reaches C# through `abtf_render_event_func`).

use super::boundary::boundary;
use crate::unity::interfaces::{IUnityInterfaces, UnityGfxDeviceEventType};
use crate::unity::plugin;
use std::ffi::{c_int, c_void};

/// Unity's `UnityPluginLoad`: called once when the plugin is loaded.
///
/// # Safety
/// `interfaces` is NULL or Unity's registry, valid until `UnityPluginUnload`.
#[no_mangle]
pub unsafe extern "system" fn UnityPluginLoad(interfaces: *mut IUnityInterfaces) {
    boundary("UnityPluginLoad", (), || {
        // SAFETY: forwarded contract.
        unsafe { plugin::load(interfaces, Some(on_device_event)) }
    })
}

/// Unity's `UnityPluginUnload` (the Editor never calls it; a player does at exit).
#[no_mangle]
pub extern "system" fn UnityPluginUnload() {
    boundary("UnityPluginUnload", (), || {
        plugin::unload(Some(on_device_event))
    })
}

/// The `IUnityGraphicsDeviceEventCallback` registered by `UnityPluginLoad`.
unsafe extern "system" fn on_device_event(event: UnityGfxDeviceEventType) {
    boundary("abtf device event", (), || plugin::device_event(event))
}

/// The render-thread callback C# passes to `CommandBuffer.IssuePluginEventAndData` with
/// `abtf_render_event_id()` and an `AbtfUpload*` as data. Events for a freed job, or on a renderer
/// without the GPU path, do nothing.
///
/// # Safety
/// Called by Unity on its render thread, inside a plugin event, with `data` an `AbtfUpload*` (or
/// anything: unknown values are ignored, the pointer is never dereferenced before it is found in
/// the job registry).
pub unsafe extern "system" fn on_render_event(event_id: c_int, data: *mut c_void) {
    boundary("abtf render event", (), || {
        let _ = event_id;
        plugin::render_event(data as usize)
    })
}
