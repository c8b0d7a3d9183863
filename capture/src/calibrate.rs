//! `abtf calibrate CAL --out calibration.json [--json]`: what a session of a target measures, by the
//! target its schedule says it shot —
//! - a **calibration target** (`--calibration-target`): the rig's geometry, below;
//! - a **colour target** (`--colour-target`, the ColorChecker Classic): the camera's colour
//!   ([`calibrate_colour`]), kept beside the geometry in the same file.
//!
//! The geometry comes from a flat, matte, high-contrast pattern shot on the same rig as the samples
//! (`abtf simulate --calibration-target`, `abtf scan --calibration-target`).
//!
//! A flat target has no relief, so its registration has no lighting bias (docs/capture.md): the
//! rotation centre fitted to it at the reported angles ([`crate::geometry`]) is what a sample session
//! then uses (`abtf process --calibration`) instead of registering itself. The file states the centre's
//! uncertainty (twice its jackknife error over the rotations, plus its disagreement with the centre
//! registered under a second LED where the schedule has one, plus a floor of [`CENTRE_FLOOR_PX`]) and the
//! frame size it was measured on.
//!
//! The pixel scale comes from the target's four scale marks ([`crate::scale`]): millimetres per pixel
//! in the sample plane, which `abtf process --calibration` turns into the file's size in mm.
//!
//! Not measured here: the LED gains (a white target: `abtf process --flat`).

use crate::colour::chart::{self, Turn, MEASURED_FRACTION, PATCHES, PATCH_FRACTION};
use crate::colour::correction::{assess, Assessment, CorrectionModel, PatchResult, Sample, Stats};
use crate::error::{CliError, Context, Result};
use crate::geometry::{GeometryOptions, Placement};
use crate::register::Model;
use crate::session::{Calibration, Session, Target};
use abtf::MaterialFile;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Fewest rotations a calibration takes: the centre needs two turns to be fitted and a third to be
/// cross-checked (the jackknife leaves one out).
pub const MIN_ROTATIONS: usize = 4;

/// What the calibrated centre is taken to be good to however well the rotations agree, pixels: a
/// jackknife over a few rotations is itself uncertain (with 6 it can come out below the true error),
/// and sub-pixel registration has a floor of its own.
pub const CENTRE_FLOOR_PX: f64 = 0.005;

/// What `abtf calibrate` was asked.
#[derive(Clone, Debug)]
pub struct CalibrateOptions {
    pub session: PathBuf,
    pub out: PathBuf,
    /// The colour chart's rectangle in the processed target, texels (x, y from the top-left, width,
    /// height); `None`: found (the patches' bounding box on the chart's dark frame).
    pub chart: Option<[u32; 4]>,
    /// A colour target: the correction to store; `None`: the 3 × 3 or the root-polynomial, whichever
    /// predicts held-out patches better.
    pub model: Option<CorrectionModel>,
    /// A calibration target: the side of its scale marks' square, millimetres (as measured on the
    /// printed target); `None`: the documented target's [`crate::scale::MARK_SPACING_MM`], and a
    /// target without marks is calibrated without a scale (said, not refused).
    pub mark_spacing_mm: Option<f64>,
    /// A colour target: the white-target session whose flat fields the target is processed with
    /// (as `abtf process --flat` processes the samples); `None`: no flat field.
    pub flat: Option<PathBuf>,
    pub quiet: bool,
}

/// What `abtf calibrate` measured, by target.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Outcome {
    Geometry(Box<Calibrated>),
    Colour(Box<ColourCalibrated>),
}

