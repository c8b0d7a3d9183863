//! The raw session folder that `abtf scan` writes and `abtf process` reads (capture/SESSION.md): the schedule
//! (`session.json`), an append-only journal of captured frames (`journal.csv`, one fsync'd line per
//! frame), the frames themselves (`frames/<index>.png`, 16-bit linear, top row first) and an optional
//! rotation-centre calibration (`calibration.json`).
//!
//! Reading checks everything that can be checked without decoding a frame — the schedule's hash, every
//! journal line against the schedule, that every scheduled frame is there, that frame files exist — and
//! answers with an error that names the file, the line and the frame at fault.

use crate::camera::Frame;
use crate::error::{CliError, Context, Result};
use crate::output::{save_png, PngEffort};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The `format` member of session.json.
pub const FORMAT: &str = "abtf-session";
/// The session format version this code reads and writes.
pub const VERSION: u32 = 1;
/// session.json and calibration.json are small; anything larger is not one.
const MAX_JSON_BYTES: u64 = 4 << 20;
/// A journal of a 20 × 72 schedule with brackets and darks has a few thousand lines.
const MAX_JOURNAL_BYTES: u64 = 256 << 20;
const MAX_LEDS: usize = 1024;
const MAX_ROTATIONS: usize = 100_000;
const MAX_EXPOSURES: usize = 16;
const MAX_DARK_FRAMES: u32 = 1024;
const MAX_PIXELS: u64 = 1 << 28;
/// Frames of one rotation must report the same table angle within this (degrees).
pub const ANGLE_AGREEMENT_DEG: f64 = 0.05;
/// The sample azimuth φ of a frame taken with the table at `reached_deg` under an arc standing at lab
/// azimuth `arc_azimuth_deg`: (α − angle) mod 360 in [0, 360), degrees, as the file stores it (a table
/// turned by R sees the arc's light at α − R).
pub fn sample_phi_at(arc_azimuth_deg: f64, reached_deg: f64) -> f32 {
    let p = (arc_azimuth_deg - reached_deg).rem_euclid(360.0) as f32;
    if p >= 360.0 {
        0.0
    } else {
        p
    }
}

/// [`sample_phi_at`] for the arc at lab azimuth 0° (SESSION.md's convention).
pub fn sample_phi(reached_deg: f64) -> f32 {
    sample_phi_at(0.0, reached_deg)
}

/// A journal line's commanded angle must equal the schedule's within this (degrees).
const COMMAND_TOLERANCE_DEG: f64 = 1e-6;

/// One LED of the arc used by the schedule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScheduleLed {
    /// The LED's index on the arc (as the rig protocol numbers them).
    pub index: u32,
    /// Its polar angle from the sample's normal (the zenith), degrees, [0, 90].
    pub theta_deg: f64,
    /// Its relative intensity (1 = nominal); frames are divided by it. Measured per rig.
    #[serde(default = "one")]
    pub gain: f64,
}

fn one() -> f64 {
    1.0
}

/// The fixed lighting each rotation is registered with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceLighting {
    /// The light lit for the reference frame (need not be one of the schedule's LEDs): the rig's on-axis
    /// ring light where it has one (θ 0), else the arc LED nearest the zenith (SESSION.md, `reference`).
    pub led: u32,
    /// Its polar angle, degrees.
    pub theta_deg: f64,
    /// Its exposure, microseconds.
    pub exposure_us: u32,
}

/// A region of the 0° frame, pixels, (x, y) = top-left corner, row 0 at the image's top.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScheduleRoi {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// The camera as the schedule saw it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Free text for the file's metadata ("simulated 256×256 16-bit RGB camera (seed 7)").
    pub description: String,
    pub width: u32,
    pub height: u32,
    /// Significant bits per sample; 2^bits − 1 is the saturation level.
    pub bit_depth: u8,
}

/// Frames of a white reference target (flat field), taken with the target on the plate at 0°.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlatSchedule {
    /// Frames per schedule LED (averaged), at the schedule's first exposure.
    pub frames_per_led: u32,
    /// The target's reflectance factor (a white diffuser ≈ 0.99).
    pub reflectance: f64,
}

/// Everything a scan is asked to do; `process` derives the file's grid from it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// Sample name for the file's metadata.
    pub name: String,
    /// The LEDs whose frames form the grid's θ rings.
    pub leds: Vec<ScheduleLed>,
    /// Commanded table angles R_j in capture order, degrees counter-clockwise seen from above; distinct
    /// modulo 360. The sample sees the light at azimuth −R.
    pub table_deg: Vec<f64>,
    /// Exposure(s) of every LED frame, microseconds. More than one: an HDR bracket, merged by `process`.
    pub exposures_us: Vec<u32>,
    pub reference: ReferenceLighting,
    /// Dark frames (all LEDs off) taken at each exposure of `exposures_us` and the reference exposure.
    pub dark_frames: u32,
    /// The region of the 0° frame that becomes the material.
    pub roi: ScheduleRoi,
    pub camera: CameraInfo,
    /// Free text: the rig (arc, LEDs, table).
    pub rig: String,
    /// Sensor counts per unit reflectance factor per microsecond of exposure, at LED gain 1: sets the
    /// absolute scale (reflectance = (counts − dark) / (this · exposure · LED gain)). From a white target
    /// measurement; the simulator's value is `camera::simulated::constants::GAIN_PER_US`.
    pub counts_per_unit_per_us: f64,
    /// The rotation centre's nominal position, pixels (x right, y down, origin at the top-left corner of
    /// the top-left pixel); `None`: the image centre. calibration.json overrides it.
    #[serde(default)]
    pub centre_px: Option<[f64; 2]>,
    /// Physical size of the ROI, millimetres; `None`: 100 mm wide.
    #[serde(default)]
    pub size_mm: Option<[f64; 2]>,
    /// Flat-field frames of a white target in this session, if any.
    #[serde(default)]
    pub flat: Option<FlatSchedule>,
    /// The LED arc's lab azimuth α, degrees counter-clockwise seen from above from the 0° frame's +u
    /// (image +x): rotation j is lit from α − R_j in the sample's frame. Sessions written before this
    /// field omit it: 0°.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arc_azimuth_deg: Option<f64>,
    /// What was shot when it is not a sample (`abtf calibrate` takes a calibration target's session).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Target>,
}

