//! The Aravis backend against Aravis's own simulated GigE Vision camera, `arv-fake-gv-camera-0.8`
//! (Debian package aravis-tools), listening on 127.0.0.1. The camera runs as a child process that a
//! guard kills on every path; the tests take turns (one fake camera on the GVCP port at a time).

#![cfg(feature = "aravis")]

use abtf_capture::camera::aravis::{AravisCamera, AravisOptions};
use abtf_capture::camera::spec::open_spec;
use abtf_capture::camera::{Camera, Frame};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const FAKE: &str = "arv-fake-gv-camera-0.8";
const SERIAL: &str = "ABTF01";

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// The fake camera's process, killed when dropped.
struct FakeCamera {
    child: Child,
    log: tempfile::NamedTempFile,
}

impl Drop for FakeCamera {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl FakeCamera {
    fn start() -> FakeCamera {
        let log = tempfile::NamedTempFile::new().unwrap();
        let child = Command::new(FAKE)
            .args(["-i", "127.0.0.1", "-s", SERIAL])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log.reopen().unwrap())
            .spawn()
            .unwrap_or_else(|e| {
                panic!(
                    "cannot start {FAKE} ({e}): the Aravis tests need Debian's aravis-tools \
                     (apt-get install aravis-tools); build without them with \
                     --no-default-features --features registration"
                )
            });
        FakeCamera { child, log }
    }

    fn log(&self) -> String {
        std::fs::read_to_string(self.log.path()).unwrap_or_default()
    }

    /// Opens the fake camera once it answers (by address: no discovery broadcast needed).
    fn open(&mut self, options: AravisOptions) -> AravisCamera {
        let start = Instant::now();
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!("{FAKE} exited ({status}) before answering: {}", self.log());
            }
            match AravisCamera::open(Some("127.0.0.1"), options.clone()) {
                Ok(cam) => return cam,
                Err(e) if start.elapsed() < Duration::from_secs(20) => {
                    let _ = e;
                    std::thread::sleep(Duration::from_millis(200));
                }
                Err(e) => panic!(
                    "{FAKE} did not answer on 127.0.0.1 within 20 s: {}\n{}",
                    e.chain(),
                    self.log()
                ),
            }
        }
    }
}

fn lock() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner())
}

fn check_frame(f: &Frame, exposure_us: u32) {
    assert_eq!(
        (f.width, f.height),
        (512, 512),
        "the fake camera's default size"
    );
    assert_eq!(f.channels, 1);
    assert_eq!(f.data.len(), 512 * 512);
    assert_eq!(f.exposure_us, exposure_us);
    let (lo, hi) = (f.data.iter().min().unwrap(), f.data.iter().max().unwrap());
    assert!(lo < hi, "a constant frame ({lo})");
    assert!(*hi <= f.max_value(), "{hi} above {}-bit", f.bit_depth);
}

#[test]
fn aravis_captures_linear_frames_at_set_exposures_from_the_fake_camera() {
    let _turn = lock();
    let mut fake = FakeCamera::start();
    let mut cam = fake.open(AravisOptions::default());
    let d = cam.describe();
    assert!(d.contains(SERIAL), "{d}");
    assert!(cam.is_triggered(), "the fake camera has a software trigger");
    // The fake camera offers Mono16 and Mono8: the deeper one wins.
    assert_eq!(cam.format().name, "Mono16", "{d}");

    let mut frames = Vec::new();
    for exposure in [10_000, 40_000, 20_000] {
        let f = cam
            .capture(exposure)
            .unwrap_or_else(|e| panic!("{}", e.chain()));
        assert_eq!(f.bit_depth, 16);
        check_frame(&f, exposure);
        frames.push(f);
    }
    // Three frames, not one frame three times.
    assert_ne!(frames[0].data, frames[1].data);
    println!(
        "{d}: 3 frames, means {:?}",
        frames.iter().map(mean).collect::<Vec<_>>()
    );
}

fn mean(f: &Frame) -> f64 {
    f.data.iter().map(|&v| f64::from(v)).sum::<f64>() / f.data.len() as f64
}

#[test]
fn aravis_opens_through_the_spec_and_refuses_bad_requests() {
    let _turn = lock();
    let mut fake = FakeCamera::start();
    // Wait until it answers, then hand it over to the spec (one controller at a time).
    drop(fake.open(AravisOptions::default()));
    // By address: a device id needs discovery, whose broadcast answer may name an interface the
    // stream cannot reach from loopback.
    let mut cam = open_spec("aravis:127.0.0.1").unwrap_or_else(|e| panic!("{}", e.chain()));
    let d = cam.describe();
    assert!(d.contains(SERIAL) && d.contains("127.0.0.1"), "{d}");
    let f = cam
        .capture(15_000)
        .unwrap_or_else(|e| panic!("{}", e.chain()));
    check_frame(&f, 15_000);

    let e = cam.capture(u32::MAX).unwrap_err().to_string();
    assert!(e.contains("outside the range"), "{e}");
    drop(cam);

    let e = AravisCamera::open(
        Some("127.0.0.1"),
        AravisOptions {
            pixel_format: Some("BayerRG8".into()),
            ..AravisOptions::default()
        },
    )
    .err()
    .expect("a Bayer format is refused")
    .to_string();
    assert!(e.contains("BayerRG8") && e.contains("decode"), "{e}");

    let e = AravisCamera::open(
        Some("127.0.0.1"),
        AravisOptions {
            pixel_format: Some("Mono12p".into()),
            ..AravisOptions::default()
        },
    )
    .err()
    .expect("a format the camera lacks is refused")
    .to_string();
    assert!(e.contains("does not offer") && e.contains("Mono16"), "{e}");
}