/// What was measured (the `--json` report).
#[derive(Clone, Debug, Serialize)]
pub struct Calibrated {
    pub session: String,
    /// The rotation centre, pixels (rig convention: origin at the top-left pixel's corner).
    pub centre_px: [f64; 2],
    /// Its bound, pixels.
    pub centre_uncertainty_px: f64,
    pub centre_statistical_px: f64,
    /// The disagreement with the centre registered under the check LED, pixels (`None`: an on-axis
    /// reference light, or no second LED).
    pub centre_lighting_px: Option<f64>,
    pub method: String,
    /// Frame size, pixels.
    pub camera_px: [u32; 2],
    pub rotations: usize,
    /// Per rotation: the registration's distance from the fitted turntable model, pixels.
    pub model_disagreement_px: Vec<f64>,
    /// The pixel scale from the scale marks; `None`: not measured (`scale_missing` says why).
    pub scale: Option<ScaleReport>,
    /// Why there is no scale (the marks were not found).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale_missing: Option<String>,
}

/// The pixel scale `abtf calibrate` measured (the `--json` report's `scale`).
#[derive(Clone, Debug, Serialize)]
pub struct ScaleReport {
    /// Millimetres per pixel in the sample plane, and its bound.
    pub mm_per_px: f64,
    pub uncertainty_mm_per_px: f64,
    /// The marks' spacing taken, millimetres.
    pub mark_spacing_mm: f64,
    /// Per rotation: the marks' square's side, pixels.
    pub side_px: Vec<f64>,
    /// The marks' mean radius, pixels.
    pub mark_radius_px: f64,
}

/// Measures what the session's target gives and writes it (atomically) to `o.out`; an existing
/// calibration there keeps what this target does not measure.
pub fn calibrate(o: &CalibrateOptions) -> Result<Outcome> {
    if let Some(mm) = o
        .mark_spacing_mm
        .filter(|mm| !(mm.is_finite() && *mm > 0.0))
    {
        return Err(CliError::msg(format!(
            "--mark-spacing-mm {mm}: the scale marks' spacing must be a positive length"
        )));
    }
    let session = Session::open(&o.session)?;
    match session.schedule.target {
        Some(Target::CalibrationTarget) => {
            calibrate_geometry(o, &session).map(|c| Outcome::Geometry(Box::new(c)))
        }
        Some(Target::ColourTarget) => {
            calibrate_colour(o, &session).map(|c| Outcome::Colour(Box::new(c)))
        }
        None => Err(CliError::msg(format!(
            "{} is not a session of a target (its schedule does not say it shot one): a sample's relief \
             would bias the centre, and its colours are unknown. Shoot a flat, matte, high-contrast \
             target (--calibration-target) for the geometry or the ColorChecker (--colour-target) for \
             the colour, on the same rig (abtf scan, or abtf simulate), and calibrate with that",
            o.session.display()
        ))),
    }
}

/// The calibration already at `path`, if there is one (it must be valid: it is not overwritten
/// blindly).
fn existing(path: &Path) -> Result<Option<Calibration>> {
    if !path.exists() {
        return Ok(None);
    }
    Calibration::load(path).map(Some).with_context(|| {
        format!(
            "{} exists but is not a calibration this command can add to; remove it or write \
                 elsewhere",
            path.display()
        )
    })
}

