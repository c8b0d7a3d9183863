//! The boundary every exported function runs inside: the status codes, the panic boundary (a panic
//! becomes [`AbtfStatus::Panic`] and never unwinds into C), the thread-local last-error message and
//! the checks on what C passes in (NULL pointers, strings, 3-vectors).

use abtf_core::error::Error;
use std::cell::RefCell;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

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

// ---------------------------------------------------------------------------------------------------
// The boundary: panics, NULL checks, the last error message.

/// A failed call: the status to return and the message to store.
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) status: AbtfStatus,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: AbtfStatus, message: impl Into<String>) -> Self {
        Failure {
            status,
            message: message.into(),
        }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Failure::new(AbtfStatus::InvalidArgument, message)
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::new(AbtfStatus::from(&e), e.to_string())
    }
}

pub(crate) type FfiResult<T = ()> = Result<T, Failure>;

thread_local! {
    /// The message of the most recent failure on this thread (not cleared by a success).
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

pub(crate) fn set_last_error(function: &str, message: &str) {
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
pub(crate) fn non_null<P: NullCheck>(p: P, name: &str) -> FfiResult<P> {
    if p.is_null_ptr() {
        Err(Failure::new(
            AbtfStatus::NullArgument,
            format!("{name} is NULL"),
        ))
    } else {
        Ok(p)
    }
}

pub(crate) trait NullCheck: Copy {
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

/// Reads a 3-vector from C.
///
/// # Safety
/// `p` is NULL or points at 3 readable floats.
pub(crate) unsafe fn vec3(p: *const f32, name: &str) -> FfiResult<[f32; 3]> {
    let p = non_null(p, name)?;
    // SAFETY: non-NULL and 3 readable floats by contract. Unaligned: a C caller may pass a pointer
    // into packed data, and the copy costs nothing.
    Ok(unsafe { std::ptr::read_unaligned(p.cast::<[f32; 3]>()) })
}

/// A path from C: NUL-terminated UTF-8.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub(crate) unsafe fn path_arg<'a>(p: *const c_char, name: &str) -> FfiResult<&'a str> {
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
pub(crate) unsafe fn copy_c_string(text: &str, buf: *mut c_char, buf_len: usize) -> usize {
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

/// Copies this thread's most recent error message (set by every failing call, not cleared by a
/// success) into `buf` as NUL-terminated UTF-8, truncated to at most `buf_len − 1` bytes at a character
/// boundary. Returns the full message length in bytes without the NUL (0 when there is none), so a
/// return value ≥ `buf_len` means it was truncated. `buf` may be NULL when `buf_len` is 0.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::ptr::null_mut;

    pub(crate) fn last_error() -> String {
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
}
