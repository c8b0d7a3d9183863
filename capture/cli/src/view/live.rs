//! `abtf scan --view` and `abtf simulate --view`: the session filling in, in the browser. The scan
//! runs as it always does; `abtf view`'s server (`Listener`, `serve` in [`super`]: 127.0.0.1,
//! the run's token, the Host rule, the same answers and headers) runs beside it on threads of its own,
//! with the live routes ([`routes::Site::Live`]):
//!
//! - `/<token>/` — the live page ([`LIVE_PAGE`]): it polls status.json about once a second, shows the
//!   frames journaled so far out of those scheduled and the rotations complete, the contact sheet of
//!   the frames so far, and a link to the relightable preview once there is one;
//! - `/<token>/api/live/status.json` — [`Live::status`];
//! - `/<token>/api/live/contact-sheet.png` — the frames so far, one column per rotation begun, one row
//!   per θ ring (ascending) under a first row of the rotations' reference frames, labelled θ/φ;
//! - `/<token>/preview/<g>/` — `abtf view`'s page (unchanged) on generation `g` of the preview, whose
//!   one file it reads as file 0 under `/<token>/preview/<g>/api/0/…`.
//!
//! **The preview.** Once every frame of a rotation (all LEDs at one table angle) is journaled, the
//! preview is rebuilt: an `.abtf` (RGBA16F with mips, linear reflectance, cosine included, written with
//! abtf's [`Writer`] like `abtf assemble`) of every complete rotation, each a φ column at the angle the
//! table reported, each θ ring an LED. It is *not* what `abtf process` makes, and says so in its
//! notes: every rotation is placed by the table angle the rig reported about the nominal rotation
//! centre (DIR/calibration.json's centre where there is one, else the schedule's, else the image
//! centre) — the rigid model `process` fits, without the registration that fits it (which needs every
//! rotation, and OpenCV); only the nominal exposure of a bracket; the dark frames' mean subtracted and
//! the schedule's scale and LED gains applied, but no flat field and no colour correction. So a rig
//! whose centre is off shows detail smeared between rotations: rotation 0 is exact, later ones as good
//! as the nominal centre. Each rebuild adds the new rotation's layers to the previous preview's (read
//! back from it), so a rebuild reads one rotation's frames, not the whole session; its `generation`
//! (status.json) counts the rebuilds. The last [`KEPT_PREVIEWS`] generations are served, so a page
//! that began loading one finishes on it; older ones answer 404 naming the current one. The files live
//! in a temporary folder (the system's, mode 0700) that goes when the command ends; the session folder
//! gets nothing.
//!
//! **Threads.** The scan calls [`Live`] (a [`ScanObserver`]) after each journaled frame; it counts the
//! frame and hands it to one worker thread, which reads it back from the session folder, makes its
//! thumbnail and rebuilds the preview — so the scan never waits for the viewer.
//!
//! **Ctrl-C.** During the scan Ctrl-C is what it always is for `scan`: every rig's LEDs off, exit
//! 130 (the process's one Ctrl-C handler is this module's, so `scan` does not install its own). Once
//! the scan is complete the command prints "scan complete; the viewer stays up until Ctrl-C" and
//! serves until Ctrl-C, which then stops the server: exit 0. A scan that fails stops the server and
//! the command fails as it would without `--view`.

use super::routes::{self, Reject, Route};
use super::{
    contact_sheet_png, file_body, open_browser, page, serve, Body, Listener, Served, Site,
};
use crate::contact_sheet::{angle_text, blank, put_label, put_thumbnail, thumbnail, SheetLayout};
use abtf::Writer;
use abtf::{AngleGrid, LinearImage, MaterialFile, Metadata, NodeSource, TexelFormat, WriteOptions};
use abtf_capture::args::LiveView;
use abtf_capture::camera::Frame;
use abtf_capture::commands::{Command, ScanHooks};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::note;
use abtf_capture::scan::{Observer, ScanObserver};
use abtf_capture::session::{
    read_frame, sample_phi_at, Calibration, FrameKind, JournalEntry, Schedule, ScheduleRoi,
};
use std::collections::{BTreeMap, VecDeque};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

/// The live page: HTML, CSS and JS in one file.
pub const LIVE_PAGE: &str = include_str!("live.html");

/// Generations of the preview served at once: the current one and the one before it.
pub const KEPT_PREVIEWS: usize = 2;

/// The thumbnail width of the live contact sheet, pixels ([`super::SHEET_THUMB`]).
pub const THUMB: u32 = super::SHEET_THUMB;

/// What the preview's metadata says it is.
pub const PREVIEW_NOTE: &str = "abtf --view: live preview of an unfinished scan, not a measurement: \
    rotations placed by the table angle the rig reported about the nominal centre (not registered), \
    nominal exposure only, no flat field, no colour correction; abtf process makes the measurement";

/// Where the scan stands.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ScanState {
    /// The command has not begun scanning (the rig and camera are being opened).
    #[default]
    Starting,
    Scanning,
    /// Every scheduled frame is journaled.
    Complete,
    /// The scan stopped with an error (the command reports it).
    Failed,
}

impl ScanState {
    pub fn name(self) -> &'static str {
        match self {
            ScanState::Starting => "starting",
            ScanState::Scanning => "scanning",
            ScanState::Complete => "complete",
            ScanState::Failed => "failed",
        }
    }
}