#[test]
fn aravis_single_frame_mode_and_8_bit_frames() {
    let _turn = lock();
    let mut fake = FakeCamera::start();
    let mut cam = fake.open(AravisOptions {
        pixel_format: Some("Mono8".into()),
        software_trigger: false,
        ..AravisOptions::default()
    });
    assert!(!cam.is_triggered());
    for exposure in [5_000, 30_000] {
        let f = cam
            .capture(exposure)
            .unwrap_or_else(|e| panic!("{}", e.chain()));
        assert_eq!(f.bit_depth, 8);
        check_frame(&f, exposure);
    }
}

#[test]
fn aravis_names_the_camera_it_cannot_find() {
    let _turn = lock();
    // No fake camera runs now, and no real camera has this id.
    let e = open_spec("aravis:Nobody-Here-0000")
        .err()
        .expect("no such camera")
        .to_string();
    assert!(
        e.contains("Nobody-Here-0000") && e.contains("arv-tool-0.8"),
        "{e}"
    );
}

/// The Aravis camera of a scan whose fake camera is stopped before its `stop_at`-th capture (0-based):
/// a camera that goes away mid-scan, at a frame fixed by the count, not by a clock.
struct StoppedMidScan<'a> {
    inner: AravisCamera,
    fake: &'a mut FakeCamera,
    captures: u32,
    stop_at: u32,
}

impl Camera for StoppedMidScan<'_> {
    fn describe(&self) -> String {
        self.inner.describe()
    }
    fn capture(&mut self, exposure_us: u32) -> abtf_capture::Result<Frame> {
        if self.captures == self.stop_at {
            let _ = self.fake.child.kill();
            let _ = self.fake.child.wait();
        }
        self.captures += 1;
        self.inner.capture(exposure_us)
    }
}

impl abtf_capture::scan::ScanCamera for StoppedMidScan<'_> {}

#[test]
fn a_camera_stopped_mid_scan_is_retaken_then_stops_the_scan_clearly_and_the_scan_resumes() {
    use abtf_capture::rig::{spawn_pty, EmulatorConfig, Rig, RigOptions};
    use abtf_capture::scan::{
        scan, schedule, AnyCamera, ScanOptions, ScheduleOptions, CAMERA_RETAKES,
    };
    use abtf_capture::session::{CameraInfo, ScheduleRoi};

    let _turn = lock();
    // No duty-cycle limit: a camera timing out keeps an LED lit far longer than a frame does.
    let emu = spawn_pty(EmulatorConfig {
        duty: abtf_capture::rig::safety::DutyLimit {
            max_fraction: 1.0,
            window: Duration::from_secs(1),
        },
        watchdog: Duration::from_secs(2),
        ..EmulatorConfig::fast()
    })
    .unwrap();
    let rig = Rig::open(emu.port_path(), RigOptions::default()).unwrap();
    let mut fake = FakeCamera::start();
    let cam = fake.open(AravisOptions {
        frame_timeout: Duration::from_millis(500),
        ..AravisOptions::default()
    });
    let info = CameraInfo {
        description: cam.describe(),
        width: 512,
        height: 512,
        bit_depth: 16,
    };
    let schedule = schedule(
        rig.identity(),
        &info,
        &ScheduleOptions {
            name: "aravis".into(),
            rotations: 2,
            leds: Some(2),
            exposure_us: 5_000,
            bracket_us: Vec::new(),
            dark_frames: 1,
            roi: ScheduleRoi {
                x: 128,
                y: 128,
                width: 256,
                height: 256,
            },
            counts_per_unit_per_us: 1.0,
            centre_px: None,
            size_mm: None,
            arc_azimuth_deg: 0.0,
            target: None,
        },
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("s");
    let opts = ScanOptions {
        quiet: true,
        ..ScanOptions::default()
    };
    let mut stopped = StoppedMidScan {
        inner: cam,
        fake: &mut fake,
        captures: 0,
        stop_at: 3,
    };
    let err = scan(&rig, &mut stopped, false, &schedule, &session, &opts)
        .unwrap_err()
        .chain();
    assert_eq!(stopped.captures, 3 + 1 + CAMERA_RETAKES, "bounded retakes");
    drop(stopped);
    assert!(
        err.contains("frame 3") && err.contains("the camera failed 4 times in a row"),
        "{err}"
    );
    assert!(
        err.contains("run the same command again to resume"),
        "{err}"
    );
    assert!(
        err.contains("ABTF01") || err.contains("127.0.0.1"),
        "names the camera: {err}"
    );
    let (state, dark) = emu.wait_for(Duration::from_secs(2), |s| s.led.is_none());
    assert!(dark, "an LED is lit after the camera stopped: {state:?}");

    // The camera is back: the same command finishes the session.
    let mut fake = FakeCamera::start();
    let cam = fake.open(AravisOptions::default());
    let mut camera = AnyCamera(Box::new(cam));
    let report = scan(&rig, &mut camera, false, &schedule, &session, &opts)
        .unwrap_or_else(|e| panic!("{}", e.chain()));
    assert_eq!(report.resumed_from, 3);
    assert_eq!(report.resumed_from + report.captured, report.scheduled);
    abtf_capture::session::Session::open(&session).unwrap();
}
