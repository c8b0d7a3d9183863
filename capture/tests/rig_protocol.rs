//! The rig protocol's text layer as a specification: framing, checksums, parsing, and the firmware
//! model's answers, without a serial port.

use std::time::{Duration, Instant};

use abtf_capture::rig::command::{Command, Event, Fields, NakReason, Reply};
use abtf_capture::rig::emulator::{EmulatorConfig, Firmware};
use abtf_capture::rig::frame::{
    crc32c, crc8, decode, decode_with, encode, encode_with, next_seq, Frame, FrameError, FrameKind,
    Framing, Line, LineAssembler, MAX_LINE_LEN,
};
use proptest::prelude::*;

fn line(text: &str) -> Vec<u8> {
    text.trim_end_matches('\n').as_bytes().to_vec()
}

/// A version 2 line with its length and CRC-32C, computed here from the spec (PROTOCOL.md §2.2).
fn framed(text: &str) -> String {
    let head = format!("{text}*{:02X}", text.len());
    format!("{head}{:08X}", crc32c(head.as_bytes()))
}

#[test]
fn crc32c_is_castagnoli_with_check_value_e3069283_and_covers_the_length() {
    assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    assert_eq!(crc32c(b""), 0x0000_0000);
    assert_eq!(
        encode(FrameKind::Command(1), "IDENTIFY"),
        "$1 IDENTIFY*0BBC22D672\n"
    );
    assert_eq!(
        encode(FrameKind::Command(1), "IDENTIFY").trim_end(),
        framed("$1 IDENTIFY")
    );
}

#[test]
fn version_1_framing_is_crc8_smbus_with_check_value_f4() {
    assert_eq!(crc8(b"123456789"), 0xF4);
    assert_eq!(crc8(b""), 0x00);
    assert_eq!(
        encode_with(Framing::V1, FrameKind::Command(1), "IDENTIFY"),
        "$1 IDENTIFY*F2\n"
    );
    // Neither framing reads the other's lines.
    assert!(decode(b"$1 IDENTIFY*F2").is_err());
    assert!(decode_with(Framing::V1, framed("$1 IDENTIFY").as_bytes()).is_err());
}

#[test]
fn every_example_line_in_protocol_md_has_a_valid_length_and_checksum() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/PROTOCOL.md")).unwrap();
    let (mut checked, mut v1) = (0, 0);
    let mut in_block = false;
    for l in doc.lines() {
        if l.starts_with("```") {
            in_block = !in_block;
            continue;
        }
        let l = l.trim();
        let is_frame = in_block && l.starts_with(['$', '!', '#']) && l.contains('*');
        if !is_frame || l.contains('<') {
            continue;
        }
        // The one version 1 line is the probe of §2.6; every other example is version 2.
        let framing = if l.len() > 3 && l.as_bytes()[l.len() - 3] == b'*' {
            v1 += 1;
            Framing::V1
        } else {
            Framing::V2
        };
        let frame = decode_with(framing, l.as_bytes()).unwrap_or_else(|e| panic!("{l}: {e}"));
        if let FrameKind::Reply(_) = frame.kind {
            assert!(Reply::parse(&frame.body).is_some(), "{l}");
        }
        if let FrameKind::Command(_) = frame.kind {
            assert!(Command::parse(&frame.body).is_ok(), "{l}");
        }
        checked += 1;
    }
    assert!(
        checked >= 20,
        "only {checked} example frames found in PROTOCOL.md"
    );
    assert_eq!(v1, 1, "PROTOCOL.md shows exactly one version 1 line (§2.6)");
}

#[test]
fn a_bad_checksum_or_length_is_rejected_with_both_values() {
    let good = framed("$3 ROTATE 9000");
    assert_eq!(good, "$3 ROTATE 9000*0EC466CE40");
    let received = u32::from_str_radix(&"$3 ROTATE 9000*0EC466CE41"[good.len() - 8..], 16).unwrap();
    assert_eq!(
        decode(b"$3 ROTATE 9000*0EC466CE41"),
        Err(FrameError::BadChecksum {
            computed: 0xC466CE40,
            received,
        })
    );
    // One byte dropped (the "3" of 9000 → "900"): the CRC no longer fits, and neither would the length.
    let dropped = good.replacen("9000", "900", 1);
    assert!(matches!(
        decode(dropped.as_bytes()),
        Err(FrameError::BadChecksum { .. })
    ));
    // A line whose CRC is right for a wrong length (a sender's bug) is refused for its length.
    let head = "$3 ROTATE 9000*0F";
    let wrong_length = format!("{head}{:08X}", crc32c(head.as_bytes()));
    assert_eq!(
        decode(wrong_length.as_bytes()),
        Err(FrameError::BadLength {
            actual: 14,
            declared: 15
        })
    );
    assert!(decode(wrong_length.as_bytes())
        .unwrap_err()
        .to_string()
        .contains("line says 15 bytes before '*', 14 arrived"));
    assert_eq!(decode(b"$3 ROTATE 9000"), Err(FrameError::NoChecksum));
    assert_eq!(
        decode(format!("{}G", &good[..good.len() - 1]).as_bytes()),
        Err(FrameError::NoChecksum)
    );
    // The old trailer is no trailer at all.
    assert_eq!(decode(b"$3 ROTATE 9000*86"), Err(FrameError::NoChecksum));
}

