//! The C ABI: the functions, types and status codes of native/include/abtf.h (generated from this file
//! by cbindgen; the doc comments here become the header's comments).
//!
//! Every exported function runs its body inside [`boundary`]: a panic becomes [`AbtfStatus::Panic`]
//! and never unwinds into C. Every pointer is checked for NULL first ([`AbtfStatus::NullArgument`],
//! naming the argument). Every failure stores a message in a thread-local slot that
//! `abtf_last_error_message` copies out. Buffers belong to the caller and come with explicit lengths.
//!
//! Enums that C passes *in* are taken as `u32` ([`AbtfInterpolationCode`], [`AbtfStatusCode`]): an
//! out-of-range value in a Rust enum would be undefined behaviour, a `u32` is just checked. cbindgen
//! renames those aliases to the enum's C name, so the header still reads `AbtfInterpolation mode`.

use crate::error::Error;
use crate::limits::Limits;
use crate::lookup::{Interpolation, Taps};
use crate::material::Material;
use crate::metadata::ObserverFalloff;
use crate::reader::MaterialFile;
use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The version of this C ABI. It changes only when an existing function, type or status changes
/// meaning; additions (new functions, new status codes at the end) keep it.
pub const ABTF_ABI_VERSION: u32 = 1;

/// The result of every fallible function. 0 is success; on any other value a message describing the
/// failure can be read on the same thread with `abtf_last_error_message`.
///
/// Codes are never renumbered or reused; new codes may be added at the end, so treat an unknown code
/// as a failure.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was NULL (the message names it).
    NullArgument = 1,
    /// The caller passed something unusable: an out-of-range layer or mip, a short buffer, an unknown
    /// interpolation mode, a zero/NaN/infinite direction, a path that is not UTF-8, ...
    InvalidArgument = 2,
    /// Reading the file failed (missing file, permission, I/O error).
    Io = 3,
    /// The file breaks the ABTF format (bad signature, truncated, offsets out of range, ...).
    Format = 4,
    /// A stored checksum does not match; the message names the part (e.g. "layer 4 mip 0").
    Checksum = 5,
    /// The file uses a version, texel format, compression or required chunk this library does not know.
    Unsupported = 6,
    /// A size in the file exceeds a limit (see `AbtfLimits`).
    Limit = 7,
    /// An allocation failed.
    OutOfMemory = 8,
    /// A bug: the library panicked. The panic was caught; the message says where.
    Panic = 9,
    /// The GPU path failed: the driver ran out of device or host memory
    /// (VK_ERROR_OUT_OF_DEVICE_MEMORY / VK_ERROR_OUT_OF_HOST_MEMORY), lost the device, or refused a
    /// call; the message names the object and the Vulkan result. Nothing of the failed call is leaked.
    Gpu = 10,
}

/// Every status, in code order (private: cbindgen would export a public one as a macro).
const ALL_STATUSES: [AbtfStatus; 11] = [
    AbtfStatus::Ok,
    AbtfStatus::NullArgument,
    AbtfStatus::InvalidArgument,
    AbtfStatus::Io,
    AbtfStatus::Format,
    AbtfStatus::Checksum,
    AbtfStatus::Unsupported,
    AbtfStatus::Limit,
    AbtfStatus::OutOfMemory,
    AbtfStatus::Panic,
    AbtfStatus::Gpu,
];

impl AbtfStatus {
    /// The status for a code, or `None` for a code this library does not define.
    pub fn from_code(code: u32) -> Option<Self> {
        ALL_STATUSES.get(code as usize).copied()
    }

    /// The C name, e.g. "ABTF_STATUS_CHECKSUM".
    pub fn name(self) -> &'static CStr {
        match self {
            AbtfStatus::Ok => c"ABTF_STATUS_OK",
            AbtfStatus::NullArgument => c"ABTF_STATUS_NULL_ARGUMENT",
            AbtfStatus::InvalidArgument => c"ABTF_STATUS_INVALID_ARGUMENT",
            AbtfStatus::Io => c"ABTF_STATUS_IO",
            AbtfStatus::Format => c"ABTF_STATUS_FORMAT",
            AbtfStatus::Checksum => c"ABTF_STATUS_CHECKSUM",
            AbtfStatus::Unsupported => c"ABTF_STATUS_UNSUPPORTED",
            AbtfStatus::Limit => c"ABTF_STATUS_LIMIT",
            AbtfStatus::OutOfMemory => c"ABTF_STATUS_OUT_OF_MEMORY",
            AbtfStatus::Panic => c"ABTF_STATUS_PANIC",
            AbtfStatus::Gpu => c"ABTF_STATUS_GPU",
        }
    }
}

impl From<&Error> for AbtfStatus {
    fn from(e: &Error) -> Self {
        match e {
            Error::Io { .. } => AbtfStatus::Io,
            Error::Format(_) => AbtfStatus::Format,
            Error::Checksum(_) => AbtfStatus::Checksum,
            Error::Unsupported(_) => AbtfStatus::Unsupported,
            Error::Limit(_) => AbtfStatus::Limit,
            Error::InvalidArgument(_) => AbtfStatus::InvalidArgument,
            Error::OutOfMemory(_) => AbtfStatus::OutOfMemory,
        }
    }
}

/// An `AbtfStatus` value passed in from C (checked, never trusted to be in range).
pub type AbtfStatusCode = u32;

/// How to blend the measured images for a light direction (see native/src/lookup.rs for the rules).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfInterpolation {
    /// One image: the nearest node in (θ, φ).
    Nearest = 0,
    /// Up to four images: linear in θ between rings, linear in φ within each ring.
    Bilinear = 1,
    /// Up to sixteen images: Catmull-Rom in θ (4 nodes) and φ (4 azimuths), each stage clamped to its
    /// two bracketing values so the result never leaves the range of its samples. Its taps need
    /// `abtf_lookup_wide` (`abtf_lookup` refuses this mode); `abtf_evaluate` takes it.
    CatmullRom = 2,
}

/// An `AbtfInterpolation` value passed in from C (checked: an unknown value is
/// ABTF_STATUS_INVALID_ARGUMENT).
pub type AbtfInterpolationCode = u32;

/// An open material file.
///
/// Created by `abtf_open` / `abtf_open_with_limits`, owned by the caller, freed with `abtf_close`.
/// Every other function only reads it and may be called on the same material from several threads at
/// once; `abtf_close` must not race with any other call on that material.
pub struct AbtfMaterial {
    // Shared: an upload job keeps the material it decodes alive after `abtf_close`.
    inner: std::sync::Arc<Material>,
}

// The header promises that one material may be read from several threads at once: keep that true.
const _: fn() = || {
    fn shareable<T: Send + Sync>() {}
    shareable::<AbtfMaterial>();
};

/// What a file holds, as `abtf_get_info` reports it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfInfo {
    /// Width of mip 0, texels.
    pub width: u32,
    /// Height of mip 0, texels.
    pub height: u32,
    /// Number of measured light polar angles θ (rings).
    pub theta_count: u32,
    /// Number of measured light azimuths φ.
    pub phi_count: u32,
    /// All layers: theta_count × phi_count measured layers, then the pole layer.
    pub layer_count: u32,
    /// Mip levels per layer (1 = mip 0 only).
    pub mip_count: u32,
    /// On-disk texel format code: 1 = RGBA8 sRGB (RGB sRGB-encoded, A linear), 2 = RGBA8 linear,
    /// 3 = RGBA16F linear (little-endian IEEE 754 binary16); 16 / 17 = a PCA whose layers are
    /// coefficient slices stored as RGBA16F / RGBA8 (format 1.1; see `abtf_get_pca_info`).
    pub texel_format: u32,
    /// Bytes per texel (4 or 8).
    pub bytes_per_texel: u32,
    /// Index of the pole layer (the value at θ = 0; the mean of ring 0's images) = layer_count − 1;
    /// for a PCA, theta_count × phi_count (the lookup's node numbering, not a layer of the file).
    pub pole_layer: u32,
    /// 1 when stored values include the cosine of the light's θ (captured data), else 0.
    pub cosine_included: u32,
    /// Decoded bytes of one layer at mip 0.
    pub layer_bytes: u64,
    /// Decoded bytes of one layer over all its mips.
    pub layer_bytes_all_mips: u64,
    /// Physical size of the whole image (mip 0) in millimetres: [width, height].
    pub size_mm: [f32; 2],
    /// The file's observer fall-off strength, in [0, 1] (see `AbtfFalloff`).
    pub falloff_strength: f32,
    /// The file's observer fall-off exponent, ≥ 0 (see `AbtfFalloff`).
    pub falloff_exponent: f32,
    /// Format version the file declares (major).
    pub version_major: u32,
    /// Format version the file declares (minor).
    pub version_minor: u32,
}

/// The layers and weights a light direction selects (`abtf_lookup`). The colour is
/// Σ weights[i] · texel(layers[i]) over i < count; unused slots have layer 0 and weight 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfLookup {
    /// Used slots, 0..=4 (0 for a light at or below the horizon).
    pub count: u32,
    /// Layer indices (into 0..layer_count).
    pub layers: [u32; 4],
    /// Weights, ≥ 0; they sum to 1, except in the grazing fade past the last ring (where they sum to
    /// the fade factor) and below the horizon (0).
    pub weights: [f32; 4],
}

