//! `cargo xtask report [--quick] [--size N]`: what accuracy costs in time (issue 6) — every
//! representation × interpolation order against analytic ground truth, CPU and GPU cost, memory, load
//! time, capture density against scan time, scene plans, the rig's geometry on samples with relief, colour through the whole chain —
//! written to docs/accuracy-vs-time.md with
//! plots in docs/images/ (`--quick`: a small smoke run into target/report-quick/).
//!
//! Every figure is measured by this command on the machine that runs it; timings run in a release
//! build (the command re-runs itself with `cargo run --release` when started from a debug build).

mod analytic;
mod colour;
mod density;
mod geometry;
mod gpu;
mod measure;
mod photo;
mod plots;
mod tiling;

use abtf::convert::{convert, gpu_bytes, write_projection, ConvertOptions};
use abtf::pca_fit::{self as fit, FitOptions};
use abtf::{
    AngleGrid, Interpolation, LayerPlan, Material, MaterialFile, Representation, Scene, SceneLight,
    TexelFormat, WriteOptions,
};
use abtf_testkit::materials::GroundTruth;
use measure::{queries, ErrorStats, Query};
use plots::{Chart, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What a run measures and where it writes.
struct Config {
    quick: bool,
    size: u32,
    theta: u32,
    phi: u32,
    directions: usize,
    texels_per_direction: usize,
    density_size: u32,
    density_directions: usize,
    rotations: Vec<u32>,
    leds: Vec<u32>,
    frame: (u32, u32),
    doc: PathBuf,
    images: PathBuf,
}

impl Config {
    fn new(root: &Path, args: &[String]) -> Result<Config, String> {
        let quick = args.iter().any(|a| a == "--quick");
        let mut size = if quick { 16 } else { 128 };
        if let Some(i) = args.iter().position(|a| a == "--size") {
            size = args
                .get(i + 1)
                .and_then(|s| s.parse().ok())
                .filter(|&s| (4..=1024).contains(&s))
                .ok_or("--size takes a number of texels from 4 to 1024")?;
        }
        let out = if quick {
            root.join("target/report-quick")
        } else {
            root.join("docs")
        };
        Ok(Config {
            quick,
            size,
            theta: 20,
            phi: 24,
            directions: if quick { 500 } else { 10_000 },
            texels_per_direction: if quick { 2 } else { 4 },
            density_size: if quick { 16 } else { 64 },
            density_directions: if quick { 300 } else { 3_000 },
            rotations: if quick {
                vec![4, 24]
            } else {
                vec![4, 6, 8, 12, 18, 24, 36, 48, 72]
            },
            leds: if quick {
                vec![5, 20]
            } else {
                vec![5, 10, 15, 20]
            },
            frame: if quick { (160, 90) } else { (1920, 1080) },
            doc: out.join("accuracy-vs-time.md"),
            images: out.join("images"),
        })
    }
}

/// Every representation of [`Representation::all`], plus PCAs with 32 and 64 functions and 8-bit
/// coefficients (still within 1/8 of RGBA8's memory on the rig's grid; on the GPU through the
/// include's 64-function variant).
fn representations() -> Vec<Representation> {
    let mut v = Representation::all();
    for basis in [32, 64] {
        v.push(Representation::Pca {
            basis,
            coefficients: abtf::CoefficientFormat::Unorm8,
        });
    }
    v
}

/// Every interpolation order the library defines, in code order.
fn modes() -> Vec<Interpolation> {
    (0..).map_while(Interpolation::from_code).collect()
}

fn mode_name(m: Interpolation) -> String {
    format!("{m:?}").to_lowercase()
}

/// One representation's figures on one material.
struct RepResult {
    rep: Representation,
    /// Per mode: error and CPU ns per evaluation.
    per_mode: Vec<(Interpolation, ErrorStats, f64)>,
    gpu_bytes: u64,
    file_bytes: u64,
    load: Duration,
    convert: Duration,
    /// lavapipe frame time per mode (brushed metal only), `None` where not measured.
    frames: Vec<Option<Duration>>,
}

struct MaterialResult {
    material: GroundTruth,
    reps: Vec<RepResult>,
    fit_time: Duration,
    energy: Vec<f64>,
}

pub fn run(root: &Path, args: &[String]) -> Result<(), String> {
    let cfg = Config::new(root, args)?;
    if cfg!(debug_assertions) && !cfg.quick {
        // Timings need optimised code: run the release build of this command.
        eprintln!("report: re-running in a release build (cargo run --release -p xtask)");
        let mut cmd = crate::run::cargo();
        cmd.current_dir(root)
            .args(["run", "--release", "--quiet", "-p", "xtask", "--", "report"])
            .args(args);
        return crate::run::status(&mut cmd);
    }
    std::fs::create_dir_all(&cfg.images)
        .map_err(|e| format!("cannot create {}: {e}", cfg.images.display()))?;
    let started = Instant::now();
    let tmp = tempdir(root)?;
    let grid = AngleGrid::uniform(cfg.theta, cfg.phi).map_err(|e| e.to_string())?;

    let frames = match gpu::Frames::new() {
        Ok(f) => Ok(f),
        Err(e) => Err(format!("no lavapipe frame timings: {e}")),
    };
    if let Err(e) = &frames {
        eprintln!("report: {e}");
    }

    let mut results = Vec::new();
    for g in GroundTruth::ALL {
        eprintln!(
            "report: {} at {}² on {}",
            g.name(),
            cfg.size,
            grid_name(&grid)
        );
        results.push(measure_material(
            &cfg,
            g,
            &grid,
            &tmp,
            frames.as_ref().ok(),
        )?);
    }
    eprintln!("report: capture density");
    let density = measure_density(&cfg);
    eprintln!("report: scene plans");
    let plans = measure_plans(&tmp.join("plan-source.abtf"))?;
    let geometry = geometry::measure(root, &tmp, cfg.quick);
    if let Err(e) = &geometry {
        eprintln!("report: rig geometry not measured: {e}");
    }
    let colour = colour::measure(root, &tmp, &cfg.images, cfg.quick);
    if let Err(e) = &colour {
        eprintln!("report: colour not measured: {e}");
    }
    let photo = photo::measure(root, &tmp, cfg.quick);
    if let Err(e) = &photo {
        eprintln!("report: the photo-like material not measured: {e}");
    }
    let tiling = tiling::measure(root, &tmp, &cfg.images, frames.as_ref().ok(), cfg.quick);
    if let Err(e) = &tiling {
        eprintln!("report: tiling not measured: {e}");
    }
    let fits = analytic::measure(&tmp, &cfg.images, &grid, cfg.size, cfg.directions);
    if let Err(e) = &fits {
        eprintln!("report: the analytic fit not measured: {e}");
    }
    let taps = tap_census(&grid, &cfg);

    let png = plots::init_fonts();
    let mut images = Vec::new();
    images.extend(plot_accuracy(&cfg, &results, png)?);
    images.extend(plot_density(&cfg, &density, png)?);

    let doc = write_doc(
        &cfg,
        &grid,
        &results,
        &density,
        &plans,
        &taps,
        frames.as_ref().map_err(|e| e.clone()),
        &geometry,
        &colour,
        &photo,
        &tiling,
        &fits,
        started.elapsed(),
        &images,
    );
    abtf::atomic_file::write_atomic(&cfg.doc, doc.as_bytes()).map_err(|e| e.to_string())?;
    let _ = std::fs::remove_dir_all(&tmp);
    eprintln!(
        "report: wrote {} and {} images in {:.0} s",
        cfg.doc.display(),
        images.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn tempdir(root: &Path) -> Result<PathBuf, String> {
    let d = root.join(format!("target/report-work-{}", std::process::id()));
    std::fs::create_dir_all(&d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    Ok(d)
}

fn grid_name(g: &AngleGrid) -> String {
    format!("{} × {}", g.theta_count(), g.phi_count())
}

fn uv(q: &Query, size: u32) -> (f32, f32) {
    (
        (q.x as f32 + 0.5) / size as f32,
        (q.y as f32 + 0.5) / size as f32,
    )
}

fn measure_material(
    cfg: &Config,
    g: GroundTruth,
    grid: &AngleGrid,
    tmp: &Path,
    frames: Option<&gpu::Frames>,
) -> Result<MaterialResult, String> {
    let truth = g.model(cfg.size);
    let layers = truth.capture(grid);
    let src = tmp.join(format!("{}-source.abtf", g.name()));
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        ..WriteOptions::default()
    };
    abtf::write_material(&src, grid.clone(), &layers, opts).map_err(|e| e.to_string())?;
    drop(layers);
    if g == GroundTruth::BrushedMetal {
        // The scene-plan measurement uses this material as RGBA8 sRGB (the capture default).
        let m = MaterialFile::open(&src).map_err(|e| e.to_string())?;
        convert(
            &m,
            &tmp.join("plan-source.abtf"),
            Representation::Raw(TexelFormat::Rgba8Srgb),
            &ConvertOptions::default(),
        )
        .map_err(|e| e.to_string())?;
    }
    let src_file = MaterialFile::open(&src).map_err(|e| e.to_string())?;
    let qs = queries(
        0xABF0 + g as u64,
        cfg.directions,
        cfg.texels_per_direction,
        cfg.size,
    );
    let want: Vec<[f64; 3]> = qs.iter().map(|q| truth.value(q.x, q.y, q.light)).collect();
    let t = Instant::now();
    let fit_opts = FitOptions {
        iterations: if cfg.quick {
            20
        } else {
            FitOptions::default().iterations
        },
        ..FitOptions::default()
    };
    let fitted = fit::fit(&src_file, 64, &fit_opts).map_err(|e| e.to_string())?;
    let fit_time = t.elapsed();
    let mut reps = Vec::new();
    for rep in representations() {
        let path = tmp.join(format!("{}-{}.abtf", g.name(), rep.name()));
        let t = Instant::now();
        match rep {
            Representation::Raw(_) | Representation::Block(_) => {
                convert(&src_file, &path, rep, &ConvertOptions::default())
            }
            Representation::Pca {
                basis,
                coefficients,
            } => fit::project(&src_file, &fitted, basis, coefficients).and_then(|p| {
                write_projection(
                    &path,
                    grid,
                    src_file.metadata(),
                    &p,
                    false,
                    abtf::Compression::None,
                )
            }),
        }
        .map_err(|e| format!("{} {}: {e}", g.name(), rep.name()))?;
        let convert_time = t.elapsed();
        let m = Material::open(&path).map_err(|e| e.to_string())?;
        let mut per_mode = Vec::new();
        for mode in modes() {
            let mut stats = ErrorStats::default();
            let mut out = Vec::with_capacity(qs.len());
            let t = Instant::now();
            for q in &qs {
                let (u, v) = uv(q, cfg.size);
                let l = q.light.map(|c| c as f32);
                out.push(
                    m.evaluate(u, v, l, [0.0, 0.0, 1.0], mode)
                        .map_err(|e| e.to_string())?,
                );
            }
            let ns = t.elapsed().as_nanos() as f64 / qs.len() as f64;
            for (w, e) in want.iter().zip(&out) {
                stats.add(*w, *e);
            }
            per_mode.push((mode, stats, ns));
        }
        let load = (0..3)
            .map(|_| load_time(&path))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .min()
            .unwrap();
        let mut frame_times = Vec::new();
        if g == GroundTruth::BrushedMetal {
            if let Some(f) = frames {
                for mode in modes() {
                    frame_times.push(
                        f.frame_time(m.file(), mode, cfg.frame.0, cfg.frame.1)
                            .map_err(|e| format!("lavapipe frame: {e}"))?,
                    );
                }
            }
        }
        reps.push(RepResult {
            rep,
            per_mode,
            gpu_bytes: gpu_bytes(rep, grid, cfg.size, cfg.size),
            file_bytes: m.file_len(),
            load,
            convert: convert_time,
            frames: frame_times,
        });
        eprintln!(
            "  {:<11} {}",
            rep.name(),
            reps.last()
                .unwrap()
                .per_mode
                .iter()
                .map(|(m, s, ns)| format!("{}: {:.1} dB {:.0} ns", mode_name(*m), s.psnr(), ns))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(MaterialResult {
        material: g,
        reps,
        fit_time,
        energy: fitted.energy,
    })
}

/// Opening the file and reading every layer (all mips) as stored into one reused buffer — the CPU path
/// Unity takes (`abtf_read_stored_layer` into `GetPixelData`; BC7 / BC6H blocks as they are) — plus,
/// for a PCA, copying the basis texture.
fn load_time(path: &Path) -> Result<Duration, String> {
    let t = Instant::now();
    let m = MaterialFile::open(path).map_err(|e| e.to_string())?;
    let mut buf = vec![0u8; m.stored_layer_len(0).map_err(|e| e.to_string())?];
    for l in 0..m.slice_count() {
        for mip in 0..m.mip_count() {
            m.read_stored(l, mip, &mut buf).map_err(|e| e.to_string())?;
        }
    }
    if let Some(p) = m.pca() {
        std::hint::black_box(p.texture().to_vec());
    }
    std::hint::black_box(&buf);
    Ok(t.elapsed())
}

/// Per material and mode: PSNR (and the rest) for every (LEDs, rotations).
struct Density {
    rows: Vec<(GroundTruth, Interpolation, u32, u32, ErrorStats)>,
}

fn measure_density(cfg: &Config) -> Density {
    let mut rows = Vec::new();
    for g in GroundTruth::ALL {
        let truth = g.model(cfg.density_size);
        let qs = queries(
            0xDE75 + g as u64,
            cfg.density_directions,
            4,
            cfg.density_size,
        );
        let want: Vec<[f64; 3]> = qs.iter().map(|q| truth.value(q.x, q.y, q.light)).collect();
        for mode in modes() {
            for &leds in &cfg.leds {
                for &rot in &cfg.rotations {
                    let s = density::grid_error(&truth, &want, &qs, leds, rot, mode);
                    rows.push((g, mode, leds, rot, s));
                }
            }
        }
    }
    Density { rows }
}

/// The three scenes of issue 6 and what their plans keep, from the interp branch's plan API.
struct PlanRow {
    scene: &'static str,
    mode: Interpolation,
    layers: usize,
    total: u32,
    fraction: f64,
    load: Duration,
    full_load: Duration,
}

fn measure_plans(path: &Path) -> Result<Vec<PlanRow>, String> {
    let m = Material::open(path).map_err(|e| e.to_string())?;
    let scenes: [(&str, SceneLight); 3] = [
        (
            "fixed key light (θ 30°, φ 45°, 5° cone)",
            SceneLight::Key {
                theta_deg: 30.0,
                phi_deg: 45.0,
                cone_deg: 5.0,
            },
        ),
        (
            "orbit at fixed elevation (θ 40°)",
            SceneLight::Orbit {
                theta_deg: 40.0,
                cone_deg: 0.0,
            },
        ),
        ("free lights over the hemisphere", SceneLight::Hemisphere),
    ];
    let load = |layers: &[u32]| -> Result<Duration, String> {
        let mut best = Duration::MAX;
        for _ in 0..3 {
            let t = Instant::now();
            let mut buf = vec![0u8; m.layer_len(0).map_err(|e| e.to_string())?];
            for &l in layers {
                m.read_layer(l, 0, &mut buf).map_err(|e| e.to_string())?;
            }
            std::hint::black_box(&buf);
            best = best.min(t.elapsed());
        }
        Ok(best)
    };
    let all: Vec<u32> = (0..m.slice_count()).collect();
    load(&all)?; // warm the page cache first, so the whole file is not timed cold
    let full_load = load(&all)?;
    let mut rows = Vec::new();
    for (name, light) in scenes {
        for mode in modes() {
            let scene = Scene {
                lights: vec![light],
                interpolation: mode,
                ..Scene::default()
            };
            let p = LayerPlan::for_material(&m, &scene).map_err(|e| e.to_string())?;
            rows.push(PlanRow {
                scene: name,
                mode,
                layers: p.subset.len(),
                total: m.slice_count(),
                fraction: p.fraction(),
                load: load(p.subset.layers())?,
                full_load,
            });
        }
    }
    Ok(rows)
}

/// Mean texture reads per light of each mode on the report grid, over the held-out directions.
fn tap_census(grid: &AngleGrid, cfg: &Config) -> Vec<(Interpolation, f64)> {
    let qs = queries(0x7A95, cfg.directions.min(5000), 1, cfg.size);
    modes()
        .into_iter()
        .map(|mode| {
            let mut n = 0u64;
            for q in &qs {
                n += match grid.lookup_any(q.light.map(|c| c as f32), mode) {
                    Ok(abtf::AnyTaps::Four(t)) => {
                        t.iter().filter(|&(_, w)| w != 0.0).count() as u64
                    }
                    Ok(abtf::AnyTaps::Wide(w)) => w.distinct_reads() as u64,
                    Err(_) => 0,
                };
            }
            (mode, n as f64 / qs.len() as f64)
        })
        .collect()
}

fn plot_accuracy(
    cfg: &Config,
    results: &[MaterialResult],
    png: bool,
) -> Result<Vec<String>, String> {
    let mut files = Vec::new();
    let bilinear = Interpolation::Bilinear;
    // PSNR against GPU memory, one series per material (bilinear).
    let series: Vec<Series> = results
        .iter()
        .map(|r| Series {
            name: r.material.name().to_string(),
            points: r
                .reps
                .iter()
                .map(|x| {
                    let s = x.per_mode.iter().find(|m| m.0 == bilinear).unwrap();
                    (x.gpu_bytes as f64 / (1 << 20) as f64, s.1.psnr())
                })
                .collect(),
        })
        .collect();
    files.extend(plots::write(
        &Chart {
            title: &format!(
                "PSNR vs GPU memory ({}², 20 × 24 grid, bilinear; each point a representation)",
                cfg.size
            ),
            x_label: "GPU memory (MiB, log)",
            y_label: "PSNR vs ground truth (dB)",
            log_x: true,
            lines: false,
            series: &series,
            target: Some((38.0, "38 dB (PCA target)")),
        },
        &cfg.images.join("accuracy-memory"),
        png,
    )?);
    // PSNR against CPU time per evaluation, one series per mode (brushed metal).
    if let Some(metal) = results
        .iter()
        .find(|r| r.material == GroundTruth::BrushedMetal)
    {
        let series: Vec<Series> = modes()
            .into_iter()
            .map(|mode| Series {
                name: mode_name(mode),
                points: metal
                    .reps
                    .iter()
                    .map(|x| {
                        let s = x.per_mode.iter().find(|m| m.0 == mode).unwrap();
                        (s.2, s.1.psnr())
                    })
                    .collect(),
            })
            .collect();
        files.extend(plots::write(
            &Chart {
                title:
                    "brushed metal: PSNR vs CPU time per evaluation (each point a representation)",
                x_label: "CPU ns per Material::evaluate (log)",
                y_label: "PSNR (dB)",
                log_x: true,
                lines: false,
                series: &series,
                target: Some((45.0, "45 dB (bilinear target)")),
            },
            &cfg.images.join("accuracy-cpu-time"),
            png,
        )?);
    }
    Ok(files)
}

fn plot_density(cfg: &Config, d: &Density, png: bool) -> Result<Vec<String>, String> {
    let mut files = Vec::new();
    for g in GroundTruth::ALL {
        let series: Vec<Series> = cfg
            .leds
            .iter()
            .map(|&leds| Series {
                name: format!("{leds} LEDs"),
                points: d
                    .rows
                    .iter()
                    .filter(|r| r.0 == g && r.1 == Interpolation::Bilinear && r.2 == leds)
                    .map(|r| (r.3 as f64, r.4.psnr()))
                    .collect(),
            })
            .collect();
        files.extend(plots::write(
            &Chart {
                title: &format!("{}: PSNR vs rotations (bilinear, float layers)", g.name()),
                x_label: "table rotations (φ samples)",
                y_label: "PSNR vs ground truth (dB)",
                log_x: false,
                lines: true,
                series: &series,
                target: Some((45.0, "45 dB")),
            },
            &cfg.images.join(format!("density-{}", g.name())),
            png,
        )?);
    }
    Ok(files)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores available to this process")
}

fn now() -> String {
    std::process::Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown date".into())
}

fn mib(b: u64) -> String {
    format!("{:.2} MiB", b as f64 / (1 << 20) as f64)
}

fn ms(d: Duration) -> String {
    let v = d.as_secs_f64() * 1e3;
    if v < 1.0 {
        format!("{:.3} ms", v)
    } else {
        format!("{v:.1} ms")
    }
}

#[allow(clippy::too_many_arguments)]
fn write_doc(
    cfg: &Config,
    grid: &AngleGrid,
    results: &[MaterialResult],
    density: &Density,
    plans: &[PlanRow],
    taps: &[(Interpolation, f64)],
    frames: Result<&gpu::Frames, String>,
    geometry: &Result<Vec<geometry::Row>, String>,
    colour: &Result<colour::Colour, String>,
    photo: &Result<photo::Photo, String>,
    tiling: &Result<tiling::Tiling, String>,
    fits: &Result<analytic::Analytic, String>,
    elapsed: Duration,
    images: &[String],
) -> String {
    let mut s = String::new();
    let base = Representation::Raw(TexelFormat::Rgba8Srgb);
    let ms_modes = modes();
    let _ = writeln!(
        s,
        "# Accuracy vs time: representations, interpolation orders, capture density, scene plans, rig geometry, colour, tiling, the analytic fit\n"
    );
    let _ = writeln!(
        s,
        "Generated by `cargo xtask report`{} on {} — {}; every figure below was measured by that run \
         (wall time {:.0} s). Do not edit by hand: rerun the command.\n",
        if cfg.quick { " --quick (a smoke run: tiny sizes, figures not meaningful)" } else { "" },
        now(),
        machine(),
        elapsed.as_secs_f64()
    );
    let _ = writeln!(
        s,
        "**Setup.** Three ground-truth materials (capture/testkit/src/materials.rs, analytic spatially varying \
         BRDFs with the cosine included, evaluated at any direction): **matte fabric** (plain weave, \
         diffuse + faint Kajiya–Kay sheen), **brushed metal** (four tiles brushed at 0/45/90/135°, \
         anisotropic Ward), **coated paint** (blue base, clear coat, metallic flakes). Each is captured \
         perfectly on the rig's {} grid at {s}² texels (RGBA16F source), converted to every \
         representation, and evaluated with `Material::evaluate` (view along the normal) at {} \
         held-out light directions uniform over the hemisphere × {} random texels each = {} samples \
         per cell, against the analytic value. PSNR has peak 1 (a white diffuser; MSE over RGB); \
         ΔE00 is the mean CIEDE2000 in CIELAB with white = reflectance 1. Interpolation orders: {}.\n",
        grid_name(grid),
        cfg.directions,
        cfg.texels_per_direction,
        cfg.directions * cfg.texels_per_direction,
        ms_modes.iter().map(|m| mode_name(*m)).collect::<Vec<_>>().join(", "),
        s = cfg.size,
    );

    // Accuracy tables.
    let _ = writeln!(s, "## 1. Accuracy and CPU cost per material\n");
    let _ = writeln!(
        s,
        "CPU ns: one `Material::evaluate` (lookup + layer/coefficient sampling + blend), single thread, \
         averaged over all samples; ratio against RGBA8 sRGB at the same order.\n"
    );
    for r in results {
        let _ = writeln!(
            s,
            "### {} (PCA fit: {:.2} s for 16 functions; leading energies {})\n",
            r.material.name(),
            r.fit_time.as_secs_f64(),
            r.energy
                .iter()
                .take(4)
                .map(|e| format!("{e:.3e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            s,
            "| representation | order | PSNR (dB) | max abs | mean ΔE00 | CPU ns/eval | × RGBA8 sRGB |"
        );
        let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | ---: |");
        for x in &r.reps {
            for (mode, st, ns) in &x.per_mode {
                let b = r.reps.iter().find(|y| y.rep == base).unwrap();
                let bns = b.per_mode.iter().find(|m| m.0 == *mode).unwrap().2;
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.2} | {:.4} | {:.3} | {:.0} | {:.2} |",
                    x.rep.name(),
                    mode_name(*mode),
                    st.psnr(),
                    st.max_abs(),
                    st.mean_delta_e(),
                    ns,
                    ns / bns
                );
            }
        }
        let _ = writeln!(s);
    }
    embed_plots(&mut s, images, "accuracy");

    // Memory and load.
    let _ = writeln!(s, "## 2. GPU memory, file size, load and conversion time\n");
    let _ = writeln!(
        s,
        "GPU memory: the texture arrays at mip 0 (PCA: k/2 coefficient slices + the k/4-slice basis \
         texture), exact arithmetic (`abtf::convert::gpu_bytes`), at {}² and at 1024² for scale. Load: \
         open + read and check every layer into memory (the CPU path Unity takes), best of 3, brushed \
         metal at {}². Conversion: from the RGBA16F source (PCA: projection + write; the shared fit is \
         in § 1).\n",
        cfg.size, cfg.size
    );
    let _ = writeln!(
        s,
        "| representation | GPU memory | at 1024² | × RGBA8 | file | load | × RGBA8 | convert |"
    );
    let _ = writeln!(
        s,
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    if let Some(metal) = results
        .iter()
        .find(|r| r.material == GroundTruth::BrushedMetal)
    {
        let b = metal.reps.iter().find(|y| y.rep == base).unwrap();
        for x in &metal.reps {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.4} | {} | {} | {:.2} | {} |",
                x.rep.name(),
                mib(x.gpu_bytes),
                mib(gpu_bytes(x.rep, grid, 1024, 1024)),
                x.gpu_bytes as f64 / b.gpu_bytes as f64,
                mib(x.file_bytes),
                ms(x.load),
                x.load.as_secs_f64() / b.load.as_secs_f64(),
                ms(x.convert)
            );
        }
    }
    let _ = writeln!(s);

    // GPU.
    let _ = writeln!(
        s,
        "## 3. GPU cost per pixel and light; lavapipe frame time\n"
    );
    let tap_text: Vec<String> = taps
        .iter()
        .map(|(m, t)| format!("{} {:.2}", mode_name(*m), t))
        .collect();
    let _ = writeln!(
        s,
        "Texture reads per light, from the shader code: raw layers read one filtered sample per tap — \
         mean taps with non-zero weight over the held-out directions on this grid: {} (bilinear ≤ 4, \
         Catmull-Rom ≤ 16 distinct reads); a PCA reads k/4 hardware-bilinear basis samples per light \
         (`AbtfPcaSampleBasis`) plus k/2 coefficient samples per pixel, shared by all lights, and does \
         2k multiply-adds. ALU: static instruction counts of the frame entry's SPIR-V (glslang, \
         unoptimised; arithmetic, comparison, logic, conversion and GLSL.std.450 instructions; loops \
         counted once, so this is code size, not a dynamic count). Frame: a {} × {} dispatch, one \
         light per pixel (a plane under a point light, view along the normal), the brushed-metal \
         file, timestamp queries, best of 2 after a warm-up. With one light per pixel a PCA pays its \
         k/2 coefficient reads for that light; with L lights it pays them once. The PCA entry unrolls \
         its loops to 16 functions (the 64-function variant, `ABTF_PCA_MAX_BASIS=64`, for k > 16) \
         with uniform guards, and lavapipe runs the guarded code for every k, so its frame time \
         barely depends on k within a variant; a variant compiled for one k would scale with \
         k/4 + k/2 reads.\n",
        tap_text.join(", "),
        cfg.frame.0,
        cfg.frame.1
    );
    match &frames {
        Err(e) => {
            let _ = writeln!(s, "**Not measured:** {e}\n");
        }
        Ok(f) => {
            let _ = writeln!(s, "Device: {}.\n", f.gpu.device_name);
            let _ = writeln!(
                s,
                "| representation | order | reads per light | reads per pixel | SPIR-V ALU / samples | frame | × RGBA8 sRGB bilinear |"
            );
            let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | ---: |");
            if let Some(metal) = results
                .iter()
                .find(|r| r.material == GroundTruth::BrushedMetal)
            {
                let b = metal.reps.iter().find(|y| y.rep == base).unwrap();
                let bref = b
                    .frames
                    .get(Interpolation::Bilinear as usize)
                    .copied()
                    .flatten();
                for x in &metal.reps {
                    for (i, mode) in ms_modes.iter().enumerate() {
                        let (per_light, per_pixel, pca) = match x.rep {
                            Representation::Raw(_) | Representation::Block(_) => (
                                format!("{:.2}", taps.get(i).map_or(0.0, |t| t.1)),
                                "0".to_string(),
                                None,
                            ),
                            Representation::Pca { basis, .. } => (
                                format!("{}", basis / 4),
                                format!("{}", basis / 2),
                                Some(basis),
                            ),
                        };
                        let c = f.counts(pca, *mode);
                        let frame = x.frames.get(i).copied().flatten();
                        let (ft, ratio) = match (frame, bref) {
                            (Some(t), Some(b)) => {
                                (ms(t), format!("{:.2}", t.as_secs_f64() / b.as_secs_f64()))
                            }
                            (Some(t), None) => (ms(t), "–".into()),
                            _ => (
                                "not measured (no PCA entry for this order)".into(),
                                "–".into(),
                            ),
                        };
                        let _ = writeln!(
                            s,
                            "| {} | {} | {} | {} | {} / {} | {} | {} |",
                            x.rep.name(),
                            mode_name(*mode),
                            per_light,
                            per_pixel,
                            c.alu,
                            c.samples,
                            ft,
                            ratio
                        );
                    }
                }
            }
            let _ = writeln!(s);
        }
    }

    // Density.
    let _ = writeln!(
        s,
        "## 4. Capture density: rotations × LEDs against scan time\n"
    );
    let _ = writeln!(
        s,
        "Bilinear PSNR of perfect float captures on `AngleGrid::uniform(LEDs, rotations)` (LED rings at \
         equal steps from half a step, the rig's layout) at {} held-out directions × 4 texels, {}² \
         texels — the angular sampling error alone. Scan time per grid: (LEDs + {} reference frame) × \
         rotations × ({:.0} ms exposure + {:.1} ms readout, an assumed 30 frames/s camera) + one full \
         table turn at {:.0}°/s + {:.1} s settling per move (assumed); constants in \
         xtask/src/report/density.rs, rig figures from capture/src/rig and the simulated camera.\n",
        cfg.density_directions,
        cfg.density_size,
        density::rig::REFERENCE_FRAMES,
        density::rig::EXPOSURE_S * 1e3,
        density::rig::FRAME_OVERHEAD_S * 1e3,
        density::rig::TABLE_DEG_PER_S,
        density::rig::SETTLE_S
    );
    let header = |s: &mut String| {
        let _ = write!(s, "| LEDs \\ rotations |");
        for r in &cfg.rotations {
            let _ = write!(s, " {r} |");
        }
        let _ = writeln!(s);
        let _ = write!(s, "| --- |");
        for _ in &cfg.rotations {
            let _ = write!(s, " ---: |");
        }
        let _ = writeln!(s);
    };
    let _ = writeln!(s, "Scan time (minutes):\n");
    header(&mut s);
    for &leds in &cfg.leds {
        let _ = write!(s, "| {leds} |");
        for &r in &cfg.rotations {
            let _ = write!(s, " {:.1} |", density::scan_seconds(leds, r) / 60.0);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s);
    for g in GroundTruth::ALL {
        for mode in &ms_modes {
            if *mode == Interpolation::Nearest {
                continue;
            }
            let _ = writeln!(s, "{} — {} PSNR (dB):\n", g.name(), mode_name(*mode));
            header(&mut s);
            for &leds in &cfg.leds {
                let _ = write!(s, "| {leds} |");
                for &r in &cfg.rotations {
                    let v = density
                        .rows
                        .iter()
                        .find(|x| x.0 == g && x.1 == *mode && x.2 == leds && x.3 == r)
                        .map_or(f64::NAN, |x| x.4.psnr());
                    let _ = write!(s, " {v:.1} |");
                }
                let _ = writeln!(s);
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(
        s,
        "Fewest rotations reaching a PSNR (bilinear), and the scan time it costs:\n"
    );
    let _ = writeln!(s, "| material | LEDs | ≥ 35 dB | ≥ 40 dB | ≥ 45 dB |");
    let _ = writeln!(s, "| --- | ---: | --- | --- | --- |");
    for g in GroundTruth::ALL {
        for &leds in &cfg.leds {
            let need = |db: f64| -> String {
                cfg.rotations
                    .iter()
                    .find(|&&r| {
                        density.rows.iter().any(|x| {
                            x.0 == g
                                && x.1 == Interpolation::Bilinear
                                && x.2 == leds
                                && x.3 == r
                                && x.4.psnr() >= db
                        })
                    })
                    .map_or("not within the sweep".into(), |&r| {
                        format!("{r} ({:.1} min)", density::scan_seconds(leds, r) / 60.0)
                    })
            };
            let _ = writeln!(
                s,
                "| {} | {leds} | {} | {} | {} |",
                g.name(),
                need(35.0),
                need(40.0),
                need(45.0)
            );
        }
    }
    let _ = writeln!(s);
    embed_plots(&mut s, images, "density");

    // Plans.
    let _ = writeln!(s, "## 5. Scene plans: memory and load time saved\n");
    let _ = writeln!(
        s,
        "`LayerPlan::for_material` (native/src/plan.rs, from the interp branch) on the brushed-metal \
         file as RGBA8 sRGB ({}², {} grid): the layers a scene can read, the fraction of GPU memory they \
         are, and the time to read and check them (CPU path, best of 3) against the whole file. A PCA \
         file has no per-direction layers to leave out (every light needs all k/2 coefficient slices; \
         the basis is a few KiB), so plans apply to raw layers only.\n",
        cfg.size,
        grid_name(grid)
    );
    let _ = writeln!(
        s,
        "| scene | order | layers | memory | load | × whole file |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: |");
    for p in plans {
        let _ = writeln!(
            s,
            "| {} | {} | {} / {} | {:.1} % | {} | {:.3} |",
            p.scene,
            mode_name(p.mode),
            p.layers,
            p.total,
            100.0 * p.fraction,
            ms(p.load),
            p.load.as_secs_f64() / p.full_load.as_secs_f64()
        );
    }
    let _ = writeln!(s);

    // Targets.
    let _ = writeln!(s, "## 6. Targets\n");
    if let Some(metal) = results
        .iter()
        .find(|r| r.material == GroundTruth::BrushedMetal)
    {
        for x in metal
            .reps
            .iter()
            .filter(|x| matches!(x.rep, Representation::Raw(_)))
        {
            let p = x
                .per_mode
                .iter()
                .find(|m| m.0 == Interpolation::Bilinear)
                .unwrap()
                .1
                .psnr();
            let _ = writeln!(
                s,
                "- Bilinear ≥ 45 dB on brushed metal at 20 × 24, {}: **{:.2} dB — {}**.",
                x.rep.name(),
                p,
                if p >= 45.0 { "met" } else { "missed" }
            );
        }
    }
    for r in results {
        let b = r.reps.iter().find(|y| y.rep == base).unwrap();
        let ok: Vec<String> = r
            .reps
            .iter()
            .filter(|x| matches!(x.rep, Representation::Pca { .. }))
            .filter(|x| x.gpu_bytes as f64 <= b.gpu_bytes as f64 / 8.0)
            .filter_map(|x| {
                let p = x
                    .per_mode
                    .iter()
                    .find(|m| m.0 == Interpolation::Bilinear)
                    .unwrap()
                    .1
                    .psnr();
                (p >= 38.0).then(|| {
                    format!(
                        "{} ({p:.1} dB, {:.3} × memory)",
                        x.rep.name(),
                        x.gpu_bytes as f64 / b.gpu_bytes as f64
                    )
                })
            })
            .collect();
        let best = r
            .reps
            .iter()
            .filter(|x| matches!(x.rep, Representation::Pca { .. }))
            .map(|x| {
                (
                    x.rep.name(),
                    x.per_mode
                        .iter()
                        .find(|m| m.0 == Interpolation::Bilinear)
                        .unwrap()
                        .1
                        .psnr(),
                )
            })
            .fold(
                (String::new(), f64::MIN),
                |a, b| if b.1 > a.1 { b } else { a },
            );
        let _ = writeln!(
            s,
            "- A PCA setting ≥ 38 dB with ≤ 1/8 of raw RGBA8 memory on {}: **{}**{}",
            r.material.name(),
            if ok.is_empty() {
                "missed".to_string()
            } else {
                format!("met by {}", ok.join(", "))
            },
            if ok.is_empty() {
                format!(" (best PCA: {} at {:.1} dB)", best.0, best.1)
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(s);
    geometry::write(&mut s, geometry, cfg.quick);
    colour::write(&mut s, colour);
    photo::write(&mut s, photo);
    tiling::write(&mut s, tiling);
    analytic::write(&mut s, fits);
    s.push_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/report/notes.md"))
            .unwrap_or_default(),
    );
    s
}

/// Embeds every plot whose name starts with `prefix`: the PNG where there is one, with a link to the
/// SVG.
fn embed_plots(s: &mut String, images: &[String], prefix: &str) {
    for img in images
        .iter()
        .filter(|i| i.starts_with(prefix) && i.ends_with(".svg"))
    {
        let png = img.replace(".svg", ".png");
        let shown = if images.contains(&png) { &png } else { img };
        let _ = writeln!(s, "![{img}](images/{shown}) ([SVG](images/{img}))\n");
    }
}
