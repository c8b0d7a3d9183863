//! `abtf process DIR --out X.abtf`: a raw session (capture/SESSION.md) → a registered, corrected,
//! cropped material file.
//!
//! [`process`] runs these stages in order, one private function each:
//!
//! 1. `open`: check everything cheap first — the session against its schedule, every frame's header and
//!    size — and load the calibration; `inputs`: the darks, each LED's colour correction, the
//!    flat-field frames and the LED gains.
//! 2. `locate`: register each rotation's reference-lighting frame onto the reference frame of the
//!    rotation nearest 0° ([`crate::register`]), starting from the reached angles and the rotation
//!    centre (`--calibration`, DIR/calibration.json, the schedule's nominal centre, else the image centre).
//! 3. `locate` then places every rotation as a turn about one centre by its reported angle — the
//!    calibrated centre, or the one fitted to all registrations — and bounds the placement's error
//!    ([`crate::geometry`]); `crop_and_grid` checks the ROI lies inside every rotated frame (the error
//!    says by how much) and makes the angle grid.
//! 4. `correct_and_warp`, per rotation (one at a time: bounded memory), in parallel over its LEDs:
//!    dark subtraction (mean of the dark frames at the same exposure), conversion to reflectance
//!    `(counts − dark) / (counts_per_unit_per_us · exposure · LED gain)`, an HDR merge of brackets
//!    (unsaturated samples, weighted by exposure), the colour correction where the calibration has one
//!    (each LED's white balance, then the matrix to linear Rec. 709, D65: [`crate::colour`]), then one
//!    warp per frame straight into the ROI (32-bit float). Each result goes to a scratch file, because
//!    the file wants layers θ-major while a scan delivers them rotation by rotation.
//! 5. `summarise` what was done, its `metadata`, and `write_file`: stream the layers into
//!    [`abtf::Writer`] (temporary name, renamed at the end). Any error drops the writer and the
//!    scratch folder: no output is left.
//!
//! φ: a table turned by R shows the sample lit from azimuth α − R (α: the arc's lab azimuth, the schedule's
//! `arc_azimuth_deg`, 0 by default), so rotation j's images are stored at φ = (α − reached_j) mod 360 —
//! the angle the table reported, not the one commanded — and the grid's φ list is the sorted set of
//! those.

use crate::camera::Frame;
use crate::colour::correction::ColourCorrection;
use crate::error::{CliError, Context, Result};
use crate::geometry::{Geometry, GeometryOptions, Placement, RotationCheck, Uncertainty};
use crate::progress::Progress;
use crate::register::{self, GrayFrame, Model, Transform};
use crate::session::{Calibration, JournalEntry, Session};
use abtf::{AngleGrid, Compression, LinearImage, Metadata, TexelFormat, WriteOptions, Writer};
use opencv::core::Mat;
use opencv::imgproc;
use opencv::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How each frame is resampled (once) into the 0° frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resampling {
    /// Bilinear: smooths noise, blurs fine texture slightly.
    Linear,
    /// Lanczos (8 × 8 taps): keeps fine texture.
    Lanczos4,
}

impl Resampling {
    fn cv_flag(self) -> i32 {
        match self {
            Resampling::Linear => imgproc::INTER_LINEAR,
            Resampling::Lanczos4 => imgproc::INTER_LANCZOS4,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Resampling::Linear => "linear",
            Resampling::Lanczos4 => "lanczos4",
        }
    }
}

/// What `abtf process` was asked to do.
#[derive(Clone, Debug)]
pub struct ProcessOptions {
    pub session: PathBuf,
    pub out: PathBuf,
    pub model: Model,
    pub resampling: Resampling,
    pub texel_format: TexelFormat,
    /// Store BC7 / BC6H blocks instead (`texel_format` is then the blocks' decoded format).
    pub block: Option<abtf::BlockFormat>,
    pub block_quality: abtf::BlockQuality,
    pub compression: Compression,
    pub mips: bool,
    /// A calibration file to use instead of DIR/calibration.json.
    pub calibration: Option<PathBuf>,
    /// Where to store the rotation centre fitted from the registrations, for later scans.
    pub save_calibration: Option<PathBuf>,
    /// Frame → 0° transforms to use instead of registering, one per rotation in schedule order (OpenCV
    /// coordinates): for re-processing with geometry known from elsewhere, and for measuring what the
    /// corrections and resampling alone cost.
    pub known_transforms: Option<Vec<Transform>>,
    /// Refine each rotation's flow + RANSAC transform with ECC (Euclidean, gradient magnitude, masked,
    /// full resolution only) started from it: the most accurate registration (docs/capture.md) at a
    /// few seconds per rotation — still one registration per rotation, not per frame.
    pub refine_ecc: bool,
    /// A session folder of a white diffuse target shot with the same LEDs and camera (`--flat`): its LED
    /// frames (every rotation, every exposure) give each LED's flat field. Overrides flat frames in
    /// the session itself (the schedule's `flat`).
    pub flat: Option<PathBuf>,
    /// The white target's reflectance factor when the flat session's schedule does not state one.
    pub flat_reflectance: f64,
    /// Gaussian smoothing of each flat (σ, pixels): vignetting and LED beams are smooth, the white
    /// frames' noise is not. 0: none.
    pub flat_sigma_px: f64,
    /// Ignore the session's own flat frames (to measure what the flat field corrects).
    pub no_flat: bool,
    /// Ignore the calibration's colour correction (store camera colour; `abtf calibrate` measures a
    /// colour target this way).
    pub no_colour: bool,
    /// Warn when the geometry's uncertainty exceeds this, pixels.
    pub uncertainty_limit_px: f64,
    /// How registered frames are placed (without a calibration).
    pub placement: Placement,
    pub quiet: bool,
}

impl ProcessOptions {
    /// Defaults: similarity registration, Lanczos resampling, half-float texels, no compression.
    pub fn new(session: impl Into<PathBuf>, out: impl Into<PathBuf>) -> Self {
        ProcessOptions {
            session: session.into(),
            out: out.into(),
            model: Model::Similarity,
            resampling: Resampling::Lanczos4,
            texel_format: TexelFormat::Rgba16Float,
            block: None,
            block_quality: abtf::BlockQuality::Default,
            compression: Compression::None,
            mips: false,
            calibration: None,
            save_calibration: None,
            known_transforms: None,
            refine_ecc: false,
            flat: None,
            flat_reflectance: 0.99,
            flat_sigma_px: 3.0,
            no_flat: false,
            no_colour: false,
            uncertainty_limit_px: crate::geometry::DEFAULT_UNCERTAINTY_LIMIT_PX,
            placement: Placement::Turntable,
            quiet: true,
        }
    }
}

/// One rotation's registration, as reported and stored in the metadata.
#[derive(Clone, Debug, Serialize)]
pub struct RotationReport {
    pub rotation: u32,
    pub commanded_deg: f64,
    pub reached_deg: f64,
    /// Where its images are stored: (α − reached) mod 360, α the arc's lab azimuth.
    pub phi_deg: f32,
    /// RMS distance of the inlier corners from the transform used for registration, pixels (0 for the
    /// base rotation). Their scatter only: it does not show a bias that moves them all alike.
    pub residual_px: f64,
    pub inliers: usize,
    pub tracked: usize,
    /// How well this rotation's place is known, and the estimates that say so.
    #[serde(flatten)]
    pub check: RotationCheck,
    /// Frame of this rotation → the 0° frame (OpenCV pixel coordinates), row-major 3 × 3.
    pub transform: [[f64; 3]; 3],
}

