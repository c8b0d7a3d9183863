//! `cargo xtask gltf`: the `.glb` files `abtf fit` writes, in the real things that read them.
//!
//! - The Khronos glTF Validator (npm `gltf-validator`, the reference implementation of the glTF 2.0
//!   specification's rules, on node): every model (`lambert`, `ggx`, `ggx-aniso`) of a synthesized
//!   material, and a one-rotation file, must give zero errors and zero warnings.
//! - A real browser: Debian's Chromium, headless, driven by puppeteer-core, renders the `.glb`'s plane
//!   and its sphere with three.js (tests/browser/fit-check.html) under a directional light; the
//!   pictures must agree with `abtf render --fit` (the CPU reference of the fitted model, drawn from
//!   the same maps; `--shape sphere` for the sphere) within [`BROWSER_PSNR_DB`] and
//!   [`SPHERE_PSNR_DB`], and the same fit lit from the mirror image (θ, −φ) must not — so the
//!   conventions (texture v, normal-map Y, anisotropy direction and rotation, sRGB, light units) are
//!   shown end to end.
//!
//! Node and npm come from the system (Debian's `nodejs` and `npm` when `npm` is missing), Chromium
//! from Debian's `chromium`; the npm packages, pinned, are installed once into target/npm.

use crate::run::status;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The npm packages the checks pin: the validator, three.js and puppeteer-core.
const NPM_PACKAGES: [&str; 3] = [
    "gltf-validator@2.0.0-dev.3.10",
    "three@0.170.0",
    "puppeteer-core@23.11.1",
];

/// The least PSNR (8-bit sRGB pictures) between three.js in Chromium and `abtf render --fit`.
/// Measured 40.5–54.1 dB over the lights of [`LIGHTS`] (the remaining difference is at the sharpest
/// highlights: three.js clamps roughness to ≥ 0.0525, SwiftShader's float precision); a convention
/// error costs far more (the mirror-image light: below 30 dB).
const BROWSER_PSNR_DB: f64 = 35.0;

/// The least PSNR inside the sphere's disc (r < 0.9 of its radius) between three.js and `abtf render
/// --fit --shape sphere`. Measured 26.7–29.6 dB: the sphere's faceted mesh, three.js's mip-mapped
/// texture filtering and the CPU's 2 × 2 supersampling differ where the texture is minified; the
/// mirror-image light falls well below.
const SPHERE_PSNR_DB: f64 = 24.0;

/// The lights of the browser check (θ, φ in degrees: the plane's tangent frame, the sphere's camera
/// frame).
const LIGHTS: [(u32, i32); 3] = [(30, 45), (60, 200), (10, 0)];

/// Runs the validator on `path`; the JSON summary it prints is parsed here.
const SCRIPT: &str = r#"
const v = require('gltf-validator');
const fs = require('fs');
const path = process.argv[2];
v.validateBytes(new Uint8Array(fs.readFileSync(path)), { maxIssues: 200, writeTimestamp: false })
  .then((r) => {
    console.log(JSON.stringify({
      errors: r.issues.numErrors, warnings: r.issues.numWarnings,
      infos: r.issues.numInfos, hints: r.issues.numHints, messages: r.issues.messages,
    }));
  })
  .catch((e) => { console.error(String(e)); process.exit(2); });
"#;

/// `npm` on the PATH, installing Debian's nodejs and npm when it is missing.
fn ensure_npm() -> Result<(), String> {
    let answers = Command::new("npm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !answers {
        crate::system::ensure_packages(&["nodejs", "npm"])?;
    }
    Ok(())
}

