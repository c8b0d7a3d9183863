//! § 9 of the report: the representations on a photo-like material — a simulated scan of a real
//! photograph with relief (capture/tests/photos/coffee.png through `abtf simulate --sample --relief`),
//! whose noise-free truth (RGBA16F) each representation is converted from. High-frequency texture is
//! where BC7 / BC6H lose most; of the analytic materials of § 1 only the matte fabric's weave shows it.

use abtf::convert::{convert, gpu_bytes, ConvertOptions};
use abtf::{MaterialFile, NodeSource, Representation};
use abtf_capture::colour::delta_e::{de2000, lab_from_rec709};
use std::path::Path;
use std::time::{Duration, Instant};

/// The representations compared against the truth.
const REPRESENTATIONS: [&str; 6] = ["rgba8-srgb", "rgba8", "bc7-srgb", "bc7", "bc6h", "pca8-f16"];

pub struct Row {
    pub representation: String,
    pub psnr_db: f64,
    /// CIEDE2000 over every node and texel: mean, 95th percentile, max.
    pub de: (f64, f64, f64),
    pub gpu_bytes: u64,
    pub file_bytes: u64,
    pub convert: Duration,
    pub load: Duration,
}

pub struct Photo {
    pub size: (u32, u32),
    pub nodes: u32,
    pub truth_gpu_bytes: u64,
    pub rows: Vec<Row>,
}

/// ΔE00 of every texel of every node of `b` against `a` (linear Rec. 709, D65).
fn delta_e(a: &MaterialFile, b: &MaterialFile) -> Result<(f64, f64, f64), String> {
    let (sa, sb) = (
        NodeSource::new(a).map_err(|e| e.to_string())?,
        NodeSource::new(b).map_err(|e| e.to_string())?,
    );
    let mut de = Vec::new();
    for node in 0..sa.node_count() {
        let (ia, ib) = (
            sa.node(node).map_err(|e| e.to_string())?,
            sb.node(node).map_err(|e| e.to_string())?,
        );
        for (ta, tb) in ia.texels.iter().zip(&ib.texels) {
            let lab = |t: &[f32; 4]| lab_from_rec709([t[0] as f64, t[1] as f64, t[2] as f64]);
            de.push(de2000(lab(ta), lab(tb)));
        }
    }
    de.sort_by(f64::total_cmp);
    let n = de.len().max(1);
    let mean = de.iter().sum::<f64>() / n as f64;
    let p95 = de
        .get((n * 95 / 100).min(n - 1))
        .copied()
        .unwrap_or(f64::NAN);
    Ok((mean, p95, de.last().copied().unwrap_or(f64::NAN)))
}

/// `abtf simulate` of a photograph as a sample with relief 3, no effects: its truth is
/// `session/truth.abtf`.
pub(super) fn simulate_sample(
    bin: &Path,
    session: &Path,
    photo: &Path,
    rotations: &str,
    leds: &str,
    size: &str,
) -> Result<(), String> {
    super::geometry::run_output(
        bin,
        &[
            "simulate",
            "--quiet",
            "--session",
            &session.to_string_lossy(),
            "--rotations",
            rotations,
            "--leds",
            leds,
            "--size",
            size,
            "--effects",
            "none",
            "--sample",
            &photo.to_string_lossy(),
            "--relief",
            "3",
        ],
    )?;
    Ok(())
}

/// Simulates the scan, converts its truth to each representation and measures.
pub fn measure(root: &Path, tmp: &Path, quick: bool) -> Result<Photo, String> {
    let bin = super::geometry::abtf(root, quick)?;
    let dir = tmp.join("photo");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let session = dir.join("session");
    let photo = root.join("capture/tests/photos/coffee.png");
    let (rotations, leds, size) = if quick {
        ("4", "3", "160")
    } else {
        ("12", "8", "320")
    };
    eprintln!("report: a photo-like material (coffee.png, {leds} LEDs × {rotations} rotations)");
    simulate_sample(&bin, &session, &photo, rotations, leds, size)?;
    let truth_path = session.join("truth.abtf");
    let truth = MaterialFile::open(&truth_path).map_err(|e| e.to_string())?;
    let grid = truth.grid().clone();
    let (w, h) = (truth.width(), truth.height());
    let mut rows = Vec::new();
    for name in REPRESENTATIONS {
        let rep = Representation::parse(name).map_err(|e| e.to_string())?;
        let path = dir.join(format!("photo-{name}.abtf"));
        let t = Instant::now();
        convert(&truth, &path, rep, &ConvertOptions::default())
            .map_err(|e| format!("convert to {name}: {e}"))?;
        let convert_time = t.elapsed();
        let out = MaterialFile::open(&path).map_err(|e| e.to_string())?;
        let diff = abtf_cli::diff::diff(&truth_path, &path, None, true)
            .map_err(|e| format!("diff {name}: {e}"))?;
        rows.push(Row {
            representation: name.to_string(),
            psnr_db: diff.psnr_db,
            de: delta_e(&truth, &out)?,
            gpu_bytes: gpu_bytes(rep, &grid, w, h),
            file_bytes: std::fs::metadata(&path).map_err(|e| e.to_string())?.len(),
            convert: convert_time,
            load: super::load_time(&path)?,
        });
    }
    Ok(Photo {
        size: (w, h),
        nodes: grid.node_count(),
        truth_gpu_bytes: gpu_bytes(truth.representation(), &grid, w, h),
        rows,
    })
}

/// The section.
pub fn write(s: &mut String, photo: &Result<Photo, String>) {
    use std::fmt::Write as _;
    let _ = writeln!(
        s,
        "## 9. A photo-like material: block compression and PCA on texture\n"
    );
    let p = match photo {
        Err(e) => {
            let _ = writeln!(s, "Not measured: {e}\n");
            return;
        }
        Ok(p) => p,
    };
    let _ = writeln!(
        s,
        "A simulated scan of a real photograph with relief (`abtf simulate --sample \
         capture/tests/photos/coffee.png --relief 3 --effects none`): its noise-free truth, {}×{} \
         texels × {} nodes RGBA16F ({:.1} MiB on the GPU), converted with `abtf convert \
         --representation R` (default quality) and compared with it node by node: PSNR over linear \
         RGB (peak 1, `abtf diff`), CIEDE2000 of every texel (linear Rec. 709, D65). Load: open and \
         read every layer as stored (the CPU path into Unity), one thread.\n",
        p.size.0,
        p.size.1,
        p.nodes,
        p.truth_gpu_bytes as f64 / (1 << 20) as f64
    );
    let _ = writeln!(
        s,
        "| representation | PSNR dB | ΔE00 mean / 95th pct / max | GPU memory | file | convert | load |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for r in &p.rows {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.3} / {:.3} / {:.2} | {:.2} MiB ({:.3}×) | {:.2} MiB | {:.0} ms | {:.1} ms |",
            r.representation,
            r.psnr_db,
            r.de.0,
            r.de.1,
            r.de.2,
            r.gpu_bytes as f64 / (1 << 20) as f64,
            r.gpu_bytes as f64 / p.truth_gpu_bytes as f64,
            r.file_bytes as f64 / (1 << 20) as f64,
            r.convert.as_secs_f64() * 1e3,
            r.load.as_secs_f64() * 1e3
        );
    }
    let _ = writeln!(s);
}