/// What a session shot instead of a sample: in its own module ([`crate::target`]), which the sample
/// model uses without depending on the session (issue 24: the session → camera → synthesize → session
/// cycle).
pub use crate::target::Target;

impl Schedule {
    /// The arc's lab azimuth, degrees (0 where the schedule does not say).
    pub fn arc_azimuth(&self) -> f64 {
        self.arc_azimuth_deg.unwrap_or(0.0)
    }

    /// The nominal rotation centre, pixels (rig convention): `centre_px`, else the image centre.
    pub fn nominal_centre(&self) -> (f64, f64) {
        self.centre_px.map_or(
            (
                self.camera.width as f64 / 2.0,
                self.camera.height as f64 / 2.0,
            ),
            |c| (c[0], c[1]),
        )
    }
}

/// What a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FrameKind {
    /// All LEDs off.
    Dark,
    /// The reference lighting, one per rotation: registration.
    Reference,
    /// One schedule LED lit, at one exposure of the bracket.
    Led,
    /// A white target lit by one schedule LED, table at 0°.
    Flat,
}

impl FrameKind {
    pub fn name(self) -> &'static str {
        match self {
            FrameKind::Dark => "dark",
            FrameKind::Reference => "reference",
            FrameKind::Led => "led",
            FrameKind::Flat => "flat",
        }
    }

    fn parse(s: &str) -> Option<FrameKind> {
        Some(match s {
            "dark" => FrameKind::Dark,
            "reference" => FrameKind::Reference,
            "led" => FrameKind::Led,
            "flat" => FrameKind::Flat,
            _ => return None,
        })
    }
}

/// One scheduled or captured frame's description (a journal line without its index and file).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameMeta {
    pub kind: FrameKind,
    /// Index into `Schedule::table_deg`; `None` for dark and flat frames.
    pub rotation: Option<u32>,
    /// The lit LED's index; `None` for dark frames.
    pub led: Option<u32>,
    /// The commanded table angle, degrees (`None` where the table did not matter).
    pub commanded_deg: Option<f64>,
    /// The angle the table reported reaching, degrees.
    pub reached_deg: Option<f64>,
    pub exposure_us: u32,
}

/// One journal line.
#[derive(Clone, Debug, PartialEq)]
pub struct JournalEntry {
    /// Sequential from 0.
    pub index: u64,
    pub meta: FrameMeta,
    /// The frame file, relative to the session folder (`frames/000042.png`).
    pub file: String,
}

/// The journal's column header.
pub const JOURNAL_HEADER: &str =
    "index,kind,rotation,led,commanded_deg,reached_deg,exposure_us,file";

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Schedule {
    /// The schedule's identity: FNV-1a 64 of its compact JSON, 16 hex digits. Two sessions with the same
    /// hash were taken with the same schedule.
    pub fn hash(&self) -> String {
        let json = serde_json::to_vec(self).expect("a schedule serialises");
        format!("{:016x}", fnv1a64(&json))
    }

    /// The schedule LED with arc index `led`.
    pub fn led(&self, led: u32) -> Option<&ScheduleLed> {
        self.leds.iter().find(|l| l.index == led)
    }

    /// Exposures dark frames are taken at: the LED bracket and the reference exposure, ascending.
    pub fn dark_exposures(&self) -> Vec<u32> {
        let mut e = self.exposures_us.clone();
        e.push(self.reference.exposure_us);
        e.sort_unstable();
        e.dedup();
        e
    }

    /// The frames a scan takes, in order: darks at each exposure, flats, then per rotation the
    /// reference frame followed by every LED at every exposure. `commanded_deg` is filled in;
    /// `reached_deg` is the scan's to fill.
    pub fn capture_order(&self) -> Vec<FrameMeta> {
        let mut out = Vec::new();
        for e in self.dark_exposures() {
            for _ in 0..self.dark_frames {
                out.push(FrameMeta {
                    kind: FrameKind::Dark,
                    rotation: None,
                    led: None,
                    commanded_deg: None,
                    reached_deg: None,
                    exposure_us: e,
                });
            }
        }
        if let Some(flat) = &self.flat {
            for led in &self.leds {
                for _ in 0..flat.frames_per_led {
                    out.push(FrameMeta {
                        kind: FrameKind::Flat,
                        rotation: None,
                        led: Some(led.index),
                        commanded_deg: Some(0.0),
                        reached_deg: None,
                        exposure_us: self.exposures_us[0],
                    });
                }
            }
        }
        for (j, &r) in self.table_deg.iter().enumerate() {
            out.push(FrameMeta {
                kind: FrameKind::Reference,
                rotation: Some(j as u32),
                led: Some(self.reference.led),
                commanded_deg: Some(r),
                reached_deg: None,
                exposure_us: self.reference.exposure_us,
            });
            for led in &self.leds {
                for &e in &self.exposures_us {
                    out.push(FrameMeta {
                        kind: FrameKind::Led,
                        rotation: Some(j as u32),
                        led: Some(led.index),
                        commanded_deg: Some(r),
                        reached_deg: None,
                        exposure_us: e,
                    });
                }
            }
        }
        out
    }

    /// Checks the schedule's own consistency; the error names the first offending field.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(CliError::msg(format!("the schedule is invalid: {m}")));
        if let Some(a) = self.arc_azimuth_deg {
            if !(a.is_finite() && (-360.0..=360.0).contains(&a)) {
                return bad(format!(
                    "the arc's azimuth is {a}° (must be in [−360, 360])"
                ));
            }
        }
        if self.leds.is_empty() || self.leds.len() > MAX_LEDS {
            return bad(format!(
                "it has {} LEDs (1 to {MAX_LEDS} allowed)",
                self.leds.len()
            ));
        }
        for (i, l) in self.leds.iter().enumerate() {
            if !(l.theta_deg.is_finite() && (0.0..=90.0).contains(&l.theta_deg)) {
                return bad(format!(
                    "LED {} has θ {}° (must be in [0, 90])",
                    l.index, l.theta_deg
                ));
            }
            if !(l.gain.is_finite() && l.gain > 0.0) {
                return bad(format!(
                    "LED {} has gain {} (must be positive)",
                    l.index, l.gain
                ));
            }
            if let Some(o) = self.leds[..i].iter().find(|o| o.index == l.index) {
                return bad(format!("LED {} is listed twice", o.index));
            }
            if let Some(o) = self.leds[..i]
                .iter()
                .find(|o| o.theta_deg as f32 == l.theta_deg as f32)
            {
                return bad(format!(
                    "LEDs {} and {} have the same θ {}°: a grid needs distinct rings",
                    o.index, l.index, l.theta_deg
                ));
            }
        }
        if self.table_deg.is_empty() || self.table_deg.len() > MAX_ROTATIONS {
            return bad(format!(
                "it has {} table angles (1 to {MAX_ROTATIONS} allowed)",
                self.table_deg.len()
            ));
        }
        let mut seen: Vec<(f64, usize)> = Vec::new();
        for (j, &r) in self.table_deg.iter().enumerate() {
            if !r.is_finite() {
                return bad(format!("table angle {j} is {r}"));
            }
            let m = r.rem_euclid(360.0);
            if let Some((_, k)) = seen.iter().find(|(o, _)| {
                let d = (o - m).abs();
                d.min(360.0 - d) < 1e-3
            }) {
                return bad(format!(
                    "table angles {k} ({}°) and {j} ({r}°) are the same direction",
                    self.table_deg[*k]
                ));
            }
            seen.push((m, j));
        }
        if self.exposures_us.is_empty() || self.exposures_us.len() > MAX_EXPOSURES {
            return bad(format!(
                "it has {} exposures (1 to {MAX_EXPOSURES} allowed)",
                self.exposures_us.len()
            ));
        }
        if self.exposures_us.contains(&0) || self.reference.exposure_us == 0 {
            return bad("an exposure is 0 µs".into());
        }
        let mut sorted = self.exposures_us.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != self.exposures_us.len() {
            return bad("an exposure is listed twice".into());
        }
        if !(self.reference.theta_deg.is_finite()
            && (0.0..=90.0).contains(&self.reference.theta_deg))
        {
            return bad(format!(
                "the reference LED has θ {}°",
                self.reference.theta_deg
            ));
        }
        if self.dark_frames == 0 || self.dark_frames > MAX_DARK_FRAMES {
            return bad(format!(
                "dark_frames is {} (1 to {MAX_DARK_FRAMES})",
                self.dark_frames
            ));
        }
        let c = &self.camera;
        if c.width == 0 || c.height == 0 || c.width as u64 * c.height as u64 > MAX_PIXELS {
            return bad(format!("the camera is {}×{}", c.width, c.height));
        }
        if !(1..=16).contains(&c.bit_depth) {
            return bad(format!("the camera bit depth is {}", c.bit_depth));
        }
        let r = self.roi;
        if r.width == 0
            || r.height == 0
            || r.x as u64 + r.width as u64 > c.width as u64
            || r.y as u64 + r.height as u64 > c.height as u64
        {
            return bad(format!(
                "the ROI {},{} {}×{} is not inside the {}×{} frame",
                r.x, r.y, r.width, r.height, c.width, c.height
            ));
        }
        if !(self.counts_per_unit_per_us.is_finite() && self.counts_per_unit_per_us > 0.0) {
            return bad(format!(
                "counts_per_unit_per_us is {}",
                self.counts_per_unit_per_us
            ));
        }
        if let Some([x, y]) = self.centre_px {
            if !(x.is_finite() && y.is_finite()) {
                return bad("the rotation centre is not finite".into());
            }
        }
        if let Some(s) = self.size_mm {
            if !s.iter().all(|v| v.is_finite() && *v > 0.0) {
                return bad(format!("size_mm {s:?} must be positive"));
            }
        }
        if let Some(f) = &self.flat {
            if f.frames_per_led == 0 || !(f.reflectance.is_finite() && f.reflectance > 0.0) {
                return bad(
                    "the flat field needs ≥ 1 frame per LED and a positive reflectance".into(),
                );
            }
        }
        Ok(())
    }
}

