//! Section 7 of the report: the rig's geometry on samples with relief (issue 13). The `abtf` command
//! line end to end — `simulate` over the rig emulator, `calibrate`, `process`, `diff` — on photographs
//! (capture/tests/photos) with relief, each result against the simulator's truth (truth.json: the
//! emulator's true centre and angles; truth.abtf: the aligned, noise-free material).

use glam::{DAffine2, DMat2, DVec2};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One processed session.
pub struct Row {
    pub photo: &'static str,
    pub rotations: u32,
    pub offset: (i32, i32),
    /// How the frames were placed.
    pub geometry: &'static str,
    /// True error over the ROI, pixels: RMS and worst over the rotations.
    pub rms_px: f64,
    pub max_px: f64,
    /// What `process` reported (infinite: unbounded).
    pub uncertainty_px: f64,
    pub warned: bool,
    /// Against truth.abtf, dB.
    pub psnr_db: f64,
    /// The ROI's width the file states, and the true one (the simulated camera's mm per pixel ×
    /// the ROI's pixels), millimetres.
    pub width_mm: (f64, f64),
}

/// The sizes of a run.
struct Schedule {
    size: u32,
    leds: u32,
    cases: Vec<(&'static str, u32, (i32, i32))>,
}

fn schedule(quick: bool) -> Schedule {
    if quick {
        Schedule {
            size: 128,
            leds: 4,
            cases: vec![("gravel.png", 4, (5, -3))],
        }
    } else {
        Schedule {
            size: 320,
            leds: 20,
            cases: vec![("gravel.png", 12, (11, -7)), ("coffee.png", 24, (25, -18))],
        }
    }
}

/// The `abtf` binary with registration, built the way this run is (the tests' debug build for
/// `--quick`, which the test command has just made; release otherwise).
pub(super) fn abtf(root: &Path, quick: bool) -> Result<PathBuf, String> {
    let mut cmd = crate::run::cargo();
    cmd.current_dir(root);
    if quick {
        // The workspace's test build holds target/debug/abtf with every feature (a no-op after the
        // test command's own; `cargo build -p abtf-cli` would resolve features anew).
        cmd.args(["test", "--workspace", "--no-run", "--quiet"])
            .args(crate::run::WORKSPACE_FEATURES);
    } else {
        cmd.args([
            "build",
            "--release",
            "--quiet",
            "--bin",
            "abtf",
            "-p",
            "abtf-cli",
            "--features",
            "registration",
        ]);
    }
    crate::run::status(&mut cmd)?;
    Ok(crate::unity::target_dir(root)
        .join(if quick { "debug" } else { "release" })
        .join("abtf"))
}

/// Runs `abtf ARGS`; an error has its stderr.
pub(super) fn run_output(bin: &Path, args: &[&str]) -> Result<std::process::Output, String> {
    let out = Command::new(bin)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
    if !out.status.success() {
        return Err(format!(
            "abtf {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(out)
}

/// `abtf ARGS`' stderr (its warnings).
fn run(bin: &Path, args: &[&str]) -> Result<String, String> {
    run_output(bin, args).map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
}

/// A 2 × 3 affine map of image points (OpenCV coordinates: pixel centres at integers), glam's. The
/// report restates the few lines of `abtf_capture::register` it needs because xtask links
/// abtf-capture without its OpenCV feature (the transforms come from the file's metadata, the truth
/// from truth.json).
fn affine(rows: [[f64; 3]; 2]) -> DAffine2 {
    let [r0, r1] = rows;
    DAffine2::from_mat2_translation(
        DMat2::from_rows(DVec2::new(r0[0], r0[1]), DVec2::new(r1[0], r1[1])),
        DVec2::new(r0[2], r1[2]),
    )
}

/// A 2 × 2 determinant that keeps less than this fraction of its two products has lost itself to
/// rounding (the rule of `abtf_capture::register::Transform::inverse`).
const SINGULAR_CANCELLATION: f64 = 1e-10;

/// The inverse map, or why there is none: an entry not finite, a zero determinant or one lost to
/// rounding, an inverse that overflows.
fn invert(m: &DAffine2) -> Result<DAffine2, String> {
    let no_inverse = |why: String| {
        let rows = [0, 1].map(|r| {
            let l = m.matrix2.row(r);
            [l.x, l.y, m.translation[r]]
        });
        format!("the transform {rows:?} has no inverse: {why}")
    };
    if !m.is_finite() {
        return Err(no_inverse("an entry is not finite".into()));
    }
    let (a, b) = (m.matrix2.x_axis, m.matrix2.y_axis);
    let det = m.matrix2.determinant();
    if det == 0.0 {
        return Err(no_inverse("it is singular (determinant 0)".into()));
    }
    if det.abs() < SINGULAR_CANCELLATION * ((a.x * b.y).abs() + (a.y * b.x).abs()) {
        return Err(no_inverse(format!(
            "it is numerically singular (determinant {det:e})"
        )));
    }
    let inv = m.inverse();
    if !inv.is_finite() {
        return Err(no_inverse(format!(
            "its inverse overflows (determinant {det:e})"
        )));
    }
    Ok(inv)
}

/// The true map of a frame taken with the table at `deg` back to 0°: a turn by −deg about the centre
/// (rig convention, pixel corners at integers), counter-clockwise seen from above (SESSION.md).
fn true_turn(deg: f64, centre: (f64, f64)) -> DAffine2 {
    let (s, c) = (-deg).to_radians().sin_cos();
    let (cx, cy) = (centre.0 - 0.5, centre.1 - 0.5);
    affine([[c, s, cx - c * cx - s * cy], [-s, c, cy + s * cx - c * cy]])
}

/// RMS over the ROI of the distance between where `est` and `truth` say a 0°-frame pixel comes from.
fn error_px(est: &DAffine2, truth: &DAffine2, roi: [u32; 4]) -> Result<f64, String> {
    let (a, b) = (invert(est)?, invert(truth)?);
    let [x0, y0, w, h] = roi;
    let (mut sq, mut n) = (0.0, 0.0);
    for y in (y0..y0 + h).step_by(2) {
        for x in (x0..x0 + w).step_by(2) {
            let p = DVec2::new(x as f64, y as f64);
            sq += a
                .transform_point2(p)
                .distance_squared(b.transform_point2(p));
            n += 1.0;
        }
    }
    Ok((sq / n).sqrt())
}

fn json(path: &Path) -> Result<serde_json::Value, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The processed file `out` against the session's truth.
/// RMS and worst true error (px), reported uncertainty (px), PSNR against the truth (dB), and the
/// stored and true ROI widths (mm).
type Score = (f64, f64, f64, f64, (f64, f64));

fn score(session: &Path, out: &Path) -> Result<Score, String> {
    let truth = json(&session.join("truth.json"))?;
    let num = |v: &serde_json::Value| {
        v.as_f64()
            .ok_or_else(|| format!("truth.json: {v} is not a number"))
    };
    let centre = (num(&truth["centre_px"][0])?, num(&truth["centre_px"][1])?);
    let r = &truth["roi"];
    let field = |k: &str| r[k].as_u64().map(|v| v as u32).ok_or("truth.json: bad roi");
    let roi = [field("x")?, field("y")?, field("width")?, field("height")?];
    let file = abtf::MaterialFile::open(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let reg = &file.metadata().extra["capture"]["registration"];
    let rotations = reg["rotations"]
        .as_array()
        .ok_or("the file has no registration metadata")?;
    let truths = truth["rotations"]
        .as_array()
        .ok_or("truth.json has no rotations")?;
    let mut errors = Vec::new();
    for (rot, t) in rotations.iter().zip(truths) {
        let m = &rot["transform"];
        let mut est = [[0.0; 3]; 2];
        for (i, row) in est.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = num(&m[i][j])?;
            }
        }
        errors.push(error_px(
            &affine(est),
            &true_turn(num(&t["true_deg"])?, centre),
            roi,
        )?);
    }
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt();
    let max = errors.iter().copied().fold(0.0, f64::max);
    let uncertainty = reg["uncertainty_px"].as_f64().unwrap_or(f64::INFINITY);
    let psnr = abtf_cli::diff::diff(out, &session.join("truth.abtf"), None, true)
        .map_err(|e| e.to_string())?
        .psnr_db;
    let width = (
        file.metadata().size_mm[0],
        num(&truth["mm_per_px"])? * roi[2] as f64,
    );
    Ok((rms, max, uncertainty, psnr, width))
}

/// Runs every case; an error says which command failed.
pub fn measure(root: &Path, tmp: &Path, quick: bool) -> Result<Vec<Row>, String> {
    let bin = abtf(root, quick)?;
    let p = schedule(quick);
    let photos = root.join("capture/tests/photos");
    let mut rows = Vec::new();
    for &(photo, rotations, offset) in &p.cases {
        eprintln!("report: geometry on {photo} with relief, {rotations} rotations");
        let dir = tmp.join(format!("geometry-{photo}-{rotations}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let (size, leds, rot) = (
            p.size.to_string(),
            p.leds.to_string(),
            rotations.to_string(),
        );
        let off = format!("{},{}", offset.0, offset.1);
        let image = photos.join(photo);
        let image = image.to_string_lossy().into_owned();
        let simulate = |session: &Path, extra: &[&str]| -> Result<(), String> {
            let s = session.to_string_lossy().into_owned();
            let mut args = vec![
                "simulate",
                "--quiet",
                "--session",
                &s,
                "--size",
                &size,
                "--leds",
                &leds,
                "--rotations",
                &rot,
                "--centre-offset",
                &off,
                "--effects",
                "noise,dark,backlash",
                "--seed",
                "3",
                "--sample",
                &image,
                "--relief",
                "4",
            ];
            args.extend(extra);
            run(&bin, &args).map(|_| ())
        };
        let process = |session: &Path, out: &Path, extra: &[&str]| -> Result<bool, String> {
            let (s, o) = (session.to_string_lossy(), out.to_string_lossy());
            let mut args = vec!["process", &*s, "--out", &*o];
            args.extend(extra);
            Ok(run(&bin, &args)?.contains("warning:"))
        };
        let mut add = |geometry: &'static str, session: &Path, out: &Path, warned: bool| {
            let (rms_px, max_px, uncertainty_px, psnr_db, width_mm) = score(session, out)?;
            rows.push(Row {
                photo,
                rotations,
                offset,
                geometry,
                rms_px,
                max_px,
                uncertainty_px,
                warned,
                psnr_db,
                width_mm,
            });
            Ok::<(), String>(())
        };
        let arc = dir.join("arc");
        simulate(&arc, &[])?;
        let out = dir.join("arc.abtf");
        let warned = process(&arc, &out, &[])?;
        add(
            "registration, arc reference LED (2.25°)",
            &arc,
            &out,
            warned,
        )?;

        let axis = dir.join("axis");
        simulate(&axis, &["--reference-light", "axis"])?;
        let out = dir.join("axis.abtf");
        let warned = process(&axis, &out, &[])?;
        add("registration, ring light on the axis", &axis, &out, warned)?;

        let target = dir.join("target");
        simulate(&target, &["--calibration-target"])?;
        let cal = dir.join("calibration.json");
        let (t, c) = (target.to_string_lossy(), cal.to_string_lossy());
        run(&bin, &["calibrate", &t, "--out", &c, "--quiet"])?;
        let out = dir.join("calibrated.abtf");
        let warned = process(&arc, &out, &["--calibration", &c])?;
        add("calibration target, arc reference LED", &arc, &out, warned)?;
    }
    Ok(rows)
}

/// The section.
pub fn write(s: &mut String, rows: &Result<Vec<Row>, String>, quick: bool) {
    use std::fmt::Write as _;
    let _ = writeln!(s, "## 7. Rig geometry on samples with relief\n");
    let p = schedule(quick);
    let _ = writeln!(
        s,
        "`abtf simulate --sample PHOTO --relief 4` (capture/tests/photos: real CC0 photographs as albedo, \
         a height field from their luminance) at {size}², {leds} LEDs, noise, dark offset and backlash; \
         `abtf process` (and `abtf calibrate` on a flat target shot with the same arguments); the error \
         is over the ROI against the emulator's true centre and angles, the PSNR against the aligned, \
         noise-free truth. Why an arc LED is biased and the uncertainty's definition: docs/capture.md, \
         \"Geometry and its uncertainty\". The width: what the file states (measured from the \
         target's scale marks with a calibration; 100 mm by default without one) against the simulated \
         camera's true scale.\n",
        size = p.size,
        leds = p.leds
    );
    match rows {
        Err(e) => {
            let _ = writeln!(s, "Not measured: {e}\n");
        }
        Ok(rows) => {
            let _ = writeln!(
                s,
                "| photo | rotations, centre offset (px) | geometry | true error RMS / max (px) | reported uncertainty (px) | PSNR vs truth | width stored / true (mm) |\n| --- | --- | --- | --- | --- | --- | --- |"
            );
            for r in rows {
                let u = if r.uncertainty_px.is_finite() {
                    format!("{:.4}", r.uncertainty_px)
                } else {
                    "unbounded".into()
                };
                let _ = writeln!(
                    s,
                    "| {} | {}, ({}, {}) | {} | {:.4} / {:.4} | {u}{}{} | {:.2} dB | {:.3} / {:.3} |",
                    r.photo,
                    r.rotations,
                    r.offset.0,
                    r.offset.1,
                    r.geometry,
                    r.rms_px,
                    r.max_px,
                    if r.uncertainty_px >= r.max_px {
                        ""
                    } else {
                        " (below the true error!)"
                    },
                    if r.warned { ", warned" } else { "" },
                    r.psnr_db,
                    r.width_mm.0,
                    r.width_mm.1
                );
            }
            let _ = writeln!(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turn_inverts_and_a_singular_or_non_finite_map_says_why_it_does_not() {
        let t = true_turn(37.0, (120.5, 80.5));
        let p = DVec2::new(31.0, -7.5);
        let back = invert(&t).unwrap().transform_point2(t.transform_point2(p));
        assert!(back.distance(p) < 1e-12, "{back}");
        let e = invert(&affine([[1.0, 2.0, 5.0], [2.0, 4.0, 7.0]])).unwrap_err();
        assert!(e.contains("singular (determinant 0)"), "{e}");
        let e = invert(&affine([[1.0, 1.0, 0.0], [1.0, 1.0 + 1e-13, 0.0]])).unwrap_err();
        assert!(e.contains("numerically singular"), "{e}");
        let e = invert(&affine([[1.0, 0.0, f64::NAN], [0.0, 1.0, 0.0]])).unwrap_err();
        assert!(e.contains("not finite"), "{e}");
        let e = invert(&affine([[1e-160, 0.0, 0.0], [0.0, 1e-160, 0.0]])).unwrap_err();
        assert!(e.contains("overflows"), "{e}");
        // The report's error: a map against itself is 0 px off, against a shifted one by the shift.
        let roi = [40, 30, 64, 48];
        assert_eq!(error_px(&t, &t, roi).unwrap(), 0.0);
        let shifted = DAffine2::from_translation(DVec2::new(0.3, -0.4)) * t;
        assert!((error_px(&shifted, &t, roi).unwrap() - 0.5).abs() < 1e-9);
        assert!(error_px(&affine([[0.0; 3]; 2]), &t, roi).is_err());
    }
}
