//! `abtf convert`: its arguments and its run.
//!
//! Write a material in another representation: raw layers (rgba8-srgb, rgba8, rgba16f), BC7 / BC6H blocks (bc7, bc7-srgb, bc6h) or a PCA
//! with K basis functions and f16 or 8-bit coefficients (pca4-f16 … pca16-u8).

use crate::convert;
use abtf::Compression;
use abtf_capture::args::*;
use abtf_capture::error::Result;
use abtf_capture::note;
use std::path::PathBuf;

/// Write a material in another representation: raw layers (rgba8-srgb, rgba8, rgba16f), BC7 / BC6H blocks (bc7, bc7-srgb, bc6h) or a PCA
/// with K basis functions and f16 or 8-bit coefficients (pca4-f16 … pca16-u8).
#[derive(clap::Args)]
pub struct Args {
    /// The .abtf file to read.
    pub input: PathBuf,
    /// The .abtf file to write (written to a temporary name and renamed when complete).
    pub output: PathBuf,
    /// rgba8-srgb | rgba8 | rgba16f | bc7 | bc7-srgb | bc6h | pcaK-f16 | pcaK-u8 (K = 4, 8, 12,
    /// 16, … 64).
    #[arg(long)]
    pub representation: String,
    /// How hard the BC7 / BC6H encoder searches (to bc7 | bc7-srgb | bc6h).
    #[arg(long, value_enum, default_value_t = Quality::Default)]
    pub quality: Quality,
    /// Compression of each blob [default: none].
    #[arg(long, value_enum)]
    pub compress: Option<Compress>,
}

/// Runs `abtf convert`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        input,
        output,
        representation,
        quality,
        compress,
    } = args;
    let c = compress.map(Compression::from);
    let summary = convert::run(&input, &output, &representation, quality.block(), c)?;
    if !quiet {
        note!("{summary}");
    }
    Ok(())
}
