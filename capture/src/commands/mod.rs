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

/// What the command line adds around a scan (abtf-cli's `--view`, which this crate cannot serve:
/// the viewer lives in abtf-cli).
#[derive(Clone, Debug, Default)]
pub struct ScanHooks {
    /// Told of every journaled frame.
    pub observer: Option<crate::scan::Observer>,
    /// The caller has installed the process's Ctrl-C handler, and it switches the LEDs off
    /// ([`crate::rig::safety::all_leds_off_everywhere`]): `scan` does not install its own
    /// ([`crate::rig::safety::install_ctrlc_handler`], which would then fail).
    pub ctrlc_handled: bool,
}

impl Command {
    /// The `--view` flags of a command that scans (`scan`, `simulate`), when they ask for the viewer.
    pub fn live_view(&self) -> Option<&crate::args::LiveView> {
        let view = match self {
            Command::Scan(args) => &args.view,
            #[cfg(all(unix, feature = "registration"))]
            Command::Simulate(args) => &args.view,
            _ => return None,
        };
        view.view.then_some(view)
    }

    /// The command's name, as typed.
    pub fn name(&self) -> &'static str {
        match self {
            #[cfg(feature = "registration")]
            Command::Calibrate(_) => "calibrate",
            #[cfg(feature = "registration")]
            Command::Process(_) => "process",
            Command::Scan(_) => "scan",
            #[cfg(all(unix, feature = "registration"))]
            Command::Simulate(_) => "simulate",
            #[cfg(unix)]
            Command::RigEmulator(_) => "rig-emulator",
            Command::Synthesize(_) => "synthesize",
        }
    }
}

/// Runs one capture command; `quiet`: no progress bars.
pub fn run(command: Command, quiet: bool) -> Result<()> {
    run_with(command, quiet, &ScanHooks::default())
}

/// [`run`] with `hooks` around a scan (`scan`, `simulate`; the other commands do not scan and
/// ignore them).
pub fn run_with(command: Command, quiet: bool, hooks: &ScanHooks) -> Result<()> {
    match command {
        #[cfg(feature = "registration")]
        Command::Calibrate(args) => calibrate::run(args, quiet),
        #[cfg(feature = "registration")]
        Command::Process(args) => process::run(args, quiet),
        Command::Scan(args) => scan::run_with(args, quiet, hooks),
        #[cfg(all(unix, feature = "registration"))]
        Command::Simulate(args) => simulate::run_with(args, quiet, hooks),
        #[cfg(unix)]
        Command::RigEmulator(args) => rig_emulator::run(args, quiet),
        Command::Synthesize(args) => synthesize::run(args, quiet),
    }
}
