//! `abtf contact-sheet`: its arguments and its run.
//!
//! Every layer as a labelled thumbnail on one picture (rows = θ rings, columns = φ, pole first).

use crate::contact_sheet;
use abtf_capture::error::Result;
use std::path::PathBuf;

/// Every layer as a labelled thumbnail on one picture (rows = θ rings, columns = φ, pole first).
#[derive(clap::Args)]
pub struct Args {
    pub file: PathBuf,
    /// The PNG to write (sRGB, 8-bit).
    #[arg(long)]
    pub out: PathBuf,
    /// Thumbnail width in pixels (height by aspect).
    #[arg(long, default_value_t = 96)]
    pub thumb: u32,
}

/// Runs `abtf contact-sheet`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args { file, out, thumb } = args;
    contact_sheet::contact_sheet(&file, &out, thumb, quiet)?;
    Ok(())
}
