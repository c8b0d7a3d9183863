//! The corruption trial of the rig protocol's framing, shared by the bench
//! (`cargo bench -p abtf-capture --bench rig_corruption`, a million lines) and the test
//! (`tests/rig_corruption.rs`, fewer): realistic lines, damaged by the emulator's own fault model
//! (`faults::damage_line`: drops, insertions, bit flips, truncations), fed to the line assembler and the
//! parser; every line that decodes is compared with what was sent.
#![allow(dead_code)]

use abtf_capture::rig::command::{Command, Fields, NakReason, Reply};
use abtf_capture::rig::faults::{damage_line, Faults};
use abtf_capture::rig::frame::{
    decode_with, encode_with, Frame, FrameKind, Framing, Line, LineAssembler,
};

/// What became of the damaged lines.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Tally {
    /// Lines generated.
    pub lines: u64,
    /// Lines the fault model actually changed (the others are not counted below).
    pub damaged: u64,
    /// Damaged lines of which no part decoded.
    pub rejected: u64,
    /// Damaged lines that still decoded to exactly what was sent (noise before the sigil, say).
    pub harmless: u64,
    /// Damaged lines that decoded to something else: a changed meaning accepted. Must be 0.
    pub accepted_changed: u64,
    /// Damaged lines with one damaged byte only (drop, insertion, flip).
    pub single_damage: u64,
}

/// The fault model's rates for the trial: about one damaged byte per 30-byte line, and every tenth
/// line cut short.
pub fn trial_faults() -> Faults {
    "drop-bytes=0.012,insert-bytes=0.012,flip-bits=0.012,truncate=0.1"
        .parse()
        .expect("trial faults parse")
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The i-th line of the trial: a command or a reply the protocol really carries.
pub fn line(i: u64) -> (FrameKind, String) {
    let r = splitmix(i);
    let seq = (r >> 16) as u16;
    let a = (r >> 32) % 36_000;
    let body = match r % 10 {
        0 => Command::Rotate { steps: a as i32 }.to_body(),
        1 => Command::Led {
            index: (a % 20) as u32,
            intensity: (a % 1001) as u32,
        }
        .to_body(),
        2 => Command::Status.to_body(),
        3 => Command::Heartbeat.to_body(),
        4 => Reply::Done(Fields::default().with("pos", a as i64 - 18)).to_body(),
        5 => Reply::Ack.to_body(),
        6 => Reply::Done(
            Fields::default()
                .with("pos", a)
                .with("target", a)
                .with("moving", 0)
                .with("homed", 1)
                .with("led", format!("{}:1000", a % 20))
                .with("estop", 0)
                .with("wd_trips", 0),
        )
        .to_body(),
        7 => Reply::Nak {
            reason: NakReason::Duty,
            text: format!("wait_ms={}", a),
        }
        .to_body(),
        8 => Reply::Err {
            code: "STALL".into(),
            text: format!("pos={a} table stopped short of {}", a + 900),
        }
        .to_body(),
        _ => Reply::Done(Fields::default().with("led", a % 20).with("int", a % 1001)).to_body(),
    };
    let kind = if r % 10 < 4 {
        FrameKind::Command(seq)
    } else {
        FrameKind::Reply(seq)
    };
    (kind, body)
}

/// Runs `n` lines of `framing` through the fault model (seeded by `seed`) and the parser.
pub fn run(framing: Framing, n: u64, seed: u64) -> Tally {
    let faults = trial_faults();
    let digits = framing.trailer_len() - 1;
    let mut t = Tally::default();
    for i in 0..n {
        t.lines += 1;
        let (kind, body) = line(i ^ seed.rotate_left(17));
        let sent = Frame {
            kind,
            body: body.clone(),
        };
        let clean = encode_with(framing, kind, &body).into_bytes();
        let damaged = damage_line(&faults, seed, i, &clean, digits);
        if damaged == clean {
            continue;
        }
        t.damaged += 1;
        let diff = damaged.len().abs_diff(clean.len())
            + damaged
                .iter()
                .zip(&clean)
                .filter(|(a, b)| a != b)
                .count()
                .min(1);
        if diff <= 1 && damaged.ends_with(b"\n") {
            t.single_damage += 1;
        }
        // The next line's sigil would end a truncated one; a `\n` ends it here, which is harsher (the
        // cut line reaches the parser instead of being discarded by the assembler).
        let mut bytes = damaged;
        if !bytes.ends_with(b"\n") {
            bytes.push(b'\n');
        }
        let mut assembler = LineAssembler::new();
        let (mut same, mut changed) = (false, false);
        for l in assembler.push(&bytes) {
            if let Line::Complete(l) = l {
                match decode_with(framing, &l) {
                    Ok(f) if f == sent => same = true,
                    Ok(_) => changed = true,
                    Err(_) => {}
                }
            }
        }
        if changed {
            t.accepted_changed += 1;
        } else if same {
            t.harmless += 1;
        } else {
            t.rejected += 1;
        }
    }
    t
}
