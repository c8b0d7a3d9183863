//! `abtf process` on a simulated session, checked against the simulator's truth: the registration
//! against the TRUE angles and centre (not against itself), the material by PSNR.

mod process_support;

use abtf::MaterialFile;
use abtf_capture::process::{process, ProcessOptions, Processed, Resampling};
use abtf_capture::register::Model;
use abtf_capture::session::Calibration;
use process_support::{simulate, Scene, Setup};
use std::path::Path;

fn errors(scene: &Scene, p: &Processed) -> (Vec<f64>, f64) {
    scene.errors(p)
}

fn psnr(scene: &Scene, out: &Path, dir: &Path) -> f64 {
    scene.psnr(out, dir)
}

#[test]
fn a_simulated_session_registers_within_0_05_px_of_the_true_transform_and_reaches_40_db() {
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("session");
    let scene = simulate(&session, &Setup::standard());
    let out = dir.path().join("out.abtf");
    let p = process(&ProcessOptions::new(&session, &out)).unwrap();
    let (per, rms) = errors(&scene, &p);
    let db = psnr(&scene, &out, dir.path());
    eprintln!(
        "similarity: per-rotation RMS error {per:.4?} px, overall {rms:.4} px; residuals {:.4?}; \
         centre {:?} (true {:?}, prior {:?}); PSNR {db:.2} dB",
        p.rotations
            .iter()
            .map(|r| r.residual_px)
            .collect::<Vec<_>>(),
        p.centre_px,
        scene.centre,
        p.prior_centre_px
    );
    assert!(rms <= 0.05, "registration error {rms} px RMS");
    assert!(per.iter().all(|&e| e <= 0.08), "{per:?}");
    assert!(db >= 40.0, "PSNR {db} dB");
    // The fitted centre is the true one, not the prior 7 px away.
    assert!(
        (p.centre_px[0] - scene.centre.0).abs() < 0.1
            && (p.centre_px[1] - scene.centre.1).abs() < 0.1
    );

    // The grid: θ from the schedule's LEDs, φ = (−reached) mod 360, sorted.
    let f = MaterialFile::open(&out).unwrap();
    assert_eq!(f.grid().theta_deg(), &[2.25, 24.75, 47.25, 69.75]);
    let mut phis: Vec<f32> = scene
        .reached
        .iter()
        .map(|&r| (-r).rem_euclid(360.0) as f32)
        .collect();
    phis.sort_by(f32::total_cmp);
    assert_eq!(f.grid().phi_deg(), phis.as_slice());
    // Metadata names the corrections and the residual of every rotation.
    let meta = f.metadata();
    let reg = &meta.extra["capture"]["registration"];
    assert_eq!(reg["rotations"].as_array().unwrap().len(), 6);
    assert!(reg["rotations"][1]["residual_px"].as_f64().unwrap() > 0.0);
    assert!(meta.notes.contains("residual"), "{}", meta.notes);
    // Nothing but the output is left next to it.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

#[test]
fn homography_and_similarity_are_both_measured_against_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("session");
    let scene = simulate(&session, &Setup::standard());
    let mut report = Vec::new();
    // The floor: the true transforms, so only noise, corrections and resampling remain.
    let out = dir.path().join("oracle.abtf");
    let mut opts = ProcessOptions::new(&session, &out);
    opts.known_transforms = Some(
        (0..scene.reached.len())
            .map(|j| scene.true_transform(j))
            .collect(),
    );
    process(&opts).unwrap();
    eprintln!(
        "true transforms + lanczos4: PSNR {:.2} dB",
        psnr(&scene, &out, dir.path())
    );
    for (model, resampling) in [
        (Model::Similarity, Resampling::Linear),
        (Model::Homography, Resampling::Lanczos4),
        (Model::Table, Resampling::Lanczos4),
    ] {
        let out = dir
            .path()
            .join(format!("{}-{}.abtf", model.name(), resampling.name()));
        let mut opts = ProcessOptions::new(&session, &out);
        opts.model = model;
        opts.resampling = resampling;
        let p = process(&opts).unwrap();
        let (per, rms) = errors(&scene, &p);
        let db = psnr(&scene, &out, dir.path());
        eprintln!(
            "{} + {}: per-rotation {per:.4?} px, RMS {rms:.4} px, PSNR {db:.2} dB",
            model.name(),
            resampling.name()
        );
        report.push((model, rms, db));
    }
    // Both work; the homography's extra freedom buys nothing here (FACTS.md: it overfits).
    for (model, rms, db) in &report {
        assert!(
            *rms < 0.25 && *db > 35.0,
            "{}: {rms} px, {db} dB",
            model.name()
        );
    }
}

#[test]
fn the_fitted_centre_can_be_saved_and_used_as_the_next_prior() {
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("session");
    let mut setup = Setup::small();
    setup.effects = "dark";
    let scene = simulate(&session, &setup);
    let cal = dir.path().join("calibration.json");
    let mut opts = ProcessOptions::new(&session, dir.path().join("a.abtf"));
    opts.save_calibration = Some(cal.clone());
    let first = process(&opts).unwrap();
    let saved = Calibration::load(&cal).unwrap();
    assert_eq!(saved.source, "registration");
    assert!(
        (saved.centre_px[0] - scene.centre.0).abs() < 0.1
            && (saved.centre_px[1] - scene.centre.1).abs() < 0.1,
        "{saved:?}"
    );
    let mut opts = ProcessOptions::new(&session, dir.path().join("b.abtf"));
    opts.calibration = Some(cal);
    let second = process(&opts).unwrap();
    assert_eq!(second.prior_centre_px, first.centre_px);
}
