//! The host and the emulated rig on a clean line: what a scan relies on.

mod rig_support;

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use abtf_capture::rig::frame::{self, FrameKind, LineAssembler};
use abtf_capture::rig::{Rig, RigError};
use rig_support::{connected, emulator, fast_opts};

#[test]
fn identify_reports_twenty_equiangular_leds_and_the_table_resolution() {
    let (_emu, rig) = connected("");
    let id = rig.identity();
    assert_eq!(id.protocol, 2);
    assert!(id.firmware.starts_with("abtf-emu/"));
    assert_eq!(id.leds, 20);
    assert_eq!(id.steps_per_rev, 36_000);
    assert_eq!((id.min_steps, id.max_steps), (0, 35_999));
    assert_eq!(id.max_intensity, 1000);
    for (i, e) in id.elevations_deg.iter().enumerate() {
        assert!(
            (e - (i as f64 + 0.5) * 4.5).abs() < 0.006,
            "LED {i} at {e}°"
        );
    }
    assert_eq!(id.watchdog, Duration::from_millis(300));
    assert_eq!(id.duty.max_fraction, 0.5);
    assert_eq!(rig.identify().unwrap(), *id);
}

#[test]
fn home_rotate_and_led_round_trip_matches_the_true_state() {
    let (emu, rig) = connected("");
    assert!(!emu.state().homed);
    assert_eq!(rig.home().unwrap(), 0.0);
    assert!(emu.state().homed);
    let reached = rig.rotate_to(90.0).unwrap();
    assert_eq!(reached, 90.0);
    let t = emu.state();
    assert_eq!(
        (t.angle_deg, t.commanded_deg, t.moving),
        (90.0, 90.0, false)
    );

    rig.led_on(7, 0.5).unwrap();
    let t = emu.state();
    assert_eq!(t.led, Some((7, 0.5)));
    assert_eq!(t.led_elevation_deg, Some(33.75));
    let status = rig.status().unwrap();
    assert_eq!(status.led, Some((7, 0.5)));
    assert_eq!(
        (status.angle_deg, status.homed, status.moving),
        (90.0, true, false)
    );

    rig.led_on(8, 1.0).unwrap();
    assert_eq!(
        emu.state().led,
        Some((8, 1.0)),
        "lighting one LED darkens the other"
    );
    rig.all_off().unwrap();
    assert_eq!(emu.state().led, None);
}

