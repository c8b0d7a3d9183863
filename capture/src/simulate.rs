//! `abtf simulate`: the real `scan` code against the rig emulator on a pseudo-terminal and the simulated
//! camera, writing the raw session plus the ground truth the processed result is checked against:
//!
//! - `DIR/…` — the session (capture/SESSION.md), exactly as `abtf scan` writes it;
//! - `DIR/truth.abtf` — the same grid, perfectly aligned, noise-free, in the sample's frame, ROI applied
//!   (RGBA16F, linear reflectance);
//! - `DIR/truth.json` — the emulator's true rotation centre and the true table angle of every rotation,
//!   the scenario (size, effects, seed, faults) and the ROI.
//!
//! Determinism: every random draw of the camera is a hash of (seed, scheduled frame index, pixel, channel),
//! and the emulator's backlash is a hash of (seed, commanded step), so the same arguments give a
//! bit-identical session — also when a run was killed and the same command resumed it.

use crate::camera::simulated::{constants, Effects, LitLed, RigView, SimulatedCamera};
use crate::error::{CliError, Context, Result};
use crate::rig::emulator::{
    backlash_offset_steps, spawn_pty, EmulatorConfig, EmulatorHandle, TruthProbe,
};
use crate::rig::safety::DutyLimit;
use crate::rig::{Faults, Rig, RigOptions};
use crate::scan::{scan, schedule, ScanOptions, ScanReport, ScheduleOptions};
use crate::session::{sample_phi_at, CameraInfo, Schedule, ScheduleRoi, Session};
use abtf::{AngleGrid, Metadata, TexelFormat, WriteOptions, Writer};
use abtf_model::SampleModel;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Backlash (±degrees) the emulator gets with the `backlash` effect, unless `--faults` sets one.
pub const DEFAULT_BACKLASH_DEG: f64 = 0.4;
/// The sample covers this fraction of the frame's side.
pub const SAMPLE_FRACTION: f64 = 0.69;
/// Reflectance factor of the simulated white target (`--white-target`).
pub const WHITE_REFLECTANCE: f64 = 0.99;
/// The default ROI: a centred square of this fraction of the frame's side.
pub const ROI_FRACTION: f64 = 0.45;
/// The plate's physical side, millimetres: the simulated camera's scale in the sample plane is
/// `PLATE_MM / (frame side × SAMPLE_FRACTION)` mm per pixel, so the default ROI is 100 mm wide (to
/// the rounding of the frame's pixels).
pub const PLATE_MM: f64 = 100.0 * SAMPLE_FRACTION / ROI_FRACTION;

/// What `abtf simulate` runs.
#[derive(Clone, Debug)]
pub struct SimulateOptions {
    /// The session folder (created, or resumed when it holds the same schedule).
    pub session: PathBuf,
    /// Table angles, equally spaced from 0°.
    pub rotations: u32,
    /// `Some(n)`: n LEDs spread over the arc; `None`: all 20.
    pub leds: Option<u32>,
    /// Frame side, pixels (square frames).
    pub size: u32,
    pub effects: Effects,
    /// The rotation centre's offset from the image centre, pixels (x right, y down).
    pub centre_offset: (f64, f64),
    pub seed: u32,
    /// Rig faults (PROTOCOL.md §9). `backlash` in the effects adds [`DEFAULT_BACKLASH_DEG`] unless this
    /// sets a backlash of its own.
    pub faults: Faults,
    /// The ROI in the 0° frame; `None`: a centred square of [`ROI_FRACTION`] of the side.
    pub roi: Option<ScheduleRoi>,
    /// Exposure of every frame, microseconds.
    pub exposure_us: u32,
    /// Further exposures of every LED frame (HDR bracket), microseconds.
    pub bracket_us: Vec<u32>,
    /// Shoot a white diffuse target of reflectance [`WHITE_REFLECTANCE`] instead of the sample: the
    /// session `abtf process --flat DIR` takes.
    pub white_target: bool,
    /// Camera failures to inject: (scheduled frame, how many captures of it fail in a row).
    pub camera_failures: Vec<(u64, u32)>,
    /// A photograph to scan instead of the built-in sample (`--sample IMAGE`): its albedo, a diffuse
    /// surface with a faint sheen ([`SampleModel::from_photo`]).
    pub sample: Option<PathBuf>,
    /// Relief, texel pitches of height per unit luminance ([`SampleModel::with_relief`]); 0: flat.
    pub relief: f64,
    /// The rig has a ring light around the lens (`--reference-light axis`): a light on the table's
    /// axis that the schedule registers with instead of the arc's lowest LED.
    pub axis_light: bool,
    /// The arc's lab azimuth, degrees (`--arc-azimuth`; SESSION.md).
    pub arc_azimuth_deg: f64,
    /// Shoot the calibration target ([`SampleModel::calibration_target`]) instead of the sample (it
    /// replaces `sample` and `relief`): the session `abtf calibrate` takes.
    pub calibration_target: bool,
    /// Shoot the colour target ([`SampleModel::colour_chart`]) instead (it replaces `sample` and
    /// `relief`; give the effects `camera-colour` for a camera with a real camera's colour).
    pub colour_target: bool,
    /// With `colour_target`: how the chart lies — turned (which `abtf calibrate` finds), or with a
    /// patch torn off (a damaged chart, which it refuses).
    pub chart: crate::colour::chart::ChartSetup,
    pub quiet: bool,
    /// Told of every journaled frame (`abtf simulate --view`); `None`: nobody.
    pub observer: Option<crate::scan::Observer>,
}

