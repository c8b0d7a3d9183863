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
//! | `unity/urp_base_color.png` | RGB diffuse / (1 − max F0): URP, Built-in and HDRP's Specular Color type scale the albedo by that again | sRGB | URP Lit `_BaseMap`, Built-in `_MainTex`, HDRP `_BaseColorMap` |
//! | `unity/hdrp_aniso_base_color.png`, `unity/hdrp_aniso_mask.png`, `unity/hdrp_tangent.png`, `unity/hdrp_anisotropy.png` | (ggx-aniso only) HDRP Lit's Anisotropy type: metallic-workflow base colour and mask (R metallic, A smoothness), the tangent map (RG direction), the anisotropy a | sRGB / linear | HDRP `_BaseColorMap`, `_MaskMap`, `_TangentMap`, `_AnisotropyMap` |
//!
//! Each map's encoding has one definition, `abtf::analytic_maps`, which the Unity importer reads
//! through the C ABI too.

use crate::Result;
use abtf::analytic::AnalyticModel;
use abtf::analytic_maps::{decode_gltf_texel, encode, FitMap, GltfPixels, MapScales};
use abtf::fitted::{error_stats, fit_file, fitted_model, FitFileOptions, FitObserver};
pub use abtf::fitted::{ErrorStats, FittedMaps};
use abtf::MaterialFile;
use abtf_capture::error::Context;
use abtf_capture::output::{png_bytes, save_png, write_atomic, PngEffort};
use abtf_capture::progress::Progress;
use abtf_capture::CliError;
use image::{Rgb, RgbImage, Rgba, RgbaImage};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `abtf fit` does.
#[derive(Clone, Debug)]
pub struct FitOptions {
    pub input: PathBuf,
    /// The folder the maps, the report and the .glb go to (created; files in it are replaced).
    pub out: PathBuf,
    pub model: AnalyticModel,
    /// The maps' longer side at most (texels; 0 = the file's size): [`FitFileOptions::max_side`].
    pub max_side: u32,
    pub quiet: bool,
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
    let (model, notes) = fitted_model(&file, opts.model, &[]);
    let representation = file.representation().name();
    let maps = fit_maps(&file, model, opts.max_side, opts.quiet, &opts.out)?;
    let size_mm = file.metadata().size_mm;
    let size_m = [size_mm[0] / 1000.0, size_mm[1] / 1000.0];
    write_outputs(opts, model, notes, representation, &file, maps, size_m)
}

/// The two progress bars of a fit: nodes read, then texels fitted (every node is read before the
/// first texel is fitted: the nodes' bar is cleared then, once).
struct Bars {
    nodes: Progress,
    nodes_done: std::sync::Once,
    texels: Progress,
}

impl FitObserver for Bars {
    fn nodes_read(&self, n: u64) {
        self.nodes.inc(n);
    }
    fn texels_fitted(&self, n: u64) {
        self.nodes_done.call_once(|| self.nodes.finish());
        self.texels.inc(n);
    }
}

/// Fits every texel of `file`, its maps at most `max_side` texels on their longer side (0 = full
/// size; [`abtf::fitted::fit_file`]: band by band through a scratch file in `near`'s folder).
pub fn fit_maps(
    file: &MaterialFile,
    model: AnalyticModel,
    max_side: u32,
    quiet: bool,
    near: &Path,
) -> Result<FittedMaps> {
    let nodes = u64::from(file.grid().measured_node_count());
    let (_, w, h) = abtf::fitted::fitted_size(file.width(), file.height(), max_side);
    let bars = Bars {
        nodes: Progress::new(nodes, "nodes read", quiet),
        nodes_done: std::sync::Once::new(),
        texels: Progress::new(u64::from(w) * u64::from(h), "texels fitted", quiet),
    };
    let opts = FitFileOptions {
        mip: 0,
        max_side,
        scratch_dir: Some(scratch_parent(near)),
        exclude_nodes: Vec::new(),
    };
    let maps = fit_file(file, model, &opts, &bars).context("cannot fit the material")?;
    bars.nodes.finish();
    bars.texels.finish();
    Ok(maps)
}

