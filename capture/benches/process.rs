//! `cargo bench -p abtf-capture --bench process [-- SIZE ...]` (default 1024): the numbers of
//! docs/capture.md.
//!
//! Per size, a simulated session (SimulatedCamera, `noise,dark`, rotation centre 12, −8 px off the
//! image centre, reached angles off the commanded ones) is processed end to end by `abtf process`
//! (flow + RANSAC similarity, one registration per rotation), and the four registration methods are
//! timed and measured against the true transform on the same frames:
//! - "same lighting": rotation j's reference frame (zenith LED) onto rotation 0's;
//! - "other LED": rotation j's θ = 47.25° frame onto rotation 0's reference frame (moving highlight) —
//!   what registering every frame independently has to do.
//!
//! The prior is what `process` starts from without a calibration: the reached angle about the image
//! centre.

#[path = "../tests/process_support/mod.rs"]
mod process_support;

use abtf_capture::camera::simulated::constants;
use abtf_capture::process::{gray_frames, process, ProcessOptions, Processed};
use abtf_capture::register::{
    self, register_ecc, register_features, table_turn, EccOptions, FeatureOptions, GrayFrame,
    Model, RegisterOptions, Registration, Transform,
};
use abtf_capture::session::{ScheduleRoi, Session};
use process_support::{simulate, Scene, Setup};
use std::time::Instant;

fn setup(n: u32) -> Setup {
    let (table, backlash, thetas) = if n <= 1024 {
        (
            vec![0.0, 37.5, 120.0, 250.0],
            vec![0.12, 0.31, -0.27, 0.18],
            vec![2.25, 24.75, 47.25, 69.75],
        )
    } else {
        (
            vec![0.0, 37.5, 200.0],
            vec![0.12, 0.31, -0.27],
            vec![2.25, 47.25],
        )
    };
    let centre = (n as f64 / 2.0 + 12.0, n as f64 / 2.0 - 8.0);
    let half = n / 4;
    Setup {
        size: n,
        sample_px: n as f64 * 0.6875,
        model_texels: n / 2,
        thetas,
        table_deg: table,
        backlash,
        exposures_us: vec![constants::NOMINAL_EXPOSURE_US],
        centre_offset: (12.0, -8.0),
        roi: ScheduleRoi {
            x: centre.0 as u32 - half,
            y: centre.1 as u32 - half,
            width: 2 * half,
            height: 2 * half,
        },
        effects: "noise,dark",
        photo: None,
        relief: 0.0,
        reference_theta: None,
        calibration_target: false,
    }
}

struct MethodResult {
    name: &'static str,
    same_px: Vec<f64>,
    other_px: Vec<f64>,
    seconds: Vec<f64>,
    failures: usize,
}

fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt()
}