/// What was written.
#[derive(Clone, Debug, Serialize)]
pub struct Processed {
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    /// The rotation centre the registration started from, pixels (rig convention).
    pub prior_centre_px: [f64; 2],
    /// The rotation centre used, pixels (rig convention): the calibrated one, or the one fitted from
    /// the registrations.
    pub centre_px: [f64; 2],
    /// The rotation centre the registrations alone give, pixels (rig convention).
    pub registered_centre_px: [f64; 2],
    /// Where each rotation's place came from: `registration` or `calibration`.
    pub geometry: &'static str,
    /// How frames were placed: `turntable` (centre + reported angles) or `registered`.
    pub placement: &'static str,
    /// A bound on the geometry's error over the ROI, worst rotation (crate::geometry).
    pub uncertainty: Uncertainty,
    pub model: &'static str,
    pub rotations: Vec<RotationReport>,
    pub corrections: Vec<String>,
    /// Set when the uncertainty exceeds the limit: what it is and what to do.
    pub warning: Option<String>,
    /// Where the time went (wall clock).
    pub timings: Timings,
}

/// Wall-clock seconds of each phase of [`process`].
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    /// Opening the session, checking every frame's header, loading darks (and flats).
    pub setup_s: f64,
    /// Registering every rotation's reference frame (parallel over rotations).
    pub registration_s: f64,
    /// Loading, correcting and warping every LED frame (parallel over LEDs).
    pub corrections_s: f64,
    /// Writing the file from the scratch layers.
    pub write_s: f64,
    pub total_s: f64,
    /// LED frames processed (brackets count once per exposure).
    pub led_frames: usize,
}

impl Processed {
    /// The transform of rotation `j` as a [`Transform`].
    pub fn transform(&self, j: usize) -> Transform {
        Transform {
            m: self.rotations[j].transform,
        }
    }
}

/// The scratch folder that holds processed layers until they are written; removed on drop.
///
/// It is made by `tempfile` next to the output (`.NAME.XXXXXX.work`, an unpredictable name created with
/// `mkdir`, so a planted folder or symlink is never used; mode 0700 on Unix), and its files are
/// created with `O_EXCL` (`create_new`): nothing in it is opened through a symlink. Nothing resumes
/// from it — a run that stops loses its scratch — so no name needs to be stable across runs.
struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn create(out: &Path) -> Result<Scratch> {
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let parent = match out.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut builder = tempfile::Builder::new();
        let prefix = format!(".{name}.");
        builder.prefix(&prefix).suffix(".work");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o700));
        }
        let dir = builder.tempdir_in(parent).with_context(|| {
            format!(
                "cannot create a scratch folder in {} for {}",
                parent.display(),
                out.display()
            )
        })?;
        Ok(Scratch { dir })
    }

    fn path(&self, led: usize, rotation: usize) -> PathBuf {
        self.dir.path().join(format!("{led}-{rotation}.f32"))
    }

    fn flat_path(&self, led: usize) -> PathBuf {
        self.dir.path().join(format!("flat-{led}.f32"))
    }
}

/// Creates a scratch file that must not exist yet (`O_EXCL`: never through a symlink) and writes it.
fn write_scratch_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .and_then(|mut f| f.write_all(bytes))
        .with_context(|| format!("cannot write the scratch file {}", path.display()))
}

/// Reads a scratch file that must hold exactly `expected` bytes; an empty or truncated one (or one of
/// another size) is an error naming it.
fn read_scratch_file(path: &Path, expected: usize) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .with_context(|| format!("cannot read the scratch file {}", path.display()))?;
    if bytes.len() != expected {
        return Err(CliError::msg(format!(
            "the scratch file {} is {}: {} bytes, expected {expected}",
            path.display(),
            if bytes.is_empty() {
                "empty"
            } else if bytes.len() < expected {
                "truncated"
            } else {
                "too long"
            },
            bytes.len()
        )));
    }
    Ok(bytes)
}

/// Linear RGB (or grey) planes of one frame, f32, top row first.
struct Planes {
    width: u32,
    height: u32,
    planes: Vec<Vec<f32>>,
}

/// Mean dark frame per exposure (per sample, interleaved like the frames).
struct Darks {
    by_exposure: BTreeMap<u32, Vec<f32>>,
    channels: u8,
}

impl Darks {
    fn load(session: &Session) -> Result<Darks> {
        let mut by_exposure = BTreeMap::new();
        let mut channels = 0;
        for (&e, frames) in &session.darks {
            let mut sum: Vec<f64> = Vec::new();
            for f in frames {
                let frame = session.load(f)?;
                if sum.is_empty() {
                    sum = vec![0.0; frame.data.len()];
                    channels = frame.channels;
                }
                if frame.data.len() != sum.len() {
                    return Err(CliError::msg(format!(
                        "dark frame {} has {} channels, the others {channels}",
                        f.index, frame.channels
                    )));
                }
                for (s, &v) in sum.iter_mut().zip(&frame.data) {
                    *s += v as f64;
                }
            }
            let n = frames.len() as f64;
            by_exposure.insert(e, sum.into_iter().map(|s| (s / n) as f32).collect());
        }
        Ok(Darks {
            by_exposure,
            channels,
        })
    }

    /// The dark frame at exposure `e`, or the one nearest to it.
    fn at(&self, e: u32) -> &[f32] {
        self.by_exposure
            .iter()
            .min_by_key(|(&k, _)| k.abs_diff(e))
            .map(|(_, v)| v.as_slice())
            .expect("a session has dark frames")
    }
}

/// Dark-subtracted reflectance planes of a bracket of frames of one (rotation, LED), merged: each pixel
/// is Σ(counts − dark) / (scale · Σ exposure) over the frames where no channel is saturated; where all
/// are, the shortest exposure's (clipped) value.
///
/// With a flat field (`flat`: per channel, counts per µs per unit reflectance at each pixel), each
/// pixel's own `flat` value replaces `scale`.
fn reflectance(
    frames: &[Frame],
    darks: &Darks,
    scale: f64,
    flat: Option<&[Vec<f32>]>,
    entries: &[JournalEntry],
) -> Result<Planes> {
    let f0 = &frames[0];
    let (w, h, ch) = (f0.width, f0.height, f0.channels as usize);
    if darks.channels as usize != ch {
        return Err(CliError::msg(format!(
            "frame {} has {ch} channels but the dark frames {}",
            entries[0].index, darks.channels
        )));
    }
    for (f, e) in frames.iter().zip(entries) {
        if f.channels as usize != ch {
            return Err(CliError::msg(format!(
                "frame {} has {} channels, frame {} {ch}",
                e.index, f.channels, entries[0].index
            )));
        }
    }
    let sat = (f0.max_value() as f32 * 0.98) as u16;
    let shortest = (0..frames.len())
        .min_by_key(|&i| frames[i].exposure_us)
        .expect("a bracket has frames");
    let n = (w * h) as usize;
    let mut planes = vec![vec![0f32; n]; ch];
    let dark: Vec<&[f32]> = frames.iter().map(|f| darks.at(f.exposure_us)).collect();
    for px in 0..n {
        let (mut sum, mut exposure) = ([0f64; 3], 0f64);
        for (f, d) in frames.iter().zip(&dark) {
            let s = &f.data[px * ch..px * ch + ch];
            if s.iter().any(|&v| v >= sat) && frames.len() > 1 {
                continue;
            }
            for c in 0..ch {
                sum[c] += s[c] as f64 - d[px * ch + c] as f64;
            }
            exposure += f.exposure_us as f64;
        }
        if exposure == 0.0 {
            let f = &frames[shortest];
            for c in 0..ch {
                sum[c] = f.data[px * ch + c] as f64 - dark[shortest][px * ch + c] as f64;
            }
            exposure = f.exposure_us as f64;
        }
        for c in 0..ch {
            let k = flat.map_or(scale, |f| f[c][px] as f64);
            planes[c][px] = (sum[c] / (k * exposure)) as f32;
        }
    }
    Ok(Planes {
        width: w,
        height: h,
        planes,
    })
}

