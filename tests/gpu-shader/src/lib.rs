//! Compute harness for `shaders/abtf.hlsl`: compiles a compute entry that includes the very file Unity
//! includes, runs it on lavapipe (a real Vulkan driver on the CPU) under the Khronos validation layer,
//! and hands back per-item taps and evaluated RGB so tests can hold them to the CPU reference
//! (`abtf_ffi::ffi::abtf_lookup` / `abtf_evaluate_with_falloff`).
//!
//! Nothing here is the product uploader (that is `native`'s `vulkan` feature): buffers and images are
//! the simplest correct thing — host-visible buffers, one staging copy, explicit barriers.
#![warn(unsafe_op_in_unsafe_fn)]

pub mod cases;
pub mod compare;
pub mod compile;
pub mod compute;
pub mod context;
pub mod hdrp;
pub mod materials;
pub mod pca;
pub mod pipeline;
pub mod reference;
pub mod resources;
pub mod sh;

/// Errors of the harness: a message that says what failed and, for missing tools, what to install.
pub type Result<T> = std::result::Result<T, String>;

/// The repository root (two levels above this crate).
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the repository root exists")
}