impl From<Taps> for AbtfLookup {
    fn from(t: Taps) -> Self {
        AbtfLookup {
            count: t.count,
            layers: t.layers,
            weights: t.weights,
        }
    }
}

/// The Catmull-Rom taps (`abtf_lookup_wide`): up to 4 rows (θ nodes) × 4 columns (azimuths). The colour
/// is **not** a plain weighted sum; per RGB channel:
/// 1. each row r < rows: if bit r of `pole_row_mask` is set, the sample of `layers[r * 4]` (the pole
///    layer); else if cols is 1, the sample of `layers[r * 4]`; else
///    R_r = Σ_c col_weights[c] · sample(layers[r * 4 + c]), clamped to [min, max] of the samples of
///    columns 1 and 2;
/// 2. if rows is 4: V = Σ_r row_weights[r] · R_r, clamped to [min, max] of R_1 and R_2; if rows is 1:
///    V = R_0;
/// 3. the colour is scale · V.
///
/// So it never leaves the range of the (up to) 2 × 2 bracketing samples. A row that repeats the row
/// before it (same layers: the clamped ends of θ) need not be sampled again. Unused entries are 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfLookupWide {
    /// Rows used: 0 (light at or below the horizon), 1 (grazing past the last ring, or a file with only
    /// a θ = 0 ring) or 4 (rows 1 and 2 bracket θ).
    pub rows: u32,
    /// Columns used: 0 (no rows), 1 (a file with one φ) or 4 (columns 1 and 2 bracket φ).
    pub cols: u32,
    /// Bit r set: row r is the pole node (its layers are the pole layer; its value is that sample).
    pub pole_row_mask: u32,
    /// Layer indices (into 0..layer_count), `layers[r * 4 + c]`.
    pub layers: [u32; 16],
    /// Catmull-Rom weights of the rows; may be negative; sum to 1.
    pub row_weights: [f32; 4],
    /// Catmull-Rom weights of the columns (the same for every ring row); may be negative; sum to 1.
    pub col_weights: [f32; 4],
    /// Factor applied last: the grazing fade past the last ring (1 inside the rings, 0 with no rows).
    pub scale: f32,
}

impl From<crate::lookup::WideTaps> for AbtfLookupWide {
    fn from(t: crate::lookup::WideTaps) -> Self {
        AbtfLookupWide {
            rows: t.rows,
            cols: t.cols,
            pole_row_mask: t.pole_rows,
            layers: t.layers,
            row_weights: t.row_weights,
            col_weights: t.col_weights,
            scale: t.scale,
        }
    }
}

/// `abtf_lookup` for a material split over several texture arrays (`abtf_array_split`): each tap as
/// (array, slice inside it) and weight. Unused slots are 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfSplitLookup {
    /// Used slots, 0..=4.
    pub count: u32,
    /// The texture array of each tap.
    pub arrays: [u32; 4],
    /// The slice inside that array.
    pub slices: [u32; 4],
    /// Weights, as in `AbtfLookup`.
    pub weights: [f32; 4],
}

/// Upper bounds a reader enforces on a file before allocating anything sized by it.
/// Start from `abtf_default_limits` and raise what you need.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AbtfLimits {
    /// Largest width or height of mip 0, texels.
    pub max_dimension: u32,
    /// Most layers (measured layers + the pole layer).
    pub max_layers: u32,
    /// Most decoded bytes of one layer's mip 0.
    pub max_layer_bytes: u64,
    /// Most decoded bytes over all layers and mips.
    pub max_total_bytes: u64,
    /// Largest metadata (JSON) chunk, bytes.
    pub max_metadata_bytes: u64,
    /// Most chunks in the file's chunk table.
    pub max_chunks: u32,
}

impl From<Limits> for AbtfLimits {
    fn from(l: Limits) -> Self {
        AbtfLimits {
            max_dimension: l.max_dimension,
            max_layers: l.max_layers,
            max_layer_bytes: l.max_layer_bytes,
            max_total_bytes: l.max_total_bytes,
            max_metadata_bytes: l.max_metadata_bytes,
            max_chunks: l.max_chunks,
        }
    }
}

impl From<AbtfLimits> for Limits {
    fn from(l: AbtfLimits) -> Self {
        Limits {
            max_dimension: l.max_dimension,
            max_layers: l.max_layers,
            max_layer_bytes: l.max_layer_bytes,
            max_total_bytes: l.max_total_bytes,
            max_metadata_bytes: l.max_metadata_bytes,
            max_chunks: l.max_chunks,
            // Not in the C struct yet: C callers get the default grid bound.
            ..Limits::default()
        }
    }
}

/// The observer fall-off: the factor applied for a view direction with elevation θv is
/// `f = 1 − strength · (1 − cos(θv)^exponent)` for a view above the surface, 0 at or below it.
/// f is 1 for a view along the normal; strength 0 turns the fall-off off.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfFalloff {
    /// In [0, 1].
    pub strength: f32,
    /// Finite, ≥ 0.
    pub exponent: f32,
}

// ---------------------------------------------------------------------------------------------------
// The boundary: panics, NULL checks, the last error message.

/// A failed call: the status to return and the message to store.
#[derive(Debug)]
pub(crate) struct Failure {
    status: AbtfStatus,
    message: String,
}

impl Failure {
    fn new(status: AbtfStatus, message: impl Into<String>) -> Self {
        Failure {
            status,
            message: message.into(),
        }
    }

    fn invalid(message: impl Into<String>) -> Self {
        Failure::new(AbtfStatus::InvalidArgument, message)
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::new(AbtfStatus::from(&e), e.to_string())
    }
}

type FfiResult<T = ()> = Result<T, Failure>;

thread_local! {
    /// The message of the most recent failure on this thread (not cleared by a success).
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

fn set_last_error(function: &str, message: &str) {
    // C reads the message as a NUL-terminated string: an interior NUL would hide the rest.
    let text = format!("{function}: {message}").replace('\0', "\u{FFFD}");
    // `try_with`: during thread teardown the slot may be gone; losing the message beats aborting.
    let _ = LAST_ERROR.try_with(|m| *m.borrow_mut() = text);
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "(no message)"
    }
}

/// Runs `body` so that no panic crosses into C: a panic stores a message and returns `on_panic`.
/// Every exported function's body runs inside this (directly or through [`status_boundary`]).
pub(crate) fn boundary<T>(function: &'static str, on_panic: T, body: impl FnOnce() -> T) -> T {
    // AssertUnwindSafe: after a panic we only return a code; no state the body touched is reused
    // except the material's layer cache, whose Mutex recovers from poisoning.
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(v) => v,
        Err(payload) => {
            let msg = format!(
                "panic (a bug in libabtf; please report it): {}",
                panic_message(payload.as_ref())
            );
            set_last_error(function, &msg);
            on_panic
        }
    }
}

/// [`boundary`] for the functions that return a status: a `Failure` stores its message and becomes
/// its status, a panic becomes [`AbtfStatus::Panic`].
pub(crate) fn status_boundary(
    function: &'static str,
    body: impl FnOnce() -> FfiResult,
) -> AbtfStatus {
    boundary(function, AbtfStatus::Panic, || match body() {
        Ok(()) => AbtfStatus::Ok,
        Err(f) => {
            set_last_error(function, &f.message);
            f.status
        }
    })
}

/// `Err(NullArgument)` naming `name` when `p` is NULL.
fn non_null<P: NullCheck>(p: P, name: &str) -> FfiResult<P> {
    if p.is_null_ptr() {
        Err(Failure::new(
            AbtfStatus::NullArgument,
            format!("{name} is NULL"),
        ))
    } else {
        Ok(p)
    }
}

trait NullCheck: Copy {
    fn is_null_ptr(self) -> bool;
}
impl<T: ?Sized> NullCheck for *const T {
    fn is_null_ptr(self) -> bool {
        self.is_null()
    }
}
impl<T: ?Sized> NullCheck for *mut T {
    fn is_null_ptr(self) -> bool {
        self.is_null()
    }
}

/// The material behind a non-NULL handle.
///
/// # Safety
/// `m` is NULL or a live pointer from `abtf_open*` not yet passed to `abtf_close`.
unsafe fn material_ref<'a>(m: *const AbtfMaterial) -> FfiResult<&'a Material> {
    let m = non_null(m, "material")?;
    // SAFETY: non-NULL, and by the contract above a live Box<AbtfMaterial>.
    Ok(unsafe { &*(*m).inner })
}

/// Reads a 3-vector from C.
///
/// # Safety
/// `p` is NULL or points at 3 readable floats.
unsafe fn vec3(p: *const f32, name: &str) -> FfiResult<[f32; 3]> {
    let p = non_null(p, name)?;
    // SAFETY: non-NULL and 3 readable floats by contract. Unaligned: a C caller may pass a pointer
    // into packed data, and the copy costs nothing.
    Ok(unsafe { std::ptr::read_unaligned(p.cast::<[f32; 3]>()) })
}

fn interpolation(mode: AbtfInterpolationCode) -> FfiResult<Interpolation> {
    Interpolation::from_code(mode).ok_or_else(|| {
        Failure::invalid(format!(
            "mode {mode} is not an AbtfInterpolation (0 = NEAREST, 1 = BILINEAR, 2 = CATMULL_ROM)"
        ))
    })
}

