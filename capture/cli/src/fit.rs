//! `abtf fit`: the measured material as an analytic one (`abtf::analytic`: glTF's metallic-roughness
//! BRDF at metallic 0 with KHR_materials_specular and KHR_materials_anisotropy), fitted per texel to
//! every measured direction (`abtf::analytic_fit`), written as PBR maps with their conventions
//! declared, a residual map, a JSON report and a `.glb` (a plane and a sphere carrying the material).
//!
//! Memory does not grow with the number of directions times the texels: the nodes are read one at a
//! time (through the decoder for a PCA or BC file) and their rows are written, band by band, into a
//! scratch file next to the output; each band of rows (every direction of its texels) is then read
//! back and fitted. The outputs are written into a scratch folder next to `--out` and moved into
//! place only when all of them are complete.
//!
//! The maps (PNG, top row first = the material's +v edge, as `abtf render` and the contact sheet):
//!
//! | file | channels | encoding | glTF |
//! |---|---|---|---|
//! | `base_color.png` | RGB diffuse albedo | sRGB | `baseColorTexture` (metallic 0) |
//! | `normal.png` | XYZ tangent-space normal × 0.5 + 0.5; +X = +u (right), +Y = +v (up: OpenGL) | linear | `normalTexture` |
//! | `metallic_roughness.png` | G roughness (perceptual), B metallic = 0, R = 1 | linear | `metallicRoughnessTexture` |
//! | `specular_color.png` | RGB F0 / (0.04 · `specularColorFactor`) | sRGB | `KHR_materials_specular.specularColorTexture` |
//! | `anisotropy.png` | RG direction (cos, sin) × 0.5 + 0.5, B strength | linear | `KHR_materials_anisotropy.anisotropyTexture` |
//! | `residual.png` | per-texel RMS error / the report's `residual_scale` | linear grey | — |
//! | `unity/urp_specular_smoothness.png` | RGB F0, A smoothness = 1 − roughness | sRGB RGB, linear A | URP Lit, Specular workflow (`_SpecGlossMap`) |
//! | `unity/hdrp_mask.png` | R metallic 0, G occlusion 1, B detail mask 1, A smoothness | linear | HDRP Lit mask map (`_MaskMap`) |

use crate::Result;
use abtf::analytic::{light_direction, AnalyticModel, AnalyticTexel};
use abtf::analytic_fit::{fit_texel, FitSample, FitScratch, FitSettings};
use abtf::{MaterialFile, NodeSource};
use abtf_capture::error::Context;
use abtf_capture::output::{png_bytes, save_png, write_atomic, PngEffort};
use abtf_capture::progress::Progress;
use abtf_capture::CliError;
use image::{Rgb, RgbImage, Rgba, RgbaImage};
use rayon::prelude::*;
use serde::Serialize;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Scratch bytes per band of rows (every direction of the band's texels, f32 RGB).
const BAND_BYTES: u64 = 64 << 20;

/// What `abtf fit` does.
#[derive(Clone, Debug)]
pub struct FitOptions {
    pub input: PathBuf,
    /// The folder the maps, the report and the .glb go to (created; files in it are replaced).
    pub out: PathBuf,
    pub model: AnalyticModel,
    pub quiet: bool,
}

/// The per-texel error statistics: the exact model's RMS error over every measured direction and
/// channel, in the file's units (π · BRDF · cos θ).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ErrorStats {
    pub mean: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
    /// Over every texel, direction and channel: 10 log10(peak² / MSE), peak 1 (a white diffuser).
    pub psnr_db: f64,
    /// The share of (texel, direction) samples the robust rounds gave less than half weight.
    pub outlier_fraction: f64,
}

