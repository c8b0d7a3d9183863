//! Holding the GPU's answers to the CPU reference: one material, both modes, hard and random cases.

use crate::cases::{self, Case, Rng};
use crate::context::Gpu;
use crate::materials::{self, Spec};
use crate::pipeline::{GpuMaterial, GpuResult, Item, LookupPipeline, WideResult};
use crate::reference::{nearest_tie_distance, CpuMaterial};
use crate::Result;
use abtf::{AngleGrid, MaterialFile, TexelFormat};
use abtf_ffi::ffi::{AbtfLookup, AbtfStatus};
use std::collections::BTreeMap;
use std::path::Path;

/// Largest weight difference per layer.
pub const WEIGHT_TOLERANCE: f32 = 1e-5;
/// Nearest mode may flip between f32 and f64 this close (degrees) to a tie.
pub const NEAR_TIE_DEG: f64 = 1e-4;

/// The RGB tolerance the issue sets: 2e-3 for 8-bit data, 1e-3 for RGBA16F.
pub fn rgb_tolerance(format: TexelFormat) -> f32 {
    match format {
        TexelFormat::Rgba16Float => 1e-3,
        _ => 2e-3,
    }
}

/// What one run found.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    pub compared: usize,
    pub near_tie_skipped: usize,
    pub exact_ties: usize,
    pub flushed_denormals: usize,
    pub max_weight_err: f32,
    pub max_rgb_err: f32,
    pub max_rgb_split_err: f32,
}

impl Stats {
    pub fn merge(&mut self, o: &Stats) {
        self.compared += o.compared;
        self.near_tie_skipped += o.near_tie_skipped;
        self.exact_ties += o.exact_ties;
        self.flushed_denormals += o.flushed_denormals;
        self.max_weight_err = self.max_weight_err.max(o.max_weight_err);
        self.max_rgb_err = self.max_rgb_err.max(o.max_rgb_err);
        self.max_rgb_split_err = self.max_rgb_split_err.max(o.max_rgb_split_err);
    }
}

/// Taps as layer → summed weight, dropping zero weights.
fn tap_map(count: u32, layers: &[u32; 4], weights: &[f32; 4]) -> BTreeMap<u32, f32> {
    let mut m = BTreeMap::new();
    for i in 0..(count.min(4) as usize) {
        if weights[i] != 0.0 {
            *m.entry(layers[i]).or_insert(0.0) += weights[i];
        }
    }
    m
}

/// The largest per-layer weight difference (a layer missing on one side counts as weight 0).
fn weight_error(cpu: &AbtfLookup, gpu: &GpuResult) -> f32 {
    let a = tap_map(cpu.count, &cpu.nodes, &cpu.weights);
    let b = tap_map(gpu.count[0], &gpu.layer, &gpu.weight);
    a.keys()
        .chain(b.keys())
        .map(|k| (a.get(k).unwrap_or(&0.0) - b.get(k).unwrap_or(&0.0)).abs())
        .fold(0.0, f32::max)
}

