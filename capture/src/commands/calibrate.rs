//! `abtf calibrate`: its arguments and its run.
//!
//! Measure the rig from a session of a target and write calibration.json for `abtf process
//! --calibration`: the rotation centre from a calibration target (a flat, matte, high-contrast
//! pattern), the camera's colour correction from a colour target (the ColorChecker Classic).

use crate::args::*;
use crate::error::Result;
use crate::outln;
use std::path::PathBuf;

/// Measure the rig from a session of a target and write calibration.json for `abtf process
/// --calibration`: the rotation centre from a calibration target (a flat, matte, high-contrast
/// pattern), the camera's colour correction from a colour target (the ColorChecker Classic).
#[derive(clap::Args)]
pub struct Args {
    /// The target's session folder.
    pub dir: PathBuf,
    /// Where to write the calibration (JSON, capture/SESSION.md); a calibration already there
    /// keeps what this target does not measure.
    #[arg(long)]
    pub out: PathBuf,
    /// A colour target: the chart's rectangle in the processed target, texels X,Y,W,H (X,Y the
    /// top-left corner) [default: found].
    #[arg(long, value_name = "X,Y,W,H")]
    pub chart: Option<Roi>,
    /// A colour target: the correction to store [default: matrix-3x3 or root-polynomial-2,
    /// whichever has the lower leave-one-out ΔE2000].
    #[arg(long, value_enum)]
    pub model: Option<crate::colour::correction::CorrectionModel>,
    /// A calibration target: the side of the square its four scale marks' centres lie on, mm, as
    /// measured on the print (a target whose marks are not found is then refused) [default: 90,
    /// the documented target's; without marks the centre is calibrated and the scale is not].
    #[arg(long, value_name = "MM")]
    pub mark_spacing_mm: Option<f64>,
    /// A colour target: a session of a white diffuse target (same LEDs and camera) whose per-LED
    /// flat fields correct the target as `abtf process --flat` corrects the samples — give it
    /// when the samples are processed with one (a vignetting lens or uneven LEDs otherwise read
    /// as colour).
    #[arg(long, value_name = "DIR")]
    pub flat: Option<PathBuf>,
    /// Print the measurement as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Runs `abtf calibrate`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        dir,
        out,
        chart,
        model,
        mark_spacing_mm,
        flat,
        json,
    } = args;
    use crate::calibrate::{calibrate, CalibrateOptions, Outcome};
    let outcome = calibrate(&CalibrateOptions {
        session: dir,
        out: out.clone(),
        chart: chart.map(|r| [r.x, r.y, r.width, r.height]),
        model,
        mark_spacing_mm,
        flat,
        quiet: quiet || json,
    })?;
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&outcome).expect("the report serialises")
        );
    } else if quiet {
    } else if let Outcome::Colour(c) = &outcome {
        note!(
            "wrote {}: colour correction {} (leave-one-out ΔE2000 mean {:.2}, max {:.2}; \
             fitted mean {:.2}, max {:.2})",
            out.display(),
            c.colour.model.name(),
            c.colour.leave_one_out.mean_de2000,
            c.colour.leave_one_out.max_de2000,
            c.colour.fitted.mean_de2000,
            c.colour.fitted.max_de2000
        );
        if c.chart_turn_deg != 0 {
            note!(
                "  the chart lies turned {}° clockwise from upright (found from its colours)",
                c.chart_turn_deg
            );
        }
        for k in &c.candidates {
            note!(
                "  {:<18} leave-one-out mean {:6.2} max {:6.2}   fitted mean {:6.2} max {:6.2}",
                k.model.name(),
                k.leave_one_out.mean_de2000,
                k.leave_one_out.max_de2000,
                k.fitted.mean_de2000,
                k.fitted.max_de2000
            );
        }
        for p in &c.colour.patches {
            note!(
                "  {:<22} ΔE2000 leave-one-out {:5.2}, fitted {:5.2}",
                p.name,
                p.de2000,
                p.fitted_de2000
            );
        }
    } else if let Outcome::Geometry(c) = &outcome {
        note!(
            "wrote {}: rotation centre {:.3}, {:.3} px ± {:.3} px ({}; {} rotations of {}×{} \
             frames)",
            out.display(),
            c.centre_px[0],
            c.centre_px[1],
            c.centre_uncertainty_px,
            c.method,
            c.rotations,
            c.camera_px[0],
            c.camera_px[1]
        );
        if let Some(s) = &c.scale {
            note!(
                "  pixel scale {:.5} mm/px ± {:.5} ({} rotations; scale marks {} mm apart, \
                 {:.1} px in radius)",
                s.mm_per_px,
                s.uncertainty_mm_per_px,
                s.side_px.len(),
                s.mark_spacing_mm,
                s.mark_radius_px
            );
        }
    }
    Ok(())
}
