//! The geometry of a session: where each rotation's frames lie relative to the true 0° frame, and how
//! well that is known.
//!
//! Every rotation is a rigid turn of the table about one centre by the angle the rig reported reaching
//! (its encoder, confirmed twice per move: PROTOCOL.md). Placing frames therefore needs the centre; it
//! comes from one of two sources (docs/capture.md, "Geometry and its uncertainty"):
//!
//! - **Registration** (no calibration): every rotation's reference frame is registered onto the base
//!   rotation's ([`crate::register`]), and the centre is fitted to all their corner pairs at once with
//!   the reported angles held fixed ([`fit_centre_at_angles`]). Frames are placed by that turntable
//!   model ([`Placement::Turntable`], the default) or by each rotation's own registration
//!   ([`Placement::Registered`]).
//! - **Calibration** (`--calibration`, DIR/calibration.json): the calibrated centre and the reported
//!   angles; registration still runs, but only to check — its disagreement is reported, never applied.
//!
//! The **uncertainty** bounds how far, over the ROI, a rotation's frames may be from where they belong.
//! A centre off by δ misplaces a rotation by R by 2 |sin(R/2)| |δ|; the reported angle's accuracy
//! ([`ANGLE_ACCURACY_DEG`]) adds that angle times the ROI's radius. The centre's own bound is made of
//! estimates that do not share each other's errors:
//!
//! - *statistical*: twice the jackknife standard error of the centre (each rotation left out in turn;
//!   with fewer than three rotations to leave out, the disagreement of centres fitted on alternate
//!   corner pairs);
//! - *lighting*: with a reference light off the table's axis (the arc's lowest LED) the shading of a
//!   relief turns with the table and drags the flow — and the fitted centre — toward the arc: a bias
//!   no scatter shows. The centre is fitted a second time from registrations under the next schedule LED up
//!   the arc, whose bias is larger (it grows with the light's polar angle); their distance bounds the
//!   reference's own bias. A light on the axis (θ = 0) has no such bias by symmetry, and none is added;
//! - *calibrated*: the calibration's stated uncertainty.
//!
//! Placed by each rotation's registration, a rotation's bound also adds that registration's
//! disagreement with the turntable model. The session's figure is the worst rotation's.

use crate::error::{CliError, Result};
use crate::progress::Progress;
use crate::register::{
    self, fit_centre_at_angles, linear, table_turn, GrayFrame, Model, Pair, RegisterOptions,
    Registration, Transform, Turn,
};
use crate::session::{Calibration, JournalEntry, ScheduleRoi, Session};
use rayon::prelude::*;
use serde::Serialize;

/// `abtf process` warns when the uncertainty exceeds this, pixels (`--uncertainty-limit`).
pub const DEFAULT_UNCERTAINTY_LIMIT_PX: f64 = 0.1;

/// The accuracy assumed of the angle the rig reports reaching, degrees: half a step of the production
/// table's 0.01° encoder (capture/SESSION.md, "Geometry").
pub const ANGLE_ACCURACY_DEG: f64 = 0.005;

/// Fewest corner pairs in each half of a split registration.
const MIN_HALF_PAIRS: usize = 6;

/// Where the geometry came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    Registration,
    Calibration,
}

impl Source {
    pub fn name(self) -> &'static str {
        match self {
            Source::Registration => "registration",
            Source::Calibration => "calibration",
        }
    }
}

/// How registered frames are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// A turn about the fitted centre by the reported angle (the rig's model; default).
    Turntable,
    /// Each rotation by its own registration.
    Registered,
}

impl Placement {
    pub fn name(self) -> &'static str {
        match self {
            Placement::Turntable => "turntable",
            Placement::Registered => "registered",
        }
    }
}