/// session.json as stored.
#[derive(Serialize, Deserialize)]
struct SessionFile {
    format: String,
    version: u32,
    /// Sessions written before the scan's plan was called its schedule (issue 24) say `plan_hash`
    /// and `plan`; the contents, and so the hash, are the same.
    #[serde(alias = "plan_hash")]
    schedule_hash: String,
    #[serde(alias = "plan")]
    schedule: Schedule,
}

/// A rotation-centre (and LED-gain) calibration, stored for later scans.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The table's rotation centre, pixels (x right, y down, origin at the top-left pixel's corner).
    pub centre_px: [f64; 2],
    /// How it was found ("calibration target", "registration", "registration of the colour target", "manual").
    pub source: String,
    /// Per-LED relative intensities by arc index; they replace the schedule's gains.
    #[serde(default)]
    pub led_gain: BTreeMap<u32, f64>,
    /// How far the centre may be from the truth, pixels (`abtf calibrate`: the disagreement of
    /// independent estimates); `None`: not stated (older files, a manual centre).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_uncertainty_px: Option<f64>,
    /// The camera's frame size the centre was measured in, pixels; a calibration of another camera
    /// size is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_px: Option<[u32; 2]>,
    /// The camera's colour correction (`abtf calibrate` of a colour target): per-LED white balance and
    /// a matrix to linear Rec. 709, D65; `abtf process` applies it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<crate::colour::correction::ColourCorrection>,
    /// The camera's scale in the sample plane (`abtf calibrate` of a calibration target with scale
    /// marks); `abtf process` writes the file's size in millimetres from it. `None`: the schedule's
    /// `size_mm` (or 100 mm wide) stands.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<PixelScale>,
}

/// Millimetres per pixel in the sample plane, measured from the calibration target's scale marks
/// ([`crate::scale`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PixelScale {
    /// Millimetres per pixel (square pixels).
    pub mm_per_px: f64,
    /// Its bound, millimetres per pixel.
    pub uncertainty_mm_per_px: f64,
    /// The marks' spacing it was measured with, millimetres.
    pub mark_spacing_mm: f64,
}