#[test]
fn lowercase_checksum_digits_and_a_trailing_cr_are_accepted() {
    let good = framed("$3 ROTATE 9000");
    let f = decode(format!("{good}\r").as_bytes()).unwrap();
    assert_eq!(f.body, "ROTATE 9000");
    let l = framed("!2 DONE pos=0");
    let (head, crc) = l.split_at(l.len() - 8);
    assert!(decode(format!("{head}{}", crc.to_lowercase()).as_bytes()).is_ok());
}

#[test]
fn lines_without_a_sigil_or_with_bad_sequence_numbers_are_rejected() {
    assert_eq!(
        decode(framed("3 ROTATE 9000").as_bytes()),
        Err(FrameError::NoSigil)
    );
    assert_eq!(decode(b""), Err(FrameError::NoSigil));
    assert_eq!(
        decode(framed("$65536 STATUS").as_bytes()),
        Err(FrameError::BadSequence)
    );
    assert_eq!(
        decode(framed("$-1 STATUS").as_bytes()),
        Err(FrameError::BadSequence)
    );
    assert_eq!(
        decode(framed("$STATUS").as_bytes()),
        Err(FrameError::BadSequence)
    );
    assert_eq!(
        decode(framed("$1  STATUS").as_bytes()),
        Err(FrameError::BadBody)
    );
    assert_eq!(decode(framed("$1 ").as_bytes()), Err(FrameError::BadBody));
    assert_eq!(
        decode(framed("$1 STATUS\u{7f}").as_bytes()),
        Err(FrameError::NotPrintable)
    );
}

#[test]
fn sequence_numbers_wrap_from_65535_to_0() {
    assert_eq!(next_seq(65_535), 0);
    assert_eq!(next_seq(41), 42);
    assert_eq!(
        encode(FrameKind::Command(65_535), "STATUS"),
        "$65535 STATUS*0D6DB35978\n"
    );
    assert_eq!(
        decode(b"$0 STATUS*09962473E9").unwrap().kind,
        FrameKind::Command(0)
    );
}

#[test]
fn an_overlong_line_is_dropped_whole_and_the_next_frame_still_arrives() {
    let mut asm = LineAssembler::new();
    let long = format!("$1 {}*0000000000\n", "A".repeat(MAX_LINE_LEN));
    let mut bytes = long.into_bytes();
    let home = encode(FrameKind::Command(2), "HOME");
    bytes.extend_from_slice(home.as_bytes());
    let lines = asm.push(&bytes);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert_eq!(lines[0], Line::Overlong);
    assert_eq!(lines[1], Line::Complete(line(&home)));
    assert_eq!(decode(&[b'$'; MAX_LINE_LEN + 1]), Err(FrameError::TooLong));
}

#[test]
fn garbage_between_frames_is_ignored_and_a_lost_newline_costs_one_frame() {
    let mut asm = LineAssembler::new();
    let (id, hb) = (framed("$1 IDENTIFY"), framed("$5 HB"));
    let lines = asm.push(format!("\x00noise\n{id}\njunk$2 HO{hb}\n").as_bytes());
    // "$2 HO" lost its newline: the next sigil discards it.
    assert_eq!(
        lines,
        vec![Line::Complete(line(&id)), Line::Complete(line(&hb))]
    );
    // Split anywhere, the same lines come out.
    let mut asm = LineAssembler::new();
    let mut out = Vec::new();
    let two = format!("{}\n{}\n", framed("$6 OFF"), framed("!6 DONE"));
    for b in two.as_bytes() {
        out.extend(asm.push(&[*b]));
    }
    assert_eq!(out.len(), 2);
}

