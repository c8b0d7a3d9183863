//! `abtf scan`: drives the rig and a camera through a schedule and journals every frame to a session folder
//! (capture/SESSION.md) as it arrives.
//!
//! The schedule comes from the rig's IDENTIFY (its LED elevations) and the user's choices: N equally spaced
//! table angles in [0, 360), ascending — the table does not wrap, so one sweep from the home position is
//! the least travel — and all LEDs or an evenly spread subset. Per rotation the table moves once; then
//! the reference frame (the rig's on-axis light where it has one, else the arc LED nearest the zenith)
//! and every LED frame follow. Dark frames are taken once
//! at the start, all LEDs off.
//!
//! Resuming: the same command on the same folder continues with the first frame not yet journaled
//! ([`SessionWriter::remaining`]); a folder of another schedule is refused. A rotation interrupted half-way
//! is finished at the angle its journaled frames were taken at, or the scan stops and says so.
//!
//! The scan knows cameras only through [`ScanCamera`]: a [`Camera`] that can be told which scheduled frame
//! comes next (the simulated camera derives its noise from it, so a resumed scan reproduces it).

use crate::camera::folder::FolderCamera;
use crate::camera::simulated::SimulatedCamera;
use crate::camera::spec::CameraSpec;
use crate::camera::{Camera, Frame};
use crate::error::{CliError, Context, Result};
use crate::rig::command::Event;
use crate::rig::{Identity, Rig, RigError};
use crate::session::{
    CameraInfo, FrameKind, FrameMeta, JournalEntry, ReferenceLighting, Schedule, ScheduleLed,
    ScheduleRoi, SessionWriter, ANGLE_AGREEMENT_DEG,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;
use std::time::Duration;

/// How often the table is sent back to a rotation's journaled angle before a resume gives up.
const REAPPROACH_TRIES: u32 = 3;
/// How far the table backs off before approaching a rotation's angle again, degrees.
const REAPPROACH_BACKOFF_DEG: f64 = 2.0;
/// A frame during which the rig switched its LEDs off (watchdog, duty cut-off) is taken again, at most
/// this many times.
const RETAKES: u32 = 3;
/// A frame the camera failed to deliver (a timeout, an incomplete buffer, a camera gone) is tried again,
/// at most this many times; then the scan stops and says so, and the same command resumes it.
pub const CAMERA_RETAKES: u32 = 3;
/// Longest duty-cycle wait the scan accepts before it gives up (a rig asking for more is broken).
const MAX_DUTY_WAIT: Duration = Duration::from_secs(120);

/// A camera the scan drives, told the scheduled index of each frame before it is taken.
pub trait ScanCamera: Camera {
    /// The scheduled frame `key` comes next (0 = the schedule's first frame). Cameras whose frames do not
    /// depend on it ignore it.
    fn set_frame_key(&mut self, _key: u64) {}
}

impl ScanCamera for SimulatedCamera {
    fn set_frame_key(&mut self, key: u64) {
        SimulatedCamera::set_frame_key(self, key);
    }
}

impl ScanCamera for FolderCamera {}

/// Any other camera (backends added later), behind a box.
pub struct AnyCamera(pub Box<dyn Camera>);

impl Camera for AnyCamera {
    fn describe(&self) -> String {
        self.0.describe()
    }
    fn capture(&mut self, exposure_us: u32) -> Result<Frame> {
        self.0.capture(exposure_us)
    }
}

impl ScanCamera for AnyCamera {}

/// An opened camera and what the schedule needs to know about it.
pub struct OpenedCamera {
    pub camera: Box<dyn ScanCamera>,
    pub info: CameraInfo,
    /// The camera replays files in capture order: a resumed scan skips the ones already journaled.
    pub replays_frames: bool,
}

/// Opens the camera `--camera SPEC` names (camera::spec lists the forms; `simulated` exists only inside
/// `abtf simulate`). One probe frame tells the schedule the camera's size and bit depth.
pub fn open_camera(spec: &str, probe_exposure_us: u32) -> Result<OpenedCamera> {
    let parsed = CameraSpec::parse(spec)?;
    let info = |d: String, f: &Frame| CameraInfo {
        description: d,
        width: f.width,
        height: f.height,
        bit_depth: f.bit_depth,
    };
    match parsed {
        CameraSpec::Folder(dir) => {
            let mut probe = FolderCamera::open(Path::new(&dir))?;
            let first = probe.capture(probe_exposure_us)?;
            let camera = FolderCamera::open(Path::new(&dir))?;
            Ok(OpenedCamera {
                info: info(camera.describe(), &first),
                camera: Box::new(camera),
                replays_frames: true,
            })
        }
        other => {
            let mut camera = other.open()?;
            let first = camera
                .capture(probe_exposure_us)
                .with_context(|| format!("camera `{spec}` opened but gives no frame"))?;
            Ok(OpenedCamera {
                info: info(camera.describe(), &first),
                camera: Box::new(AnyCamera(camera)),
                replays_frames: false,
            })
        }
    }
}

/// The user's choices that, with the rig's IDENTIFY and the camera, make the schedule.
#[derive(Clone, Debug)]
pub struct ScheduleOptions {
    /// Sample name for the metadata.
    pub name: String,
    /// Table angles: this many, equally spaced from 0°.
    pub rotations: u32,
    /// `Some(n)`: n LEDs spread evenly along the arc (index i·leds/n); `None`: every LED.
    pub leds: Option<u32>,
    /// Exposure of every frame, microseconds (fixed: no auto-exposure); also the reference frames'.
    pub exposure_us: u32,
    /// Further exposures of every LED frame (an HDR bracket, merged by `process` where highlights
    /// clip), microseconds; empty: none.
    pub bracket_us: Vec<u32>,
    /// Dark frames at the start.
    pub dark_frames: u32,
    /// The region of the 0° frame that becomes the material.
    pub roi: ScheduleRoi,
    /// Sensor counts per unit reflectance per microsecond (see `Schedule::counts_per_unit_per_us`).
    pub counts_per_unit_per_us: f64,
    /// Nominal rotation centre, pixels; `None`: the image centre.
    pub centre_px: Option<[f64; 2]>,
    /// Physical size of the ROI, millimetres.
    pub size_mm: Option<[f64; 2]>,
    /// The arc's lab azimuth, degrees (SESSION.md: 0 when the arc runs along image +x).
    pub arc_azimuth_deg: f64,
    /// What is on the plate when it is not a sample.
    pub target: Option<crate::session::Target>,
}

/// The schedule for this rig and camera.
pub fn schedule(id: &Identity, camera: &CameraInfo, o: &ScheduleOptions) -> Result<Schedule> {
    // A light at elevation 0 is on the table's axis (a ring light around the lens, PROTOCOL.md §3.1):
    // every direction it lights from is the same one, so it is the registration light, not a θ ring.
    let on_axis = id.elevations_deg.iter().filter(|&&e| e == 0.0).count();
    if on_axis > 1 {
        return Err(CliError::msg(format!(
            "the rig reports {on_axis} lights at elevation 0 (IDENTIFY elev=); at most one may be on \
             the table's axis (PROTOCOL.md §3.1)"
        )));
    }
    let axis = id
        .elevations_deg
        .iter()
        .position(|&e| e == 0.0)
        .map(|i| i as u32);
    let arc: Vec<u32> = (0..id.elevations_deg.len() as u32)
        .filter(|&i| Some(i) != axis)
        .collect();
    let n = arc.len() as u32;
    if n == 0 {
        return Err(CliError::msg(
            "the rig reports no LED off the table's axis (IDENTIFY elev=): nothing to measure",
        ));
    }
    let indices: Vec<u32> = match o.leds {
        None => arc.clone(),
        Some(k) if k >= 1 && k <= n => (0..k).map(|i| arc[(i * n / k) as usize]).collect(),
        Some(k) => {
            return Err(CliError::msg(format!(
                "--leds {k}: the rig has {n} LEDs on its arc (IDENTIFY); choose 1 to {n}"
            )))
        }
    };
    if o.rotations == 0 {
        return Err(CliError::msg("--rotations must be at least 1"));
    }
    let (lo, hi) = id.range_deg();
    let table_deg: Vec<f64> = (0..o.rotations)
        .map(|j| j as f64 * 360.0 / o.rotations as f64)
        .collect();
    if let Some(r) = table_deg.iter().find(|&&r| r < lo || r > hi) {
        return Err(CliError::msg(format!(
            "the table angle {r}° is outside the rig's range {lo}°..={hi}°"
        )));
    }
    // The reference light: the axis light where the rig has one (its shading does not turn with the
    // table, so relief cannot bias the registration: docs/capture.md), else the arc LED nearest the
    // zenith (the reference LED).
    let (reference, ref_theta) = match axis {
        Some(i) => (i, 0.0),
        None => arc
            .iter()
            .map(|&i| (i, id.elevations_deg[i as usize]))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("the arc has at least one LED"),
    };
    let schedule = Schedule {
        name: o.name.clone(),
        leds: indices
            .iter()
            .map(|&i| ScheduleLed {
                index: i,
                theta_deg: id.elevations_deg[i as usize],
                gain: 1.0,
            })
            .collect(),
        table_deg,
        exposures_us: std::iter::once(o.exposure_us)
            .chain(o.bracket_us.iter().copied())
            .collect(),
        reference: ReferenceLighting {
            led: reference,
            theta_deg: ref_theta,
            // The shortest exposure of the bracket: registration needs texture, not clipped highlights.
            exposure_us: o.bracket_us.iter().fold(o.exposure_us, |a, &b| a.min(b)),
        },
        dark_frames: o.dark_frames,
        roi: o.roi,
        camera: camera.clone(),
        rig: format!(
            "{} LEDs on a quarter arc, rotary table of {} steps per turn ({})",
            id.leds, id.steps_per_rev, id.firmware
        ),
        counts_per_unit_per_us: o.counts_per_unit_per_us,
        centre_px: o.centre_px,
        size_mm: o.size_mm,
        flat: None,
        arc_azimuth_deg: Some(o.arc_azimuth_deg),
        target: o.target,
    };
    schedule.validate()?;
    Ok(schedule)
}

/// Told what a scan journals, as it journals it (`abtf scan --view` shows the session filling in). The
/// calls come from the scan's own thread, in capture order, after the frame's file and journal line
/// are in place: an observer that takes long holds the scan up, so one with real work to do hands it
/// to a thread of its own. Every method has a no-op default.
pub trait ScanObserver: Send + Sync {
    /// The scan of `schedule` into the session folder `dir` begins; `journaled`: the frames earlier
    /// runs journaled (a resume), empty for a new session.
    fn started(&self, _dir: &Path, _schedule: &Schedule, _journaled: &[JournalEntry]) {}
    /// `entry` was journaled: its file is complete under the session folder; `frame` is what the
    /// camera gave (the file's pixels).
    fn journaled(&self, _entry: &JournalEntry, _frame: &Frame) {}
}

/// A shared [`ScanObserver`], as options hold it.
#[derive(Clone)]
pub struct Observer(pub std::sync::Arc<dyn ScanObserver>);

impl std::fmt::Debug for Observer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Observer(..)")
    }
}