impl Calibration {
    /// Reads a calibration file.
    pub fn load(path: &Path) -> Result<Calibration> {
        let bytes = read_limited(path, MAX_JSON_BYTES)?;
        let c: Calibration = serde_json::from_slice(&bytes)
            .with_context(|| format!("{} is not a valid calibration file", path.display()))?;
        if !c.centre_px.iter().all(|v| v.is_finite())
            || !c.led_gain.values().all(|g| g.is_finite() && *g > 0.0)
            || !c
                .centre_uncertainty_px
                .is_none_or(|u| u.is_finite() && u >= 0.0)
        {
            return Err(CliError::msg(format!(
                "{}: the centre, its uncertainty and the LED gains must be finite (gains positive, the \
                 uncertainty not negative)",
                path.display()
            )));
        }
        if let Some(p) = &c.scale {
            if !(p.mm_per_px.is_finite()
                && p.mm_per_px > 0.0
                && p.uncertainty_mm_per_px.is_finite()
                && p.uncertainty_mm_per_px >= 0.0
                && p.mark_spacing_mm.is_finite()
                && p.mark_spacing_mm > 0.0)
            {
                return Err(CliError::msg(format!(
                    "{}: the pixel scale must be a positive, finite mm_per_px with a finite, not \
                     negative uncertainty and a positive mark spacing",
                    path.display()
                )));
            }
        }
        if let Some(colour) = &c.colour {
            colour
                .validate()
                .map_err(|e| CliError::msg(format!("{}: {e}", path.display())))?;
        }
        Ok(c)
    }

    /// Writes it atomically (temp + rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_vec_pretty(self).expect("a calibration serialises");
        write_atomic(path, &json)
    }
}

fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let f = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut bytes = Vec::new();
    f.take(limit + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    if bytes.len() as u64 > limit {
        return Err(CliError::msg(format!(
            "{} is larger than {limit} bytes: it is not a session file",
            path.display()
        )));
    }
    Ok(bytes)
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::output::write_atomic(path, bytes)
}

fn fmt_opt<T: ToString>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

impl JournalEntry {
    /// One CSV record (the csv crate: a field that needs quotes gets them), `\n`-terminated.
    fn to_line(&self) -> String {
        let m = &self.meta;
        let fields = [
            self.index.to_string(),
            m.kind.name().to_owned(),
            fmt_opt(m.rotation),
            fmt_opt(m.led),
            fmt_opt(m.commanded_deg),
            fmt_opt(m.reached_deg),
            m.exposure_us.to_string(),
            self.file.clone(),
        ];
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        w.write_record(&fields).expect("a record into memory");
        let bytes = w.into_inner().expect("a flush into memory");
        String::from_utf8(bytes).expect("UTF-8 fields")
    }

    /// One line as a CSV record (the csv crate), then each field checked.
    fn parse(line: &str) -> std::result::Result<JournalEntry, String> {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(line.as_bytes());
        let record = match r.records().next() {
            Some(Ok(rec)) => rec,
            Some(Err(e)) => return Err(format!("not a CSV record: {e}")),
            None => return Err("an empty line".into()),
        };
        let f: Vec<&str> = record.iter().collect();
        if f.len() != 8 {
            return Err(format!("{} fields, expected 8 ({JOURNAL_HEADER})", f.len()));
        }
        fn opt<T: std::str::FromStr>(
            s: &str,
            what: &str,
        ) -> std::result::Result<Option<T>, String> {
            if s.is_empty() {
                Ok(None)
            } else {
                s.parse()
                    .map(Some)
                    .map_err(|_| format!("{what} `{s}` is not a number"))
            }
        }
        let index = f[0]
            .parse()
            .map_err(|_| format!("index `{}` is not a number", f[0]))?;
        let kind = FrameKind::parse(f[1])
            .ok_or_else(|| format!("kind `{}` is not dark, reference, led or flat", f[1]))?;
        let angle = |s: &str, what: &str| -> std::result::Result<Option<f64>, String> {
            let a: Option<f64> = opt(s, what)?;
            match a {
                Some(a) if !a.is_finite() => Err(format!("{what} `{s}` is not finite")),
                a => Ok(a),
            }
        };
        let meta = FrameMeta {
            kind,
            rotation: opt(f[2], "rotation")?,
            led: opt(f[3], "led")?,
            commanded_deg: angle(f[4], "commanded_deg")?,
            reached_deg: angle(f[5], "reached_deg")?,
            exposure_us: f[6]
                .parse()
                .map_err(|_| format!("exposure_us `{}` is not a number", f[6]))?,
        };
        let file = f[7].to_string();
        let safe = file.starts_with("frames/")
            && !file.contains("..")
            && !file.contains('\\')
            && file.len() > "frames/".len();
        if !safe {
            return Err(format!(
                "file `{file}` is not a path inside the session's frames/ folder"
            ));
        }
        Ok(JournalEntry { index, meta, file })
    }
}

fn journal_first_line(hash: &str) -> String {
    format!("# abtf-session journal v{VERSION}, schedule {hash}\n")
}

/// The first line journals had before the scan's plan was called its schedule (issue 24): still read,
/// and a resumed scan appends below it.
fn legacy_journal_first_line(hash: &str) -> String {
    format!("# abtf-session journal v{VERSION}, plan {hash}")
}

/// Reads session.json: format, version and the stored hash against the schedule's own.
fn read_session_file(dir: &Path) -> Result<Schedule> {
    let path = dir.join("session.json");
    let bytes = read_limited(&path, MAX_JSON_BYTES)?;
    let v: serde_json::Value = serde_json::from_slice(&bytes)
        .with_context(|| format!("{} is not JSON", path.display()))?;
    let format = v.get("format").and_then(|f| f.as_str()).unwrap_or("");
    if format != FORMAT {
        return Err(CliError::msg(format!(
            "{} is not an ABTF session (format `{format}`, expected `{FORMAT}`)",
            path.display()
        )));
    }
    let version = v.get("version").and_then(|f| f.as_u64()).unwrap_or(0);
    if version != VERSION as u64 {
        return Err(CliError::msg(format!(
            "{} is session format version {version}; this abtf reads version {VERSION}",
            path.display()
        )));
    }
    let s: SessionFile = serde_json::from_value(v)
        .with_context(|| format!("{}: the schedule is malformed", path.display()))?;
    let actual = s.schedule.hash();
    if s.schedule_hash != actual {
        return Err(CliError::msg(format!(
            "{}: the schedule's hash is {actual} but the file says {}: the schedule was edited after the \
             scan, so its frames belong to another schedule",
            path.display(),
            s.schedule_hash
        )));
    }
    s.schedule.validate()?;
    Ok(s.schedule)
}