/// What `abtf fit` wrote, and how well the model fits (`--json`).
#[derive(Clone, Debug, Serialize)]
pub struct FitReport {
    pub input: String,
    pub out: String,
    /// The model asked for.
    pub requested_model: &'static str,
    /// The model fitted (`ggx` where the file has one rotation and `ggx-aniso` was asked for).
    pub model: &'static str,
    /// Why the model differs from the one asked for, or other things the user should know.
    pub notes: Vec<String>,
    /// The file's representation; a PCA or BC file is fitted through its decoder.
    pub representation: String,
    pub width: u32,
    pub height: u32,
    /// Measured directions per texel.
    pub directions: u32,
    pub residual: ErrorStats,
    /// The residual map's white: the p99 RMS error.
    pub residual_scale: f64,
    /// `KHR_materials_specular.specularColorFactor` (the same in R, G, B): `specular_color.png` holds
    /// F0 / (0.04 · this).
    pub specular_color_factor: f64,
    /// The material's size, metres (the .glb's plane).
    pub size_m: [f64; 2],
    pub files: Vec<String>,
}

/// The fitted maps in memory, bottom row first (as `LinearImage`).
pub struct FittedMaps {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<AnalyticTexel>,
    pub rms: Vec<f32>,
    pub outliers: Vec<u32>,
}

impl FittedMaps {
    /// The texel at material coordinates (u, v): every map bilinearly filtered between texel centres
    /// ((i + ½) / width), repeating, as a GPU's linear sampler does; the normal renormalised, the
    /// anisotropy direction filtered as its (cos, sin) vector.
    pub fn sample(&self, u: f32, v: f32) -> AnalyticTexel {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = u * self.width as f32 - 0.5;
        let y = v * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |i: i64, j: i64| &self.texels[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize];
        let (x0, y0) = (x0 as i64, y0 as i64);
        let taps = [
            (at(x0, y0), (1.0 - fx) * (1.0 - fy)),
            (at(x0 + 1, y0), fx * (1.0 - fy)),
            (at(x0, y0 + 1), (1.0 - fx) * fy),
            (at(x0 + 1, y0 + 1), fx * fy),
        ];
        let mut t = AnalyticTexel {
            diffuse: [0.0; 3],
            f0: [0.0; 3],
            specular: 0.0,
            roughness: 0.0,
            anisotropy: 0.0,
            anisotropy_angle: 0.0,
            normal: [0.0; 3],
        };
        let mut dir = [0.0f32; 2];
        for (s, wgt) in taps {
            for c in 0..3 {
                t.diffuse[c] += wgt * s.diffuse[c];
                t.f0[c] += wgt * s.f0[c];
                t.normal[c] += wgt * s.normal[c];
            }
            t.specular += wgt * s.specular;
            t.roughness += wgt * s.roughness;
            t.anisotropy += wgt * s.anisotropy;
            let (sn, cs) = s.anisotropy_angle.sin_cos();
            dir[0] += wgt * cs;
            dir[1] += wgt * sn;
        }
        let len =
            (t.normal[0] * t.normal[0] + t.normal[1] * t.normal[1] + t.normal[2] * t.normal[2])
                .sqrt()
                .max(1e-6);
        t.normal = t.normal.map(|c| c / len);
        t.anisotropy_angle = dir[1].atan2(dir[0]);
        t
    }
}

/// Runs the fit and writes every output; returns the report.
pub fn fit(opts: &FitOptions) -> Result<FitReport> {
    if opts.out.exists() && !opts.out.is_dir() {
        return Err(CliError::msg(format!(
            "--out {} is a file, not a folder",
            opts.out.display()
        )));
    }
    let file = MaterialFile::open(&opts.input)
        .with_context(|| format!("cannot open {}", opts.input.display()))?;
    let grid = file.grid().clone();
    let mut notes = Vec::new();
    let mut model = opts.model;
    if grid.phi_count() == 1 && model == AnalyticModel::GgxAniso {
        notes.push(
            "the file has one rotation (one azimuth per ring): anisotropy cannot be measured, so the \
             fit is isotropic (ggx)"
                .to_string(),
        );
        model = AnalyticModel::Ggx;
    }
    let representation = file.representation().name();
    if !matches!(file.representation(), abtf::pca::Representation::Raw(_)) {
        notes.push(format!(
            "{representation} file: fitted through its decoder (the reconstructed nodes), so the fit \
             includes the representation's own error"
        ));
    }
    let maps = fit_maps(&file, model, opts.quiet, &opts.out)?;
    let size_mm = file.metadata().size_mm;
    let size_m = [size_mm[0] / 1000.0, size_mm[1] / 1000.0];
    write_outputs(opts, model, notes, representation, &file, maps, size_m)
}

