//! `abtf simulate` end to end: the real scan over the rig emulator's pty and the simulated camera, then
//! `process` and `diff` against the truth — registration checked against the emulator's TRUE angles
//! and centre (truth.json), not against itself; bit-identical sessions, also after a SIGKILL and a
//! resume; every injected rig fault either recovers or ends with a clear error, all LEDs off and a
//! session that resumes to the same result.

#![cfg(feature = "registration")]

use abtf_capture::camera::simulated::Effects;
use abtf_capture::process::{process, ProcessOptions, Processed};
use abtf_capture::register::{table_turn, Transform};
use abtf_capture::rig::Faults;
use abtf_capture::simulate::{SimulateOptions, Simulation, Truth};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

#[path = "../../tests/session_support/mod.rs"]
mod session_support;

use session_support::{assert_same_session, journaled, session_contents};

const ABTF: &str = env!("CARGO_BIN_EXE_abtf");

/// RMS over the ROI's pixel centres of the distance between where `est` and the truth say each
/// 0°-frame pixel comes from in rotation `j`'s frame.
fn registration_error_px(truth: &Truth, j: usize, est: &Transform) -> f64 {
    let centre = (truth.centre_px[0], truth.centre_px[1]);
    let (a, b) = (
        est.inverse().unwrap(),
        table_turn(truth.rotations[j].true_deg, centre)
            .inverse()
            .unwrap(),
    );
    let r = truth.roi;
    let mut sq = 0.0;
    for y in r.y..r.y + r.height {
        for x in r.x..r.x + r.width {
            let (p, q) = (
                a.apply((x as f64 + 0.5, y as f64 + 0.5)),
                b.apply((x as f64 + 0.5, y as f64 + 0.5)),
            );
            sq += (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2);
        }
    }
    (sq / (r.width * r.height) as f64).sqrt()
}

/// `abtf diff --json FILE SESSION/truth.abtf`.
fn diff_against_truth(file: &Path, session: &Path) -> serde_json::Value {
    let json = run_ok(&[
        "diff",
        "--quiet",
        "--json",
        file.to_str().unwrap(),
        session.join("truth.abtf").to_str().unwrap(),
    ]);
    serde_json::from_str(&json).unwrap()
}

fn read_truth(dir: &Path) -> Truth {
    serde_json::from_str(&std::fs::read_to_string(dir.join("truth.json")).unwrap()).unwrap()
}

fn run_ok(args: &[&str]) -> String {
    let out = Command::new(ABTF).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "abtf {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn simulate_process_diff_registers_within_0_05_px_of_the_true_transform_and_reaches_40_db() {
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("session");
    let s = session.to_str().unwrap();
    // Centre offset ≥ 5 px, backlash, noise; the sample's specular patches and flakes are the moving
    // highlights.
    run_ok(&[
        "simulate",
        "--quiet",
        "--session",
        s,
        "--rotations",
        "8",
        "--leds",
        "5",
        "--size",
        "256",
        "--effects",
        "noise,dark,backlash",
        "--centre-offset",
        "7,-5",
        "--seed",
        "11",
    ]);
    let truth = read_truth(&session);
    assert!(
        truth
            .rotations
            .iter()
            .any(|r| (r.true_deg - r.commanded_deg).abs() > 0.05),
        "backlash moved the table off its commanded angles: {:?}",
        truth.rotations
    );
    let out = dir.path().join("out.abtf");
    let p: Processed = process(&ProcessOptions::new(&session, &out)).unwrap();
    let per: Vec<f64> = (0..p.rotations.len())
        .map(|j| registration_error_px(&truth, j, &p.transform(j)))
        .collect();
    let rms = (per.iter().map(|e| e * e).sum::<f64>() / per.len() as f64).sqrt();
    let v = diff_against_truth(&out, &session);
    let db = v["psnr_db"].as_f64().unwrap();
    eprintln!(
        "simulate → process → diff: registration RMS {rms:.4} px (per rotation {per:.4?}), PSNR {db:.2} dB, \
         max abs {}, centre {:?} (true {:?})",
        v["max_abs"], p.centre_px, truth.centre_px
    );
    assert!(rms <= 0.05, "registration error {rms} px RMS");
    assert!(db >= 40.0, "PSNR {db} dB");

    // ECC refinement of each rotation, started from the flow result, stays close to the truth (at this
    // small size flow alone is the better of the two: docs/capture.md).
    let refined = dir.path().join("refined.abtf");
    let mut o = ProcessOptions::new(&session, &refined);
    o.refine_ecc = true;
    let q = process(&o).unwrap();
    let per: Vec<f64> = (0..q.rotations.len())
        .map(|j| registration_error_px(&truth, j, &q.transform(j)))
        .collect();
    let rms_ecc = (per.iter().map(|e| e * e).sum::<f64>() / per.len() as f64).sqrt();
    eprintln!("with ECC refinement: registration RMS {rms_ecc:.4} px");
    assert!(rms_ecc <= 0.08, "registration error {rms_ecc} px RMS");
    assert!(q.transform(1) != p.transform(1), "ECC changed nothing");
}

