//! Errors of the GPU path. A job keeps its error to report it again on every progress call, so the
//! error is `Clone` and carries its blame ([`GpuErrorKind`]) instead of the file error itself.

use ash::vk;

/// What went wrong, by blame; the C ABI maps each kind onto an `AbtfStatus`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GpuErrorKind {
    /// The driver failed: out of device or host memory, device lost, ... (ABTF_STATUS_GPU).
    Gpu,
    /// The caller asked for something unusable (ABTF_STATUS_INVALID_ARGUMENT).
    InvalidArgument,
    /// The device or build cannot do it (ABTF_STATUS_UNSUPPORTED).
    Unsupported,
    /// Reading the file failed (ABTF_STATUS_IO).
    Io,
    /// The file is malformed (ABTF_STATUS_FORMAT).
    Format,
    /// A stored checksum did not match (ABTF_STATUS_CHECKSUM).
    Checksum,
    /// A limit was exceeded (ABTF_STATUS_LIMIT).
    Limit,
    /// A host allocation failed (ABTF_STATUS_OUT_OF_MEMORY).
    OutOfMemory,
}

/// An error of the GPU path: its blame and a message that names the object and the Vulkan result.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct GpuError {
    pub kind: GpuErrorKind,
    pub message: String,
}

impl GpuError {
    pub fn new(kind: GpuErrorKind, message: impl Into<String>) -> Self {
        GpuError {
            kind,
            message: message.into(),
        }
    }

    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(GpuErrorKind::InvalidArgument, message)
    }

    pub fn unsupported(message: impl Into<String>) -> Self {
        Self::new(GpuErrorKind::Unsupported, message)
    }

    /// A failed Vulkan call: `what` says what we were doing ("allocating 3072 MiB for array 0").
    pub fn vk(what: impl std::fmt::Display, r: vk::Result) -> Self {
        let hint = match r {
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => {
                " (the GPU has no room: lower the staging cap, split the material over more arrays, or \
                 use a smaller mip range)"
            }
            vk::Result::ERROR_OUT_OF_HOST_MEMORY => " (the driver ran out of host memory)",
            vk::Result::ERROR_DEVICE_LOST => " (the device was lost)",
            _ => "",
        };
        Self::new(GpuErrorKind::Gpu, format!("{what}: VK_{r:?}{hint}"))
    }
}

impl From<abtf_core::Error> for GpuError {
    fn from(e: abtf_core::Error) -> Self {
        use abtf_core::Error as E;
        let kind = match &e {
            E::Io { .. } => GpuErrorKind::Io,
            E::Format(_) => GpuErrorKind::Format,
            E::Checksum(_) => GpuErrorKind::Checksum,
            E::Unsupported(_) => GpuErrorKind::Unsupported,
            E::Limit(_) => GpuErrorKind::Limit,
            E::InvalidArgument(_) => GpuErrorKind::InvalidArgument,
            E::OutOfMemory(_) => GpuErrorKind::OutOfMemory,
        };
        GpuError::new(kind, e.to_string())
    }
}

/// `Result` with a [`GpuError`].
pub type GpuResult<T> = Result<T, GpuError>;
