//! The capture rig: 20 high-power LEDs on a quarter arc and a rotary table, driven over a serial line
//! by the protocol in `capture/PROTOCOL.md`.
//!
//! - [`frame`]: lines, sigils, CRC-8, resynchronisation.
//! - [`command`]: commands, replies and events as text.
//! - [`client`]: the host side ([`Rig`]): timeouts, retries, duplicate suppression, homing before
//!   moves, heartbeat, LEDs off on every exit path.
//! - [`safety`]: the duty-cycle rule and the Ctrl-C hook.
//! - [`emulator`] on a [`pty`], with [`faults`]: the controller firmware in software, with its true state.

pub mod client;
pub mod command;
// The emulator runs on a pseudo-terminal: Unix only (the Windows CLI talks to real rigs).
#[cfg(unix)]
pub mod emulator;
pub mod error;
pub mod faults;
pub mod frame;
#[cfg(unix)]
pub mod pty;
pub mod safety;

pub use client::{Identity, Rig, RigOptions, RigStats, Status};
#[cfg(unix)]
pub use emulator::{spawn_pty, EmulatorConfig, EmulatorHandle, RigTruth};
pub use error::RigError;
pub use faults::Faults;

/// The protocol version this crate speaks (IDENTIFY's `proto=`).
pub const PROTOCOL_VERSION: u32 = 2;
