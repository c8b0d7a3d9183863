//! Section 8 of the report: colour through the whole chain (issue 14). The `abtf` command line end to
//! end on a simulated ColorChecker shot by a camera with a real camera's colour (`--effects
//! camera-colour,led-colour,noise`): `calibrate --model M` for each correction, `process
//! --calibration`, and every patch read back from the file through the CPU reference
//! (`abtf::Material::evaluate`, what `abtf_evaluate` and `abtf render` call); then the built-in sample,
//! shot on the same rig and never part of a fit, against its truth.

use abtf::{Interpolation, Material};
use abtf_capture::colour::chart::{self, PATCHES};
use abtf_capture::colour::delta_e::{de2000, lab_from_rec709};
use std::path::Path;

/// The corrections, in the order of the table.
const MODELS: [&str; 4] = ["none", "white-balance", "matrix-3x3", "root-polynomial-2"];

/// One correction's figures (ΔE2000 mean, max).
pub struct Row {
    pub model: &'static str,
    pub loo: (f64, f64),
    pub fitted: (f64, f64),
    /// Every patch read back from the processed target through the CPU reference.
    pub chain: (f64, f64),
    /// The built-in sample's colours (8 × 8 blocks of the LED nearest 30°, averaged over the turns):
    /// mean and 95th percentile.
    pub sample: (f64, f64),
}

/// One sensor's floor: the chart read without noise (normal incidence, one LED), root-polynomial and
/// 3 × 3 leave-one-out ΔE2000 (mean, max), under the rig's nominal LED and under D65 itself.
pub struct SensorRow {
    pub description: &'static str,
    pub default: bool,
    pub rp2_led: (f64, f64),
    pub m3_led: (f64, f64),
    pub rp2_d65: (f64, f64),
}

