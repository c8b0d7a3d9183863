//! The host against an emulated rig that misbehaves: every fault is either recovered from or reported
//! clearly, and every failing scenario ends with the LEDs dark.

mod rig_support;

use std::time::{Duration, Instant};

use abtf_capture::rig::{Rig, RigError, RigOptions};
use rig_support::{assert_leds_go_dark, connected, emulator, fast_opts};

fn patient_opts() -> RigOptions {
    RigOptions {
        retries: 8,
        ..fast_opts()
    }
}

#[test]
fn corrupt_checksums_and_dropped_bytes_are_recovered_by_resending_idempotent_commands() {
    let emu = emulator("");
    let rig = Rig::open(emu.port_path(), patient_opts()).unwrap();
    rig.home().unwrap();
    emu.set_faults("corrupt=0.1,drop-bytes=0.002,seed=11".parse().unwrap());
    for i in 0..12 {
        let target = 15.0 * i as f64;
        assert_eq!(rig.rotate_to(target).unwrap(), target);
        rig.led_on(i % 20, 0.5).unwrap();
        assert_eq!(emu.state().led, Some((i % 20, 0.5)));
        rig.all_off().unwrap();
    }
    assert!(rig.status().unwrap().homed);
    let stats = rig.stats();
    let truth = emu.state();
    assert!(stats.resends > 0, "{stats:?}");
    assert!(truth.bad_frames > 0, "{truth:?}");
    assert_eq!(truth.rotations, 12, "a re-sent ROTATE never moved twice");
    assert!(truth.duplicates_answered > 0, "{truth:?}");
    assert_eq!(truth.led, None);
}

#[test]
fn a_frame_with_a_bad_checksum_gets_no_answer_and_a_non_idempotent_command_is_sent_once() {
    let (emu, rig) = connected("");
    rig.home().unwrap();
    let executed = emu.state().executed;
    emu.set_faults("corrupt=1".parse().unwrap());
    let err = rig.reset().unwrap_err();
    assert!(
        matches!(err, RigError::Timeout { tries: 1, .. }),
        "RESET is not retried: {err}"
    );
    let err = rig.status().unwrap_err();
    assert!(matches!(err, RigError::Timeout { tries: 4, .. }), "{err}");
    assert!(
        err.to_string()
            .contains("no reply from the rig within 100 ms (4 tries)"),
        "{err}"
    );
    assert_eq!(
        emu.state().executed,
        executed,
        "no corrupted frame was executed"
    );
    assert!(emu.state().homed);
}

#[test]
fn delayed_replies_within_the_timeout_succeed() {
    // 40 ms late against a 2 s timeout: "within" however busy the machine is.
    let emu = emulator("delay-ms=40");
    let rig = Rig::open(
        emu.port_path(),
        RigOptions {
            reply_timeout: Duration::from_secs(2),
            ..fast_opts()
        },
    )
    .unwrap();
    let start = Instant::now();
    rig.status().unwrap();
    assert!(start.elapsed() >= Duration::from_millis(40));
    rig.home().unwrap();
    assert_eq!(rig.rotate_to(45.0).unwrap(), 45.0);
    assert_eq!(rig.stats().resends, 0, "{:?}", rig.stats());
    assert_eq!(emu.state().angle_deg, 45.0);
}

#[test]
fn replies_delayed_beyond_the_timeout_fail_clearly_and_late_replies_are_ignored() {
    let (emu, rig) = connected("");
    rig.led_on(2, 0.5).unwrap();
    emu.set_faults("delay-ms=500".parse().unwrap());
    let err = rig.status().unwrap_err();
    assert!(matches!(err, RigError::Timeout { .. }), "{err}");
    assert!(
        err.to_string().starts_with("STATUS: no reply from the rig"),
        "{err}"
    );
    // The failure switched the LEDs off: the OFF was executed, only its reply is late.
    assert_leds_go_dark(&emu, Duration::from_secs(2));
    emu.set_faults("".parse().unwrap());
    // The late answers arrive 500 ms after their tries (later on a busy machine): wait for them.
    let until = Instant::now() + Duration::from_secs(10);
    while rig.stats().stale_replies < 4 && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        rig.stats().stale_replies >= 4,
        "late answers found nobody: {:?}",
        rig.stats()
    );
    assert!(
        !rig.status().unwrap().moving,
        "the host works again once replies are timely"
    );
}

