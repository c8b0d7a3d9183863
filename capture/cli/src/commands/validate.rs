//! `abtf validate`: its arguments and its run.
//!
//! Read every layer and mip and check every checksum; exit 1 naming the first bad part.

use crate::validate;
use abtf_capture::error::Result;
use abtf_capture::outln;
use std::path::PathBuf;

/// Read every layer and mip and check every checksum; exit 1 naming the first bad part.
#[derive(clap::Args)]
pub struct Args {
    pub file: PathBuf,
}

/// Runs `abtf validate`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args { file } = args;
    outln!("{}", validate::validate(&file, quiet)?.summary());
    Ok(())
}