/// The reference frame of a rotation as a luminance image with its saturated pixels flagged.
fn reference_gray(session: &Session, e: &JournalEntry, darks: &Darks) -> Result<GrayFrame> {
    let frame = session.load(e)?;
    let ch = frame.channels as usize;
    let dark = darks.at(frame.exposure_us);
    if dark.len() != frame.data.len() {
        return Err(CliError::msg(format!(
            "reference frame {} has {ch} channels but the dark frames {}",
            e.index, darks.channels
        )));
    }
    let sat = (frame.max_value() as f32 * 0.98) as u16;
    let n = (frame.width * frame.height) as usize;
    let mut data = Vec::with_capacity(n);
    let mut bad = Vec::with_capacity(n);
    for px in 0..n {
        let s = &frame.data[px * ch..px * ch + ch];
        let d = &dark[px * ch..px * ch + ch];
        let sum: f32 = s.iter().zip(d).map(|(&v, &d)| v as f32 - d).sum();
        data.push(sum / ch as f32);
        bad.push(s.iter().any(|&v| v >= sat) as u8);
    }
    Ok(GrayFrame {
        width: frame.width,
        height: frame.height,
        data,
        bad,
    })
}

/// The session's geometry (crate::geometry) from its reference frames, dark-subtracted: what
/// `abtf calibrate` measures, without processing the LED frames.
pub fn solve_geometry(session: &Session, o: &GeometryOptions) -> Result<Geometry> {
    let darks = Darks::load(session)?;
    crate::geometry::solve(session, &|e| reference_gray(session, e, &darks), o)
}

/// The reference (or any) frames of a session as dark-subtracted luminance with saturated pixels
/// flagged — what [`register::register`] and the comparison methods take (benchmarks, tools).
pub fn gray_frames(session: &Session, entries: &[&JournalEntry]) -> Result<Vec<GrayFrame>> {
    let darks = Darks::load(session)?;
    entries
        .iter()
        .map(|e| reference_gray(session, e, &darks))
        .collect()
}

/// One LED's flat field from frames of a white diffuse target of reflectance factor `rho` (cosine of
/// `theta_deg` included, as for a Lambertian target): per channel, the mean of (counts − dark) /
/// exposure over the frames, divided by ρ·cos θ and smoothed — counts per µs per unit reflectance at
/// each pixel, which replaces `counts_per_unit_per_us · LED gain` for that LED's frames.
fn build_flat(
    session: &Session,
    darks: &Darks,
    entries: &[&JournalEntry],
    theta_deg: f64,
    rho: f64,
    sigma_px: f64,
    led: u32,
) -> Result<Vec<Vec<f32>>> {
    let mut sum: Vec<Vec<f64>> = Vec::new();
    let (mut w, mut h) = (0, 0);
    let mut saturated = 0usize;
    for e in entries {
        let f = session.load(e)?;
        let ch = f.channels as usize;
        let dark = darks.at(f.exposure_us);
        if dark.len() != f.data.len() {
            return Err(CliError::msg(format!(
                "flat frame {} has {ch} channels but the dark frames {}",
                e.index, darks.channels
            )));
        }
        if sum.is_empty() {
            sum = vec![vec![0.0; (f.width * f.height) as usize]; ch];
            (w, h) = (f.width, f.height);
        }
        if sum.len() != ch || (f.width, f.height) != (w, h) {
            return Err(CliError::msg(format!(
                "flat frame {} differs in size or channels from the other flat frames of LED {led}",
                e.index
            )));
        }
        let sat = (f.max_value() as f32 * 0.98) as u16;
        let t = f.exposure_us as f64;
        for (i, (&v, &d)) in f.data.iter().zip(dark).enumerate() {
            saturated += (v >= sat) as usize;
            sum[i % ch][i / ch] += (v as f64 - d as f64) / t;
        }
    }
    let n = entries.len() as f64;
    let total = (w * h) as usize * sum.len() * entries.len();
    if saturated * 1000 > total {
        return Err(CliError::msg(format!(
            "the flat frames of LED {led} are saturated in {saturated} of {total} samples: shoot the \
             white target with a shorter exposure"
        )));
    }
    let expected = rho * theta_deg.to_radians().cos();
    if expected.is_nan() || expected <= 1e-3 {
        return Err(CliError::msg(format!(
            "LED {led} at θ {theta_deg}° lights a white target of reflectance {rho} too little for a \
             flat field"
        )));
    }
    let mut planes = Vec::with_capacity(sum.len());
    for (c, plane) in sum.into_iter().enumerate() {
        let p: Vec<f32> = plane.iter().map(|&v| (v / n / expected) as f32).collect();
        let p = if sigma_px > 0.0 {
            let src = Mat::new_rows_cols_with_data(h as i32, w as i32, &p).map_err(register::cv)?;
            let mut dst = Mat::default();
            imgproc::gaussian_blur(
                &src,
                &mut dst,
                opencv::core::Size::new(0, 0),
                sigma_px,
                sigma_px,
                opencv::core::BORDER_REPLICATE,
            )
            .map_err(register::cv)?;
            dst.data_typed::<f32>().map_err(register::cv)?.to_vec()
        } else {
            p
        };
        let mut sorted: Vec<f32> = p.iter().step_by(97).copied().collect();
        sorted.sort_by(f32::total_cmp);
        let median = sorted[sorted.len() / 2];
        if let Some(i) = p.iter().position(|&v| v.is_nan() || v <= 0.02 * median) {
            return Err(CliError::msg(format!(
                "the flat field of LED {led} is dark at pixel ({}, {}) of channel {c} ({} against a \
                 median of {median}): the white target must fill the frame",
                i as u32 % w,
                i as u32 / w,
                p[i]
            )));
        }
        planes.push(p);
    }
    Ok(planes)
}

