//! § 11 of the report: the analytic fit (`abtf fit`, issue 27) against the measurement — what a
//! measured material adds over the best single-lobe glTF model. Each ground-truth material, captured
//! on the report's grid, is fitted with every model; the fit and the measured material (raw RGBA16F,
//! bilinear, the CPU reference) are compared with the analytic truth at the measured directions and
//! at random held-out directions the fit never saw, by PSNR and CIEDE2000.

use super::measure::{queries, ErrorStats};
use abtf::analytic::{reflectance, AnalyticModel};
use abtf::{AngleGrid, Interpolation, Material, MaterialFile};
use abtf_testkit::materials::GroundTruth;
use std::path::Path;
use std::time::{Duration, Instant};

/// One (material, model) row.
pub struct Row {
    pub material: GroundTruth,
    pub model: AnalyticModel,
    pub fit_time: Duration,
    /// The fit against the truth at the grid's own directions.
    pub at_measured: ErrorStats,
    /// The fit against the truth at random directions.
    pub held_out: ErrorStats,
    /// The measured material (bilinear) at the same random directions.
    pub measured_held_out: ErrorStats,
}

/// What § 11 measured.
pub struct Analytic {
    pub size: u32,
    pub directions: u32,
    pub rows: Vec<Row>,
}

const UP: [f64; 3] = [0.0, 0.0, 1.0];

/// Fits every ground-truth material's source file (`{name}-source.abtf` in `tmp`, written by § 1) with
/// every model. `samples`: held-out queries per material.
pub fn measure(
    tmp: &Path,
    grid: &AngleGrid,
    size: u32,
    samples: usize,
) -> Result<Analytic, String> {
    let mut rows = Vec::new();
    let nodes = grid.measured_node_count();
    for g in GroundTruth::ALL {
        let truth = g.model(size);
        let src = tmp.join(format!("{}-source.abtf", g.name()));
        let file = MaterialFile::open(&src).map_err(|e| format!("{}: {e}", src.display()))?;
        let measured = Material::open(&src).map_err(|e| e.to_string())?;
        let held = queries(0xF17 + g as u64, samples, 1, size);
        let mut measured_held_out = ErrorStats::default();
        for q in &held {
            let uv = (
                (q.x as f32 + 0.5) / size as f32,
                (q.y as f32 + 0.5) / size as f32,
            );
            let e = measured
                .evaluate(
                    uv.0,
                    uv.1,
                    q.light.map(|c| c as f32),
                    [0.0, 0.0, 1.0],
                    Interpolation::Bilinear,
                )
                .map_err(|e| e.to_string())?;
            measured_held_out.add(truth.value(q.x, q.y, q.light), e);
        }
        for model in [
            AnalyticModel::Lambert,
            AnalyticModel::Ggx,
            AnalyticModel::GgxAniso,
        ] {
            eprintln!("report: fitting {} with {}", g.name(), model.name());
            let t = Instant::now();
            let maps = abtf_cli::fit::fit_maps(&file, model, true, &tmp.join("fit"))
                .map_err(|e| format!("{} {}: {e}", g.name(), model.name()))?;
            let fit_time = t.elapsed();
            let texel = |x: u32, y: u32| &maps.texels[(y * size + x) as usize];
            let mut held_out = ErrorStats::default();
            for q in &held {
                let r = reflectance(texel(q.x, q.y), q.light, UP);
                held_out.add(truth.value(q.x, q.y, q.light), r.map(|c| c as f32));
            }
            // The measured directions: each query's texel under one of the grid's nodes in turn.
            let mut at_measured = ErrorStats::default();
            for (i, q) in held.iter().enumerate() {
                let (t, p) = grid.node_angles(i as u32 % nodes).expect("a measured node");
                let l = abtf::analytic::light_direction(t, p);
                let r = reflectance(texel(q.x, q.y), l, UP);
                at_measured.add(truth.value(q.x, q.y, l), r.map(|c| c as f32));
            }
            rows.push(Row {
                material: g,
                model,
                fit_time,
                at_measured,
                held_out,
                measured_held_out: measured_held_out.clone(),
            });
        }
    }
    Ok(Analytic {
        size,
        directions: nodes,
        rows,
    })
}

/// § 11 as Markdown.
pub fn write(s: &mut String, a: &Result<Analytic, String>) {
    use std::fmt::Write as _;
    let _ = writeln!(
        s,
        "## 11. The analytic fit: what the measurement adds over the best glTF model\n"
    );
    let a = match a {
        Ok(a) => a,
        Err(e) => {
            let _ = writeln!(s, "Not measured: {e}\n");
            return;
        }
    };
    let _ = writeln!(
        s,
        "`abtf fit` (capture/cli/src/fit.rs, `abtf::analytic_fit`) fits glTF's metallic-roughness BRDF \
         at metallic 0 with KHR_materials_specular and KHR_materials_anisotropy to every texel of each \
         ground-truth material captured at {0}² on the {1} measured directions of § 1's grid. Each fit \
         is compared with the analytic truth at the measured directions (each sampled texel under one \
         grid node in turn) and at random directions over the hemisphere that no capture measured \
         (held out); the last columns are the measured material itself (raw RGBA16F, bilinear) at the \
         same held-out directions. PSNR with peak 1 (a white diffuser), linear RGB; ΔE00 with white = \
         reflectance factor 1. Fit time: both cores, this run.\n",
        a.size, a.directions
    );
    let _ = writeln!(
        s,
        "| material | model | fit time (s) | PSNR at measured (dB) | ΔE00 at measured | PSNR held out (dB) | ΔE00 held out | measured, held out: PSNR (dB) | ΔE00 |"
    );
    let _ = writeln!(
        s,
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for r in &a.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} | {:.2} | {:.3} | {:.2} | {:.3} | {:.2} | {:.3} |",
            r.material.name(),
            r.model.name(),
            r.fit_time.as_secs_f64(),
            r.at_measured.psnr(),
            r.at_measured.mean_delta_e(),
            r.held_out.psnr(),
            r.held_out.mean_delta_e(),
            r.measured_held_out.psnr(),
            r.measured_held_out.mean_delta_e()
        );
    }
    let _ = writeln!(
        s,
        "\nWhere the fit is far below the measured material, one lobe cannot hold the material: the \
         fabric's fibre sheen and the paint's clear coat over flakes (a second lobe and glints) are not \
         a GGX lobe; brushed metal's anisotropic Ward lobe is close to an anisotropic GGX one. \
         `residual.png` of `abtf fit` shows where, texel by texel.\n"
    );
}
