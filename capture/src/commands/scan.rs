//! `abtf scan`: its arguments and its run.
//!
//! Drive a rig over a serial port and journal every frame to a session folder (resumable).

use super::ScanHooks;
use crate::args::*;
use crate::error::Result;
use crate::CliError;
use std::path::PathBuf;

/// Drive a rig over a serial port and journal every frame to a session folder (resumable).
#[derive(clap::Args)]
pub struct Args {
    /// The rig controller's serial port (/dev/ttyUSB0, COM3, or the rig emulator's pty).
    #[arg(long)]
    pub port: String,
    /// The camera: aravis:[NAME], opencv:INDEX, opencv:PATH_OR_PIPELINE or folder:DIR.
    #[arg(long)]
    pub camera: String,
    /// Table angles, equally spaced from 0°.
    #[arg(long)]
    pub rotations: u32,
    /// Region of the 0° frame that becomes the material, X,Y,W,H pixels (row 0 at the top).
    #[arg(long, value_name = "X,Y,W,H")]
    pub roi: Roi,
    /// The session folder; the same command on the same folder resumes.
    #[arg(long)]
    pub session: PathBuf,
    /// Use this many LEDs spread along the arc [default: all].
    #[arg(long)]
    pub leds: Option<u32>,
    /// Exposure of every frame, microseconds.
    #[arg(long, default_value_t = 20_000)]
    pub exposure_us: u32,
    /// Further exposures of every LED frame, an HDR bracket merged where highlights clip (µs, comma list).
    #[arg(long, value_delimiter = ',', value_name = "US,US")]
    pub bracket_us: Vec<u32>,
    /// Dark frames taken at the start.
    #[arg(long, default_value_t = 4)]
    pub dark_frames: u32,
    /// Sensor counts per unit reflectance per µs (from a white-target measurement).
    #[arg(long, default_value_t = 1.0)]
    pub counts_per_unit_per_us: f64,
    /// LED intensity, fraction of the maximum.
    #[arg(long, default_value_t = 1.0)]
    pub intensity: f32,
    /// Physical size of the ROI in millimetres [default: 100 mm wide].
    #[arg(long, value_name = "W,H")]
    pub size_mm: Option<SizeMm>,
    /// How far the rig may report the table from where it was sent (its backlash), degrees; further
    /// off, the position is asked again and the scan stops if it is still off.
    #[arg(long, value_name = "DEG", default_value_t = crate::rig::client::POSITION_TOLERANCE_DEG)]
    pub position_tolerance: f64,
    #[command(flatten)]
    pub plate: Plate,
    #[command(flatten)]
    pub view: LiveView,
}

/// Runs `abtf scan`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    run_with(args, quiet, &ScanHooks::default())
}

/// Runs `abtf scan` with what the command line adds around it (`--view`).
pub fn run_with(args: Args, quiet: bool, hooks: &ScanHooks) -> Result<()> {
    let Args {
        port,
        camera,
        rotations,
        roi,
        session,
        leds,
        exposure_us,
        bracket_us,
        dark_frames,
        counts_per_unit_per_us,
        intensity,
        size_mm,
        position_tolerance,
        plate,
        view: _,
    } = args;
    use crate::rig::{safety, Rig, RigOptions};
    use crate::scan::{open_camera, scan, schedule, ScanOptions, ScheduleOptions};
    use crate::session::ScheduleRoi;
    if !hooks.ctrlc_handled {
        safety::install_ctrlc_handler()
            .map_err(|e| CliError::with_source("cannot install the Ctrl-C handler", e))?;
    }
    if !(position_tolerance.is_finite() && position_tolerance > 0.0 && position_tolerance <= 10.0) {
        return Err(CliError::msg(format!(
            "--position-tolerance {position_tolerance}: give the rig's backlash in degrees, more than 0 and at most 10"
        )));
    }
    let opts = RigOptions {
        position_tolerance_deg: position_tolerance,
        ..RigOptions::default()
    };
    let rig = Rig::open(&port, opts)
        .map_err(|e| CliError::with_source(format!("cannot talk to the rig on {port}"), e))?;
    let mut cam = open_camera(&camera, exposure_us)?;
    roi.check(cam.info.width, cam.info.height)
        .map_err(CliError::msg)?;
    let name = session
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sample".into());
    let schedule = schedule(
        rig.identity(),
        &cam.info,
        &ScheduleOptions {
            name,
            rotations,
            leds,
            exposure_us,
            bracket_us,
            dark_frames,
            roi: ScheduleRoi {
                x: roi.x,
                y: roi.y,
                width: roi.width,
                height: roi.height,
            },
            counts_per_unit_per_us,
            centre_px: None,
            size_mm: size_mm.map(|s| [s.width, s.height]),
            arc_azimuth_deg: plate.arc_azimuth,
            target: plate.target(),
        },
    )?;
    let report = scan(
        &rig,
        cam.camera.as_mut(),
        cam.replays_frames,
        &schedule,
        &session,
        &ScanOptions {
            intensity,
            quiet,
            observer: hooks.observer.clone(),
        },
    )?;
    if !quiet {
        note!(
            "{}: {} frames journaled ({} resumed, {} retaken)",
            session.display(),
            report.resumed_from + report.captured,
            report.resumed_from,
            report.retakes
        );
    }
    Ok(())
}