fn options(session: &Path) -> SimulateOptions {
    let mut o = SimulateOptions::new(session, 4);
    o.leds = Some(4);
    o.size = 96;
    o.effects = Effects::parse("noise,dark,backlash").unwrap();
    o.centre_offset = (5.0, -3.0);
    o.seed = 5;
    o
}

#[test]
fn the_same_arguments_and_seed_give_a_bit_identical_session() {
    let dir = tempfile::tempdir().unwrap();
    // The folder's name is the sample's name: the same in every run.
    let (a, b) = (dir.path().join("a/s"), dir.path().join("b/s"));
    let done = abtf_capture::simulate::simulate(&options(&a)).unwrap();
    abtf_capture::simulate::simulate(&options(&b)).unwrap();
    assert_eq!(done.report.scheduled, 4 + 4 * 5);
    assert_same_session(&a, &b);
    assert_eq!(
        std::fs::read(a.join("truth.abtf")).unwrap(),
        std::fs::read(b.join("truth.abtf")).unwrap()
    );
    // Another seed is another session.
    let c = dir.path().join("c/s");
    let mut o = options(&c);
    o.seed = 6;
    abtf_capture::simulate::simulate(&o).unwrap();
    let (x, y) = (session_contents(&a), session_contents(&c));
    assert!(x.iter().zip(&y).skip(2).any(|(p, q)| p.1 != q.1));
}

