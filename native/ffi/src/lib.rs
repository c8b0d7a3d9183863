//! libabtf: the C ABI over the ABTF core (`abtf-core`), the library Unity loads.
//!
//! Three parts, each over the safe core and none of them holding format logic of its own:
//! [`ffi`] (the C functions, types and status codes of native/include/abtf.h, generated from it by
//! cbindgen; one file per concept), [`unity`] (Unity's native-plugin interface: load / unload, the
//! graphics-device and render-thread events) and, with the feature `vulkan`, `vulkan` (the GPU upload
//! path: a staging ring copying decoded slices into Unity's `VkImage` arrays).
#![warn(unsafe_op_in_unsafe_fn)]

pub mod ffi;
pub mod unity;
#[cfg(feature = "vulkan")]
pub mod vulkan;
