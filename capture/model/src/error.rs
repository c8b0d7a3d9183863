//! What can go wrong in building a sample: a photograph that cannot be read, or a parameter outside
//! its range. Messages name the file or the flag (the CLI prints them as they are).

use std::path::PathBuf;

/// An error of the sample model.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The sample photograph could not be opened or decoded.
    #[error("cannot read the sample photograph {}", path.display())]
    Photo {
        path: PathBuf,
        #[source]
        cause: image::ImageError,
    },
    /// A parameter (a size, a relief height) is outside its range; the message says which and why.
    #[error("{0}")]
    Invalid(String),
}

/// Results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