fn simulate_args(session: &Path) -> Vec<String> {
    [
        "simulate",
        "--quiet",
        "--session",
        session.to_str().unwrap(),
        "--rotations",
        "4",
        "--leds",
        "4",
        "--size",
        "128",
        "--effects",
        "noise,dark,backlash",
        "--centre-offset",
        "5,-3",
        "--seed",
        "9",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn a_scan_killed_at_a_random_frame_resumes_to_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole/s");
    run_ok(
        &simulate_args(&whole)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    let scheduled = journaled(&whole);
    assert_eq!(scheduled, 4 + 4 * 5);

    // A random frame from the clock, printed so a failure can be replayed.
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as usize;
    // Two kills, the second later than the first: the first resume is itself interrupted.
    let first = 1 + nanos % (scheduled / 2);
    let kills = [first, first + 1 + (nanos / 7919) % (scheduled - first - 2)];
    let cut: PathBuf = dir.path().join("cut/s");
    for &k in &kills {
        eprintln!("SIGKILL once {k} frames are journaled");
        let mut child = Command::new(ABTF)
            .args(simulate_args(&cut))
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let until = Instant::now() + Duration::from_secs(120);
        while journaled(&cut) < k && Instant::now() < until {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        let _ = child.kill(); // SIGKILL
        child.wait().unwrap();
    }
    let before = journaled(&cut);
    eprintln!("{before} of {scheduled} frames journaled before the final resume");
    assert!(
        before < scheduled,
        "the kills came too late to interrupt anything"
    );
    run_ok(
        &simulate_args(&cut)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_same_session(&whole, &cut);
    assert_eq!(
        std::fs::read(whole.join("truth.abtf")).unwrap(),
        std::fs::read(cut.join("truth.abtf")).unwrap()
    );
}

#[test]
fn every_injected_fault_recovers_or_stops_clearly_with_the_leds_off_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean/s");
    abtf_capture::simulate::simulate(&options(&clean)).unwrap();
    // The line noise is scheduled by line and byte position (PROTOCOL.md §9), never by time, so each
    // case has one outcome on an idle and on a busy machine: `true` = the scan stops clearly.
    let cases = [
        ("drop-bytes=0.003", false),
        ("corrupt=0.03", false),
        ("insert-bytes=0.001,flip-bits=0.001,truncate=0.005", false),
        ("delay-ms=40", false),
        ("stall-at=2", false),
        ("misreport=2", false),
        ("disconnect-after=25", true),
        ("led-fail=5", true),
        ("drop-bytes=0.002,corrupt=0.02,delay-ms=10", false),
    ];
    for (i, (list, stops)) in cases.iter().enumerate() {
        let session = dir.path().join(format!("fault-{i}/s"));
        let mut o = options(&session);
        let faults: Faults = list.parse().unwrap();
        o.faults = Faults {
            backlash_deg: 0.0,
            ..faults
        };
        let mut sim = Simulation::start(&o).unwrap();
        let result = sim.run();
        let (state, dark) = sim
            .emulator()
            .wait_for(Duration::from_secs(3), |s| s.led.is_none());
        assert!(
            dark,
            "{list}: an LED is still lit after the scan: {state:?}"
        );
        match result {
            Ok(done) => {
                eprintln!("{list}: recovered ({} retakes)", done.report.retakes);
                assert!(!stops, "{list}: expected a clear stop, the scan recovered");
            }
            Err(e) => {
                let msg = e.chain();
                eprintln!("{list}: stopped: {msg}");
                assert!(*stops, "{list}: expected to recover, stopped: {msg}");
                assert!(
                    msg.contains("run the same command again to resume"),
                    "{list}: {msg}"
                );
                assert!(journaled(&session) < 28, "{list}");
                // The same command on a healthy line resumes it.
                drop(sim);
                let mut o = options(&session);
                o.faults = Faults::default();
                let done = abtf_capture::simulate::simulate(&o).unwrap();
                assert!(done.report.resumed_from > 0 || *list == "led-fail=5");
            }
        }
        assert_same_session(&clean, &session);
    }
}

fn psnr_against_truth(file: &Path, session: &Path) -> f64 {
    diff_against_truth(file, session)["psnr_db"]
        .as_f64()
        .unwrap()
}

fn sim_args<'a>(session: &'a str, effects: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "simulate",
        "--quiet",
        "--session",
        session,
        "--rotations",
        "4",
        "--leds",
        "4",
        "--size",
        "192",
        "--effects",
        effects,
        "--centre-offset",
        "6,-4",
    ];
    v.extend_from_slice(extra);
    v
}

#[test]
fn a_white_target_session_flat_fields_vignetting_and_led_differences_away() {
    let dir = tempfile::tempdir().unwrap();
    let (s, w) = (dir.path().join("s"), dir.path().join("w"));
    let effects = "noise,dark,vignetting,led-variation";
    run_ok(&sim_args(s.to_str().unwrap(), effects, &[]));
    run_ok(&sim_args(w.to_str().unwrap(), effects, &["--white-target"]));
    let (plain, flat) = (dir.path().join("plain.abtf"), dir.path().join("flat.abtf"));
    run_ok(&[
        "process",
        "-q",
        s.to_str().unwrap(),
        "--out",
        plain.to_str().unwrap(),
    ]);
    run_ok(&[
        "process",
        "-q",
        s.to_str().unwrap(),
        "--out",
        flat.to_str().unwrap(),
        "--flat",
        w.to_str().unwrap(),
    ]);
    let (a, b) = (
        psnr_against_truth(&plain, &s),
        psnr_against_truth(&flat, &s),
    );
    eprintln!("vignetting + LED variation: {a:.2} dB without a flat field, {b:.2} dB with");
    assert!(b >= 40.0 && b >= a + 10.0, "{a} dB → {b} dB");
    let meta = abtf::MaterialFile::open(&flat).unwrap().metadata().clone();
    let corrections = serde_json::to_string(&meta.extra).unwrap();
    assert!(corrections.contains("flat"), "{corrections}");

    // A flat session of another size is refused, naming both, and nothing is written.
    let small = dir.path().join("small");
    run_ok(&[
        "simulate",
        "-q",
        "--session",
        small.to_str().unwrap(),
        "--rotations",
        "1",
        "--leds",
        "4",
        "--size",
        "128",
        "--white-target",
    ]);
    let bad = dir.path().join("bad.abtf");
    let out = Command::new(ABTF)
        .args([
            "process",
            "-q",
            s.to_str().unwrap(),
            "--out",
            bad.to_str().unwrap(),
            "--flat",
        ])
        .arg(&small)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("128×128") && err.contains("192×192"),
        "{err}"
    );
    assert!(!bad.exists());
}