/// One rotation's figures, pixels (RMS over the ROI).
#[derive(Clone, Debug, Default, Serialize)]
pub struct RotationCheck {
    /// How far this rotation's registration is from the turntable model (fitted or calibrated centre,
    /// reported angle).
    pub model_disagreement_px: f64,
    /// The bound for this rotation; infinite when it could not be bounded.
    pub uncertainty_px: f64,
}

/// The session's uncertainty.
#[derive(Clone, Debug, Serialize)]
pub struct Uncertainty {
    /// The worst rotation's bound, pixels; infinite when the centre could not be bounded.
    pub px: f64,
    /// The bound on the centre, pixels (statistical + lighting, or the calibration's).
    pub centre_px: f64,
    /// Its statistical part, pixels.
    pub centre_statistical_px: f64,
    /// Its lighting part, pixels; `None`: none applies (an on-axis light, a calibration).
    pub centre_lighting_px: Option<f64>,
    /// How it was estimated (one sentence, for people).
    pub method: String,
    /// The schedule LED whose registrations bounded the lighting bias.
    pub check_led: Option<u32>,
}

/// What [`solve`] is asked.
pub struct GeometryOptions<'a> {
    pub model: Model,
    pub refine_ecc: bool,
    pub placement: Placement,
    /// A calibration to place rotations with; `None`: register.
    pub calibration: Option<&'a Calibration>,
    /// Where registration starts from (rig convention: origin at the top-left pixel's corner).
    pub prior_centre: (f64, f64),
    pub quiet: bool,
}

/// Every rotation's place.
pub struct Geometry {
    /// The rotation registrations are made onto (the one nearest 0°).
    pub base: usize,
    pub source: Source,
    pub placement: Placement,
    /// The rotation centre used, pixels (rig convention).
    pub centre: (f64, f64),
    /// The centre the registrations give with the reported angles, pixels (rig convention; the
    /// starting centre when they cannot tell, e.g. one rotation).
    pub registered_centre: (f64, f64),
    /// Per rotation: its registration onto the base rotation (identity for the base).
    pub registrations: Vec<Registration>,
    /// Per rotation: its frame → the true 0° frame (OpenCV coordinates).
    pub transforms: Vec<Transform>,
    pub checks: Vec<RotationCheck>,
    pub uncertainty: Uncertainty,
}

/// RMS over a grid of the ROI (0° frame) of the distance between where `a` and `b` (each a frame →
/// 0° map) say a ROI point comes from, pixels; infinite (unbounded) when either has no inverse.
pub fn disagreement_px(a: &Transform, b: &Transform, roi: ScheduleRoi) -> f64 {
    let (Ok(ai), Ok(bi)) = (a.inverse(), b.inverse()) else {
        return f64::INFINITY;
    };
    let step = (roi.width.max(roi.height) / 32).max(1);
    let (mut sq, mut n) = (0.0, 0usize);
    let mut y = roi.y;
    while y < roi.y + roi.height {
        let mut x = roi.x;
        while x < roi.x + roi.width {
            let p = (x as f64, y as f64);
            let (u, v) = (ai.apply(p), bi.apply(p));
            sq += (u.0 - v.0).powi(2) + (u.1 - v.1).powi(2);
            n += 1;
            x += step;
        }
        y += step;
    }
    (sq / n.max(1) as f64).sqrt()
}

/// RMS distance of the ROI's points from `centre` (OpenCV coordinates), pixels.
fn roi_radius_px(roi: ScheduleRoi, centre: (f64, f64)) -> f64 {
    let (hw, hh) = (roi.width as f64 / 2.0, roi.height as f64 / 2.0);
    let (dx, dy) = (
        roi.x as f64 + hw - 0.5 - centre.0,
        roi.y as f64 + hh - 0.5 - centre.1,
    );
    // Mean of |p − c|² over a rectangle: offset² + (w² + h²) / 12.
    (dx * dx + dy * dy + (roi.width.pow(2) + roi.height.pow(2)) as f64 / 12.0).sqrt()
}

