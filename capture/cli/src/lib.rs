//! The `abtf` command line as a library (espflash style): each command a module owning its
//! arguments and its run ([`commands`]), over the modules that do the work — so tests, the report
//! and `cargo xtask demo` call the same code the binary does. `main.rs` only parses and dispatches.
//!
//! The file commands are here and pure Rust; the capture commands (scan, simulate, process,
//! calibrate, the rig emulator, synthesize) are abtf-capture's, flattened into the same list where
//! that crate is built with their system libraries.

pub mod assemble;
pub mod commands;
pub mod contact_sheet;
pub mod convert;
pub mod diff;
pub mod fit;
pub mod gltf;
pub mod inspect;
pub mod manifest;
pub mod plan;
pub mod render;
pub mod sphere;
pub mod tile;
pub mod validate;
pub mod view;

pub use abtf_capture::{CliError, Result};
