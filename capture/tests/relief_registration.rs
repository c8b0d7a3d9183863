//! Registration of samples with relief (issue 13), against the simulator's TRUE geometry: photographs
//! (tests/photos, CC0 and public domain: tests/photos/README.md) as albedo with a height field from
//! their luminance, so the shading of every facet depends on where the light stands.
//!
//! - An arc reference LED (θ 2.25°, fixed in the lab) turns with the table relative to the sample: the
//!   relief's shading turns too and biases the registration toward the arc. The uncertainty must say so.
//! - A ring light on the table's axis has no such bias: registration alone is within 0.15 px.
//! - A calibration target (flat, matte) on the same rig gives the centre; frames placed by it and the
//!   reported angles are within 0.05 px.
//!
//! In every case the reported uncertainty is never below the true error of any rotation.

mod process_support;

use abtf_capture::calibrate::{calibrate, CalibrateOptions, Outcome};
use abtf_capture::process::{process, ProcessOptions, Processed};
use abtf_capture::session::{Calibration, ScheduleRoi};
use process_support::{simulate, Scene, Setup};
use std::path::Path;

/// 320² frames, three LEDs (2.25°, 6.75°, 24.75°), `rotations` equally spaced with backlash, the centre
/// off by `offset`, noise and a dark offset; `photo` with relief 4.
fn relief_setup(photo: &'static str, rotations: u32, offset: (f64, f64)) -> Setup {
    let (size, side) = (320u32, 128u32);
    Setup {
        size,
        sample_px: 221.0,
        model_texels: 160,
        thetas: vec![2.25, 6.75, 24.75],
        table_deg: (0..rotations)
            .map(|j| j as f64 * 360.0 / rotations as f64)
            .collect(),
        backlash: (0..rotations)
            .map(|j| 0.3 * (j as f64 * 1.7).sin())
            .collect(),
        exposures_us: vec![abtf_capture::camera::simulated::constants::NOMINAL_EXPOSURE_US],
        centre_offset: offset,
        roi: ScheduleRoi {
            x: (size - side) / 2,
            y: (size - side) / 2,
            width: side,
            height: side,
        },
        effects: "noise,dark",
        photo: Some(photo),
        relief: 4.0,
        reference_theta: None,
        calibration_target: false,
    }
}