#[test]
fn commands_have_one_text_form_and_only_reset_is_not_idempotent() {
    let all = [
        (Command::Identify, "IDENTIFY"),
        (Command::Status, "STATUS"),
        (Command::Heartbeat, "HB"),
        (Command::Home, "HOME"),
        (Command::Rotate { steps: 9000 }, "ROTATE 9000"),
        (
            Command::Led {
                index: 7,
                intensity: 500,
            },
            "LED 7 500",
        ),
        (Command::AllOff, "OFF"),
        (Command::EmergencyOff, "ESTOP"),
        (Command::Reset, "RESET"),
    ];
    for (cmd, text) in all {
        assert_eq!(cmd.to_body(), text);
        assert_eq!(Command::parse(text), Ok(cmd));
        assert_eq!(cmd.is_idempotent(), cmd != Command::Reset, "{text}");
        assert_eq!(
            cmd.is_motion(),
            matches!(cmd, Command::Home | Command::Rotate { .. })
        );
    }
    assert_eq!(Command::parse("FLY"), Err(NakReason::Unknown));
    assert_eq!(Command::parse("ROTATE"), Err(NakReason::BadArgs));
    assert_eq!(Command::parse("ROTATE 1 2"), Err(NakReason::BadArgs));
    assert_eq!(Command::parse("ROTATE 9e3"), Err(NakReason::BadArgs));
    assert_eq!(Command::parse("LED -1 5"), Err(NakReason::BadArgs));
    assert_eq!(Command::parse("HOME now"), Err(NakReason::BadArgs));
}

#[test]
fn replies_and_events_parse_back_from_their_text() {
    let replies = [
        Reply::Ack,
        Reply::Done(Fields::default()),
        Reply::Done(Fields::default().with("pos", 9003)),
        Reply::Nak {
            reason: NakReason::NotHomed,
            text: "send HOME first".into(),
        },
        Reply::Err {
            code: "STALL".into(),
            text: "pos=4500 table stopped".into(),
        },
    ];
    for r in replies {
        assert_eq!(
            Reply::parse(&r.to_body()),
            Some(r.clone()),
            "{}",
            r.to_body()
        );
    }
    assert_eq!(Reply::parse("MAYBE"), None);
    assert_eq!(Reply::parse("NAK WHATEVER"), None);
    assert_eq!(Event::parse("WATCHDOG LEDS_OFF"), Event::Watchdog);
    assert_eq!(Event::parse("DUTY 7 LEDS_OFF"), Event::Duty { led: 7 });
    assert_eq!(
        Event::parse("BOOT proto=1"),
        Event::Other("BOOT proto=1".into())
    );
    let f = Fields::parse("pos=9003 homed=1 free text");
    assert_eq!(f.parse_value::<i64>("pos"), Some(9003));
    assert_eq!(f.get("missing"), None);
}

/// Feeds one command to a firmware model and returns the reply bodies it sends within `wait`.
fn ask(fw: &mut Firmware, seq: u16, body: &str, now: &mut Instant, wait: Duration) -> Vec<String> {
    fw.receive(encode(FrameKind::Command(seq), body).as_bytes(), *now);
    let mut out = Vec::new();
    let end = *now + wait;
    loop {
        fw.tick(*now);
        out.extend(fw.take_output(*now));
        if *now >= end {
            break;
        }
        *now += Duration::from_millis(1);
    }
    let mut asm = LineAssembler::new();
    asm.push(&out)
        .into_iter()
        .filter_map(|l| match l {
            Line::Complete(b) => decode(&b).ok(),
            Line::Overlong => None,
        })
        .filter(|f: &Frame| f.kind == FrameKind::Reply(seq))
        .map(|f| f.body)
        .collect()
}

#[test]
fn the_identify_reply_of_the_production_rig_fits_in_one_line() {
    let mut now = Instant::now();
    let mut fw = Firmware::new(EmulatorConfig::default(), now);
    let replies = ask(&mut fw, 1, "IDENTIFY", &mut now, Duration::ZERO);
    assert_eq!(replies.len(), 1);
    let body = &replies[0];
    assert_eq!(
        body,
        &format!(
            "DONE proto=2 fw=abtf-emu/{} leds=20 steps=36000 min=0 max=35999 speed=9000 maxint=1000 wd=2000 \
             duty=25/20000 elev=225,675,1125,1575,2025,2475,2925,3375,3825,4275,4725,5175,5625,6075,6525,6975,\
             7425,7875,8325,8775",
            env!("CARGO_PKG_VERSION")
        )
    );
    assert!(encode(FrameKind::Reply(65_535), body).len() - 1 <= MAX_LINE_LEN);
}