fn calibrate_geometry(o: &CalibrateOptions, session: &Session) -> Result<Calibrated> {
    let schedule = &session.schedule;
    if session.rotations.len() < MIN_ROTATIONS {
        return Err(CliError::msg(format!(
            "{} has {} rotation(s); a calibration needs at least {MIN_ROTATIONS} to fit the centre \
             and bound its error",
            o.session.display(),
            session.rotations.len()
        )));
    }
    let cam = &schedule.camera;
    let g = crate::process::solve_geometry(
        session,
        &GeometryOptions {
            model: Model::Similarity,
            refine_ecc: false,
            placement: Placement::Turntable,
            calibration: None,
            prior_centre: schedule.nominal_centre(),
            quiet: o.quiet,
        },
    )?;
    let u = &g.uncertainty;
    // A flat target has no relief: where the schedule has no second LED to check, the lighting part is 0.
    let lighting = u.centre_lighting_px.filter(|l| l.is_finite());
    let bound = u.centre_statistical_px + lighting.unwrap_or(0.0) + CENTRE_FLOOR_PX;
    if !bound.is_finite() {
        return Err(CliError::msg(format!(
            "{}: the rotation centre could not be bounded (the turns are too small to tell it, or \
             too few corners were tracked); shoot the target over the whole turn",
            o.session.display()
        )));
    }
    // The pixel scale from the scale marks, in every rotation's reference frame.
    let spacing = o.mark_spacing_mm.unwrap_or(crate::scale::MARK_SPACING_MM);
    let references: Vec<_> = session.rotations.iter().map(|r| &r.reference).collect();
    let measured = crate::process::gray_frames(session, &references)
        .map_err(|e| e.to_string())
        .and_then(|frames| crate::scale::measure(&frames, spacing));
    let (scale, scale_missing) = match measured {
        Ok(s) => (Some(s), None),
        // Marks asked for by their spacing must be there; the documented target's may be missing
        // (a speckle printed without them still calibrates the centre).
        Err(e) if o.mark_spacing_mm.is_some() => {
            return Err(CliError::msg(format!(
                "{}: no pixel scale: {e}",
                o.session.display()
            )))
        }
        Err(e) => (None, Some(e)),
    };
    if let (Some(why), false) = (&scale_missing, o.quiet) {
        crate::note!(
            "calibrate: no pixel scale ({why}); files processed with this calibration take their \
             size in mm from the schedule (--size-mm)"
        );
    }
    let calibration = Calibration {
        scale: scale.as_ref().map(|s| crate::session::PixelScale {
            mm_per_px: s.mm_per_px,
            uncertainty_mm_per_px: s.uncertainty_mm_per_px,
            mark_spacing_mm: s.mark_spacing_mm,
        }),
        centre_px: [g.registered_centre.0, g.registered_centre.1],
        source: "calibration target".into(),
        led_gain: Default::default(),
        centre_uncertainty_px: Some(bound),
        camera_px: Some([cam.width, cam.height]),
        // A colour calibration already there is kept (it does not depend on the geometry).
        colour: existing(&o.out)?.and_then(|c| c.colour),
    };
    calibration.save(&o.out)?;
    Ok(Calibrated {
        session: o.session.display().to_string(),
        centre_px: calibration.centre_px,
        centre_uncertainty_px: bound,
        centre_statistical_px: u.centre_statistical_px,
        centre_lighting_px: lighting,
        method: if lighting.is_some() {
            u.method.clone()
        } else {
            "twice the jackknife error of the centre + 0.005 px (a flat target: no lighting bias)"
                .into()
        },
        camera_px: [cam.width, cam.height],
        rotations: session.rotations.len(),
        model_disagreement_px: g.checks.iter().map(|c| c.model_disagreement_px).collect(),
        scale: scale.map(|s| ScaleReport {
            mm_per_px: s.mm_per_px,
            uncertainty_mm_per_px: s.uncertainty_mm_per_px,
            mark_spacing_mm: s.mark_spacing_mm,
            side_px: s.side_px,
            mark_radius_px: s.radius_px,
        }),
        scale_missing,
    })
}

/// A colour calibration's report (`abtf calibrate --json` of a colour target).
#[derive(Clone, Debug, Serialize)]
pub struct ColourCalibrated {
    pub session: String,
    /// The chosen correction (the lowest leave-one-out mean ΔE₀₀ of the 3 × 3 and the
    /// root-polynomial) and its figures.
    pub colour: ColourReport,
    /// Every model's fitted and leave-one-out figures: none, white balance only, 3 × 3,
    /// root-polynomial.
    pub candidates: Vec<Candidate>,
    /// The chart's rectangle in the processed target, texels (x, y from the top-left, w, h).
    pub chart_texels: [f64; 4],
    /// Whether it was found (`false`: given with --chart).
    pub chart_detected: bool,
    /// How the chart lies: turned clockwise from upright by this many degrees (0, 90, 180, 270),
    /// found from its colours ([`chart::Turn`]).
    pub chart_turn_deg: u32,
    /// Per LED (schedule order): arc index, θ, white-balance gains.
    pub white_balance: Vec<crate::colour::correction::LedWhiteBalance>,
    /// The rotation centre the target's processing fitted (kept in calibration.json only where the
    /// file had no geometry yet).
    pub centre_px: [f64; 2],
}

