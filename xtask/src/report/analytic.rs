//! § 11 of the report: the analytic fit (`abtf fit`, issue 27) against the measurement — what a
//! measured material adds over the best single-lobe glTF model. Each ground-truth material, captured
//! on the report's grid, is fitted with every model; the fit and the measured material (raw RGBA16F,
//! bilinear, the CPU reference) are compared with the analytic truth at the measured directions and
//! at random held-out directions the fit never saw, by PSNR and CIEDE2000.
//!
//! The photo-based materials (§ 9's coffee scan and § 10's Wang atlas of gravel: simulated scans of
//! real photographs with relief, no analytic truth) are judged against their own measured nodes:
//! every node, and a leave-rotations-out test — every other rotation held out of the fit, and the
//! measured material rebuilt from the other rotations alone, both judged at the held-out nodes.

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

/// One photo-based material: the fit against its measured nodes.
pub struct HeldOutRow {
    pub name: &'static str,
    pub width: u32,
    pub height: u32,
    pub directions: u32,
    pub held_out: u32,
    pub model: AnalyticModel,
    pub fit_time: Duration,
    /// The fit of every node against every node.
    pub fit_all: ErrorStats,
    /// The fit without the held-out nodes, at them.
    pub fit_held_out: ErrorStats,
    /// The measured material rebuilt without them (bilinear), at them.
    pub measured_held_out: ErrorStats,
    /// The residual map of the fit of every node (docs/images).
    pub residual_png: String,
    /// The residual map's white, as an RMS error.
    pub residual_scale: f64,
}

/// What § 11 measured.
pub struct Analytic {
    pub size: u32,
    pub directions: u32,
    pub rows: Vec<Row>,
    pub held_out: Result<Vec<HeldOutRow>, String>,
}

/// Random texels judged per node of a photo-based material.
const TEXELS_PER_NODE: usize = 512;

/// The photo-based materials § 9 and § 10 wrote into `tmp` (module docs), each fitted twice; the fit's
/// residual map goes to `images`.
fn held_out_rows(tmp: &Path, images: &Path) -> Result<Vec<HeldOutRow>, String> {
    use abtf::analytic_maps::{encode, FitMap, MapScales};
    use abtf::fitted::{error_stats, fit_file, fitted_model, FitFileOptions, Unobserved};
    let mut rows = Vec::new();
    for (name, stem, path) in [
        (
            "coffee (§ 9: a photo with relief)",
            "coffee",
            tmp.join("photo/session/truth.abtf"),
        ),
        (
            "gravel, Wang atlas (§ 10)",
            "gravel-wang",
            tmp.join("tiling/wang.abtf"),
        ),
    ] {
        let file = MaterialFile::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let grid = file.grid().clone();
        let (w, h) = (file.width(), file.height());
        // Every other rotation held out (φ index odd).
        let held: Vec<u32> = (0..grid.theta_count())
            .flat_map(|t| (1..grid.phi_count()).step_by(2).map(move |p| (t, p)))
            .map(|(t, p)| grid.node(t, p))
            .collect();
        if held.is_empty() {
            return Err(format!("{name}: one rotation, nothing to hold out"));
        }
        // The model both fits can show: anisotropy only where the kept rotations measure it.
        let (model, _) = fitted_model(&file, AnalyticModel::GgxAniso, &held);
        let opts = |exclude: Vec<u32>| FitFileOptions {
            mip: 0,
            max_side: 0,
            scratch_dir: Some(tmp.to_path_buf()),
            exclude_nodes: exclude,
        };
        eprintln!(
            "report: fitting {name} ({w}×{h}, {} nodes)",
            grid.measured_node_count()
        );
        let t = Instant::now();
        let all =
            fit_file(&file, model, &opts(Vec::new()), &Unobserved).map_err(|e| e.to_string())?;
        let fit_time = t.elapsed();
        let part =
            fit_file(&file, model, &opts(held.clone()), &Unobserved).map_err(|e| e.to_string())?;
        // The measured material from the kept rotations only.
        let kept_phi: Vec<f32> = grid.phi_deg().iter().copied().step_by(2).collect();
        let sparse_grid =
            AngleGrid::new(grid.theta_deg().to_vec(), kept_phi).map_err(|e| e.to_string())?;
        let source = abtf::NodeSource::new(&file).map_err(|e| e.to_string())?;
        let mut layers = Vec::new();
        for t in 0..grid.theta_count() {
            for p in (0..grid.phi_count()).step_by(2) {
                layers.push(source.node(grid.node(t, p)).map_err(|e| e.to_string())?);
            }
        }
        let sparse_path = tmp.join(format!("{stem}-kept-rotations.abtf"));
        abtf::write_material(
            &sparse_path,
            sparse_grid,
            &layers,
            abtf::WriteOptions {
                texel_format: abtf::TexelFormat::Rgba16Float,
                ..abtf::WriteOptions::default()
            },
        )
        .map_err(|e| e.to_string())?;
        let sparse = Material::open(&sparse_path).map_err(|e| e.to_string())?;
        let texels = queries(0xC0FFEE + rows.len() as u64, TEXELS_PER_NODE, 1, w.min(h));
        let (mut fit_all, mut fit_held_out, mut measured_held_out) = (
            ErrorStats::default(),
            ErrorStats::default(),
            ErrorStats::default(),
        );
        for node in 0..grid.measured_node_count() {
            let img = source.node(node).map_err(|e| e.to_string())?;
            let (th, ph) = grid.node_angles(node).expect("a measured node");
            let l = abtf::analytic::light_direction(th, ph);
            let is_held = held.contains(&node);
            for q in &texels {
                let k = (q.y * w + q.x) as usize;
                let truth = [0, 1, 2].map(|c| f64::from(img.texels[k][c]));
                let f = |m: &abtf::fitted::FittedMaps| {
                    reflectance(&m.texels[k], l, UP).map(|c| c as f32)
                };
                fit_all.add(truth, f(&all));
                if is_held {
                    fit_held_out.add(truth, f(&part));
                    let e = sparse
                        .evaluate(
                            (q.x as f32 + 0.5) / w as f32,
                            (q.y as f32 + 0.5) / h as f32,
                            l.map(|c| c as f32),
                            [0.0, 0.0, 1.0],
                            Interpolation::Bilinear,
                        )
                        .map_err(|e| e.to_string())?;
                    measured_held_out.add(truth, e);
                }
            }
        }
        let stats = error_stats(&all, grid.measured_node_count());
        let scales = MapScales::for_fit(&all.texels, stats.p99);
        let residual = encode(FitMap::Residual, &all.texels, &all.rms, &scales);
        let img = image::GrayImage::from_fn(w, h, |x, y| {
            image::Luma([residual[((h - 1 - y) * w + x) as usize][0]])
        });
        let file_name = format!("fit-residual-{stem}.png");
        img.save(images.join(&file_name))
            .map_err(|e| format!("{file_name}: {e}"))?;
        rows.push(HeldOutRow {
            name,
            width: w,
            height: h,
            directions: grid.measured_node_count(),
            held_out: held.len() as u32,
            model,
            fit_time,
            fit_all,
            fit_held_out,
            measured_held_out,
            residual_png: file_name,
            residual_scale: scales.residual_scale,
        });
    }
    Ok(rows)
}

