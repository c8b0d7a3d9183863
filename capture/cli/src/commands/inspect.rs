//! `abtf inspect`: its arguments and its run.
//!
//! Print what a file holds: size, texel format, grid, layers, compression, metadata.

use crate::inspect;
use abtf_capture::error::Result;
use abtf_capture::{out, outln};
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
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&report).expect("the report serialises")
        );
    } else {
        out!("{}", report.to_text());
    }
    Ok(())
}
