//! The capture rig's serial protocol (capture/PROTOCOL.md) and its host side: 20 high-power LEDs on a
//! quarter arc and a rotary table, driven over a serial line.
//!
//! - [`frame`]: lines, sigils, CRC-8, resynchronisation.
//! - [`command`]: commands, replies and events as text.
//! - [`client`]: the host side ([`Rig`]): timeouts, retries, duplicate suppression, homing before
//!   moves, heartbeat, LEDs off on every exit path.
//! - [`safety`]: the duty-cycle rule and the Ctrl-C hook.
//!
//! The controller firmware in software (the emulator on a pseudo-terminal, with its faults) is
//! abtf-capture's `rig` module, which re-exports this crate's modules under the same names.

pub mod client;
pub mod command;
pub mod error;
pub mod frame;
pub mod safety;

pub use client::{Identity, Rig, RigOptions, RigStats, Status};
pub use error::RigError;

/// The protocol version this crate speaks (IDENTIFY's `proto=`).
pub const PROTOCOL_VERSION: u32 = 2;
