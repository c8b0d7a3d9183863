//! `abtf fit`: its arguments and its run.
//!
//! Fit an analytic material (glTF PBR: base colour, normal, roughness, F0, anisotropy) to every texel
//! of a measured one; write the maps, a residual map, a JSON report and a .glb.

use crate::fit::{fit, FitOptions, FitReport};
use abtf::analytic::AnalyticModel;
use abtf_capture::error::Result;
use abtf_capture::output::print_report;
use std::path::PathBuf;

/// Which analytic model `abtf fit` uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Diffuse albedo and normal only (photometric stereo).
    Lambert,
    /// Plus an isotropic GGX lobe (F0, roughness).
    Ggx,
    /// Plus an anisotropic GGX lobe (F0, roughness, anisotropy strength and direction).
    GgxAniso,
}

impl ModelArg {
    fn model(self) -> AnalyticModel {
        match self {
            ModelArg::Lambert => AnalyticModel::Lambert,
            ModelArg::Ggx => AnalyticModel::Ggx,
            ModelArg::GgxAniso => AnalyticModel::GgxAniso,
        }
    }
}

/// Fit an analytic material (glTF PBR) to every texel of a measured one: PBR maps, a residual map, a
/// JSON report and a .glb (a plane and a sphere carrying it).
#[derive(clap::Args)]
pub struct Args {
    /// The measured .abtf file (raw, PCA or BC: a PCA or BC file is fitted through its decoder).
    pub file: PathBuf,
    /// The folder to write into (created; the files `abtf fit` writes are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// The analytic model (a one-rotation file cannot show anisotropy: ggx-aniso becomes ggx).
    #[arg(long, value_enum, default_value_t = ModelArg::GgxAniso)]
    pub model: ModelArg,
    /// Fit a smaller copy: the maps at most this many texels on their longer side (each node
    /// box-filtered by an integer factor; what the Unity importer's Fit resolution does). 0 = full size.
    #[arg(long, default_value_t = 0)]
    pub max_side: u32,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

fn text(r: &FitReport) -> String {
    let mut s = format!(
        "fitted {} ({}×{}, {} directions, {}) with {}\n",
        r.input, r.width, r.height, r.directions, r.representation, r.model
    );
    for n in &r.notes {
        s += &format!("note: {n}\n");
    }
    s += &format!(
        "residual RMS per texel: mean {:.4}, median {:.4}, p95 {:.4}, max {:.4}; PSNR {:.1} dB at the \
         measured directions; {:.1} % of samples down-weighted as outliers\n",
        r.residual.mean,
        r.residual.p50,
        r.residual.p95,
        r.residual.max,
        r.residual.psnr_db,
        100.0 * r.residual.outlier_fraction
    );
    s += &format!("wrote {} files into {}\n", r.files.len(), r.out);
    s
}

/// Runs `abtf fit`; `quiet`: no progress bars.
pub fn run(args: Args, quiet: bool) -> Result<()> {
    let report = fit(&FitOptions {
        input: args.file,
        out: args.out,
        model: args.model.model(),
        max_side: args.max_side,
        quiet,
    })?;
    print_report(&report, args.json, text)
}