/// Planar f32 planes → a scratch file (little-endian, plane after plane).
fn write_planes(path: &Path, planes: &[Vec<f32>]) -> Result<()> {
    let mut bytes = Vec::with_capacity(planes.iter().map(|p| p.len() * 4).sum());
    for p in planes {
        for v in p {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    write_scratch_file(path, &bytes)
}

/// A scratch file of [`write_planes`] → `channels` planes of `plane_len` samples each; a file of any
/// other size (empty, truncated) is an error naming it.
fn read_planes(path: &Path, channels: usize, plane_len: usize) -> Result<Vec<Vec<f32>>> {
    let bytes = read_scratch_file(path, channels * plane_len * 4)?;
    if bytes.is_empty() {
        return Ok(vec![Vec::new(); channels]);
    }
    Ok(bytes
        .chunks_exact(plane_len * 4)
        .map(|c| {
            c.chunks_exact(4)
                .map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
                .collect()
        })
        .collect())
}

pub use crate::session::sample_phi;

/// How far (pixels) the ROI's corner pixel centres fall outside a frame when mapped by `to_frame`
/// (0° frame → that rotation's frame); 0 when inside.
pub fn roi_outside_px(
    roi: (u32, u32, u32, u32),
    to_frame: &Transform,
    width: u32,
    height: u32,
) -> f64 {
    let (x, y, w, h) = roi;
    let (x0, y0, x1, y1) = (x as f64, y as f64, (x + w - 1) as f64, (y + h - 1) as f64);
    let (xm, ym) = ((width - 1) as f64, (height - 1) as f64);
    [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
        .iter()
        .map(|&p| {
            let (u, v) = to_frame.apply(p);
            (-u).max(u - xm).max(-v).max(v - ym).max(0.0)
        })
        .fold(0.0, f64::max)
}

/// Runs the whole processing: the stages below in order, each phase's wall clock in
/// [`Processed::timings`].
pub fn process(opts: &ProcessOptions) -> Result<Processed> {
    let started = Instant::now();
    let mut timings = Timings::default();
    let opened = open(opts)?;
    let inputs = inputs(opts, &opened)?;
    timings.setup_s = started.elapsed().as_secs_f64();

    let phase = Instant::now();
    let geometry = locate(opts, &inputs)?;
    timings.registration_s = phase.elapsed().as_secs_f64();

    let phase = Instant::now();
    let layout = crop_and_grid(opts, &inputs, &geometry)?;
    let scratch = correct_and_warp(opts, &inputs, &layout)?;
    timings.corrections_s = phase.elapsed().as_secs_f64();
    timings.led_frames = inputs
        .session
        .rotations
        .iter()
        .map(|r| r.leds.iter().map(Vec::len).sum::<usize>())
        .sum();

    let phase = Instant::now();
    let mut processed = summarise(opts, &inputs, &geometry, &layout);
    let metadata = metadata(&inputs, &processed, opts.quiet);
    write_file(opts, &inputs, layout, &scratch, metadata)?;
    drop(scratch);
    timings.write_s = phase.elapsed().as_secs_f64();
    timings.total_s = started.elapsed().as_secs_f64();
    processed.timings = timings;

    if let Some(path) = &opts.save_calibration {
        saved_calibration(&inputs, &processed, &geometry).save(path)?;
    }
    Ok(processed)
}

/// What [`open`] gives: the folders and the calibration `process` reads, opened and checked.
struct Opened {
    session: Session,
    /// The flat-field session (`--flat`), if given.
    flat_session: Option<Session>,
    /// `--calibration`, else the session's own calibration.json, if any.
    calibration: Option<Calibration>,
}

/// Stage 1a, before anything is written: opens the session (and the flat-field session of
/// `--flat`), checks every frame's header against the schedule — darks, each rotation's reference and LED
/// frames, the session's flat frames — and loads the calibration.
///
/// Takes the options (the paths); gives [`Opened`]. Reads headers only, not the pixels.
fn open(opts: &ProcessOptions) -> Result<Opened> {
    let session = Session::open(&opts.session)?;
    let flat_session = match &opts.flat {
        Some(dir) => Some(
            Session::open(dir)
                .with_context(|| format!("the flat-field session {}", dir.display()))?,
        ),
        None => None,
    };
    let mut all: Vec<&JournalEntry> = session.darks.values().flatten().collect();
    for r in &session.rotations {
        all.push(&r.reference);
        all.extend(r.leds.iter().flatten());
    }
    all.extend(session.flats.iter().flatten());
    all.par_iter()
        .map(|e| session.check_header(e))
        .collect::<Result<Vec<()>>>()?;
    let calibration = match &opts.calibration {
        Some(p) => Some(Calibration::load(p)?),
        None => session.calibration.clone(),
    };
    Ok(Opened {
        session,
        flat_session,
        calibration,
    })
}

/// What [`inputs`] gives: everything the later stages take from the session and the calibration.
struct Inputs<'a> {
    session: &'a Session,
    calibration: Option<&'a Calibration>,
    /// Where registration starts: the calibrated centre, else the schedule's nominal one, pixels (rig
    /// convention).
    prior_centre: (f64, f64),
    /// The mean dark frame per exposure, counts.
    darks: Darks,
    /// The colour correction and each schedule LED's white-balance slot in it (schedule order); `None`: camera
    /// colour is stored.
    colour: Option<(&'a ColourCorrection, Vec<usize>)>,
    /// The frames each schedule LED's flat field is built from; `None`: no flat field.
    flat: Option<FlatFrames<'a>>,
    /// Each schedule LED's gain (the calibration's, else the schedule's), a factor on
    /// `counts_per_unit_per_us`.
    gains: Vec<f64>,
}

/// The white target's frames of each schedule LED, and where they come from.
struct FlatFrames<'a> {
    /// Per schedule LED (schedule order): every frame of it, all rotations and exposures.
    per_led: Vec<Vec<&'a JournalEntry>>,
    /// The white target's reflectance factor (0–1).
    reflectance: f64,
    /// The session the frames are in: the flat-field session, or the session itself.
    session: &'a Session,
    /// Whether that is the session itself (the schedule's `flat` frames) rather than `--flat`'s.
    own: bool,
}

/// Stage 1b: the inputs of the corrections — the prior centre, the darks (mean per exposure), the
/// colour correction with each LED's white balance (every schedule LED must have one), the flat-field
/// frames per LED (from `--flat`'s session, whose frames' headers it checks, else the session's own)
/// and the LED gains.
///
/// Takes the options and [`Opened`]; gives [`Inputs`], borrowing from it. Loads the dark frames.
fn inputs<'a>(opts: &ProcessOptions, opened: &'a Opened) -> Result<Inputs<'a>> {
    let session = &opened.session;
    let schedule = &session.schedule;
    let calibration = opened.calibration.as_ref();
    let prior_centre = calibration.map_or_else(
        || schedule.nominal_centre(),
        |c| (c.centre_px[0], c.centre_px[1]),
    );
    let darks = Darks::load(session)?;
    let colour = match calibration.and_then(|c| c.colour.as_ref()) {
        Some(c) if !opts.no_colour => Some((c, white_balance_slots(c, session)?)),
        _ => None,
    };
    let flat = flat_frames(opts, opened)?;
    let gains = schedule
        .leds
        .iter()
        .map(|l| {
            calibration
                .and_then(|c| c.led_gain.get(&l.index).copied())
                .unwrap_or(l.gain)
        })
        .collect();
    Ok(Inputs {
        session,
        calibration,
        prior_centre,
        darks,
        colour,
        flat,
        gains,
    })
}

/// Each schedule LED's white-balance slot in the colour correction `c` (schedule order); an LED without one is
/// an error.
fn white_balance_slots(c: &ColourCorrection, session: &Session) -> Result<Vec<usize>> {
    session
        .schedule
        .leds
        .iter()
        .map(|l| {
            c.led_slot(l.index, l.theta_deg).ok_or_else(|| {
                CliError::msg(format!(
                    "the calibration's colour correction was fitted for the LEDs {} of another \
                     rig or schedule; this session's LED {} at θ {}° has no white balance there: \
                     calibrate the colour with a target shot on this rig (abtf calibrate)",
                    c.white_balance
                        .iter()
                        .map(|w| format!("{} (θ {}°)", w.led, w.theta_deg))
                        .collect::<Vec<_>>()
                        .join(", "),
                    l.index,
                    l.theta_deg
                ))
            })
        })
        .collect()
}