#[derive(Clone, Debug, Serialize)]
pub struct ColourReport {
    pub model: CorrectionModel,
    pub fitted: Stats,
    pub leave_one_out: Stats,
    pub patches: Vec<PatchResult>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Candidate {
    pub model: CorrectionModel,
    pub fitted: Stats,
    pub leave_one_out: Stats,
}

/// Share of a patch's mean its texels may scatter by (after averaging over the turns), plus an
/// absolute 0.01: more means the grid is not on the chart, or the patch is missing or damaged.
const PATCH_UNIFORMITY: f64 = 0.10;

/// The assessment with the lowest held-out mean ΔE2000 among the models `keep` admits.
fn lowest(assessed: &[Assessment], keep: impl Fn(CorrectionModel) -> bool) -> Option<&Assessment> {
    assessed.iter().filter(|a| keep(a.model)).min_by(|a, b| {
        a.leave_one_out
            .mean_de2000
            .total_cmp(&b.leave_one_out.mean_de2000)
    })
}

/// A patch's measured region (texels x0..x1, y0..y1 from the top-left) and the texels sampled in it.
type PatchRegion = ((u32, u32, u32, u32), Vec<(u32, u32)>);

/// One way the chart may lie in the processed target: its rectangle, each patch's measured region
/// (texels x0..x1, y0..y1 from the top-left) with the texels sampled in it, and what its patches read
/// under every LED (or why they cannot be read so).
struct Way {
    turn: Turn,
    rect: [f64; 4],
    regions: Vec<PatchRegion>,
    samples: Result<Vec<Sample>>,
}

/// The held-out CIEDE2000 above which a patch is refused as not the chart's colour. The shipped
/// sensors' noiseless floors stay below 5.1 (report § 8); without a correction a camera reads 20–30
/// off, and a patch that is missing (the chart's black frame) or out of place reads 15–70 off.
const IMPLAUSIBLE_DE2000: f64 = 10.0;

/// Fits the camera's colour correction to a session of the ColorChecker (`abtf calibrate` of a
/// colour target) and writes it into `o.out` (an existing calibration keeps its geometry).
///
/// The target is processed like a sample — dark, flat field, geometry, resampling, but no colour
/// correction — so the fit sees what a sample's file would hold; each patch is then read in every
/// LED's layers (all turns averaged, the central [`MEASURED_FRACTION`] of its cell).
pub fn calibrate_colour(o: &CalibrateOptions, session: &Session) -> Result<ColourCalibrated> {
    let schedule = &session.schedule;
    let prior = existing(&o.out)?;
    // The processed target goes into a fresh folder of its own next to the output (unpredictable
    // name, mode 0700 on Unix): two runs never share it, and it is removed when this function returns,
    // after the file read from it is closed (`work` outlives `file`).
    let dir = match o.out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = o
        .out
        .file_name()
        .map_or_else(|| "calibration".into(), |n| n.to_string_lossy());
    let mut builder = tempfile::Builder::new();
    let prefix = format!(".{name}.");
    builder.prefix(&prefix).suffix(".colour-target");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o700));
    }
    let work = builder.tempdir_in(dir).with_context(|| {
        format!(
            "cannot create a folder in {} for the processed colour target",
            dir.display()
        )
    })?;
    let tmp = work.path().join("colour-target.abtf");
    let mut po = crate::process::ProcessOptions::new(&o.session, &tmp);
    po.no_colour = true;
    po.flat = o.flat.clone();
    po.quiet = o.quiet;
    if prior.is_some() {
        po.calibration = Some(o.out.clone());
    }
    let processed = crate::process::process(&po);
    let file = processed.and_then(|p| {
        let f = MaterialFile::open(&tmp)
            .with_context(|| format!("cannot read the processed target {}", tmp.display()));
        f.map(|f| (p, f))
    });
    let (processed, file) = file?;

    // Each schedule LED's ring, lowest θ first (the file is θ-major).
    let grid = file.grid().clone();
    let (w, h) = (file.width(), file.height());
    let n_phi = grid.phi_count() as usize;
    let mut leds: Vec<(u32, f64)> = Vec::new();
    for &theta in grid.theta_deg() {
        let led = schedule
            .leds
            .iter()
            .find(|l| (l.theta_deg - theta as f64).abs() < 0.01)
            .expect("every ring of the processed file is a schedule LED");
        leds.push((led.index, led.theta_deg));
    }
    let format = file.texel_format();
    let bpt = format.bytes_per_texel();
    let layer = |i: usize, j: usize| -> Result<Vec<u8>> {
        file.read_layer_vec(grid.node(i as u32, j as u32), 0)
            .context("cannot read a layer of the processed target")
    };
    // RGB of texel (x, y from the top) of a layer (its rows are bottom first).
    let texel = |bytes: &[u8], x: u32, y: u32| {
        let v = format.decode(bytes, (((h - 1 - y) * w + x) as usize) * bpt);
        [v[0] as f64, v[1] as f64, v[2] as f64]
    };

    // The lowest LED's layers averaged over the turns, rows top first: where the chart is found.
    let ring = match o.chart {
        Some(_) => Vec::new(),
        None => {
            let mut ring = vec![[0f64; 3]; (w * h) as usize];
            for j in 0..n_phi {
                let bytes = layer(0, j)?;
                for (k, t) in ring.iter_mut().enumerate() {
                    let v = texel(&bytes, k as u32 % w, k as u32 / w);
                    for c in 0..3 {
                        t[c] += v[c] / n_phi as f64;
                    }
                }
            }
            ring
        }
    };
    // Every way the chart may lie: its rectangle and each patch's measured region (and up to 8 × 8
    // texels of it on a regular grid: the samples), or why it cannot lie so.
    let names = chart::names();
    let mut ways: Vec<Way> = Vec::with_capacity(Turn::ALL.len());
    for turn in Turn::ALL {
        let (cols, rows) = turn.grid();
        let rect = match o.chart {
            Some([x, y, cw, ch]) => {
                if cw < cols * 4
                    || ch < rows * 4
                    || x as u64 + cw as u64 > w as u64
                    || y as u64 + ch as u64 > h as u64
                {
                    Err(CliError::msg(format!(
                        "--chart {x},{y},{cw},{ch} is not inside the processed target ({w}×{h} \
                         texels) or is too small for {cols} × {rows} patches of at least 4 texels"
                    )))
                } else {
                    Ok([x as f64, y as f64, cw as f64, ch as f64])
                }
            }
            None => detect_chart(&ring, w, h, o, (cols, rows)),
        };
        let regions = rect.and_then(|rect| {
            let mut regions = Vec::with_capacity(PATCHES);
            for (p, name) in names.iter().enumerate().take(PATCHES) {
                let [cx, cy, cw, ch] = turn.cell_rect(rect, p);
                let m = (1.0 - MEASURED_FRACTION) / 2.0;
                let x0 = (cx + m * cw).ceil() as u32;
                let x1 = (cx + (1.0 - m) * cw).floor() as u32;
                let y0 = (cy + m * ch).ceil() as u32;
                let y1 = (cy + (1.0 - m) * ch).floor() as u32;
                if x1 <= x0 || y1 <= y0 || x1 > w || y1 > h {
                    return Err(CliError::msg(format!(
                        "patch {} ({}) falls outside the processed target: give the chart's \
                         rectangle with --chart X,Y,W,H",
                        p + 1,
                        name
                    )));
                }
                let pick = |a: u32, b: u32| -> Vec<u32> {
                    let n = (b - a).min(8);
                    (0..n).map(|i| a + (i * (b - a)) / n).collect()
                };
                let at: Vec<(u32, u32)> = pick(y0, y1)
                    .into_iter()
                    .flat_map(|y| pick(x0, x1).into_iter().map(move |x| (x, y)))
                    .collect();
                regions.push(((x0, x1, y0, y1), at));
            }
            Ok((rect, regions))
        });
        ways.push(match regions {
            Ok((rect, regions)) => Way {
                turn,
                rect,
                regions,
                samples: Ok(Vec::with_capacity(PATCHES * leds.len())),
            },
            Err(e) => Way {
                turn,
                rect: [0.0; 4],
                regions: Vec::new(),
                samples: Err(e),
            },
        });
    }

    // Saturation: a texel at the sensor's full scale in any layer, in reflectance units on the schedule's
    // scale (the shortest exposure is the last to clip). With `--flat` the texels are flat-fielded,
    // so the threshold is off by the flat field's local gain (a few percent): a texel within that of
    // full scale may pass or be refused. Each layer is read once for every way.
    let full = ((1u64 << schedule.camera.bit_depth) - 1) as f64;
    let shortest = schedule.exposures_us.iter().copied().min().unwrap_or(1) as f64;
    for (i, &(led, theta)) in leds.iter().enumerate() {
        let gain = schedule
            .leds
            .iter()
            .find(|l| l.index == led)
            .map_or(1.0, |l| l.gain);
        let clip = 0.97 * full / (schedule.counts_per_unit_per_us * gain * shortest);
        let mut values: Vec<Vec<Vec<[f64; 3]>>> = vec![vec![Vec::new(); PATCHES]; ways.len()];
        for j in 0..n_phi {
            let bytes = layer(i, j)?;
            for (way, values) in ways.iter_mut().zip(values.iter_mut()) {
                if way.samples.is_err() {
                    continue;
                }
                for (p, ((x0, x1, y0, y1), at)) in way.regions.iter().enumerate() {
                    let clipped = (*y0..*y1)
                        .flat_map(|y| (*x0..*x1).map(move |x| (x, y)))
                        .filter(|&(x, y)| texel(&bytes, x, y).iter().any(|&c| c >= clip))
                        .count();
                    if clipped > 0 {
                        way.samples = Err(CliError::msg(format!(
                            "patch {} ({}) is saturated under LED {led} (θ {theta}°): {clipped} of \
                             its texels reach the sensor's full scale; shoot the target with a \
                             shorter exposure or an HDR bracket",
                            p + 1,
                            names[p]
                        )));
                        break;
                    }
                    values[p].extend(at.iter().map(|&(x, y)| texel(&bytes, x, y)));
                }
            }
        }
        for (way, values) in ways.iter_mut().zip(values) {
            let Ok(samples) = &mut way.samples else {
                continue;
            };
            let mut failed = None;
            for (p, texels) in values.into_iter().enumerate() {
                // Uniformity over the patch, each position averaged over the turns.
                let positions = way.regions[p].1.len();
                let lum: Vec<f64> = (0..positions)
                    .map(|q| {
                        (0..n_phi)
                            .map(|j| {
                                let v = texels[j * positions + q];
                                0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]
                            })
                            .sum::<f64>()
                            / n_phi as f64
                    })
                    .collect();
                let n = lum.len() as f64;
                let l_mean = lum.iter().sum::<f64>() / n;
                let sd = (lum.iter().map(|v| (v - l_mean).powi(2)).sum::<f64>() / n).sqrt();
                if sd > PATCH_UNIFORMITY * l_mean.abs() + 0.01 {
                    failed = Some(CliError::msg(format!(
                        "patch {} ({}) is not uniform under LED {led} (θ {theta}°): its texels \
                         scatter by {sd:.3} about {l_mean:.3}. The chart is not where the grid says \
                         (give its rectangle with --chart X,Y,W,H), or the patch is missing or \
                         damaged",
                        p + 1,
                        names[p]
                    )));
                    break;
                }
                samples.push(Sample::new(i, p, texels, theta.to_radians().cos()));
            }
            if let Some(e) = failed {
                way.samples = Err(e);
            }
        }
    }

    // The way whose patches a root-polynomial predicts best held out is how the chart lies (a wrong
    // turn reads other patches' colours, tens of ΔE2000 off). None read: the upright one's error.
    let mut chosen: Option<(Assessment, usize)> = None;
    let mut upright_fit = None;
    for (k, way) in ways.iter().enumerate() {
        if let Ok(samples) = &way.samples {
            match assess(samples, &leds, CorrectionModel::RootPolynomial2) {
                Ok(a) => {
                    let mean = a.leave_one_out.mean_de2000;
                    if chosen
                        .as_ref()
                        .is_none_or(|(best, _)| mean < best.leave_one_out.mean_de2000)
                    {
                        chosen = Some((a, k));
                    }
                }
                Err(e) if k == 0 => upright_fit = Some(e),
                Err(_) => {}
            }
        }
    }
    let Some((root_polynomial, k)) = chosen else {
        return Err(match (ways.swap_remove(0).samples, upright_fit) {
            (Err(e), _) => e,
            (Ok(_), e) => CliError::msg(format!(
                "{}: {}",
                o.session.display(),
                e.unwrap_or_else(|| "no correction could be fitted to the chart's patches".into())
            )),
        });
    };
    let way = ways.swap_remove(k);
    let (rect, turn) = (way.rect, way.turn);
    let detected = o.chart.is_none();
    let samples = way.samples.expect("the chosen way read its patches");

    // Every model on the chosen way (its root-polynomial already assessed above).
    let mut root_polynomial = Some(root_polynomial);
    let assessed: Vec<Assessment> = CorrectionModel::ALL
        .iter()
        .map(|&m| match m {
            CorrectionModel::RootPolynomial2 => {
                Ok(root_polynomial.take().expect("one root-polynomial"))
            }
            _ => assess(&samples, &leds, m),
        })
        .collect::<std::result::Result<_, String>>()
        .map_err(|e| CliError::msg(format!("{}: {e}", o.session.display())))?;
    let correcting = |m: CorrectionModel| {
        matches!(
            m,
            CorrectionModel::Matrix3x3 | CorrectionModel::RootPolynomial2
        )
    };
    let best = lowest(&assessed, |m| {
        o.model.map_or(correcting(m), |want| want == m)
    })
    .expect("every model is assessed");
    // A patch no correction fitted without it comes near: not the colour the chart should have there
    // (judged by the better correcting model, whichever model is stored).
    let judge = lowest(&assessed, correcting).expect("both correcting models are assessed");
    let wrong: Vec<String> = judge
        .patches
        .iter()
        .enumerate()
        .filter(|(_, r)| r.de2000.is_nan() || r.de2000 > IMPLAUSIBLE_DE2000)
        .map(|(p, r)| format!("{} ({}) ΔE2000 {:.1}", p + 1, r.name, r.de2000))
        .collect();
    if !wrong.is_empty() {
        return Err(CliError::msg(format!(
            "{}: the patch(es) {} read far from their reference even with a correction fitted \
             without them (a chart read right stays below {IMPLAUSIBLE_DE2000}): the patch is \
             missing, covered or damaged, or the chart is not a ColorChecker Classic square to the \
             image in the documented layout (capture/model/src/colour/chart.rs) — check the chart, or give \
             its rectangle with --chart X,Y,W,H",
            o.session.display(),
            wrong.join(", ")
        )));
    }
    let cam = &schedule.camera;
    let calibration = match prior {
        Some(mut c) => {
            c.colour = Some(best.correction.clone());
            c
        }
        None => Calibration {
            centre_px: processed.registered_centre_px,
            source: "registration of the colour target".into(),
            led_gain: Default::default(),
            centre_uncertainty_px: {
                let u = &processed.uncertainty;
                Some(u.centre_statistical_px + u.centre_lighting_px.unwrap_or(0.0))
                    .filter(|b| b.is_finite())
            },
            camera_px: Some([cam.width, cam.height]),
            colour: Some(best.correction.clone()),
            scale: None,
        },
    };
    calibration.save(&o.out)?;
    Ok(ColourCalibrated {
        session: o.session.display().to_string(),
        colour: ColourReport {
            model: best.model,
            fitted: best.fitted,
            leave_one_out: best.leave_one_out,
            patches: best.patches.clone(),
        },
        candidates: assessed
            .iter()
            .map(|a| Candidate {
                model: a.model,
                fitted: a.fitted,
                leave_one_out: a.leave_one_out,
            })
            .collect(),
        chart_texels: rect,
        chart_detected: detected,
        chart_turn_deg: turn.degrees(),
        white_balance: best.correction.white_balance.clone(),
        centre_px: processed.registered_centre_px,
    })
}