/// The measured directions of `grid` (every measured node; the pole node is their mean, not a
/// measurement), in node order.
fn directions(grid: &abtf::AngleGrid) -> Vec<[f64; 3]> {
    (0..grid.measured_node_count())
        .map(|n| {
            let (t, p) = grid.node_angles(n).expect("a measured node");
            light_direction(t, p)
        })
        .collect()
}

/// Fits every texel of `file` (module docs: band by band through a scratch file in `near`'s folder).
pub fn fit_maps(
    file: &MaterialFile,
    model: AnalyticModel,
    quiet: bool,
    near: &Path,
) -> Result<FittedMaps> {
    let (w, h) = (file.width(), file.height());
    let grid = file.grid();
    let dirs = directions(grid);
    let nodes = dirs.len() as u64;
    let row_bytes = u64::from(w) * 12 * nodes;
    let band_rows = (BAND_BYTES / row_bytes.max(1)).clamp(1, u64::from(h)) as u32;
    let bands: Vec<(u32, u32)> = (0..h)
        .step_by(band_rows as usize)
        .map(|y0| (y0, (y0 + band_rows).min(h)))
        .collect();
    let band_offset = |y0: u32| u64::from(y0) * u64::from(w) * 12 * nodes;
    let scratch_dir = scratch_parent(near);
    let mut scratch = tempfile::tempfile_in(&scratch_dir).with_context(|| {
        format!(
            "cannot make a scratch file in {} (the fit needs {} MiB of disk there)",
            scratch_dir.display(),
            (u64::from(h) * row_bytes) >> 20
        )
    })?;
    let source = NodeSource::new(file).context("cannot read the material's nodes")?;
    let progress = Progress::new(nodes, "nodes read", quiet);
    let mut bytes = Vec::new();
    for node in 0..nodes as u32 {
        let img = source
            .node(node)
            .with_context(|| format!("cannot read node {node}"))?;
        for &(y0, y1) in &bands {
            let texels = u64::from(y1 - y0) * u64::from(w);
            bytes.clear();
            for t in &img.texels[(y0 * w) as usize..(y1 * w) as usize] {
                for c in &t[..3] {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
            scratch
                .seek(SeekFrom::Start(
                    band_offset(y0) + u64::from(node) * texels * 12,
                ))
                .and_then(|_| scratch.write_all(&bytes))
                .context("cannot write the fit's scratch file (is the disk full?)")?;
        }
        progress.inc(1);
    }
    progress.finish();

    let settings = FitSettings::new(model);
    let texel_count = (w * h) as usize;
    let mut maps = FittedMaps {
        width: w,
        height: h,
        texels: vec![AnalyticTexel::default(); texel_count],
        rms: vec![0.0; texel_count],
        outliers: vec![0; texel_count],
    };
    let progress = Progress::new(u64::from(w) * u64::from(h), "texels fitted", quiet);
    let mut band = Vec::new();
    for &(y0, y1) in &bands {
        let texels = ((y1 - y0) * w) as usize;
        band.resize(texels * 12 * nodes as usize, 0u8);
        scratch
            .seek(SeekFrom::Start(band_offset(y0)))
            .and_then(|_| scratch.read_exact(&mut band))
            .context("cannot read the fit's scratch file back")?;
        let value = |node: usize, i: usize, c: usize| {
            let at = ((node * texels + i) * 3 + c) * 4;
            f64::from(f32::from_le_bytes(band[at..at + 4].try_into().unwrap()))
        };
        let range = (y0 * w) as usize..(y1 * w) as usize;
        let results: Vec<_> = (0..texels)
            .into_par_iter()
            .map_init(
                || (FitScratch::default(), Vec::with_capacity(dirs.len())),
                |(scratch, samples), i| {
                    samples.clear();
                    for (node, &l) in dirs.iter().enumerate() {
                        let v = [value(node, i, 0), value(node, i, 1), value(node, i, 2)];
                        // A NaN or infinite stored value (a hostile file) is no measurement.
                        if v.iter().all(|x| x.is_finite()) {
                            samples.push(FitSample { light: l, value: v });
                        }
                    }
                    let fit = fit_texel(samples, &settings, None, scratch);
                    progress.inc(1);
                    fit
                },
            )
            .collect();
        for (k, fit) in range.zip(results) {
            maps.texels[k] = fit.texel;
            maps.rms[k] = fit.rms;
            maps.outliers[k] = fit.outliers;
        }
    }
    progress.finish();
    Ok(maps)
}

/// The folder a scratch file or folder for `out` goes in: `out`'s parent (the disk the user chose).
fn scratch_parent(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn unorm8(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Linear → 8-bit sRGB, clamped (the previews' encoding).
fn srgb8(x: f32) -> u8 {
    abtf_capture::output::srgb8(x, 1.0)
}

/// The maps as pictures, top row first.
pub struct MapImages {
    pub base_color: RgbImage,
    pub normal: RgbImage,
    pub metallic_roughness: RgbImage,
    pub specular_color: RgbImage,
    pub anisotropy: RgbImage,
    pub residual: RgbImage,
    pub urp_specular_smoothness: RgbaImage,
    pub hdrp_mask: RgbaImage,
}

/// The maps' pictures (module docs' table) with `specular_color_factor` and the residual's white.
pub fn map_images(maps: &FittedMaps, specular_color_factor: f64, residual_scale: f64) -> MapImages {
    let (w, h) = (maps.width, maps.height);
    let rgb = || RgbImage::new(w, h);
    let rgba = || RgbaImage::new(w, h);
    let mut m = MapImages {
        base_color: rgb(),
        normal: rgb(),
        metallic_roughness: rgb(),
        specular_color: rgb(),
        anisotropy: rgb(),
        residual: rgb(),
        urp_specular_smoothness: rgba(),
        hdrp_mask: rgba(),
    };
    let spec_scale = (0.04 * specular_color_factor) as f32;
    for y in 0..h {
        // LinearImage rows are bottom first; pictures top first.
        let row = h - 1 - y;
        for x in 0..w {
            let k = (row * w + x) as usize;
            let t = &maps.texels[k];
            m.base_color.put_pixel(x, y, Rgb(t.diffuse.map(srgb8)));
            m.normal
                .put_pixel(x, y, Rgb(t.normal.map(|c| unorm8(c * 0.5 + 0.5))));
            m.metallic_roughness
                .put_pixel(x, y, Rgb([255, unorm8(t.roughness), 0]));
            m.specular_color
                .put_pixel(x, y, Rgb(t.f0.map(|c| srgb8(c / spec_scale))));
            let (s, c) = t.anisotropy_angle.sin_cos();
            m.anisotropy.put_pixel(
                x,
                y,
                Rgb([
                    unorm8(c * 0.5 + 0.5),
                    unorm8(s * 0.5 + 0.5),
                    unorm8(t.anisotropy),
                ]),
            );
            let r = unorm8((f64::from(maps.rms[k]) / residual_scale) as f32);
            m.residual.put_pixel(x, y, Rgb([r, r, r]));
            let smooth = unorm8(1.0 - t.roughness);
            let f0 = t.f0.map(srgb8);
            m.urp_specular_smoothness
                .put_pixel(x, y, Rgba([f0[0], f0[1], f0[2], smooth]));
            m.hdrp_mask.put_pixel(x, y, Rgba([0, 255, 255, smooth]));
        }
    }
    m
}

fn error_stats(maps: &FittedMaps, directions: u32) -> ErrorStats {
    let mut sorted: Vec<f64> = maps.rms.iter().map(|&r| f64::from(r)).collect();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len().max(1) as f64;
    let mse = sorted.iter().map(|r| r * r).sum::<f64>() / n;
    let outliers: u64 = maps.outliers.iter().map(|&o| u64::from(o)).sum();
    ErrorStats {
        mean: sorted.iter().sum::<f64>() / n,
        p50: percentile(&sorted, 0.5),
        p95: percentile(&sorted, 0.95),
        p99: percentile(&sorted, 0.99),
        max: sorted.last().copied().unwrap_or(0.0),
        psnr_db: if mse > 0.0 {
            -10.0 * mse.log10()
        } else {
            f64::INFINITY
        },
        outlier_fraction: outliers as f64 / (n * f64::from(directions.max(1))),
    }
}

fn write_outputs(
    opts: &FitOptions,
    model: AnalyticModel,
    notes: Vec<String>,
    representation: String,
    file: &MaterialFile,
    maps: FittedMaps,
    size_m: [f64; 2],
) -> Result<FitReport> {
    let directions = file.grid().measured_node_count();
    let residual = error_stats(&maps, directions);
    let residual_scale = residual.p99.max(1e-6);
    let f0_max = maps.texels.iter().flat_map(|t| t.f0).fold(0.0f32, f32::max);
    // specularColorFactor ≥ 1, so a dielectric's 0.04 · texture stays reachable at full precision.
    let specular_color_factor = (f64::from(f0_max) / 0.04).max(1.0);
    let images = map_images(&maps, specular_color_factor, residual_scale);

    let parent = scratch_parent(&opts.out);
    let staging = tempfile::Builder::new()
        .prefix(".abtf-fit-")
        .tempdir_in(&parent)
        .with_context(|| format!("cannot make a scratch folder in {}", parent.display()))?;
    let st = staging.path();
    std::fs::create_dir(st.join("unity")).context("cannot make the scratch folder")?;
    // Each map encoded once: written, and the glTF ones embedded in the .glb as the same bytes.
    let png = |img: &RgbImage, name: &str| -> Result<Vec<u8>> {
        let bytes = png_bytes(img, PngEffort::Small);
        write_atomic(&st.join(name), &bytes)?;
        Ok(bytes)
    };
    let base_color = png(&images.base_color, "base_color.png")?;
    let normal = png(&images.normal, "normal.png")?;
    let metallic_roughness = png(&images.metallic_roughness, "metallic_roughness.png")?;
    let specular_color = png(&images.specular_color, "specular_color.png")?;
    let anisotropy = png(&images.anisotropy, "anisotropy.png")?;
    png(&images.residual, "residual.png")?;
    save_png(
        &images.urp_specular_smoothness,
        &st.join("unity/urp_specular_smoothness.png"),
        PngEffort::Small,
    )?;
    save_png(
        &images.hdrp_mask,
        &st.join("unity/hdrp_mask.png"),
        PngEffort::Small,
    )?;
    let name = file.metadata().name.clone();
    let glb = crate::gltf::material_glb(&crate::gltf::GlbMaterial {
        name: if name.is_empty() {
            "abtf fit".into()
        } else {
            name
        },
        size_m,
        aspect: f64::from(maps.width) / f64::from(maps.height),
        model,
        specular_color_factor,
        base_color: &base_color,
        normal: &normal,
        metallic_roughness: &metallic_roughness,
        specular_color: &specular_color,
        anisotropy: &anisotropy,
    });
    write_atomic(&st.join("material.glb"), &glb)?;

    let mut files: Vec<String> = [
        "base_color.png",
        "normal.png",
        "metallic_roughness.png",
        "specular_color.png",
        "anisotropy.png",
        "residual.png",
        "unity/urp_specular_smoothness.png",
        "unity/hdrp_mask.png",
        "material.glb",
        "fit.json",
    ]
    .map(String::from)
    .to_vec();
    files.sort();
    let report = FitReport {
        input: opts.input.display().to_string(),
        out: opts.out.display().to_string(),
        requested_model: opts.model.name(),
        model: model.name(),
        notes,
        representation,
        width: maps.width,
        height: maps.height,
        directions,
        residual,
        residual_scale,
        specular_color_factor,
        size_m,
        files,
    };
    let json = serde_json::to_vec_pretty(&report).expect("the report serialises");
    write_atomic(&st.join("fit.json"), &json)?;

    // Every output is complete: move them into --out (each rename atomic).
    std::fs::create_dir_all(opts.out.join("unity"))
        .with_context(|| format!("cannot create {}", opts.out.display()))?;
    for f in &report.files {
        std::fs::rename(st.join(f), opts.out.join(f))
            .with_context(|| format!("cannot move {f} into {}", opts.out.display()))?;
    }
    Ok(report)
}

/// Reads the maps `abtf fit` wrote in `dir` back into texels (bottom row first), for `abtf render
/// --fit`: the fitted model as the files carry it, so what a glTF viewer sees is what is rendered.
pub fn read_maps(dir: &Path) -> Result<FittedMaps> {
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("fit.json")).with_context(|| {
            format!(
                "cannot read {}/fit.json (is it an `abtf fit` folder?)",
                dir.display()
            )
        })?)
        .with_context(|| format!("{}/fit.json is not JSON", dir.display()))?;
    let factor = report["specular_color_factor"].as_f64().ok_or_else(|| {
        CliError::msg(format!(
            "{}/fit.json has no specular_color_factor",
            dir.display()
        ))
    })?;
    let model = report["model"]
        .as_str()
        .and_then(AnalyticModel::from_name)
        .ok_or_else(|| CliError::msg(format!("{}/fit.json names no known model", dir.display())))?;
    let open = |name: &str| -> Result<RgbImage> {
        let p = dir.join(name);
        Ok(image::open(&p)
            .with_context(|| format!("cannot read {}", p.display()))?
            .to_rgb8())
    };
    let base = open("base_color.png")?;
    let normal = open("normal.png")?;
    let mr = open("metallic_roughness.png")?;
    let spec = open("specular_color.png")?;
    let aniso = open("anisotropy.png")?;
    let (w, h) = base.dimensions();
    for (name, img) in [
        ("normal.png", &normal),
        ("metallic_roughness.png", &mr),
        ("specular_color.png", &spec),
        ("anisotropy.png", &aniso),
    ] {
        if img.dimensions() != (w, h) {
            return Err(CliError::msg(format!(
                "{}/{name} is {}×{} but base_color.png is {w}×{h}",
                dir.display(),
                img.width(),
                img.height()
            )));
        }
    }
    let lin = |v: u8| f32::from(v) / 255.0;
    let srgb = |v: u8| abtf::texel::srgb_to_linear(f32::from(v) / 255.0);
    let mut texels = Vec::with_capacity((w * h) as usize);
    for row in 0..h {
        let y = h - 1 - row;
        for x in 0..w {
            let n = normal.get_pixel(x, y).0.map(|c| lin(c) * 2.0 - 1.0);
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-6);
            let a = aniso.get_pixel(x, y).0;
            let (dc, ds) = (lin(a[0]) * 2.0 - 1.0, lin(a[1]) * 2.0 - 1.0);
            texels.push(AnalyticTexel {
                diffuse: base.get_pixel(x, y).0.map(srgb),
                f0: spec
                    .get_pixel(x, y)
                    .0
                    .map(|c| (srgb(c) as f64 * 0.04 * factor).min(1.0) as f32),
                specular: if model == AnalyticModel::Lambert {
                    0.0
                } else {
                    1.0
                },
                roughness: lin(mr.get_pixel(x, y).0[1]),
                anisotropy: if model == AnalyticModel::GgxAniso {
                    lin(a[2])
                } else {
                    0.0
                },
                anisotropy_angle: ds.atan2(dc),
                normal: n.map(|c| c / len),
            });
        }
    }
    Ok(FittedMaps {
        width: w,
        height: h,
        rms: vec![0.0; texels.len()],
        outliers: vec![0; texels.len()],
        texels,
    })
}