#[test]
fn backlash_is_reported_truthfully() {
    let (emu, rig) = connected("backlash=0.05");
    rig.home().unwrap();
    let mut differed = 0;
    for i in 1..=10 {
        let commanded = 30.0 * i as f64;
        let reached = rig.rotate_to(commanded).unwrap();
        let t = emu.state();
        assert_eq!(
            reached, t.angle_deg,
            "the reply is where the table really is"
        );
        assert_eq!(t.commanded_deg, commanded);
        assert!(
            (reached - commanded).abs() <= 0.05 + 1e-9,
            "{reached} vs {commanded}"
        );
        if reached != commanded {
            differed += 1;
        }
    }
    assert!(differed >= 5, "backlash moved only {differed} of 10 moves");
}

#[test]
fn a_stalled_table_is_a_clear_error_with_where_it_stopped() {
    let (emu, rig) = connected("stall-at=2");
    rig.home().unwrap();
    rig.rotate_to(90.0).unwrap();
    rig.led_on(3, 1.0).unwrap();
    let err = rig.rotate_to(180.0).unwrap_err();
    let RigError::Stalled {
        commanded_deg,
        stopped_deg,
        ..
    } = err
    else {
        panic!("expected a stall, got {err}");
    };
    assert_eq!(commanded_deg, 180.0);
    assert!(
        (stopped_deg - 135.0).abs() < 0.02,
        "half-way: {stopped_deg}"
    );
    assert_eq!(emu.state().angle_deg, stopped_deg);
    assert!(err.to_string().contains("stalled at 135.00°"), "{err}");
    assert!(
        err.to_string().contains("check for an obstruction"),
        "{err}"
    );
    assert_eq!(emu.state().led, None);
    // The next move goes through.
    assert_eq!(rig.rotate_to(180.0).unwrap(), 180.0);
}

#[test]
fn a_failed_led_is_a_clear_error_and_stays_dark() {
    let (emu, rig) = connected("led-fail=7");
    rig.led_on(6, 1.0).unwrap();
    let err = rig.led_on(7, 1.0).unwrap_err();
    assert!(matches!(err, RigError::LedFailed { led: 7, .. }), "{err}");
    assert!(err.to_string().starts_with("LED 7 failed"), "{err}");
    assert_eq!(emu.state().led, None);
    rig.led_on(8, 1.0).unwrap();
    assert_eq!(emu.state().led, Some((8, 1.0)));
}

#[test]
fn a_disconnect_mid_scan_is_a_clear_lost_the_rig_error_and_the_watchdog_darkens_the_leds() {
    let (emu, rig) = connected("");
    rig.home().unwrap();
    emu.set_faults("disconnect-after=5".parse().unwrap());
    let mut failure = None;
    for i in 0..20 {
        let step = rig
            .rotate_to(10.0 * i as f64)
            .and_then(|_| rig.led_on(i % 20, 1.0));
        if let Err(e) = step {
            failure = Some(e);
            break;
        }
    }
    let err = failure.expect("the rig hung up within 5 commands");
    assert!(err.is_lost(), "{err}");
    let text = err.to_string();
    assert!(text.starts_with("lost the rig on /dev/pts/"), "{text}");
    assert!(text.contains("check the USB cable"), "{text}");
    let again = rig.status().unwrap_err();
    assert!(again.is_lost(), "every later call says so at once: {again}");
    assert!(!emu.state().connected);
    // The host cannot reach the rig any more: the controller's watchdog is what darkens the LEDs.
    let lit_at_hang_up = emu.state().led.is_some();
    assert_leds_go_dark(&emu, Duration::from_millis(800));
    if lit_at_hang_up {
        assert_eq!(emu.state().watchdog_trips, 1);
    }
    drop(rig);
}