/// The flat-field frames of each schedule LED: from the flat session (same frame size, every schedule LED at
/// the same θ; its frames' headers checked), else the session's own (unless `--no-flat`), else none.
fn flat_frames<'a>(opts: &ProcessOptions, opened: &'a Opened) -> Result<Option<FlatFrames<'a>>> {
    let session = &opened.session;
    let schedule = &session.schedule;
    let cam = &schedule.camera;
    if let Some(fs) = &opened.flat_session {
        let fc = &fs.schedule.camera;
        if (fc.width, fc.height) != (cam.width, cam.height) {
            return Err(CliError::msg(format!(
                "the flat-field session {} was shot at {}×{}, this session at {}×{}",
                fs.dir.display(),
                fc.width,
                fc.height,
                cam.width,
                cam.height
            )));
        }
        let mut per_led = Vec::with_capacity(schedule.leds.len());
        for led in &schedule.leds {
            let k = fs.schedule.leds.iter().position(|o| o.index == led.index);
            let k = match k {
                Some(k) if (fs.schedule.leds[k].theta_deg - led.theta_deg).abs() < 0.01 => k,
                _ => {
                    return Err(CliError::msg(format!(
                        "the flat-field session {} has no frames of LED {} at θ {}°",
                        fs.dir.display(),
                        led.index,
                        led.theta_deg
                    )))
                }
            };
            per_led.push(fs.rotations.iter().flat_map(|r| r.leds[k].iter()).collect());
        }
        per_led
            .iter()
            .flatten()
            .copied()
            .collect::<Vec<&JournalEntry>>()
            .par_iter()
            .map(|e| fs.check_header(e))
            .collect::<Result<Vec<()>>>()?;
        let reflectance = fs
            .schedule
            .flat
            .as_ref()
            .map_or(opts.flat_reflectance, |f| f.reflectance);
        Ok(Some(FlatFrames {
            per_led,
            reflectance,
            session: fs,
            own: false,
        }))
    } else if let (Some(f), false) = (&schedule.flat, opts.no_flat) {
        Ok(Some(FlatFrames {
            per_led: session.flats.iter().map(|v| v.iter().collect()).collect(),
            reflectance: f.reflectance,
            session,
            own: true,
        }))
    } else {
        Ok(None)
    }
}

/// Stages 2–3: every rotation's place — registered (and the centre fitted), or from the calibration
/// with registration as a check — and how well it is known ([`crate::geometry::solve`]). A
/// calibration measured on frames of another size is refused.
///
/// Takes the options (model, ECC, placement) and [`Inputs`] (the reference frames, dark-subtracted,
/// and the prior centre); gives the [`Geometry`]: per rotation its frame → 0° transform (OpenCV pixel
/// coordinates), the centre used (pixels, rig convention) and a bound on the error (pixels).
fn locate(opts: &ProcessOptions, inputs: &Inputs) -> Result<Geometry> {
    let session = inputs.session;
    let cam = &session.schedule.camera;
    if let (Some(c), Some(size)) = (
        inputs.calibration,
        inputs.calibration.and_then(|c| c.camera_px),
    ) {
        if size != [cam.width, cam.height] {
            return Err(CliError::msg(format!(
                "the calibration (centre {:.2}, {:.2} px) was measured on {}×{} frames, this session's \
                 are {}×{}: calibrate this camera (abtf calibrate)",
                c.centre_px[0], c.centre_px[1], size[0], size[1], cam.width, cam.height
            )));
        }
    }
    crate::geometry::solve(
        session,
        &|e| reference_gray(session, e, &inputs.darks),
        &GeometryOptions {
            model: opts.model,
            refine_ecc: opts.refine_ecc,
            placement: opts.placement,
            calibration: inputs.calibration,
            prior_centre: inputs.prior_centre,
            quiet: opts.quiet,
        },
    )
}

/// What [`crop_and_grid`] gives: how frames map into the ROI and where each layer goes in the file.
struct Layout {
    /// Per rotation (schedule order): its frame → the 0° frame (OpenCV pixel coordinates).
    transforms: Vec<Transform>,
    /// Per rotation (schedule order): the φ its images are stored at, degrees [0, 360).
    phis: Vec<f32>,
    /// Schedule LED indices by ascending θ: the file's rings.
    theta_order: Vec<usize>,
    /// Rotation indices by ascending φ: each ring's nodes.
    phi_order: Vec<usize>,
    /// θ rings from the schedule's LEDs, φ from the reached angles, degrees.
    grid: AngleGrid,
}

/// Stage 3 (cont.): the transforms used (the geometry's, or `known_transforms`, one per rotation),
/// checked to keep the schedule's ROI inside every rotated frame (the error says by how many pixels it
/// falls outside), and the angle grid: θ from the schedule's LEDs, φ = (α − reached) mod 360.
///
/// Takes the options, [`Inputs`] and the [`Geometry`]; gives the [`Layout`].
fn crop_and_grid(opts: &ProcessOptions, inputs: &Inputs, geometry: &Geometry) -> Result<Layout> {
    let schedule = &inputs.session.schedule;
    let cam = &schedule.camera;
    let rotations = &inputs.session.rotations;
    let centre = geometry.centre;
    let transforms = match &opts.known_transforms {
        Some(t) if t.len() != rotations.len() => {
            return Err(CliError::msg(format!(
                "{} known transforms were given for {} rotations",
                t.len(),
                rotations.len()
            )))
        }
        Some(t) => t.clone(),
        None => geometry.transforms.clone(),
    };
    let roi = schedule.roi;
    let roi_t = (roi.x, roi.y, roi.width, roi.height);
    for (j, t) in transforms.iter().enumerate() {
        let to_frame = t.inverse().map_err(|e| {
            CliError::with_source(
                format!(
                    "rotation {j} (table at {}°) cannot be placed",
                    rotations[j].reached_deg
                ),
                e,
            )
        })?;
        let out = roi_outside_px(roi_t, &to_frame, cam.width, cam.height);
        if out > 0.0 {
            return Err(CliError::msg(format!(
                "the ROI {},{} {}×{} is not inside the frame of rotation {j} (table at {}°): it falls \
                 {out:.1} px outside; choose a smaller ROI, or one centred on the rotation centre \
                 ({:.1}, {:.1})",
                roi.x, roi.y, roi.width, roi.height, rotations[j].reached_deg, centre.0, centre.1
            )));
        }
    }

    let mut theta_order: Vec<usize> = (0..schedule.leds.len()).collect();
    theta_order.sort_by(|&a, &b| {
        schedule.leds[a]
            .theta_deg
            .total_cmp(&schedule.leds[b].theta_deg)
    });
    let phis: Vec<f32> = rotations
        .iter()
        .map(|r| crate::session::sample_phi_at(schedule.arc_azimuth(), r.reached_deg))
        .collect();
    let mut phi_order: Vec<usize> = (0..rotations.len()).collect();
    phi_order.sort_by(|&a, &b| phis[a].total_cmp(&phis[b]));
    let grid = AngleGrid::new(
        theta_order
            .iter()
            .map(|&i| schedule.leds[i].theta_deg as f32)
            .collect(),
        phi_order.iter().map(|&j| phis[j]).collect(),
    )
    .map_err(|e| {
        CliError::with_source(
            "the reached table angles do not give distinct sample azimuths",
            e,
        )
    })?;
    Ok(Layout {
        transforms,
        phis,
        theta_order,
        phi_order,
        grid,
    })
}

