//! The C ABI: the functions, types and status codes of native/include/abtf.h (generated from this
//! folder by cbindgen; the doc comments here become the header's comments). One file per concept:
//! [`boundary`] (status codes, the panic boundary, the last error, NULL checks), [`material`] (open,
//! info, read), [`lookup`], [`evaluate`] (the CPU reference), [`pca`], [`plan`] (scene-driven loading), [`fit`] (the analytic fallback material), [`tiling`]
//! [`gpu`] (the Vulkan upload path) and [`unity`] (the entry points Unity calls: plugin load/unload,
//! device and render events, over the safe core in `crate::unity`).
//!
//! Every exported function runs its body inside [`boundary::boundary`]: a panic becomes
//! [`AbtfStatus::Panic`] and never unwinds into C. Every pointer is checked for NULL first
//! ([`AbtfStatus::NullArgument`], naming the argument). Every failure stores a message in a
//! thread-local slot that `abtf_last_error_message` copies out. Buffers belong to the caller and come
//! with explicit lengths.
//!
//! Alignment: every non-NULL pointer a caller passes must be aligned for its C type (what `&x`,
//! `malloc` and arrays of that type give); byte buffers (`void *`, `char *`) need no alignment. Every
//! `# Safety` section below assumes this rule.
//!
//! Enums that C passes *in* are taken as `u32` ([`AbtfInterpolationCode`], [`AbtfStatusCode`]): an
//! out-of-range value in a Rust enum would be undefined behaviour, a `u32` is just checked. cbindgen
//! renames those aliases to the enum's C name, so the header still reads `AbtfInterpolation mode`.

pub mod boundary;
pub mod evaluate;
pub mod fit;
pub mod gpu;
pub mod lookup;
pub mod material;
pub mod pca;
pub mod plan;
pub mod sh;
#[cfg(test)]
mod tests;
pub mod tiling;
pub mod unity;

pub use boundary::*;
pub use evaluate::*;
pub use fit::*;
pub use gpu::*;
pub use lookup::*;
pub use material::*;
pub use pca::*;
pub use plan::*;
pub use sh::*;
pub use tiling::*;

/// The version of this C ABI. It changes only when an existing function, type or status changes
/// meaning; additions (new functions, new status codes at the end) keep it.
///
/// Version 2 (from 1) separates the grid's *nodes* (θ × φ plus the pole node: what a lookup returns)
/// from the file's stored *slices* (raw layers, or PCA coefficient slices: what `abtf_read_layer`
/// reads). `AbtfLookup::nodes` / `AbtfLookupWide::nodes` (were `layers`) are node indices, not slice
/// indices; `AbtfInfo::pole_node` (was `pole_layer`) is a node; `AbtfInfo` gained `node_count` (and
/// grew from 80 to 88 bytes); `abtf_lookup_split` refuses a PCA file (its nodes are not slices);
/// `abtf_plan` on a PCA file lists every coefficient slice; `AbtfLimits` gained `max_grid_nodes` (in
/// what was tail padding: still 40 bytes, but a caller built against version 1 leaves it unset).
pub const ABTF_ABI_VERSION: u32 = 2;

/// The version of this C ABI (2). Compare it with the version the caller was built against.
#[no_mangle]
pub extern "C" fn abtf_abi_version() -> u32 {
    boundary("abtf_abi_version", 0, || ABTF_ABI_VERSION)
}
