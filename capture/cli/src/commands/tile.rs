//! `abtf tile`: its arguments and its run.
//!
//! Make a material cover a large surface: `--method wrap` joins its opposite borders by a
//! minimum-error cut over an overlap band; `--method wang` builds 16 Wang tiles (a 4 × 4 atlas the
//! renderer lays out without repeats). Cuts are chosen on features spanning the layers; every
//! texel is a copy of a measured texel. Raw, BC and PCA files (a PCA keeps its basis).

use crate::tile;
use abtf_capture::args::*;
use abtf_capture::error::Result;
use abtf_capture::{note, outln, CliError};
use std::path::PathBuf;

/// Make a material cover a large surface: `--method wrap` joins its opposite borders by a
/// minimum-error cut over an overlap band; `--method wang` builds 16 Wang tiles (a 4 × 4 atlas the
/// renderer lays out without repeats). Cuts are chosen on features spanning the layers; every
/// texel is a copy of a measured texel. Raw, BC and PCA files (a PCA keeps its basis).
#[derive(clap::Args)]
pub struct Args {
    /// The .abtf file to read.
    pub input: PathBuf,
    /// The tile to write (written to a temporary name and renamed when complete).
    #[arg(long)]
    pub out: PathBuf,
    /// How to tile: wrap (a seamlessly wrapping tile, the band smaller per axis) or wang (16 Wang
    /// tiles, two edge colours per axis, in a 4 × 4 atlas).
    #[arg(long, value_enum, default_value_t = TileMethod::Wrap)]
    pub method: TileMethod,
    /// wrap: the overlap band in texels [default: chosen between ½ and 2 × ⅛ of the smaller side, at
    /// least 2, for borders that look like the inside].
    #[arg(long)]
    pub band: Option<u32>,
    /// wang: the tile side in texels, even [default: half the smaller side, a multiple of 8].
    #[arg(long)]
    pub tile: Option<u32>,
    /// wang: the number of tiles; 16 (every edge-colour combination of two colours per axis).
    #[arg(long, default_value_t = 16)]
    pub tiles: u32,
    /// wang: the seed of the region search and of the measured layout.
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Print one JSON object (sizes, seam visibility and repetition before and after) instead of
    /// text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `abtf tile`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        input,
        out,
        method,
        band,
        tile: tile_texels,
        tiles,
        seed,
        json,
    } = args;
    let report = match method {
        TileMethod::Wrap => {
            if tile_texels.is_some() {
                return Err(CliError::msg(
                    "--tile is the Wang tile side; --method wrap takes --band",
                ));
            }
            tile::wrap(&input, &out, band, quiet || json)?
        }
        TileMethod::Wang => {
            if band.is_some() {
                return Err(CliError::msg(
                    "--band is the wrap overlap; --method wang takes --tile (the tile side)",
                ));
            }
            if tiles != 16 {
                return Err(CliError::msg(format!(
                    "--tiles {tiles}: this version builds the complete set of 16 Wang tiles \
                     (two edge colours per axis); the 8-tile stochastic subset is not built"
                )));
            }
            tile::wang(&input, &out, tile_texels, seed, quiet || json)?
        }
    };
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&report).expect("the report serialises")
        );
    } else if !quiet {
        note!("{}", report.to_text());
    }
    Ok(())
}
