//! The host never takes a wrong angle for the table's position and never panics on a number from the
//! firmware (PROTOCOL.md §2.6, §3, §7): protocol versions are negotiated, every reported position is
//! checked against the commanded one, and every number in a reply is validated.

mod rig_support;

use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;
use std::time::Duration;

use abtf_capture::rig::client::{interpret_reply, reported_position_range};
use abtf_capture::rig::command::{Command, Fields, Reply};
use abtf_capture::rig::frame::{self, FrameKind};
use abtf_capture::rig::{spawn_pty, EmulatorConfig, Identity, Rig, RigError, RigOptions, Status};
use rig_support::{assert_leds_go_dark, connected, fast_opts};

const PRODUCTION_IDENTIFY: &str =
    "proto=2 fw=test/1 leds=2 steps=36000 min=0 max=35999 speed=9000 \
     maxint=1000 wd=2000 duty=25/20000 elev=225,675";

fn identity() -> Identity {
    Identity::from_fields(&Fields::parse(PRODUCTION_IDENTIFY)).unwrap()
}

/// IDENTIFY's fields with `key` replaced by `value`.
fn identify_with(key: &str, value: &str) -> Fields {
    let mut f = Fields::parse(PRODUCTION_IDENTIFY);
    for (k, v) in &mut f.0 {
        if k == key {
            *v = value.to_string();
        }
    }
    f
}

