//! Errors, split by blame: the file is wrong (`Format`, `Checksum`, `Unsupported`), the caller is wrong
//! (`InvalidArgument`), a limit was hit (`Limit`), or the system failed (`Io`, `OutOfMemory`).

use std::io;

/// Every error this crate returns. Messages name the part of the file or the argument at fault.
///
/// Deliberately exhaustive (not `#[non_exhaustive]`): the C ABI crate maps every kind to an
/// `AbtfStatus` with a `match` that has no catch-all, so a new kind fails to compile there until it
/// has a status.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading or writing a file failed; `context` says which file and what we were doing. The I/O
    /// error is part of the message (and deliberately not a separate `source()`, so printing a cause
    /// chain does not repeat it).
    #[error("{context}: {cause}")]
    Io { context: String, cause: io::Error },
    /// The file breaks the format (bad magic, truncated, offsets out of range, overlapping parts, ...).
    #[error("invalid ABTF file: {0}")]
    Format(String),
    /// A stored checksum does not match; the string names the part ("layer 12 mip 0", "header").
    #[error("checksum mismatch in {0}")]
    Checksum(String),
    /// The file uses a version, texel format, compression or required chunk this reader does not know.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A size in the file exceeds a configured [`crate::Limits`] value.
    #[error("limit exceeded: {0}")]
    Limit(String),
    /// The caller passed something unusable (out-of-range layer, short buffer, NaN direction, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// An allocation the caller asked for could not be made.
    #[error("out of memory: {0}")]
    OutOfMemory(String),
}

/// Shorthand used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error while doing `context` (which names the file and the step).
    pub fn io(context: impl Into<String>, source: io::Error) -> Self {
        Error::Io {
            context: context.into(),
            cause: source,
        }
    }

    pub(crate) fn format(msg: impl Into<String>) -> Self {
        Error::Format(msg.into())
    }

    pub(crate) fn invalid(msg: impl Into<String>) -> Self {
        Error::InvalidArgument(msg.into())
    }
}