/// How the scan runs.
#[derive(Clone, Debug)]
pub struct ScanOptions {
    /// LED intensity, fraction of the maximum.
    pub intensity: f32,
    /// Show no progress bar.
    pub quiet: bool,
    /// Told of every journaled frame; `None`: nobody.
    pub observer: Option<Observer>,
}

impl Default for ScanOptions {
    fn default() -> Self {
        ScanOptions {
            intensity: 1.0,
            quiet: false,
            observer: None,
        }
    }
}

/// What a scan did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScanReport {
    /// Frames journaled by earlier runs (a resume).
    pub resumed_from: u64,
    /// Frames journaled by this run.
    pub captured: u64,
    /// Frames of the schedule.
    pub scheduled: u64,
    /// Frames taken again because the rig switched the LEDs off during them.
    pub retakes: u64,
    /// Frames taken again because the camera failed to deliver them.
    pub camera_retakes: u64,
    /// Time spent waiting for LEDs' duty-cycle budget, milliseconds.
    pub duty_wait_ms: u64,
}

/// A progress bar with ETA over the schedule's frames, hidden when quiet or not on a terminal.
fn bar(scheduled: u64, done: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(scheduled).with_position(done);
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} {bar:40} {pos}/{len} frames ({eta} left) {wide_msg}",
    ) {
        bar.set_style(style);
    }
    bar.reset_eta();
    bar
}

