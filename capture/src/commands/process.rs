//! `abtf process`: its arguments and its run.
//!
//! Register, correct and crop a raw session folder (capture/SESSION.md) into an .abtf file.

use crate::args::*;
use crate::error::Result;
use std::path::PathBuf;

/// Register, correct and crop a raw session folder (capture/SESSION.md) into an .abtf file.
#[derive(clap::Args)]
pub struct Args {
    /// The session folder (session.json, journal.csv, frames/).
    pub dir: PathBuf,
    /// The .abtf file to write (written to a temporary name and renamed when complete).
    #[arg(long)]
    pub out: PathBuf,
    /// Registration model fitted by RANSAC to the tracked corners.
    #[arg(long, value_enum, default_value_t = RegModel::Similarity)]
    pub model: RegModel,
    /// How each frame is resampled (once) into the 0° frame.
    #[arg(long, value_enum, default_value_t = Resample::Lanczos4)]
    pub resample: Resample,
    /// Texel format stored in the file.
    #[arg(long, value_enum, default_value_t = Texel::Rgba16f)]
    pub texel: Texel,
    #[command(flatten)]
    pub storage: LayerStorage,
    /// A calibration file (rotation centre, LED gains) instead of DIR/calibration.json.
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// Store the rotation centre fitted from the registrations here, for later scans.
    #[arg(long, value_name = "FILE.json")]
    pub save_calibration: Option<PathBuf>,
    /// A session of a white diffuse target (same LEDs and camera): per-LED flat fields.
    #[arg(long, value_name = "DIR")]
    pub flat: Option<PathBuf>,
    /// Refine each rotation's registration with ECC (most accurate; seconds per rotation).
    #[arg(long)]
    pub refine_ecc: bool,
    /// Without a calibration, place each rotation by `turntable`: a turn about the fitted centre by
    /// the angle the rig reported (its encoder); or by `registered`: its own registration.
    #[arg(long, value_enum, default_value_t = PlaceBy::Turntable)]
    pub placement: PlaceBy,
    /// Warn when the geometry's uncertainty (a bound on how far frames may be misplaced over the
    /// ROI) exceeds this many pixels.
    #[arg(long, value_name = "PX", default_value_t = crate::geometry::DEFAULT_UNCERTAINTY_LIMIT_PX)]
    pub uncertainty_limit: f64,
}

/// Runs `abtf process`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let Args {
        dir,
        out,
        model,
        resample,
        texel,
        storage:
            LayerStorage {
                quality,
                mips,
                compress,
            },
        calibration,
        save_calibration,
        flat,
        refine_ecc,
        uncertainty_limit,
        placement,
    } = args;
    use crate::process::{process, ProcessOptions, Resampling};
    use crate::register::Model;
    let mut opts = ProcessOptions::new(dir, out.clone());
    opts.model = match model {
        RegModel::Similarity => Model::Similarity,
        RegModel::Homography => Model::Homography,
        RegModel::Table => Model::Table,
    };
    opts.resampling = match resample {
        Resample::Linear => Resampling::Linear,
        Resample::Lanczos4 => Resampling::Lanczos4,
    };
    (opts.texel_format, opts.block) = texel.storage();
    opts.block_quality = quality.block();
    opts.mips = mips;
    opts.compression = compress.into();
    opts.calibration = calibration;
    opts.save_calibration = save_calibration;
    opts.flat = flat;
    opts.refine_ecc = refine_ecc;
    opts.quiet = quiet;
    opts.uncertainty_limit_px = uncertainty_limit;
    opts.placement = match placement {
        PlaceBy::Turntable => crate::geometry::Placement::Turntable,
        PlaceBy::Registered => crate::geometry::Placement::Registered,
    };
    let done = process(&opts)?;
    if !quiet {
        let worst = done
            .rotations
            .iter()
            .map(|r| r.residual_px)
            .fold(0.0, f64::max);
        note!(
            "wrote {}: {}×{}, {} layers; geometry from {}, rotation centre {:.2}, {:.2} px; \
             uncertainty {} px ({}); worst corner scatter {worst:.3} px",
            out.display(),
            done.width,
            done.height,
            done.layers,
            done.geometry,
            done.centre_px[0],
            done.centre_px[1],
            crate::process::fmt_px(done.uncertainty.px),
            done.uncertainty.method
        );
    }
    if let Some(w) = &done.warning {
        note!("warning: {w}");
    }
    Ok(())
}
