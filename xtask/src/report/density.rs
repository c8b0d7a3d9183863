//! Capture density: the error a grid of LEDs × rotations leaves against ground truth, and what the scan
//! costs on the rig.
//!
//! The layers are taken as perfect float captures (no quantisation: the error is the angular sampling
//! alone), evaluated through the lookup at held-out directions — the same numbers a file would give up
//! to its texel format's rounding, measured far faster than writing one file per grid.

use super::measure::{ErrorStats, Query};
use abtf::{AngleGrid, Interpolation};
use abtf_testkit::materials::{direction, Material};

/// Rig timing (capture/src/rig, capture/src/camera/simulated.rs) and the stated assumptions.
pub mod rig {
    /// Table speed, degrees per second (rig emulator default, capture/src/rig/emulator.rs).
    pub const TABLE_DEG_PER_S: f64 = 90.0;
    /// Exposure per frame, seconds (the simulated camera's nominal 20 ms).
    pub const EXPOSURE_S: f64 = 0.020;
    /// Assumed per-frame overhead beyond the exposure: readout and transfer of a 30 frames/s camera
    /// (1/30 s per frame) — an assumption, not measured.
    pub const FRAME_OVERHEAD_S: f64 = 1.0 / 30.0;
    /// Assumed settling time after each table move (vibration), seconds — an assumption.
    pub const SETTLE_S: f64 = 0.5;
    /// Extra frames per rotation: one reference-lighting frame for registration (capture/SESSION.md).
    pub const REFERENCE_FRAMES: u32 = 1;
}

/// Seconds a scan of `leds × rotations` takes: every frame (LED frames + the reference frame per
/// rotation) × (exposure + overhead), plus one full turn of the table in `rotations` moves, each
/// followed by settling. The LEDs' duty limit (25 % of 20 s) never binds: each LED is lit once per
/// rotation for 20 ms.
pub fn scan_seconds(leds: u32, rotations: u32) -> f64 {
    let frames = (leds + rig::REFERENCE_FRAMES) * rotations;
    frames as f64 * (rig::EXPOSURE_S + rig::FRAME_OVERHEAD_S)
        + 360.0 / rig::TABLE_DEG_PER_S
        + rotations as f64 * rig::SETTLE_S
}

/// The error of grid `leds × rotations` (AngleGrid::uniform) for `mode` at the queries.
pub fn grid_error(
    truth: &Material,
    values: &[[f64; 3]],
    queries: &[Query],
    leds: u32,
    rotations: u32,
    mode: Interpolation,
) -> ErrorStats {
    let grid = AngleGrid::uniform(leds, rotations).expect("a valid grid");
    let mut stats = ErrorStats::default();
    for (q, &want) in queries.iter().zip(values) {
        let light = q.light.map(|c| c as f32);
        let node = |layer: u32| -> [f32; 3] {
            let v = match grid.node_angles(layer) {
                Some((t, p)) => truth.value(q.x, q.y, direction(t as f64, p as f64)),
                None => {
                    // The pole layer: the mean of ring 0.
                    let t = grid.theta_deg()[0] as f64;
                    let mut acc = [0.0; 3];
                    for &p in grid.phi_deg() {
                        let v = truth.value(q.x, q.y, direction(t, p as f64));
                        for c in 0..3 {
                            acc[c] += v[c] / grid.phi_count() as f64;
                        }
                    }
                    acc
                }
            };
            v.map(|c| c as f32)
        };
        let est = match grid.lookup_any(light, mode).expect("a valid light") {
            abtf::lookup::AnyTaps::Four(t) => {
                let mut acc = [0.0f64; 3];
                for (l, w) in t.iter() {
                    if w != 0.0 {
                        let v = node(l);
                        for c in 0..3 {
                            acc[c] += w as f64 * v[c] as f64;
                        }
                    }
                }
                acc
            }
            abtf::lookup::AnyTaps::Wide(w) => w
                .combine(|l| Ok::<_, ()>(node(l)))
                .expect("no error from a closure that cannot fail"),
        };
        stats.add(want, est.map(|c| c as f32));
    }
    stats
}