/// Processes `session` and returns the result, the true errors, and the oracle's PSNR (the same
/// frames resampled with the true geometry) beside the result's.
fn measure(
    scene: &Scene,
    session: &Path,
    dir: &Path,
    calibration: Option<&Path>,
) -> (Processed, Vec<f64>, f64, f64) {
    let out = dir.join("out.abtf");
    let mut o = ProcessOptions::new(session, &out);
    o.calibration = calibration.map(Path::to_path_buf);
    let p = process(&o).unwrap();
    let (per, _) = scene.errors(&p);
    let db = scene.psnr(&out, dir);
    let oracle = dir.join("oracle.abtf");
    let mut o = ProcessOptions::new(session, &oracle);
    o.known_transforms = Some(scene.true_transforms());
    process(&o).unwrap();
    let oracle_db = scene.psnr(&oracle, dir);
    (p, per, db, oracle_db)
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// Every rotation's uncertainty is at least its true error.
fn assert_bounded(p: &Processed, per: &[f64], what: &str) {
    for (r, &e) in p.rotations.iter().zip(per) {
        assert!(
            r.check.uncertainty_px >= e,
            "{what}: rotation {} (table at {:.2}°) has a true error of {e:.4} px but an uncertainty of \
             {:.4} px",
            r.rotation,
            r.reached_deg,
            r.check.uncertainty_px
        );
    }
    assert!(p.uncertainty.px >= max(per), "{what}");
}

#[test]
fn an_arc_reference_led_lets_relief_bias_the_registration_and_the_uncertainty_says_so() {
    for (photo, rotations, offset) in [
        ("gravel.png", 12, (11.0, -7.0)),
        ("coffee.png", 24, (25.0, -18.0)),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let session = dir.path().join("session");
        let scene = simulate(&session, &relief_setup(photo, rotations, offset));
        let (p, per, db, oracle_db) = measure(&scene, &session, dir.path(), None);
        eprintln!(
            "{photo}, {rotations} rotations, arc reference: true error RMS {:.4} px, max {:.4} px; centre \
             off by ({:.3}, {:.3}) px; worst corner scatter {:.4} px; uncertainty {:.4} px; {db:.2} dB vs \
             oracle {oracle_db:.2} dB",
            rms(&per),
            max(&per),
            p.centre_px[0] - scene.centre.0,
            p.centre_px[1] - scene.centre.1,
            p.rotations.iter().map(|r| r.residual_px).fold(0.0, f64::max),
            p.uncertainty.px
        );
        // The relief is real: the bias is there, toward the arc (+x) ...
        assert!(max(&per) > 0.05, "{photo}: {per:?}");
        assert!(p.centre_px[0] - scene.centre.0 > 0.0);
        // ... and the scatter of the corners does not show it, but the uncertainty does.
        assert_bounded(&p, &per, photo);
        let warning = p.warning.as_deref().expect("a warning above 0.1 px");
        assert!(
            warning.contains("abtf calibrate") && warning.contains("ring light"),
            "{warning}"
        );
        assert_eq!(p.uncertainty.check_led, Some(5));
    }
}

#[test]
fn a_ring_light_on_the_axis_registers_relief_within_0_15_px_and_1_db_of_the_true_geometry() {
    for (photo, rotations, offset) in [
        ("brick.png", 12, (11.0, -7.0)),
        ("chelsea.png", 24, (25.0, -18.0)),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let session = dir.path().join("session");
        let mut setup = relief_setup(photo, rotations, offset);
        setup.reference_theta = Some(0.0);
        let scene = simulate(&session, &setup);
        let (p, per, db, oracle_db) = measure(&scene, &session, dir.path(), None);
        eprintln!(
            "{photo}, {rotations} rotations, axis light: true error RMS {:.4} px, max {:.4} px; \
             uncertainty {:.4} px; {db:.2} dB vs oracle {oracle_db:.2} dB",
            rms(&per),
            max(&per),
            p.uncertainty.px
        );
        assert!(max(&per) <= 0.15, "{photo}: {per:?}");
        assert!(
            db >= oracle_db - 1.0,
            "{photo}: {db} dB, oracle {oracle_db} dB"
        );
        assert_bounded(&p, &per, photo);
        assert!(p.warning.is_none(), "{:?}", p.warning);
        assert_eq!(p.uncertainty.check_led, None);
        assert_eq!(p.geometry, "registration");
    }
}

#[test]
fn a_calibration_target_places_relief_sessions_within_0_05_px_and_0_5_db_of_the_true_geometry() {
    for (photo, rotations, offset) in [
        ("grass.png", 12, (11.0, -7.0)),
        ("coffee.png", 24, (25.0, -18.0)),
    ] {
        let dir = tempfile::tempdir().unwrap();
        // The same rig, seed, centre and backlash, a flat target on the plate.
        let mut target = relief_setup(photo, rotations, offset);
        target.calibration_target = true;
        let cal_session = dir.path().join("target");
        simulate(&cal_session, &target);
        let cal = dir.path().join("calibration.json");
        let Outcome::Geometry(c) = calibrate(&CalibrateOptions {
            session: cal_session,
            out: cal.clone(),
            chart: None,
            model: None,
            mark_spacing_mm: None,
            flat: None,
            quiet: true,
        })
        .unwrap() else {
            panic!("a calibration target gives the geometry")
        };
        let session = dir.path().join("session");
        let scene = simulate(&session, &relief_setup(photo, rotations, offset));
        let centre_error = (c.centre_px[0] - scene.centre.0).hypot(c.centre_px[1] - scene.centre.1);
        assert!(
            c.centre_uncertainty_px >= centre_error,
            "calibrated centre off by {centre_error} px, uncertainty {}",
            c.centre_uncertainty_px
        );
        let saved = Calibration::load(&cal).unwrap();
        assert_eq!(saved.source, "calibration target");
        assert_eq!(saved.camera_px, Some([320, 320]));
        // The pixel scale from the target's four scale marks, against the simulated camera's.
        let true_mm_per_px = abtf_capture::simulate::PLATE_MM / target.sample_px;
        let scale = c.scale.as_ref().expect("the target has scale marks");
        let scale_error = (scale.mm_per_px - true_mm_per_px).abs();
        eprintln!(
            "{photo}: pixel scale {:.6} mm/px ± {:.6}, true {true_mm_per_px:.6} (error {:.4} %, \
             bound {:.4} %)",
            scale.mm_per_px,
            scale.uncertainty_mm_per_px,
            100.0 * scale_error / true_mm_per_px,
            100.0 * scale.uncertainty_mm_per_px / true_mm_per_px
        );
        assert!(scale_error <= scale.uncertainty_mm_per_px, "{scale:?}");
        assert!(
            scale.uncertainty_mm_per_px <= 0.002 * true_mm_per_px,
            "{scale:?}"
        );
        assert_eq!(scale.side_px.len(), rotations as usize);
        assert_eq!(saved.scale.as_ref().unwrap().mm_per_px, scale.mm_per_px);

        let (p, per, db, oracle_db) = measure(&scene, &session, dir.path(), Some(&cal));
        let disagreement = p
            .rotations
            .iter()
            .map(|r| r.check.model_disagreement_px)
            .fold(0.0, f64::max);
        eprintln!(
            "{photo}, {rotations} rotations, calibrated (centre off by {centre_error:.4} px, ± {:.4}): \
             true error RMS {:.4} px, max {:.4} px; uncertainty {:.4} px; registration disagrees by up \
             to {disagreement:.4} px; {db:.2} dB vs oracle {oracle_db:.2} dB",
            c.centre_uncertainty_px,
            rms(&per),
            max(&per),
            p.uncertainty.px
        );
        assert_eq!(p.geometry, "calibration");
        // The file's size in mm is the calibrated scale's (the schedule states none).
        let file = abtf::MaterialFile::open(dir.path().join("out.abtf")).unwrap();
        let size_mm = file.metadata().size_mm;
        let true_width = 128.0 * true_mm_per_px;
        assert!(
            (size_mm[0] - true_width).abs() <= 0.002 * true_width && size_mm[0] == size_mm[1],
            "{size_mm:?} vs {true_width} mm"
        );
        let size = &file.metadata().extra["capture"]["size"];
        assert_eq!(size["source"], "calibration", "{size}");
        assert!(max(&per) <= 0.05, "{photo}: {per:?}");
        assert!(
            db >= oracle_db - 0.5,
            "{photo}: {db} dB, oracle {oracle_db} dB"
        );
        assert_bounded(&p, &per, photo);
        // The arc reference's relief bias shows only as the registration's disagreement.
        assert!(disagreement > max(&per), "{disagreement} vs {per:?}");
    }
}

#[test]
fn calibrate_refuses_a_sample_session_too_few_rotations_and_another_cameras_calibration() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::small();
    let sample = dir.path().join("sample");
    let scene = simulate(&sample, &setup);
    let cal = dir.path().join("c.json");
    let err = calibrate(&CalibrateOptions {
        session: sample.clone(),
        out: cal.clone(),
        chart: None,
        model: None,
        mark_spacing_mm: None,
        flat: None,
        quiet: true,
    })
    .unwrap_err()
    .to_string();
    assert!(err.contains("not a session of a target"), "{err}");
    assert!(!cal.exists());

    setup.calibration_target = true;
    let target = dir.path().join("target");
    simulate(&target, &setup);
    let err = calibrate(&CalibrateOptions {
        session: target,
        out: cal.clone(),
        chart: None,
        model: None,
        mark_spacing_mm: None,
        flat: None,
        quiet: true,
    })
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("3 rotation(s)") && err.contains("at least 4"),
        "{err}"
    );
    assert!(!cal.exists());

    // A calibration whose uncertainty is negative is not a calibration.
    std::fs::write(
        &cal,
        r#"{"centre_px": [64.0, 64.0], "source": "manual", "centre_uncertainty_px": -0.5}"#,
    )
    .unwrap();
    let err = Calibration::load(&cal).unwrap_err().to_string();
    assert!(err.contains("uncertainty"), "{err}");

    // Nor is one whose pixel scale is not a length.
    std::fs::write(
        &cal,
        r#"{"centre_px": [64.0, 64.0], "source": "manual",
            "scale": {"mm_per_px": -0.8, "uncertainty_mm_per_px": 0.001, "mark_spacing_mm": 90}}"#,
    )
    .unwrap();
    let err = Calibration::load(&cal).unwrap_err().to_string();
    assert!(err.contains("pixel scale"), "{err}");

    // A calibration of another camera: refused before anything is written.
    Calibration {
        centre_px: [scene.centre.0, scene.centre.1],
        source: "calibration target".into(),
        led_gain: Default::default(),
        centre_uncertainty_px: Some(0.01),
        camera_px: Some([1024, 1024]),
        colour: None,
        scale: None,
    }
    .save(&cal)
    .unwrap();
    let out = dir.path().join("out.abtf");
    let mut o = ProcessOptions::new(&sample, &out);
    o.calibration = Some(cal);
    let err = process(&o).unwrap_err().to_string();
    assert!(
        err.contains("1024×1024") && err.contains("128×128"),
        "{err}"
    );
    assert!(!out.exists());
}
