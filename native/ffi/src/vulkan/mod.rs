//! The Vulkan upload path (feature `vulkan`, ash): streams the layers and mips of an open material into
//! 2D array images through a bounded ring of staging buffers, decoding on worker threads while earlier
//! chunks upload. docs/gpu.md describes the architecture and the thread/frame model with Unity.
//!
//! - [`Gpu`]: the instance, device and queue — created by us ([`Gpu::standalone`]) or borrowed from
//!   Unity ([`Gpu::from_unity`]); borrowed handles are never destroyed.
//! - [`TargetArrays`]: array images we create and own (standalone); Unity's own images are reached
//!   through `AccessTexture` instead (native/ffi/src/unity/).
//! - [`Upload`]: one job — packing, staging ring, workers, completion tracking, progress, cancellation.
//! - [`readback`]: copies an image back to host memory (tests, benchmarks, the Unity stand-in).

mod device;
mod error;
pub(crate) mod format;
mod memory;
mod packing;
pub mod readback;
mod ring;
mod target;
mod upload;

pub use abtf_core::array_split::ArraySplit;
pub use device::{DeviceCaps, Gpu, StandaloneOptions, ValidationLog};
pub use error::{GpuError, GpuErrorKind, GpuResult};
pub use format::{block_vk_format, is_block_compressed, texel_vk_format, upload_format};
pub use target::{TargetArrays, TargetDesc};
pub use upload::{
    external_uploads_blocks, Upload, UploadOptions, UploadPhase, UploadProgress,
    DEFAULT_STAGING_BYTES,
};
