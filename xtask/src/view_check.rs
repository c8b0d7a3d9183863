//! `cargo xtask view-check`: `abtf view`'s page in a real browser against the CPU reference.
//!
//! Debian's Chromium, headless (SwiftShader's WebGL2), driven by puppeteer-core
//! (tests/browser/view-check.js), loads the pages `abtf view --no-open` serves for synthesized
//! materials — drawn by the GLSL that `cargo xtask web-shader` generates from shaders/abtf.hlsl and
//! abtf_pca.hlsl — and every picture must agree with `abtf render` (the CPU reference,
//! `Material::evaluate`) at the same light, view and interpolation within its stated bound
//! ([`Bound`]):
//!
//! - **plane, one pixel a texel**, at [`LIGHTS`] in every interpolation mode, for an rgba8-srgb file
//!   (the browser decodes the stored sRGB texels), an RGBA16F one, one with a full mip chain (streamed
//!   coarsest level first); PCAs of 8 and 24 functions (the coefficients and basis uploaded,
//!   reconstructed in the shader's two variants);
//!   BC7 and BC6H files (the blocks uploaded as they are: EXT_texture_compression_bptc). The page must
//!   say it took that path. The same page lit from the mirror image (θ, −φ) must compare far worse
//!   (a sign error in v or φ would pass otherwise);
//! - **the camera moved** to θ 60°: the plane foreshortened to half its width, against `abtf render
//!   --view 60,0` averaged over pixel pairs, and — the observer fall-off visible — far worse against
//!   the straight view's picture;
//! - **the sphere** against `abtf render --shape sphere` inside its disc;
//! - **the layouts**: a Wang atlas laid out without repeats and stochastic hex tiling, against
//!   `abtf render --tiles N [--stochastic] --seed S` (and far from another seed's);
//! - **two files**: the difference view's figures at a node (PSNR, max |Δ|) against that node's in
//!   `abtf diff --json`, and the split view's halves against each file's `abtf render`;
//! - **`abtf simulate --view`**: the live page complete and its preview drawn; then that session —
//!   the demo's pipeline in small: simulate with the demo's effects, `abtf process` — on the plane.
//!
//! Dragging the light on the page's disc must move the light and its θ/φ readout (view-check.js), and
//! the picture must change and agree with `abtf render` under the light the page then reports.
//! Each server is stopped as Ctrl-C stops it (SIGINT) and must exit 0. Last, the whole page (a 128²
//! synthesized sample on the sphere, the side panel) is photographed as target/view-check/page.png;
//! `cargo xtask view-check --screenshot docs/images/abtf-view.png` copies it there (the README's
//! picture of the page).

use crate::run::status;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The least PSNR (8-bit sRGB) between the plane in Chromium and `abtf render`. Measured over
/// [`LIGHTS`] × [`MODES`] (Debian's Chromium 156, SwiftShader): bilinear 79.0–81.2 dB for rgba8-srgb (at most
/// one level apart: the GPU's sRGB decode and filtering against the CPU's), 86.0 dB to identical for
/// RGBA16F, nearest identical for both (168.1 dB is what [`crate::gltf::psnr`] says for identical
/// pictures); a convention error costs far more (the mirror-image light: 15.4–22.5 dB).
const VIEW_PSNR_DB: f64 = 60.0;

/// The PCA's bound: the basis is sampled by the GPU's bilinear filter (as Unity does), the CPU sums
/// the taps exactly.
const PCA_PSNR_DB: f64 = 50.0;

/// The oblique camera's bound: the CPU's pixel pairs averaged in linear and encoded again (one level
/// of rounding either way).
const OBLIQUE_PSNR_DB: f64 = 45.0;

/// The sphere's bound inside its disc (r < 0.9): the mesh's interpolated uv and normals against the
/// CPU's exact ones, one sample a pixel against its 2 × 2.
const SPHERE_PSNR_DB: f64 = 30.0;

/// How much worse a wrong reference must compare (the mirror-image light, the straight view).
const MIRROR_MARGIN_DB: f64 = 10.0;

/// The difference view's figures against `abtf diff`'s at the same node: PSNR within this many dB,
/// max |Δ| within this fraction.
const DIFF_PSNR_TOLERANCE_DB: f64 = 0.25;
const DIFF_MAX_TOLERANCE: f64 = 0.05;