/// RMS of the successful registrations, or a dash when none succeeded.
fn px(v: &[f64]) -> String {
    if v.is_empty() {
        "— (none registered)".into()
    } else {
        format!("{:.4} ({} registered)", rms(v), v.len())
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

type Method = Box<dyn Fn(&GrayFrame, &GrayFrame, &Transform) -> abtf_capture::Result<Registration>>;

fn methods() -> Vec<(&'static str, Method)> {
    let flow = |model: Model| -> Method {
        Box::new(move |t, m, p| {
            register::register(
                t,
                m,
                p,
                &RegisterOptions {
                    model,
                    ..RegisterOptions::default()
                },
            )
        })
    };
    vec![
        ("flow + RANSAC similarity", flow(Model::Similarity)),
        ("flow + RANSAC homography", flow(Model::Homography)),
        (
            "flow + RANSAC similarity, then ECC (full resolution)",
            Box::new(|t, m, p| {
                let flow = register::register(t, m, p, &RegisterOptions::default())?;
                register_ecc(
                    t,
                    m,
                    &flow.transform,
                    &EccOptions {
                        levels: 1,
                        ..EccOptions::default()
                    },
                )
            }),
        ),
        (
            "ECC Euclidean, gradient magnitude, masked",
            Box::new(|t, m, p| register_ecc(t, m, p, &EccOptions::default())),
        ),
        (
            "AKAZE + RANSAC similarity",
            Box::new(|t, m, p| register_features(t, m, p, &FeatureOptions::default())),
        ),
    ]
}

fn run(n: u32) {
    println!("\n## {n}×{n}");
    let dir = tempfile::tempdir().unwrap();
    let sdir = dir.path().join("session");
    let s = setup(n);
    let t = Instant::now();
    let scene: Scene = simulate(&sdir, &s);
    let frames_shot = std::fs::read_dir(sdir.join("frames")).unwrap().count();
    println!(
        "simulated {frames_shot} frames ({} LEDs × {} rotations + references + darks) in {:.1} s",
        s.thetas.len(),
        s.table_deg.len(),
        t.elapsed().as_secs_f64()
    );

    // End to end.
    let out = dir.path().join("out.abtf");
    let p: Processed = process(&ProcessOptions::new(&sdir, &out)).unwrap();
    let tm = &p.timings;
    let errs: Vec<f64> = (0..p.rotations.len())
        .map(|j| scene.registration_error_px(j, &p.transform(j)))
        .collect();
    println!(
        "abtf process: total {:.2} s for {} LED frames = {:.3} s/frame (setup {:.2}, registration \
         {:.2} for {} rotations, corrections+warp {:.2}, write {:.2}); registration error RMS {:.4} px",
        tm.total_s,
        tm.led_frames,
        tm.total_s / tm.led_frames as f64,
        tm.setup_s,
        tm.registration_s,
        p.rotations.len(),
        tm.corrections_s,
        tm.write_s,
        rms(&errs)
    );
    let per_frame_no_reg = (tm.total_s - tm.registration_s) / tm.led_frames as f64;

    // The methods, on the same frames.
    let session = Session::open(&sdir).unwrap();
    let other_led = session
        .schedule
        .leds
        .iter()
        .position(|l| l.theta_deg == 47.25)
        .unwrap();
    let refs: Vec<_> = session.rotations.iter().map(|r| &r.reference).collect();
    let others: Vec<_> = session
        .rotations
        .iter()
        .map(|r| &r.leds[other_led][0])
        .collect();
    let refs = gray_frames(&session, &refs).unwrap();
    let others = gray_frames(&session, &others).unwrap();
    let prior_centre = (n as f64 / 2.0, n as f64 / 2.0);
    let mut results = Vec::new();
    for (name, f) in methods() {
        let mut r = MethodResult {
            name,
            same_px: Vec::new(),
            other_px: Vec::new(),
            seconds: Vec::new(),
            failures: 0,
        };
        for j in 1..refs.len() {
            let prior = table_turn(scene.reached[0], prior_centre)
                .inverse()
                .unwrap()
                .then_after(&table_turn(scene.reached[j], prior_centre));
            // Rotation 0 is at 0.12°: the truth for "onto rotation 0" is the turn onto 0° composed
            // with rotation 0's own turn back.
            let to0 = scene.true_transform(0);
            for (moving, out) in [(&refs[j], &mut r.same_px), (&others[j], &mut r.other_px)] {
                let t = Instant::now();
                let res = f(&refs[0], moving, &prior);
                r.seconds.push(t.elapsed().as_secs_f64());
                match res {
                    Ok(reg) => {
                        out.push(scene.registration_error_px(j, &to0.then_after(&reg.transform)))
                    }
                    Err(e) => {
                        eprintln!("{name}, rotation {j}: {e}");
                        r.failures += 1;
                    }
                }
            }
        }
        results.push(r);
    }
    println!("\n| method | RMS error, same lighting (px) | RMS error, other LED (px) | time per frame (s) | failures |");
    println!("| --- | --- | --- | --- | --- |");
    for r in &results {
        println!(
            "| {} | {} | {} | {:.3} | {} of {} |",
            r.name,
            px(&r.same_px),
            px(&r.other_px),
            mean(&r.seconds),
            r.failures,
            r.seconds.len()
        );
    }
    let flow_reg = mean(&results[0].seconds);
    let ecc_reg = mean(&results[3].seconds);
    let flow_per_frame = tm.total_s / tm.led_frames as f64;
    let ecc_per_frame = ecc_reg + per_frame_no_reg;
    println!(
        "\nper LED frame: flow pipeline {flow_per_frame:.3} s (measured end to end, one registration \
         per rotation of {} LEDs); every frame registered independently with ECC {ecc_per_frame:.3} s \
         (ECC {ecc_reg:.3} s + the same loading, corrections and warp {per_frame_no_reg:.3} s); ratio \
         {:.1}×",
        s.thetas.len(),
        ecc_per_frame / flow_per_frame
    );
    // 20 LEDs × 24 rotations: 24 registrations (rayon over 2 cores in `process`, here counted one
    // after another), 480 LED frames at the measured per-frame cost without registration.
    let projected = 24.0 * flow_reg + 480.0 * per_frame_no_reg + tm.setup_s;
    let projected_ecc = 480.0 * ecc_per_frame + tm.setup_s;
    println!(
        "projection 20 × 24 @ {n}²: flow pipeline {projected:.0} s, ECC per frame {projected_ecc:.0} \
         s; shooting 480 LED frames at 1 s/frame: 480 s"
    );
}

fn main() {
    let sizes: Vec<u32> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() { vec![1024] } else { sizes };
    println!(
        "abtf-capture process bench, {} threads",
        rayon::current_num_threads()
    );
    for n in sizes {
        run(n);
    }
}
