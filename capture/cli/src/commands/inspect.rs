//! `abtf inspect`: its arguments and its run.
//!
//! Print what a file holds: size, texel format, grid, layers, compression, metadata.

use crate::inspect;
use abtf_capture::error::Result;
use abtf_capture::output::print_report;
use std::path::PathBuf;

/// Print what a file holds: size, texel format, grid, layers, compression, metadata.
#[derive(clap::Args)]
pub struct Args {
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `abtf inspect`; `quiet`: no progress bars.
pub fn run(args: Args, _quiet: bool) -> Result<()> {
    let Args { file, json } = args;
    let report = inspect::inspect(&file)?;
    print_report(&report, json, |r| r.to_text())
}
