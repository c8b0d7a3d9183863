//! The CLI's error: a message that tells the user what went wrong and what to do, with the cause chain
//! (an I/O error, an `abtf::Error`, an image decoder's error) kept underneath for `main` to print.

use std::fmt;

/// Boxed cause of an error.
pub type Cause = Box<dyn std::error::Error + Send + Sync + 'static>;

/// A user-facing error: `message` names the problem (and the row, layer or flag at fault).
#[derive(Debug)]
pub struct CliError {
    message: String,
    source: Option<Cause>,
}

/// Shorthand for results in this crate.
pub type Result<T, E = CliError> = std::result::Result<T, E>;

impl CliError {
    /// An error with no underlying cause.
    pub fn msg(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            source: None,
        }
    }

    /// An error caused by `source`.
    pub fn with_source(message: impl Into<String>, source: impl Into<Cause>) -> Self {
        CliError {
            message: message.into(),
            source: Some(source.into()),
        }
    }

    /// The message and every cause, joined by ": ", each said once: a cause whose text the previous
    /// message already ends with (abtf's I/O errors print their source themselves) is not repeated, and
    /// one that starts with the previous message (`cannot open x` over abtf's `cannot open x: No such
    /// file or directory`) replaces it.
    pub fn chain(&self) -> String {
        let mut out = self.message.clone();
        let mut cur: Option<&(dyn std::error::Error + 'static)> =
            self.source.as_deref().map(|e| e as _);
        let mut last = self.message.clone();
        while let Some(e) = cur {
            let text = e.to_string();
            if last.ends_with(&text) {
                // Already said.
            } else if text.starts_with(&last) && out.ends_with(&last) {
                out.truncate(out.len() - last.len());
                out.push_str(&text);
            } else {
                out.push_str(": ");
                out.push_str(&text);
            }
            last = text;
            cur = e.source();
        }
        out
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source.as_deref().map(|e| e as _)
    }
}

/// The sample model's errors already name the file or the flag: said as they are, the cause kept.
impl From<abtf_model::Error> for CliError {
    fn from(e: abtf_model::Error) -> Self {
        CliError::with_source(e.to_string(), e)
    }
}

/// Adds a message in front of any error, like `anyhow::Context`.
pub trait Context<T> {
    /// Wraps the error with `message`.
    fn context(self, message: impl Into<String>) -> Result<T>;
    /// Wraps the error with a message built only on failure.
    fn with_context<F: FnOnce() -> String>(self, f: F) -> Result<T>;
}

impl<T, E: Into<Cause>> Context<T> for std::result::Result<T, E> {
    fn context(self, message: impl Into<String>) -> Result<T> {
        self.map_err(|e| CliError::with_source(message, e))
    }

    fn with_context<F: FnOnce() -> String>(self, f: F) -> Result<T> {
        self.map_err(|e| CliError::with_source(f(), e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_names_every_cause_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = CliError::with_source("row 3: cannot read a.png", io);
        assert_eq!(e.chain(), "row 3: cannot read a.png: no such file");
        let inner = CliError::with_source("cannot open x: gone", std::io::Error::other("gone"));
        assert_eq!(inner.chain(), "cannot open x: gone");
        // The cause repeats the message and adds to it: said once (issue 24: `abtf inspect missing.abtf`
        // printed "cannot open missing.abtf: cannot open missing.abtf: No such file or directory").
        let abtf_error = CliError::with_source(
            "cannot open missing.abtf",
            std::io::Error::other("no such file"),
        );
        let outer = CliError::with_source("cannot open missing.abtf", abtf_error);
        assert_eq!(outer.chain(), "cannot open missing.abtf: no such file");
    }
}
