//! Running child processes with the command line echoed and a clear error when they fail.

use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

/// When this xtask started (the first call of [`step`] or [`started`]).
static START: OnceLock<Instant> = OnceLock::new();

/// Marks the start of the xtask run, so that every [`step`] says how long the run has taken so far.
/// The features every workspace build of the README's commands uses (tests, clippy, the report's and
/// Wine check's test builds), so they share one build: the `abtf` command line with the capture
/// commands that need OpenCV and Aravis (abtf-cli's default build is pure Rust and has neither).
pub const WORKSPACE_FEATURES: [&str; 2] = ["--features", "abtf-cli/registration,abtf-cli/aravis"];

pub fn started() {
    START.get_or_init(Instant::now);
}

/// Prints a step's banner with the time since the run started (progress only: nothing depends on it).
pub fn step(task: &str, what: &str) {
    let secs = START.get_or_init(Instant::now).elapsed().as_secs();
    eprintln!(
        "\n===== xtask {task}: {what} ===== ({} min {:02} s)",
        secs / 60,
        secs % 60
    );
}

/// Runs `cmd`, echoing it; an error names the command and its exit status.
pub fn status(cmd: &mut Command) -> Result<(), String> {
    let shown = format!("{cmd:?}").replace('"', "");
    eprintln!("xtask: $ {shown}");
    let st = cmd
        .status()
        .map_err(|e| format!("cannot start `{shown}`: {e}"))?;
    if st.success() {
        Ok(())
    } else {
        Err(format!("`{shown}` failed ({st})"))
    }
}

/// A `cargo` command with the same toolchain that runs xtask.
pub fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}