/// A mode whose taps fit `AbtfLookup` (4 slots): not CATMULL_ROM.
fn four_tap_interpolation(mode: AbtfInterpolationCode) -> FfiResult<Interpolation> {
    match interpolation(mode)? {
        Interpolation::CatmullRom => Err(Failure::invalid(
            "mode 2 (CATMULL_ROM) gives up to 16 taps, more than AbtfLookup holds: use abtf_lookup_wide",
        )),
        m => Ok(m),
    }
}

/// A path from C: NUL-terminated UTF-8.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn path_arg<'a>(p: *const c_char, name: &str) -> FfiResult<&'a str> {
    let p = non_null(p, name)?;
    // SAFETY: non-NULL and NUL-terminated by contract.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str().map_err(|e| {
        Failure::invalid(format!(
            "{name} is not valid UTF-8 (invalid byte at offset {})",
            e.valid_up_to()
        ))
    })
}

/// Copies `text` into a C buffer of `buf_len` bytes as a NUL-terminated string, truncated at a UTF-8
/// character boundary to at most `buf_len − 1` bytes; returns the bytes copied (without the NUL).
///
/// # Safety
/// `buf` points at `buf_len` writable bytes (or `buf_len` is 0).
unsafe fn copy_c_string(text: &str, buf: *mut c_char, buf_len: usize) -> usize {
    if buf.is_null() || buf_len == 0 {
        return 0;
    }
    let mut n = text.len().min(buf_len - 1);
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: n + 1 <= buf_len writable bytes by contract; the source is a separate Rust string.
    unsafe {
        std::ptr::copy_nonoverlapping(text.as_ptr(), buf.cast::<u8>(), n);
        *buf.add(n) = 0;
    }
    n
}

// ---------------------------------------------------------------------------------------------------
// The exported functions.

/// The version of this C ABI (1). Compare it with the version the caller was built against.
#[no_mangle]
pub extern "C" fn abtf_abi_version() -> u32 {
    boundary("abtf_abi_version", 0, || ABTF_ABI_VERSION)
}

/// Writes the default limits (they accept any real capture and refuse hostile sizes) to `*out_limits`.
///
/// # Safety
/// `out_limits` is NULL or points at a writable `AbtfLimits`.
#[no_mangle]
pub unsafe extern "C" fn abtf_default_limits(out_limits: *mut AbtfLimits) -> AbtfStatus {
    status_boundary("abtf_default_limits", || {
        let out = non_null(out_limits, "out_limits")?;
        // SAFETY: non-NULL and writable by contract.
        unsafe { out.write(Limits::default().into()) };
        Ok(())
    })
}

/// Opens and validates the file at `path_utf8` (a NUL-terminated UTF-8 path) with the default limits.
///
/// On success `*out_material` is a new material the caller owns and must free with `abtf_close`; on
/// failure it is set to NULL. Opening checks the header, tables and metadata; layer checksums are
/// checked when a layer is read.
///
/// # Safety
/// `path_utf8` is NULL or a NUL-terminated string; `out_material` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_open(
    path_utf8: *const c_char,
    out_material: *mut *mut AbtfMaterial,
) -> AbtfStatus {
    status_boundary("abtf_open", || {
        // SAFETY: forwarded contract.
        unsafe { open(path_utf8, None, out_material) }
    })
}

/// `abtf_open` with explicit limits (`*limits` is copied; the pointer is not kept).
///
/// # Safety
/// As `abtf_open`; `limits` is NULL or points at a readable `AbtfLimits`.
#[no_mangle]
pub unsafe extern "C" fn abtf_open_with_limits(
    path_utf8: *const c_char,
    limits: *const AbtfLimits,
    out_material: *mut *mut AbtfMaterial,
) -> AbtfStatus {
    status_boundary("abtf_open_with_limits", || {
        // SAFETY: forwarded contract.
        unsafe { open(path_utf8, Some(limits), out_material) }
    })
}

/// # Safety
/// As `abtf_open`.
/// `limits` is `None` for the defaults, else a pointer that must not be NULL.
unsafe fn open(
    path: *const c_char,
    limits: Option<*const AbtfLimits>,
    out_material: *mut *mut AbtfMaterial,
) -> FfiResult {
    let out = non_null(out_material, "out_material")?;
    // SAFETY: non-NULL and writable by contract. NULL first, so every failure below leaves it NULL.
    unsafe { out.write(std::ptr::null_mut()) };
    let limits = match limits {
        None => Limits::default(),
        // SAFETY: non-NULL and readable by contract.
        Some(p) => unsafe { non_null(p, "limits")?.read_unaligned() }.into(),
    };
    // SAFETY: forwarded contract.
    let path = unsafe { path_arg(path, "path_utf8")? };
    let file = MaterialFile::open_with_limits(path, limits)?;
    let boxed = Box::new(AbtfMaterial {
        inner: std::sync::Arc::new(Material::from(file)),
    });
    // SAFETY: as above.
    unsafe { out.write(Box::into_raw(boxed)) };
    Ok(())
}

/// Frees a material from `abtf_open*`. NULL is a no-op. The material must not be used afterwards, and
/// no other call on it may be running on another thread.
///
/// # Safety
/// `material` is NULL or a live pointer from `abtf_open*`, not yet closed.
#[no_mangle]
pub unsafe extern "C" fn abtf_close(material: *mut AbtfMaterial) {
    boundary("abtf_close", (), || {
        if !material.is_null() {
            // SAFETY: a live Box from abtf_open* by contract, freed exactly once.
            drop(unsafe { Box::from_raw(material) });
        }
    })
}

/// Writes what the file holds to `*out_info` (zeroed on failure).
///
/// # Safety
/// `material` is NULL or live; `out_info` is NULL or points at a writable `AbtfInfo`.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_info(
    material: *const AbtfMaterial,
    out_info: *mut AbtfInfo,
) -> AbtfStatus {
    status_boundary("abtf_get_info", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let info = info(m)?;
        // SAFETY: as above.
        unsafe { out.write(info) };
        Ok(())
    })
}

fn info(m: &Material) -> FfiResult<AbtfInfo> {
    let grid = m.grid();
    let meta = m.metadata();
    let mut all_mips = 0u64;
    for mip in 0..m.mip_count() {
        all_mips += m.entry(0, mip)?.decoded_len;
    }
    let (major, minor) = m.version();
    Ok(AbtfInfo {
        width: m.width(),
        height: m.height(),
        theta_count: grid.theta_count(),
        phi_count: grid.phi_count(),
        layer_count: m.layer_count(),
        mip_count: m.mip_count(),
        texel_format: m.texel_format_code(),
        bytes_per_texel: m.texel_format().bytes_per_texel() as u32,
        pole_layer: grid.pole_layer(),
        cosine_included: meta.cosine_included as u32,
        layer_bytes: m.entry(0, 0)?.decoded_len,
        layer_bytes_all_mips: all_mips,
        size_mm: meta.size_mm.map(|s| s as f32),
        falloff_strength: meta.observer_falloff.strength,
        falloff_exponent: meta.observer_falloff.exponent,
        version_major: major as u32,
        version_minor: minor as u32,
    })
}

/// Copies the measured angles, degrees: θ (polar angle from the normal, increasing, in [0, 90]) into
/// `theta_deg[0..theta_count]` and φ (azimuth, counter-clockwise from +u, increasing, in [0, 360)) into
/// `phi_deg[0..phi_count]` (counts from `abtf_get_info`). A capacity below the count is
/// ABTF_STATUS_INVALID_ARGUMENT. Entries past the counts are left alone; on failure the first
/// `capacity` entries of each array are zeroed.
///
/// # Safety
/// `material` is NULL or live; `theta_deg` / `phi_deg` are NULL or point at `theta_capacity` /
/// `phi_capacity` writable floats.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_angles(
    material: *const AbtfMaterial,
    theta_deg: *mut f32,
    theta_capacity: u32,
    phi_deg: *mut f32,
    phi_capacity: u32,
) -> AbtfStatus {
    status_boundary("abtf_get_angles", || {
        let theta_out = non_null(theta_deg, "theta_deg")?;
        let phi_out = non_null(phi_deg, "phi_deg")?;
        // SAFETY: live or NULL by contract.
        let res = unsafe { material_ref(material) }.and_then(|m| {
            let (theta, phi) = (m.grid().theta_deg(), m.grid().phi_deg());
            for (name, have, need) in [
                ("theta_capacity", theta_capacity, theta.len()),
                ("phi_capacity", phi_capacity, phi.len()),
            ] {
                if (have as usize) < need {
                    return Err(Failure::invalid(format!(
                        "{name} is {have}; the file has {need} angles"
                    )));
                }
            }
            Ok((theta, phi))
        });
        // SAFETY: both arrays hold `capacity` writable floats by contract, and on success the counts
        // fit the capacities (checked above). Raw copies: the caller's arrays may be uninitialised.
        unsafe {
            match res {
                Ok((theta, phi)) => {
                    std::ptr::copy_nonoverlapping(theta.as_ptr(), theta_out, theta.len());
                    std::ptr::copy_nonoverlapping(phi.as_ptr(), phi_out, phi.len());
                    Ok(())
                }
                Err(f) => {
                    theta_out.write_bytes(0, theta_capacity as usize);
                    phi_out.write_bytes(0, phi_capacity as usize);
                    Err(f)
                }
            }
        }
    })
}