/// One generation of the preview: an `.abtf` in the live view's temporary folder (removed when the
/// last request holding it is answered).
pub struct Preview {
    /// 1 for the first preview, one more for each rebuild.
    pub generation: u64,
    /// The rotations it holds (schedule indices, ascending).
    pub rotations: Vec<u32>,
    pub name: String,
    pub file: MaterialFile,
    path: PathBuf,
    sheet: OnceLock<std::result::Result<Vec<u8>, String>>,
}

impl std::fmt::Debug for Preview {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Preview")
            .field("generation", &self.generation)
            .field("rotations", &self.rotations)
            .finish_non_exhaustive()
    }
}

impl Drop for Preview {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The scan's view, shared by the scan (as its [`ScanObserver`]), the worker and the server.
pub struct Live {
    shown: Mutex<Shown>,
    work: Mutex<Option<Sender<Work>>>,
    cancel: AtomicBool,
}

/// What the worker is given.
pub(crate) enum Work {
    Started {
        dir: PathBuf,
        schedule: Box<Schedule>,
        journaled: Vec<JournalEntry>,
    },
    Frame(JournalEntry),
}

/// What status.json and the contact sheet are made from.
#[derive(Default)]
struct Shown {
    command: String,
    state: ScanState,
    session: Option<String>,
    frames_expected: u64,
    frames_journaled: u64,
    /// Frames the worker has taken in (thumbnails made).
    frames_shown: u64,
    /// Journaled frames per rotation, and how many a rotation has.
    per_rotation: Vec<u32>,
    rotation_frames: u32,
    rotations_complete: u32,
    /// The θ rings, ascending; the reference light's θ.
    theta_deg: Vec<f32>,
    reference_theta_deg: f32,
    /// The sample's φ of each rotation begun (by rotation index).
    columns: Vec<Option<f32>>,
    /// The material's size (the ROI), texels.
    roi: (u32, u32),
    /// Thumbnails by (row, rotation): row 0 the reference frame, row 1 + t ring t.
    cells: BTreeMap<(u32, u32), Vec<[u8; 3]>>,
    /// The last sheet made, with the frames_shown it was made at.
    sheet: Option<(u64, Arc<Vec<u8>>)>,
    /// The newest last.
    previews: VecDeque<Arc<Preview>>,
    generation: u64,
    /// What the live view could not do (the scan goes on regardless).
    problem: Option<String>,
}

impl Live {
    /// A view of the command `command` (`scan`, `simulate`) and the worker's end of its queue.
    pub(crate) fn new(command: &str) -> (Arc<Live>, Receiver<Work>) {
        let (tx, rx) = std::sync::mpsc::channel();
        let live = Live {
            shown: Mutex::new(Shown {
                command: command.to_string(),
                ..Shown::default()
            }),
            work: Mutex::new(Some(tx)),
            cancel: AtomicBool::new(false),
        };
        (Arc::new(live), rx)
    }

    fn shown(&self) -> MutexGuard<'_, Shown> {
        self.shown.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn send(&self, work: Work) {
        if let Some(tx) = self.work.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            let _ = tx.send(work);
        }
    }

    /// The scan ended (`ok`: completely); nothing more comes.
    pub fn scan_ended(&self, ok: bool) {
        let mut s = self.shown();
        s.state = if ok {
            ScanState::Complete
        } else {
            ScanState::Failed
        };
    }

    /// Ends the worker: it finishes what it holds (a rebuild under way stops between layers).
    pub fn close(&self, cancel: bool) {
        self.cancel.store(cancel, Ordering::SeqCst);
        self.work.lock().unwrap_or_else(|e| e.into_inner()).take();
    }

    /// status.json: where the scan stands (`state`: starting, scanning, complete, failed), frames
    /// journaled / expected / shown on the sheet, rotations complete / expected, the grid so far (θ of
    /// the rings, φ of the complete rotations whose frames the sheet shows, degrees), the preview (`null` before the first rotation
    /// is complete; else its generation, rotations and page) and `generation` (0 before the first
    /// preview, one more at each rebuild).
    pub fn status(&self) -> serde_json::Value {
        let s = self.shown();
        let mut phi: Vec<f32> = s
            .per_rotation
            .iter()
            .zip(&s.columns)
            .filter(|(&n, _)| n == s.rotation_frames && s.rotation_frames > 0)
            .filter_map(|(_, p)| *p)
            .collect();
        phi.sort_by(f32::total_cmp);
        let preview = s.previews.back().map(|p| {
            serde_json::json!({
                "generation": p.generation,
                "rotations": p.rotations,
                "page": format!("preview/{}/", p.generation),
                "note": PREVIEW_NOTE,
            })
        });
        serde_json::json!({
            "command": s.command,
            "state": s.state.name(),
            "session": s.session,
            "frames_journaled": s.frames_journaled,
            "frames_expected": s.frames_expected,
            "frames_shown": s.frames_shown,
            "rotations_complete": s.rotations_complete,
            "rotations_expected": s.per_rotation.len(),
            "grid": { "theta_deg": s.theta_deg, "phi_deg": phi },
            "preview": preview,
            "generation": s.generation,
            "problem": s.problem,
        })
    }

    /// The contact sheet of the frames shown so far, as a PNG (made again only when a frame came).
    pub fn contact_sheet(&self) -> Arc<Vec<u8>> {
        let mut s = self.shown();
        if let Some((n, png)) = &s.sheet {
            if *n == s.frames_shown {
                return png.clone();
            }
        }
        let png = Arc::new(abtf_capture::output::png_bytes(
            &sheet(&s),
            abtf_capture::output::PngEffort::Fast,
        ));
        s.sheet = Some((s.frames_shown, png.clone()));
        png
    }

