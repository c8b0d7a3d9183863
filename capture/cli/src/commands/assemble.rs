//! `abtf assemble`: its arguments and its run.
//!
//! Build an .abtf file from captured images listed in a FRAMES.csv manifest.

use crate::assemble::{assemble, AssembleOptions, InputColor};
use abtf_capture::args::*;
use abtf_capture::error::Result;
use abtf_capture::note;
use std::path::PathBuf;

/// Build an .abtf file from captured images listed in a FRAMES.csv manifest.
#[derive(clap::Args)]
pub struct Args {
    /// The manifest: header `path,theta_deg,phi_deg`, one row per image, paths relative to its folder.
    #[arg(long)]
    pub manifest: PathBuf,
    /// The .abtf file to write (written to a temporary name and renamed when complete).
    #[arg(long)]
    pub out: PathBuf,
    /// How 8-bit images are encoded (16-bit and float images are always read as linear).
    #[arg(long, value_enum, default_value_t = Color::Srgb)]
    pub color: Color,
    /// Texel format stored in the file.
    #[arg(long, value_enum, default_value_t = Texel::Rgba8Srgb)]
    pub texel: Texel,
    #[command(flatten)]
    pub storage: LayerStorage,
    /// Crop every image to X,Y,W,H pixels (X,Y = top-left corner, row 0 at the image's top).
    #[arg(long, value_name = "X,Y,W,H")]
    pub roi: Option<Roi>,
    /// Physical size of the (cropped) sample in millimetres [default: 100 mm wide, height by aspect].
    #[arg(long, value_name = "W,H")]
    pub size_mm: Option<SizeMm>,
    /// Sample name stored in the metadata [default: the output file's stem].
    #[arg(long)]
    pub name: Option<String>,
    /// Capture date (ISO 8601) stored in the metadata [default: none].
    #[arg(long)]
    pub capture_date: Option<String>,
}

/// Runs `abtf assemble`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        manifest,
        out,
        color,
        texel,
        storage:
            LayerStorage {
                quality,
                mips,
                compress,
            },
        roi,
        size_mm,
        name,
        capture_date,
    } = args;
    let (texel_format, block) = texel.storage();
    let done = assemble(&AssembleOptions {
        manifest,
        out: out.clone(),
        color: match color {
            Color::Srgb => InputColor::Srgb,
            Color::Linear => InputColor::Linear,
        },
        texel_format,
        block,
        block_quality: quality.block(),
        mips,
        compression: compress.into(),
        roi,
        size_mm,
        name,
        capture_date,
        quiet,
    })?;
    if !quiet {
        note!(
            "wrote {}: {}×{}, {} layers",
            out.display(),
            done.width,
            done.height,
            done.layers
        );
    }
    Ok(())
}