/// Writes the decoded size in bytes of one layer at `mip` to `*out_bytes` (0 on failure). A mip
/// beyond `mip_count` is ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// `material` is NULL or live; `out_bytes` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_layer_size(
    material: *const AbtfMaterial,
    mip: u32,
    out_bytes: *mut usize,
) -> AbtfStatus {
    status_boundary("abtf_layer_size", || {
        let out = non_null(out_bytes, "out_bytes")?;
        // SAFETY: writable by contract.
        unsafe { out.write(0) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let n = m.layer_len(mip)?;
        // SAFETY: as above.
        unsafe { out.write(n) };
        Ok(())
    })
}

/// Reads `layer` at `mip` into `dst` as GPU-ready texels: the file's texel format (see
/// `AbtfInfo::texel_format`), rows bottom first, tightly packed — what Unity's
/// `Texture2DArray.GetPixelData` expects. Checks the layer's checksum (ABTF_STATUS_CHECKSUM names the
/// layer) and decompresses.
///
/// `dst_len` must be at least `abtf_layer_size(mip)` (only that many bytes are written); a shorter
/// buffer, or a layer or mip out of range, is ABTF_STATUS_INVALID_ARGUMENT. On failure the bytes this
/// call may have written are zeroed: `dst` never holds a partial or unverified layer.
///
/// # Safety
/// `material` is NULL or live; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_read_layer(
    material: *const AbtfMaterial,
    layer: u32,
    mip: u32,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_read_layer", || {
        let dst = non_null(dst, "dst")?.cast::<u8>();
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let need = m.entry(layer, mip)?.decoded_len as usize;
        if dst_len < need {
            return Err(Failure::invalid(format!(
                "dst_len is {dst_len} bytes; layer {layer} mip {mip} needs {need} bytes"
            )));
        }
        // SAFETY: `need` <= dst_len writable bytes by contract. The caller's buffer may be
        // uninitialised (malloc); zeroing it first makes it a valid &mut [u8].
        let out = unsafe {
            dst.write_bytes(0, need);
            std::slice::from_raw_parts_mut(dst, need)
        };
        let res = m.read_layer(layer, mip, out);
        if res.is_err() {
            out.fill(0);
        }
        Ok(res?)
    })
}

/// Copies the file's metadata as UTF-8 JSON (an object: name, size_mm, capture_date, rig, camera,
/// color_space, cosine_included, observer_falloff, software, notes and any extra members) into `buf`,
/// NUL-terminated.
///
/// `*out_len` is always set to the full JSON length in bytes without the NUL (0 on other failures).
/// When `buf_len` ≤ that length the call returns ABTF_STATUS_INVALID_ARGUMENT and `buf` holds an empty
/// string; call with `buf = NULL, buf_len = 0` to ask the size, then with `buf_len = *out_len + 1`.
///
/// # Safety
/// `material` is NULL or live; `buf` is NULL (only with `buf_len` 0) or points at `buf_len` writable
/// bytes; `out_len` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_metadata_json(
    material: *const AbtfMaterial,
    buf: *mut c_char,
    buf_len: usize,
    out_len: *mut usize,
) -> AbtfStatus {
    status_boundary("abtf_get_metadata_json", || {
        let out_len = non_null(out_len, "out_len")?;
        // SAFETY: writable by contract.
        unsafe { out_len.write(0) };
        if buf_len > 0 {
            let buf = non_null(buf, "buf")?;
            // SAFETY: at least one writable byte.
            unsafe { buf.write(0) };
        }
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let json = m.metadata().to_json();
        // SAFETY: as above.
        unsafe { out_len.write(json.len()) };
        if buf_len <= json.len() {
            return Err(Failure::invalid(format!(
                "buf_len is {buf_len} bytes; the metadata needs {} (JSON + NUL)",
                json.len() + 1
            )));
        }
        // SAFETY: json.len() + 1 <= buf_len writable bytes. serde_json escapes control characters, so
        // the JSON has no interior NUL.
        unsafe {
            std::ptr::copy_nonoverlapping(json.as_ptr(), buf.cast::<u8>(), json.len());
            *buf.add(json.len()) = 0;
        }
        Ok(())
    })
}

/// The layers and weights for a tangent-space light direction `light_ts` (3 floats: x along u, y along
/// v, z along the normal; any non-zero finite length). A light at or below the horizon gives count 0.
/// `mode` is an `AbtfInterpolation` value. A zero, NaN or infinite direction or an unknown mode is
/// ABTF_STATUS_INVALID_ARGUMENT; on any failure `*out_lookup` is all zeros.
///
/// # Safety
/// `material` is NULL or live; `light_ts` is NULL or points at 3 floats; `out_lookup` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_lookup(
    material: *const AbtfMaterial,
    light_ts: *const f32,
    mode: AbtfInterpolationCode,
    out_lookup: *mut AbtfLookup,
) -> AbtfStatus {
    status_boundary("abtf_lookup", || {
        let out = non_null(out_lookup, "out_lookup")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfLookup::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: NULL or 3 floats by contract.
        let light = unsafe { vec3(light_ts, "light_ts")? };
        let mode = four_tap_interpolation(mode)?;
        let taps = m.lookup(light, mode)?;
        // SAFETY: as above.
        unsafe { out.write(taps.into()) };
        Ok(())
    })
}

/// The Catmull-Rom taps (mode 2, ABTF_INTERPOLATION_CATMULL_ROM) for a tangent-space light direction
/// `light_ts` (3 floats, any non-zero finite length); see `AbtfLookupWide` for how to blend them. `mode`
/// must be ABTF_INTERPOLATION_CATMULL_ROM (the other modes' taps come from `abtf_lookup`). A light at
/// or below the horizon gives rows 0. A zero, NaN or infinite direction or another mode is
/// ABTF_STATUS_INVALID_ARGUMENT; on any failure `*out_lookup` is all zeros.
///
/// # Safety
/// `material` is NULL or live; `light_ts` is NULL or points at 3 floats; `out_lookup` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_lookup_wide(
    material: *const AbtfMaterial,
    light_ts: *const f32,
    mode: AbtfInterpolationCode,
    out_lookup: *mut AbtfLookupWide,
) -> AbtfStatus {
    status_boundary("abtf_lookup_wide", || {
        let out = non_null(out_lookup, "out_lookup")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfLookupWide::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: NULL or 3 floats by contract.
        let light = unsafe { vec3(light_ts, "light_ts")? };
        if interpolation(mode)? != Interpolation::CatmullRom {
            return Err(Failure::invalid(format!(
                "mode {mode}: abtf_lookup_wide serves CATMULL_ROM (2); use abtf_lookup for the others"
            )));
        }
        let taps = m.grid().lookup_wide(light)?;
        // SAFETY: as above.
        unsafe { out.write(taps.into()) };
        Ok(())
    })
}

/// `abtf_lookup` for a material split at `max_layers_per_array` layers per texture array (as given to
/// `abtf_array_split`; 0 means one array): each tap comes back as (array, slice). Errors as for
/// `abtf_lookup`; on any failure `*out_lookup` is all zeros.
///
/// # Safety
/// `material` is NULL or live; `light_ts` is NULL or points at 3 floats; `out_lookup` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_lookup_split(
    material: *const AbtfMaterial,
    light_ts: *const f32,
    mode: AbtfInterpolationCode,
    max_layers_per_array: u32,
    out_lookup: *mut AbtfSplitLookup,
) -> AbtfStatus {
    status_boundary("abtf_lookup_split", || {
        let out = non_null(out_lookup, "out_lookup")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfSplitLookup::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: NULL or 3 floats by contract.
        let light = unsafe { vec3(light_ts, "light_ts")? };
        let mode = four_tap_interpolation(mode)?;
        let split =
            crate::unity::array_split::ArraySplit::new(m.layer_count(), max_layers_per_array)?;
        let taps = m.lookup(light, mode)?;
        let mut r = AbtfSplitLookup {
            count: taps.count,
            weights: taps.weights,
            ..AbtfSplitLookup::default()
        };
        for (i, (layer, _)) in taps.iter().enumerate() {
            (r.arrays[i], r.slices[i]) = split.locate(layer)?;
        }
        // SAFETY: as above.
        unsafe { out.write(r) };
        Ok(())
    })
}

/// The CPU reference: linear RGB at texture coordinates (u, v) (repeat addressing; u = 0 at the
/// image's left edge, v = 0 at its bottom edge) for a tangent-space light and view direction (3 floats
/// each, any non-zero finite length), with the file's observer fall-off. This is the value the shader
/// must produce. A light or view at or below the horizon gives exactly 0.
///
/// Non-finite u/v, a zero/NaN/infinite direction or an unknown `mode` is ABTF_STATUS_INVALID_ARGUMENT;
/// on any failure `out_rgb` is set to 0, 0, 0. Decoded layers are cached inside the material.
///
/// # Safety
/// `material` is NULL or live; `light_ts`, `view_ts` are NULL or point at 3 floats; `out_rgb` is NULL or
/// points at 3 writable floats.
#[no_mangle]
pub unsafe extern "C" fn abtf_evaluate(
    material: *const AbtfMaterial,
    u: f32,
    v: f32,
    light_ts: *const f32,
    view_ts: *const f32,
    mode: AbtfInterpolationCode,
    out_rgb: *mut f32,
) -> AbtfStatus {
    status_boundary("abtf_evaluate", || {
        // SAFETY: forwarded contract.
        unsafe { evaluate(material, u, v, light_ts, view_ts, mode, None, out_rgb) }
    })
}