    /// Generation `generation` of the preview, if it is still served.
    pub fn preview(&self, generation: u64) -> std::result::Result<Arc<Preview>, Reject> {
        let s = self.shown();
        if let Some(p) = s.previews.iter().find(|p| p.generation == generation) {
            return Ok(p.clone());
        }
        Err(Reject {
            status: 404,
            reason: match s.previews.back() {
                None => format!(
                    "not found: preview {generation}: there is no preview yet (the first comes \
                     once rotation 0 is complete)"
                ),
                Some(p) => format!(
                    "not found: preview {generation}: the current preview is {0}, at preview/{0}/",
                    p.generation
                ),
            },
        })
    }

    /// The worker: takes in every journaled frame, in order, until [`Live::close`].
    pub(crate) fn work(&self, queue: Receiver<Work>) {
        let mut builder = None;
        for work in queue {
            self.handle(&mut builder, work);
        }
    }

    /// Does one piece of the worker's work; a failure is the live view's problem, not the scan's:
    /// status.json says it (the first one is a note on stderr too).
    fn handle(&self, builder: &mut Option<Builder>, work: Work) {
        let result = match work {
            Work::Started {
                dir,
                schedule,
                journaled,
            } => Builder::new(&dir, *schedule).and_then(|b| {
                let b = builder.insert(b);
                for e in &journaled {
                    b.take(e, self)?;
                }
                b.rebuild_if_new(self)
            }),
            Work::Frame(e) => match builder.as_mut() {
                Some(b) => b.take(&e, self).and_then(|_| b.rebuild_if_new(self)),
                None => Ok(()),
            },
        };
        if let Err(e) = result {
            let mut s = self.shown();
            if s.problem.is_none() {
                note!("note: the live view: {}", e.chain());
            }
            s.problem = Some(e.chain());
        }
    }
}

impl ScanObserver for Live {
    fn started(&self, dir: &Path, schedule: &Schedule, journaled: &[JournalEntry]) {
        {
            let mut s = self.shown();
            s.state = ScanState::Scanning;
            s.session = dir.file_name().map(|n| n.to_string_lossy().into_owned());
            s.frames_expected = schedule.capture_order().len() as u64;
            s.per_rotation = vec![0; schedule.table_deg.len()];
            s.columns = vec![None; schedule.table_deg.len()];
            s.rotation_frames = 1 + (schedule.leds.len() * schedule.exposures_us.len()) as u32;
            s.theta_deg = rings(schedule);
            s.reference_theta_deg = schedule.reference.theta_deg as f32;
            s.roi = (schedule.roi.width, schedule.roi.height);
            for e in journaled {
                s.count(e);
            }
        }
        self.send(Work::Started {
            dir: dir.to_path_buf(),
            schedule: Box::new(schedule.clone()),
            journaled: journaled.to_vec(),
        });
    }

    fn journaled(&self, entry: &JournalEntry, _frame: &Frame) {
        self.shown().count(entry);
        self.send(Work::Frame(entry.clone()));
    }
}

impl Shown {
    /// Counts a journaled frame.
    fn count(&mut self, e: &JournalEntry) {
        self.frames_journaled += 1;
        if let (Some(j), FrameKind::Reference | FrameKind::Led) = (e.meta.rotation, e.meta.kind) {
            if let Some(n) = self.per_rotation.get_mut(j as usize) {
                *n += 1;
                if *n == self.rotation_frames {
                    self.rotations_complete += 1;
                }
            }
        }
    }
}

/// The θ rings of `schedule`, ascending.
fn rings(schedule: &Schedule) -> Vec<f32> {
    let mut t: Vec<f32> = schedule.leds.iter().map(|l| l.theta_deg as f32).collect();
    t.sort_by(f32::total_cmp);
    t
}

/// The live contact sheet of `s`: one column per rotation begun (at least one), row 0 the reference
/// frames, then a row per θ ring.
fn sheet(s: &Shown) -> image::RgbImage {
    let begun: Vec<(u32, f32)> = s
        .columns
        .iter()
        .enumerate()
        .filter_map(|(j, p)| p.map(|p| (j as u32, p)))
        .collect();
    let phis: Vec<f32> = begun.iter().map(|b| b.1).collect();
    let (w, h) = if s.roi.0 == 0 { (1, 1) } else { s.roi };
    let layout = SheetLayout::of(
        w,
        h,
        THUMB,
        &s.theta_deg,
        &phis,
        s.theta_deg.len() as u32 + 1,
    );
    let mut img = blank(&layout);
    for (col, &(j, phi)) in begun.iter().enumerate() {
        let col = col as u32;
        for row in 0..layout.rows {
            let Some(thumb) = s.cells.get(&(row, j)) else {
                continue;
            };
            if thumb.len() != (layout.thumb_w * layout.thumb_h) as usize {
                continue;
            }
            put_thumbnail(&mut img, &layout, row, col, thumb);
            let lines = if row == 0 {
                let p = format!("φ{}", angle_text(phi, 1));
                if layout.label_lines == 1 {
                    vec![format!("ref {p}")]
                } else {
                    vec!["ref".into(), p]
                }
            } else {
                layout.label(s.theta_deg[row as usize - 1], phi)
            };
            put_label(&mut img, &layout, row, col, &lines);
        }
    }
    img
}

/// The dark frames' sum and count at each exposure, as they come.
#[derive(Default)]
struct Darks {
    by_exposure: BTreeMap<u32, (Vec<f32>, u32)>,
}

