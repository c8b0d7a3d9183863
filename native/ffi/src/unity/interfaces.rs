//! Mirrors of `IUnityInterfaces` and `IUnityGraphics` (Unity's IUnityInterface.h / IUnityGraphics.h
//! define them; these are our own declarations of the same public layout). Every function pointer uses
//! Unity's `UNITY_INTERFACE_API` convention: `__stdcall` on 32-bit Windows, C elsewhere — `extern
//! "system"` in Rust.

use std::ffi::{c_int, c_void};

/// A 128-bit interface id, passed by value.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct UnityInterfaceGuid {
    pub high: u64,
    pub low: u64,
}

/// `IUnityGraphics`.
pub const IUNITY_GRAPHICS_GUID: UnityInterfaceGuid = UnityInterfaceGuid {
    high: 0x7CBA0A9CA4DDB544,
    low: 0x8C5AD4926EB17B11,
};
/// `IUnityGraphicsVulkan` (V1).
pub const IUNITY_GRAPHICS_VULKAN_GUID: UnityInterfaceGuid = UnityInterfaceGuid {
    high: 0x95355348d4ef4e11,
    low: 0x9789313dfcffcc87,
};
/// `IUnityGraphicsVulkanV2`.
pub const IUNITY_GRAPHICS_VULKAN_V2_GUID: UnityInterfaceGuid = UnityInterfaceGuid {
    high: 0x329334C09DCA4787,
    low: 0xB347DD92A0097FFC,
};
/// `IUnityGraphicsD3D11` (not used yet: D3D11 takes the CPU path).
pub const IUNITY_GRAPHICS_D3D11_GUID: UnityInterfaceGuid = UnityInterfaceGuid {
    high: 0xAAB37EF87A87D748,
    low: 0xBF76967F07EFB177,
};

/// Any Unity interface (an opaque table of function pointers).
pub type IUnityInterface = c_void;

/// `IUnityInterfaces`: the registry Unity passes to `UnityPluginLoad`.
#[repr(C)]
pub struct IUnityInterfaces {
    // The GUID by value, as Unity declares it: `IUnityInterface* (UNITY_INTERFACE_API * GetInterface)
    // (UnityInterfaceGUID guid)` (NativeRenderingPlugin PluginSource/source/Unity/IUnityInterface.h);
    // we call only the split form below, like the header's UNITY_GET_INTERFACE macro.
    pub get_interface:
        Option<unsafe extern "system" fn(UnityInterfaceGuid) -> *mut IUnityInterface>,
    pub register_interface:
        Option<unsafe extern "system" fn(UnityInterfaceGuid, *mut IUnityInterface)>,
    pub get_interface_split:
        Option<unsafe extern "system" fn(high: u64, low: u64) -> *mut IUnityInterface>,
    pub register_interface_split:
        Option<unsafe extern "system" fn(high: u64, low: u64, *mut IUnityInterface)>,
}

/// `UnityGfxRenderer` (a C enum: `int`). Only the values this plugin distinguishes are named.
pub type UnityGfxRenderer = c_int;
pub const RENDERER_D3D11: UnityGfxRenderer = 2;
pub const RENDERER_NULL: UnityGfxRenderer = 4;
pub const RENDERER_METAL: UnityGfxRenderer = 16;
pub const RENDERER_OPENGL_CORE: UnityGfxRenderer = 17;
pub const RENDERER_D3D12: UnityGfxRenderer = 18;
pub const RENDERER_VULKAN: UnityGfxRenderer = 21;

/// `UnityGfxDeviceEventType`.
pub type UnityGfxDeviceEventType = c_int;
pub const DEVICE_EVENT_INITIALIZE: UnityGfxDeviceEventType = 0;
pub const DEVICE_EVENT_SHUTDOWN: UnityGfxDeviceEventType = 1;
pub const DEVICE_EVENT_BEFORE_RESET: UnityGfxDeviceEventType = 2;
pub const DEVICE_EVENT_AFTER_RESET: UnityGfxDeviceEventType = 3;

/// `IUnityGraphicsDeviceEventCallback`.
pub type IUnityGraphicsDeviceEventCallback =
    Option<unsafe extern "system" fn(event: UnityGfxDeviceEventType)>;

/// `UnityRenderingEventAndData`: what `CommandBuffer.IssuePluginEventAndData` calls on the render
/// thread.
pub type UnityRenderingEventAndData =
    Option<unsafe extern "system" fn(event_id: c_int, data: *mut c_void)>;

/// `IUnityGraphics`.
#[repr(C)]
pub struct IUnityGraphics {
    pub get_renderer: Option<unsafe extern "system" fn() -> UnityGfxRenderer>,
    pub register_device_event_callback:
        Option<unsafe extern "system" fn(callback: IUnityGraphicsDeviceEventCallback)>,
    pub unregister_device_event_callback:
        Option<unsafe extern "system" fn(callback: IUnityGraphicsDeviceEventCallback)>,
    pub reserve_event_id_range: Option<unsafe extern "system" fn(count: c_int) -> c_int>,
}

/// A readable name for a renderer id.
pub fn renderer_name(r: UnityGfxRenderer) -> &'static str {
    match r {
        RENDERER_D3D11 => "Direct3D 11",
        RENDERER_NULL => "null",
        RENDERER_METAL => "Metal",
        RENDERER_OPENGL_CORE => "OpenGL core",
        RENDERER_D3D12 => "Direct3D 12",
        RENDERER_VULKAN => "Vulkan",
        _ => "another renderer",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn the_interface_tables_have_unitys_layout() {
        let p = size_of::<usize>();
        assert_eq!(size_of::<UnityInterfaceGuid>(), 16);
        assert_eq!(size_of::<IUnityInterfaces>(), 4 * p);
        assert_eq!(offset_of!(IUnityInterfaces, get_interface_split), 2 * p);
        assert_eq!(size_of::<IUnityGraphics>(), 4 * p);
        assert_eq!(offset_of!(IUnityGraphics, reserve_event_id_range), 3 * p);
    }
}
