//! The capture rig: the protocol and the host client are the `abtf-rig` crate (capture/rig), re-exported
//! here under their old paths; this module adds the controller firmware in software.
//!
//! - [`frame`], [`command`], [`client`], [`safety`], [`error`]: `abtf_rig`'s (capture/PROTOCOL.md).
//! - [`emulator`] on a [`pty`], with [`faults`]: the controller firmware in software, with its true state.

pub use abtf_rig::{client, command, error, frame, safety, PROTOCOL_VERSION};
// The emulator runs on a pseudo-terminal: Unix only (the Windows CLI talks to real rigs).
#[cfg(unix)]
pub mod emulator;
pub mod faults;
#[cfg(unix)]
pub mod pty;

pub use abtf_rig::{Identity, Rig, RigError, RigOptions, RigStats, Status};
#[cfg(unix)]
pub use emulator::{spawn_pty, EmulatorConfig, EmulatorHandle, RigTruth};
pub use faults::Faults;