/// The lights (θ, φ in degrees, the tangent frame) and the interpolation modes checked. None is at an
/// exact tie of the nearest lookup (the synthesized grid's rings are 7.5° + 15° k, its azimuths 45° j:
/// θ = 30° would be halfway between two rings, where the CPU's f64 and the GPU's f32 angle of the same
/// direction may fall either side).
const LIGHTS: [(u32, i32); 3] = [(33, 50), (58, 200), (10, 0)];
const MODES: [&str; 3] = ["bilinear", "nearest", "catmull-rom"];

/// A running `abtf view` and the URL it printed.
struct Viewer {
    child: Child,
    url: String,
}

impl Viewer {
    fn start(abtf: &Path, files: &[&Path]) -> Result<Viewer, String> {
        let mut cmd = Command::new(abtf);
        cmd.arg("view").args(files).arg("--no-open");
        Viewer::spawn(cmd)
    }

    /// `abtf simulate --view` of a small session into `session` (its viewer stays up after the scan).
    fn live(abtf: &Path, session: &Path) -> Result<Viewer, String> {
        let mut cmd = Command::new(abtf);
        cmd.args(["simulate", "--quiet", "--session"])
            .arg(session)
            .args(["--rotations", "4", "--leds", "5", "--size", "64"])
            // The demo's effects (xtask/src/demo.rs), its centre offset scaled to the size.
            .args([
                "--effects",
                "noise,dark,backlash",
                "--centre-offset",
                "3,-2",
            ])
            .args(["--view", "--view-no-open"]);
        Viewer::spawn(cmd)
    }

    /// Runs `cmd` and reads the URL from its first line.
    fn spawn(mut cmd: Command) -> Result<Viewer, String> {
        let abtf = PathBuf::from(cmd.get_program());
        let mut child = cmd
            .stdin(Stdio::null())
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
        self.interrupt()
    }

    fn interrupt(&mut self) -> Result<(), String> {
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

/// Which pixels of the browser's picture are compared, with what.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Region {
    /// Every pixel, against the CPU's picture.
    Whole,
    /// Inside the sphere's disc.
    Disc,
    /// Every pixel against the CPU's picture halved in width (pairs averaged in linear).
    HalfWidth,
    /// The left or right half of the picture only.
    Left,
    Right,
}

/// The least PSNR a shot must reach, or (a wrong reference) how much worse than `of` it must be.
#[derive(Clone, Debug)]
enum Bound {
    Least(f64),
    WorseThan(String),
}

/// One picture the browser draws and the CPU's to compare it with.
struct Shot {
    name: String,
    browser: PathBuf,
    cpu: PathBuf,
    region: Region,
    bound: Bound,
}

/// One page load in the browser (a job of view-check.js) and what the page must report.
struct Job {
    url: String,
    out: PathBuf,
    /// The upload path the page must have taken for each file ("nodes", "blocks", "pca").
    paths: Vec<&'static str>,
    /// The whole page rather than the canvas.
    page: bool,
    /// `url` is `abtf simulate --view`'s live page: the preview it links to is drawn.
    live: bool,
}

/// What `abtf render` is asked for one CPU picture.
fn render(abtf: &Path, material: &Path, out: &Path, args: &[&str]) -> Result<(), String> {
    let mut cmd = Command::new(abtf);
    cmd.args(["--quiet", "render"])
        .arg(material)
        .args(args)
        .arg("--out")
        .arg(out);
    status(&mut cmd)
}

/// A `convert` of `from` to `representation`.
fn convert(abtf: &Path, from: &Path, to: &Path, representation: &str) -> Result<(), String> {
    status(
        Command::new(abtf)
            .args(["--quiet", "convert"])
            .arg(from)
            .arg(to)
            .args(["--representation", representation]),
    )
}

/// One file checked on the plane: its label, the file, the upload path the page must take, the modes
/// and the bound.
struct Plain<'a> {
    label: &'a str,
    material: &'a Path,
    path: &'static str,
    modes: &'a [&'a str],
    bound: f64,
}

