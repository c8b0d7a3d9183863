//! Colour a design review can sign off, end to end through the command line: a simulated ColorChecker
//! shot by a camera with a real camera's colour (a Canon EOS 5D Mark II's measured sensitivities under
//! the rig's phosphor-white LEDs, each LED's colour a little off), `abtf calibrate` fitting white balance
//! and a correction scored by leave-one-out CIEDE2000, `abtf process --calibration` applying it, and a
//! patch read back from the processed file through `Material::evaluate` (what the C ABI's `abtf_evaluate` calls) — plus the hostile
//! cases: a session of another rig, a patch off the grid, a missing patch, a saturated patch, a
//! flat field of another rig.

#![cfg(all(feature = "registration", unix))]

use abtf_capture::colour::chart;
use abtf_capture::colour::delta_e::{de2000, lab_from_rec709};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

const ABTF: &str = env!("CARGO_BIN_EXE_abtf");

/// The rig: `leds` LEDs of the arc, 256² frames, 4 rotations, seed 5, and the effects `effects` (the
/// colour ones: a camera with its own colour, each LED's colour off by a fixed draw, shot noise).
fn rig(leds: &str, effects: &str) -> Vec<String> {
    [
        "--rotations",
        "4",
        "--leds",
        leds,
        "--size",
        "256",
        "--effects",
        effects,
        "--seed",
        "5",
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

const COLOUR: &str = "camera-colour,led-colour,noise";

fn run(args: &[&str]) -> std::process::Output {
    Command::new(ABTF).args(args).output().expect("abtf runs")
}

fn run_ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "abtf {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn run_err(args: &[&str]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "abtf {args:?} succeeded");
    String::from_utf8(out.stderr).unwrap()
}

/// `abtf simulate` of the colour target (or `extra`) on [`rig`].
fn simulate(dir: &Path, leds: &str, effects: &str, extra: &[&str]) {
    let mut args: Vec<String> = vec!["simulate".into(), "--session".into(), s(dir).into()];
    args.extend(rig(leds, effects));
    args.extend(extra.iter().map(|a| a.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run_ok(&args);
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The colour of patch `p` read back through `Material::evaluate` (the CPU reference the C ABI's
/// `abtf_evaluate` is a thin wrapper of) as `abtf calibrate` reads it: at
/// a 5 × 5 grid over the central half of its cell (chart rectangle `rect`, texels from the top-left,
/// lying as `turn`, of a `w × h` file), for a light at every node (θ, φ) seen from above, ÷ cos θ, averaged.
fn evaluated_patch(
    file: &Path,
    (rect, turn): ([f64; 4], chart::Turn),
    (w, h): (u32, u32),
    p: usize,
    nodes: &[(f64, f64)],
) -> [f64; 3] {
    let [cx, cy, cw, ch] = turn.cell_rect(rect, p);
    let m = abtf::Material::open(file).unwrap();
    let view = [0.0f32, 0.0, 1.0];
    let mut sum = [0f64; 3];
    let mut n = 0.0;
    for i in 0..5 {
        for j in 0..5 {
            let x = cx + (0.3 + 0.1 * i as f64) * cw;
            let y = cy + (0.3 + 0.1 * j as f64) * ch;
            let (u, v) = ((x / w as f64) as f32, (1.0 - y / h as f64) as f32);
            for &(theta, phi) in nodes {
                let (st, ct) = theta.to_radians().sin_cos();
                let (sp, cp) = phi.to_radians().sin_cos();
                let light = [(st * cp) as f32, (st * sp) as f32, ct as f32];
                let rgb = m
                    .evaluate(u, v, light, view, abtf::Interpolation::Bilinear)
                    .unwrap();
                for k in 0..3 {
                    sum[k] += rgb[k] as f64 / ct;
                }
                n += 1.0;
            }
        }
    }
    sum.map(|c| c / n)
}

/// DIR/target: the colour target on the 4-LED rig; DIR/calibration.json: where its calibration goes.
fn target_session(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let target = dir.join("target");
    simulate(&target, "4", COLOUR, &["--colour-target"]);
    (target, dir.join("calibration.json"))
}

/// `abtf calibrate TARGET --out CAL --json`, parsed; the processed colour target it made on the way
/// (in a fresh temporary folder next to CAL) is gone.
fn calibrate_json(target: &Path, cal: &Path) -> Value {
    let v = serde_json::from_str(&run_ok(&[
        "calibrate",
        s(target),
        "--out",
        s(cal),
        "--json",
    ]))
    .unwrap();
    let left: Vec<_> = std::fs::read_dir(cal.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    v
}

#[test]
fn a_simulated_colorchecker_calibrates_to_a_small_held_out_de2000_and_process_applies_it() {
    let dir = tempfile::tempdir().unwrap();
    let (target, cal) = target_session(dir.path());
    let report = calibrate_json(&target, &cal);
    let colour = &report["colour"];
    let loo = (
        colour["leave_one_out"]["mean_de2000"].as_f64().unwrap(),
        colour["leave_one_out"]["max_de2000"].as_f64().unwrap(),
    );
    let fitted = colour["fitted"]["mean_de2000"].as_f64().unwrap();
    eprintln!(
        "leave-one-out ΔE2000 mean {:.3} max {:.3}; fitted mean {fitted:.3}",
        loo.0, loo.1
    );
    let candidate = |m: &str| {
        report["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["model"] == m)
            .unwrap_or_else(|| panic!("{m} assessed"))["leave_one_out"]["mean_de2000"]
            .as_f64()
            .unwrap()
    };
    // What a design review signs off: held out, mean ≤ 1.0 and max ≤ 3.0 (this rig and sensor reach
    // about 0.7 / 1.9 over seeds; the D5100's sensitivities could not: docs/capture.md, and the
    // sensor ranking unit test in capture/src/colour/correction.rs).
    assert!(loo.0 <= 1.0 && loo.1 <= 3.0, "{loo:?}");
    assert!(fitted <= loo.0);
    // Far above without a correction, and white balance alone is not one.
    assert!(candidate("none") >= 8.0 * loo.0, "{}", candidate("none"));
    assert!(candidate("white-balance") >= 3.0 * loo.0);
    // Each patch's figure is the CIEDE2000 of the two Lab values it reports.
    let patches = colour["patches"].as_array().unwrap();
    assert_eq!(patches.len(), 24);
    for p in patches {
        let lab = |k: &str| -> [f64; 3] { serde_json::from_value(p[k].clone()).unwrap() };
        let d = de2000(lab("reference_lab"), lab("measured_lab"));
        assert!((d - p["de2000"].as_f64().unwrap()).abs() < 1e-9, "{p}");
    }
    assert_eq!(patches[0]["name"], "dark skin");

    // process applies it: a patch read back through abtf_evaluate has its calibrated colour, and
    // without the correction it does not.
    let corrected = dir.path().join("corrected.abtf");
    let raw = dir.path().join("raw.abtf");
    run_ok(&[
        "process",
        s(&target),
        "--out",
        s(&corrected),
        "--calibration",
        s(&cal),
        "--quiet",
    ]);
    let uncal = dir.path().join("geometry-only.json");
    let mut c: Value = serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    c.as_object_mut().unwrap().remove("colour");
    std::fs::write(&uncal, c.to_string()).unwrap();
    run_ok(&[
        "process",
        s(&target),
        "--out",
        s(&raw),
        "--calibration",
        s(&uncal),
        "--quiet",
    ]);
    let info: Value = serde_json::from_str(&run_ok(&["inspect", "--json", s(&corrected)])).unwrap();
    let w = info["width"].as_u64().unwrap() as u32;
    let h = info["height"].as_u64().unwrap() as u32;
    let meta = &info["metadata"]["colour_calibration"];
    assert_eq!(meta["model"], colour["model"]);
    assert_eq!(meta["illuminant"], "CIE D65");
    assert_eq!(meta["white_point_xy"], serde_json::json!([0.3127, 0.329]));
    let text = run_ok(&["inspect", s(&corrected)]);
    assert!(text.contains("illuminant CIE D65"), "{text}");
    assert!(run_ok(&["inspect", s(&raw)]).contains("not calibrated"));

    let rect: [f64; 4] = serde_json::from_value(report["chart_texels"].clone()).unwrap();
    let angles = |k: &str| -> Vec<f64> { serde_json::from_value(info[k].clone()).unwrap() };
    let nodes: Vec<(f64, f64)> = angles("theta_deg")
        .iter()
        .flat_map(|&t| angles("phi_deg").into_iter().map(move |p| (t, p)))
        .collect();
    let turn =
        chart::Turn::from_degrees(report["chart_turn_deg"].as_u64().unwrap() as u32).unwrap();
    let read = |file: &Path, p: usize| evaluated_patch(file, (rect, turn), (w, h), p, &nodes);
    // Patches inside the Rec. 709 gamut (the file stores no negative values: FORMAT.md).
    for name in [
        "white 9.5 (.05 D)",
        "red",
        "blue",
        "yellow",
        "neutral 5 (.70 D)",
    ] {
        let p = chart::names().iter().position(|n| n == name).unwrap();
        let reference = chart::references()[p].1;
        let fitted_de = patches[p]["fitted_de2000"].as_f64().unwrap();
        let got = de2000(reference, lab_from_rec709(read(&corrected, p)));
        let without = de2000(reference, lab_from_rec709(read(&raw, p)));
        eprintln!("{name}: ΔE2000 {got:.3} corrected (fit {fitted_de:.3}), {without:.3} without");
        assert!(
            (got - fitted_de).abs() <= 0.25,
            "{name}: {got} against the fit's {fitted_de}"
        );
        assert!(
            without > got + 3.0,
            "{name}: {without} uncorrected vs {got}"
        );
    }
    // Cyan lies outside it (Rec. 709 red −0.03): the file holds it clipped to the gamut's edge.
    let cyan = chart::names().iter().position(|n| n == "cyan").unwrap();
    assert!(chart::references()[cyan].0[0] < -0.02);
    let red = read(&corrected, cyan)[0];
    assert!((0.0..0.003).contains(&red), "cyan's red {red}");
}

/// The processed colour target goes to a fresh temporary folder of each run: two runs into the same
/// output at once do not share it, and a file planted at the fixed name earlier versions used (here a
/// symlink to a file of the user's) is neither followed nor removed.
#[test]
fn two_calibrations_at_once_do_not_share_their_processed_target() {
    let dir = tempfile::tempdir().unwrap();
    let (target, cal) = target_session(dir.path());
    let victim = dir.path().join("victim");
    std::fs::write(&victim, b"keep me").unwrap();
    let planted = dir.path().join(".calibration.json.colour-target.abtf");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&victim, &planted).unwrap();
    #[cfg(not(unix))]
    std::fs::copy(&victim, &planted).unwrap();
    let args = ["calibrate", s(&target), "--out", s(&cal), "--json"];
    let runs: Vec<_> = (0..2)
        .map(|_| {
            Command::new(ABTF)
                .args(args)
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for r in runs {
        let out = r.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v["colour"]["leave_one_out"]["mean_de2000"].is_number());
    }
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
    assert!(
        std::fs::symlink_metadata(&planted).is_ok(),
        "the planted file is left alone"
    );
    let mut names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".calibration.json.colour-target.abtf",
            "calibration.json",
            "target",
            "victim"
        ]
    );
}

#[test]
fn a_turned_chart_is_found_as_it_lies() {
    // Upside down and a quarter turn: calibrate reads every way the chart may lie and keeps the one
    // whose patches are the chart's colours; the bound holds and every patch is named right.
    let dir = tempfile::tempdir().unwrap();
    for deg in ["180", "90"] {
        let target = dir.path().join(format!("target-{deg}"));
        simulate(
            &target,
            "4",
            COLOUR,
            &["--colour-target", "--chart-turn", deg],
        );
        let report = calibrate_json(&target, &dir.path().join(format!("cal-{deg}.json")));
        assert_eq!(report["chart_turn_deg"].to_string(), deg);
        let loo = &report["colour"]["leave_one_out"];
        let (mean, max) = (
            loo["mean_de2000"].as_f64().unwrap(),
            loo["max_de2000"].as_f64().unwrap(),
        );
        assert!(mean <= 1.0 && max <= 3.0, "{deg}°: {mean} {max}");
        let patches = report["colour"]["patches"].as_array().unwrap();
        assert_eq!(patches[0]["name"], "dark skin");
    }
    let err = run_err(&[
        "simulate",
        "--session",
        s(&dir.path().join("x")),
        "--colour-target",
        "--chart-turn",
        "45",
    ]);
    assert!(err.contains("quarter turn"), "{err}");
}

#[test]
fn hostile_colour_calibrations_give_errors_that_name_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let (target, cal) = target_session(dir.path());
    let info = calibrate_json(&target, &cal);

    // A session of another rig (five LEDs at other elevations): refused before anything is written.
    let other = dir.path().join("other");
    simulate(&other, "5", COLOUR, &[]);
    let out = dir.path().join("other.abtf");
    let err = run_err(&[
        "process",
        s(&other),
        "--out",
        s(&out),
        "--calibration",
        s(&cal),
    ]);
    assert!(
        err.contains("another rig") && err.contains("white balance"),
        "{err}"
    );
    assert!(!out.exists());

    // The grid off the chart by half a cell: a patch straddles two colours.
    let r: [f64; 4] = serde_json::from_value(info["chart_texels"].clone()).unwrap();
    let shifted = format!(
        "{},{},{},{}",
        (r[0] + r[2] / 12.0).round(),
        r[1].round(),
        r[2].round(),
        r[3].round()
    );
    let bad = dir.path().join("bad.json");
    let err = run_err(&[
        "calibrate",
        s(&target),
        "--out",
        s(&bad),
        "--chart",
        &shifted,
    ]);
    assert!(
        err.contains("not uniform") && err.contains("--chart"),
        "{err}"
    );
    assert!(!bad.exists());
    let err = run_err(&[
        "calibrate",
        s(&target),
        "--out",
        s(&bad),
        "--chart",
        "0,0,9999,10",
    ]);
    assert!(err.contains("not inside"), "{err}");

    // A saturated patch: the white patch clips at this gain.
    let hot = dir.path().join("hot");
    simulate(&hot, "4", "camera-colour,saturation", &["--colour-target"]);
    let err = run_err(&["calibrate", s(&hot), "--out", s(&bad)]);
    assert!(
        err.contains("is saturated under LED") && err.contains("exposure"),
        "{err}"
    );
    assert!(!bad.exists());

    // A missing patch: the chart's yellow torn off, its black frame showing through (uniform, so
    // only its colour gives it away).
    let torn = dir.path().join("torn");
    simulate(
        &torn,
        "4",
        COLOUR,
        &["--colour-target", "--missing-patch", "16"],
    );
    let err = run_err(&["calibrate", s(&torn), "--out", s(&bad)]);
    assert!(
        err.contains("16 (yellow)") && err.contains("missing") && !err.contains("(red)"),
        "{err}"
    );
    assert!(!bad.exists());

    // A corrupt correction in calibration.json is refused by name.
    let mut c: Value = serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    c["colour"]["matrix"][0] = serde_json::json!([1.0]);
    std::fs::write(&bad, c.to_string()).unwrap();
    let err = run_err(&[
        "process",
        s(&target),
        "--out",
        s(&out),
        "--calibration",
        s(&bad),
    ]);
    assert!(err.contains("3 ×") && err.contains("matrix"), "{err}");
}

#[test]
fn a_vignetting_rig_calibrates_its_colour_through_the_flat_field_its_samples_get() {
    // Lens fall-off and uneven LEDs: the patches near the frame's corners read darker than the
    // centre's. Corrected by the white target's flat fields (`--flat`, as process corrects the
    // samples), the bound holds; without them the fall-off reads as colour error.
    let dir = tempfile::tempdir().unwrap();
    let effects = "camera-colour,led-colour,noise,vignetting,led-variation";
    let target = dir.path().join("target");
    let white = dir.path().join("white");
    simulate(&target, "4", effects, &["--colour-target"]);
    simulate(&white, "4", effects, &["--white-target"]);
    let loo = |v: &Value| {
        let l = &v["colour"]["leave_one_out"];
        (
            l["mean_de2000"].as_f64().unwrap(),
            l["max_de2000"].as_f64().unwrap(),
        )
    };
    let without = loo(&calibrate_json(&target, &dir.path().join("plain.json")));
    let cal = dir.path().join("calibration.json");
    let with: Value = serde_json::from_str(&run_ok(&[
        "calibrate",
        s(&target),
        "--out",
        s(&cal),
        "--flat",
        s(&white),
        "--json",
    ]))
    .unwrap();
    let with = loo(&with);
    eprintln!("leave-one-out ΔE2000 without the flat field {without:?}, with it {with:?}");
    assert!(with.0 <= 1.0 && with.1 <= 3.0, "{with:?}");
    assert!(without.0 > with.0 + 0.2, "{without:?} vs {with:?}");

    // A white target of another rig (five LEDs at other elevations) is refused by name.
    let other = dir.path().join("other-white");
    simulate(&other, "5", effects, &["--white-target"]);
    let bad = dir.path().join("bad.json");
    let err = run_err(&[
        "calibrate",
        s(&target),
        "--out",
        s(&bad),
        "--flat",
        s(&other),
    ]);
    assert!(
        err.contains("flat-field session") && err.contains("has no frames of LED"),
        "{err}"
    );
    assert!(!bad.exists());
}