fn rig_err(what: &str, e: RigError) -> CliError {
    CliError::msg(format!(
        "{what}: {e}; the session is kept: run the same command again to resume"
    ))
}

/// Runs (or resumes) the scan of `schedule` into `dir` with an opened rig and camera.
pub fn scan(
    rig: &Rig,
    camera: &mut dyn ScanCamera,
    replays_frames: bool,
    schedule: &Schedule,
    dir: &Path,
    opts: &ScanOptions,
) -> Result<ScanReport> {
    let mut writer = SessionWriter::create_or_resume(dir, schedule)?;
    let order = schedule.capture_order();
    let done = writer.entries().len() as u64;
    let mut report = ScanReport {
        resumed_from: done,
        scheduled: order.len() as u64,
        ..ScanReport::default()
    };
    if let Some(o) = &opts.observer {
        o.0.started(dir, schedule, writer.entries());
    }
    if replays_frames {
        for _ in 0..done {
            camera.capture(schedule.exposures_us[0])?;
        }
    }
    let remaining = writer.remaining();
    if remaining.is_empty() {
        return Ok(report);
    }
    // The reached angle of a rotation the earlier run started: its remaining frames must match it.
    let started: Option<(u32, f64)> = writer.entries().last().and_then(|e| {
        let j = e.meta.rotation?;
        let next = remaining.first()?.rotation?;
        (next == j).then_some((j, e.meta.reached_deg?))
    });
    rig.all_off()
        .map_err(|e| rig_err("switching the LEDs off", e))?;
    if remaining.iter().any(|m| m.rotation.is_some()) {
        rig.home().map_err(|e| rig_err("homing the table", e))?;
    }
    let bar = bar(report.scheduled, done, opts.quiet);
    let mut at: Option<(u32, f64)> = None;
    for (k, meta) in remaining.into_iter().enumerate() {
        let index = done + k as u64;
        let mut meta = meta;
        if let (Some(j), Some(cmd)) = (meta.rotation, meta.commanded_deg) {
            if at.map(|a| a.0) != Some(j) {
                rig.all_off()
                    .map_err(|e| rig_err("switching the LEDs off", e))?;
                let want = started.filter(|s| s.0 == j).map(|s| s.1);
                let reached = move_to(rig, j, cmd, want, &bar)?;
                at = Some((j, reached));
            }
            meta.reached_deg = at.map(|a| a.1);
        }
        let frame = take(rig, camera, schedule, &meta, index, opts, &bar, &mut report)?;
        let entry = writer.append(&meta, &frame).map_err(|e| {
            CliError::with_source(
                format!(
                    "frame {index}: cannot save it in {} (a full disk?); the session is kept as far as \
                     it is journaled: make room, then run the same command again to resume",
                    dir.display()
                ),
                e,
            )
        })?;
        if let Some(o) = &opts.observer {
            o.0.journaled(&entry, &frame);
        }
        report.captured += 1;
        bar.inc(1);
    }
    rig.all_off()
        .map_err(|e| rig_err("switching the LEDs off", e))?;
    bar.finish_and_clear();
    Ok(report)
}

