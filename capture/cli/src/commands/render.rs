//! `abtf render`: its arguments and its run.
//!
//! Render a preview through the CPU reference evaluation.

use crate::render::{render, RenderOptions, Shape};
use abtf_capture::args::*;
use abtf_capture::error::Result;
use std::path::PathBuf;

/// Render a preview through the CPU reference evaluation.
#[derive(clap::Args)]
pub struct Args {
    pub file: PathBuf,
    /// Light direction THETA,PHI in degrees (plane: tangent frame; sphere: camera frame).
    #[arg(long, value_name = "THETA,PHI")]
    pub light: AnglePair,
    /// View direction THETA,PHI in degrees in the tangent frame (plane only).
    #[arg(long, value_name = "THETA,PHI", default_value = "0,0")]
    pub view: AnglePair,
    #[arg(long, value_enum, default_value_t = ShapeArg::Plane)]
    pub shape: ShapeArg,
    /// Picture width in pixels (a plane's height follows the sample's aspect; a sphere is square).
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Interpolation between measured light directions.
    #[arg(long, value_enum, default_value_t = Mode::Bilinear)]
    pub mode: Mode,
    /// Multiplies linear values before sRGB encoding.
    #[arg(long, default_value_t = 1.0)]
    pub exposure: f32,
    /// Add environment light from a sky of constant radiance R,G,B (linear), through the
    /// material's spherical-harmonics projection (what Unity's ABTF_SH_AMBIENT draws).
    #[arg(long, value_name = "R,G,B")]
    pub sky: Option<SkyRgb>,
    /// Draw an N × N surface of tiles (plane) or N tiles around the equator (sphere) [default:
    /// the plane shows the material once, the sphere 4 tiles]. A Wang atlas (abtf tile --method
    /// wang) is laid out tile by tile without repeats; other materials repeat.
    #[arg(long, value_name = "N")]
    pub tiles: Option<u32>,
    /// Stochastic hex tiling of a repeating material (Mikkelsen 2022; the ABTF_TILING_HEX keyword):
    /// every hex cell offsets the material by its own amount, blended, the same for every layer.
    #[arg(long)]
    pub stochastic: bool,
    /// The seed of the Wang layout or of the hex offsets (AbtfSurface's tiling seed).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// FILE is an `abtf fit` folder: render the fitted analytic material from its maps (the glTF
    /// model, what a glTF viewer draws) instead of a measured one.
    #[arg(long)]
    pub fit: bool,
    /// The PNG to write (sRGB, 8-bit).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `abtf render`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        file,
        light,
        view,
        shape,
        size,
        mode,
        exposure,
        sky,
        tiles,
        stochastic,
        seed,
        fit,
        out,
    } = args;
    render(&RenderOptions {
        tiles,
        stochastic,
        seed,
        input: file,
        out,
        light,
        view,
        shape: match shape {
            ShapeArg::Plane => Shape::Plane,
            ShapeArg::Sphere => Shape::Sphere,
        },
        size,
        mode: mode.interpolation(),
        exposure,
        sky: sky.map(|s| s.0),
        fit,
        quiet,
    })?;
    Ok(())
}