#[test]
fn an_exposure_bracket_recovers_clipped_highlights() {
    let dir = tempfile::tempdir().unwrap();
    let h = dir.path().join("h");
    run_ok(&sim_args(
        h.to_str().unwrap(),
        "noise,dark,saturation",
        &["--bracket-us", "2500"],
    ));
    // The long exposure clips: some LED frame holds full-scale samples.
    let session = abtf_capture::session::Session::open(&h).unwrap();
    let clipped = session
        .rotations
        .iter()
        .flat_map(|r| r.leds.iter())
        .any(|bracket| {
            let f = session.load(&bracket[0]).unwrap();
            f.data.iter().any(|&v| v == f.max_value())
        });
    assert!(clipped, "the 20 ms frames should clip under `saturation`");
    let out = dir.path().join("h.abtf");
    run_ok(&[
        "process",
        "-q",
        h.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let db = psnr_against_truth(&out, &h);
    eprintln!("saturation with a 20 ms + 2.5 ms bracket: {db:.2} dB");
    assert!(db >= 40.0, "{db} dB");
}

#[test]
fn abtf_scan_drives_the_rig_emulator_over_its_pty_with_a_folder_camera_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let shots = dir.path().join("shots");
    run_ok(&[
        "synthesize",
        "-q",
        "--out",
        shots.to_str().unwrap(),
        "--size",
        "64",
        "--thetas",
        "2",
        "--phis",
        "6",
    ]);
    let mut emu = Command::new(ABTF)
        .args(["rig-emulator", "--fast"])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    struct Kill(std::process::Child);
    impl Drop for Kill {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(emu.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let _emu = Kill(emu);
    let port = line.trim().to_string();
    assert!(port.starts_with("/dev/pts/"), "{port}");
    let session = dir.path().join("session");
    let camera = format!("folder:{}", shots.join("frames").display());
    let scan = |rotations: &str| {
        Command::new(ABTF)
            .args([
                "scan",
                "-q",
                "--port",
                &port,
                "--camera",
                &camera,
                "--rotations",
                rotations,
            ])
            .args(["--leds", "2", "--roi", "8,8,48,48", "--session"])
            .arg(&session)
            .output()
            .unwrap()
    };
    let out = scan("2");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 4 darks, then per rotation a reference frame and 2 LEDs.
    assert_eq!(journaled(&session), 4 + 2 * 3);
    let s = abtf_capture::session::Session::open(&session).unwrap();
    assert!(
        s.schedule.camera.description.contains("folder"),
        "{}",
        s.schedule.camera.description
    );
    assert_eq!(s.schedule.table_deg, vec![0.0, 180.0]);
    // Running it again resumes a finished session: nothing added.
    assert!(scan("2").status.success());
    assert_eq!(journaled(&session), 10);
    // Another schedule in the same folder is refused, clearly.
    let out = scan("3");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("schedule"), "{err}");
    assert_eq!(journaled(&session), 10);

    // A camera spec that names nothing lists the forms.
    let out = Command::new(ABTF)
        .args([
            "scan",
            "-q",
            "--port",
            &port,
            "--camera",
            "webcam",
            "--rotations",
            "2",
        ])
        .args(["--roi", "0,0,8,8", "--session"])
        .arg(dir.path().join("other"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("aravis:NAME") && err.contains("folder:DIR"),
        "{err}"
    );
}

/// The issue 13 commands end to end through the CLI and the rig emulator: a photograph with relief
/// scanned with a ring light on the axis, a calibration target shot with the same arguments,
/// `abtf calibrate --json`, `abtf process --calibration`, an arc standing at another azimuth.
#[test]
fn simulate_a_photograph_with_relief_calibrate_and_process_by_the_calibration() {
    let dir = tempfile::tempdir().unwrap();
    let photo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/photos/gravel.png");
    let common = [
        "--rotations",
        "6",
        "--leds",
        "4",
        "--size",
        "192",
        "--effects",
        "noise,dark,backlash",
        "--centre-offset",
        "9,-6",
        "--seed",
        "5",
    ];
    let sim = |session: &Path, extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--quiet",
            "--session",
            session.to_str().unwrap(),
        ];
        args.extend(common);
        args.extend(extra);
        run_ok(&args);
    };
    // The sample with a ring light: the schedule registers with it, not with an arc LED.
    let sample = dir.path().join("sample");
    let p = photo.to_str().unwrap();
    sim(
        &sample,
        &["--sample", p, "--relief", "4", "--reference-light", "axis"],
    );
    let schedule: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sample.join("session.json")).unwrap())
            .unwrap();
    assert_eq!(schedule["schedule"]["reference"]["theta_deg"], 0.0);
    assert_eq!(schedule["schedule"]["reference"]["led"], 20);
    assert_eq!(schedule["schedule"]["arc_azimuth_deg"], 0.0);
    assert_eq!(schedule["schedule"]["leds"].as_array().unwrap().len(), 4);
    let truth = read_truth(&sample);
    let out = dir.path().join("sample.abtf");
    let o = Command::new(ABTF)
        .args([
            "process",
            sample.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("uncertainty") && !stderr.contains("warning"),
        "{stderr}"
    );
    let db = diff_against_truth(&out, &sample)["psnr_db"]
        .as_f64()
        .unwrap();
    assert!(db >= 38.0, "{db} dB");

    // The calibration target with the same arguments (the same centre and backlash), calibrated.
    let target = dir.path().join("target");
    sim(
        &target,
        &[
            "--sample",
            p,
            "--relief",
            "4",
            "--reference-light",
            "axis",
            "--calibration-target",
        ],
    );
    let cal = dir.path().join("calibration.json");
    let c: serde_json::Value = serde_json::from_str(&run_ok(&[
        "calibrate",
        target.to_str().unwrap(),
        "--out",
        cal.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    let (cx, cy) = (
        c["centre_px"][0].as_f64().unwrap(),
        c["centre_px"][1].as_f64().unwrap(),
    );
    let err = (cx - truth.centre_px[0]).hypot(cy - truth.centre_px[1]);
    let bound = c["centre_uncertainty_px"].as_f64().unwrap();
    eprintln!("calibrated centre off by {err:.4} px, uncertainty {bound:.4} px");
    assert!(err <= bound && bound < 0.1, "{c}");
    assert_eq!(c["rotations"], 6);
    // The pixel scale from the target's scale marks (the simulated camera's is in truth.json).
    let true_scale = read_truth(&target).mm_per_px;
    let scale = c["scale"]["mm_per_px"].as_f64().unwrap();
    let scale_bound = c["scale"]["uncertainty_mm_per_px"].as_f64().unwrap();
    eprintln!("pixel scale {scale:.6} ± {scale_bound:.6} mm/px, true {true_scale:.6}");
    assert!(
        (scale - true_scale).abs() <= scale_bound && scale_bound <= 0.003 * true_scale,
        "{c}"
    );
    // A spacing that is not a length is refused, and so is a target without marks when a spacing
    // is given: the sample session (no marks) is refused before, as a sample.
    let o = Command::new(ABTF)
        .args([
            "calibrate",
            target.to_str().unwrap(),
            "--out",
            dir.path().join("y.json").to_str().unwrap(),
            "--mark-spacing-mm",
            "0",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("must be a positive length"),
        "{stderr}"
    );
    assert!(!dir.path().join("y.json").exists());
    // Calibrating the sample itself is refused: its relief would bias the centre.
    let o = Command::new(ABTF)
        .args([
            "calibrate",
            sample.to_str().unwrap(),
            "--out",
            dir.path().join("x.json").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a session of a target"));

    // Processed by the calibration: the geometry comes from it, and the file says so.
    let by_cal = dir.path().join("by-calibration.abtf");
    let o = Command::new(ABTF)
        .args([
            "process",
            sample.to_str().unwrap(),
            "--out",
            by_cal.to_str().unwrap(),
            "--calibration",
            cal.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && stderr.contains("geometry from calibration"),
        "{stderr}"
    );
    let f = abtf::MaterialFile::open(&by_cal).unwrap();
    let reg = &f.metadata().extra["capture"]["registration"];
    assert_eq!(reg["geometry"], "calibration");
    // Its size in mm is the calibrated scale's: the ROI's pixels × mm per pixel, within 0.3 %.
    let roi = read_truth(&sample).roi;
    let size_mm = f.metadata().size_mm;
    let truth_mm = roi.width as f64 * true_scale;
    assert!(
        (size_mm[0] - truth_mm).abs() <= 0.003 * truth_mm,
        "{size_mm:?} vs {truth_mm}"
    );
    let inspected = run_ok(&["inspect", by_cal.to_str().unwrap()]);
    assert!(
        inspected.contains("the calibration's pixel scale"),
        "{inspected}"
    );
    let plain = run_ok(&["inspect", out.to_str().unwrap()]);
    assert!(plain.contains("not measured: 100 mm wide"), "{plain}");
    assert!(reg["uncertainty_px"].as_f64().unwrap() < 0.1, "{reg}");
    assert!(
        diff_against_truth(&by_cal, &sample)["psnr_db"]
            .as_f64()
            .unwrap()
            >= db - 0.5
    );

    // An arc standing at 30°: the sample sees each rotation's light from 30° − R, and the file
    // stores it there (the truth is rendered the same way).
    let turned = dir.path().join("turned");
    sim(&turned, &["--arc-azimuth", "30"]);
    let out = dir.path().join("turned.abtf");
    run_ok(&[
        "process",
        "--quiet",
        turned.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let phis = abtf::MaterialFile::open(&out)
        .unwrap()
        .grid()
        .phi_deg()
        .to_vec();
    assert!(phis.iter().any(|&p| (p - 30.0).abs() < 0.5), "{phis:?}");
    assert!(
        diff_against_truth(&out, &turned)["psnr_db"]
            .as_f64()
            .unwrap()
            >= 38.0
    );
}
