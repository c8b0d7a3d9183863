//! `cargo xtask view-check`: `abtf view`'s page in a real browser against the CPU reference.
//!
//! Debian's Chromium, headless (SwiftShader's WebGL2), driven by puppeteer-core
//! (tests/browser/view-check.js), loads the page `abtf view --no-open` serves for a synthesized
//! material — its nodes streamed into the texture array, drawn by the GLSL that `cargo xtask
//! web-shader` generates from shaders/abtf.hlsl — with the canvas one pixel a texel, and the picture
//! must agree with `abtf render` (the CPU reference, `Material::evaluate`) at the same light and
//! interpolation within [`VIEW_PSNR_DB`]; the same page lit from the mirror image (θ, −φ) must not (a
//! sign error in v or φ would pass otherwise). Both an rgba8-srgb file (the browser decodes the
//! stored sRGB texels), an RGBA16F one (the server's f16 of the linear nodes) and an RGBA16F one with
//! a full mip chain (streamed coarsest level first). Dragging the light
//! on the page's disc must move the light and its θ/φ readout (view-check.js). The server is stopped as
//! Ctrl-C stops it (SIGINT) and must exit 0.

use crate::run::status;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The least PSNR (8-bit sRGB) between the page in Chromium and `abtf render`. Measured over
/// [`LIGHTS`] × [`MODES`] (Debian's Chromium 156, SwiftShader): bilinear 79.0–81.2 dB for rgba8-srgb (at most
/// one level apart: the GPU's sRGB decode and filtering against the CPU's), 86.0 dB to identical for
/// RGBA16F, nearest identical for both (168.1 dB is what [`crate::gltf::psnr`] says for identical
/// pictures); a convention error costs far more (the mirror-image light: 15.4–22.5 dB).
const VIEW_PSNR_DB: f64 = 60.0;

/// How much worse the mirror-image light must compare.
const MIRROR_MARGIN_DB: f64 = 20.0;

/// The lights (θ, φ in degrees, the tangent frame) and the interpolation modes checked. None is at an
/// exact tie of the nearest lookup (the synthesized grid's rings are 7.5° + 15° k, its azimuths 45° j:
/// θ = 30° would be halfway between two rings, where the CPU's f64 and the GPU's f32 angle of the same
/// direction may fall either side).
const LIGHTS: [(u32, i32); 3] = [(33, 50), (58, 200), (10, 0)];
const MODES: [&str; 2] = ["bilinear", "nearest"];

/// A running `abtf view` and the URL it printed.
struct Viewer {
    child: Child,
    url: String,
}

impl Viewer {
    fn start(abtf: &Path, file: &Path) -> Result<Viewer, String> {
        let mut child = Command::new(abtf)
            .arg("view")
            .arg(file)
            .arg("--no-open")
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot run {}: {e}", abtf.display()))?;
        let mut stdout = BufReader::new(child.stdout.take().expect("piped"));
        let mut line = String::new();
        stdout
            .read_line(&mut line)
            .map_err(|e| format!("cannot read abtf view's output: {e}"))?;
        let url = line
            .split_whitespace()
            .find(|w| w.starts_with("http://127.0.0.1:"))
            .map(str::to_owned);
        // The rest of its output goes on being read (a full pipe would block it).
        std::thread::spawn(move || {
            let mut sink = String::new();
            while matches!(stdout.read_line(&mut sink), Ok(n) if n > 0) {
                print!("{sink}");
                sink.clear();
            }
        });
        let mut viewer = Viewer {
            child,
            url: String::new(),
        };
        viewer.url = url.ok_or_else(|| format!("abtf view printed no URL: `{line}`"))?;
        Ok(viewer)
    }