impl Darks {
    fn add(&mut self, f: &Frame) {
        let (sum, n) = self
            .by_exposure
            .entry(f.exposure_us)
            .or_insert_with(|| (vec![0.0; f.data.len()], 0));
        if sum.len() == f.data.len() {
            for (s, &v) in sum.iter_mut().zip(&f.data) {
                *s += v as f32;
            }
            *n += 1;
        }
    }

    /// The mean dark frame at exposure `e`, or at the exposure nearest to it; `None` without darks.
    fn mean(&self, e: u32) -> Option<Vec<f32>> {
        let (sum, n) = self
            .by_exposure
            .iter()
            .min_by_key(|(&k, _)| k.abs_diff(e))
            .map(|(_, v)| v)?;
        (*n > 0).then(|| sum.iter().map(|s| s / *n as f32).collect())
    }
}

/// The material's texels of one frame: the region `roi` of the 0° frame, looked up in a frame taken
/// with the table at `table_deg` (turned about `centre_px`, pixels, rig convention: origin at the
/// top-left pixel's corner), bilinearly; the mean `dark` subtracted and divided by `scale` (counts per
/// unit reflectance at this frame's exposure and LED). Rows bottom first, as abtf stores them;
/// outside the frame 0. A grey frame gives grey texels.
pub fn placed(
    frame: &Frame,
    dark: Option<&[f32]>,
    roi: ScheduleRoi,
    centre_px: (f64, f64),
    table_deg: f64,
    scale: f64,
) -> LinearImage {
    let (s, c) = table_deg.to_radians().sin_cos();
    let ch = frame.channels as usize;
    let (w, h) = (frame.width as i64, frame.height as i64);
    let sample = |x: i64, y: i64, k: usize| -> f64 {
        if x < 0 || y < 0 || x >= w || y >= h {
            return 0.0;
        }
        let i = (y * w + x) as usize * ch + k;
        frame.data[i] as f64 - dark.map_or(0.0, |d| d[i] as f64)
    };
    let mut texels = Vec::with_capacity(roi.width as usize * roi.height as usize);
    for y in (roi.y..roi.y + roi.height).rev() {
        for x in roi.x..roi.x + roi.width {
            // The table turned by R moves the sample by +R about the centre (counter-clockwise seen
            // from above; in the picture, y down: [[c, s], [−s, c]]).
            let (dx, dy) = (x as f64 + 0.5 - centre_px.0, y as f64 + 0.5 - centre_px.1);
            let (px, py) = (
                centre_px.0 + c * dx + s * dy - 0.5,
                centre_px.1 - s * dx + c * dy - 0.5,
            );
            let (x0, y0) = (px.floor(), py.floor());
            let (fx, fy) = (px - x0, py - y0);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let mut v = [0f32; 4];
            for (k, out) in v.iter_mut().take(ch.min(3)).enumerate() {
                let top = sample(x0, y0, k) * (1.0 - fx) + sample(x0 + 1, y0, k) * fx;
                let bottom = sample(x0, y0 + 1, k) * (1.0 - fx) + sample(x0 + 1, y0 + 1, k) * fx;
                *out = ((top * (1.0 - fy) + bottom * fy) / scale) as f32;
            }
            if ch == 1 {
                v[1] = v[0];
                v[2] = v[0];
            }
            v[3] = 1.0;
            texels.push(v);
        }
    }
    LinearImage {
        width: roi.width,
        height: roi.height,
        texels,
    }
}

/// The worker's state: what it needs to make thumbnails and previews.
struct Builder {
    dir: PathBuf,
    schedule: Schedule,
    centre_px: (f64, f64),
    /// θ ring (index into the ascending rings) of each schedule LED, by arc index.
    ring_of: BTreeMap<u32, usize>,
    thumb: (u32, u32),
    darks: Darks,
    /// The angle the table reported, per rotation begun.
    reached: BTreeMap<u32, f64>,
    /// Frames taken in per rotation.
    per_rotation: BTreeMap<u32, u32>,
    /// The nominal-exposure LED frame of (rotation, ring).
    led_frames: BTreeMap<(u32, usize), JournalEntry>,
    previous: Option<Arc<Preview>>,
    temp: tempfile::TempDir,
}

impl Builder {
    fn new(dir: &Path, schedule: Schedule) -> Result<Builder> {
        let rings = rings(&schedule);
        let ring_of = schedule
            .leds
            .iter()
            .map(|l| {
                let t = rings
                    .iter()
                    .position(|&r| r == l.theta_deg as f32)
                    .expect("every LED is a ring");
                (l.index, t)
            })
            .collect();
        let calibrated = dir.join("calibration.json");
        // None, or one that cannot be read (`process`'s to refuse): the preview makes do.
        let centre_px = Calibration::load(&calibrated).ok().map_or_else(
            || schedule.nominal_centre(),
            |c| (c.centre_px[0], c.centre_px[1]),
        );
        let r = schedule.roi;
        let layout = SheetLayout::of(r.width, r.height, THUMB, &[], &[], 1);
        let temp = tempfile::Builder::new()
            .prefix("abtf-view-live-")
            .tempdir()
            .context("cannot make the live view's temporary folder")?;
        Ok(Builder {
            dir: dir.to_path_buf(),
            schedule,
            centre_px,
            ring_of,
            thumb: (layout.thumb_w, layout.thumb_h),
            darks: Darks::default(),
            reached: BTreeMap::new(),
            per_rotation: BTreeMap::new(),
            led_frames: BTreeMap::new(),
            previous: None,
            temp,
        })
    }

    fn read(&self, e: &JournalEntry) -> Result<Frame> {
        read_frame(
            &self.dir.join(&e.file),
            e.meta.exposure_us,
            self.schedule.camera.bit_depth,
        )
        .with_context(|| format!("cannot read frame {}", e.index))
    }