/// Reads journal.csv (a torn last line, from a crash mid-write, is ignored) and checks that it was
/// written for `hash`. Returns the entries and the byte length of the complete lines.
fn read_journal(path: &Path, hash: &str) -> Result<(Vec<JournalEntry>, u64)> {
    let bytes = read_limited(path, MAX_JOURNAL_BYTES)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| CliError::msg(format!("{} is not UTF-8 text", path.display())))?;
    let complete = text.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let mut lines = text[..complete].lines().enumerate();
    let first = lines.next().map(|(_, l)| l).unwrap_or("");
    let expected = journal_first_line(hash);
    if first != expected.trim_end() && first != legacy_journal_first_line(hash) {
        let found = first
            .strip_prefix("# abtf-session journal v1, schedule ")
            .or_else(|| first.strip_prefix("# abtf-session journal v1, plan "))
            .map(|h| format!("schedule {h}"))
            .unwrap_or_else(|| format!("`{first}`"));
        return Err(CliError::msg(format!(
            "{}: the journal was written for {found}, but session.json holds schedule {hash}: \
             these frames come from another schedule",
            path.display()
        )));
    }
    match lines.next() {
        Some((_, l)) if l == JOURNAL_HEADER => {}
        other => {
            return Err(CliError::msg(format!(
                "{} line 2: expected the header `{JOURNAL_HEADER}`, found `{}`",
                path.display(),
                other.map(|(_, l)| l).unwrap_or("")
            )))
        }
    }
    let mut entries = Vec::new();
    for (i, line) in lines {
        let e = JournalEntry::parse(line)
            .map_err(|m| CliError::msg(format!("{} line {}: {m}", path.display(), i + 1)))?;
        if e.index != entries.len() as u64 {
            return Err(CliError::msg(format!(
                "{} line {}: frame index {} out of sequence (expected {})",
                path.display(),
                i + 1,
                e.index,
                entries.len()
            )));
        }
        entries.push(e);
    }
    Ok((entries, complete as u64))
}

/// Checks one journal entry against the schedule; the message names the problem.
fn check_entry(schedule: &Schedule, e: &JournalEntry) -> std::result::Result<(), String> {
    let m = &e.meta;
    let need_rotation = matches!(m.kind, FrameKind::Reference | FrameKind::Led);
    match (need_rotation, m.rotation) {
        (true, None) => return Err(format!("a {} frame without a rotation", m.kind.name())),
        (false, Some(_)) => return Err(format!("a {} frame with a rotation", m.kind.name())),
        _ => {}
    }
    if let Some(j) = m.rotation {
        let Some(&r) = schedule.table_deg.get(j as usize) else {
            return Err(format!(
                "rotation {j}, but the schedule has {} table angles: the frame is from another schedule",
                schedule.table_deg.len()
            ));
        };
        match m.commanded_deg {
            Some(c) if (c - r).abs() <= COMMAND_TOLERANCE_DEG => {}
            c => {
                return Err(format!(
                "rotation {j} was commanded to {}° but the schedule says {r}°: the frame is from \
                     another schedule",
                fmt_opt(c)
            ))
            }
        }
        if m.reached_deg.is_none() {
            return Err(format!("rotation {j}: the reached table angle is missing"));
        }
    }
    match m.kind {
        FrameKind::Dark => {
            if m.led.is_some() {
                return Err("a dark frame with an LED lit".into());
            }
            if !schedule.dark_exposures().contains(&m.exposure_us) {
                return Err(format!(
                    "a dark frame at {} µs, an exposure the schedule does not use",
                    m.exposure_us
                ));
            }
        }
        FrameKind::Reference => {
            if m.led != Some(schedule.reference.led)
                || m.exposure_us != schedule.reference.exposure_us
            {
                return Err(format!(
                    "a reference frame with LED {} at {} µs; the schedule's reference is LED {} at {} µs",
                    fmt_opt(m.led),
                    m.exposure_us,
                    schedule.reference.led,
                    schedule.reference.exposure_us
                ));
            }
        }
        FrameKind::Led | FrameKind::Flat => {
            let Some(led) = m.led else {
                return Err(format!("a {} frame without an LED", m.kind.name()));
            };
            if schedule.led(led).is_none() {
                return Err(format!(
                    "LED {led}, which the schedule does not use: the frame is from another schedule"
                ));
            }
            if !schedule.exposures_us.contains(&m.exposure_us) {
                return Err(format!(
                    "exposure {} µs, which the schedule does not use (it uses {:?})",
                    m.exposure_us, schedule.exposures_us
                ));
            }
            if m.kind == FrameKind::Flat && schedule.flat.is_none() {
                return Err("a flat frame, but the schedule has no flat field".into());
            }
        }
    }
    Ok(())
}

/// The frames of one rotation, in schedule order.
#[derive(Clone, Debug)]
pub struct RotationFrames {
    /// Index into the schedule's table angles.
    pub index: u32,
    pub commanded_deg: f64,
    /// The angle the table reported reaching (the reference frame's).
    pub reached_deg: f64,
    pub reference: JournalEntry,
    /// Per schedule LED (schedule order), per exposure (schedule order).
    pub leds: Vec<Vec<JournalEntry>>,
}

/// A session read and checked against its schedule.
#[derive(Clone, Debug)]
pub struct Session {
    pub dir: PathBuf,
    pub schedule: Schedule,
    pub schedule_hash: String,
    /// Dark frames by exposure (µs).
    pub darks: BTreeMap<u32, Vec<JournalEntry>>,
    /// Flat frames per schedule LED (schedule order); empty without a flat field.
    pub flats: Vec<Vec<JournalEntry>>,
    /// In schedule order.
    pub rotations: Vec<RotationFrames>,
    /// DIR/calibration.json, if present.
    pub calibration: Option<Calibration>,
}