/// Turns the table to rotation `j`; with `want` (a resumed rotation), until it reports that angle.
fn move_to(rig: &Rig, j: u32, cmd: f64, want: Option<f64>, bar: &ProgressBar) -> Result<f64> {
    let what = format!("rotation {j} (table to {cmd}°)");
    bar.set_message(format!("turning the table to {cmd}°"));
    let mut reached = match rig.rotate_to(cmd) {
        Ok(r) => r,
        Err(e @ RigError::Stalled { .. }) => {
            // One stall is worth a second try from a fresh home.
            bar.println(format!("{what}: {e}; homing and trying once more"));
            rig.home().map_err(|e| rig_err(&what, e))?;
            rig.rotate_to(cmd).map_err(|e| rig_err(&what, e))?
        }
        Err(e) => return Err(rig_err(&what, e)),
    };
    if let Some(w) = want {
        let mut tries = 0;
        while (reached - w).abs() > ANGLE_AGREEMENT_DEG / 2.0 {
            if tries == REAPPROACH_TRIES {
                return Err(CliError::msg(format!(
                    "{what}: the table reaches {reached:.3}° but the rotation's journaled frames were \
                     taken at {w:.3}°; the rotation cannot be finished where it started (retake it in a \
                     new session folder)"
                )));
            }
            tries += 1;
            let back = if cmd >= REAPPROACH_BACKOFF_DEG {
                cmd - REAPPROACH_BACKOFF_DEG
            } else {
                cmd + REAPPROACH_BACKOFF_DEG
            };
            rig.rotate_to(back).map_err(|e| rig_err(&what, e))?;
            reached = rig.rotate_to(cmd).map_err(|e| rig_err(&what, e))?;
        }
    }
    bar.set_message("");
    Ok(reached)
}

