//! The `abtf` command-line tool as a library: each command is a module with an options struct and a
//! function, so tests and later tools (the rig simulator, `cargo xtask demo`) call the same code the
//! binary does. `main.rs` only parses arguments and dispatches.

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
pub mod assemble;
#[cfg(feature = "registration")]
pub mod calibrate;
pub mod camera;
pub mod colour;
pub mod contact_sheet;
pub mod convert;
pub mod diff;
pub mod error;
#[cfg(feature = "registration")]
pub mod geometry;
pub mod inspect;
pub mod manifest;
pub mod output;
pub mod plan;
#[cfg(feature = "registration")]
pub mod process;
pub mod progress;
#[cfg(feature = "registration")]
pub mod register;
pub mod render;
pub mod rig;
pub mod scale;
pub mod scan;
pub mod session;
// The simulated rig runs the emulator on a pseudo-terminal: Unix only.
#[cfg(unix)]
pub mod simulate;
pub mod synthesize;
pub mod tile;
pub mod validate;

pub use error::{CliError, Result};
// The sample model's parts that the commands and tests reach through this crate.
pub use abtf_model::{font, target};