/// Stage 4: the corrections and one warp per frame, rotation by rotation (bounded memory), in
/// parallel over each rotation's LEDs: first each LED's flat field (if any) to scratch, then per
/// (LED, rotation) the bracket's reflectance (dark-subtracted, scaled, HDR-merged), the colour
/// correction, and one warp of each channel straight into the ROI.
///
/// Takes the options (resampling, quiet), [`Inputs`] and the [`Layout`] (the transforms); gives the
/// [`Scratch`] folder holding one layer per (LED, rotation): ROI width × height texels, linear RGB
/// reflectance, f32. Shows the progress of the frames.
fn correct_and_warp(opts: &ProcessOptions, inputs: &Inputs, layout: &Layout) -> Result<Scratch> {
    let session = inputs.session;
    let schedule = &session.schedule;
    let cam = &schedule.camera;
    let darks = &inputs.darks;
    let roi = schedule.roi;
    let scratch = Scratch::create(&opts.out)?;
    if let Some(flat) = &inputs.flat {
        write_flat_fields(opts, inputs, flat, &scratch)?;
    }
    let (rw, rh) = (roi.width, roi.height);
    let frames_total = (session.rotations.len() * schedule.leds.len()) as u64;
    let progress = Progress::new(frames_total, "correcting and warping", opts.quiet);
    for (j, rot) in session.rotations.iter().enumerate() {
        let to_roi = Transform {
            m: [
                [1.0, 0.0, -(roi.x as f64)],
                [0.0, 1.0, -(roi.y as f64)],
                [0.0, 0.0, 1.0],
            ],
        }
        .then_after(&layout.transforms[j]);
        (0..schedule.leds.len())
            .into_par_iter()
            .map(|l| {
                let entries = &rot.leds[l];
                let frames = entries
                    .iter()
                    .map(|e| session.load(e))
                    .collect::<Result<Vec<Frame>>>()?;
                let scale = schedule.counts_per_unit_per_us * inputs.gains[l];
                let flat = match &inputs.flat {
                    Some(_) => Some(read_planes(
                        &scratch.flat_path(l),
                        darks.channels as usize,
                        cam.width as usize * cam.height as usize,
                    )?),
                    None => None,
                };
                let mut planes = reflectance(&frames, darks, scale, flat.as_deref(), entries)?;
                drop(frames);
                if let Some((c, slots)) = &inputs.colour {
                    correct_colour(&mut planes, c, slots[l], entries[0].index)?;
                }
                let warped = planes
                    .planes
                    .iter()
                    .map(|p| {
                        register::warp_f32(
                            p,
                            planes.width,
                            planes.height,
                            &to_roi,
                            (rw, rh),
                            opts.resampling.cv_flag(),
                            0.0,
                        )
                    })
                    .collect::<Result<Vec<Vec<f32>>>>()?;
                write_scratch(&scratch.path(l, j), &warped, rw, rh)?;
                progress.inc(1);
                Ok(())
            })
            .collect::<Result<Vec<()>>>()?;
    }
    progress.finish();
    Ok(scratch)
}

/// Each schedule LED's flat field ([`build_flat`], in parallel over the LEDs) to `scratch`: counts per µs
/// per unit reflectance, one plane per channel, camera width × height, f32. The flat session's own
/// darks subtract its frames; a flat with another channel count than the session is an error.
fn write_flat_fields(
    opts: &ProcessOptions,
    inputs: &Inputs,
    flat: &FlatFrames,
    scratch: &Scratch,
) -> Result<()> {
    let schedule = &inputs.session.schedule;
    let darks = &inputs.darks;
    let flat_darks = if flat.own {
        None
    } else {
        Some(Darks::load(flat.session)?)
    };
    let fd = flat_darks.as_ref().unwrap_or(darks);
    (0..schedule.leds.len())
        .into_par_iter()
        .map(|l| {
            let led = &schedule.leds[l];
            let planes = build_flat(
                flat.session,
                fd,
                &flat.per_led[l],
                led.theta_deg,
                flat.reflectance,
                opts.flat_sigma_px,
                led.index,
            )?;
            if planes.len() != darks.channels as usize {
                return Err(CliError::msg(format!(
                    "the flat frames of LED {} have {} channels, the session's frames {}",
                    led.index,
                    planes.len(),
                    darks.channels
                )));
            }
            write_planes(&scratch.flat_path(l), &planes)
        })
        .collect::<Result<Vec<()>>>()?;
    Ok(())
}

/// Stage 5a: what was done, as [`Processed`] reports it (its `timings` still zero): the ROI's size
/// (texels), the layer count, the centres (pixels), the geometry's source and bound, each rotation's
/// report and the list of corrections.
fn summarise(
    opts: &ProcessOptions,
    inputs: &Inputs,
    geometry: &Geometry,
    layout: &Layout,
) -> Processed {
    let roi = inputs.session.schedule.roi;
    let registrations = &geometry.registrations;
    let reports: Vec<RotationReport> = inputs
        .session
        .rotations
        .iter()
        .enumerate()
        .map(|(j, r)| RotationReport {
            rotation: r.index,
            commanded_deg: r.commanded_deg,
            reached_deg: r.reached_deg,
            phi_deg: layout.phis[j],
            residual_px: registrations[j].residual_px,
            inliers: registrations[j].inliers,
            tracked: registrations[j].tracked,
            check: geometry.checks[j].clone(),
            transform: layout.transforms[j].m,
        })
        .collect();
    let (prior_centre, centre) = (inputs.prior_centre, geometry.centre);
    Processed {
        width: roi.width,
        height: roi.height,
        layers: layout.grid.node_count(),
        prior_centre_px: [prior_centre.0, prior_centre.1],
        centre_px: [centre.0, centre.1],
        registered_centre_px: [geometry.registered_centre.0, geometry.registered_centre.1],
        geometry: geometry.source.name(),
        placement: geometry.placement.name(),
        uncertainty: geometry.uncertainty.clone(),
        warning: uncertainty_warning(geometry, opts.uncertainty_limit_px),
        model: opts.model.name(),
        rotations: reports,
        corrections: corrections(opts, inputs, geometry),
        timings: Timings::default(),
    }
}

/// The corrections applied, in words, in the order they are applied (the metadata's
/// `capture.corrections`).
fn corrections(opts: &ProcessOptions, inputs: &Inputs, geometry: &Geometry) -> Vec<String> {
    let schedule = &inputs.session.schedule;
    let gains = &inputs.gains;
    let mut corrections = vec![format!(
        "dark subtraction (mean of {} frames per exposure)",
        schedule.dark_frames
    )];
    corrections.push(format!(
        "absolute scale {} counts per unit reflectance per µs",
        schedule.counts_per_unit_per_us
    ));
    if let Some(flat) = &inputs.flat {
        corrections.push(format!(
            "flat field from {} frames of a white target (reflectance {}) per LED{}, smoothed σ \
             {} px; it replaces the absolute scale and the LED gains",
            flat.per_led.iter().map(Vec::len).min().unwrap_or(0),
            flat.reflectance,
            if flat.own {
                " in this session".to_string()
            } else {
                format!(" in {}", flat.session.dir.display())
            },
            opts.flat_sigma_px
        ));
    }
    corrections.push(if gains.iter().all(|&g| g == 1.0) {
        "per-LED gain: none (all 1)".to_string()
    } else {
        format!("per-LED gain {gains:?}")
    });
    if schedule.exposures_us.len() > 1 {
        corrections.push(format!("HDR merge of {:?} µs", schedule.exposures_us));
    }
    corrections.push(match &inputs.colour {
        Some((c, _)) => format!(
            "colour: per-LED white balance and {} to linear Rec. 709, {} (the calibration's)",
            c.model.name(),
            c.illuminant
        ),
        None => "colour: none (camera RGB stored as if it were Rec. 709)".into(),
    });
    corrections.push(match geometry.source {
        crate::geometry::Source::Registration => format!(
            "geometry: registration, {} (LK + RANSAC){}, placed by {}, {} resampling once",
            opts.model.name(),
            if opts.refine_ecc { " refined by ECC" } else { "" },
            match geometry.placement {
                Placement::Turntable => "the turntable model (fitted centre, reported angles)",
                Placement::Registered => "each rotation's registration",
            },
            opts.resampling.name()
        ),
        crate::geometry::Source::Calibration => format!(
            "geometry: the calibrated centre and the reported angles (registration only checks), {} \
             resampling once",
            opts.resampling.name()
        ),
    });
    corrections
}

