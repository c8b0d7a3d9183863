//! `abtf diff`: its arguments and its run.
//!
//! Compare two materials on the same grid: per-node and overall PSNR and max abs error (linear; a
//! PCA through its reconstructed nodes).

use crate::diff;
use abtf_capture::error::Result;
use abtf_capture::output::print_report;
use std::path::PathBuf;

/// Compare two materials on the same grid: per-node and overall PSNR and max abs error (linear; a
/// PCA through its reconstructed nodes).
#[derive(clap::Args)]
pub struct Args {
    pub a: PathBuf,
    pub b: PathBuf,
    /// Write a heatmap of the per-texel RMS error over all layers (black = equal, white ≥ 0.05).
    #[arg(long, value_name = "OUT.png")]
    pub heatmap: Option<PathBuf>,
    /// Print one JSON object (with `psnr_db`, `max_abs`, per-layer figures) instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `abtf diff`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        a,
        b,
        heatmap,
        json,
    } = args;
    let report = diff::diff(&a, &b, heatmap.as_deref(), quiet)?;
    print_report(&report, json, |r| r.to_text())
}