/// RMS over `pairs` of the distance between `t(p)` and `q`, pixels.
fn pairs_residual_px(t: &Transform, pairs: &[Pair]) -> f64 {
    let sq: f64 = pairs
        .iter()
        .map(|&(p, q)| {
            let m = t.apply(p);
            (m.0 - q.0).powi(2) + (m.1 - q.1).powi(2)
        })
        .sum();
    (sq / pairs.len().max(1) as f64).sqrt()
}

/// Rig convention (pixel corner origin) ↔ OpenCV coordinates (pixel centre origin).
fn to_rig(c: (f64, f64)) -> (f64, f64) {
    (c.0 + 0.5, c.1 + 0.5)
}

fn distance(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

/// The schedule LED that checks the lighting bias of an off-axis reference light: the lowest schedule LED
/// above the reference's polar angle (its bias is larger, so the two disagree by at least the
/// reference's own bias). `None` for an on-axis reference, or when the schedule has no LED above it.
pub fn check_led(session: &Session) -> Option<usize> {
    let schedule = &session.schedule;
    if schedule.reference.theta_deg == 0.0 {
        return None;
    }
    (0..schedule.leds.len())
        .filter(|&l| schedule.leds[l].theta_deg > schedule.reference.theta_deg + 1e-9)
        .min_by(|&a, &b| {
            schedule.leds[a]
                .theta_deg
                .total_cmp(&schedule.leds[b].theta_deg)
        })
}

/// The centre fitted to one registration per rotation (`None` entries skipped) at the reported angles,
/// and its statistical bound (twice the jackknife standard error over rotations; with fewer than three
/// rotations to leave out, the distance between centres fitted on alternate pairs). OpenCV coordinates.
fn centre_with_bound(sets: &[(Turn, Option<&[Pair]>)]) -> Option<((f64, f64), f64)> {
    let used: Vec<(Turn, &[Pair])> = sets
        .iter()
        .filter_map(|(m, p)| p.filter(|p| !p.is_empty()).map(|p| (*m, p)))
        .collect();
    let c = fit_centre_at_angles(&used)?;
    let n = used.len();
    let bound = if n >= 3 {
        let leave_out: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let rest: Vec<_> = used
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != i)
                    .map(|(_, s)| *s)
                    .collect();
                fit_centre_at_angles(&rest)
            })
            .collect::<Option<_>>()?;
        let mean = leave_out.iter().fold((0.0, 0.0), |m, c| {
            (m.0 + c.0 / n as f64, m.1 + c.1 / n as f64)
        });
        let var: f64 = leave_out
            .iter()
            .map(|c| (c.0 - mean.0).powi(2) + (c.1 - mean.1).powi(2))
            .sum::<f64>()
            * (n - 1) as f64
            / n as f64;
        2.0 * var.sqrt()
    } else {
        let half = |k: usize| -> Option<(f64, f64)> {
            let parts: Vec<(Vec<Pair>, Turn)> = used
                .iter()
                .map(|(m, p)| (p.iter().skip(k).step_by(2).copied().collect(), *m))
                .collect();
            if parts.iter().any(|(p, _)| p.len() < MIN_HALF_PAIRS) {
                return None;
            }
            let sets: Vec<(Turn, &[Pair])> =
                parts.iter().map(|(p, m)| (*m, p.as_slice())).collect();
            fit_centre_at_angles(&sets)
        };
        distance(half(0)?, half(1)?)
    };
    Some((c, bound))
}

