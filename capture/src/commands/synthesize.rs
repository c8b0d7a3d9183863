//! `abtf synthesize`: its arguments and its run.
//!
//! Write a synthetic anisotropic sample as DIR/frames/*.png plus DIR/frames.csv.

use crate::args::*;
use crate::error::Result;
use crate::synthesize::{synthesize, FrameFormat, Patch, SynthesizeOptions};
use std::path::PathBuf;

/// Write a synthetic anisotropic sample as DIR/frames/*.png plus DIR/frames.csv.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Frame width and height in pixels.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Number of θ rings, at (i + 0.5) · 90 / N degrees.
    #[arg(long, default_value_t = 8)]
    pub thetas: u32,
    /// Number of φ azimuths, at i · 360 / N degrees.
    #[arg(long, default_value_t = 12)]
    pub phis: u32,
    #[arg(long, value_enum, default_value_t = Format::Png16)]
    pub format: Format,
    /// One patch kind over the whole sample instead of the 2 × 2 board.
    #[arg(long, value_enum)]
    pub patch: Option<Patch>,
}

/// Runs `abtf synthesize`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        out,
        size,
        thetas,
        phis,
        format,
        patch,
    } = args;
    let manifest = synthesize(&SynthesizeOptions {
        out,
        size,
        thetas,
        phis,
        patch,
        format: match format {
            Format::Png8 => FrameFormat::Png8,
            Format::Png16 => FrameFormat::Png16,
        },
        quiet,
    })?;
    if !quiet {
        note!("wrote {}", manifest.display());
    }
    Ok(())
}