/// Stage 5b: the file's metadata — name, physical size (mm; [`physical_size`], which notes a schedule
/// the calibration overrules unless `quiet`), rig, camera, notes, and the `capture` record (schedule hash,
/// exposures, reference, corrections, size, registration) plus the colour calibration where used.
fn metadata(inputs: &Inputs, processed: &Processed, quiet: bool) -> Metadata {
    let session = inputs.session;
    let schedule = &session.schedule;
    let (rw, rh) = (schedule.roi.width, schedule.roi.height);
    let size = physical_size(schedule.size_mm, inputs.calibration, rw, rh, quiet);
    let mut metadata = Metadata {
        name: schedule.name.clone(),
        size_mm: size.mm,
        rig: Some(schedule.rig.clone()),
        camera: Some(schedule.camera.description.clone()),
        cosine_included: true,
        software: concat!("abtf-capture ", env!("CARGO_PKG_VERSION")).into(),
        notes: notes(processed),
        ..Metadata::default()
    };
    metadata.extra.insert(
        "capture".into(),
        serde_json::json!({
            "schedule_hash": session.schedule_hash,
            "exposures_us": schedule.exposures_us,
            "reference": { "led": schedule.reference.led, "theta_deg": schedule.reference.theta_deg,
                           "exposure_us": schedule.reference.exposure_us },
            "corrections": processed.corrections,
            "size": size,
            "registration": {
                "geometry": processed.geometry,
                "model": processed.model,
                "prior_centre_px": processed.prior_centre_px,
                "centre_px": processed.centre_px,
                "registered_centre_px": processed.registered_centre_px,
                "uncertainty_px": finite_or_null(processed.uncertainty.px),
                "uncertainty_method": processed.uncertainty.method,
                "centre_uncertainty_px": finite_or_null(processed.uncertainty.centre_px),
                "placement": processed.placement,
                "rotations": processed.rotations,
            },
        }),
    );
    if let Some((c, _)) = &inputs.colour {
        metadata.extra.insert(
            "colour_calibration".into(),
            serde_json::to_value(c).expect("a colour correction serialises"),
        );
    }
    metadata
}

/// Stage 5c: the file, θ-major (each θ ring's layers by ascending φ), streamed from the scratch layers
/// into [`abtf::Writer`] (a temporary name, renamed when finished; on an error nothing is left).
///
/// Takes the options (texel format, blocks, mips, compression, the output path), [`Inputs`], the
/// [`Layout`] (its grid and layer order), the [`Scratch`] layers of [`correct_and_warp`] and the
/// metadata; gives the file at `opts.out`, ROI width × height texels a layer.
fn write_file(
    opts: &ProcessOptions,
    inputs: &Inputs,
    layout: Layout,
    scratch: &Scratch,
    metadata: Metadata,
) -> Result<()> {
    let schedule = &inputs.session.schedule;
    let (rw, rh) = (schedule.roi.width, schedule.roi.height);
    let write = WriteOptions {
        texel_format: opts.texel_format,
        block: opts.block,
        block_quality: opts.block_quality,
        mips: opts.mips,
        compression: opts.compression,
        metadata,
        ..WriteOptions::default()
    };
    let mut writer = Writer::create(&opts.out, layout.grid, rw, rh, write)
        .with_context(|| format!("cannot start writing {}", opts.out.display()))?;
    for &l in &layout.theta_order {
        for &j in &layout.phi_order {
            let image = read_scratch(&scratch.path(l, j), rw, rh)?;
            writer.push_layer(&image).with_context(|| {
                format!(
                    "cannot write the layer of LED {} at rotation {j}",
                    schedule.leds[l].index
                )
            })?;
        }
    }
    writer
        .finish()
        .with_context(|| format!("cannot finish {}", opts.out.display()))?;
    Ok(())
}

/// What `--save-calibration` stores: the centre the registrations gave (pixels, rig convention) and
/// its bound, the frame size, and the calibration's LED gains, colour correction and scale kept.
fn saved_calibration(inputs: &Inputs, processed: &Processed, geometry: &Geometry) -> Calibration {
    let calibration = inputs.calibration;
    let cam = &inputs.session.schedule.camera;
    Calibration {
        centre_px: processed.registered_centre_px,
        source: "registration".into(),
        led_gain: calibration.map(|c| c.led_gain.clone()).unwrap_or_default(),
        centre_uncertainty_px: centre_uncertainty(geometry),
        camera_px: Some([cam.width, cam.height]),
        colour: calibration.and_then(|c| c.colour.clone()),
        scale: calibration.and_then(|c| c.scale.clone()),
    }
}

/// Applies the colour correction `c` (white-balance slot `slot`) to every pixel of `planes`, which
/// must be colour.
fn correct_colour(
    planes: &mut Planes,
    c: &ColourCorrection,
    slot: usize,
    frame: u64,
) -> Result<()> {
    if planes.planes.len() != 3 {
        return Err(CliError::msg(format!(
            "frame {frame} has {} channel(s): a colour correction needs RGB frames",
            planes.planes.len()
        )));
    }
    let n = planes.planes[0].len();
    for px in 0..n {
        let v = [0, 1, 2].map(|k| planes.planes[k][px] as f64);
        let out = c.apply(slot, v);
        for (plane, o) in planes.planes.iter_mut().zip(out) {
            plane[px] = o as f32;
        }
    }
    Ok(())
}

fn notes(p: &Processed) -> String {
    let mut s = format!(
        "abtf process: geometry from {} ({} registration), rotation centre {:.2}, {:.2} px (prior \
         {:.2}, {:.2}); uncertainty {} px ({}); residual / uncertainty per rotation (px):",
        p.geometry,
        p.model,
        p.centre_px[0],
        p.centre_px[1],
        p.prior_centre_px[0],
        p.prior_centre_px[1],
        fmt_px(p.uncertainty.px),
        p.uncertainty.method
    );
    for r in &p.rotations {
        s.push_str(&format!(
            " {}@{:.3}°={:.4}/{}",
            r.rotation,
            r.reached_deg,
            r.residual_px,
            fmt_px(r.check.uncertainty_px)
        ));
    }
    s
}

/// The file's physical size and where it came from (the `capture.size` metadata).
#[derive(Clone, Debug, Serialize)]
pub struct PhysicalSize {
    /// Width and height of the ROI, millimetres.
    pub mm: [f64; 2],
    /// `calibration` (the target's scale marks), `schedule` (`--size-mm`) or `default` (100 mm wide).
    pub source: &'static str,
    /// The calibrated scale, millimetres per pixel, and the width's bound, millimetres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mm_per_px: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub width_uncertainty_mm: Option<f64>,
}

/// The ROI's size in mm: from the calibration's pixel scale where it has one (a schedule's differing
/// `size_mm` is then said, and overruled: the marks were measured, the schedule typed), else the schedule's,
/// else 100 mm wide.
fn physical_size(
    schedule_mm: Option<[f64; 2]>,
    calibration: Option<&Calibration>,
    rw: u32,
    rh: u32,
    quiet: bool,
) -> PhysicalSize {
    if let Some(s) = calibration.and_then(|c| c.scale.as_ref()) {
        let mm = [rw as f64 * s.mm_per_px, rh as f64 * s.mm_per_px];
        let bound = rw as f64 * s.uncertainty_mm_per_px;
        if let (Some(p), false) = (schedule_mm, quiet) {
            if (p[0] - mm[0]).abs() > (3.0 * bound).max(0.005 * mm[0]) {
                crate::note!(
                    "process: the schedule says the ROI is {:.2} × {:.2} mm, the calibration's pixel scale \
                     measures {:.2} × {:.2} mm (± {:.2}); the measured size is stored",
                    p[0], p[1], mm[0], mm[1], bound
                );
            }
        }
        return PhysicalSize {
            mm,
            source: "calibration",
            mm_per_px: Some(s.mm_per_px),
            width_uncertainty_mm: Some(bound),
        };
    }
    match schedule_mm {
        Some(mm) => PhysicalSize {
            mm,
            source: "schedule",
            mm_per_px: None,
            width_uncertainty_mm: None,
        },
        None => PhysicalSize {
            mm: [100.0, 100.0 * rh as f64 / rw as f64],
            source: "default",
            mm_per_px: None,
            width_uncertainty_mm: None,
        },
    }
}