    /// The texels of a reference or LED frame.
    fn texels(&self, e: &JournalEntry, frame: &Frame, reached: f64) -> LinearImage {
        let gain = match e.meta.kind {
            FrameKind::Led => e
                .meta
                .led
                .and_then(|l| self.schedule.led(l))
                .map_or(1.0, |l| l.gain),
            _ => 1.0,
        };
        let scale = self.schedule.counts_per_unit_per_us * e.meta.exposure_us as f64 * gain;
        let dark = self.darks.mean(e.meta.exposure_us);
        placed(
            frame,
            dark.as_deref(),
            self.schedule.roi,
            self.centre_px,
            reached,
            scale,
        )
    }

    /// Takes in one journaled frame: a dark one joins the mean, a reference or nominal-exposure LED
    /// frame gets its thumbnail.
    fn take(&mut self, e: &JournalEntry, live: &Live) -> Result<()> {
        let nominal = self.schedule.exposures_us[0];
        let cell = match (e.meta.kind, e.meta.rotation, e.meta.led) {
            (FrameKind::Dark, _, _) => {
                let f = self.read(e)?;
                self.darks.add(&f);
                None
            }
            (FrameKind::Reference, Some(j), _) => Some((0, j)),
            (FrameKind::Led, Some(j), Some(l)) if e.meta.exposure_us == nominal => {
                let t = self.ring_of.get(&l).copied().ok_or_else(|| {
                    CliError::msg(format!("frame {}: LED {l} is not the schedule's", e.index))
                })?;
                self.led_frames.insert((j, t), e.clone());
                Some((1 + t as u32, j))
            }
            _ => None,
        };
        let mut thumb = None;
        if let (Some((row, j)), Some(reached)) = (cell, e.meta.reached_deg) {
            self.reached.insert(j, reached);
            let frame = self.read(e)?;
            let img = self.texels(e, &frame, reached);
            thumb = Some((row, j, thumbnail(&img, self.thumb.0, self.thumb.1), reached));
        }
        if let Some(j) = e.meta.rotation {
            *self.per_rotation.entry(j).or_default() += 1;
        }
        let mut s = live.shown();
        s.frames_shown += 1;
        if let Some((row, j, pixels, reached)) = thumb {
            let phi = sample_phi_at(self.schedule.arc_azimuth(), reached);
            if let Some(c) = s.columns.get_mut(j as usize) {
                *c = Some(phi);
            }
            s.cells.insert((row, j), pixels);
        }
        Ok(())
    }

    /// The rotations every frame of which is taken in, ascending.
    fn complete(&self) -> Vec<u32> {
        let want = 1 + (self.schedule.leds.len() * self.schedule.exposures_us.len()) as u32;
        self.per_rotation
            .iter()
            .filter(|(_, &n)| n == want)
            .map(|(&j, _)| j)
            .collect()
    }

    /// Rebuilds the preview when a rotation is complete that it does not hold.
    fn rebuild_if_new(&mut self, live: &Live) -> Result<()> {
        let complete = self.complete();
        let held = self.previous.as_ref().map_or(0, |p| p.rotations.len());
        if complete.len() == held || complete.is_empty() {
            return Ok(());
        }
        let generation = live.shown().generation + 1;
        let Some(preview) = self.build(&complete, generation, &live.cancel)? else {
            return Ok(());
        };
        let preview = Arc::new(preview);
        self.previous = Some(preview.clone());
        let mut s = live.shown();
        s.generation = generation;
        s.previews.push_back(preview);
        while s.previews.len() > KEPT_PREVIEWS {
            s.previews.pop_front();
        }
        Ok(())
    }

    /// The preview of `rotations` (`None`: cancelled).
    fn build(
        &self,
        rotations: &[u32],
        generation: u64,
        cancel: &AtomicBool,
    ) -> Result<Option<Preview>> {
        let s = &self.schedule;
        let thetas = rings(s);
        // φ columns ascending, each with its rotation.
        let mut columns: Vec<(f32, u32)> = rotations
            .iter()
            .map(|&j| (sample_phi_at(s.arc_azimuth(), self.reached[&j]), j))
            .collect();
        columns.sort_by(|a, b| a.0.total_cmp(&b.0));
        let grid = AngleGrid::new(thetas.clone(), columns.iter().map(|c| c.0).collect())
            .map_err(|e| CliError::with_source("the rotations so far do not form a grid", e))?;
        let r = s.roi;
        let name = format!("{} (live preview {generation})", s.name);
        let metadata = Metadata {
            name: name.clone(),
            size_mm: s
                .size_mm
                .unwrap_or([100.0, 100.0 * r.height as f64 / r.width as f64]),
            cosine_included: true,
            software: concat!("abtf-cli ", env!("CARGO_PKG_VERSION")).into(),
            notes: PREVIEW_NOTE.into(),
            ..Metadata::default()
        };
        let opts = WriteOptions {
            texel_format: TexelFormat::Rgba16Float,
            // The page loads the coarsest mip first: a large ROI shows at once and sharpens.
            mips: true,
            metadata,
            ..WriteOptions::default()
        };
        let path = self.temp.path().join(format!("preview-{generation}.abtf"));
        let mut writer = Writer::create(&path, grid, r.width, r.height, opts)
            .context("cannot start writing the live preview")?;
        // The previous preview's layers, by rotation: read back instead of from the frames.
        let previous = match &self.previous {
            Some(p) => Some((
                p,
                NodeSource::new(&p.file).context("cannot read the last preview")?,
            )),
            None => None,
        };
        let old_column = |j: u32| -> Option<usize> {
            let p = previous.as_ref()?.0;
            let mut old: Vec<(f32, u32)> = p
                .rotations
                .iter()
                .map(|&k| (sample_phi_at(s.arc_azimuth(), self.reached[&k]), k))
                .collect();
            old.sort_by(|a, b| a.0.total_cmp(&b.0));
            old.iter().position(|c| c.1 == j)
        };
        let old_columns: Vec<Option<usize>> = columns.iter().map(|c| old_column(c.1)).collect();
        for t in 0..thetas.len() {
            for (&(_, j), old) in columns.iter().zip(&old_columns) {
                if cancel.load(Ordering::SeqCst) {
                    return Ok(None);
                }
                let layer = match (old, &previous) {
                    (Some(p), Some((file, source))) => {
                        let phis = file.rotations.len();
                        source
                            .node((t * phis + p) as u32)
                            .context("cannot read the last preview")?
                    }
                    _ => {
                        let e = &self.led_frames[&(j, t)];
                        let frame = self.read(e)?;
                        self.texels(e, &frame, self.reached[&j])
                    }
                };
                writer
                    .push_layer(&layer)
                    .context("cannot write the live preview")?;
            }
        }
        writer.finish().context("cannot finish the live preview")?;
        let file = MaterialFile::open(&path).context("cannot open the live preview")?;
        let mut held: Vec<u32> = rotations.to_vec();
        held.sort_unstable();
        Ok(Some(Preview {
            generation,
            rotations: held,
            name,
            file,
            path,
            sheet: OnceLock::new(),
        }))
    }
}

