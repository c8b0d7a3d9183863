//! `abtf calibrate CAL --out calibration.json [--json]`: the rig's geometry from a session of a
//! calibration target — a flat, matte, high-contrast pattern shot on the same rig as the samples
//! (`abtf simulate --calibration-target`, `abtf scan --calibration-target`).
//!
//! A flat target has no relief, so its registration has no lighting bias (docs/capture.md): the
//! rotation centre fitted to it at the reported angles ([`crate::geometry`]) is what a sample session
//! then uses (`abtf process --calibration`) instead of registering itself. The file states the centre's
//! uncertainty (twice its jackknife error over the rotations, plus its disagreement with the centre
//! registered under a second LED where the plan has one) and the frame size it was measured on.
//!
//! Not measured here: the pixel scale (the plan's `size_mm` states it) and the LED gains (a white
//! target: `abtf process --flat`).

use crate::error::{CliError, Result};
use crate::geometry::{GeometryOptions, Placement};
use crate::register::Model;
use crate::session::{Calibration, Session, Target};
use serde::Serialize;
use std::path::PathBuf;

/// Fewest rotations a calibration takes: the centre needs two turns to be fitted and a third to be
/// cross-checked (the jackknife leaves one out).
pub const MIN_ROTATIONS: usize = 4;

/// What `abtf calibrate` was asked.
#[derive(Clone, Debug)]
pub struct CalibrateOptions {
    pub session: PathBuf,
    pub out: PathBuf,
    pub quiet: bool,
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
}

/// Measures the calibration and writes it (atomically) to `o.out`.
pub fn calibrate(o: &CalibrateOptions) -> Result<Calibrated> {
    let session = Session::open(&o.session)?;
    let plan = &session.plan;
    if plan.target != Some(Target::CalibrationTarget) {
        return Err(CliError::msg(format!(
            "{} is not a session of a calibration target (its plan does not say it shot one): a \
             sample's relief would bias the centre. Shoot a flat, matte, high-contrast target on the \
             same rig (abtf scan --calibration-target, or abtf simulate --calibration-target) and \
             calibrate with that",
            o.session.display()
        )));
    }
    if session.rotations.len() < MIN_ROTATIONS {
        return Err(CliError::msg(format!(
            "{} has {} rotation(s); a calibration needs at least {MIN_ROTATIONS} to fit the centre \
             and bound its error",
            o.session.display(),
            session.rotations.len()
        )));
    }
    let cam = &plan.camera;
    let g = crate::process::solve_geometry(
        &session,
        &GeometryOptions {
            model: Model::Similarity,
            refine_ecc: false,
            placement: Placement::Turntable,
            calibration: None,
            prior_centre: plan.nominal_centre(),
            quiet: o.quiet,
        },
    )?;
    let u = &g.uncertainty;
    // A flat target has no relief: where the plan has no second LED to check, the lighting part is 0.
    let lighting = u.centre_lighting_px.filter(|l| l.is_finite());
    let bound = u.centre_statistical_px + lighting.unwrap_or(0.0);
    if !bound.is_finite() {
        return Err(CliError::msg(format!(
            "{}: the rotation centre could not be bounded (the turns are too small to tell it, or \
             too few corners were tracked); shoot the target over the whole turn",
            o.session.display()
        )));
    }
    let calibration = Calibration {
        centre_px: [g.registered_centre.0, g.registered_centre.1],
        source: "calibration target".into(),
        led_gain: Default::default(),
        centre_uncertainty_px: Some(bound),
        camera_px: Some([cam.width, cam.height]),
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
            "twice the jackknife error of the centre (a flat target: no lighting bias)".into()
        },
        camera_px: [cam.width, cam.height],
        rotations: session.rotations.len(),
        model_disagreement_px: g.checks.iter().map(|c| c.model_disagreement_px).collect(),
    })
}