/// Every shipped sensor's floor, best first (library calls: no capture, no noise — what the spectra
/// allow before the rest of the chain adds its part).
pub fn sensor_floors() -> Result<Vec<SensorRow>, String> {
    use abtf_capture::colour::correction::{assess, ideal_samples, CorrectionModel};
    use abtf_capture::colour::spectral::{d65, white_led, Sensor, SpectralCamera};
    let loo = |sensor: Sensor, light: &_, model| -> Result<(f64, f64), String> {
        let (s, leds) = ideal_samples(&[SpectralCamera::new(sensor, light)], &[0.0]);
        let a = assess(&s, &leds, model)?.leave_one_out;
        Ok((a.mean_de2000, a.max_de2000))
    };
    let led = white_led(0.0);
    let mut rows = Sensor::all()
        .map(|sensor| {
            Ok(SensorRow {
                description: sensor.info().description,
                default: sensor == Sensor::default(),
                rp2_led: loo(sensor, &led, CorrectionModel::RootPolynomial2)?,
                m3_led: loo(sensor, &led, CorrectionModel::Matrix3x3)?,
                rp2_d65: loo(sensor, d65(), CorrectionModel::RootPolynomial2)?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    rows.sort_by(|a, b| a.rp2_led.0.total_cmp(&b.rp2_led.0));
    Ok(rows)
}

pub struct Colour {
    pub rows: Vec<Row>,
    /// The shipped sensors' floors ([`sensor_floors`]).
    pub sensors: Vec<SensorRow>,
    /// The processed target drawn by `abtf render` without and with the chosen correction (file
    /// names in the images folder).
    pub pictures: Vec<(String, String)>,
    pub size: u32,
    pub leds: u32,
    pub rotations: u32,
}

fn schedule(quick: bool) -> (u32, u32, u32) {
    if quick {
        (128, 4, 4)
    } else {
        (256, 8, 6)
    }
}

fn mean_max(v: &[f64]) -> (f64, f64) {
    (
        v.iter().sum::<f64>() / v.len().max(1) as f64,
        v.iter().copied().fold(0.0, f64::max),
    )
}

/// Every patch of the chart `rect` (texels from the top-left) of `file`, as calibrate reads it, through
/// the CPU reference: a 5 × 5 grid over the central half of each cell, every node's light, ÷ cos θ.
fn chain_de(file: &Path, rect: [f64; 4], turn: chart::Turn) -> Result<Vec<f64>, String> {
    let m = Material::open(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let (w, h) = (m.file().width() as f64, m.file().height() as f64);
    let grid = m.file().grid().clone();
    let mut out = Vec::with_capacity(PATCHES);
    for p in 0..PATCHES {
        let [cx, cy, cw, ch] = turn.cell_rect(rect, p);
        let (mut sum, mut n) = ([0f64; 3], 0.0);
        for i in 0..5 {
            for j in 0..5 {
                let x = cx + (0.3 + 0.1 * i as f64) * cw;
                let y = cy + (0.3 + 0.1 * j as f64) * ch;
                let (u, v) = ((x / w) as f32, (1.0 - y / h) as f32);
                for &t in grid.theta_deg() {
                    for &f in grid.phi_deg() {
                        let (st, ct) = (t as f64).to_radians().sin_cos();
                        let (sp, cp) = (f as f64).to_radians().sin_cos();
                        let light = [(st * cp) as f32, (st * sp) as f32, ct as f32];
                        let rgb = m
                            .evaluate(u, v, light, [0.0, 0.0, 1.0], Interpolation::Bilinear)
                            .map_err(|e| e.to_string())?;
                        for k in 0..3 {
                            sum[k] += rgb[k] as f64 / ct;
                        }
                        n += 1.0;
                    }
                }
            }
        }
        let lab = lab_from_rec709(sum.map(|c| c / n));
        out.push(de2000(chart::references()[p].1, lab));
    }
    Ok(out)
}

/// The ring of `file` nearest θ 30° (away from the mirror direction of a view from above, where the
/// built-in sample's metal and clear coat glint) averaged over its turns, in 8 × 8 blocks ÷ cos θ:
/// linear RGB per block.
fn blocks(file: &Path) -> Result<Vec<[f64; 3]>, String> {
    let f = abtf::MaterialFile::open(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let (w, h) = (f.width(), f.height());
    let grid = f.grid().clone();
    let fmt = f.texel_format();
    let bpt = fmt.bytes_per_texel();
    let ring = (0..grid.theta_count() as usize)
        .min_by(|&a, &b| {
            let d = |i: usize| (grid.theta_deg()[i] - 30.0).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0);
    let ct = (grid.theta_deg()[ring] as f64).to_radians().cos();
    let (bw, bh) = (w / 8, h / 8);
    let mut out = vec![[0f64; 3]; 64];
    for j in 0..grid.phi_count() {
        let bytes = f
            .read_layer_vec(grid.node(ring as u32, j), 0)
            .map_err(|e| e.to_string())?;
        for y in 0..bh * 8 {
            for x in 0..bw * 8 {
                let v = fmt.decode(&bytes, ((y * w + x) as usize) * bpt);
                let b = ((y / bh) * 8 + x / bw) as usize;
                for k in 0..3 {
                    out[b][k] += v[k] as f64;
                }
            }
        }
    }
    let n = (bw * bh * grid.phi_count()) as f64 * ct;
    Ok(out.into_iter().map(|b| b.map(|c| c / n)).collect())
}

/// `abtf ARGS`' stdout.
fn run(bin: &Path, args: &[&str]) -> Result<String, String> {
    super::geometry::run_output(bin, args).map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
}

/// Runs every correction; an error says which command failed.
pub fn measure(root: &Path, tmp: &Path, images: &Path, quick: bool) -> Result<Colour, String> {
    let bin = super::geometry::abtf(root, quick)?;
    let (size, leds, rotations) = schedule(quick);
    let dir = tmp.join("colour");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let (sz, ld, rt) = (size.to_string(), leds.to_string(), rotations.to_string());
    let simulate = |session: &Path, extra: &[&str]| -> Result<(), String> {
        let s = session.to_string_lossy().into_owned();
        let mut args = vec![
            "simulate",
            "--quiet",
            "--session",
            &s,
            "--size",
            &sz,
            "--leds",
            &ld,
            "--rotations",
            &rt,
            "--centre-offset",
            "4,-3",
            "--effects",
            "camera-colour,led-colour,noise,dark",
            "--seed",
            "11",
        ];
        args.extend(extra);
        run(&bin, &args).map(|_| ())
    };
    eprintln!("report: colour through the chain ({size}², {leds} LEDs, {rotations} rotations)");
    let target = dir.join("target");
    simulate(&target, &["--colour-target"])?;
    let sample = dir.join("sample");
    simulate(&sample, &[])?;
    let truth = blocks(&sample.join("truth.abtf"))?;
    let (t, s) = (
        target.to_string_lossy().into_owned(),
        sample.to_string_lossy().into_owned(),
    );
    let mut rows = Vec::new();
    let mut pictures = Vec::new();
    for model in MODELS {
        let cal = dir.join(format!("{model}.json"));
        let c = cal.to_string_lossy().into_owned();
        let report: serde_json::Value = serde_json::from_str(&run(
            &bin,
            &["calibrate", &t, "--out", &c, "--model", model, "--json"],
        )?)
        .map_err(|e| format!("calibrate --json: {e}"))?;
        let stats = |k: &str| {
            let v = &report["colour"][k];
            (
                v["mean_de2000"].as_f64().unwrap_or(f64::NAN),
                v["max_de2000"].as_f64().unwrap_or(f64::NAN),
            )
        };
        let rect: [f64; 4] = serde_json::from_value(report["chart_texels"].clone())
            .map_err(|e| format!("calibrate --json chart_texels: {e}"))?;
        let turn = report["chart_turn_deg"]
            .as_u64()
            .and_then(|d| chart::Turn::from_degrees(d as u32))
            .ok_or("calibrate --json: no chart_turn_deg")?;
        let out = dir.join(format!("target-{model}.abtf"));
        let o = out.to_string_lossy().into_owned();
        run(
            &bin,
            &["process", &t, "--out", &o, "--calibration", &c, "--quiet"],
        )?;
        let chain = mean_max(&chain_de(&out, rect, turn)?);
        if model == "none" || model == "root-polynomial-2" {
            let name = format!("colour-chart-{model}.png");
            let png = images.join(&name);
            run(
                &bin,
                &[
                    "render",
                    &o,
                    "--light",
                    "25,0",
                    "--size",
                    "320",
                    "--quiet",
                    "--out",
                    &png.to_string_lossy(),
                ],
            )?;
            pictures.push((model.to_string(), name));
        }
        let out = dir.join(format!("sample-{model}.abtf"));
        let o = out.to_string_lossy().into_owned();
        run(
            &bin,
            &["process", &s, "--out", &o, "--calibration", &c, "--quiet"],
        )?;
        let got = blocks(&out)?;
        let mut de: Vec<f64> = got
            .iter()
            .zip(&truth)
            .map(|(g, t)| de2000(lab_from_rec709(*t), lab_from_rec709(*g)))
            .collect();
        de.sort_by(f64::total_cmp);
        let mean = de.iter().sum::<f64>() / de.len() as f64;
        let p95 = de[(de.len() * 95 / 100).min(de.len() - 1)];
        rows.push(Row {
            model,
            loo: stats("leave_one_out"),
            fitted: stats("fitted"),
            chain,
            sample: (mean, p95),
        });
    }
    Ok(Colour {
        rows,
        sensors: sensor_floors()?,
        pictures,
        size,
        leds,
        rotations,
    })
}

/// The section.
pub fn write(s: &mut String, colour: &Result<Colour, String>) {
    use std::fmt::Write as _;
    let _ = writeln!(s, "## 8. Colour through the whole chain\n");
    match colour {
        Err(e) => {
            let _ = writeln!(s, "Not measured: {e}\n");
        }
        Ok(c) => {
            let _ = writeln!(
                s,
                "A ColorChecker Classic (Ohta's spectra) on the simulated rig — {size}², {leds} LEDs, \
                 {rot} rotations, a camera with a real camera's colour (the measured sensitivities \
                 of the default sensor, a {sensor}) under phosphor-white LEDs of about 4500 K whose \
                 colour differs from LED to LED, shot noise and a dark offset — calibrated with `abtf calibrate \
                 --model M`, processed with `abtf process --calibration`, each patch read back \
                 through the CPU reference (`Material::evaluate`, under every measured light, ÷ cos θ). \
                 The built-in sample, shot on the same rig and part of no fit, is compared with its \
                 truth in 8 × 8 blocks of the layers of the LED nearest θ 30°. CIEDE2000 against CIELAB under \
                 D65; what the figures mean and what limits them: docs/capture.md, \"Colour\".\n",
                size = c.size,
                leds = c.leds,
                rot = c.rotations,
                sensor = abtf_capture::colour::spectral::Sensor::default()
                    .info()
                    .description
            );
            let _ = writeln!(
                s,
                "| correction | target, leave-one-out ΔE00 mean / max | target, fitted mean / max | target through the file and CPU render, mean / max | built-in sample (held out), mean / 95th percentile |\n| --- | --- | --- | --- | --- |"
            );
            for r in &c.rows {
                let _ = writeln!(
                    s,
                    "| {} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} |",
                    r.model,
                    r.loo.0,
                    r.loo.1,
                    r.fitted.0,
                    r.fitted.1,
                    r.chain.0,
                    r.chain.1,
                    r.sample.0,
                    r.sample.1
                );
            }
            let _ = writeln!(s);
            for (model, name) in &c.pictures {
                let _ = write!(
                    s,
                    "![the processed chart, correction {model}](images/{name}) "
                );
            }
            let _ = writeln!(
                s,
                "\n\nThe processed chart drawn by `abtf render` (light at θ 25°): the camera's own \
                 colour on the left, root-polynomial corrected on the right.\n"
            );
            let _ = writeln!(
                s,
                "**What the sensor allows.** The same chart read by every shipped sensor without noise \
                 (one LED, normal incidence; `--effects camera-colour=NAME` simulates any of them), \
                 leave-one-out ΔE00 mean / max: the part of the error that is the sensor's and the \
                 light's metamerism, before noise, geometry and the file add theirs. The bound a \
                 design review asks for (≤ 1.0 / ≤ 3.0) is a property of the camera as much as of the \
                 fit.\n\n| sensor | rig LED, root-polynomial | rig LED, 3 × 3 | D65, root-polynomial |\n| --- | --- | --- | --- |"
            );
            for r in &c.sensors {
                let _ = writeln!(
                    s,
                    "| {}{} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} |",
                    r.description,
                    if r.default { " (default)" } else { "" },
                    r.rp2_led.0,
                    r.rp2_led.1,
                    r.m3_led.0,
                    r.m3_led.1,
                    r.rp2_d65.0,
                    r.rp2_d65.1
                );
            }
            let _ = writeln!(s);
        }
    }
}