impl Session {
    /// Opens and checks `dir`: every scheduled frame must be journaled and its file present. A retaken
    /// frame (the same scheduled frame journaled twice) counts once, the later one winning.
    pub fn open(dir: &Path) -> Result<Session> {
        if !dir.is_dir() {
            return Err(CliError::msg(format!(
                "{} is not a session folder (it does not exist or is not a folder)",
                dir.display()
            )));
        }
        if !dir.join("session.json").exists() {
            return Err(CliError::msg(format!(
                "{} is not a session folder: it has no session.json (see capture/SESSION.md)",
                dir.display()
            )));
        }
        let schedule = read_session_file(dir)?;
        let hash = schedule.hash();
        let journal_path = dir.join("journal.csv");
        let (entries, _) = read_journal(&journal_path, &hash)?;
        let mut darks: BTreeMap<u32, Vec<JournalEntry>> = BTreeMap::new();
        let mut flats: Vec<Vec<JournalEntry>> = vec![Vec::new(); schedule.leds.len()];
        let mut refs: Vec<Option<JournalEntry>> = vec![None; schedule.table_deg.len()];
        let mut leds: Vec<Vec<Vec<Option<JournalEntry>>>> =
            vec![
                vec![vec![None; schedule.exposures_us.len()]; schedule.leds.len()];
                schedule.table_deg.len()
            ];
        for (i, e) in entries.into_iter().enumerate() {
            check_entry(&schedule, &e).map_err(|m| {
                CliError::msg(format!(
                    "{} line {} (frame {}): {m}",
                    journal_path.display(),
                    i + 3,
                    e.index
                ))
            })?;
            if !dir.join(&e.file).is_file() {
                return Err(CliError::msg(format!(
                    "frame {} ({} line {}) is missing: {} does not exist",
                    e.index,
                    journal_path.display(),
                    i + 3,
                    dir.join(&e.file).display()
                )));
            }
            let led_pos = |led: Option<u32>| {
                schedule
                    .leds
                    .iter()
                    .position(|l| Some(l.index) == led)
                    .expect("checked")
            };
            match e.meta.kind {
                FrameKind::Dark => darks.entry(e.meta.exposure_us).or_default().push(e),
                FrameKind::Flat => flats[led_pos(e.meta.led)].push(e),
                FrameKind::Reference => {
                    let j = e.meta.rotation.expect("checked") as usize;
                    refs[j] = Some(e);
                }
                FrameKind::Led => {
                    let j = e.meta.rotation.expect("checked") as usize;
                    let x = schedule
                        .exposures_us
                        .iter()
                        .position(|&x| x == e.meta.exposure_us)
                        .expect("checked");
                    let l = led_pos(e.meta.led);
                    leds[j][l][x] = Some(e);
                }
            }
        }
        for e in schedule.dark_exposures() {
            let n = darks.get(&e).map_or(0, Vec::len);
            if n < schedule.dark_frames as usize {
                return Err(CliError::msg(format!(
                    "the session is incomplete: {n} of {} dark frames at {e} µs are journaled",
                    schedule.dark_frames
                )));
            }
        }
        if let Some(f) = &schedule.flat {
            for (l, got) in schedule.leds.iter().zip(&flats) {
                if got.len() < f.frames_per_led as usize {
                    return Err(CliError::msg(format!(
                        "the session is incomplete: {} of {} flat frames of LED {} are journaled",
                        got.len(),
                        f.frames_per_led,
                        l.index
                    )));
                }
            }
        }
        let mut rotations = Vec::with_capacity(schedule.table_deg.len());
        for (j, (reference, leds)) in refs.into_iter().zip(leds).enumerate() {
            let r = schedule.table_deg[j];
            let reference = reference.ok_or_else(|| {
                CliError::msg(format!(
                    "the session is incomplete: rotation {j} (table at {r}°) has no reference frame"
                ))
            })?;
            let reached = reference.meta.reached_deg.expect("checked");
            let mut per_led = Vec::with_capacity(leds.len());
            for (l, per_exposure) in leds.into_iter().enumerate() {
                let mut v = Vec::with_capacity(per_exposure.len());
                for (x, e) in per_exposure.into_iter().enumerate() {
                    let e = e.ok_or_else(|| {
                        CliError::msg(format!(
                            "the session is incomplete: rotation {j} (table at {r}°) has no frame \
                             of LED {} at {} µs",
                            schedule.leds[l].index, schedule.exposures_us[x]
                        ))
                    })?;
                    let got = e.meta.reached_deg.expect("checked");
                    if (got - reached).abs() > ANGLE_AGREEMENT_DEG {
                        return Err(CliError::msg(format!(
                            "rotation {j}: frame {} reports the table at {got}° but the reference \
                             frame at {reached}°: the table moved during the rotation",
                            e.index
                        )));
                    }
                    v.push(e);
                }
                per_led.push(v);
            }
            rotations.push(RotationFrames {
                index: j as u32,
                commanded_deg: r,
                reached_deg: reached,
                reference,
                leds: per_led,
            });
        }
        let cal_path = dir.join("calibration.json");
        let calibration = if cal_path.exists() {
            Some(Calibration::load(&cal_path)?)
        } else {
            None
        };
        Ok(Session {
            dir: dir.to_path_buf(),
            schedule,
            schedule_hash: hash,
            darks,
            flats,
            rotations,
            calibration,
        })
    }

    /// The path of a journaled frame.
    pub fn path(&self, e: &JournalEntry) -> PathBuf {
        self.dir.join(&e.file)
    }

    /// Decodes a journaled frame, checking its size against the schedule's camera.
    pub fn load(&self, e: &JournalEntry) -> Result<Frame> {
        let path = self.path(e);
        let frame = read_frame(&path, e.meta.exposure_us, self.schedule.camera.bit_depth)
            .with_context(|| format!("frame {} is unreadable", e.index))?;
        let c = &self.schedule.camera;
        if (frame.width, frame.height) != (c.width, c.height) {
            return Err(CliError::msg(format!(
                "frame {} ({}) is {}×{} but the schedule's camera is {}×{}",
                e.index,
                path.display(),
                frame.width,
                frame.height,
                c.width,
                c.height
            )));
        }
        Ok(frame)
    }

    /// Reads only a frame's header and checks its size (cheap; done for every frame before any output
    /// is created).
    pub fn check_header(&self, e: &JournalEntry) -> Result<()> {
        let path = self.path(e);
        let dims = image::ImageReader::open(&path)
            .and_then(|r| r.with_guessed_format())
            .map_err(image::ImageError::IoError)
            .and_then(|r| r.into_dimensions())
            .with_context(|| {
                format!(
                    "frame {} ({}) is not a readable PNG",
                    e.index,
                    path.display()
                )
            })?;
        let c = &self.schedule.camera;
        if dims != (c.width, c.height) {
            return Err(CliError::msg(format!(
                "frame {} ({}) is {}×{} but the schedule's camera is {}×{}",
                e.index,
                path.display(),
                dims.0,
                dims.1,
                c.width,
                c.height
            )));
        }
        Ok(())
    }
}