impl SimulateOptions {
    /// 256² frames, 20 LEDs, `rotations` rotations, no effects, centred table.
    pub fn new(session: impl Into<PathBuf>, rotations: u32) -> Self {
        SimulateOptions {
            session: session.into(),
            rotations,
            leds: None,
            size: 256,
            effects: Effects::default(),
            centre_offset: (0.0, 0.0),
            seed: 1,
            faults: Faults::default(),
            roi: None,
            exposure_us: constants::NOMINAL_EXPOSURE_US,
            bracket_us: Vec::new(),
            white_target: false,
            camera_failures: Vec::new(),
            sample: None,
            relief: 0.0,
            axis_light: false,
            arc_azimuth_deg: 0.0,
            calibration_target: false,
            colour_target: false,
            chart: Default::default(),
            quiet: true,
            observer: None,
        }
    }

    /// What the plate holds instead of a sample, if anything.
    pub fn target(&self) -> Option<crate::session::Target> {
        crate::session::Target::from_flags(self.calibration_target, self.colour_target)
    }
}

/// What a simulation was, as written to `truth.json`.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Truth {
    /// The emulator's true rotation centre, pixels (x right, y down, origin at the top-left pixel's
    /// corner).
    pub centre_px: [f64; 2],
    /// Per rotation (schedule order): commanded and true table angles, degrees, and the sample azimuth its
    /// images are stored at.
    pub rotations: Vec<TruthRotation>,
    pub size: u32,
    pub sample_px: f64,
    pub effects: String,
    pub faults: String,
    pub seed: u32,
    pub roi: ScheduleRoi,
    /// The photograph scanned (`--sample`), `None`: the built-in sample.
    #[serde(default)]
    pub sample: Option<String>,
    /// The sample's relief, texel pitches per unit luminance (0: flat).
    #[serde(default)]
    pub relief: f64,
    /// Texels of the sample model across the sample.
    #[serde(default)]
    pub model_texels: u32,
    /// The reference light: `arc` (the arc's lowest LED) or `axis` (a ring light on the table's axis).
    #[serde(default)]
    pub reference_light: String,
    /// The arc's lab azimuth, degrees.
    #[serde(default)]
    pub arc_azimuth_deg: f64,
    /// The calibration target was shot instead of a sample.
    #[serde(default)]
    pub calibration_target: bool,
    /// The colour target was shot instead of a sample.
    #[serde(default)]
    pub colour_target: bool,
    /// Its torn-off patch (0-based), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub missing_patch: Option<usize>,
    /// How far it was turned clockwise from upright, degrees.
    #[serde(default)]
    pub chart_turn_deg: u32,
    /// The camera's true scale in the sample plane, millimetres per pixel ([`PLATE_MM`] over the
    /// plate's pixels): what `abtf calibrate` measures from the calibration target's scale marks.
    #[serde(default)]
    pub mm_per_px: f64,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct TruthRotation {
    pub commanded_deg: f64,
    pub true_deg: f64,
    pub phi_deg: f32,
}

/// The simulated camera's view of the emulator: the true angle, the LED that really shines.
struct EmulatorView(TruthProbe);

impl RigView for EmulatorView {
    fn table_angle_deg(&self) -> f64 {
        self.0.get().angle_deg
    }
    fn lit_led(&self) -> Option<LitLed> {
        let t = self.0.get();
        match (t.led, t.led_elevation_deg) {
            (Some((index, intensity)), Some(elevation_deg)) => Some(LitLed {
                index,
                elevation_deg,
                intensity: intensity as f64,
            }),
            _ => None,
        }
    }
    fn centre_px(&self) -> (f64, f64) {
        self.0.get().centre_px
    }
}

