//! The capture commands of the `abtf` command line (espflash style: each a module owning its
//! arguments and its run). The command line (abtf-cli) flattens [`Command`] into its own list, so
//! a command joins the `abtf` binary exactly where this crate is built with what it needs:
//! `calibrate`, `process` and `simulate` with the feature `registration` (OpenCV), the rig emulator
//! on Unix (a pseudo-terminal).

use crate::error::Result;

#[cfg(feature = "registration")]
pub mod calibrate;
#[cfg(feature = "registration")]
pub mod process;
#[cfg(unix)]
pub mod rig_emulator;
pub mod scan;
#[cfg(all(unix, feature = "registration"))]
pub mod simulate;
pub mod synthesize;

/// The capture commands.
#[derive(clap::Subcommand)]
pub enum Command {
    #[cfg(feature = "registration")]
    /// Measure the rig from a session of a target and write calibration.json for `abtf process
    /// --calibration`: the rotation centre from a calibration target (a flat, matte, high-contrast
    /// pattern), the camera's colour correction from a colour target (the ColorChecker Classic).
    Calibrate(calibrate::Args),
    #[cfg(feature = "registration")]
    /// Register, correct and crop a raw session folder (capture/SESSION.md) into an .abtf file.
    Process(process::Args),
    /// Drive a rig over a serial port and journal every frame to a session folder (resumable).
    Scan(scan::Args),
    #[cfg(all(unix, feature = "registration"))]
    /// Run the real scan against the rig emulator and the simulated camera; write the session plus
    /// DIR/truth.abtf and DIR/truth.json.
    Simulate(simulate::Args),
    #[cfg(unix)]
    /// Run the rig emulator on a pseudo-terminal and print its port, until Ctrl-C (Unix only).
    RigEmulator(rig_emulator::Args),
    /// Write a synthetic anisotropic sample as DIR/frames/*.png plus DIR/frames.csv.
    Synthesize(synthesize::Args),
}

/// Runs one capture command; `quiet`: no progress bars.
pub fn run(command: Command, quiet: bool) -> Result<()> {
    match command {
        #[cfg(feature = "registration")]
        Command::Calibrate(args) => calibrate::run(args, quiet),
        #[cfg(feature = "registration")]
        Command::Process(args) => process::run(args, quiet),
        Command::Scan(args) => scan::run(args, quiet),
        #[cfg(all(unix, feature = "registration"))]
        Command::Simulate(args) => simulate::run(args, quiet),
        #[cfg(unix)]
        Command::RigEmulator(args) => rig_emulator::run(args, quiet),
        Command::Synthesize(args) => synthesize::run(args, quiet),
    }
}