    /// SIGINT (what Ctrl-C sends); the command must exit 0.
    fn stop(mut self) -> Result<(), String> {
        status(Command::new("kill").args(["-INT", &self.child.id().to_string()]))?;
        let code = self
            .child
            .wait()
            .map_err(|e| format!("cannot wait for abtf view: {e}"))?;
        if !code.success() {
            return Err(format!("abtf view did not exit 0 after SIGINT: {code}"));
        }
        Ok(())
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// One picture the browser draws and the CPU's to compare it with.
struct Shot {
    name: String,
    browser: PathBuf,
    cpu: PathBuf,
    /// Lit from the mirror image of the CPU's light.
    mirror: bool,
}

/// The check (module docs). `abtf`: the built command line (the test command's).
pub fn run(root: &Path, abtf: &Path) -> Result<(), String> {
    let node_dir = crate::gltf::validator(root)?;
    let chromium = crate::gltf::chromium()?;
    let base = crate::unity::target_dir(root).join("view-check");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).map_err(|e| format!("cannot create {}: {e}", base.display()))?;
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let (frames, srgb) = crate::gltf::synthesized(abtf, &base, "srgb", "6", "8")?;
    let f16 = base.join("f16.abtf");
    status(Command::new(abtf).args([
        "--quiet",
        "convert",
        &s(&srgb),
        &s(&f16),
        "--representation",
        "rgba16f",
    ]))?;
    // With a full mip chain: the page streams the coarsest level first and must end on mip 0.
    let mips = base.join("f16-mips.abtf");
    status(Command::new(abtf).args([
        "--quiet",
        "assemble",
        "--manifest",
        &s(&frames.join("frames.csv")),
        "--out",
        &s(&mips),
        "--texel",
        "rgba16f",
        "--mips",
    ]))?;
    for (label, material) in [
        ("rgba8-srgb", &srgb),
        ("rgba16f", &f16),
        ("rgba16f-mips", &mips),
    ] {
        let viewer = Viewer::start(abtf, material)?;
        let mut jobs = Vec::new();
        let mut shots = Vec::new();
        for (theta, phi) in LIGHTS {
            for mode in MODES {
                let name = format!("{label}-{mode}-{theta}-{phi}");
                let cpu = base.join(format!("cpu-{name}.png"));
                status(Command::new(abtf).args([
                    "--quiet",
                    "render",
                    &s(material),
                    "--light",
                    &format!("{theta},{phi}"),
                    "--mode",
                    mode,
                    "--size",
                    "64",
                    "--out",
                    &s(&cpu),
                ]))?;
                let (w, h) = crate::gltf::read_rgb(&cpu)?.dimensions();
                let mut lights = vec![(phi, false)];
                if phi % 180 != 0 && mode == "bilinear" {
                    lights.push((-phi, true));
                }
                for (p, mirror) in lights {
                    let browser = base.join(format!("chromium-{label}-{mode}-{theta}-{p}.png"));
                    jobs.push(serde_json::json!({
                        "url": format!("{}?theta={theta}&phi={p}&mode={mode}&size={w}x{h}", viewer.url),
                        "out": s(&browser),
                    }));
                    shots.push(Shot {
                        name: name.clone(),
                        browser,
                        cpu: cpu.clone(),
                        mirror,
                    });
                }
            }
        }
        let jobs_path = base.join(format!("jobs-{label}.json"));
        std::fs::write(&jobs_path, serde_json::to_vec_pretty(&jobs).expect("JSON"))
            .map_err(|e| format!("cannot write {}: {e}", jobs_path.display()))?;
        let out = Command::new("node")
            .arg(root.join("tests/browser/view-check.js"))
            .arg(&chromium)
            .arg(&jobs_path)
            .env("NODE_PATH", node_dir.join("node_modules"))
            .output()
            .map_err(|e| format!("cannot run node: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "the browser check of abtf view failed ({}): {}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        let mut straight = std::collections::HashMap::new();
        for shot in &shots {
            let p = crate::gltf::psnr(
                &crate::gltf::read_rgb(&shot.cpu)?,
                &crate::gltf::read_rgb(&shot.browser)?,
            )?;
            if shot.mirror {
                let q = straight[&shot.name];
                println!(
                    "xtask view-check:   {}, lit from the mirror image: {p:.1} dB",
                    shot.name
                );
                if p > q - MIRROR_MARGIN_DB {
                    return Err(format!(
                        "abtf view's {} lit from the mirror image agrees with abtf render as well \
                         ({p:.1} dB against {q:.1} dB): the check does not see conventions",
                        shot.name
                    ));
                }
            } else {
                println!(
                    "xtask view-check: abtf view in Chromium against abtf render, {}: {p:.1} dB",
                    shot.name
                );
                if p < VIEW_PSNR_DB {
                    return Err(format!(
                        "abtf view in Chromium and abtf render disagree for {}: {p:.1} dB < \
                         {VIEW_PSNR_DB} dB ({})",
                        shot.name,
                        shot.browser.display()
                    ));
                }
                straight.insert(shot.name.clone(), p);
            }
        }
        viewer.stop()?;
    }
    Ok(())
}

/// `cargo xtask view-check` on its own: builds the command line (the test build's target/debug/abtf,
/// as `cargo xtask gltf` does), then [`run`].
pub fn check(root: &Path) -> Result<(), String> {
    status(
        crate::run::cargo()
            .current_dir(root)
            .args(["build", "-p", "abtf-cli"]),
    )?;
    run(root, &crate::unity::target_dir(root).join("debug/abtf"))
}