/// The folder a scratch file or folder for `out` goes in: `out`'s parent (the disk the user chose).
fn scratch_parent(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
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
    pub urp_base_color: RgbImage,
    /// HDRP Lit's Anisotropy type: its base colour, mask, tangent and anisotropy maps.
    pub hdrp_aniso: [(&'static str, RgbaImage); 4],
}

/// The maps' pictures (module docs' table; `abtf::analytic_maps` encodes them) with `scales`.
pub fn map_images(maps: &FittedMaps, scales: &MapScales) -> MapImages {
    let (w, h) = (maps.width, maps.height);
    // The encoders' rows are bottom first; pictures top first.
    let pixel = |texels: &[[u8; 4]], x: u32, y: u32| texels[((h - 1 - y) * w + x) as usize];
    let rgb = |map: FitMap| {
        let t = encode(map, &maps.texels, &maps.rms, scales);
        RgbImage::from_fn(w, h, |x, y| {
            let p = pixel(&t, x, y);
            Rgb([p[0], p[1], p[2]])
        })
    };
    let rgba = |map: FitMap| {
        let t = encode(map, &maps.texels, &maps.rms, scales);
        RgbaImage::from_fn(w, h, |x, y| Rgba(pixel(&t, x, y)))
    };
    MapImages {
        base_color: rgb(FitMap::BaseColor),
        normal: rgb(FitMap::Normal),
        metallic_roughness: rgb(FitMap::MetallicRoughness),
        specular_color: rgb(FitMap::SpecularColor),
        anisotropy: rgb(FitMap::Anisotropy),
        residual: rgb(FitMap::Residual),
        urp_specular_smoothness: rgba(FitMap::SpecularSmoothness),
        hdrp_mask: rgba(FitMap::HdrpMask),
        urp_base_color: rgb(FitMap::EnergyConservingBaseColor),
        hdrp_aniso: [
            (
                "unity/hdrp_aniso_base_color.png",
                rgba(FitMap::HdrpAnisoBaseColor),
            ),
            ("unity/hdrp_aniso_mask.png", rgba(FitMap::HdrpAnisoMask)),
            ("unity/hdrp_tangent.png", rgba(FitMap::HdrpTangent)),
            ("unity/hdrp_anisotropy.png", rgba(FitMap::HdrpAnisotropy)),
        ],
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
    let scales = MapScales::for_fit(&maps.texels, residual.p99);
    let (residual_scale, specular_color_factor) =
        (scales.residual_scale, scales.specular_color_factor);
    let images = map_images(&maps, &scales);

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
    save_png(
        &images.urp_base_color,
        &st.join("unity/urp_base_color.png"),
        PngEffort::Small,
    )?;
    // HDRP draws an anisotropic fit with its Anisotropy type (a metallic workflow): its own maps.
    let mut extra = Vec::new();
    if model == AnalyticModel::GgxAniso {
        for (name, img) in &images.hdrp_aniso {
            save_png(img, &st.join(name), PngEffort::Small)?;
            extra.push(name.to_string());
        }
    }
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
        "unity/urp_base_color.png",
        "material.glb",
        "fit.json",
    ]
    .map(String::from)
    .to_vec();
    files.extend(extra);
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
    let mut texels = Vec::with_capacity((w * h) as usize);
    for row in 0..h {
        let y = h - 1 - row;
        for x in 0..w {
            texels.push(decode_gltf_texel(
                model,
                factor,
                &GltfPixels {
                    base_color: base.get_pixel(x, y).0,
                    normal: normal.get_pixel(x, y).0,
                    metallic_roughness: mr.get_pixel(x, y).0,
                    specular_color: spec.get_pixel(x, y).0,
                    anisotropy: aniso.get_pixel(x, y).0,
                },
            ));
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
