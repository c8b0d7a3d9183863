//! Unity's native-plugin interface: our own `#[repr(C)]` mirrors of the interfaces Unity hands a plugin
//! (written from Unity's documentation and the public layout of its plugin API), and what the plugin
//! does on load / unload, on the graphics-device events and on the render-thread event that drives a
//! GPU upload. The exported entry points themselves are C ABI (`crate::ffi::unity`); this module does
//! not depend on `crate::ffi`. docs/gpu.md describes the thread and frame model.
//!
//! On any renderer but Vulkan (and in a build without the `vulkan` feature) the plugin only records
//! the renderer: `abtf_render_path` answers CPU and C# decodes with `abtf_read_layer`.

pub mod interfaces;
pub mod plugin;
#[cfg(feature = "vulkan")]
pub mod vulkan_interface;