/// Effects as a comma list (for the metadata and truth.json).
pub fn effects_list(e: &Effects) -> String {
    let names = [
        (e.noise, "noise"),
        (e.dark, "dark"),
        (e.vignetting, "vignetting"),
        (e.led_variation, "led-variation"),
        (e.saturation, "saturation"),
        (e.ambient, "ambient"),
        (e.backlash, "backlash"),
        (e.camera_colour, "camera-colour"),
        (e.led_colour, "led-colour"),
    ];
    let camera = format!("camera-colour={}", e.sensor.name());
    let v: Vec<&str> = names
        .iter()
        .filter(|n| n.0)
        .map(|n| {
            if n.1 == "camera-colour" {
                camera.as_str()
            } else {
                n.1
            }
        })
        .collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(",")
    }
}

/// Faults as the comma list `--faults` takes.
/// Parses `--camera-faults`: a comma list of `FRAME:TIMES` (scheduled frame `FRAME`'s first `TIMES`
/// captures fail, as a camera that times out or delivers an incomplete buffer does).
pub fn parse_camera_failures(list: &str) -> Result<Vec<(u64, u32)>> {
    list.split(',')
        .map(str::trim)
        .filter(|e| !e.is_empty())
        .map(|e| {
            e.split_once(':')
                .and_then(|(f, n)| Some((f.parse().ok()?, n.parse().ok()?)))
                .ok_or_else(|| {
                    CliError::msg(format!(
                        "--camera-faults {e:?}: give FRAME:TIMES (frame FRAME's first TIMES captures fail), \
                         comma-separated"
                    ))
                })
        })
        .collect()
}

/// What a simulation wrote.
#[derive(Debug)]
pub struct Simulated {
    pub report: ScanReport,
    pub truth: Truth,
    pub truth_abtf: PathBuf,
}

fn check(o: &SimulateOptions) -> Result<()> {
    if !(32..=8192).contains(&o.size) {
        return Err(CliError::msg(format!(
            "--size {}: frames must be 32 to 8192 pixels wide",
            o.size
        )));
    }
    let limit = o.size as f64 * (1.0 - SAMPLE_FRACTION) / 2.0;
    let (dx, dy) = o.centre_offset;
    if !(dx.is_finite() && dy.is_finite()) || dx.abs().max(dy.abs()) > limit {
        return Err(CliError::msg(format!(
            "--centre-offset {dx},{dy}: at --size {} the sample stays in the frame only for offsets \
             within ±{limit:.0} px",
            o.size
        )));
    }
    Ok(())
}

/// Runs (or resumes) the simulated scan and writes truth.abtf and truth.json.
pub fn simulate(o: &SimulateOptions) -> Result<Simulated> {
    Simulation::start(o)?.run()
}

/// A simulation set up and ready to scan: the emulator runs on its pty, the host has identified the rig
/// and scheduled. Tests look at the emulator's true state through [`Simulation::emulator`], also after a
/// scan that failed.
pub struct Simulation {
    opts: SimulateOptions,
    config: EmulatorConfig,
    faults: Faults,
    emulator: EmulatorHandle,
    camera: SimulatedCamera,
    rig: Option<Rig>,
    schedule: Schedule,
    centre: (f64, f64),
    sample_px: f64,
    model_texels: u32,
}