/// `abtf_evaluate` with an explicit observer fall-off (`*falloff` overrides the file's; an
/// out-of-range strength or exponent is ABTF_STATUS_INVALID_ARGUMENT).
///
/// # Safety
/// As `abtf_evaluate`; `falloff` is NULL or points at a readable `AbtfFalloff`.
#[no_mangle]
pub unsafe extern "C" fn abtf_evaluate_with_falloff(
    material: *const AbtfMaterial,
    u: f32,
    v: f32,
    light_ts: *const f32,
    view_ts: *const f32,
    mode: AbtfInterpolationCode,
    falloff: *const AbtfFalloff,
    out_rgb: *mut f32,
) -> AbtfStatus {
    status_boundary("abtf_evaluate_with_falloff", || {
        let falloff = non_null(falloff, "falloff")?;
        // SAFETY: non-NULL and readable by contract.
        let f = unsafe { falloff.read_unaligned() };
        let f = ObserverFalloff {
            strength: f.strength,
            exponent: f.exponent,
        };
        // SAFETY: forwarded contract.
        unsafe { evaluate(material, u, v, light_ts, view_ts, mode, Some(f), out_rgb) }
    })
}

/// # Safety
/// As `abtf_evaluate`.
#[allow(clippy::too_many_arguments)]
unsafe fn evaluate(
    material: *const AbtfMaterial,
    u: f32,
    v: f32,
    light_ts: *const f32,
    view_ts: *const f32,
    mode: AbtfInterpolationCode,
    falloff: Option<ObserverFalloff>,
    out_rgb: *mut f32,
) -> FfiResult {
    let out = non_null(out_rgb, "out_rgb")?.cast::<[f32; 3]>();
    // SAFETY: 3 writable floats by contract (unaligned writes: C promises only float alignment).
    unsafe { out.write_unaligned([0.0; 3]) };
    // SAFETY: live or NULL by contract.
    let m = unsafe { material_ref(material)? };
    // SAFETY: NULL or 3 floats by contract.
    let (light, view) = unsafe { (vec3(light_ts, "light_ts")?, vec3(view_ts, "view_ts")?) };
    let mode = interpolation(mode)?;
    let rgb = match falloff {
        None => m.evaluate(u, v, light, view, mode)?,
        Some(f) => m.evaluate_with(u, v, light, view, mode, &f)?,
    };
    // SAFETY: as above.
    unsafe { out.write_unaligned(rgb) };
    Ok(())
}

/// Copies this thread's most recent error message (set by every failing call, not cleared by a
/// success) into `buf` as NUL-terminated UTF-8, truncated to at most `buf_len − 1` bytes at a character
/// boundary. Returns the full message length in bytes without the NUL (0 when there is none), so a
/// return value ≥ `buf_len` means it was truncated. `buf` may be NULL when `buf_len` is 0.
///
/// # Safety
/// `buf` is NULL or points at `buf_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_last_error_message(buf: *mut c_char, buf_len: usize) -> usize {
    boundary("abtf_last_error_message", 0, || {
        LAST_ERROR
            .try_with(|m| {
                let m = m.borrow();
                // SAFETY: `buf_len` writable bytes by contract (nothing is written when NULL or 0).
                unsafe { copy_c_string(&m, buf, buf_len) };
                m.len()
            })
            .unwrap_or(0)
    })
}

/// The C name of a status as a static NUL-terminated string ("ABTF_STATUS_OK", ...), or
/// "ABTF_STATUS_UNKNOWN" for a value this library does not define. Never NULL; do not free it.
#[no_mangle]
pub extern "C" fn abtf_status_name(status: AbtfStatusCode) -> *const c_char {
    const UNKNOWN: &CStr = c"ABTF_STATUS_UNKNOWN";
    boundary("abtf_status_name", UNKNOWN.as_ptr(), || {
        AbtfStatus::from_code(status)
            .map_or(UNKNOWN, AbtfStatus::name)
            .as_ptr()
    })
}

// ---------------------------------------------------------------------------------------------------
// The GPU path: Unity's render thread uploads a material into its texture arrays through Vulkan. These
// functions exist in every build; without the `vulkan` feature, or on any renderer but Vulkan, they
// answer ABTF_STATUS_UNSUPPORTED and C# takes the CPU path (abtf_read_layer).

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
    /// file's mips) and format (RGBA32 sRGB or linear for RGBA8 files, RGBAHalf for RGBA16F), and at
    /// least the split's layers. Unity owns them; the library never destroys them. The pointer array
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
        let s = crate::unity::array_split::ArraySplit::new(m.layer_count(), max_layers_per_array)?;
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

/// Where `layer` (an index from `abtf_lookup`) lives when the material is split at
/// `max_layers_per_array` (as given to `abtf_array_split`): `*out_array` is the array, `*out_slice` the
/// layer inside it. A layer out of range is ABTF_STATUS_INVALID_ARGUMENT; both outputs are 0 on failure.
///
/// # Safety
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
        let s = crate::unity::array_split::ArraySplit::new(m.layer_count(), max_layers_per_array)?;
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
            .find(|&i| list[i] >= m.layer_count() || (i > 0 && list[i] <= list[i - 1]))
        {
            return Err(Failure::invalid(format!(
                "layers[{i}] = {}: the list must be strictly increasing layers below {}",
                list[i],
                m.layer_count()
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
        Some(crate::unity::plugin::on_render_event as _)
    })
}

/// The event id to pass with the render-event function: the id Unity reserved for this plugin in
/// `UnityPluginLoad` (0 before it was loaded).
#[no_mangle]
pub extern "C" fn abtf_render_event_id() -> i32 {
    boundary("abtf_render_event_id", 0, crate::unity::plugin::event_id)
}

// ---------------------------------------------------------------------------------------------------
// The PCA representation (format 1.1, native/FORMAT.md § 12). Additive: a PCA file opens with
// `abtf_open` like any other, `abtf_get_info` reports texel_format 16 or 17 and layer_count = the
// coefficient slices, `abtf_read_layer` reads those slices, and `abtf_lookup` / `abtf_evaluate` work
// unchanged (evaluate reconstructs from the basis).

/// What a PCA file holds (`abtf_get_pca_info`). For a file of raw layers every field is 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfPcaInfo {
    /// k, the number of basis functions (luminance Y uses all k, chroma Co and Cg the first k / 2).
    pub basis_count: u32,
    /// Coefficient slices, k / 2: the file's layers (`abtf_read_layer`).
    pub coefficient_slices: u32,
    /// How the slices are stored: 3 = RGBA16F, 2 = RGBA8 linear; decoded value = offset + scale ×
    /// stored (see `abtf_get_pca_decode`).
    pub coefficient_format: u32,
    /// Basis texture slices (RGBA16F), k / 4.
    pub basis_slices: u32,
    /// Basis texture width: the azimuths plus a copy of the first (so φ wraps with clamp addressing).
    pub basis_width: u32,
    /// Basis texture height: the pole row plus one row per ring with θ > 0.
    pub basis_height: u32,
    /// Bytes of the whole basis texture (`abtf_read_pca_basis`): basis_slices × width × height × 8.
    pub basis_bytes: u64,
}

/// Fills `*out_info` for a PCA file, or with zeros (and returns ABTF_STATUS_OK) for raw layers.
///
/// # Safety
/// `material` is NULL or live; `out_info` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_pca_info(
    material: *const AbtfMaterial,
    out_info: *mut AbtfPcaInfo,
) -> AbtfStatus {
    status_boundary("abtf_get_pca_info", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfPcaInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        if let Some(p) = m.pca() {
            let info = AbtfPcaInfo {
                basis_count: p.basis_count(),
                coefficient_slices: p.slice_count(),
                coefficient_format: p.format().storage().code(),
                basis_slices: p.basis_slices(),
                basis_width: p.cols(),
                basis_height: p.rows(),
                basis_bytes: p.texture().len() as u64,
            };
            // SAFETY: as above.
            unsafe { out.write(info) };
        }
        Ok(())
    })
}

/// Copies the basis texture (RGBA16F little-endian; slice-major, each slice `basis_height` rows of
/// `basis_width` texels, row 0 the pole row; what a Texture2DArray of `basis_slices` slices takes) into
/// `dst`. A raw-layer file or `dst_len` < `basis_bytes` is ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// `material` is NULL or live; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_read_pca_basis(
    material: *const AbtfMaterial,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_read_pca_basis", || {
        let dst = non_null(dst, "dst")?.cast::<u8>();
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let p = m
            .pca()
            .ok_or_else(|| Failure::invalid("the material stores raw layers, not a PCA"))?;
        let t = p.texture();
        if dst_len < t.len() {
            return Err(Failure::invalid(format!(
                "dst_len is {dst_len} bytes; the basis needs {}",
                t.len()
            )));
        }
        // SAFETY: dst_len ≥ t.len() writable bytes by contract; a separate Rust buffer.
        unsafe { std::ptr::copy_nonoverlapping(t.as_ptr(), dst, t.len()) };
        Ok(())
    })
}

