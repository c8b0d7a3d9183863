//! Unity's native-plugin interface: our own `#[repr(C)]` mirrors of the interfaces Unity hands a plugin
//! (written from Unity's documentation and the public layout of its plugin API), the plugin entry
//! points `UnityPluginLoad` / `UnityPluginUnload`, the graphics-device events and the render-thread
//! event that drives a GPU upload. docs/gpu.md describes the thread and frame model.
//!
//! On any renderer but Vulkan (and in a build without the `vulkan` feature) the plugin only records
//! the renderer: `abtf_render_path` answers CPU and C# decodes with `abtf_read_layer`.

pub mod interfaces;
pub mod plugin;
#[cfg(feature = "vulkan")]
pub mod vulkan_interface;