/// Decodes a 16-bit (or 8-bit) grey or RGB PNG frame.
pub fn read_frame(path: &Path, exposure_us: u32, bit_depth: u8) -> Result<Frame> {
    let img = image::ImageReader::open(path)
        .with_context(|| format!("cannot open {}", path.display()))?
        .with_guessed_format()
        .with_context(|| format!("cannot open {}", path.display()))?
        .decode()
        .with_context(|| format!("cannot decode {}", path.display()))?;
    let (width, height) = (img.width(), img.height());
    let (channels, data): (u8, Vec<u16>) = match img {
        image::DynamicImage::ImageLuma16(b) => (1, b.into_raw()),
        image::DynamicImage::ImageLuma8(b) => {
            (1, b.into_raw().into_iter().map(u16::from).collect())
        }
        image::DynamicImage::ImageRgb16(b) => (3, b.into_raw()),
        other => (3, other.into_rgb16().into_raw()),
    };
    Ok(Frame {
        width,
        height,
        channels,
        bit_depth,
        data,
        exposure_us,
    })
}

/// Writes a session: creates it (or resumes one taken with the same schedule) and appends frames, each
/// PNG synced and renamed into place before its journal line is appended and synced — a crash leaves
/// at most an unjournaled frame file, never a journal line without its frame.
pub struct SessionWriter {
    dir: PathBuf,
    schedule: Schedule,
    journal: File,
    entries: Vec<JournalEntry>,
}

impl SessionWriter {
    /// Creates `dir` with `schedule`, or resumes the session there if it was started with the same schedule;
    /// refuses a session of a different schedule, naming both hashes.
    pub fn create_or_resume(dir: &Path, schedule: &Schedule) -> Result<SessionWriter> {
        schedule.validate()?;
        let hash = schedule.hash();
        std::fs::create_dir_all(dir.join("frames"))
            .with_context(|| format!("cannot create the session folder {}", dir.display()))?;
        let session_json = dir.join("session.json");
        let journal_path = dir.join("journal.csv");
        let entries = if session_json.exists() {
            let existing = read_session_file(dir)?;
            let theirs = existing.hash();
            if theirs != hash {
                return Err(CliError::msg(format!(
                    "{} holds a session of another schedule (hash {theirs}; this schedule is {hash}): \
                     resume it with its own schedule or choose a new folder",
                    dir.display()
                )));
            }
            if journal_path.exists() {
                let (entries, complete) = read_journal(&journal_path, &hash)?;
                // Drop a torn last line left by a crash.
                OpenOptions::new()
                    .write(true)
                    .open(&journal_path)
                    .and_then(|f| f.set_len(complete).and_then(|_| f.sync_all()))
                    .with_context(|| format!("cannot repair {}", journal_path.display()))?;
                entries
            } else {
                Vec::new()
            }
        } else {
            let file = SessionFile {
                format: FORMAT.into(),
                version: VERSION,
                schedule_hash: hash.clone(),
                schedule: schedule.clone(),
            };
            let json = serde_json::to_vec_pretty(&file).expect("a session serialises");
            write_atomic(&session_json, &json)?;
            Vec::new()
        };
        if entries.is_empty() {
            let head = format!("{}{JOURNAL_HEADER}\n", journal_first_line(&hash));
            write_atomic(&journal_path, head.as_bytes())?;
        }
        let journal = OpenOptions::new()
            .append(true)
            .open(&journal_path)
            .with_context(|| format!("cannot open {}", journal_path.display()))?;
        Ok(SessionWriter {
            dir: dir.to_path_buf(),
            schedule: schedule.clone(),
            journal,
            entries,
        })
    }

    /// The frames journaled so far (after a resume, those of the earlier run).
    pub fn entries(&self) -> &[JournalEntry] {
        &self.entries
    }

    /// The scheduled frames not yet journaled, in capture order (a scan resumes with the first).
    pub fn remaining(&self) -> Vec<FrameMeta> {
        self.schedule
            .capture_order()
            .into_iter()
            .skip(self.entries.len())
            .collect()
    }