/// Copies the coefficient decode tables: 4 floats per coefficient slice into each of `scale` and
/// `offset` (`capacity` floats each, at least 4 × coefficient_slices); a slice's decoded coefficients
/// are offset + scale × the sampled (linear) texel. A raw-layer file or a short capacity is
/// ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// `material` is NULL or live; `scale` and `offset` are NULL or point at `capacity` writable floats.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_pca_decode(
    material: *const AbtfMaterial,
    scale: *mut f32,
    offset: *mut f32,
    capacity: u32,
) -> AbtfStatus {
    status_boundary("abtf_get_pca_decode", || {
        let scale = non_null(scale, "scale")?;
        let offset = non_null(offset, "offset")?;
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let p = m
            .pca()
            .ok_or_else(|| Failure::invalid("the material stores raw layers, not a PCA"))?;
        let (s, o) = (p.decode_scale(), p.decode_offset());
        if (capacity as usize) < s.len() {
            return Err(Failure::invalid(format!(
                "capacity is {capacity}; the decode tables have {} entries",
                s.len()
            )));
        }
        // SAFETY: capacity ≥ len writable floats each, by contract.
        unsafe {
            std::ptr::copy_nonoverlapping(s.as_ptr(), scale, s.len());
            std::ptr::copy_nonoverlapping(o.as_ptr(), offset, o.len());
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------------------
// Scene-driven loading (native/src/plan.rs): which layers a scene can read, and its shader keywords.

/// What an `AbtfSceneLight` describes.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfSceneLightKind {
    /// A light fixed in tangent space at (theta_deg, phi_deg), anywhere within cone_deg of it.
    Key = 0,
    /// A light at elevation theta_deg (within cone_deg) turning freely around the normal.
    Orbit = 1,
    /// A light anywhere above the surface.
    Hemisphere = 2,
    /// A world-space direction toward the light (`direction`), within cone_deg, taken into tangent
    /// space by `AbtfScene::surface_frame`.
    World = 3,
}

/// One light of a scene, or a family of positions it takes. Angles in degrees.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfSceneLight {
    /// An `AbtfSceneLightKind` value (checked).
    pub kind: u32,
    /// KEY, ORBIT: polar angle from the normal, [0, 90].
    pub theta_deg: f32,
    /// KEY: azimuth, counter-clockwise from +u.
    pub phi_deg: f32,
    /// KEY, ORBIT, WORLD: half-angle of the cone of positions around the direction, [0, 180].
    pub cone_deg: f32,
    /// WORLD: the direction toward the light in world space (any non-zero length).
    pub direction: [f32; 3],
}

/// What a scene calls for (`abtf_plan`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AbtfScene {
    /// `light_count` lights (the array is read during the call only).
    pub lights: *const AbtfSceneLight,
    /// Number of lights, ≥ 1.
    pub light_count: u32,
    /// The interpolation the material will be drawn with (an `AbtfInterpolation` value).
    pub interpolation: u32,
    /// 1 when the scene needs the material's φ dependence; 0 looks every light up at φ[0]
    /// (keyword ABTF_ISOTROPIC) and loads that azimuth only.
    pub anisotropy: u32,
    /// 1 when views leave the normal and the observer fall-off is wanted.
    pub observer_falloff: u32,
    /// How far the surfaces' orientations stray from the nominal frame, degrees, [0, 180]: widens
    /// every cone.
    pub normal_cone_deg: f32,
    /// The nominal surface frame for WORLD lights: rows tangent (u), bitangent (v), normal, in world
    /// space (row-major 3 × 3). All zeros means the identity (world = tangent space).
    pub surface_frame: [f32; 9],
}

/// Shader keywords (`shader_feature_local`), as bits of `AbtfPlanInfo::keywords`;
/// `abtf_keyword_name` gives each one's name as the shader spells it.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfKeyword {
    /// "ABTF_NEAREST": the interpolation is NEAREST.
    Nearest = 1,
    /// "ABTF_BILINEAR".
    Bilinear = 2,
    /// "ABTF_CATMULL_ROM" (also enables the 16-tap functions of shaders/abtf.hlsl).
    CatmullRom = 4,
    /// "ABTF_ISOTROPIC": one φ in the file, or anisotropy not needed: lights are looked up at φ[0].
    Isotropic = 8,
    /// "ABTF_OBSERVER_FALLOFF": the view-dependent fall-off is applied.
    ObserverFalloff = 16,
    /// "ABTF_ADDITIONAL_LIGHTS": the scene has more than one light.
    AdditionalLights = 32,
    /// "ABTF_LAYER_REMAP": the plan loads a subset; bind its remap table (`ABTF_REMAP` in abtf.hlsl).
    LayerRemap = 64,
}

/// What `abtf_plan` decided.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AbtfPlanInfo {
    /// Layers the plan loads (slices of the compacted array).
    pub layer_count: u32,
    /// Layers of the whole material (entries of the remap table).
    pub material_layer_count: u32,
    /// `AbtfKeyword` bits.
    pub keywords: u32,
    /// 0.
    pub reserved: u32,
    /// Decoded bytes the plan uploads (all mips).
    pub bytes: u64,
    /// Decoded bytes of the whole material (all mips).
    pub full_bytes: u64,
}

/// The safe scene from C's description.
///
/// # Safety
/// `scene.lights` is NULL or points at `scene.light_count` readable lights.
unsafe fn scene_from_c(scene: &AbtfScene) -> FfiResult<crate::plan::Scene> {
    use crate::plan::{Scene, SceneLight};
    if scene.light_count == 0 {
        return Err(Failure::invalid(
            "scene->light_count is 0: a scene needs a light",
        ));
    }
    let lights = non_null(scene.lights, "scene->lights")?;
    // SAFETY: light_count readable lights by contract.
    let lights = unsafe { std::slice::from_raw_parts(lights, scene.light_count as usize) };
    let mut out = Vec::with_capacity(lights.len());
    for (i, l) in lights.iter().enumerate() {
        let (t, p, c) = (l.theta_deg as f64, l.phi_deg as f64, l.cone_deg as f64);
        out.push(match l.kind {
            0 => SceneLight::Key {
                theta_deg: t,
                phi_deg: p,
                cone_deg: c,
            },
            1 => SceneLight::Orbit {
                theta_deg: t,
                cone_deg: c,
            },
            2 => SceneLight::Hemisphere,
            3 => SceneLight::World {
                direction: l.direction.map(f64::from),
                cone_deg: c,
            },
            k => {
                return Err(Failure::invalid(format!(
                    "lights[{i}].kind {k} is not an AbtfSceneLightKind (0 KEY, 1 ORBIT, 2 HEMISPHERE, 3 WORLD)"
                )))
            }
        });
    }
    let f = scene.surface_frame.map(f64::from);
    let frame = if f.iter().all(|&x| x == 0.0) {
        Scene::default().surface_frame
    } else {
        [[f[0], f[1], f[2]], [f[3], f[4], f[5]], [f[6], f[7], f[8]]]
    };
    Ok(Scene {
        lights: out,
        normal_cone_deg: scene.normal_cone_deg as f64,
        interpolation: interpolation(scene.interpolation)?,
        anisotropy: scene.anisotropy != 0,
        observer_falloff: scene.observer_falloff != 0,
        surface_frame: frame,
    })
}

/// Plans a scene's load: which layers it can ever read — every layer the lookup can name, at any
/// weight, for any direction its lights take (a provable superset, native/src/plan.rs) — and the
/// shader keywords it needs.
///
/// `*out_info` gets the counts, bytes and keyword bits (zeroed on failure). `layers` gets the loaded
/// layers, ascending (slice i of the compacted array holds layer `layers[i]`); `remap` gets, for every
/// layer of the material, its slice or −1. Either may be NULL with capacity 0 to ask the counts first;
/// a capacity below `out_info->layer_count` / `material_layer_count` is ABTF_STATUS_INVALID_ARGUMENT
/// (with `*out_info` still written). Read the subset with `abtf_read_layer` for each listed layer.
///
/// # Safety
/// `material` is NULL or live; `scene` is NULL or readable (its `lights` as documented there); `layers`
/// / `remap` are NULL or point at `layers_capacity` / `remap_capacity` writable entries; `out_info` is
/// NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_plan(
    material: *const AbtfMaterial,
    scene: *const AbtfScene,
    layers: *mut u32,
    layers_capacity: u32,
    remap: *mut i32,
    remap_capacity: u32,
    out_info: *mut AbtfPlanInfo,
) -> AbtfStatus {
    status_boundary("abtf_plan", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfPlanInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: readable by contract.
        let scene = unsafe { non_null(scene, "scene")?.read_unaligned() };
        // SAFETY: forwarded contract.
        let scene = unsafe { scene_from_c(&scene)? };
        let plan = crate::plan::LayerPlan::for_material(m, &scene)?;
        let info = AbtfPlanInfo {
            layer_count: plan.subset.len() as u32,
            material_layer_count: plan.subset.layer_count(),
            keywords: plan.keywords.0,
            reserved: 0,
            bytes: plan.bytes,
            full_bytes: plan.full_bytes,
        };
        // SAFETY: as above.
        unsafe { out.write(info) };
        for (name, ptr_null, cap, need) in [
            (
                "layers",
                layers.is_null(),
                layers_capacity,
                info.layer_count,
            ),
            (
                "remap",
                remap.is_null(),
                remap_capacity,
                info.material_layer_count,
            ),
        ] {
            if ptr_null && cap == 0 {
                continue;
            }
            if ptr_null {
                return Err(Failure::new(
                    AbtfStatus::NullArgument,
                    format!("{name} is NULL with capacity {cap}"),
                ));
            }
            if cap < need {
                return Err(Failure::invalid(format!(
                    "{name}_capacity is {cap}; the plan needs {need}"
                )));
            }
        }
        // SAFETY: non-NULL pointers hold at least `need` writable entries (checked above).
        unsafe {
            if !layers.is_null() {
                let l = plan.subset.layers();
                std::ptr::copy_nonoverlapping(l.as_ptr(), layers, l.len());
            }
            if !remap.is_null() {
                let r = plan.subset.remap();
                std::ptr::copy_nonoverlapping(r.as_ptr(), remap, r.len());
            }
        }
        Ok(())
    })
}