#[test]
fn a_version_1_controller_is_named_with_the_update_it_needs() {
    let emu = spawn_pty(EmulatorConfig {
        protocol: 1,
        ..EmulatorConfig::fast()
    })
    .unwrap();
    let err = Rig::open(emu.port_path(), fast_opts())
        .err()
        .expect("a v1 controller is refused");
    assert!(matches!(err, RigError::OldProtocol { .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains("speaks ABTF rig protocol 1"), "{text}");
    assert!(text.contains("firmware abtf-emu/"), "{text}");
    assert!(
        text.contains("update the controller's firmware to protocol 2"),
        "{text}"
    );
    assert_eq!(emu.state().executed, 1, "only the v1 IDENTIFY was executed");
    assert_eq!(emu.state().led, None);
}

#[test]
fn a_silent_line_is_still_a_timeout_not_an_old_controller() {
    let emu = spawn_pty(EmulatorConfig::fast().with_faults("corrupt=1".parse().unwrap())).unwrap();
    let err = Rig::open(emu.port_path(), fast_opts()).err().unwrap();
    assert!(matches!(err, RigError::Timeout { .. }), "{err}");
}

#[test]
fn a_misreported_position_is_asked_again_and_the_confirmed_one_is_used() {
    // The 2nd ROTATE's DONE says pos=900 for 9000 steps (a digit lost): STATUS tells the truth.
    let (emu, rig) = connected("misreport=2");
    rig.home().unwrap();
    assert_eq!(rig.rotate_to(45.0).unwrap(), 45.0);
    assert_eq!(rig.rotate_to(90.0).unwrap(), 90.0, "STATUS's position");
    assert_eq!(rig.stats().position_rechecks, 1);
    assert_eq!(emu.state().angle_deg, 90.0);
    assert_eq!(rig.rotate_to(120.0).unwrap(), 120.0);
    assert_eq!(rig.stats().position_rechecks, 1);
}

#[test]
fn a_misreport_inside_the_tolerance_is_caught_by_the_status_that_confirms_every_move() {
    // Backlash leaves the table off 0 at the first ROTATE; its DONE loses a digit (pos=-2 for -24, say),
    // still within 0.5° of the target: only a second frame can tell.
    let (emu, rig) = connected("misreport=1,backlash=0.3,seed=4");
    rig.home().unwrap();
    let reached = rig.rotate_to(0.0).unwrap();
    let truth = emu.state().angle_deg;
    assert!(
        truth.abs() > 0.05,
        "the seed leaves the table off 0: {truth}"
    );
    assert_eq!(reached, truth);
    assert_eq!(rig.stats().position_rechecks, 1);
}

#[test]
fn a_table_that_stands_off_its_target_is_an_error_with_the_leds_off() {
    // 2° of backlash on a host that allows 0.5°: DONE and STATUS agree, and both are off.
    let (emu, rig) = connected("backlash=2,seed=3");
    rig.home().unwrap();
    let mut refused = None;
    for i in 1..=20 {
        rig.led_on(1, 1.0).unwrap();
        match rig.rotate_to(10.0 * i as f64) {
            Ok(reached) => assert!((reached - 10.0 * i as f64).abs() <= 0.5, "{reached}"),
            Err(e) => {
                refused = Some((i, e));
                break;
            }
        }
    }
    let (i, err) = refused.expect("some move lands more than 0.5° off");
    assert!(matches!(err, RigError::ImplausiblePosition { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains(&format!("sent to {:.3}°", 10.0 * i as f64)),
        "{text}"
    );
    assert!(text.contains("tolerance ±0.5°"), "{text}");
    assert!(text.contains("nothing was recorded"), "{text}");
    assert_leds_go_dark(&emu, Duration::from_secs(2));
    // With the rig's real backlash as tolerance the same move is confirmed.
    drop(rig);
    let rig = Rig::open(
        emu.port_path(),
        RigOptions {
            position_tolerance_deg: 2.01,
            ..fast_opts()
        },
    )
    .unwrap();
    rig.home().unwrap();
    let reached = rig.rotate_to(10.0 * i as f64).unwrap();
    assert!((reached - emu.state().angle_deg).abs() < 1e-9);
}

#[test]
fn identify_refuses_nan_infinities_overflow_and_impossible_values_naming_the_field() {
    let cases = [
        ("speed", "NaN", "speed=NaN"),
        ("speed", "inf", "speed=inf"),
        ("speed", "1e-300", "speed=1e-300"),
        ("speed", "0", "speed=0"),
        ("speed", "-9000", "speed=-9000"),
        (
            "speed",
            "99999999999999999999999",
            "speed=99999999999999999999999",
        ),
        ("steps", "0", "steps=0"),
        ("leds", "4294967297", "leds=4294967297"),
        ("wd", "0", "wd=0"),
        ("wd", "+2000", "wd=+2000"),
        ("maxint", "1.5", "maxint=1.5"),
        ("min", "-99999999999", "min=-99999999999"),
    ];
    for (key, value, named) in cases {
        let err = Identity::from_fields(&identify_with(key, value)).unwrap_err();
        assert!(err.contains(named), "{key}={value}: {err}");
    }
    for duty in ["NaN/20000", "0/20000", "101/20000", "25/0", "25/inf", "25"] {
        let err = Identity::from_fields(&identify_with("duty", duty)).unwrap_err();
        assert!(err.contains(&format!("duty={duty}")), "{err}");
    }
    for elev in ["225,NaN", "225,-1", "225,9001", "225"] {
        assert!(
            Identity::from_fields(&identify_with("elev", elev)).is_err(),
            "{elev}"
        );
    }
    assert!(Identity::from_fields(&identify_with("max", "-5")).is_err());
}

#[test]
fn replies_with_bad_numbers_are_protocol_errors_never_panics() {
    let id = identity();
    let rotate = Command::Rotate { steps: 9000 };
    let cases = [
        (
            Command::Led {
                index: 1,
                intensity: 9,
            },
            "NAK DUTY wait_ms=NaN",
            "wait_ms=NaN",
        ),
        (
            Command::Led {
                index: 1,
                intensity: 9,
            },
            "NAK DUTY wait_ms=1e300",
            "wait_ms=1e300",
        ),
        (
            Command::Led {
                index: 1,
                intensity: 9,
            },
            "NAK DUTY wait_ms=-5",
            "wait_ms=-5",
        ),
        (rotate, "ERR STALL pos=inf", "pos=inf"),
        (rotate, "ERR STALL pos=99999999999999", "pos=99999999999999"),
    ];
    for (cmd, body, named) in cases {
        let err = interpret_reply(&id, cmd, Reply::parse(body).unwrap()).unwrap_err();
        assert!(matches!(err, RigError::Protocol { .. }), "{body}: {err}");
        assert!(err.to_string().contains(named), "{body}: {err}");
    }
    let status = |text: &str| Status::from_fields(&id, &Fields::parse(text));
    let good = "pos=9003 target=9000 moving=0 homed=1 led=1:500 estop=0 wd_trips=0";
    assert_eq!(status(good).unwrap().position_steps, 9003);
    for bad in [
        good.replace("pos=9003", "pos=NaN"),
        good.replace("pos=9003", "pos=1e9"),
        good.replace("moving=0", "moving=2"),
        good.replace("led=1:500", "led=7:500"),
        good.replace("led=1:500", "led=1:1001"),
        good.replace("wd_trips=0", "wd_trips=-1"),
    ] {
        assert!(status(&bad).is_err(), "{bad}");
    }
    assert!(
        reported_position_range(&id).contains(&-12),
        "backlash below 0"
    );
}

/// A controller on a socket that answers IDENTIFY with `identify` and everything else with DONE.
fn scripted_controller(identify: &'static str) -> UnixStream {
    let (host, rig) = UnixStream::pair().unwrap();
    std::thread::spawn(move || {
        let mut out = rig.try_clone().unwrap();
        for line in BufReader::new(rig).lines() {
            let Ok(line) = line else { return };
            let Ok(f) = frame::decode(line.as_bytes()) else {
                continue;
            };
            let FrameKind::Command(seq) = f.kind else {
                continue;
            };
            let reply = if f.body == "IDENTIFY" {
                format!("DONE {identify}")
            } else {
                "DONE".to_string()
            };
            let _ = out.write_all(frame::encode(FrameKind::Reply(seq), &reply).as_bytes());
        }
    });
    host
}

#[test]
fn a_controller_reporting_speed_nan_is_refused_at_open_without_a_panic() {
    let port = scripted_controller(
        "proto=2 fw=bad/1 leds=1 steps=36000 min=0 max=35999 speed=NaN maxint=1000 wd=2000 \
         duty=25/20000 elev=225",
    );
    port.set_read_timeout(Some(Duration::from_millis(20)))
        .unwrap();
    let writer = port.try_clone().unwrap();
    let err = Rig::over(port, writer, "scripted", fast_opts())
        .err()
        .expect("refused");
    assert!(matches!(err, RigError::Protocol { .. }), "{err}");
    assert!(err.to_string().contains("speed=NaN"), "{err}");
}