/// The pages and pictures of one file on the plane, one pixel a texel: every light and mode, the
/// mirror image for bilinear.
fn plane_shots(
    abtf: &Path,
    base: &Path,
    plain: &Plain,
    url: &str,
    jobs: &mut Vec<Job>,
    shots: &mut Vec<Shot>,
) -> Result<(), String> {
    let &Plain {
        label,
        material,
        path,
        modes,
        bound,
    } = plain;
    let width = texels_across(material)?;
    for (theta, phi) in LIGHTS {
        for &mode in modes {
            let name = format!("{label}-{mode}-{theta}-{phi}");
            let cpu = base.join(format!("cpu-{name}.png"));
            render(
                abtf,
                material,
                &cpu,
                &[
                    "--light",
                    &format!("{theta},{phi}"),
                    "--mode",
                    mode,
                    "--size",
                    &width,
                ],
            )?;
            let (w, h) = crate::gltf::read_rgb(&cpu)?.dimensions();
            let mut lights = vec![(phi, Bound::Least(bound))];
            if phi % 180 != 0 && mode == "bilinear" {
                lights.push((-phi, Bound::WorseThan(name.clone())));
            }
            for (p, bound) in lights {
                let browser = base.join(format!("chromium-{label}-{mode}-{theta}-{p}.png"));
                jobs.push(Job {
                    url: format!("{url}?theta={theta}&phi={p}&mode={mode}&size={w}x{h}"),
                    out: browser.clone(),
                    paths: vec![path],
                    page: false,
                    live: false,
                });
                let name = match bound {
                    Bound::Least(_) => name.clone(),
                    Bound::WorseThan(_) => format!("{name}, lit from the mirror image"),
                };
                shots.push(Shot {
                    name,
                    browser,
                    cpu: cpu.clone(),
                    region: Region::Whole,
                    bound,
                });
            }
        }
    }
    Ok(())
}

/// One file on the plane under its own `abtf view` ([`plane_shots`], then the drag: [`dragged`]),
/// with the jobs and shots `more` adds for the same server (its URL).
fn plane_check(
    root: &Path,
    abtf: &Path,
    base: &Path,
    p: &Plain,
    more: impl FnOnce(&str, &mut Vec<Job>, &mut Vec<Shot>) -> Result<(), String>,
) -> Result<(), String> {
    let viewer = Viewer::start(abtf, &[p.material])?;
    let (mut jobs, mut shots) = (Vec::new(), Vec::new());
    plane_shots(abtf, base, p, &viewer.url, &mut jobs, &mut shots)?;
    more(&viewer.url, &mut jobs, &mut shots)?;
    let report = browse(root, base, p.label, &jobs)?;
    shots.extend(dragged(abtf, base, p, &report, &jobs[0])?);
    judge(&shots)?;
    viewer.stop()
}

/// Runs view-check.js on `jobs`; its JSON line (per job: the files' paths, the difference figures).
fn browse(
    root: &Path,
    base: &Path,
    label: &str,
    jobs: &[Job],
) -> Result<serde_json::Value, String> {
    let node_dir = crate::gltf::validator(root)?;
    let chromium = crate::gltf::chromium()?;
    let list: Vec<serde_json::Value> = jobs
        .iter()
        .map(|j| {
            serde_json::json!({
                "url": j.url,
                "out": j.out.to_string_lossy(),
                "page": j.page,
                "live": j.live,
            })
        })
        .collect();
    let jobs_path = base.join(format!("jobs-{label}.json"));
    std::fs::write(&jobs_path, serde_json::to_vec_pretty(&list).expect("JSON"))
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
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .ok_or_else(|| format!("view-check.js printed no JSON: {stdout}"))?;
    let report: serde_json::Value =
        serde_json::from_str(line).map_err(|e| format!("view-check.js's JSON: {e}"))?;
    let results = report["results"].as_array().cloned().unwrap_or_default();
    for (job, result) in jobs.iter().zip(&results) {
        let got: Vec<&str> = result["files"]
            .as_array()
            .map(|fs| fs.iter().filter_map(|f| f["path"].as_str()).collect())
            .unwrap_or_default();
        if got != job.paths {
            return Err(format!(
                "{}: the page uploaded its files as {got:?}, not {:?}",
                job.url, job.paths
            ));
        }
    }
    if results.len() != jobs.len() {
        return Err(format!(
            "view-check.js answered {} of {} jobs",
            results.len(),
            jobs.len()
        ));
    }
    Ok(report)
}

/// The width of `material`'s mip 0 in texels, as `--size` (one pixel a texel).
fn texels_across(material: &Path) -> Result<String, String> {
    abtf::MaterialFile::open(material)
        .map(|f| f.width().to_string())
        .map_err(|e| format!("cannot open {}: {e}", material.display()))
}

/// `image` halved in width: each pair of pixels averaged in linear light, encoded again.
fn half_width(image: &image::RgbImage) -> image::RgbImage {
    let (w, h) = image.dimensions();
    image::RgbImage::from_fn(w / 2, h, |x, y| {
        let (a, b) = (image.get_pixel(2 * x, y), image.get_pixel(2 * x + 1, y));
        image::Rgb(std::array::from_fn(|c| {
            let lin = |v: u8| abtf::texel::srgb_to_linear(f32::from(v) / 255.0);
            let m = 0.5 * (lin(a[c]) + lin(b[c]));
            (abtf::texel::linear_to_srgb(m) * 255.0 + 0.5) as u8
        }))
    })
}