fn max_abs(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// Checks one item against the C ABI; `Err` says how they disagree.
fn check(
    cpu: &CpuMaterial,
    grid: &AngleGrid,
    rgb_tol: f32,
    item: &Item,
    gpu: &GpuResult,
    denormal: bool,
    stats: &mut Stats,
) -> std::result::Result<(), String> {
    let light = [item.light[0], item.light[1], item.light[2]];
    let view = [item.view[0], item.view[1], item.view[2]];
    let uv = [item.uv_falloff[0], item.uv_falloff[1]];
    let falloff = [item.uv_falloff[2], item.uv_falloff[3]];
    let mode = item.mode[0];
    let (lst, taps) = cpu.lookup(light, mode);
    let (est, rgb) = cpu.evaluate(uv, light, view, mode, falloff);

    let mut outputs = gpu
        .weight
        .iter()
        .chain(&gpu.rgb[..3])
        .chain(&gpu.rgb_split[..3]);
    if let Some(bad) = outputs.find(|x| !x.is_finite()) {
        return Err(format!(
            "non-finite GPU output {bad} (bits {:#x})",
            bad.to_bits()
        ));
    }
    let count = gpu.count[0];
    if count > 4 {
        return Err(format!("GPU tap count {count}"));
    }
    for i in count as usize..4 {
        if gpu.layer[i] != 0 || gpu.weight[i].to_bits() != 0 {
            return Err(format!(
                "unused slot {i} is ({}, {})",
                gpu.layer[i], gpu.weight[i]
            ));
        }
    }
    if gpu.count[1] != 1 {
        return Err("AbtfEvaluate differs from AbtfLookup + AbtfSampleTaps × fall-off".into());
    }
    if denormal && count == 0 && taps.count > 0 {
        // A GPU that flushes denormals (shaderDenormPreserveFloat32 false) sees a zero vector.
        if gpu.rgb[..3]
            .iter()
            .chain(&gpu.rgb_split[..3])
            .any(|&c| c != 0.0)
        {
            return Err("a flushed denormal light gave RGB".into());
        }
        stats.flushed_denormals += 1;
        return Ok(());
    }
    if lst != AbtfStatus::Ok && (count != 0 || gpu.weight.iter().any(|w| w.to_bits() != 0)) {
        return Err(format!("the CPU says {lst:?} but the GPU gave taps"));
    }
    if est != AbtfStatus::Ok {
        if gpu.rgb[..3]
            .iter()
            .chain(&gpu.rgb_split[..3])
            .any(|&c| c != 0.0)
        {
            return Err(format!(
                "the CPU says {est:?} but the GPU gave RGB {:?}",
                gpu.rgb
            ));
        }
        stats.compared += 1;
        return Ok(());
    }
    if mode == 0 {
        if let Some(d) = nearest_tie_distance(grid, light) {
            if d == 0.0 {
                stats.exact_ties += 1;
            } else if d <= NEAR_TIE_DEG {
                stats.near_tie_skipped += 1;
                return Ok(());
            }
        }
    }
    let we = weight_error(&taps, gpu);
    let re = max_abs(&rgb, &gpu.rgb[..3]);
    let rse = max_abs(&rgb, &gpu.rgb_split[..3]);
    stats.compared += 1;
    stats.max_weight_err = stats.max_weight_err.max(we);
    stats.max_rgb_err = stats.max_rgb_err.max(re);
    stats.max_rgb_split_err = stats.max_rgb_split_err.max(rse);
    if we > WEIGHT_TOLERANCE || re > rgb_tol || rse > rgb_tol {
        return Err(format!(
            "weights off by {we:e}, RGB by {re:e} (4 arrays {rse:e}); CPU taps {taps:?} RGB {rgb:?}; \
             GPU count {count} layers {:?} weights {:?} RGB {:?} 4 arrays {:?}",
            gpu.layer, gpu.weight, gpu.rgb, gpu.rgb_split
        ));
    }
    Ok(())
}

fn seed_of(name: &str) -> u64 {
    name.bytes().fold(0xABF0_2026u64, |h, b| {
        h.wrapping_mul(31).wrapping_add(b as u64)
    })
}

/// One material's run: per mode, the stats and every disagreement (described).
pub struct MaterialRun {
    pub per_mode: Vec<(&'static str, Stats)>,
    pub failures: Vec<String>,
    pub items: usize,
}

/// Writes `spec`, uploads it, asks the GPU about every hard case, the denormal cases, `random_per_mode`
/// seeded random lights and the view cases in both modes, and checks each answer against the C ABI
/// with `rgb_tol`.
pub fn run_material(
    gpu: &Gpu,
    pipeline: &LookupPipeline<'_>,
    spec: &Spec,
    dir: &Path,
    random_per_mode: usize,
    rgb_tol: f32,
) -> Result<MaterialRun> {
    let path = materials::write(spec, dir)?;
    let file = MaterialFile::open(&path).map_err(|e| e.to_string())?;
    let cpu = CpuMaterial::open(&path)?;
    let grid = file.grid().clone();
    let gpu_material = GpuMaterial::upload(gpu, &file)?;
    let mut rng = Rng::new(seed_of(spec.name));
    let hard = cases::hard_cases(&grid);
    let denormals = cases::denormal_cases();
    let mut run = MaterialRun {
        per_mode: Vec::new(),
        failures: Vec::new(),
        items: 0,
    };
    for (mode, mode_name) in [(0u32, "nearest"), (1, "bilinear")] {
        let mut lights: Vec<Case> = hard.clone();
        let denormal_range = lights.len()..lights.len() + denormals.len();
        lights.extend(denormals.iter().cloned());
        for i in 0..random_per_mode {
            lights.push(Case {
                what: format!("random #{i}"),
                light: cases::random_direction(&mut rng, 0.9),
            });
        }
        let mut items = cases::items(&lights, mode, &mut rng);
        items.extend(cases::view_cases(mode));
        let (results, _) = pipeline.run(&gpu_material, &items, 0.0)?;
        let mut stats = Stats::default();
        for (i, (item, r)) in items.iter().zip(&results).enumerate() {
            let denormal = denormal_range.contains(&i);
            if let Err(e) = check(&cpu, &grid, rgb_tol, item, r, denormal, &mut stats) {
                let what = lights.get(i).map_or("view case", |c| c.what.as_str());
                run.failures.push(format!(
                    "{} {mode_name} [{what}] light {:?} view {:?} uv/falloff {:?}: {e}",
                    spec.name, item.light, item.view, item.uv_falloff
                ));
            }
        }
        run.items += items.len();
        run.per_mode.push((mode_name, stats));
    }
    Ok(run)
}

// ---------------------------------------------------------------------------------------------------
// Catmull-Rom (mode 2): lookup16_cs.hlsl against abtf_lookup_wide / abtf_evaluate_with_falloff.

/// The wide taps as layer → effective weight (row × column × scale; a pole row once), zero weights
/// dropped: continuous in the direction even where the segment changes, so f32 and f64 compare.
fn wide_map(
    rows: u32,
    cols: u32,
    pole: u32,
    layers: &[u32; 16],
    rw: &[f32; 4],
    cw: &[f32; 4],
    scale: f32,
) -> BTreeMap<u32, f32> {
    let mut m = BTreeMap::new();
    for r in 0..rows.min(4) as usize {
        let ncols = if pole & (1 << r) != 0 {
            1
        } else {
            cols.min(4) as usize
        };
        for c in 0..ncols {
            let w = rw[r] * if ncols == 1 { 1.0 } else { cw[c] } * scale;
            if w != 0.0 {
                *m.entry(layers[r * 4 + c]).or_insert(0.0) += w;
            }
        }
    }
    m.retain(|_, w| *w != 0.0);
    m
}

fn map_error(a: &BTreeMap<u32, f32>, b: &BTreeMap<u32, f32>) -> f32 {
    a.keys()
        .chain(b.keys())
        .map(|k| (a.get(k).unwrap_or(&0.0) - b.get(k).unwrap_or(&0.0)).abs())
        .fold(0.0, f32::max)
}

fn check_wide(
    cpu: &CpuMaterial,
    rgb_tol: f32,
    item: &Item,
    gpu: &WideResult,
    denormal: bool,
    stats: &mut Stats,
) -> std::result::Result<(), String> {
    let light = [item.light[0], item.light[1], item.light[2]];
    let view = [item.view[0], item.view[1], item.view[2]];
    let uv = [item.uv_falloff[0], item.uv_falloff[1]];
    let falloff = [item.uv_falloff[2], item.uv_falloff[3]];
    let (lst, taps) = cpu.lookup_wide(light);
    let (est, rgb) = cpu.evaluate(uv, light, view, 2, falloff);
    let g_rgb = &gpu.rgb_scale[..3];
    let mut outputs = gpu
        .row_weights
        .iter()
        .chain(&gpu.col_weights)
        .chain(&gpu.rgb_scale);
    if let Some(bad) = outputs.find(|x| !x.is_finite()) {
        return Err(format!("non-finite GPU output {bad}"));
    }
    let [rows, cols, pole, agreed] = gpu.head;
    if !(rows == 0 || rows == 1 || rows == 4) || cols > 4 {
        return Err(format!("GPU rows {rows} cols {cols}"));
    }
    if agreed != 1 {
        return Err(
            "AbtfEvaluate16 differs from AbtfLookup16 + AbtfSampleTaps16 × fall-off".into(),
        );
    }
    if g_rgb.iter().any(|&c| c < 0.0) {
        return Err(format!(
            "negative GPU RGB {g_rgb:?}: the clamps must prevent it"
        ));
    }
    if denormal && rows == 0 && taps.rows > 0 {
        if g_rgb.iter().any(|&c| c != 0.0) {
            return Err("a flushed denormal light gave RGB".into());
        }
        stats.flushed_denormals += 1;
        return Ok(());
    }
    if lst != AbtfStatus::Ok && rows != 0 {
        return Err(format!("the CPU says {lst:?} but the GPU gave {rows} rows"));
    }
    if est != AbtfStatus::Ok {
        if g_rgb.iter().any(|&c| c != 0.0) {
            return Err(format!(
                "the CPU says {est:?} but the GPU gave RGB {g_rgb:?}"
            ));
        }
        stats.compared += 1;
        return Ok(());
    }
    let a = wide_map(
        taps.rows,
        taps.cols,
        taps.pole_row_mask,
        &taps.nodes,
        &taps.row_weights,
        &taps.col_weights,
        taps.scale,
    );
    let b = wide_map(
        rows,
        cols,
        pole,
        &gpu.layers,
        &gpu.row_weights,
        &gpu.col_weights,
        gpu.rgb_scale[3],
    );
    let we = map_error(&a, &b);
    let re = max_abs(&rgb, g_rgb);
    stats.compared += 1;
    stats.max_weight_err = stats.max_weight_err.max(we);
    stats.max_rgb_err = stats.max_rgb_err.max(re);
    if we > WEIGHT_TOLERANCE || re > rgb_tol {
        return Err(format!(
            "weights off by {we:e}, RGB by {re:e}; CPU {taps:?} RGB {rgb:?}; GPU {gpu:?}"
        ));
    }
    Ok(())
}

/// [`run_material`] for Catmull-Rom with a pipeline of lookup16_cs.hlsl.
pub fn run_material_wide(
    gpu: &Gpu,
    pipeline: &LookupPipeline<'_>,
    spec: &Spec,
    dir: &Path,
    random: usize,
    rgb_tol: f32,
) -> Result<MaterialRun> {
    let path = materials::write(spec, dir)?;
    let file = MaterialFile::open(&path).map_err(|e| e.to_string())?;
    let cpu = CpuMaterial::open(&path)?;
    let gpu_material = GpuMaterial::upload(gpu, &file)?;
    let mut rng = Rng::new(seed_of(spec.name) ^ 0xC0B1C);
    let mut lights: Vec<Case> = cases::hard_cases(file.grid());
    let denormal_range = lights.len()..lights.len() + cases::denormal_cases().len();
    lights.extend(cases::denormal_cases());
    for i in 0..random {
        lights.push(Case {
            what: format!("random #{i}"),
            light: cases::random_direction(&mut rng, 0.9),
        });
    }
    let mut items = cases::items(&lights, 2, &mut rng);
    items.extend(cases::view_cases(2));
    let (results, _) = pipeline.run_wide(&gpu_material, &items, 0.0)?;
    let mut run = MaterialRun {
        per_mode: Vec::new(),
        failures: Vec::new(),
        items: items.len(),
    };
    let mut stats = Stats::default();
    for (i, (item, r)) in items.iter().zip(&results).enumerate() {
        if let Err(e) = check_wide(
            &cpu,
            rgb_tol,
            item,
            r,
            denormal_range.contains(&i),
            &mut stats,
        ) {
            let what = lights.get(i).map_or("view case", |c| c.what.as_str());
            run.failures.push(format!(
                "{} catmull-rom [{what}] light {:?} view {:?} uv/falloff {:?}: {e}",
                spec.name, item.light, item.view, item.uv_falloff
            ));
        }
    }
    run.per_mode.push(("catmull-rom", stats));
    Ok(run)
}