/// The chart's rectangle (x, y from the top-left, w, h; texels) in `ring` (one LED's mean layer, rows
/// top first): the bounding box of the patches, which stand out from the chart's dark frame, grown by
/// the frame's margin around the outer patches.
fn detect_chart(
    ring: &[[f64; 3]],
    w: u32,
    h: u32,
    o: &CalibrateOptions,
    (grid_columns, grid_rows): (u32, u32),
) -> Result<[f64; 4]> {
    let lum: Vec<f64> = ring
        .iter()
        .map(|v| 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2])
        .collect();
    let mut sorted = lum.clone();
    sorted.sort_by(f64::total_cmp);
    let bright = sorted[(sorted.len() * 99 / 100).min(sorted.len() - 1)];
    let threshold = 0.15 * bright;
    let (mut cols, mut rows) = (vec![0u32; w as usize], vec![0u32; h as usize]);
    for (k, &l) in lum.iter().enumerate() {
        if l > threshold {
            cols[k % w as usize] += 1;
            rows[k / w as usize] += 1;
        }
    }
    let span = |v: &[u32]| {
        let top = *v.iter().max().unwrap_or(&0);
        let on = |c: &u32| *c > 0 && *c as f64 >= 0.2 * top as f64;
        let a = v.iter().position(on)?;
        let b = v.iter().rposition(on)?;
        Some((a as f64, (b + 1) as f64))
    };
    let (Some((x0, x1)), Some((y0, y1))) = (span(&cols), span(&rows)) else {
        return Err(CliError::msg(format!(
            "{}: no colour chart found in the processed target; give its rectangle with --chart \
             X,Y,W,H",
            o.session.display()
        )));
    };
    // The patches span (COLUMNS − (1 − PATCH_FRACTION)) cells: the outer margins are half a gap.
    let gap = 1.0 - PATCH_FRACTION;
    let cw = (x1 - x0) / (grid_columns as f64 - gap);
    let ch = (y1 - y0) / (grid_rows as f64 - gap);
    let rect = [
        x0 - gap / 2.0 * cw,
        y0 - gap / 2.0 * ch,
        cw * grid_columns as f64,
        ch * grid_rows as f64,
    ];
    if rect[0] < 0.0
        || rect[1] < 0.0
        || rect[0] + rect[2] > w as f64
        || rect[1] + rect[3] > h as f64
    {
        return Err(CliError::msg(format!(
            "{}: the colour chart found ({:.0}, {:.0}, {:.0} × {:.0} texels) runs off the processed \
             target ({w}×{h}): the whole chart, with its frame, must be inside the ROI",
            o.session.display(),
            rect[0],
            rect[1],
            rect[2],
            rect[3]
        )));
    }
    Ok(rect)
}
