//! A scan that meets a failing camera or a full disk: a bounded number of retakes, then a clear error
//! with the LEDs off and a journal that names only frames that are on disk; the same command resumes
//! it, frame for frame, to the session an undisturbed scan gives.

mod session_support;

use abtf_capture::camera::simulated::Effects;
use abtf_capture::scan::CAMERA_RETAKES;
use abtf_capture::simulate::{simulate, SimulateOptions, Simulation};
use session_support::{assert_same_session, journaled};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn options(session: &Path) -> SimulateOptions {
    let mut o = SimulateOptions::new(session, 4);
    o.leds = Some(3);
    o.size = 80;
    o.effects = Effects::parse("noise,dark,backlash").unwrap();
    o.centre_offset = (4.0, -2.0);
    o.seed = 9;
    o
}

#[test]
fn a_camera_that_fails_a_few_times_is_retaken_and_the_session_is_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean/s");
    simulate(&options(&clean)).unwrap();
    let flaky = dir.path().join("flaky/s");
    let mut o = options(&flaky);
    o.camera_failures = vec![(5, 2), (11, CAMERA_RETAKES)];
    let done = simulate(&o).unwrap();
    assert_eq!(done.report.camera_retakes, 2 + CAMERA_RETAKES as u64);
    assert_same_session(&clean, &flaky);
}

#[test]
fn a_camera_that_keeps_failing_stops_the_scan_clearly_and_the_same_command_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean/s");
    simulate(&options(&clean)).unwrap();
    let broken = dir.path().join("broken/s");
    let mut o = options(&broken);
    o.camera_failures = vec![(9, 100)];
    let mut sim = Simulation::start(&o).unwrap();
    let err = sim.run().unwrap_err().chain();
    assert!(
        err.contains("frame 9") && err.contains("the camera failed 4 times in a row"),
        "{err}"
    );
    assert!(
        err.contains("run the same command again to resume"),
        "{err}"
    );
    assert!(err.contains("injected failure 4 of 100"), "{err}");
    let (state, dark) = sim
        .emulator()
        .wait_for(Duration::from_secs(2), |s| s.led.is_none());
    assert!(dark, "an LED is lit after the camera failed: {state:?}");
    assert_eq!(journaled(&broken), 9, "frames 0..9 are journaled, 9 is not");
    drop(sim);
    // The camera is repaired: the same command finishes the session.
    o.camera_failures.clear();
    let done = simulate(&o).unwrap();
    assert_eq!(done.report.resumed_from, 9);
    assert_same_session(&clean, &broken);
}

/// A tmpfs mounted for the test, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, bytes: u64) -> Tmpfs {
        std::fs::create_dir_all(at).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(at)
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        assert!(ok, "cannot mount a tmpfs at {}", at.display());
        Tmpfs(at.to_path_buf())
    }

    fn grow(&self, bytes: u64) {
        let ok = Command::new("mount")
            .args(["-o", &format!("remount,size={bytes}")])
            .arg(&self.0)
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        assert!(ok, "cannot grow the tmpfs at {}", self.0.display());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

fn dir_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                dir_bytes(&e.path())
            } else {
                e.metadata().unwrap().len()
            }
        })
        .sum()
}

fn is_root() -> bool {
    nix::unistd::geteuid().is_root()
}

#[test]
fn a_full_disk_stops_the_scan_clearly_and_the_same_command_resumes_frame_for_frame() {
    if !is_root() {
        // Mounting a tmpfs needs root (the test command runs as root in CI).
        eprintln!("skipped: mounting a small tmpfs needs root");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let clean = dir.path().join("clean/s");
    let o = options(&clean);
    simulate(&o).unwrap();
    let whole = dir_bytes(&clean.join("frames"));
    // Room for about half the session.
    let disk = Tmpfs::mount(&dir.path().join("disk"), whole / 2);
    let full = disk.0.join("s");
    let mut o = options(&full);
    let mut sim = Simulation::start(&o).unwrap();
    let err = sim.run().unwrap_err().chain();
    assert!(err.contains("cannot save it"), "{err}");
    assert!(
        err.contains("No space left on device") || err.contains("os error 28"),
        "{err}"
    );
    assert!(
        err.contains("run the same command again to resume"),
        "{err}"
    );
    let (state, dark) = sim
        .emulator()
        .wait_for(Duration::from_secs(2), |s| s.led.is_none());
    assert!(dark, "an LED is lit after the disk filled: {state:?}");
    drop(sim);
    let kept = journaled(&full);
    assert!(kept > 0 && kept < 16, "{kept} frames journaled");
    // The journal names only frames that are on disk, each complete (they decode).
    let session = std::fs::read_to_string(full.join("journal.csv")).unwrap();
    for line in session.lines().skip(2) {
        let file = line.split(',').nth(7).unwrap();
        image::open(full.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    }
    // Space is back: the same command finishes the session, frame for frame.
    disk.grow(whole * 4);
    o.quiet = true;
    let done = simulate(&o).unwrap();
    assert_eq!(done.report.resumed_from, kept as u64);
    assert_same_session(&clean, &full);
}