/// The warning for an uncertainty above `limit` px, saying what to do.
fn uncertainty_warning(g: &Geometry, limit: f64) -> Option<String> {
    let u = g.uncertainty.px;
    if u <= limit {
        return None;
    }
    let what = match g.source {
        crate::geometry::Source::Calibration => {
            "the calibration is not accurate enough for this ROI: calibrate again with a flat, \
             high-contrast target (abtf simulate --calibration-target, or scan one; then abtf calibrate)"
        }
        crate::geometry::Source::Registration => {
            "register without the relief's bias: calibrate the rotation centre with a flat target \
             (abtf calibrate, then abtf process --calibration), or scan with a light on the table's \
             axis (a ring light around the lens; capture/SESSION.md, `reference`)"
        }
    };
    Some(format!(
        "the geometry's uncertainty is {} px, above the limit of {limit} px ({}); frames may be \
         misplaced by that much, blurring the material: {what}",
        fmt_px(u),
        g.uncertainty.method
    ))
}

/// A pixel figure for people: 3 decimals, or "unbounded".
pub fn fmt_px(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "unbounded".into()
    }
}

/// JSON has no infinity: an unbounded figure is stored as null.
fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// The registered centre's bound for a calibration file, pixels; `None` where it is unbounded — also
/// when a calibration placed the frames: registration then only checked, and its lighting bias was not
/// bounded.
pub fn centre_uncertainty(g: &Geometry) -> Option<f64> {
    if g.source == crate::geometry::Source::Calibration {
        return None;
    }
    let u = g.uncertainty.centre_statistical_px + g.uncertainty.centre_lighting_px.unwrap_or(0.0);
    u.is_finite().then_some(u)
}

/// Warped planes → scratch: f32 little-endian, RGB interleaved (grey repeated), rows top first.
fn write_scratch(path: &Path, planes: &[Vec<f32>], w: u32, h: u32) -> Result<()> {
    let n = (w * h) as usize;
    let mut bytes = Vec::with_capacity(n * 12);
    for i in 0..n {
        for c in 0..3 {
            let p = &planes[c.min(planes.len() - 1)];
            bytes.extend_from_slice(&p[i].to_le_bytes());
        }
    }
    write_scratch_file(path, &bytes)
}

/// Scratch → a linear image, rows bottom first (ABTF's order), alpha 1; a file of any other size than
/// `w × h` RGB f32 (empty, truncated) is an error naming it.
fn read_scratch(path: &Path, w: u32, h: u32) -> Result<LinearImage> {
    let n = w as usize * h as usize;
    let bytes = read_scratch_file(path, n * 12)?;
    let f = |i: usize| f32::from_le_bytes(bytes[i * 4..i * 4 + 4].try_into().expect("4 bytes"));
    let mut texels = Vec::with_capacity(n);
    for row in (0..h as usize).rev() {
        for col in 0..w as usize {
            let i = (row * w as usize + col) * 3;
            texels.push([f(i), f(i + 1), f(i + 2), 1.0]);
        }
    }
    Ok(LinearImage {
        width: w,
        height: h,
        texels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn planes_and_layers_round_trip_through_scratch_files() {
        let dir = tempfile::tempdir().unwrap();
        let planes = vec![vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0], vec![-1.0; 6]];
        let p = dir.path().join("flat-0.f32");
        write_planes(&p, &planes).unwrap();
        assert_eq!(read_planes(&p, 2, 6).unwrap(), planes);

        let grey = vec![vec![0.5, 0.25, 0.125, 1.0, 2.0, 4.0]];
        let q = dir.path().join("0-0.f32");
        write_scratch(&q, &grey, 3, 2).unwrap();
        let image = read_scratch(&q, 3, 2).unwrap();
        // Rows bottom first, grey repeated in RGB.
        assert_eq!(image.texels[0], [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(image.texels[3], [0.5, 0.5, 0.5, 1.0]);
        assert_eq!(image.texels.len(), 6);
    }

    #[test]
    fn an_empty_or_truncated_scratch_file_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("flat-3.f32");
        std::fs::write(&p, b"").unwrap();
        let e = read_planes(&p, 3, 16).unwrap_err().chain();
        assert!(e.contains("flat-3.f32") && e.contains("empty"), "{e}");
        let e = read_scratch(&p, 4, 4).unwrap_err().chain();
        assert!(e.contains("flat-3.f32") && e.contains("empty"), "{e}");

        std::fs::write(&p, vec![0u8; 3 * 16 * 4 - 1]).unwrap();
        let e = read_planes(&p, 3, 16).unwrap_err().chain();
        assert!(e.contains("flat-3.f32") && e.contains("truncated"), "{e}");
        let e = read_scratch(&p, 4, 4).unwrap_err().chain();
        assert!(e.contains("flat-3.f32") && e.contains("truncated"), "{e}");

        std::fs::write(&p, vec![0u8; 3 * 16 * 4 + 4]).unwrap();
        let e = read_planes(&p, 3, 16).unwrap_err().chain();
        assert!(e.contains("flat-3.f32") && e.contains("too long"), "{e}");

        let e = read_planes(&dir.path().join("missing.f32"), 1, 1)
            .unwrap_err()
            .chain();
        assert!(e.contains("missing.f32"), "{e}");
        // An empty frame (a 0 × 0 ROI) reads as what was written, no panic.
        std::fs::write(&p, b"").unwrap();
        assert_eq!(read_planes(&p, 2, 0).unwrap(), vec![Vec::<f32>::new(); 2]);
    }

    #[test]
    fn scratch_folders_are_fresh_private_and_removed_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("m.abtf");
        // What the old predictable name would have been: planted, it is neither used nor touched.
        let planted = dir
            .path()
            .join(format!(".m.abtf.{}.work", std::process::id()));
        std::fs::create_dir(&planted).unwrap();
        let a = Scratch::create(&out).unwrap();
        let b = Scratch::create(&out).unwrap();
        assert_ne!(a.dir.path(), b.dir.path());
        assert_ne!(a.dir.path(), planted);
        for s in [&a, &b] {
            let name = s.dir.path().file_name().unwrap().to_string_lossy();
            assert!(
                name.starts_with(".m.abtf.") && name.ends_with(".work"),
                "{name}"
            );
            assert_eq!(s.dir.path().parent(), Some(dir.path()));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(a.dir.path())
                .unwrap()
                .permissions()
                .mode();
            assert_eq!(mode & 0o777, 0o700);
        }
        write_planes(&a.flat_path(0), &[vec![1.0]]).unwrap();
        // A scratch file is never written twice, nor through anything already there.
        let e = write_planes(&a.flat_path(0), &[vec![2.0]])
            .unwrap_err()
            .chain();
        assert!(e.contains("flat-0.f32"), "{e}");
        drop(a);
        drop(b);
        assert_eq!(
            names(dir.path()),
            [".m.abtf.".to_string() + &std::process::id().to_string() + ".work"]
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_planted_in_the_scratch_folder_is_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"keep me").unwrap();
        let s = Scratch::create(&dir.path().join("m.abtf")).unwrap();
        std::os::unix::fs::symlink(&victim, s.path(0, 0)).unwrap();
        assert!(write_scratch(&s.path(0, 0), &[vec![1.0]], 1, 1).is_err());
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
        drop(s);
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
        assert_eq!(names(dir.path()), ["victim"]);
    }
}
