//! `cargo xtask soak [N]`: N (default 200) simulated scans over a faulty rig link, each with its own
//! seed and fault mix (line noise of every kind, lost lines, delays, stalls, misreported positions,
//! backlash), through the real scan code and the rig emulator. Each scan either recovers, or stops with
//! the clear "run the same command again to resume" error and is resumed on a healthy line. Every
//! finished session is held to the emulator's true table angles: a journaled angle the rig did not
//! stand at is a "wrong angle" and must never happen. Not part of `cargo xtask test` (it takes
//! minutes); its figures go into docs/capture.md.

use abtf_capture::camera::simulated::Effects;
use abtf_capture::rig::Faults;
use abtf_capture::simulate::{simulate, SimulateOptions, Simulation};
use std::path::Path;
use std::time::Instant;

/// The fault list of soak run `i`: every run has line noise; other faults come and go with `i`.
pub fn faults_for(i: u64) -> String {
    let mut f = vec![
        format!("drop-bytes={}", [0.0005, 0.001, 0.003][(i % 3) as usize]),
        format!("insert-bytes={}", [0.0002, 0.001][(i % 2) as usize]),
        format!("flip-bits={}", [0.0005, 0.002][(i / 2 % 2) as usize]),
        format!("truncate={}", [0.002, 0.01][(i / 3 % 2) as usize]),
        format!("corrupt={}", [0.0, 0.01][(i / 5 % 2) as usize]),
        format!("seed={}", 1000 + i),
    ];
    if i % 4 == 1 {
        f.push("delay-ms=15".into());
    }
    if i % 7 == 3 {
        f.push(format!("stall-at={}", 1 + i % 4));
    }
    if i % 5 == 2 {
        f.push(format!("misreport={}", 1 + i % 4));
    }
    if i % 11 == 6 {
        f.push("disconnect-after=30".into());
    }
    f.join(",")
}

#[derive(Default)]
struct Tally {
    recovered: u64,
    stopped_clearly: u64,
    unclear: Vec<String>,
    wrong_angles: Vec<String>,
}

fn options(session: &Path, i: u64, faults: Faults) -> SimulateOptions {
    let mut o = SimulateOptions::new(session, 4);
    o.leds = Some(3);
    o.size = 48;
    o.effects = Effects::parse("noise,backlash").expect("soak effects parse");
    o.seed = i as u32;
    o.faults = faults;
    o
}

/// A journaled angle that is not where the emulator stood: `Simulation::run` checks every rotation
/// of a finished session against the emulator's truth and says so in these words.
fn is_wrong_angle(msg: &str) -> bool {
    msg.contains("the rig reported") && msg.contains("the emulator stands at")
}

pub fn run(root: &Path, runs: u64) -> Result<(), String> {
    let dir = root.join("target/soak");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let start = Instant::now();
    let mut t = Tally::default();
    for i in 0..runs {
        let session = dir.join(format!("run-{i:04}"));
        let list = faults_for(i);
        let mut faults: Faults = list.parse().map_err(|e| format!("{list}: {e}"))?;
        faults.backlash_deg = 0.3;
        let mut o = options(&session, i, faults);
        // A scan that cannot start (IDENTIFY, its longest reply, lost every time) stops before the
        // session exists: clear, and the same command starts it on a healthy line.
        let outcome = match Simulation::start(&o) {
            Ok(mut s) => s.run().map_err(|e| (e.chain(), true)),
            Err(e) => Err((
                e.chain(),
                e.chain().contains("cannot talk to the rig emulator"),
            )),
        };
        match outcome {
            Ok(_) => t.recovered += 1,
            Err((msg, clear)) => {
                if is_wrong_angle(&msg) {
                    t.wrong_angles.push(format!("run {i} ({list}): {msg}"));
                } else if !(clear
                    && (msg.contains("run the same command again to resume")
                        || msg.contains("cannot talk to the rig emulator")))
                {
                    t.unclear.push(format!("run {i} ({list}): {msg}"));
                } else {
                    // The same command on a healthy line (the same rig: its seed, so its backlash)
                    // resumes it and is held to the truth too.
                    o.faults = Faults {
                        backlash_deg: 0.3,
                        seed: o.faults.seed,
                        ..Faults::default()
                    };
                    match simulate(&o) {
                        Ok(_) => t.stopped_clearly += 1,
                        Err(e) if is_wrong_angle(&e.chain()) => t
                            .wrong_angles
                            .push(format!("run {i} ({list}), resumed: {}", e.chain())),
                        Err(e) => t
                            .unclear
                            .push(format!("run {i} ({list}): resume failed: {}", e.chain())),
                    }
                }
            }
        }
        let _ = std::fs::remove_dir_all(&session);
        if (i + 1) % 10 == 0 || i + 1 == runs {
            eprintln!(
                "soak: {}/{runs} scans ({:.0} s): {} recovered, {} stopped clearly and resumed, {} unclear, {} \
                 wrong angles journaled",
                i + 1,
                start.elapsed().as_secs_f64(),
                t.recovered,
                t.stopped_clearly,
                t.unclear.len(),
                t.wrong_angles.len()
            );
        }
    }
    for m in t.unclear.iter().chain(&t.wrong_angles) {
        eprintln!("soak: {m}");
    }
    println!(
        "soak: {runs} faulted simulated scans: {} recovered, {} stopped clearly (and resumed to the same \
         schedule), {} stopped unclearly, {} wrong angles journaled",
        t.recovered,
        t.stopped_clearly,
        t.unclear.len(),
        t.wrong_angles.len()
    );
    if t.wrong_angles.is_empty() && t.unclear.is_empty() {
        Ok(())
    } else {
        Err("soak: some scans journaled a wrong angle or stopped without a clear error".into())
    }
}