/// The shader keyword of one `AbtfKeyword` bit ("ABTF_CATMULL_ROM", ...) as a static NUL-terminated
/// string, or NULL when `keyword` is not exactly one known bit. Do not free it.
#[no_mangle]
pub extern "C" fn abtf_keyword_name(keyword: u32) -> *const c_char {
    boundary("abtf_keyword_name", std::ptr::null(), || {
        const NAMES: [&CStr; 7] = [
            c"ABTF_NEAREST",
            c"ABTF_BILINEAR",
            c"ABTF_CATMULL_ROM",
            c"ABTF_ISOTROPIC",
            c"ABTF_OBSERVER_FALLOFF",
            c"ABTF_ADDITIONAL_LIGHTS",
            c"ABTF_LAYER_REMAP",
        ];
        if keyword.count_ones() != 1 {
            return std::ptr::null();
        }
        NAMES
            .get(keyword.trailing_zeros() as usize)
            .map_or(std::ptr::null(), |n| n.as_ptr())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ptr::{null, null_mut};

    fn last_error() -> String {
        let n = unsafe { abtf_last_error_message(null_mut(), 0) };
        let mut buf = vec![0 as c_char; n + 1];
        let m = unsafe { abtf_last_error_message(buf.as_mut_ptr(), buf.len()) };
        assert_eq!(m, n);
        unsafe { CStr::from_ptr(buf.as_ptr()) }
            .to_str()
            .unwrap()
            .to_owned()
    }

    #[test]
    fn every_error_kind_maps_to_its_status() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let cases = [
            (Error::io("cannot open x", io), AbtfStatus::Io),
            (Error::Format("bad".into()), AbtfStatus::Format),
            (
                Error::Checksum("layer 4 mip 0".into()),
                AbtfStatus::Checksum,
            ),
            (Error::Unsupported("v9".into()), AbtfStatus::Unsupported),
            (Error::Limit("big".into()), AbtfStatus::Limit),
            (
                Error::InvalidArgument("no".into()),
                AbtfStatus::InvalidArgument,
            ),
            (Error::OutOfMemory("1 TiB".into()), AbtfStatus::OutOfMemory),
        ];
        for (e, status) in cases {
            let text = e.to_string();
            let f = Failure::from(e);
            assert_eq!(f.status, status);
            assert_eq!(f.message, text);
        }
    }

    #[test]
    fn status_codes_are_fixed_and_named() {
        for (code, s) in ALL_STATUSES.iter().enumerate() {
            assert_eq!(*s as u32, code as u32);
            assert_eq!(AbtfStatus::from_code(code as u32), Some(*s));
        }
        assert_eq!(AbtfStatus::Panic as u32, 9);
        let name = |c| {
            unsafe { CStr::from_ptr(abtf_status_name(c)) }
                .to_str()
                .unwrap()
        };
        assert_eq!(name(0), "ABTF_STATUS_OK");
        assert_eq!(name(5), "ABTF_STATUS_CHECKSUM");
        assert_eq!(name(9), "ABTF_STATUS_PANIC");
        assert_eq!(name(10), "ABTF_STATUS_GPU");
        assert_eq!(AbtfStatus::Gpu as u32, 10);
        assert_eq!(name(11), "ABTF_STATUS_UNKNOWN");
        assert_eq!(name(u32::MAX), "ABTF_STATUS_UNKNOWN");
    }

    #[test]
    fn null_arguments_are_refused_naming_the_argument() {
        unsafe {
            // Any non-NULL value: a failed open must overwrite it with NULL.
            let mut m = std::ptr::NonNull::<AbtfMaterial>::dangling().as_ptr();
            assert_eq!(abtf_open(null(), &mut m), AbtfStatus::NullArgument);
            assert!(m.is_null(), "out_material is NULL after a failure");
            assert!(
                last_error().contains("path_utf8 is NULL"),
                "{}",
                last_error()
            );
            assert_eq!(
                abtf_open(c"x".as_ptr(), null_mut()),
                AbtfStatus::NullArgument
            );
            assert!(last_error().contains("out_material"));
            assert_eq!(abtf_default_limits(null_mut()), AbtfStatus::NullArgument);
            assert!(last_error().contains("out_limits"));

            let mut info = AbtfInfo {
                width: 7,
                ..Default::default()
            };
            assert_eq!(abtf_get_info(null(), &mut info), AbtfStatus::NullArgument);
            assert_eq!(info, AbtfInfo::default(), "out_info is zeroed on failure");
            assert!(last_error().contains("material is NULL"));

            let mut rgb = [9.0f32; 3];
            let light = [0.0f32, 0.0, 1.0];
            let st = abtf_evaluate(
                null(),
                0.5,
                0.5,
                light.as_ptr(),
                null(),
                1,
                rgb.as_mut_ptr(),
            );
            assert_eq!(st, AbtfStatus::NullArgument);
            assert_eq!(rgb, [0.0; 3]);

            let mut lookup = AbtfLookup::default();
            let st = abtf_lookup(null(), light.as_ptr(), 1, &mut lookup);
            assert_eq!(st, AbtfStatus::NullArgument);
            let mut n = 0usize;
            assert_eq!(abtf_layer_size(null(), 0, &mut n), AbtfStatus::NullArgument);
            let mut byte = 0u8;
            let st = abtf_read_layer(null(), 0, 0, (&mut byte as *mut u8).cast(), 1);
            assert_eq!(st, AbtfStatus::NullArgument);
            assert_eq!(
                abtf_read_layer(null(), 0, 0, null_mut(), 0),
                AbtfStatus::NullArgument
            );
            assert!(last_error().contains("dst is NULL"));
            abtf_close(null_mut());
        }
    }

    #[test]
    fn paths_that_are_not_utf8_are_invalid_arguments() {
        let mut m = null_mut();
        let st = unsafe { abtf_open(c"\xff\xfe.abtf".as_ptr(), &mut m) };
        assert_eq!(st, AbtfStatus::InvalidArgument);
        assert!(last_error().contains("not valid UTF-8"));
    }

    #[test]
    fn a_missing_file_is_an_io_error() {
        let mut m = null_mut();
        let st = unsafe { abtf_open(c"/nonexistent/abtf/missing.abtf".as_ptr(), &mut m) };
        assert_eq!(st, AbtfStatus::Io);
        assert!(m.is_null());
        assert!(last_error().contains("missing.abtf"));
    }

    #[test]
    fn the_last_error_message_is_truncated_at_a_utf8_boundary() {
        // "abtf_x: " is 8 bytes, then "θ" is 2 bytes (0xCE 0xB8): a 10-byte buffer fits 8 + 1 NUL, not θ.
        set_last_error("abtf_x", "θθ");
        let full = "abtf_x: θθ";
        let mut buf = [0x55 as c_char; 10];
        let n = unsafe { abtf_last_error_message(buf.as_mut_ptr(), buf.len()) };
        assert_eq!(n, full.len());
        let got = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_bytes();
        assert_eq!(got, b"abtf_x: ");
        // 11 bytes: the first θ fits (8 + 2 + NUL).
        let mut buf = [0x55 as c_char; 11];
        unsafe { abtf_last_error_message(buf.as_mut_ptr(), buf.len()) };
        let got = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
        assert_eq!(got, "abtf_x: θ");
        // A 1-byte buffer gets just the NUL; a NULL buffer with length 0 only reports the length.
        let mut one = [0x55 as c_char; 1];
        unsafe { abtf_last_error_message(one.as_mut_ptr(), 1) };
        assert_eq!(one[0], 0);
        assert_eq!(
            unsafe { abtf_last_error_message(null_mut(), 0) },
            full.len()
        );
        assert_eq!(last_error(), full);
    }

    #[test]
    fn interior_nul_does_not_hide_the_rest_of_a_message() {
        set_last_error("abtf_x", "a\0b");
        assert_eq!(last_error(), "abtf_x: a\u{FFFD}b");
    }

    #[test]
    fn a_panic_inside_the_boundary_becomes_the_panic_status() {
        let st = status_boundary("abtf_test", || panic!("boom {}", 42));
        assert_eq!(st, AbtfStatus::Panic);
        let msg = last_error();
        assert!(msg.starts_with("abtf_test: panic"), "{msg}");
        assert!(msg.contains("boom 42"), "{msg}");
        assert_eq!(boundary("abtf_test", 7u32, || panic!("static")), 7);
        assert!(last_error().contains("static"));
    }

    #[test]
    fn failures_store_their_message_and_successes_keep_it() {
        let st = status_boundary("abtf_test", || {
            Err(Error::Checksum("layer 3 mip 1".into()).into())
        });
        assert_eq!(st, AbtfStatus::Checksum);
        assert_eq!(
            last_error(),
            "abtf_test: checksum mismatch in layer 3 mip 1"
        );
        assert_eq!(status_boundary("abtf_test", || Ok(())), AbtfStatus::Ok);
        assert_eq!(
            last_error(),
            "abtf_test: checksum mismatch in layer 3 mip 1"
        );
    }

    #[test]
    fn unknown_interpolation_modes_are_invalid_arguments() {
        assert_eq!(interpolation(0).unwrap(), Interpolation::Nearest);
        assert_eq!(interpolation(1).unwrap(), Interpolation::Bilinear);
        let f = interpolation(7).unwrap_err();
        assert_eq!(f.status, AbtfStatus::InvalidArgument);
        assert!(f.message.contains("mode 7"));
        assert_eq!(AbtfInterpolation::Nearest as u32, 0);
        assert_eq!(AbtfInterpolation::Bilinear as u32, 1);
    }

    /// A 4×2 RGBA8 file on θ = [0, 30, 60], φ = [0, 180], layer i filled with i / 8; returns its path.
    fn small_file(dir: &std::path::Path) -> std::ffi::CString {
        use crate::{AngleGrid, LinearImage, TexelFormat, WriteOptions};
        let grid = AngleGrid::new(vec![0.0, 30.0, 60.0], vec![0.0, 180.0]).unwrap();
        let layers: Vec<_> = (0..grid.grid_layer_count())
            .map(|i| LinearImage::filled(4, 2, [i as f32 / 8.0, 0.5, 0.25, 1.0]))
            .collect();
        let path = dir.join("small.abtf");
        let opts = WriteOptions {
            texel_format: TexelFormat::Rgba8Unorm,
            ..WriteOptions::default()
        };
        crate::write_material(&path, grid, &layers, opts).unwrap();
        std::ffi::CString::new(path.to_str().unwrap()).unwrap()
    }

    #[test]
    fn a_written_material_reads_through_the_abi() {
        let dir = tempfile::tempdir().unwrap();
        let path = small_file(dir.path());
        unsafe {
            let mut m = null_mut();
            assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
            let mut info = AbtfInfo::default();
            assert_eq!(abtf_get_info(m, &mut info), AbtfStatus::Ok);
            assert_eq!((info.width, info.height, info.layer_count), (4, 2, 7));
            assert_eq!(
                (info.pole_layer, info.bytes_per_texel, info.layer_bytes),
                (6, 4, 32)
            );

            let mut n = 0;
            assert_eq!(abtf_layer_size(m, 0, &mut n), AbtfStatus::Ok);
            assert_eq!(n, 32);
            let mut buf = vec![0u8; n];
            let st = abtf_read_layer(m, 4, 0, buf.as_mut_ptr().cast(), n);
            assert_eq!(st, AbtfStatus::Ok);
            assert_eq!(&buf[..4], &[128, 128, 64, 255]);
            let st = abtf_read_layer(m, 4, 0, buf.as_mut_ptr().cast(), n - 1);
            assert_eq!(st, AbtfStatus::InvalidArgument);
            assert!(last_error().contains("needs 32 bytes"), "{}", last_error());
            let st = abtf_read_layer(m, 7, 0, buf.as_mut_ptr().cast(), n);
            assert_eq!(st, AbtfStatus::InvalidArgument);

            // θ = 45°, φ = 90°: half ring 30, half ring 60; half φ 0, half φ 180.
            let t = 45f32.to_radians();
            let light = [0.0, t.sin(), t.cos()];
            let mut lookup = AbtfLookup::default();
            assert_eq!(
                abtf_lookup(m, light.as_ptr(), 1, &mut lookup),
                AbtfStatus::Ok
            );
            assert_eq!(lookup.count, 4);
            assert_eq!(lookup.layers, [2, 3, 4, 5]);
            for w in lookup.weights {
                assert!((w - 0.25).abs() < 1e-5, "{w}");
            }
            // Split at 3 layers per array: layers 2, 3, 4, 5 are (0, 2), (1, 0), (1, 1), (1, 2).
            let mut split = AbtfSplitLookup::default();
            assert_eq!(
                abtf_lookup_split(m, light.as_ptr(), 1, 3, &mut split),
                AbtfStatus::Ok
            );
            assert_eq!(split.count, 4);
            assert_eq!(split.arrays, [0, 1, 1, 1]);
            assert_eq!(split.slices, [2, 0, 1, 2]);
            assert_eq!(split.weights, lookup.weights);
            // 0 means one array holding every layer.
            assert_eq!(
                abtf_lookup_split(m, light.as_ptr(), 1, 0, &mut split),
                AbtfStatus::Ok
            );
            assert_eq!((split.arrays, split.slices), ([0; 4], lookup.layers));
            let zero = [0.0f32; 3];
            assert_eq!(
                abtf_lookup_split(m, zero.as_ptr(), 1, 3, &mut split),
                AbtfStatus::InvalidArgument
            );
            assert_eq!(split, AbtfSplitLookup::default());
            let up = [0.0f32, 0.0, 1.0];
            let mut rgb = [0.0f32; 3];
            let st = abtf_evaluate(
                m,
                0.5,
                0.5,
                light.as_ptr(),
                up.as_ptr(),
                1,
                rgb.as_mut_ptr(),
            );
            assert_eq!(st, AbtfStatus::Ok);
            // Layers 2..=5 hold 2/8..5/8, stored as 8-bit: the blend is their mean, 3.5 / 8.
            assert!((rgb[0] - 3.5 / 8.0).abs() < 2e-3, "{rgb:?}");

            let zero = [0.0f32; 3];
            rgb = [1.0; 3];
            let st = abtf_evaluate(m, 0.5, 0.5, zero.as_ptr(), up.as_ptr(), 1, rgb.as_mut_ptr());
            assert_eq!(st, AbtfStatus::InvalidArgument);
            assert_eq!(rgb, [0.0; 3]);
            let st = abtf_evaluate(
                m,
                0.5,
                0.5,
                light.as_ptr(),
                up.as_ptr(),
                7,
                rgb.as_mut_ptr(),
            );
            assert_eq!(st, AbtfStatus::InvalidArgument);

            let mut len = 0;
            let st = abtf_get_metadata_json(m, null_mut(), 0, &mut len);
            assert_eq!(st, AbtfStatus::InvalidArgument);
            let mut json = vec![0 as c_char; len + 1];
            let st = abtf_get_metadata_json(m, json.as_mut_ptr(), json.len(), &mut len);
            assert_eq!(st, AbtfStatus::Ok);
            let text = CStr::from_ptr(json.as_ptr()).to_str().unwrap();
            assert_eq!(text.len(), len);
            assert!(text.contains("\"observer_falloff\""));
            abtf_close(m);
        }
    }

    #[test]
    fn a_flipped_layer_byte_is_a_checksum_error_naming_the_layer() {
        let dir = tempfile::tempdir().unwrap();
        let path = small_file(dir.path());
        let p = std::path::Path::new(path.to_str().unwrap());
        let offset = MaterialFile::open(p).unwrap().entry(3, 0).unwrap().offset as usize;
        let mut bytes = std::fs::read(p).unwrap();
        bytes[offset + 1] ^= 0x10;
        std::fs::write(p, bytes).unwrap();
        unsafe {
            let mut m = null_mut();
            assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
            let mut buf = [0x55u8; 32];
            let st = abtf_read_layer(m, 3, 0, buf.as_mut_ptr().cast(), buf.len());
            assert_eq!(st, AbtfStatus::Checksum);
            assert!(last_error().contains("layer 3 mip 0"), "{}", last_error());
            assert_eq!(buf, [0; 32], "no unverified texels are left in the buffer");
            abtf_close(m);
        }
    }

    #[test]
    fn the_header_declares_this_abi_version() {
        let header = include_str!("../include/abtf.h");
        assert!(header.contains(&format!("#define ABTF_ABI_VERSION {ABTF_ABI_VERSION}\n")));
        assert_eq!(abtf_abi_version(), 1);
    }

    #[test]
    fn default_limits_match_the_readers() {
        let mut l = AbtfLimits::default();
        assert_eq!(unsafe { abtf_default_limits(&mut l) }, AbtfStatus::Ok);
        assert_eq!(Limits::from(l), Limits::default());
    }
}