const UP: [f64; 3] = [0.0, 0.0, 1.0];

/// Fits every ground-truth material's source file (`{name}-source.abtf` in `tmp`, written by § 1) with
/// every model. `samples`: held-out queries per material.
pub fn measure(
    tmp: &Path,
    images: &Path,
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
            let maps = abtf_cli::fit::fit_maps(&file, model, 0, true, &tmp.join("fit"))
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
    let held_out = held_out_rows(tmp, images);
    if let Err(e) = &held_out {
        eprintln!("report: the photo-based fits not measured: {e}");
    }
    Ok(Analytic {
        size,
        directions: nodes,
        rows,
        held_out,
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
    let _ = writeln!(
        s,
        "### Photo-based materials: every node, and rotations held out\n\n\
         § 9's and § 10's materials (simulated scans of real photographs with relief: no analytic truth) \
         fitted with {} against their own measured nodes ({} random texels per node, the same texels \
         throughout). *Every node*: the fit of all nodes at all nodes. *Held out*: every other rotation \
         left out of the fit (`FitFileOptions::exclude_nodes`), and the measured material rebuilt from \
         the other rotations alone (raw RGBA16F, bilinear) — both judged at the held-out nodes, so the \
         fit's generalisation meets the measurement's interpolation over the same gap.\n",
        AnalyticModel::GgxAniso.name(),
        TEXELS_PER_NODE
    );
    match &a.held_out {
        Err(e) => {
            let _ = writeln!(s, "Not measured: {e}\n");
        }
        Ok(rows) => {
            let _ = writeln!(
                s,
                "| material | texels | nodes (held out) | model | fit time (s) | fit, every node: PSNR (dB) | ΔE00 | fit, held out: PSNR (dB) | ΔE00 | measured without them: PSNR (dB) | ΔE00 |"
            );
            let _ = writeln!(
                s,
                "| --- | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
            );
            for r in rows {
                let _ = writeln!(
                    s,
                    "| {} | {}×{} | {} ({}) | {} | {:.1} | {:.2} | {:.3} | {:.2} | {:.3} | {:.2} | {:.3} |",
                    r.name,
                    r.width,
                    r.height,
                    r.directions,
                    r.held_out,
                    r.model.name(),
                    r.fit_time.as_secs_f64(),
                    r.fit_all.psnr(),
                    r.fit_all.mean_delta_e(),
                    r.fit_held_out.psnr(),
                    r.fit_held_out.mean_delta_e(),
                    r.measured_held_out.psnr(),
                    r.measured_held_out.mean_delta_e()
                );
            }
            let _ = writeln!(s);
            for r in rows {
                let _ = writeln!(
                    s,
                    "![{0}: the fit's per-texel RMS error, white = {1:.4}](images/{2})",
                    r.name, r.residual_scale, r.residual_png
                );
            }
            let _ = writeln!(
                s,
                "\n(The fit's residual maps, top row = the material's +v edge: white is the 99th percentile \
                 of the per-texel RMS error, given in each caption. Bright where one lobe cannot follow \
                 the measured response: the relief's cast shadows and grazing highlights.)\n"
            );
        }
    }
}