#[test]
fn a_motion_answers_ack_at_once_and_done_when_the_table_arrives() {
    let mut now = Instant::now();
    let mut fw = Firmware::new(EmulatorConfig::default(), now);
    // 137.5° at 90°/s: 1.53 s of homing.
    assert_eq!(
        ask(&mut fw, 1, "HOME", &mut now, Duration::from_millis(1000)),
        vec!["ACK"]
    );
    assert!(fw.truth().moving);
    // The same seq while moving: ACK again from the cache, no second homing.
    assert_eq!(
        ask(&mut fw, 1, "HOME", &mut now, Duration::ZERO),
        vec!["ACK"]
    );
    // Not homed until HOME has finished.
    assert_eq!(
        ask(&mut fw, 2, "ROTATE 100", &mut now, Duration::ZERO),
        vec!["NAK NOT_HOMED send HOME first"]
    );
    let later = ask(&mut fw, 3, "HB", &mut now, Duration::from_millis(600));
    assert_eq!(later, vec!["DONE"]);
    assert_eq!(fw.truth().homings, 1);
    assert!(fw.truth().homed);
    assert_eq!(
        ask(&mut fw, 1, "HOME", &mut now, Duration::ZERO),
        vec!["DONE pos=0"]
    );
    // 90° takes 1 s: another motion meanwhile is refused.
    assert_eq!(
        ask(&mut fw, 7, "ROTATE 9000", &mut now, Duration::ZERO),
        vec!["ACK"]
    );
    assert_eq!(
        ask(&mut fw, 8, "HOME", &mut now, Duration::ZERO),
        vec!["NAK BUSY table is moving"]
    );
    assert_eq!(
        ask(&mut fw, 9, "HB", &mut now, Duration::from_millis(1001)),
        vec!["DONE"]
    );
    assert_eq!(fw.truth().angle_deg, 90.0);
    assert_eq!(
        ask(&mut fw, 4, "ROTATE 36000", &mut now, Duration::ZERO),
        vec!["NAK RANGE min=0 max=35999"]
    );
    assert_eq!(
        ask(&mut fw, 5, "LED 20 1", &mut now, Duration::ZERO),
        vec!["NAK RANGE leds=20 maxint=1000"]
    );
    assert_eq!(
        ask(&mut fw, 6, "DANCE", &mut now, Duration::ZERO),
        vec!["NAK UNKNOWN"]
    );
}

#[test]
fn a_frame_with_a_bad_checksum_gets_silence() {
    let now = Instant::now();
    let mut fw = Firmware::new(EmulatorConfig::default(), now);
    fw.receive(format!("{}\n", "$3 ROTATE 9000*0EC466CE41").as_bytes(), now);
    fw.tick(now);
    assert!(fw.take_output(now).is_empty());
    assert_eq!(fw.truth().bad_frames, 1);
    assert_eq!(fw.truth().executed, 0);
}

#[test]
fn the_watchdog_darkens_a_lit_led_after_its_period_of_silence_and_says_so() {
    let mut now = Instant::now();
    let mut fw = Firmware::new(EmulatorConfig::default(), now);
    assert_eq!(
        ask(
            &mut fw,
            1,
            "LED 0 1000",
            &mut now,
            Duration::from_millis(1990)
        ),
        vec!["DONE led=0 int=1000"]
    );
    assert!(
        fw.truth().led.is_some(),
        "still lit just inside the 2 s period"
    );
    let mut events = Vec::new();
    for _ in 0..20 {
        now += Duration::from_millis(1);
        fw.tick(now);
        events.extend(fw.take_output(now));
    }
    assert_eq!(fw.truth().led, None);
    assert_eq!(fw.truth().watchdog_trips, 1);
    assert_eq!(
        String::from_utf8(events).unwrap(),
        format!("{}\n", framed("#WATCHDOG LEDS_OFF"))
    );
}