    /// Saves `frame` as frames/<index>.png and journals it; returns the journal entry.
    pub fn append(&mut self, meta: &FrameMeta, frame: &Frame) -> Result<JournalEntry> {
        let c = &self.schedule.camera;
        if (frame.width, frame.height) != (c.width, c.height)
            || frame.data.len()
                != frame.width as usize * frame.height as usize * frame.channels as usize
        {
            return Err(CliError::msg(format!(
                "the camera gave a {}×{} frame; the schedule's camera is {}×{}",
                frame.width, frame.height, c.width, c.height
            )));
        }
        let index = self.entries.len() as u64;
        let entry = JournalEntry {
            index,
            meta: meta.clone(),
            file: format!("frames/{index:06}.png"),
        };
        check_entry(&self.schedule, &entry)
            .map_err(|m| CliError::msg(format!("frame {index} does not fit the schedule: {m}")))?;
        let path = self.dir.join(&entry.file);
        match frame.channels {
            1 => {
                let img: image::ImageBuffer<image::Luma<u16>, Vec<u16>> =
                    image::ImageBuffer::from_raw(frame.width, frame.height, frame.data.clone())
                        .expect("size checked");
                save_png(&img, &path, PngEffort::Fast)?
            }
            3 => {
                let img: image::ImageBuffer<image::Rgb<u16>, Vec<u16>> =
                    image::ImageBuffer::from_raw(frame.width, frame.height, frame.data.clone())
                        .expect("size checked");
                save_png(&img, &path, PngEffort::Fast)?
            }
            n => {
                return Err(CliError::msg(format!(
                    "a frame with {n} channels (1 or 3 are stored)"
                )))
            }
        }
        // The directory entry of the renamed frame must be durable before the journal names it.
        if let Ok(d) = File::open(self.dir.join("frames")) {
            let _ = d.sync_all();
        }
        self.journal
            .write_all(entry.to_line().as_bytes())
            .and_then(|_| self.journal.sync_data())
            .with_context(|| {
                format!(
                    "cannot append to {}",
                    self.dir.join("journal.csv").display()
                )
            })?;
        self.entries.push(entry.clone());
        Ok(entry)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn schedule() -> Schedule {
        Schedule {
            name: "t".into(),
            leds: vec![
                ScheduleLed {
                    index: 0,
                    theta_deg: 2.25,
                    gain: 1.0,
                },
                ScheduleLed {
                    index: 5,
                    theta_deg: 24.75,
                    gain: 1.0,
                },
            ],
            table_deg: vec![0.0, 90.0],
            exposures_us: vec![20_000],
            reference: ReferenceLighting {
                led: 0,
                theta_deg: 2.25,
                exposure_us: 20_000,
            },
            dark_frames: 1,
            roi: ScheduleRoi {
                x: 2,
                y: 2,
                width: 4,
                height: 4,
            },
            camera: CameraInfo {
                description: "test".into(),
                width: 8,
                height: 8,
                bit_depth: 16,
            },
            rig: "test rig".into(),
            counts_per_unit_per_us: 1.0,
            centre_px: None,
            size_mm: None,
            flat: None,
            arc_azimuth_deg: Some(0.0),
            target: None,
        }
    }

    fn frame(v: u16) -> Frame {
        Frame {
            width: 8,
            height: 8,
            channels: 3,
            bit_depth: 16,
            data: vec![v; 192],
            exposure_us: 20_000,
        }
    }

    #[test]
    fn a_written_session_reads_back_and_resumes_where_it_stopped() {
        let dir = tempfile::tempdir().unwrap();
        let p = schedule();
        let order = p.capture_order();
        assert_eq!(order.len(), 1 + 2 * 3);
        let mut w = SessionWriter::create_or_resume(dir.path(), &p).unwrap();
        for m in &order[..3] {
            let mut m = m.clone();
            m.reached_deg = m.commanded_deg.map(|c| c + 0.1);
            w.append(&m, &frame(7)).unwrap();
        }
        drop(w);
        let err = Session::open(dir.path()).unwrap_err().to_string();
        assert!(err.contains("incomplete") && err.contains("LED 5"), "{err}");
        let mut w = SessionWriter::create_or_resume(dir.path(), &p).unwrap();
        assert_eq!(w.entries().len(), 3);
        for m in w.remaining() {
            let mut m = m.clone();
            m.reached_deg = m.commanded_deg.map(|c| c + 0.1);
            w.append(&m, &frame(9)).unwrap();
        }
        let s = Session::open(dir.path()).unwrap();
        assert_eq!(s.rotations.len(), 2);
        assert_eq!(s.rotations[1].reached_deg, 90.1);
        assert_eq!(s.load(&s.rotations[1].leds[1][0]).unwrap(), frame(9));
    }

    /// A session written before the scan's plan was called its schedule (`plan_hash`, `plan`, and a
    /// journal that begins "…, plan HASH") still opens, and a resumed scan appends to it.
    #[test]
    fn a_session_from_before_the_schedule_rename_reads_and_resumes() {
        let dir = tempfile::tempdir().unwrap();
        let p = schedule();
        let order = p.capture_order();
        let mut w = SessionWriter::create_or_resume(dir.path(), &p).unwrap();
        for m in &order[..2] {
            let mut m = m.clone();
            m.reached_deg = m.commanded_deg.map(|c| c + 0.1);
            w.append(&m, &frame(7)).unwrap();
        }
        drop(w);
        let json_path = dir.path().join("session.json");
        let json = std::fs::read_to_string(&json_path).unwrap();
        assert!(
            json.contains("\"schedule_hash\"") && json.contains("\"schedule\""),
            "{json}"
        );
        let old = json
            .replace("\"schedule_hash\"", "\"plan_hash\"")
            .replace("\"schedule\"", "\"plan\"");
        std::fs::write(&json_path, old).unwrap();
        let journal_path = dir.path().join("journal.csv");
        let journal = std::fs::read_to_string(&journal_path).unwrap();
        let hash = p.hash();
        let new_first = format!("# abtf-session journal v1, schedule {hash}");
        assert!(journal.starts_with(&new_first), "{journal}");
        let old_first = format!("# abtf-session journal v1, plan {hash}");
        std::fs::write(&journal_path, journal.replacen(&new_first, &old_first, 1)).unwrap();

        let mut w = SessionWriter::create_or_resume(dir.path(), &p).unwrap();
        assert_eq!(w.entries().len(), 2);
        for m in w.remaining() {
            let mut m = m.clone();
            m.reached_deg = m.commanded_deg.map(|c| c + 0.1);
            w.append(&m, &frame(9)).unwrap();
        }
        let s = Session::open(dir.path()).unwrap();
        assert_eq!(s.schedule, p);
        assert_eq!(s.schedule_hash, hash);
        assert_eq!(s.rotations.len(), 2);
        let journal = std::fs::read_to_string(&journal_path).unwrap();
        assert!(
            journal.starts_with(&old_first),
            "a resume keeps the old first line: {journal}"
        );

        // Another schedule's legacy journal is still refused, naming its hash.
        let other = journal.replacen(&hash, "0123456789abcdef", 1);
        std::fs::write(&journal_path, other).unwrap();
        let err = Session::open(dir.path()).unwrap_err().to_string();
        assert!(err.contains("schedule 0123456789abcdef"), "{err}");
    }

    /// A journal line is a CSV record: a field that needs quotes (a comma in a file name) round-trips.
    #[test]
    fn journal_lines_are_csv_records_that_round_trip() {
        let e = JournalEntry {
            index: 3,
            meta: FrameMeta {
                kind: FrameKind::Led,
                rotation: Some(1),
                led: Some(4),
                commanded_deg: Some(22.5),
                reached_deg: Some(22.625),
                exposure_us: 20_000,
            },
            file: "frames/r1, led 4.png".into(),
        };
        let line = e.to_line();
        assert_eq!(
            line,
            "3,led,1,4,22.5,22.625,20000,\"frames/r1, led 4.png\"\n"
        );
        let back = JournalEntry::parse(line.trim_end()).unwrap();
        assert_eq!(back.file, e.file);
        assert_eq!(back.meta.reached_deg, Some(22.625));
        assert!(JournalEntry::parse("3,led,1,4")
            .unwrap_err()
            .contains("4 fields"));
    }

    #[test]
    fn resuming_with_another_schedule_is_refused_naming_both_hashes() {
        let dir = tempfile::tempdir().unwrap();
        let p = schedule();
        SessionWriter::create_or_resume(dir.path(), &p).unwrap();
        let mut q = schedule();
        q.table_deg.push(180.0);
        let err = SessionWriter::create_or_resume(dir.path(), &q)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains(&p.hash()) && err.contains(&q.hash()), "{err}");
    }

    #[test]
    fn a_schedule_with_a_repeated_direction_is_invalid() {
        let mut p = schedule();
        p.table_deg = vec![0.0, 360.0];
        let err = p.validate().unwrap_err().to_string();
        assert!(err.contains("same direction"), "{err}");
    }
}
