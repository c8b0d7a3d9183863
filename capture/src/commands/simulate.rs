//! `abtf simulate`: its arguments and its run.
//!
//! Run the real scan against the rig emulator and the simulated camera; write the session plus
//! DIR/truth.abtf and DIR/truth.json.

use super::ScanHooks;
use crate::args::*;
use crate::error::Result;
use crate::CliError;
use std::path::PathBuf;

/// Run the real scan against the rig emulator and the simulated camera; write the session plus
/// DIR/truth.abtf and DIR/truth.json.
#[derive(clap::Args)]
pub struct Args {
    /// The session folder; the same command on the same folder resumes.
    #[arg(long)]
    pub session: PathBuf,
    /// Table angles, equally spaced from 0°.
    #[arg(long, default_value_t = 12)]
    pub rotations: u32,
    /// Use this many LEDs spread along the 20-LED arc [default: all].
    #[arg(long)]
    pub leds: Option<u32>,
    /// Frame side in pixels.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Comma list of noise, dark, vignetting, led-variation, saturation, ambient, backlash,
    /// camera-colour (or camera-colour=SENSOR, e.g. nikon-d5100), led-colour (or none).
    #[arg(long, default_value = "none")]
    pub effects: String,
    /// The rotation centre's offset from the image centre, pixels.
    #[arg(
        long,
        value_name = "DX,DY",
        default_value = "0,0",
        allow_hyphen_values = true
    )]
    pub centre_offset: String,
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Rig faults, e.g. drop-bytes=0.01,insert-bytes=0.001,flip-bits=0.001,truncate=0.01,corrupt=0.02,
    /// delay-ms=50,disconnect-after=40,stall-at=3,misreport=2,led-fail=7 (capture/PROTOCOL.md §9).
    #[arg(long, default_value = "")]
    pub faults: String,
    /// Camera failures, FRAME:TIMES comma list: scheduled frame FRAME's first TIMES captures time out.
    #[arg(long, default_value = "", value_name = "FRAME:TIMES")]
    pub camera_faults: String,
    /// Region of the 0° frame, X,Y,W,H [default: a centred square of 45 % of the side].
    #[arg(long, value_name = "X,Y,W,H")]
    pub roi: Option<Roi>,
    /// Further exposures of every LED frame after the nominal 20 000 µs: an HDR bracket (µs, comma list).
    #[arg(long, value_delimiter = ',', value_name = "US,US")]
    pub bracket_us: Vec<u32>,
    /// Shoot a white diffuse target (reflectance 0.99) instead of the sample: a flat-field session
    /// for `abtf process --flat DIR`.
    #[arg(long)]
    pub white_target: bool,
    /// Scan this photograph (PNG, JPEG, TIFF; its central square) instead of the built-in sample:
    /// albedo from the photo, a diffuse surface with a faint sheen.
    #[arg(long, value_name = "IMAGE")]
    pub sample: Option<PathBuf>,
    /// Relief: a height field of H texel pitches per unit luminance, so shading turns with the
    /// light as on a real sample (0: flat; 2–6 is like gravel or coarse weave).
    #[arg(long, value_name = "H", default_value_t = 0.0)]
    pub relief: f64,
    /// The light each rotation is registered with: `arc`, the arc's lowest LED (its azimuth turns
    /// with the table, so relief biases registration), or `axis`, a ring light around the lens on
    /// the table's axis (docs/capture.md).
    #[arg(long, value_enum, default_value_t = ReferenceLight::Arc)]
    pub reference_light: ReferenceLight,
    #[command(flatten)]
    pub plate: Plate,
    #[command(flatten)]
    pub view: LiveView,
}

/// Runs `abtf simulate`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    run_with(args, quiet, &ScanHooks::default())
}

/// Runs `abtf simulate` with what the command line adds around it (`--view`). The simulated rig's
/// LEDs are the emulator's: no Ctrl-C handler is needed for them.
pub fn run_with(args: Args, quiet: bool, hooks: &ScanHooks) -> Result<()> {
    let Args {
        session,
        rotations,
        leds,
        size,
        effects,
        centre_offset,
        seed,
        faults,
        roi,
        bracket_us,
        white_target,
        camera_faults,
        sample,
        relief,
        reference_light,
        plate,
        view: _,
    } = args;
    use crate::camera::simulated::Effects;
    use crate::session::ScheduleRoi;
    use crate::simulate::{simulate, SimulateOptions};
    let offset = parse_pair(&centre_offset, "--centre-offset")?;
    let mut o = SimulateOptions::new(&session, rotations);
    o.leds = leds;
    o.size = size;
    o.effects = Effects::parse(&effects)?;
    o.centre_offset = offset;
    o.seed = seed;
    o.faults = faults
        .parse()
        .map_err(|e| CliError::with_source("--faults", e))?;
    o.roi = roi.map(|r| ScheduleRoi {
        x: r.x,
        y: r.y,
        width: r.width,
        height: r.height,
    });
    o.white_target = white_target;
    o.camera_failures = crate::simulate::parse_camera_failures(&camera_faults)?;
    o.sample = sample;
    o.relief = relief;
    o.axis_light = reference_light == ReferenceLight::Axis;
    o.arc_azimuth_deg = plate.arc_azimuth;
    o.calibration_target = plate.calibration_target;
    o.colour_target = plate.colour_target;
    o.chart = crate::colour::chart::ChartSetup {
        turn: crate::colour::chart::Turn::from_degrees(plate.chart_turn)
            .expect("clap allows 0, 90, 180 and 270"),
        missing: plate.missing_patch.map(|n| n as usize - 1),
    };
    o.bracket_us = bracket_us;
    o.quiet = quiet;
    o.observer = hooks.observer.clone();
    let done = simulate(&o)?;
    if !quiet {
        note!(
            "{}: {} frames ({} resumed); truth in {}",
            session.display(),
            done.report.resumed_from + done.report.captured,
            done.report.resumed_from,
            done.truth_abtf.display()
        );
    }
    Ok(())
}
