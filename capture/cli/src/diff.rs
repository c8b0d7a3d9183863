//! `abtf diff A.abtf B.abtf`: how far two materials on the same grid are apart — per grid node and
//! overall PSNR and max abs error over linear RGB, and a heatmap of where. This is how a simulated
//! capture is checked against its truth, how two captures of the same part are compared (damage
//! assessment), and how much a conversion lost: values come from [`abtf::NodeSource`], so a PCA file
//! is compared through its reconstruction, node by node, whatever either file's representation.
//!
//! PSNR uses a peak of 1.0 (linear reflectance of a white diffuser): PSNR = 10 · log10(1 / MSE) dB, MSE
//! over every texel and RGB channel. Alpha is ignored. The pole node is compared like any node.

use abtf::{MaterialFile, NodeSource};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::output::{save_png, PngEffort};
use abtf_capture::progress::Progress;
use image::{ImageBuffer, Rgb};
use serde::Serialize;
use std::path::Path;

/// One node's figures.
#[derive(Clone, Debug, Serialize)]
pub struct NodeDiff {
    pub node: u32,
    /// θ, φ of the node in degrees; `null` for the pole node.
    pub theta_deg: Option<f32>,
    pub phi_deg: Option<f32>,
    pub psnr_db: f64,
    pub max_abs: f64,
    pub rmse: f64,
}

/// The whole comparison.
#[derive(Clone, Debug, Serialize)]
pub struct DiffReport {
    pub a: String,
    pub b: String,
    /// What each file stores, as `abtf inspect` names it.
    pub a_representation: String,
    pub b_representation: String,
    /// Over all nodes, texels and channels.
    pub psnr_db: f64,
    pub max_abs: f64,
    pub rmse: f64,
    /// The node with the lowest PSNR.
    pub worst_node: u32,
    pub nodes: Vec<NodeDiff>,
}

impl DiffReport {
    /// A human-readable summary: overall figures and the five worst nodes.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "{} ({}) vs {} ({}), {} nodes\noverall: PSNR {:.2} dB, max abs {:.5}, RMSE {:.6} (linear, peak 1)\n",
            self.a,
            self.a_representation,
            self.b,
            self.b_representation,
            self.nodes.len(),
            self.psnr_db,
            self.max_abs,
            self.rmse
        );
        let mut worst: Vec<&NodeDiff> = self.nodes.iter().collect();
        worst.sort_by(|x, y| x.psnr_db.total_cmp(&y.psnr_db));
        s.push_str("worst nodes:\n");
        for l in worst.iter().take(5) {
            let at = match (l.theta_deg, l.phi_deg) {
                (Some(t), Some(p)) => format!("θ {t} φ {p}"),
                _ => "pole".into(),
            };
            s.push_str(&format!(
                "  node {:4} ({at}): PSNR {:.2} dB, max abs {:.5}\n",
                l.node, l.psnr_db, l.max_abs
            ));
        }
        s
    }
}

fn psnr(mse: f64) -> f64 {
    if mse <= 0.0 {
        f64::INFINITY
    } else {
        -10.0 * mse.log10()
    }
}

/// Compares `a` and `b` node by node (mip 0, reconstructed where a file is a PCA); writes a heatmap of
/// the per-texel RMS error over all nodes to `heatmap` when given (black = equal, white ≥ `HEATMAP_FULL_SCALE`).
pub fn diff(a: &Path, b: &Path, heatmap: Option<&Path>, quiet: bool) -> Result<DiffReport> {
    let open =
        |p: &Path| MaterialFile::open(p).with_context(|| format!("cannot open {}", p.display()));
    let (fa, fb) = (open(a)?, open(b)?);
    if (fa.width(), fa.height()) != (fb.width(), fb.height()) {
        return Err(CliError::msg(format!(
            "{} is {}×{} but {} is {}×{}: only materials of the same size can be compared",
            a.display(),
            fa.width(),
            fa.height(),
            b.display(),
            fb.width(),
            fb.height()
        )));
    }
    if fa.grid() != fb.grid() {
        return Err(CliError::msg(format!(
            "{} and {} have different angle grids ({}×{} vs {}×{}, or different angles): \
             compare captures made with the same scan schedule",
            a.display(),
            b.display(),
            fa.grid().theta_count(),
            fa.grid().phi_count(),
            fb.grid().theta_count(),
            fb.grid().phi_count()
        )));
    }
    let (sa, sb) = (NodeSource::new(&fa), NodeSource::new(&fb));
    let sa = sa.with_context(|| format!("reading {}", a.display()))?;
    let sb = sb.with_context(|| format!("reading {}", b.display()))?;
    let texels = (fa.width() * fa.height()) as usize;
    let mut per_texel = vec![0.0f64; texels];
    let (mut sum_sq, mut max_abs) = (0.0f64, 0.0f64);
    let node_count = sa.node_count();
    let mut nodes = Vec::new();
    let progress = Progress::new(node_count as u64, "comparing nodes", quiet);
    for node in 0..node_count {
        let x = sa
            .node(node)
            .with_context(|| format!("reading node {node} of {}", a.display()))?;
        let y = sb
            .node(node)
            .with_context(|| format!("reading node {node} of {}", b.display()))?;
        let (mut l_sq, mut l_max) = (0.0f64, 0.0f64);
        for ((acc, x), y) in per_texel.iter_mut().zip(&x.texels).zip(&y.texels) {
            for c in 0..3 {
                let d = (x[c] - y[c]) as f64;
                l_sq += d * d;
                *acc += d * d;
                l_max = l_max.max(d.abs());
            }
        }
        sum_sq += l_sq;
        max_abs = max_abs.max(l_max);
        let mse = l_sq / (texels * 3) as f64;
        let angles = fa.grid().node_angles(node);
        nodes.push(NodeDiff {
            node,
            theta_deg: angles.map(|a| a.0),
            phi_deg: angles.map(|a| a.1),
            psnr_db: psnr(mse),
            max_abs: l_max,
            rmse: mse.sqrt(),
        });
        progress.inc(1);
    }
    progress.finish();
    let n = node_count as f64;
    if let Some(path) = heatmap {
        let (w, h) = (fa.width(), fa.height());
        let img = ImageBuffer::from_fn(w, h, |x, y| {
            // Image row 0 is the top; ABTF rows are bottom first.
            let i = ((h - 1 - y) * w + x) as usize;
            let rms = (per_texel[i] / (3.0 * n)).sqrt();
            heat(rms / HEATMAP_FULL_SCALE)
        });
        save_png(&img, path, PngEffort::Small)?;
    }
    let mse = sum_sq / (texels as f64 * 3.0 * n);
    let worst_node = nodes
        .iter()
        .min_by(|x, y| x.psnr_db.total_cmp(&y.psnr_db))
        .map(|l| l.node)
        .unwrap_or(0);
    Ok(DiffReport {
        a: a.display().to_string(),
        b: b.display().to_string(),
        a_representation: crate::inspect::representation(&fa),
        b_representation: crate::inspect::representation(&fb),
        psnr_db: psnr(mse),
        max_abs,
        rmse: mse.sqrt(),
        worst_node,
        nodes,
    })
}

/// The RMS error (linear) the heatmap shows as its brightest colour.
pub const HEATMAP_FULL_SCALE: f64 = 0.05;

/// A black → red → yellow → white ramp for t in [0, 1] (clamped).
fn heat(t: f64) -> Rgb<u8> {
    let t = t.clamp(0.0, 1.0);
    let c = |x: f64| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    Rgb([c(3.0 * t), c(3.0 * t - 1.0), c(3.0 * t - 2.0)])
}