/// The live site: the live routes and the preview's.
struct LiveSite<'a> {
    live: &'a Live,
    /// `abtf view`'s page for one file.
    page: String,
}

impl Site for LiveSite<'_> {
    fn site(&self) -> routes::Site {
        routes::Site::Live
    }

    fn body(&self, route: &Route) -> std::result::Result<Body, Reject> {
        match route {
            Route::LivePage => Ok(Body::html(LIVE_PAGE)),
            Route::LiveStatus => Ok(Body {
                bytes: serde_json::to_vec_pretty(&self.live.status()).expect("status serialises"),
                content_type: "application/json",
            }),
            Route::LiveContactSheet => Ok(Body {
                bytes: self.live.contact_sheet().as_ref().clone(),
                content_type: "image/png",
            }),
            Route::Preview { generation, route } => {
                let p = self.live.preview(*generation)?;
                match **route {
                    Route::Page => Ok(Body::html(&self.page)),
                    Route::ContactSheet { .. } => {
                        let png = p.sheet.get_or_init(|| contact_sheet_png(&p.file, &p.name));
                        Ok(Body {
                            bytes: png.clone().map_err(|e| Reject {
                                status: 500,
                                reason: e,
                            })?,
                            content_type: "image/png",
                        })
                    }
                    _ => file_body(&Served::new(0, &p.name, &p.file), route),
                }
            }
            _ => Err(Reject {
                status: 404,
                reason: "not found".into(),
            }),
        }
    }
}

/// Runs `command` (`scan` or `simulate` with `--view`) with the live view beside it: serves until
/// Ctrl-C after a complete scan (module docs).
pub fn run(command: Command, view: &LiveView, quiet: bool) -> Result<()> {
    let name = command.name();
    let listener = Listener::bind(view.view_port, "--view-port")?;
    let url = listener.url();
    let (live, queue) = Live::new(name);

    // One handler for the whole run: during the scan it is `scan`'s (LEDs off, exit 130), after it
    // it stops the server.
    let serving = Arc::new(AtomicBool::new(false));
    let (stop_tx, stop_rx) = std::sync::mpsc::channel::<()>();
    {
        let serving = serving.clone();
        let stop_tx = stop_tx.clone();
        ctrlc::set_handler(move || {
            if serving.load(Ordering::SeqCst) {
                let _ = stop_tx.send(());
            } else {
                abtf_capture::rig::safety::all_leds_off_everywhere();
                note!("interrupted: rig LEDs switched off");
                std::process::exit(abtf_capture::rig::safety::INTERRUPTED_EXIT_CODE);
            }
        })
        .map_err(|e| CliError::with_source("cannot catch Ctrl-C", e))?;
    }

    println!("abtf {name}: the session live at {url}");
    println!(
        "abtf {name}: the viewer runs during the scan and after it until Ctrl-C (Ctrl-C during the \
         scan stops the scan)"
    );
    let _ = std::io::stdout().flush();
    let _launch = if view.view_no_open {
        None
    } else {
        open_browser(&url)
    };
    let site = LiveSite {
        live: &live,
        page: page(1),
    };
    let hooks = ScanHooks {
        observer: Some(Observer(live.clone())),
        ctrlc_handled: true,
    };
    let scanned = std::thread::scope(|s| {
        let (listener, site, live_ref) = (&listener, &site, &*live);
        s.spawn(move || {
            serve(listener, site, &stop_rx);
            // The server is done: so is the worker (a rebuild under way stops between layers).
            live_ref.close(true);
        });
        s.spawn(|| live.work(queue));
        let scanned = abtf_capture::commands::run_with(command, quiet, &hooks);
        live.scan_ended(scanned.is_ok());
        if scanned.is_ok() {
            serving.store(true, Ordering::SeqCst);
            println!("abtf {name}: scan complete; the viewer stays up until Ctrl-C");
            let _ = std::io::stdout().flush();
        } else {
            let _ = stop_tx.send(());
        }
        // The scope ends when the server stops: Ctrl-C, or the failed scan's own stop.
        scanned
    });
    if scanned.is_ok() {
        println!("abtf {name}: viewer stopped");
    }
    scanned
}

