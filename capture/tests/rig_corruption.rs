//! No damaged line is ever accepted with a changed meaning by protocol version 2's framing, while
//! version 1's CRC-8 lets some through (which is why version 2 exists). The same trial with a million
//! lines is the bench `rig_corruption`.

mod rig_support;

use abtf_capture::rig::frame::Framing;
use rig_support::corruption::run;

#[test]
fn version_2_accepts_no_damaged_line_with_a_changed_meaning() {
    let t = run(Framing::V2, 60_000, 0xC0FFEE);
    eprintln!("version 2: {t:?}");
    assert!(t.damaged > 30_000, "the trial damages most lines: {t:?}");
    assert!(t.single_damage > 10_000, "{t:?}");
    assert_eq!(t.accepted_changed, 0, "{t:?}");
    assert_eq!(t.damaged, t.rejected + t.harmless);
}

#[test]
fn version_1_let_damaged_lines_through_about_once_in_256() {
    let t = run(Framing::V1, 60_000, 0xC0FFEE);
    eprintln!("version 1: {t:?}");
    assert!(t.accepted_changed > 20, "{t:?}");
    let rate = t.accepted_changed as f64 / t.damaged as f64;
    assert!(rate < 4.0 / 256.0, "{rate}");
}