impl Simulation {
    /// Starts the emulator, connects, identifies and schedules.
    pub fn start(o: &SimulateOptions) -> Result<Simulation> {
        check(o)?;
        let size = o.size;
        let centre = (
            size as f64 / 2.0 + o.centre_offset.0,
            size as f64 / 2.0 + o.centre_offset.1,
        );
        let mut faults = o.faults.clone();
        if o.effects.backlash && faults.backlash_deg == 0.0 {
            faults.backlash_deg = DEFAULT_BACKLASH_DEG;
        }
        if !o.effects.backlash && faults.backlash_deg > 0.0 {
            return Err(CliError::msg(
                "--faults sets a backlash but --effects does not name `backlash`: name it in both or \
                 neither",
            ));
        }
        // The fast table, but the production watchdog, and no duty-cycle cut-off: rendering a large
        // frame takes real time with the LED "on", which is not light a real LED would emit (the
        // duty-cycle rules are tested against the emulator on their own: tests/rig_*.rs).
        let config = EmulatorConfig {
            centre_px: centre,
            seed: o.seed as u64,
            watchdog: EmulatorConfig::default().watchdog,
            duty: DutyLimit {
                max_fraction: 1.0,
                window: std::time::Duration::from_secs(1),
            },
            ..EmulatorConfig::fast()
        }
        .with_faults(faults.clone());
        let config = if o.axis_light {
            config.with_axis_light()
        } else {
            config
        };
        let emulator = spawn_pty(config.clone()).map_err(|e| {
            CliError::with_source("cannot start the rig emulator on a pseudo-terminal", e)
        })?;
        let view = Arc::new(EmulatorView(emulator.probe()));
        let sample_px = (size as f64 * SAMPLE_FRACTION).round();
        // Fewer model texels than pixels: the sample is band-limited, as an optically blurred real
        // one is.
        let model_texels = ((sample_px * 0.72) as u32).clamp(16, 1024);
        let model = Arc::new(SampleModel::on_plate(
            model_texels,
            PLATE_MM,
            o.sample.as_deref(),
            o.relief,
            o.target(),
            o.chart,
        )?);
        let mut camera =
            SimulatedCamera::new(model, view, size, size, sample_px, o.effects, o.seed)
                .with_arc_azimuth(o.arc_azimuth_deg);
        if o.white_target {
            camera = camera.with_white_target(WHITE_REFLECTANCE);
        }
        camera = camera.with_failures(o.camera_failures.clone());
        let roi = o.roi.unwrap_or_else(|| {
            let side = (size as f64 * ROI_FRACTION).round() as u32;
            ScheduleRoi {
                x: (size - side) / 2,
                y: (size - side) / 2,
                width: side,
                height: side,
            }
        });
        // The host knows the rig's backlash as a real rig's owner would (from its datasheet).
        let rig_opts = RigOptions {
            position_tolerance_deg: crate::rig::client::POSITION_TOLERANCE_DEG
                .max(faults.backlash_deg + 0.01),
            ..RigOptions::default()
        };
        let rig = Rig::open(emulator.port_path(), rig_opts).map_err(|e| {
            CliError::with_source(
                format!(
                    "cannot talk to the rig emulator on {}",
                    emulator.port_path().display()
                ),
                e,
            )
        })?;
        let camera_info = CameraInfo {
            description: crate::camera::Camera::describe(&camera),
            width: size,
            height: size,
            bit_depth: constants::BIT_DEPTH,
        };
        let name = o
            .session
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "simulated".into());
        let mut schedule = schedule(
            rig.identity(),
            &camera_info,
            &ScheduleOptions {
                name,
                rotations: o.rotations,
                leds: o.leds,
                exposure_us: o.exposure_us,
                bracket_us: o.bracket_us.clone(),
                dark_frames: 4,
                roi,
                counts_per_unit_per_us: if o.effects.saturation {
                    constants::SATURATING_GAIN_PER_US
                } else {
                    constants::GAIN_PER_US
                },
                centre_px: None,
                // Nobody measured the sample with a ruler: `abtf calibrate` measures the scale.
                size_mm: None,
                arc_azimuth_deg: o.arc_azimuth_deg,
                target: o.target(),
            },
        )?;
        // Faults are not part of the schedule: a session a faulty line interrupted resumes on a clean one.
        schedule.rig = format!(
            "{} (emulated on a pseudo-terminal: effects {}, seed {}{}{})",
            schedule.rig,
            effects_list(&o.effects),
            o.seed,
            if o.white_target {
                format!(", white target of reflectance {WHITE_REFLECTANCE}")
            } else {
                String::new()
            },
            // The sample is part of the schedule: resuming with another photograph is refused.
            match (&o.sample, o.relief) {
                _ if o.colour_target => ", colour target (ColorChecker Classic)".to_string(),
                _ if o.calibration_target => ", calibration target".to_string(),
                (None, 0.0) => String::new(),
                (None, r) => format!(", built-in sample with relief {r}"),
                (Some(p), r) => format!(
                    ", photograph {} with relief {r}",
                    p.file_name().map_or_else(
                        || p.display().to_string(),
                        |n| n.to_string_lossy().into_owned()
                    )
                ),
            }
        );
        Ok(Simulation {
            opts: o.clone(),
            config,
            faults,
            emulator,
            camera,
            rig: Some(rig),
            schedule,
            centre,
            sample_px,
            model_texels,
        })
    }

    /// The running emulator (its true state: `emulator().state()`).
    pub fn emulator(&self) -> &EmulatorHandle {
        &self.emulator
    }

    /// The schedule the scan follows.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// Scans (the host's connection is closed afterwards, on every path) and writes the truth.
    pub fn run(&mut self) -> Result<Simulated> {
        let o = &self.opts;
        let rig = self.rig.take().ok_or_else(|| {
            CliError::msg("this simulation has already run: start a new one to resume")
        })?;
        let scanned = scan(
            &rig,
            &mut self.camera,
            false,
            &self.schedule,
            &o.session,
            &ScanOptions {
                quiet: o.quiet,
                observer: o.observer.clone(),
                ..ScanOptions::default()
            },
        );
        drop(rig);
        let report = scanned?;

        // The truth: the emulator's centre and where its model leaves the table for each commanded
        // angle.
        let steps_per_deg = self.config.steps_per_rev as f64 / 360.0;
        let rotations: Vec<TruthRotation> = self
            .schedule
            .table_deg
            .iter()
            .map(|&cmd| {
                let target = (cmd * steps_per_deg).round() as i64;
                let steps = target + backlash_offset_steps(&self.config, target);
                let true_deg = steps as f64 / steps_per_deg;
                TruthRotation {
                    commanded_deg: cmd,
                    true_deg,
                    phi_deg: sample_phi_at(self.opts.arc_azimuth_deg, true_deg),
                }
            })
            .collect();
        // The angles the session reports must be the true ones (the emulator reports truthfully).
        let session = Session::open(&o.session)?;
        for (j, r) in session.rotations.iter().enumerate() {
            if (r.reached_deg - rotations[j].true_deg).abs() > 1e-6 {
                return Err(CliError::msg(format!(
                    "rotation {j}: the rig reported {}° but the emulator stands at {}°",
                    r.reached_deg, rotations[j].true_deg
                )));
            }
        }
        let truth = Truth {
            centre_px: [self.centre.0, self.centre.1],
            rotations,
            size: o.size,
            sample_px: self.sample_px,
            mm_per_px: PLATE_MM / self.sample_px,
            effects: effects_list(&o.effects),
            faults: self.faults.to_string(),
            seed: o.seed,
            roi: self.schedule.roi,
            sample: o.sample.as_ref().map(|p| p.display().to_string()),
            relief: o.relief,
            model_texels: self.model_texels,
            reference_light: if o.axis_light { "axis" } else { "arc" }.into(),
            arc_azimuth_deg: o.arc_azimuth_deg,
            calibration_target: o.calibration_target,
            colour_target: o.colour_target,
            missing_patch: o.chart.missing,
            chart_turn_deg: o.chart.turn.degrees(),
        };
        let truth_abtf = o.session.join("truth.abtf");
        let thetas: Vec<f64> = self.schedule.leds.iter().map(|l| l.theta_deg).collect();
        write_truth(&self.camera, &thetas, &truth, &truth_abtf)?;
        let json = serde_json::to_string_pretty(&truth).expect("truth serialises");
        crate::output::write_atomic(&o.session.join("truth.json"), json.as_bytes())?;
        Ok(Simulated {
            report,
            truth,
            truth_abtf,
        })
    }
}

