//! What the host does with bytes from a rig, as one function the rig fuzz target
//! (capture/fuzz/fuzz_targets/rig_reply.rs) and its regression replay (tests/rig_fuzz_corpus.rs) share:
//! the line assembler, both framings, and every reply, field and number parser the client uses. It
//! must never panic; whatever decodes must re-encode to the same frame; accepted numbers are in range.

use abtf_rig::client::{interpret_reply, reported_position_range, Identity, Status};
use abtf_rig::command::{Command, Event, Fields, Reply};
use abtf_rig::frame::{decode_with, encode_with, Framing, Line, LineAssembler};

const IDENTIFY: &str = "proto=2 fw=oracle/1 leds=20 steps=36000 min=0 max=35999 speed=9000 maxint=1000 \
     wd=2000 duty=25/20000 elev=225,675,1125,1575,2025,2475,2925,3375,3825,4275,4725,5175,5625,6075,6525,\
     6975,7425,7875,8325,8775";

/// Feeds `data` to the host's parsers twice: as bytes off the wire, and (so that the fuzzer reaches
/// the field parsers without forging a CRC) as a reply body.
pub fn exercise(data: &[u8]) {
    let mut assembler = LineAssembler::new();
    for line in assembler.push(data) {
        let Line::Complete(bytes) = line else {
            continue;
        };
        for framing in [Framing::V1, Framing::V2] {
            if let Ok(frame) = decode_with(framing, &bytes) {
                let again = encode_with(framing, frame.kind, &frame.body);
                let back = decode_with(framing, again.trim_end_matches('\n').as_bytes());
                assert_eq!(back.as_ref(), Ok(&frame), "{again:?}");
                body(&frame.body);
            }
        }
    }
    if let Ok(text) = std::str::from_utf8(data) {
        body(text);
    }
}

fn body(text: &str) {
    let id = Identity::from_fields(&Fields::parse(IDENTIFY)).expect("the oracle's rig identifies");
    let _ = Command::parse(text);
    let _ = Event::parse(text);
    let fields = Fields::parse(text);
    if let Ok(other) = Identity::from_fields(&fields) {
        // Everything the client derives from an identity, with the largest distances it can meet.
        let span = other.max_steps as f64 - other.min_steps as f64 + other.steps_per_rev as f64;
        let t = other.move_time(span);
        assert!(t.as_secs() <= 86_400, "{t:?}");
        let _ = other.heartbeat_period();
        let (lo, hi) = other.range_deg();
        assert!(lo.is_finite() && hi.is_finite() && other.speed_deg_s() > 0.0);
        let _ = other.deg_to_steps(hi);
    }
    if let Ok(status) = Status::from_fields(&id, &fields) {
        assert!(reported_position_range(&id).contains(&status.position_steps));
        assert!(status.angle_deg.is_finite() && status.target_deg.is_finite());
    }
    let Some(reply) = Reply::parse(text) else {
        return;
    };
    for cmd in [
        Command::Identify,
        Command::Status,
        Command::Home,
        Command::Rotate { steps: 9000 },
        Command::Led {
            index: 3,
            intensity: 500,
        },
        Command::AllOff,
    ] {
        match interpret_reply(&id, cmd, reply.clone()) {
            Ok(f) => {
                let _ = f.integer("pos", reported_position_range(&id));
            }
            Err(e) => {
                let _ = e.to_string();
                if let Some(wait) = e.retry_after() {
                    assert!(wait.as_secs() <= 86_400, "{wait:?}");
                }
            }
        }
    }
}