/// Compares every shot (module docs), printing each figure.
fn judge(shots: &[Shot]) -> Result<(), String> {
    let mut straight = std::collections::HashMap::new();
    for shot in shots {
        let cpu = crate::gltf::read_rgb(&shot.cpu)?;
        let browser = crate::gltf::read_rgb(&shot.browser)?;
        let (w, _) = browser.dimensions();
        let p = match shot.region {
            Region::Whole => crate::gltf::psnr(&cpu, &browser)?,
            Region::Disc => crate::gltf::psnr_disc(&cpu, &browser)?,
            Region::HalfWidth => crate::gltf::psnr(&half_width(&cpu), &browser)?,
            Region::Left => crate::gltf::psnr_in(&cpu, &browser, |x, _| x < w / 2)?,
            Region::Right => crate::gltf::psnr_in(&cpu, &browser, |x, _| x >= w / 2)?,
        };
        match &shot.bound {
            Bound::Least(least) => {
                println!(
                    "xtask view-check: abtf view in Chromium against abtf render, {}: {p:.1} dB",
                    shot.name
                );
                if p < *least {
                    return Err(format!(
                        "abtf view in Chromium and abtf render disagree for {}: {p:.1} dB < \
                         {least} dB ({})",
                        shot.name,
                        shot.browser.display()
                    ));
                }
                straight.insert(shot.name.clone(), p);
            }
            Bound::WorseThan(of) => {
                let q = straight[of];
                println!("xtask view-check:   {}: {p:.1} dB", shot.name);
                if p > q - MIRROR_MARGIN_DB {
                    return Err(format!(
                        "{} agrees with abtf render as well ({p:.1} dB against {q:.1} dB): the \
                         check does not see conventions",
                        shot.name
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The check (module docs). `abtf`: the built command line (the test command's); `screenshot`: where
/// to write the picture of the whole page too.
pub fn run(root: &Path, abtf: &Path, screenshot: Option<&Path>) -> Result<(), String> {
    let base = crate::unity::target_dir(root).join("view-check");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).map_err(|e| format!("cannot create {}: {e}", base.display()))?;
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let (frames, srgb) = crate::gltf::synthesized(abtf, &base, "srgb", "6", "8")?;
    let f16 = base.join("f16.abtf");
    convert(abtf, &srgb, &f16, "rgba16f")?;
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
    let pca = base.join("pca8.abtf");
    convert(abtf, &srgb, &pca, "pca8-f16")?;
    // More basis functions than the page's default PCA variant holds: the wide one.
    let pca24 = base.join("pca24.abtf");
    convert(abtf, &srgb, &pca24, "pca24-f16")?;
    let pca4 = base.join("pca4-u8.abtf");
    convert(abtf, &srgb, &pca4, "pca4-u8")?;
    let bc7 = base.join("bc7-srgb.abtf");
    convert(abtf, &srgb, &bc7, "bc7-srgb")?;
    let bc6h = base.join("bc6h.abtf");
    convert(abtf, &f16, &bc6h, "bc6h")?;

    // One file at a time on the plane.
    let plain = |label, material, path, modes, bound| Plain {
        label,
        material,
        path,
        modes,
        bound,
    };
    for p in [
        plain("rgba8-srgb", &srgb, "nodes", &MODES, VIEW_PSNR_DB),
        plain("rgba16f", &f16, "nodes", &MODES, VIEW_PSNR_DB),
        plain("rgba16f-mips", &mips, "nodes", &MODES[..2], VIEW_PSNR_DB),
        plain("pca8-f16", &pca, "pca", &MODES[..2], PCA_PSNR_DB),
        plain("pca24-f16", &pca24, "pca", &MODES[..2], PCA_PSNR_DB),
        plain("bc7-srgb", &bc7, "blocks", &MODES[..2], VIEW_PSNR_DB),
        plain("bc6h", &bc6h, "blocks", &MODES[..2], VIEW_PSNR_DB),
    ] {
        plane_check(root, abtf, &base, &p, |url, jobs, shots| {
            if p.label == "rgba16f" {
                camera_and_sphere(abtf, &base, p.material, url, jobs, shots)?;
            }
            Ok(())
        })?;
    }
    layouts(root, abtf, &base, &srgb)?;
    two_files(root, abtf, &base, &srgb, &pca4)?;
    live(root, abtf, &base)?;
    page_picture(root, abtf, &base, screenshot)
}

/// The first page after the light was dragged on its disc (view-check.js): it must have changed,
/// and agree with `abtf render` under the light the page reports (the first job's mode).
fn dragged(
    abtf: &Path,
    base: &Path,
    p: &Plain,
    report: &serde_json::Value,
    first: &Job,
) -> Result<Vec<Shot>, String> {
    let d = &report["results"][0]["dragged"];
    let (Some(theta), Some(phi), Some(out)) =
        (d["theta"].as_f64(), d["phi"].as_f64(), d["out"].as_str())
    else {
        return Err(format!("view-check.js reported no dragged light: {d}"));
    };
    let browser = PathBuf::from(out);
    let before = crate::gltf::psnr(
        &crate::gltf::read_rgb(&first.out)?,
        &crate::gltf::read_rgb(&browser)?,
    )?;
    println!(
        "xtask view-check: {}: the light dragged to θ {theta:.3}° φ {phi:.3}°; before and after: {before:.1} dB",
        p.label
    );
    if before > 40.0 {
        return Err(format!(
            "{}: dragging the light did not change the picture ({before:.1} dB)",
            p.label
        ));
    }
    let cpu = base.join(format!("cpu-{}-dragged.png", p.label));
    let width = texels_across(p.material)?;
    render(
        abtf,
        p.material,
        &cpu,
        &[
            "--light",
            &format!("{theta},{phi}"),
            "--mode",
            p.modes[0],
            "--size",
            &width,
        ],
    )?;
    Ok(vec![Shot {
        name: format!("{}, after the drag", p.label),
        browser,
        cpu,
        region: Region::Whole,
        bound: Bound::Least(p.bound),
    }])
}

/// The moved camera and the sphere, for an RGBA16F file without mips (module docs).
fn camera_and_sphere(
    abtf: &Path,
    base: &Path,
    material: &Path,
    url: &str,
    jobs: &mut Vec<Job>,
    shots: &mut Vec<Shot>,
) -> Result<(), String> {
    let (theta, phi) = (40, 135);
    let light = format!("{theta},{phi}");
    // The camera at θ 60° toward +u: the plane's image is half as wide; its pixels each cover two
    // texels side by side, which the CPU's picture averages.
    let oblique = base.join("cpu-view-60-0.png");
    render(
        abtf,
        material,
        &oblique,
        &["--light", &light, "--view", "60,0", "--size", "64"],
    )?;
    let straight = base.join("cpu-view-0-0.png");
    render(
        abtf,
        material,
        &straight,
        &["--light", &light, "--size", "64"],
    )?;
    let (w, h) = crate::gltf::read_rgb(&oblique)?.dimensions();
    let browser = base.join("chromium-view-60-0.png");
    jobs.push(Job {
        url: format!(
            "{url}?theta={theta}&phi={phi}&cam_theta=60&cam_phi=0&size={}x{h}",
            w / 2
        ),
        out: browser.clone(),
        paths: vec!["nodes"],
        page: false,
        live: false,
    });
    let name = "the camera at θ 60°, against abtf render --view 60,0".to_owned();
    shots.push(Shot {
        name: name.clone(),
        browser: browser.clone(),
        cpu: oblique,
        region: Region::HalfWidth,
        bound: Bound::Least(OBLIQUE_PSNR_DB),
    });
    shots.push(Shot {
        name: "the camera at θ 60°, against the straight view (no fall-off)".into(),
        browser,
        cpu: straight,
        region: Region::HalfWidth,
        bound: Bound::WorseThan(name),
    });
    let sphere = base.join("cpu-sphere.png");
    render(
        abtf,
        material,
        &sphere,
        &["--light", &light, "--shape", "sphere", "--size", "160"],
    )?;
    let browser = base.join("chromium-sphere.png");
    jobs.push(Job {
        url: format!("{url}?theta={theta}&phi={phi}&mesh=sphere&size=160x160"),
        out: browser.clone(),
        paths: vec!["nodes"],
        page: false,
        live: false,
    });
    shots.push(Shot {
        name: "the sphere, inside its disc".into(),
        browser,
        cpu: sphere,
        region: Region::Disc,
        bound: Bound::Least(SPHERE_PSNR_DB),
    });
    Ok(())
}

/// The surface layouts of shaders/abtf_tiling.hlsl against `abtf render --tiles N [--stochastic]
/// --seed S`: a Wang atlas (`abtf tile --method wang` of `srgb`) laid out without repeats, and
/// stochastic hex tiling of `srgb`; the same page against the CPU's picture of another seed must
/// compare far worse (the seed reaches the shader).
fn layouts(root: &Path, abtf: &Path, base: &Path, srgb: &Path) -> Result<(), String> {
    let wang = base.join("wang.abtf");
    status(
        Command::new(abtf)
            .args(["--quiet", "tile"])
            .arg(srgb)
            .arg("--out")
            .arg(&wang)
            .args(["--method", "wang"]),
    )?;
    let cases: [(&str, &Path, &str, &[&str]); 2] = [
        ("wang", &wang, "wang", &["--tiles", "3"]),
        (
            "stochastic",
            srgb,
            "stochastic",
            &["--tiles", "2", "--stochastic"],
        ),
    ];
    let (theta, phi) = (33, 50);
    for (label, material, layout, args) in cases {
        let width = texels_across(material)?;
        let mut shots = Vec::new();
        let cpu_at = |seed: u32| -> Result<PathBuf, String> {
            let cpu = base.join(format!("cpu-{label}-{seed}.png"));
            let mut a = vec![
                "--light".to_owned(),
                format!("{theta},{phi}"),
                "--size".into(),
                width.clone(),
            ];
            a.extend(args.iter().map(|s| s.to_string()));
            a.extend(["--seed".to_owned(), seed.to_string()]);
            let a: Vec<&str> = a.iter().map(String::as_str).collect();
            render(abtf, material, &cpu, &a)?;
            Ok(cpu)
        };
        let (cpu, other) = (cpu_at(7)?, cpu_at(8)?);
        let (w, h) = crate::gltf::read_rgb(&cpu)?.dimensions();
        let tiles = args[1];
        let viewer = Viewer::start(abtf, &[material])?;
        let browser = base.join(format!("chromium-{label}.png"));
        let job = Job {
            url: format!(
                "{}?theta={theta}&phi={phi}&layout={layout}&tiles={tiles}&seed=7&size={w}x{h}",
                viewer.url
            ),
            out: browser.clone(),
            paths: vec!["nodes"],
            page: false,
            live: false,
        };
        browse(root, base, label, &[job])?;
        viewer.stop()?;
        let name = format!("the {label} layout, {tiles} × {tiles} tiles, seed 7");
        shots.push(Shot {
            name: name.clone(),
            browser: browser.clone(),
            cpu,
            region: Region::Whole,
            bound: Bound::Least(VIEW_PSNR_DB),
        });
        shots.push(Shot {
            name: format!("the {label} layout against the CPU's seed 8"),
            browser,
            cpu: other,
            region: Region::Whole,
            bound: Bound::WorseThan(name),
        });
        judge(&shots)?;
    }
    Ok(())
}

/// Two files: the difference view against `abtf diff`, the split view against each file's render.
fn two_files(root: &Path, abtf: &Path, base: &Path, a: &Path, b: &Path) -> Result<(), String> {
    // A node of the synthesized grid (rings 7.5° + 15° k, azimuths 45° j), nearest: each file's own
    // texels there, what abtf diff compares.
    let (theta, phi) = (37.5, 90.0);
    let out = Command::new(abtf)
        .args(["--quiet", "diff"])
        .arg(a)
        .arg(b)
        .arg("--json")
        .output()
        .map_err(|e| format!("cannot run abtf diff: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "abtf diff failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let report: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("abtf diff --json: {e}"))?;
    let node = report["nodes"]
        .as_array()
        .and_then(|ns| {
            ns.iter().find(|n| {
                n["theta_deg"].as_f64() == Some(theta) && n["phi_deg"].as_f64() == Some(phi)
            })
        })
        .ok_or_else(|| format!("abtf diff --json has no node at θ {theta}° φ {phi}°"))?;
    let (want_psnr, want_max) = (
        node["psnr_db"].as_f64().unwrap_or(f64::NAN),
        node["max_abs"].as_f64().unwrap_or(f64::NAN),
    );
    let cpu_a = base.join("cpu-two-a.png");
    let cpu_b = base.join("cpu-two-b.png");
    let light = format!("{theta},{phi}");
    for (m, cpu) in [(a, &cpu_a), (b, &cpu_b)] {
        render(
            abtf,
            m,
            cpu,
            &["--light", &light, "--mode", "nearest", "--size", "64"],
        )?;
    }
    let (w, h) = crate::gltf::read_rgb(&cpu_a)?.dimensions();
    let viewer = Viewer::start(abtf, &[a, b])?;
    let query = format!("theta={theta}&phi={phi}&mode=nearest&size={w}x{h}");
    let difference = base.join("chromium-difference.png");
    let split = base.join("chromium-split.png");
    let jobs = [
        Job {
            url: format!("{}?{query}&compare=difference", viewer.url),
            out: difference,
            paths: vec!["nodes", "pca"],
            page: false,
            live: false,
        },
        Job {
            url: format!("{}?{query}&compare=split&split=0.5", viewer.url),
            out: split.clone(),
            paths: vec!["nodes", "pca"],
            page: false,
            live: false,
        },
    ];
    let report = browse(root, base, "two", &jobs)?;
    viewer.stop()?;
    let got = &report["results"][0]["difference"];
    let (psnr, max) = (
        got["psnr_db"].as_f64().unwrap_or(f64::NAN),
        got["max_abs"].as_f64().unwrap_or(f64::NAN),
    );
    println!(
        "xtask view-check: the difference view at θ {theta}° φ {phi}°: PSNR {psnr:.3} dB, max |Δ| \
         {max:.5}; abtf diff at that node: {want_psnr:.3} dB, {want_max:.5}"
    );
    if !((psnr - want_psnr).abs() <= DIFF_PSNR_TOLERANCE_DB
        && (max - want_max).abs() <= DIFF_MAX_TOLERANCE * want_max)
    {
        return Err(format!(
            "the difference view says PSNR {psnr:.3} dB, max |Δ| {max:.5} at θ {theta}° φ {phi}°, \
             abtf diff {want_psnr:.3} dB, {want_max:.5} (tolerance {DIFF_PSNR_TOLERANCE_DB} dB, \
             {:.0} %)",
            DIFF_MAX_TOLERANCE * 100.0
        ));
    }
    judge(&[
        Shot {
            name: "the split view's left half (file A)".into(),
            browser: split.clone(),
            cpu: cpu_a,
            region: Region::Left,
            bound: Bound::Least(VIEW_PSNR_DB),
        },
        Shot {
            name: "the split view's right half (file B, a PCA)".into(),
            browser: split,
            cpu: cpu_b,
            region: Region::Right,
            bound: Bound::Least(PCA_PSNR_DB),
        },
    ])
}

/// `abtf simulate --view` (issue 28's item 5): the live page in Chromium once the scan is complete —
/// its state, rotations and contact sheet — and the preview it links to drawn by abtf view's page;
/// then Ctrl-C must stop the command with exit 0; and the session — the demo's effects, in small —
/// processed as `cargo xtask demo` processes it must relight in the page as `abtf render` draws it
/// (every light and mode, the drag).
fn live(root: &Path, abtf: &Path, base: &Path) -> Result<(), String> {
    let session = base.join("live-session");
    let mut viewer = Viewer::live(abtf, &session)?;
    let out = base.join("chromium-live-preview.png");
    let report = browse(
        root,
        base,
        "live",
        &[Job {
            url: viewer.url.clone(),
            out: out.clone(),
            paths: vec!["nodes"],
            page: false,
            live: true,
        }],
    )?;
    viewer.interrupt()?;
    let live = &report["results"][0]["live"];
    let (state, rotations) = (
        live["state"].as_str().unwrap_or_default(),
        live["rotations"].as_str().unwrap_or_default(),
    );
    let sheet = (
        live["sheet"][0].as_u64().unwrap_or(0),
        live["sheet"][1].as_u64().unwrap_or(0),
    );
    println!(
        "xtask view-check: abtf simulate --view in Chromium: `{state}`, `{rotations}`, its contact \
         sheet {} × {}, the preview drawn",
        sheet.0, sheet.1
    );
    // Every frame journaled: 5 LEDs × 4 rotations and the reference frames the scan adds.
    let counts: Vec<u64> = state
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|n| n.parse().ok())
        .collect();
    let complete = state.starts_with("complete")
        && matches!(counts[..], [done, of] if done == of && done >= 20);
    if !complete || !rotations.contains("4 / 4") || sheet.0 < 100 {
        return Err(format!(
            "abtf simulate --view's live page says `{state}`, `{rotations}`, sheet {sheet:?}: not \
             the complete 5 LEDs × 4 rotations"
        ));
    }
    // The preview is drawn (not the background alone): its pixels vary.
    let picture = crate::gltf::read_rgb(&out)?;
    let lum: Vec<f64> = picture.pixels().map(|p| f64::from(p[1])).collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let var = lum.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / lum.len() as f64;
    if var < 4.0 {
        return Err(format!(
            "abtf simulate --view's preview draws a flat picture (mean {mean:.1}, variance \
             {var:.2}): {}",
            out.display()
        ));
    }
    // The session is the demo's in small: processed as the demo processes it, the material must
    // relight in the browser as `abtf render` draws it.
    let material = base.join("live-processed.abtf");
    status(
        Command::new(abtf)
            .args(["--quiet", "process"])
            .arg(&session)
            .arg("--out")
            .arg(&material)
            .args(["--mips", "--compress", "lz4"]),
    )?;
    let p = Plain {
        label: "simulated-processed",
        material: &material,
        path: "nodes",
        modes: &MODES,
        bound: VIEW_PSNR_DB,
    };
    plane_check(root, abtf, base, &p, |_, _, _| Ok(()))
}

/// The whole page — a 128² synthesized sample on the sphere — as target/view-check/page.png, and
/// copied to `out` when given (the README's picture).
fn page_picture(root: &Path, abtf: &Path, base: &Path, out: Option<&Path>) -> Result<(), String> {
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let frames = base.join("page-frames");
    let material = base.join("page-sample.abtf");
    status(Command::new(abtf).args([
        "--quiet",
        "synthesize",
        "--out",
        &s(&frames),
        "--size",
        "128",
    ]))?;
    status(Command::new(abtf).args([
        "--quiet",
        "assemble",
        "--manifest",
        &s(&frames.join("frames.csv")),
        "--out",
        &s(&material),
        "--mips",
    ]))?;
    let viewer = Viewer::start(abtf, &[&material])?;
    let shot = base.join("page.png");
    browse(
        root,
        base,
        "page",
        &[Job {
            url: format!(
                "{}?theta=35&phi=120&mesh=sphere&cam_theta=15&cam_phi=270",
                viewer.url
            ),
            out: shot.clone(),
            paths: vec!["nodes"],
            page: true,
            live: false,
        }],
    )?;
    viewer.stop()?;
    let dims = crate::gltf::read_rgb(&shot)?.dimensions();
    if dims != (1200, 800) {
        return Err(format!(
            "the page's picture is {dims:?}, not the 1200 × 800 viewport"
        ));
    }
    if let Some(out) = out {
        std::fs::copy(&shot, out).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
        println!("xtask view-check: wrote {}", out.display());
    }
    Ok(())
}

/// `cargo xtask view-check [--screenshot FILE] [--material FILE]…` on its own: builds the command
/// line (the workspace's test build, target/debug/abtf, as `cargo xtask gltf` does), then [`run`], and checks
/// each `--material` on the plane as it is (one pixel a texel, every light and mode, the drag) —
/// e.g. the demo's `target/demo/material.abtf`.
pub fn check(root: &Path, args: &[String]) -> Result<(), String> {
    let (mut screenshot, mut materials) = (None, Vec::new());
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        match (flag.as_str(), it.next()) {
            ("--screenshot", Some(f)) => screenshot = Some(PathBuf::from(f)),
            ("--material", Some(f)) => materials.push(PathBuf::from(f)),
            _ => {
                return Err(
                    "view-check takes --screenshot FILE and --material FILE (any number)".into(),
                )
            }
        }
    }
    // The workspace's test build (abtf with `registration`, which `simulate --view` needs), as the
    // test command makes it.
    status(
        crate::run::cargo()
            .current_dir(root)
            .args(["test", "--workspace", "--no-run"])
            .args(crate::run::WORKSPACE_FEATURES),
    )?;
    let abtf = crate::unity::target_dir(root).join("debug/abtf");
    run(root, &abtf, screenshot.as_deref())?;
    let base = crate::unity::target_dir(root).join("view-check");
    for (i, material) in materials.iter().enumerate() {
        let label = format!("material-{i}");
        let f = abtf::MaterialFile::open(material)
            .map_err(|e| format!("cannot open {}: {e}", material.display()))?;
        let path = if f.pca().is_some() {
            "pca"
        } else if f.block_format().is_some() && f.width() % 4 == 0 && f.height() % 4 == 0 {
            "blocks"
        } else {
            "nodes"
        };
        let bound = if path == "pca" {
            PCA_PSNR_DB
        } else {
            VIEW_PSNR_DB
        };
        let p = Plain {
            label: &label,
            material,
            path,
            // A PCA's Catmull-Rom is drawn bilinear (as Unity does): not the CPU's.
            modes: if path == "pca" { &MODES[..2] } else { &MODES },
            bound,
        };
        println!("xtask view-check: {label} is {}", material.display());
        plane_check(root, &abtf, &base, &p, |_, _, _| Ok(()))?;
    }
    Ok(())
}