/// truth.abtf: θ from the LEDs, φ = (−true angle) mod 360, both sorted — the grid `process` writes.
fn write_truth(camera: &SimulatedCamera, thetas: &[f64], truth: &Truth, path: &Path) -> Result<()> {
    let mut t: Vec<f32> = thetas.iter().map(|&v| v as f32).collect();
    t.sort_by(f32::total_cmp);
    let mut p: Vec<f32> = truth.rotations.iter().map(|r| r.phi_deg).collect();
    p.sort_by(f32::total_cmp);
    let grid = AngleGrid::new(t.clone(), p.clone())
        .map_err(|e| CliError::with_source("the true angles do not form a grid", e))?;
    let r = truth.roi;
    let metadata = Metadata {
        name: "simulated ground truth".into(),
        size_mm: [
            r.width as f64 * truth.mm_per_px,
            r.height as f64 * truth.mm_per_px,
        ],
        cosine_included: true,
        notes: format!(
            "abtf simulate: noise-free, aligned truth of the synthetic sample; effects {}, seed {}",
            truth.effects, truth.seed
        ),
        ..Metadata::default()
    };
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        metadata,
        ..WriteOptions::default()
    };
    let mut w = Writer::create(path, grid, r.width, r.height, opts)
        .with_context(|| format!("cannot start writing {}", path.display()))?;
    for &theta in &t {
        for &phi in &p {
            let (st, ct) = (theta as f64).to_radians().sin_cos();
            let (sp, cp) = (phi as f64).to_radians().sin_cos();
            let img = camera.truth([st * cp, st * sp, ct], (r.x, r.y, r.width, r.height));
            w.push_layer(&img)
                .with_context(|| format!("cannot write the truth layer θ {theta}°, φ {phi}°"))?;
        }
    }
    w.finish()
        .with_context(|| format!("cannot finish {}", path.display()))?;
    Ok(())
}