/// Places every rotation (module docs). `gray` loads a journaled frame as dark-subtracted luminance.
pub fn solve(
    session: &Session,
    gray: &(dyn Fn(&JournalEntry) -> Result<GrayFrame> + Sync),
    o: &GeometryOptions,
) -> Result<Geometry> {
    let rotations = &session.rotations;
    let schedule = &session.schedule;
    let roi = schedule.roi;
    let wrap = |a: f64| {
        let m = a.rem_euclid(360.0);
        m.min(360.0 - m)
    };
    let base = (0..rotations.len())
        .min_by(|&a, &b| wrap(rotations[a].reached_deg).total_cmp(&wrap(rotations[b].reached_deg)))
        .expect("a schedule has rotations");
    let start = o.prior_centre;
    let target = gray(&rotations[base].reference)?;
    let reg_opts = RegisterOptions {
        model: o.model,
        ..RegisterOptions::default()
    };
    // Rotation j's frame → the base rotation's, a turn about `centre` by the reported angles.
    let to_base = |j: usize, centre: (f64, f64)| -> Result<Transform> {
        let back = table_turn(rotations[base].reached_deg, centre)
            .inverse()
            .map_err(|e| {
                CliError::with_source(
                    format!(
                        "the base rotation's turn (table at {}°)",
                        rotations[base].reached_deg
                    ),
                    e,
                )
            })?;
        Ok(back.then_after(&table_turn(rotations[j].reached_deg, centre)))
    };
    // A calibration places the frames: the lighting bias of the registration does not enter them, so
    // there is nothing for a check LED to bound.
    let check = match o.calibration {
        Some(_) => None,
        None => check_led(session),
    };
    // The check LED's frame at its shortest exposure (registration needs texture, not highlights).
    let check_entry = |j: usize| -> Option<&JournalEntry> {
        check.and_then(|l| {
            rotations[j].leds[l]
                .iter()
                .min_by_key(|e| e.meta.exposure_us)
        })
    };
    let check_target = match check_entry(base) {
        Some(e) => Some(gray(e)?),
        None => None,
    };
    let progress = Progress::new(rotations.len() as u64, "registering rotations", o.quiet);
    // Per rotation: the reference registration, and the check LED's (None where not measured: a
    // failed check leaves the lighting bias unbounded, it does not stop processing).
    let registered: Vec<(Registration, Option<Registration>)> = (0..rotations.len())
        .into_par_iter()
        .map(|j| {
            if j == base {
                progress.inc(1);
                return Ok((
                    Registration {
                        transform: Transform::identity(),
                        residual_px: 0.0,
                        inliers: 0,
                        tracked: 0,
                        pairs: Vec::new(),
                    },
                    None,
                ));
            }
            let moving = gray(&rotations[j].reference)?;
            let what = || {
                format!(
                    "cannot register rotation {j} (table at {}°, frame {})",
                    rotations[j].reached_deg, rotations[j].reference.index
                )
            };
            let flow = register::register(&target, &moving, &to_base(j, start)?, &reg_opts)
                .map_err(|e| CliError::with_source(what(), e))?;
            let r = if o.refine_ecc {
                let ecc = register::register_ecc(
                    &target,
                    &moving,
                    &flow.transform,
                    &register::EccOptions {
                        levels: 1,
                        ..register::EccOptions::default()
                    },
                )
                .map_err(|e| CliError::with_source(format!("{} (ECC refinement)", what()), e))?;
                // The residual of the transform that is used: the tracks under ECC's answer. The
                // centre is fitted to ECC's answer too: its correspondences at the tracked corners.
                let pairs = flow
                    .pairs
                    .iter()
                    .map(|&(p, _)| (p, ecc.transform.apply(p)))
                    .collect();
                Registration {
                    residual_px: pairs_residual_px(&ecc.transform, &flow.pairs),
                    transform: ecc.transform,
                    pairs,
                    ..flow
                }
            } else {
                flow
            };
            let checked = match (&check_target, check_entry(j)) {
                (Some(t), Some(e)) => {
                    let m = gray(e)?;
                    register::register(t, &m, &r.transform, &reg_opts).ok()
                }
                _ => None,
            };
            progress.inc(1);
            Ok((r, checked))
        })
        .collect::<Result<_>>()?;
    progress.finish();
    let (mut registrations, checked): (Vec<Registration>, Vec<Option<Registration>>) =
        registered.into_iter().unzip();
    if o.model == Model::Table && rotations.len() > 1 {
        // The joint rigid fit (free angles) replaces each rotation's similarity.
        let sets: Vec<_> = registrations.iter().map(|r| r.pairs.clone()).collect();
        let (_, turns) = register::fit_table(&sets, (start.0 - 0.5, start.1 - 0.5));
        for (r, t) in registrations.iter_mut().zip(turns) {
            if !r.pairs.is_empty() {
                r.residual_px = pairs_residual_px(&t, &r.pairs);
                r.transform = t;
            }
        }
    }

    // The centre at the reported angles, from the reference's and the check LED's registrations.
    let turns: Vec<Turn> = (0..rotations.len())
        .map(|j| to_base(j, (0.0, 0.0)).map(|t| linear(&t)))
        .collect::<Result<_>>()?;
    let turn_of = |j: usize| turns[j];
    let others: Vec<usize> = (0..rotations.len()).filter(|&j| j != base).collect();
    let reference_sets: Vec<_> = others
        .iter()
        .map(|&j| (turn_of(j), Some(registrations[j].pairs.as_slice())))
        .collect();
    let fitted = centre_with_bound(&reference_sets);
    // Only when every rotation was checked (a partial set would compare unlike centres).
    let check_sets: Option<Vec<(Turn, &[Pair])>> = others
        .iter()
        .map(|&j| {
            checked[j]
                .as_ref()
                .map(|r| (turn_of(j), r.pairs.as_slice()))
        })
        .collect();
    let check_centre = check_sets.and_then(|sets| fit_centre_at_angles(&sets));
    let registered_centre = fitted.map_or(start, |(c, _)| to_rig(c));
    let off_axis = schedule.reference.theta_deg != 0.0;
    let (centre_statistical, centre_lighting) = match fitted {
        None => (f64::INFINITY, None),
        Some((c, s)) => (
            s,
            match (off_axis, check_centre) {
                (false, _) => None,
                (true, Some(k)) => Some(distance(c, k)),
                (true, None) => Some(f64::INFINITY),
            },
        ),
    };

    let (source, centre) = match o.calibration {
        Some(c) => (Source::Calibration, (c.centre_px[0], c.centre_px[1])),
        None => (Source::Registration, registered_centre),
    };
    let (centre_bound, centre_lighting) = match (source, o.calibration) {
        (Source::Calibration, Some(c)) => (c.centre_uncertainty_px.unwrap_or(f64::INFINITY), None),
        _ => (
            centre_statistical + centre_lighting.unwrap_or(0.0),
            centre_lighting,
        ),
    };
    // One rotation: nothing turns, the centre does not matter.
    let centre_bound = if others.is_empty() { 0.0 } else { centre_bound };
    let model: Vec<Transform> = rotations
        .iter()
        .map(|r| table_turn(r.reached_deg, centre))
        .collect();
    let base_turn = table_turn(rotations[base].reached_deg, centre);
    let registered_transforms: Vec<Transform> = registrations
        .iter()
        .map(|r| base_turn.then_after(&r.transform))
        .collect();
    let placement = match source {
        Source::Calibration => Placement::Turntable,
        Source::Registration => o.placement,
    };
    let transforms = match placement {
        Placement::Turntable => model.clone(),
        Placement::Registered => registered_transforms.clone(),
    };
    let radius = roi_radius_px(roi, (centre.0 - 0.5, centre.1 - 0.5));
    let angle_px = ANGLE_ACCURACY_DEG.to_radians() * radius;
    let checks: Vec<RotationCheck> = (0..rotations.len())
        .map(|j| {
            let model_disagreement_px = disagreement_px(&model[j], &registered_transforms[j], roi);
            let turn = 2.0 * (rotations[j].reached_deg.to_radians() / 2.0).sin().abs();
            let mut u = turn * centre_bound + angle_px;
            if placement == Placement::Registered && j != base {
                u += model_disagreement_px;
            }
            RotationCheck {
                model_disagreement_px,
                uncertainty_px: if u.is_nan() { f64::INFINITY } else { u },
            }
        })
        .collect();
    let px = checks.iter().map(|c| c.uncertainty_px).fold(0.0, f64::max);
    let method = match (source, centre_lighting) {
        (Source::Calibration, _) => format!(
            "the calibrated centre's stated uncertainty{} and the reported angle to ±{ANGLE_ACCURACY_DEG}° \
             over the ROI's radius {radius:.0} px",
            if o.calibration.and_then(|c| c.centre_uncertainty_px).is_none() {
                " (none stated: unbounded)"
            } else {
                ""
            }
        ),
        (Source::Registration, None) => format!(
            "twice the jackknife error of the centre (the reference light is on the table's axis: no \
             lighting bias) and the reported angle to ±{ANGLE_ACCURACY_DEG}°"
        ),
        (Source::Registration, Some(_)) => match check {
            Some(l) => format!(
                "twice the jackknife error of the centre + its distance from the centre registered \
                 under LED {} (θ {}°), which bounds the reference LED's lighting bias, and the reported \
                 angle to ±{ANGLE_ACCURACY_DEG}°",
                schedule.leds[l].index, schedule.leds[l].theta_deg
            ),
            None => "the reference LED is off the table's axis and the schedule has no LED above it to \
                     bound the lighting bias of a relief: unbounded"
                .into(),
        },
    };
    Ok(Geometry {
        base,
        source,
        placement,
        centre,
        registered_centre,
        registrations,
        transforms,
        checks,
        uncertainty: Uncertainty {
            px,
            centre_px: centre_bound,
            centre_statistical_px: centre_statistical,
            centre_lighting_px: centre_lighting,
            method,
            check_led: check.map(|l| schedule.leds[l].index),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_is_recovered_from_pairs_at_known_angles() {
        let c = (61.25, 48.5);
        let sets: Vec<([[f64; 2]; 2], Vec<Pair>)> = [30.0, 150.0, 250.0]
            .iter()
            .map(|&a| {
                let t = Transform::rotation_about(a, c);
                let pairs = (0..12)
                    .map(|i| {
                        let p = ((i * 7 % 13) as f64 * 9.0, (i * 5 % 11) as f64 * 8.0);
                        (p, t.apply(p))
                    })
                    .collect();
                ([[t.m[0][0], t.m[0][1]], [t.m[1][0], t.m[1][1]]], pairs)
            })
            .collect();
        let refs: Vec<_> = sets.iter().map(|(m, p)| (*m, p.as_slice())).collect();
        let f = fit_centre_at_angles(&refs).unwrap();
        assert!(distance(f, c) < 1e-9, "{f:?}");
        // No turn: no centre.
        let still = [([[1.0, 0.0], [0.0, 1.0]], sets[0].1.as_slice())];
        assert!(fit_centre_at_angles(&still).is_none());
        // Exact pairs: the jackknife error is zero.
        let opt: Vec<_> = sets.iter().map(|(m, p)| (*m, Some(p.as_slice()))).collect();
        let (c2, bound) = centre_with_bound(&opt).unwrap();
        assert!(distance(c2, c) < 1e-9 && bound < 1e-9);
    }

    #[test]
    fn a_centre_error_moves_a_half_turn_by_twice_itself() {
        let roi = ScheduleRoi {
            x: 40,
            y: 40,
            width: 64,
            height: 64,
        };
        let (a, b) = (
            table_turn(180.0, (70.0, 70.0)),
            table_turn(180.0, (70.3, 70.0)),
        );
        assert!((disagreement_px(&a, &b, roi) - 0.6).abs() < 1e-9);
        let (a, b) = (table_turn(0.0, (70.0, 70.0)), table_turn(0.0, (75.0, 70.0)));
        assert!(disagreement_px(&a, &b, roi) < 1e-12);
    }
}
