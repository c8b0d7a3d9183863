//! The rig protocol's corruption bench (issue: "the rig link must never record a wrong angle"): a
//! million realistic lines per framing, damaged by the emulator's fault model (drops, insertions, bit
//! flips, truncations: `faults::damage_line`), through the line assembler and the parser. It counts the
//! lines accepted with a changed meaning — 0 expected for protocol version 2 — and prints the
//! theoretical rates beside them. Not a timed test: `cargo bench -p abtf-capture --bench rig_corruption`
//! (`-- --lines N` to change the count). Figures are written down in docs/capture.md.

#[path = "../tests/rig_support/corruption.rs"]
mod corruption;

use abtf_capture::rig::frame::Framing;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let lines = args
        .iter()
        .position(|a| a == "--lines")
        .and_then(|i| args.get(i + 1))
        .and_then(|n| n.parse().ok())
        .unwrap_or(1_000_000u64);
    println!(
        "rig_corruption: {lines} lines per framing, fault model {}",
        corruption::trial_faults()
    );
    for (framing, theory) in [
        (
            Framing::V2,
            "0 for one damaged byte (length + CRC-32C); about 2^-32 = 2.3e-10 per line with several",
        ),
        (
            Framing::V1,
            "0 for one changed byte; about 1/256 = 3.9e-3 per line with a dropped or inserted byte",
        ),
    ] {
        let start = Instant::now();
        let t = corruption::run(framing, lines, 0xC0FFEE);
        let secs = start.elapsed().as_secs_f64();
        println!(
            "  {framing:?}: damaged {} ({} with one damaged byte), rejected {}, harmless {}, ACCEPTED WITH A \
             CHANGED MEANING {} ({:.2e} per damaged line; theory: {theory}); {:.1} s",
            t.damaged,
            t.single_damage,
            t.rejected,
            t.harmless,
            t.accepted_changed,
            t.accepted_changed as f64 / t.damaged.max(1) as f64,
            secs
        );
    }
}