/// Takes one scheduled frame: lights its LED (waiting out a duty-cycle refusal), captures, darkens, and
/// retakes it if the rig switched the LEDs off meanwhile.
#[allow(clippy::too_many_arguments)]
fn take(
    rig: &Rig,
    camera: &mut dyn ScanCamera,
    schedule: &Schedule,
    meta: &FrameMeta,
    index: u64,
    opts: &ScanOptions,
    bar: &ProgressBar,
    report: &mut ScanReport,
) -> Result<Frame> {
    let what = match (meta.kind, meta.rotation, meta.led) {
        (FrameKind::Dark, _, _) => format!("frame {index} (dark)"),
        (kind, Some(j), Some(l)) => {
            format!("frame {index} ({} LED {l}, rotation {j})", kind.name())
        }
        (kind, _, _) => format!("frame {index} ({})", kind.name()),
    };
    let mut camera_failures = 0;
    let mut cuts = 0;
    while cuts <= RETAKES {
        let _ = rig.take_events();
        if let (Some(led), true) = (meta.led, meta.kind != FrameKind::Dark) {
            light(rig, led, opts.intensity, opts.quiet, &what, bar, report)?;
        }
        camera.set_frame_key(index);
        let frame = camera.capture(meta.exposure_us);
        rig.all_off()
            .map_err(|e| rig_err(&format!("{what}: switching the LEDs off"), e))?;
        let frame = match frame {
            Ok(f) => f,
            Err(e) if camera_failures < CAMERA_RETAKES => {
                camera_failures += 1;
                report.camera_retakes += 1;
                bar.println(format!(
                    "{what}: the camera failed ({}); taking it again ({camera_failures} of {CAMERA_RETAKES})",
                    e.chain()
                ));
                continue;
            }
            Err(e) => {
                return Err(CliError::with_source(
                    format!(
                        "{what}: the camera failed {} times in a row; check its cable, power and \
                         settings, then run the same command again to resume",
                        CAMERA_RETAKES + 1
                    ),
                    e,
                ))
            }
        };
        let cut = rig
            .take_events()
            .into_iter()
            .any(|e| matches!(e, Event::Watchdog | Event::Duty { .. }));
        if !cut || meta.kind == FrameKind::Dark {
            if frame.width != schedule.camera.width || frame.height != schedule.camera.height {
                return Err(CliError::msg(format!(
                    "{what}: the camera gave {}×{} but the schedule's camera is {}×{}",
                    frame.width, frame.height, schedule.camera.width, schedule.camera.height
                )));
            }
            return Ok(frame);
        }
        report.retakes += 1;
        cuts += 1;
        bar.println(format!(
            "{what}: the rig switched the LEDs off during the exposure; taking it again"
        ));
    }
    Err(CliError::msg(format!(
        "{what}: the rig switched the LEDs off during {} exposures in a row; check the rig's watchdog and \
         duty settings, then run the same command again to resume",
        RETAKES + 1
    )))
}

fn light(
    rig: &Rig,
    led: u32,
    intensity: f32,
    quiet: bool,
    what: &str,
    bar: &ProgressBar,
    report: &mut ScanReport,
) -> Result<()> {
    let mut waited = Duration::ZERO;
    loop {
        match rig.led_on(led, intensity) {
            Ok(()) => return Ok(()),
            Err(e) => match e.retry_after() {
                Some(wait) if waited + wait <= MAX_DUTY_WAIT => {
                    let wait = wait + Duration::from_millis(5);
                    bar.set_message(format!(
                        "LED {led} cooling down (duty cycle): waiting {} ms",
                        wait.as_millis()
                    ));
                    if bar.is_hidden() && !quiet {
                        // Without a bar the wait must still be visible: it is the scan standing still.
                        crate::note!(
                            "LED {led} cooling down (duty cycle): waiting {} ms",
                            wait.as_millis()
                        );
                    }
                    std::thread::sleep(wait);
                    waited += wait;
                    report.duty_wait_ms += wait.as_millis() as u64;
                    bar.set_message("");
                }
                _ => return Err(rig_err(what, e)),
            },
        }
    }
}