#[cfg(test)]
mod tests {
    use super::*;
    use abtf_capture::session::{
        CameraInfo, FrameMeta, ReferenceLighting, ScheduleLed, SessionWriter,
    };

    /// A 16 × 16 grey camera, three LEDs (θ 60, 10, 35: not in θ order), three rotations, one dark
    /// frame; the ROI a centred 6 × 6 square (inside every turned frame).
    fn schedule() -> Schedule {
        let led = |index, theta_deg| ScheduleLed {
            index,
            theta_deg,
            gain: 1.0,
        };
        Schedule {
            name: "live".into(),
            leds: vec![led(7, 60.0), led(1, 10.0), led(4, 35.0)],
            table_deg: vec![0.0, 120.0, 240.0],
            exposures_us: vec![10_000],
            reference: ReferenceLighting {
                led: 1,
                theta_deg: 10.0,
                exposure_us: 10_000,
            },
            dark_frames: 1,
            roi: ScheduleRoi {
                x: 5,
                y: 5,
                width: 6,
                height: 6,
            },
            camera: CameraInfo {
                description: "test".into(),
                width: 16,
                height: 16,
                bit_depth: 16,
            },
            rig: "test".into(),
            counts_per_unit_per_us: 0.2,
            centre_px: None,
            size_mm: None,
            flat: None,
            arc_azimuth_deg: None,
            target: None,
        }
    }

    /// Counts of frame `meta`: 50 dark; a lit frame 50 + 200 × (1 + LED index) + 20 × rotation, so
    /// its reflectance is (1 + LED) / 10 + rotation / 100 (scale 0.2 × 10 000 µs).
    fn counts(meta: &FrameMeta) -> u16 {
        match (meta.kind, meta.led, meta.rotation) {
            (FrameKind::Dark, _, _) => 50,
            (_, Some(l), Some(j)) => 50 + 200 * (1 + l as u16) + 20 * j as u16,
            _ => unreachable!(),
        }
    }

    fn reflectance(led: u32, rotation: u32) -> f32 {
        (1 + led) as f32 / 10.0 + rotation as f32 / 100.0
    }

    /// Runs the whole scan through the live view frame by frame, calling `after` with the live view
    /// and the number of frames journaled after each one (the worker's work done in between).
    fn scan(after: &mut dyn FnMut(&Live, usize)) {
        let dir = tempfile::tempdir().unwrap();
        let session = dir.path().join("s");
        let schedule = schedule();
        let mut writer = SessionWriter::create_or_resume(&session, &schedule).unwrap();
        let (live, queue) = Live::new("scan");
        let mut builder = None;
        let mut drain = |live: &Live| {
            while let Ok(w) = queue.try_recv() {
                live.handle(&mut builder, w);
            }
        };
        live.started(&session, &schedule, &[]);
        drain(&live);
        after(&live, 0);
        for (k, mut meta) in schedule.capture_order().into_iter().enumerate() {
            meta.reached_deg = meta.commanded_deg.filter(|_| meta.rotation.is_some());
            let frame = Frame {
                width: 16,
                height: 16,
                channels: 1,
                bit_depth: 16,
                data: vec![counts(&meta); 256],
                exposure_us: meta.exposure_us,
            };
            let entry = writer.append(&meta, &frame).unwrap();
            live.journaled(&entry, &frame);
            drain(&live);
            after(&live, k + 1);
        }
        live.scan_ended(true);
        after(&live, usize::MAX);
    }

    fn png_size(png: &[u8]) -> (u32, u32) {
        let img = image::load_from_memory(png).unwrap();
        (img.width(), img.height())
    }

    #[test]
    fn the_status_counts_frames_and_rotations_and_the_preview_comes_with_each_complete_rotation() {
        // 1 dark frame, then per rotation a reference and 3 LED frames.
        let mut seen = Vec::new();
        scan(&mut |live, k| {
            let s = live.status();
            if k == usize::MAX {
                assert_eq!(s["state"], "complete");
                return;
            }
            assert_eq!(s["state"], "scanning");
            assert_eq!(s["frames_expected"], 13);
            assert_eq!(s["frames_journaled"], k as u64);
            assert_eq!(s["frames_shown"], k as u64, "the worker keeps up");
            let complete = k.saturating_sub(1) / 4;
            assert_eq!(s["rotations_complete"], complete as u64, "after {k} frames");
            assert_eq!(s["rotations_expected"], 3);
            assert_eq!(
                s["grid"]["theta_deg"],
                serde_json::json!([10.0, 35.0, 60.0])
            );
            // φ = −R mod 360 of the complete rotations, ascending.
            let phis: Vec<f64> = [0.0, 240.0, 120.0][..complete].to_vec();
            let mut sorted = phis.clone();
            sorted.sort_by(f64::total_cmp);
            assert_eq!(
                s["grid"]["phi_deg"],
                serde_json::json!(sorted),
                "after {k} frames"
            );
            // One rebuild per complete rotation, generation counting them.
            assert_eq!(s["generation"], complete as u64);
            if complete == 0 {
                assert!(s["preview"].is_null());
                assert_eq!(live.preview(1).unwrap_err().status, 404);
            } else {
                assert_eq!(s["preview"]["generation"], complete as u64);
                assert_eq!(s["preview"]["page"], format!("preview/{complete}/"));
                assert_eq!(
                    s["preview"]["rotations"],
                    serde_json::json!((0..complete as u32).collect::<Vec<_>>())
                );
            }
            assert!(s["problem"].is_null(), "{}", s["problem"]);
            seen.push(k);
        });
        assert_eq!(seen, (0..=13).collect::<Vec<_>>());
    }