/// The folder holding node_modules with [`NPM_PACKAGES`] (installed when missing).
pub(crate) fn validator(root: &Path) -> Result<PathBuf, String> {
    ensure_npm()?;
    let dir = crate::unity::target_dir(root).join("npm");
    let installed = |spec: &str| {
        let (name, version) = spec.rsplit_once('@').expect("name@version");
        std::fs::read_to_string(dir.join("node_modules").join(name).join("package.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .is_some_and(|v| v["version"] == version)
    };
    if !NPM_PACKAGES.iter().all(|p| installed(p)) {
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        status(
            Command::new("npm")
                .current_dir(&dir)
                .args(["install", "--no-audit", "--no-fund", "--prefix"])
                .arg(&dir)
                .args(NPM_PACKAGES),
        )?;
    }
    Ok(dir)
}

/// Validates one .glb; an error names the file and the validator's messages.
fn validate(node_dir: &Path, glb: &Path) -> Result<(), String> {
    let script = node_dir.join("validate-glb.js");
    std::fs::write(&script, SCRIPT)
        .map_err(|e| format!("cannot write {}: {e}", script.display()))?;
    let out = Command::new("node")
        .arg(&script)
        .arg(glb)
        .env("NODE_PATH", node_dir.join("node_modules"))
        .output()
        .map_err(|e| format!("cannot run node: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "the glTF validator could not read {}: {}",
            glb.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("the validator printed no JSON ({e})"))?;
    let count = |k: &str| report[k].as_u64().unwrap_or(u64::MAX);
    println!(
        "xtask gltf: {}: {} errors, {} warnings, {} infos, {} hints",
        glb.display(),
        count("errors"),
        count("warnings"),
        count("infos"),
        count("hints")
    );
    if count("errors") != 0 || count("warnings") != 0 {
        return Err(format!(
            "the Khronos glTF Validator found problems in {}:\n{}",
            glb.display(),
            serde_json::to_string_pretty(&report["messages"]).unwrap_or_default()
        ));
    }
    Ok(())
}

/// Fits a synthesized material with every model (and a one-rotation one) and validates each .glb.
/// `abtf`: the built command line (the test command's).
pub fn run(root: &Path, abtf: &Path) -> Result<(), String> {
    let node_dir = validator(root)?;
    let base = crate::unity::target_dir(root).join("gltf-check");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).map_err(|e| format!("cannot create {}: {e}", base.display()))?;
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let mut materials = Vec::new();
    for (name, thetas, phis) in [("sample", "6", "8"), ("one-rotation", "6", "1")] {
        let (_, m) = synthesized(abtf, &base, name, thetas, phis)?;
        materials.push((name, m));
    }
    browser(root, abtf, &node_dir, &base, &materials[0].1)?;
    for (name, m) in &materials {
        let models: &[&str] = if *name == "sample" {
            &["lambert", "ggx", "ggx-aniso"]
        } else {
            &["ggx-aniso"]
        };
        for model in models {
            let out = base.join(format!("{name}-{model}"));
            status(Command::new(abtf).args([
                "--quiet",
                "fit",
                &s(m),
                "--out",
                &s(&out),
                "--model",
                model,
            ]))?;
            validate(&node_dir, &out.join("material.glb"))?;
        }
    }
    Ok(())
}

/// A synthesized 64² sample (`abtf synthesize`, `thetas` × `phis` directions) assembled as RGBA8 sRGB
/// into `base/NAME.abtf`; returns its frames' folder (`base/NAME-frames`, with `frames.csv`) and the
/// file. Shared by this check and `view-check`.
pub fn synthesized(
    abtf: &Path,
    base: &Path,
    name: &str,
    thetas: &str,
    phis: &str,
) -> Result<(PathBuf, PathBuf), String> {
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let frames = base.join(format!("{name}-frames"));
    let m = base.join(format!("{name}.abtf"));
    status(Command::new(abtf).args([
        "--quiet",
        "synthesize",
        "--out",
        &s(&frames),
        "--size",
        "64",
        "--thetas",
        thetas,
        "--phis",
        phis,
    ]))?;
    status(Command::new(abtf).args([
        "--quiet",
        "assemble",
        "--manifest",
        &s(&frames.join("frames.csv")),
        "--out",
        &s(&m),
    ]))?;
    Ok((frames, m))
}

/// `cargo xtask gltf` on its own: builds the command line as the test command does (the workspace's
/// test build, which makes target/debug/abtf), then [`run`].
pub fn check(root: &Path) -> Result<(), String> {
    status(
        crate::run::cargo()
            .current_dir(root)
            .args(["test", "--workspace", "--no-run"])
            .args(crate::run::WORKSPACE_FEATURES),
    )?;
    run(root, &crate::unity::target_dir(root).join("debug/abtf"))
}

pub(crate) fn read_rgb(path: &Path) -> Result<image::RgbImage, String> {
    Ok(image::open(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .to_rgb8())
}

pub(crate) fn psnr(a: &image::RgbImage, b: &image::RgbImage) -> Result<f64, String> {
    psnr_in(a, b, |_, _| true)
}

/// PSNR over the pixels inside the sphere's disc, r < 0.9 of the picture's half width.
pub(crate) fn psnr_disc(a: &image::RgbImage, b: &image::RgbImage) -> Result<f64, String> {
    let (w, h) = a.dimensions();
    psnr_in(a, b, |x, y| {
        let fx = (x as f64 + 0.5) / w as f64 * 2.0 - 1.0;
        let fy = (y as f64 + 0.5) / h as f64 * 2.0 - 1.0;
        fx * fx + fy * fy < 0.81
    })
}

pub(crate) fn psnr_in(
    a: &image::RgbImage,
    b: &image::RgbImage,
    inside: impl Fn(u32, u32) -> bool,
) -> Result<f64, String> {
    if a.dimensions() != b.dimensions() {
        return Err(format!(
            "the browser's picture is {:?}, the CPU reference's {:?}",
            b.dimensions(),
            a.dimensions()
        ));
    }
    let (mut sum, mut n) = (0.0, 0u64);
    for (x, y, p) in a.enumerate_pixels() {
        if !inside(x, y) {
            continue;
        }
        let q = b.get_pixel(x, y);
        for c in 0..3 {
            sum += (f64::from(p[c]) - f64::from(q[c])).powi(2);
        }
        n += 3;
    }
    let mse = sum / n.max(1) as f64;
    Ok(10.0 * (255.0f64 * 255.0 / mse.max(1e-12)).log10())
}

/// Debian's Chromium (installed when missing).
pub(crate) fn chromium() -> Result<PathBuf, String> {
    crate::system::ensure_packages(&["chromium"])?;
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .map(PathBuf::from)
        .find(|p| p.is_file())
        .ok_or_else(|| "no Chromium at /usr/bin/chromium after installing Debian's chromium".into())
}

/// The browser check (module docs) on the `ggx-aniso` fit of `material`.
fn browser(
    root: &Path,
    abtf: &Path,
    node_dir: &Path,
    base: &Path,
    material: &Path,
) -> Result<(), String> {
    let chromium = chromium()?;
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let fit = base.join("browser-fit");
    status(Command::new(abtf).args(["--quiet", "fit", &s(material), "--out", &s(&fit)]))?;
    let texels = read_rgb(&fit.join("base_color.png"))?.width();
    let page = root.join("tests/browser");
    let shoot = |shape: Shape, theta: u32, phi: i32, out: &Path| -> Result<(), String> {
        let r = Command::new("node")
            .arg(page.join("fit-check.js"))
            .args([
                &s(&chromium),
                &s(&node_dir.join("node_modules/three")),
                &s(&page),
            ])
            .arg(fit.join("material.glb"))
            .args([
                shape.side(texels).to_string(),
                theta.to_string(),
                phi.to_string(),
            ])
            .arg(out)
            .arg(shape.name)
            .env("NODE_PATH", node_dir.join("node_modules"))
            .output()
            .map_err(|e| format!("cannot run node: {e}"))?;
        if !r.status.success() {
            return Err(format!(
                "the browser check failed ({}): {}",
                r.status,
                String::from_utf8_lossy(&r.stderr)
            ));
        }
        Ok(())
    };
    for (theta, phi) in LIGHTS {
        for shape in [PLANE, SPHERE] {
            let name = shape.name;
            let cpu = base.join(format!("cpu-{name}-{theta}-{phi}.png"));
            status(Command::new(abtf).args([
                "--quiet",
                "render",
                "--fit",
                &s(&fit),
                "--shape",
                name,
                "--light",
                &format!("{theta},{phi}"),
                "--size",
                &shape.side(texels).to_string(),
                "--out",
                &s(&cpu),
            ]))?;
            let shot = base.join(format!("chromium-{name}-{theta}-{phi}.png"));
            shoot(shape, theta, phi, &shot)?;
            let cpu = read_rgb(&cpu)?;
            let p = shape.psnr(&cpu, &read_rgb(&shot)?)?;
            println!(
                "xtask gltf: three.js in Chromium against abtf render --fit, the {name}, light \
                 {theta},{phi}: {p:.1} dB"
            );
            if p < shape.bound_db {
                return Err(format!(
                    "three.js in Chromium and `abtf render --fit --shape {name}` disagree at light \
                     {theta},{phi}: {p:.1} dB < {} dB ({})",
                    shape.bound_db,
                    shot.display()
                ));
            }
            if phi % 180 != 0 {
                // The mirror image: a sign error in v, the normal map's Y or the anisotropy would pass.
                let mirror = base.join(format!("chromium-{name}-{theta}-{}.png", -phi));
                shoot(shape, theta, -phi, &mirror)?;
                let q = shape.psnr(&cpu, &read_rgb(&mirror)?)?;
                println!(
                    "xtask gltf:   lit from the mirror image {theta},{}: {q:.1} dB",
                    -phi
                );
                if q > p - shape.mirror_margin_db {
                    return Err(format!(
                        "the {name} lit from {theta},{} agrees with the CPU's at {theta},{phi} as \
                         well ({q:.1} dB against {p:.1} dB): the check does not see conventions",
                        -phi
                    ));
                }
            }
        }
    }
    Ok(())
}

/// One object of the browser check: its name (`abtf render --shape`, the page's `shape`), picture
/// side for a material `texels` wide, where it is compared, the least PSNR and how much worse the
/// mirror-image light must be.
#[derive(Clone, Copy)]
struct Shape {
    name: &'static str,
    /// Picture side in texels of the material: 1 for the plane (texel for pixel); 2 for the sphere
    /// (four tiles around, two facing the camera).
    scale: u32,
    /// Compare inside the sphere's disc only.
    disc: bool,
    bound_db: f64,
    mirror_margin_db: f64,
}

impl Shape {
    fn side(self, texels: u32) -> u32 {
        self.scale * texels
    }
    fn psnr(self, a: &image::RgbImage, b: &image::RgbImage) -> Result<f64, String> {
        if self.disc {
            psnr_disc(a, b)
        } else {
            psnr(a, b)
        }
    }
}

const PLANE: Shape = Shape {
    name: "plane",
    scale: 1,
    disc: false,
    bound_db: BROWSER_PSNR_DB,
    mirror_margin_db: 5.0,
};

const SPHERE: Shape = Shape {
    name: "sphere",
    scale: 2,
    disc: true,
    bound_db: SPHERE_PSNR_DB,
    mirror_margin_db: 3.0,
};
