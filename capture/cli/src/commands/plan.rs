//! `abtf plan`: its arguments and its run.
//!
//! Which layers a scene can ever read (a superset), the remap a compacted upload needs, and the
//! shader keywords it needs.

use abtf_capture::args::*;
use abtf_capture::error::Result;
use abtf_capture::output::print_report;
use std::path::PathBuf;

/// Which layers a scene can ever read (a superset), the remap a compacted upload needs, and the
/// shader keywords it needs.
#[derive(clap::Args)]
pub struct Args {
    pub file: PathBuf,
    /// The lights: key:theta=30,phi=45[,cone=5], orbit:theta=40[,cone=2], hemisphere,
    /// world:x=..,y=..,z=..[,cone=..]; several separated by `;` (angles in degrees).
    #[arg(long, value_name = "SPEC")]
    pub scene: String,
    /// The interpolation the scene draws with.
    #[arg(long, value_enum, default_value_t = Mode::Bilinear)]
    pub mode: Mode,
    /// How far (degrees) surface orientations stray from the nominal frame.
    #[arg(long, default_value_t = 0.0, value_name = "DEG")]
    pub normal_cone: f64,
    /// The scene does not need anisotropy: every light is looked up at the first azimuth.
    #[arg(long)]
    pub isotropic: bool,
    /// Views stay along the normal: no observer fall-off keyword.
    #[arg(long)]
    pub no_falloff: bool,
    /// Print one JSON object (layers, remap, keywords, bytes) instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `abtf plan`; `quiet`: no progress bars.
pub fn run(args: Args, _quiet: bool) -> Result<()> {
    let Args {
        file,
        scene,
        mode,
        normal_cone,
        isotropic,
        no_falloff,
        json,
    } = args;
    let opts = crate::plan::PlanOptions {
        scene,
        interpolation: mode.interpolation(),
        normal_cone_deg: normal_cone,
        isotropic,
        no_falloff,
    };
    let report = crate::plan::plan(&file, &opts)?;
    print_report(&report, json, |r| r.to_text())
}