#[test]
fn the_firmware_enforces_the_duty_cycle_for_a_host_that_does_not() {
    // On the firmware's own clock (no pty, no scheduler): 50 % of 1 s for the fast rig.
    let mut now = Instant::now();
    let mut fw = Firmware::new(EmulatorConfig::fast(), now);
    assert_eq!(
        ask(&mut fw, 1, "LED 9 1000", &mut now, Duration::ZERO),
        vec!["DONE led=9 int=1000"]
    );
    // Keep the watchdog fed while the LED burns through its 500 ms budget.
    for seq in 2..9 {
        ask(&mut fw, seq, "HB", &mut now, Duration::from_millis(80));
    }
    assert_eq!(fw.truth().led, None, "cut at its budget");
    assert_eq!(fw.truth().duty_cutoffs, 1);
    let reply = ask(&mut fw, 20, "LED 9 1000", &mut now, Duration::ZERO);
    assert!(reply[0].starts_with("NAK DUTY wait_ms="), "{reply:?}");
    assert_eq!(fw.truth().led, None);
}

fn body_strategy() -> impl Strategy<Value = String> {
    "[A-Z][A-Z0-9_=.,:;()/ -]{0,60}"
        .prop_filter("no leading/trailing issues", |s| !s.starts_with(' '))
}

proptest! {
    #[test]
    fn any_frame_round_trips(seq in any::<u16>(), body in body_strategy(), kind in 0u8..3) {
        let kind = match kind {
            0 => FrameKind::Command(seq),
            1 => FrameKind::Reply(seq),
            _ => FrameKind::Event,
        };
        let text = encode(kind, &body);
        let f = decode(text.trim_end_matches('\n').as_bytes()).unwrap();
        prop_assert_eq!(f, Frame { kind, body });
    }

    #[test]
    fn any_single_byte_change_is_caught_or_harmless(
        seq in any::<u16>(), body in body_strategy(), at in any::<prop::sample::Index>(), byte in any::<u8>()
    ) {
        let text = encode(FrameKind::Command(seq), &body);
        let original = decode(text.trim_end_matches('\n').as_bytes()).unwrap();
        let mut bytes = text.trim_end_matches('\n').as_bytes().to_vec();
        let i = at.index(bytes.len());
        bytes[i] = byte;
        // Either rejected, or it still says exactly the same thing (e.g. a hex digit's case changed).
        if let Ok(f) = decode(&bytes) {
            prop_assert_eq!(f, original);
        }
    }

    #[test]
    fn any_dropped_or_inserted_byte_is_caught(
        seq in any::<u16>(), body in body_strategy(), at in any::<prop::sample::Index>(), byte in any::<u8>(),
        insert in any::<bool>()
    ) {
        let text = encode(FrameKind::Reply(seq), &body);
        let original = decode(text.trim_end_matches('\n').as_bytes()).unwrap();
        let mut bytes = text.trim_end_matches('\n').as_bytes().to_vec();
        if insert {
            let i = at.index(bytes.len() + 1);
            bytes.insert(i, byte);
        } else {
            let i = at.index(bytes.len());
            bytes.remove(i);
        }
        // Whatever the assembler makes of the damaged bytes, no line of it decodes to anything but the
        // original (noise before the sigil is dropped whole); version 1's CRC-8 let about 1 in 256
        // changed lines through.
        let mut asm = LineAssembler::new();
        bytes.push(b'\n');
        for l in asm.push(&bytes) {
            if let Line::Complete(l) = l {
                if let Ok(f) = decode(&l) {
                    prop_assert_eq!(&f, &original, "{:?} passed", String::from_utf8_lossy(&l));
                }
            }
        }
    }

    #[test]
    fn frames_survive_noise_between_them(
        bodies in prop::collection::vec(body_strategy(), 1..8),
        noise in prop::collection::vec("[a-z0-9 *\n]{0,12}", 8)
    ) {
        let mut stream = Vec::new();
        for (i, b) in bodies.iter().enumerate() {
            stream.extend_from_slice(noise[i].as_bytes());
            stream.extend_from_slice(encode(FrameKind::Reply(i as u16), b).as_bytes());
        }
        let mut asm = LineAssembler::new();
        let got: Vec<Frame> = asm
            .push(&stream)
            .into_iter()
            .filter_map(|l| match l {
                Line::Complete(b) => decode(&b).ok(),
                Line::Overlong => None,
            })
            .collect();
        prop_assert_eq!(got.len(), bodies.len());
        for (i, f) in got.iter().enumerate() {
            prop_assert_eq!(&f.body, &bodies[i]);
        }
    }

    #[test]
    fn commands_round_trip_through_their_text(steps in 0i32..36_000, index in 0u32..20, intensity in 0u32..=1000) {
        for cmd in [Command::Rotate { steps }, Command::Led { index, intensity }] {
            prop_assert_eq!(Command::parse(&cmd.to_body()), Ok(cmd));
        }
    }
}