#[test]
fn done_comes_after_the_table_has_moved_at_its_finite_speed() {
    let (emu, rig) = connected("");
    rig.home().unwrap();
    let start = Instant::now();
    rig.rotate_to(180.0).unwrap();
    // 180° at 3600°/s takes 50 ms; DONE cannot come sooner.
    assert!(
        start.elapsed() >= Duration::from_millis(45),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(emu.state().angle_deg, 180.0);
}

#[test]
fn rotate_before_home_is_refused_by_the_host_and_by_the_firmware() {
    let (emu, rig) = connected("");
    let err = rig.rotate_to(10.0).unwrap_err();
    assert!(matches!(err, RigError::NotHomed { .. }), "{err}");
    assert!(err.to_string().contains("call home() first"), "{err}");
    assert_eq!(emu.state().rotations, 0, "the host sent nothing");

    // The firmware refuses too, for a host that skips the check (the port is exclusive: close ours).
    drop(rig);
    let reply = raw_exchange(&emu, 4242, "ROTATE 1000");
    assert_eq!(reply, "NAK NOT_HOMED send HOME first");
    assert_eq!(emu.state().rotations, 0);
}

#[test]
fn angles_outside_the_table_range_are_refused_before_sending() {
    let (_emu, rig) = connected("");
    rig.home().unwrap();
    for bad in [-1.0, 360.0, f64::NAN] {
        let err = rig.rotate_to(bad).unwrap_err();
        assert!(matches!(err, RigError::InvalidArgument(_)), "{bad}: {err}");
    }
    assert!(matches!(
        rig.led_on(20, 0.5),
        Err(RigError::InvalidArgument(_))
    ));
    assert!(matches!(
        rig.led_on(0, 1.5),
        Err(RigError::InvalidArgument(_))
    ));
}

/// Opens the emulator's pty by hand, sends `$<seq> <body>` and returns the final reply's body.
fn raw_exchange(emu: &abtf_capture::rig::EmulatorHandle, seq: u16, body: &str) -> String {
    let mut port = serialport::new(emu.port_path().to_string_lossy(), 115_200)
        .timeout(Duration::from_millis(20))
        .open_native()
        .unwrap();
    raw_send(&mut port, seq, body)
}

fn raw_send(port: &mut serialport::TTYPort, seq: u16, body: &str) -> String {
    port.write_all(frame::encode(FrameKind::Command(seq), body).as_bytes())
        .unwrap();
    let mut asm = LineAssembler::new();
    let mut buf = [0u8; 256];
    let until = Instant::now() + Duration::from_secs(2);
    while Instant::now() < until {
        let n = match port.read(&mut buf) {
            Ok(n) => n,
            Err(_) => continue,
        };
        for line in asm.push(&buf[..n]) {
            if let frame::Line::Complete(bytes) = line {
                let f = frame::decode(&bytes).unwrap();
                if f.kind == FrameKind::Reply(seq) && f.body != "ACK" {
                    return f.body;
                }
            }
        }
    }
    panic!("no final reply to {body}");
}

#[test]
fn a_repeated_sequence_number_gets_the_cached_reply_without_executing_again() {
    let emu = emulator("");
    let mut port = serialport::new(emu.port_path().to_string_lossy(), 115_200)
        .timeout(Duration::from_millis(20))
        .open_native()
        .unwrap();
    assert_eq!(raw_send(&mut port, 10, "HOME"), "DONE pos=0");
    assert_eq!(raw_send(&mut port, 11, "ROTATE 9000"), "DONE pos=9000");
    let before = emu.state();
    assert_eq!(before.rotations, 1);

    // The same seq and command again: the cached DONE, no second move.
    assert_eq!(raw_send(&mut port, 11, "ROTATE 9000"), "DONE pos=9000");
    assert_eq!(raw_send(&mut port, 12, "LED 3 500"), "DONE led=3 int=500");
    assert_eq!(raw_send(&mut port, 12, "LED 3 500"), "DONE led=3 int=500");
    let after = emu.state();
    assert_eq!(after.rotations, 1);
    assert_eq!(after.led_switch_ons, 1);
    assert_eq!(
        after.executed,
        before.executed + 1,
        "only the first LED 3 500 ran"
    );
    assert_eq!(after.duplicates_answered, 2);

    // The same seq with another command is a wrapped counter: executed afresh.
    assert_eq!(raw_send(&mut port, 11, "ROTATE 18000"), "DONE pos=18000");
    assert_eq!(emu.state().rotations, 2);
    assert_eq!(raw_send(&mut port, 13, "OFF"), "DONE");
}

#[test]
fn dropping_the_rig_switches_the_leds_off() {
    let (emu, rig) = connected("");
    rig.led_on(2, 0.25).unwrap();
    assert_eq!(emu.state().led, Some((2, 0.25)));
    drop(rig);
    assert_eq!(emu.state().led, None, "Drop sends OFF before it returns");
    assert_eq!(emu.state().watchdog_trips, 0);
}

#[test]
fn a_panic_inside_a_closure_holding_the_rig_switches_the_leds_off() {
    let emu = emulator("");
    let path = emu.port_path().to_path_buf();
    let result = std::panic::catch_unwind(move || {
        let rig = Rig::open(&path, fast_opts()).unwrap();
        rig.led_on(5, 1.0).unwrap();
        panic!("scan code failed while LED 5 was lit");
    });
    assert!(result.is_err());
    assert_eq!(emu.state().led, None);
    assert_eq!(
        emu.state().watchdog_trips,
        0,
        "the guard, not the watchdog, switched it off"
    );
}

#[test]
fn an_error_switches_the_leds_off_before_it_is_returned() {
    let (emu, rig) = connected("");
    rig.home().unwrap();
    rig.led_on(1, 0.5).unwrap();
    // LED 4 fails open-circuit from now on.
    emu.set_faults("led-fail=4".parse().unwrap());
    let err = rig.led_on(4, 0.5).unwrap_err();
    assert!(matches!(err, RigError::LedFailed { led: 4, .. }), "{err}");
    assert_eq!(emu.state().led, None);
}

#[test]
fn the_heartbeat_keeps_an_idle_lit_led_on_past_the_watchdog_period() {
    let (emu, rig) = connected("");
    rig.led_on(0, 0.1).unwrap();
    // Three watchdog periods of silence from the caller; the heartbeat thread keeps talking.
    std::thread::sleep(Duration::from_millis(400));
    let t = emu.state();
    assert_eq!(t.watchdog_trips, 0, "{t:?}");
    assert_eq!(t.led, Some((0, 0.1)));
    assert!(rig.stats().heartbeats >= 3, "{:?}", rig.stats());
    rig.all_off().unwrap();
}

#[test]
fn emergency_off_latches_until_home() {
    let (emu, rig) = connected("");
    rig.home().unwrap();
    rig.led_on(3, 1.0).unwrap();
    rig.emergency_off().unwrap();
    let t = emu.state();
    assert!(t.emergency);
    assert_eq!(t.led, None);
    assert!(matches!(
        rig.led_on(3, 1.0),
        Err(RigError::EmergencyLatched { .. })
    ));
    assert!(matches!(
        rig.rotate_to(5.0),
        Err(RigError::EmergencyLatched { .. })
    ));
    assert!(rig.status().unwrap().emergency);
    rig.home().unwrap();
    assert!(!emu.state().emergency);
    rig.rotate_to(5.0).unwrap();
}

#[test]
fn reset_returns_the_rig_to_power_on_state() {
    let (emu, rig) = connected("");
    rig.home().unwrap();
    rig.emergency_off().unwrap();
    rig.reset().unwrap();
    let t = emu.state();
    assert!(!t.homed && !t.emergency);
    assert!(matches!(rig.rotate_to(5.0), Err(RigError::NotHomed { .. })));
}

#[test]
fn the_duty_cycle_limit_refuses_an_exhausted_led_and_says_how_long_to_wait() {
    let (emu, rig) = connected("");
    // Budget: 50 % of 1 s at the firmware, 90 % of that (450 ms) at the host.
    rig.led_on(6, 1.0).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let events = rig.take_events();
    assert!(
        events
            .iter()
            .any(|e| matches!(e, abtf_capture::rig::command::Event::Duty { led: 6 })),
        "the heartbeat cut LED 6 at its budget: {events:?}"
    );
    assert_eq!(
        emu.state().led,
        None,
        "the host cut LED 6 before the firmware had to"
    );
    assert_eq!(emu.state().duty_cutoffs, 0);

    let err = rig.led_on(6, 1.0).unwrap_err();
    let wait = err
        .retry_after()
        .expect("a duty-cycle refusal says how long to wait");
    assert!(matches!(err, RigError::DutyCycle { led: 6, .. }), "{err}");
    assert!(
        wait > Duration::ZERO && wait <= Duration::from_millis(1000),
        "{wait:?}"
    );
    assert!(err.to_string().contains("wait"), "{err}");
    // Another LED has its own budget.
    rig.led_on(7, 1.0).unwrap();
    rig.all_off().unwrap();
    std::thread::sleep(wait);
    rig.led_on(6, 1.0).unwrap();
    rig.all_off().unwrap();
}
