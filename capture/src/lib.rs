//! The capture library: the rig's protocol client and emulator ([`rig`]), cameras ([`camera`]), scans
//! and their sessions ([`scan`], [`session`]), processing with registration ([`process`],
//! [`register`], [`geometry`]; OpenCV, feature `registration`), calibration ([`calibrate`], [`scale`],
//! [`colour`]), the simulated rig ([`simulate`]) and the capture commands of the `abtf` command line
//! ([`commands`], which abtf-cli flattens into its own). Also the pieces every command shares:
//! [`error`], [`output`] (atomic outputs, stdout that survives a closed pipe), [`progress`], [`args`].

/// A line for the user on stderr, like `eprintln!` but without its panic when stderr cannot be
/// written (`abtf … 2>&1 | head -c1` closes it): there is nobody left to tell, so the line is dropped.
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($t)*);
    }};
}

pub mod args;
#[cfg(feature = "registration")]
pub mod calibrate;
pub mod camera;
pub mod colour;
pub mod commands;
pub mod error;
#[cfg(feature = "registration")]
pub mod geometry;
pub mod output;
#[cfg(feature = "registration")]
pub mod process;
pub mod progress;
#[cfg(feature = "registration")]
pub mod register;
pub mod rig;
pub mod scale;
pub mod scan;
pub mod session;
// The simulated rig runs the emulator on a pseudo-terminal: Unix only. (Its command, which also
// processes the session, needs `registration` too: commands/mod.rs.)
#[cfg(unix)]
pub mod simulate;
pub mod synthesize;

pub use error::{CliError, Result};
// The sample model's parts that the commands and tests reach through this crate.
pub use abtf_model::{font, target};