    #[test]
    fn each_preview_holds_the_complete_rotations_on_their_grid_with_the_frames_reflectance() {
        let mut checked = 0;
        scan(&mut |live, k| {
            if k == 0 || k == usize::MAX || (k - 1) % 4 != 0 {
                return;
            }
            let complete = ((k - 1) / 4) as u32;
            if complete == 0 {
                return;
            }
            let p = live.preview(complete as u64).unwrap();
            let grid = p.file.grid();
            assert_eq!(grid.theta_deg(), [10.0, 35.0, 60.0]);
            // Rotation j is at φ = −120 j mod 360, ascending: 0 (j 0), 120 (j 2), 240 (j 1).
            let by_phi: Vec<u32> = match complete {
                1 => vec![0],
                2 => vec![0, 1],
                _ => vec![0, 2, 1],
            };
            assert_eq!(grid.phi_count() as usize, by_phi.len());
            assert_eq!((p.file.width(), p.file.height()), (6, 6));
            let source = NodeSource::new(&p.file).unwrap();
            // θ rings ascending are LEDs 1 (10°), 4 (35°), 7 (60°).
            for (t, led) in [1, 4, 7].into_iter().enumerate() {
                for (c, &j) in by_phi.iter().enumerate() {
                    let node = source.node((t * by_phi.len() + c) as u32).unwrap();
                    let want = reflectance(led, j);
                    for texel in &node.texels {
                        assert!(
                            (texel[0] - want).abs() < 2e-3 && texel[0] == texel[2],
                            "preview {complete}, LED {led}, rotation {j}: {texel:?}, want {want}"
                        );
                    }
                }
            }
            checked += 1;
        });
        assert_eq!(checked, 3, "previews 1, 2 and 3");
    }

    #[test]
    fn the_contact_sheet_grows_a_column_per_rotation_begun_and_fills_in_frame_by_frame() {
        let mut sizes = Vec::new();
        let mut lit = Vec::new();
        scan(&mut |live, k| {
            if k == usize::MAX {
                return;
            }
            let png = live.contact_sheet();
            sizes.push(png_size(&png));
            let img = image::load_from_memory(&png).unwrap().to_rgb8();
            // Thumbnail pixels are grey (the frames are); the labels are not.
            lit.push(
                img.pixels()
                    .filter(|p| p.0[0] == p.0[1] && p.0[1] == p.0[2] && p.0[0] > 40)
                    .count(),
            );
        });
        let layout = SheetLayout::of(6, 6, THUMB, &[10.0, 35.0, 60.0], &[0.0], 4);
        let one = layout.size();
        let col = THUMB + crate::contact_sheet::PAD;
        // Before rotation 0 begins (the dark frame): one empty column.
        assert_eq!(sizes[0], one);
        assert_eq!(sizes[1], one);
        assert_eq!(lit[1], 0);
        // Rotation 1 begins with frame 6, rotation 2 with frame 10.
        assert_eq!(sizes[5], one);
        assert_eq!(sizes[6], (one.0 + col, one.1));
        assert_eq!(sizes[10], (one.0 + 2 * col, one.1));
        // Every reference or LED frame adds one thumbnail.
        let thumb = (THUMB * THUMB) as usize;
        for (k, &n) in lit.iter().enumerate().skip(2) {
            assert_eq!(n, (k - 1) * thumb, "after {k} frames");
        }
    }

    #[test]
    fn a_frame_taken_at_a_turned_table_is_turned_back_onto_the_0_degree_frame() {
        // A 9 × 9 grey frame, one bright pixel at (6, 3); the table at 90° about the centre (4.5, 4.5).
        let mut data = vec![0u16; 81];
        data[3 * 9 + 6] = 1000;
        let frame = Frame {
            width: 9,
            height: 9,
            channels: 1,
            bit_depth: 16,
            data,
            exposure_us: 1,
        };
        let all = ScheduleRoi {
            x: 0,
            y: 0,
            width: 9,
            height: 9,
        };
        let at = |img: &LinearImage, x: u32, y: u32| img.texels[((8 - y) * 9 + x) as usize][0];
        // At 0° the material is the frame itself (rows bottom first), divided by the scale.
        let still = placed(&frame, None, all, (4.5, 4.5), 0.0, 10.0);
        assert_eq!(at(&still, 6, 3), 100.0);
        assert_eq!(still.texels.iter().filter(|t| t[0] != 0.0).count(), 1);
        // The table turned by +90° (counter-clockwise seen from above) carried the sample point at
        // (5, 6) of the 0° frame to (6, 3): that is where its texel is found.
        let turned = placed(&frame, None, all, (4.5, 4.5), 90.0, 10.0);
        assert!(
            (at(&turned, 5, 6) - 100.0).abs() < 1e-3,
            "{:?}",
            turned.texels
        );
        assert!(turned.texels.iter().all(|t| t[0] == t[1] && t[3] == 1.0));
        // The dark is subtracted first.
        let dark = vec![10.0; 81];
        let darker = placed(&frame, Some(&dark), all, (4.5, 4.5), 0.0, 10.0);
        assert_eq!((at(&darker, 6, 3), at(&darker, 0, 0)), (99.0, -1.0));
    }
}
