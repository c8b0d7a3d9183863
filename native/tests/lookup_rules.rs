//! The θ/φ lookup's hard cases, as specifications: each test name states a rule of
//! `native/src/lookup.rs`, each body checks numbers.
//!
//! Expected weights are computed by hand from the angles (fixed cases) or by the independent reference
//! in `tests/common` (properties), never by calling the lookup.
//!
//! Tolerances used throughout (degrees unless stated):
//! - `TOL_ANGLES = 1e-7`: `lookup_angles` with exact f64 angles; the only error is rounding each weight
//!   (≤ 1) from f64 to f32, ≤ 2^-24 ≈ 6e-8.
//! - Through an f32 direction the angles themselves move: each component is rounded once to f32
//!   (relative 2^-24), which turns the direction by at most √3·2^-24 rad ≈ 5.9e-6°, and `acos(z)` near
//!   the pole adds ≤ √(2·4.4e-16) rad ≈ 1.7e-6°. A weight moves by at most that angle divided by the
//!   spacing of the nodes it sits between, so `TOL_DIR = 1e-6` is used where every spacing is ≥ 10°.
//!   `DIR_ERR = 1.2e-5°` (a 1.5× margin over 5.9e-6° + 1.7e-6°) is the angle bound the property tests
//!   divide by the grid's smallest spacing.

mod common;

use abtf_core::lookup::{direction_angles, Angles};
use abtf_core::Interpolation::{Bilinear, Nearest};
use abtf_core::{AngleGrid, Error, Interpolation, Taps};
use common::Rng;
use common::*;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::collections::BTreeMap;

const TOL_ANGLES: f64 = 1e-7;
const TOL_DIR: f64 = 1e-6;
const DIR_ERR: f64 = 1.2e-5;

fn grid(t: &[f32], p: &[f32]) -> AngleGrid {
    AngleGrid::new(t.to_vec(), p.to_vec()).unwrap()
}

/// Taps for exact angles.
fn at(g: &AngleGrid, t: f64, p: f64, mode: Interpolation) -> Taps {
    g.lookup_angles(
        Angles {
            theta_deg: t,
            phi_deg: p,
        },
        mode,
    )
}

/// Taps for the f32 direction of (θ, φ).
fn look(g: &AngleGrid, t: f64, p: f64, mode: Interpolation) -> Taps {
    g.lookup(dir(t, p), mode).unwrap()
}

fn expect_map(taps: &Taps, expected: &[(u32, f64)], tol: f64, what: &str) {
    let mut want = BTreeMap::new();
    for &(l, w) in expected {
        *want.entry(l).or_insert(0.0) += w;
    }
    let got = weight_map(taps);
    let d = map_diff(&got, &want);
    assert!(
        d <= tol,
        "{what}: taps {got:?}, expected {want:?} (max diff {d:e} > {tol:e}); raw {taps:?}"
    );
}

fn expect_one(taps: &Taps, layer: u32, weight: f64, tol: f64, what: &str) {
    assert_eq!(taps.count, 1, "{what}: one tap, got {taps:?}");
    assert_eq!(taps.nodes[0], layer, "{what}: layer, got {taps:?}");
    assert!(
        (taps.weights[0] as f64 - weight).abs() <= tol,
        "{what}: weight {} vs {weight}",
        taps.weights[0]
    );
}

/// Distinct colours per layer in [0, 1], deterministic.
fn colours(n: u32, seed: u64) -> Vec<f64> {
    let mut r = Rng::new(seed | 1);
    (0..n).map(|_| r.unit()).collect()
}

/// The θ angle of the first ring node (the first ring with θ > 0), if any.
fn first_node(theta: &[f32]) -> Option<f64> {
    theta.iter().find(|&&t| t > 0.0).map(|&t| t as f64)
}

// ---------------------------------------------------------------------------------------------------
// Nearest

#[test]
fn nearest_gives_one_tap_at_the_node_nearest_in_theta_then_the_azimuth_nearest_in_circular_phi() {
    // Layers: ring r, azimuth j → 4r + j; pole 12.
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    for (t, p, layer) in [
        (28.0, 50.0, 5),   // ring 30°, azimuth 90°
        (19.9, 44.9, 0),   // ring 10°, azimuth 0°
        (20.1, 45.1, 5),   // ring 30°, azimuth 90°
        (44.9, 350.0, 4),  // ring 30°, azimuth 0° (10° away across the seam)
        (45.1, 314.0, 11), // ring 60°, azimuth 270° (44° away, 0° is 46° away)
        (45.1, 316.0, 8),  // ring 60°, azimuth 0°
        (59.0, 179.0, 10),
    ] {
        expect_one(
            &look(&g, t, p, Nearest),
            layer,
            1.0,
            0.0,
            &format!("θ {t} φ {p}"),
        );
    }
}

#[test]
fn nearest_ties_go_to_the_lower_theta_and_the_lower_azimuth_index() {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    for (t, p, layer) in [
        (20.0, 10.0, 0),  // θ tie 10/30 → 10
        (5.0, 0.0, 12),   // θ tie pole/10 → pole
        (45.0, 45.0, 4),  // θ tie 30/60 → 30; φ tie 0/90 → index 0
        (45.0, 135.0, 5), // φ tie 90/180 → index 1
    ] {
        expect_one(
            &at(&g, t, p, Nearest),
            layer,
            1.0,
            0.0,
            &format!("θ {t} φ {p}"),
        );
    }
}

#[test]
fn nearest_in_the_wrapped_phi_gap_picks_the_circularly_nearer_azimuth() {
    // φ does not start at 0: the gap 280° → 10° (+360°) wraps. Layers: ring r, azimuth j → 4r + j.
    let g = grid(&[30.0, 60.0], &[10.0, 100.0, 190.0, 280.0]);
    for (p, layer) in [
        (324.0, 3),
        (326.0, 0),
        (300.0, 3),
        (359.9, 0),
        (0.1, 0),
        (5.0, 0),
        (9.0, 0),
    ] {
        expect_one(
            &look(&g, 40.0, p, Nearest),
            layer,
            1.0,
            0.0,
            &format!("φ {p}"),
        );
    }
}

#[test]
fn nearest_tie_in_the_wrapped_phi_gap_goes_to_the_lower_index() {
    // φ = 325° is 45° from both 280° (index 3) and 10° (index 0): "ties go to the lower index" → 0.
    let g = grid(&[30.0, 60.0], &[10.0, 100.0, 190.0, 280.0]);
    expect_one(
        &at(&g, 40.0, 325.0, Nearest),
        0,
        1.0,
        0.0,
        "wrapped tie at φ 325",
    );
}

#[test]
fn nearest_below_the_first_ring_picks_the_pole_layer_while_nearer_to_the_normal() {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    for p in [0.0, 77.0, 200.0, 359.0] {
        expect_one(&look(&g, 4.9, p, Nearest), 12, 1.0, 0.0, "θ 4.9");
    }
    expect_one(&look(&g, 5.1, 1.0, Nearest), 0, 1.0, 0.0, "θ 5.1");
    // With a θ = 0 ring the pole node is that ring (pole layer 9); its own layers 0..3 are never used.
    let g0 = grid(&[0.0, 20.0, 50.0], &[0.0, 120.0, 240.0]);
    for p in [0.0, 60.0, 130.0, 300.0] {
        expect_one(&look(&g0, 9.9, p, Nearest), 9, 1.0, 0.0, "θ 9.9");
    }
    expect_one(&look(&g0, 10.1, 1.0, Nearest), 3, 1.0, 0.0, "θ 10.1");
}

#[test]
fn nearest_beyond_the_last_ring_applies_the_grazing_fade_to_its_one_tap() {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    expect_one(&look(&g, 75.0, 100.0, Nearest), 9, 0.5, TOL_DIR, "θ 75");
    expect_one(
        &look(&g, 89.0, 100.0, Nearest),
        9,
        1.0 / 30.0,
        TOL_DIR,
        "θ 89",
    );
    expect_one(&at(&g, 60.0, 100.0, Nearest), 9, 1.0, 0.0, "θ 60");
    expect_one(&look(&g, 50.0, 100.0, Nearest), 9, 1.0, 0.0, "θ 50");
}

// ---------------------------------------------------------------------------------------------------
// Bilinear

#[test]
fn bilinear_is_linear_in_theta_between_the_bracketing_rings_and_linear_in_phi_between_the_bracketing_azimuths(
) {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    // θ 25 between 10 and 30: ring 30 gets 15/20 = 0.75. φ 30 between 0 and 90: azimuth 90 gets 1/3.
    let taps = look(&g, 25.0, 30.0, Bilinear);
    assert_eq!(taps.count, 4, "{taps:?}");
    expect_map(
        &taps,
        &[
            (0, 0.25 * 2.0 / 3.0),
            (1, 0.25 / 3.0),
            (4, 0.75 * 2.0 / 3.0),
            (5, 0.75 / 3.0),
        ],
        TOL_DIR,
        "θ 25 φ 30",
    );
    // θ 51 between 30 and 60 (0.7 on 60), φ 247.5 between 180 and 270 (0.75 on 270).
    expect_map(
        &look(&g, 51.0, 247.5, Bilinear),
        &[
            (6, 0.3 * 0.25),
            (7, 0.3 * 0.75),
            (10, 0.7 * 0.25),
            (11, 0.7 * 0.75),
        ],
        TOL_DIR,
        "θ 51 φ 247.5",
    );
    // At a node all the weight is on its layer.
    expect_map(
        &at(&g, 30.0, 90.0, Bilinear),
        &[(5, 1.0)],
        TOL_ANGLES,
        "node",
    );
}

#[test]
fn bilinear_wraps_phi_between_the_last_and_the_first_azimuth_when_phi_does_not_start_at_zero() {
    let g = grid(&[30.0, 60.0], &[10.0, 100.0, 190.0, 280.0]);
    // θ 40: ring 30 gets 2/3, ring 60 gets 1/3. The wrapped gap 280 → 370 spans 90°.
    for (p, w_first) in [
        (325.0, 0.5),
        (5.0, 85.0 / 90.0),
        (355.0, 75.0 / 90.0),
        (0.0, 80.0 / 90.0),
        (280.0, 0.0),
        (10.0, 1.0),
    ] {
        let taps = at(&g, 40.0, p, Bilinear);
        expect_map(
            &taps,
            &[
                (0, 2.0 / 3.0 * w_first),
                (3, 2.0 / 3.0 * (1.0 - w_first)),
                (4, 1.0 / 3.0 * w_first),
                (7, 1.0 / 3.0 * (1.0 - w_first)),
            ],
            TOL_ANGLES,
            &format!("φ {p}"),
        );
    }
}

#[test]
fn the_phi_seam_is_continuous_between_359_999_and_0_001_degrees() {
    for phis in [[0.0, 90.0, 180.0, 270.0], [10.0, 100.0, 190.0, 280.0]] {
        let g = grid(&[10.0, 30.0, 60.0], &phis);
        let c = colours(g.node_count(), 7);
        for t in [0.5, 5.0, 10.0, 20.0, 45.0, 60.0, 75.0, 89.0] {
            let a = look(&g, t, 359.999, Bilinear);
            let b = look(&g, t, 0.001, Bilinear);
            let exact = at(&g, t, 0.0, Bilinear);
            // Colours in [0, 1]; the φ gap across the seam is 90°, so 0.002° moves the value by at most
            // 0.002 / 90; direction rounding adds ≤ DIR_ERR / 10° spacing; f32 weights ≤ 1e-6.
            let bound = 0.002 / 90.0 + DIR_ERR / 10.0 + 1e-6;
            let (va, vb, v0) = (value(&a, &c), value(&b, &c), value(&exact, &c));
            assert!(
                (va - vb).abs() <= bound,
                "φ list {phis:?} θ {t}: {va} at 359.999 vs {vb} at 0.001"
            );
            assert!((va - v0).abs() <= bound && (vb - v0).abs() <= bound);
            // The limit from below equals the value at 0.
            let below = at(&g, t, 360.0 - 1e-9, Bilinear);
            assert!((value(&below, &c) - v0).abs() <= 1e-6, "θ {t} limit at 360");
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// The pole

#[test]
fn below_the_first_ring_the_value_blends_linearly_from_the_ring_toward_the_pole_layer() {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    // θ 4: pole 0.6, ring 10 gets 0.4 split in φ (45 → half and half).
    expect_map(
        &look(&g, 4.0, 45.0, Bilinear),
        &[(12, 0.6), (0, 0.2), (1, 0.2)],
        TOL_DIR,
        "θ 4",
    );
    expect_map(
        &at(&g, 0.0, 123.0, Bilinear),
        &[(12, 1.0)],
        TOL_ANGLES,
        "θ 0",
    );
    expect_map(
        &at(&g, 10.0, 90.0, Bilinear),
        &[(1, 1.0)],
        TOL_ANGLES,
        "θ 10",
    );
}

#[test]
fn a_theta_zero_ring_is_the_pole_node_and_its_own_layers_are_never_tapped() {
    // Layers 0..3 are the θ = 0 images; pole layer 9 is their mean.
    let g = grid(&[0.0, 20.0, 50.0], &[0.0, 120.0, 240.0]);
    expect_map(
        &look(&g, 10.0, 60.0, Bilinear),
        &[(9, 0.5), (3, 0.25), (4, 0.25)],
        TOL_DIR,
        "θ 10 φ 60",
    );
    let mut r = Rng::new(99);
    for _ in 0..2000 {
        let (t, p) = (r.range(0.0, 90.0), r.range(0.0, 360.0));
        for mode in MODES {
            let taps = look(&g, t, p, mode);
            assert!(
                taps.iter().all(|(l, _)| l >= 3),
                "θ {t} φ {p} {mode:?}: {taps:?} taps a θ = 0 image"
            );
        }
    }
}

#[test]
fn as_theta_goes_to_zero_the_taps_converge_to_the_pole_layer_with_weight_one_from_every_azimuth() {
    for (theta, pole) in [
        (vec![10.0, 30.0, 60.0], 12u32),
        (vec![0.0, 20.0, 50.0], 12u32),
    ] {
        let g = grid(&theta, &[0.0, 90.0, 180.0, 270.0]);
        assert_eq!(g.pole_node(), pole);
        let t_first = first_node(&theta).unwrap();
        for k in 0..360 {
            let p = k as f64 + 0.37;
            for eps in [1e-1, 1e-3, 1e-5, 1e-7] {
                let taps = look(&g, eps, p, Bilinear);
                let pole_w = weight_map(&taps).get(&pole).copied().unwrap_or(0.0);
                // The pole weight is 1 − θ/θ_first; θ is known to ≤ DIR_ERR.
                assert!(
                    pole_w >= 1.0 - (eps + DIR_ERR) / t_first - 1e-7,
                    "{theta:?} θ {eps} φ {p}: pole weight {pole_w}"
                );
                assert!((taps.weight_sum() as f64 - 1.0).abs() <= 1e-6);
            }
            // Directions with a vanishing tilt are the pole: θ is computed as atan2(|xy|, z), which
            // keeps a 1e-20 tilt (acos would round it to 0), so the ring keeps a weight of ~1e-20.
            let r = 1e-20f32;
            let (s, c) = (p.to_radians().sin() as f32, p.to_radians().cos() as f32);
            for v in [[r * c, r * s, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 5.0]] {
                let taps = g.lookup(v, Bilinear).unwrap();
                let m = weight_map(&taps);
                assert_eq!(m.get(&pole), Some(&1.0), "{v:?}: {taps:?}");
                assert!(m.iter().all(|(&l, &w)| l == pole || w <= 1e-12), "{taps:?}");
                expect_one(&g.lookup(v, Nearest).unwrap(), pole, 1.0, 0.0, "nearest");
            }
        }
    }
}

#[test]
fn the_value_is_continuous_at_the_normal_from_every_azimuth() {
    for theta in [vec![10.0, 30.0, 60.0], vec![0.0, 20.0, 50.0]] {
        let g = grid(&theta, &[0.0, 90.0, 180.0, 270.0]);
        let c = colours(g.node_count(), 3);
        let t_first = first_node(&theta).unwrap();
        for eps in [1.0, 1e-2, 1e-4, 1e-6] {
            let vals: Vec<f64> = (0..720)
                .map(|k| value(&look(&g, eps, k as f64 * 0.5, Bilinear), &c))
                .collect();
            let spread = vals.iter().cloned().fold(f64::MIN, f64::max)
                - vals.iter().cloned().fold(f64::MAX, f64::min);
            // value = (1 − w)·pole + w·ring(φ) with w = θ/θ_first and colours in [0, 1], so the spread
            // over φ is ≤ θ/θ_first (C = 1/θ_first); θ is known to DIR_ERR, weights to 1e-6.
            let bound = (eps + 2.0 * DIR_ERR) / t_first + 1e-6;
            assert!(
                spread <= bound,
                "{theta:?} θ {eps}: spread {spread:e} > {bound:e}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Grazing light and the horizon

#[test]
fn beyond_the_last_ring_the_weights_fade_linearly_to_exactly_zero_at_90_degrees_without_extrapolation(
) {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    // θ 60 itself only through exact angles: an f32 direction may land a hair below the last ring.
    assert_eq!(at(&g, 60.0, 33.0, Bilinear).weight_sum(), 1.0);
    for t in [60.01, 65.0, 70.0, 80.0, 89.0, 89.9, 89.999] {
        for p in [0.0, 33.0, 200.0, 359.5] {
            let taps = look(&g, t, p, Bilinear);
            let want = (90.0 - t) / 30.0;
            assert!(
                (taps.weight_sum() as f64 - want).abs() <= TOL_DIR,
                "θ {t}: sum {} vs {want}",
                taps.weight_sum()
            );
            // Only the last ring (layers 8..12), all weights ≥ 0: no extrapolation.
            assert!(
                taps.iter().all(|(l, w)| (8..12).contains(&l) && w >= 0.0),
                "θ {t} φ {p}: {taps:?}"
            );
        }
    }
    assert_eq!(at(&g, 90.0, 10.0, Bilinear).weight_sum(), 0.0);
    assert_eq!(at(&g, 90.0, 10.0, Nearest).weight_sum(), 0.0);
    // The lowest representable elevations: the sum is (90 − θ)/30 with 90 − θ ≈ z in degrees.
    for z in [1e-30f32, 1e-45, 1e-7] {
        let taps = g.lookup([1.0, 0.0, z], Bilinear).unwrap();
        let bound = (z as f64).to_degrees() / 30.0 * (1.0 + 1e-6) + 1e-12;
        assert!(
            taps.weight_sum() >= 0.0 && (taps.weight_sum() as f64) <= bound,
            "z {z}: {taps:?}"
        );
    }
}

#[test]
fn a_grid_whose_last_ring_is_at_90_degrees_does_not_fade() {
    let g = grid(&[30.0, 90.0], &[0.0, 180.0]);
    // Layers: ring 30 → 0, 1; ring 90 → 2, 3; pole 4.
    expect_map(
        &look(&g, 89.9, 0.0, Bilinear),
        &[(0, 0.1 / 60.0), (2, 59.9 / 60.0)],
        TOL_DIR,
        "θ 89.9",
    );
    for z in [1e-7f32, 1e-30, 1e-45] {
        let taps = g.lookup([0.0, -1.0, z], Bilinear).unwrap();
        // φ = 270: half on 180° (layer 3) and half on 0° (layer 2) across the seam.
        expect_map(&taps, &[(2, 0.5), (3, 0.5)], 1e-6, "grazing at 90");
        expect_one(
            &g.lookup([1.0, 0.0, z], Nearest).unwrap(),
            2,
            1.0,
            0.0,
            "nearest",
        );
    }
    // θ = [0, 90]: the pole and the 90° ring only.
    let g = grid(&[0.0, 90.0], &[0.0, 180.0]);
    expect_map(
        &at(&g, 45.0, 0.0, Bilinear),
        &[(4, 0.5), (2, 0.5)],
        TOL_ANGLES,
        "θ 45",
    );
}

#[test]
fn light_at_or_below_the_horizon_gives_no_taps_in_either_mode() {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    for v in [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, -0.0],
        [0.3, 0.2, -1e-30],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, -1e-45],
        [3e38, -3e38, -0.0],
        [1e-45, 0.0, 0.0],
    ] {
        for mode in MODES {
            let taps = g.lookup(v, mode).unwrap();
            assert_eq!(taps, Taps::default(), "{v:?} {mode:?}");
            assert_eq!(taps.weight_sum(), 0.0);
        }
        assert_eq!(direction_angles(v, "light").unwrap(), None);
    }
}

// ---------------------------------------------------------------------------------------------------
// Input

#[test]
fn zero_nan_and_infinite_light_vectors_are_invalid_arguments() {
    let g = grid(&[10.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    let mut bad = vec![[0.0, 0.0, 0.0], [-0.0, -0.0, -0.0], [0.0, 0.0, -0.0]];
    for i in 0..3 {
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let mut v = [0.2, 0.3, 0.9];
            v[i] = x;
            bad.push(v);
            let mut z = [0.0; 3];
            z[i] = x;
            bad.push(z);
        }
    }
    bad.push([f32::INFINITY; 3]);
    bad.push([f32::NAN, f32::INFINITY, 1.0]);
    for v in bad {
        for mode in MODES {
            let e = g.lookup(v, mode).unwrap_err();
            assert!(matches!(e, Error::InvalidArgument(_)), "{v:?}: {e}");
        }
    }
}

#[test]
fn scaling_the_light_by_an_exact_power_of_two_gives_bit_identical_taps() {
    let g = AngleGrid::uniform(20, 24).unwrap();
    let mut r = Rng::new(5);
    for _ in 0..2000 {
        let v = dir(r.range(0.0, 89.0), r.range(0.0, 360.0));
        for mode in MODES {
            let base = g.lookup(v, mode).unwrap();
            for k in [-100, -20, -1, 1, 3, 60, 100] {
                let s = (2.0f32).powi(k);
                let scaled = v.map(|c| c * s);
                // Only where the scaled components are exact (no subnormal results).
                if scaled.iter().zip(&v).all(|(a, b)| *a == 0.0 || a / s == *b) {
                    assert_eq!(g.lookup(scaled, mode).unwrap(), base, "{v:?} × 2^{k}");
                }
            }
        }
    }
}

/// Max per-layer |Δw| between `v` and `v × s` (s applied in f32), and whether the taps were identical.
fn scale_diff(g: &AngleGrid, v: [f32; 3], s: f32, mode: Interpolation) -> (f64, bool) {
    let a = g.lookup(v, mode).unwrap();
    let b = g.lookup(v.map(|c| c * s), mode).unwrap();
    (map_diff(&weight_map(&a), &weight_map(&b)), a == b)
}

#[test]
fn unnormalised_light_gives_the_same_taps_within_1e_6_for_scales_1e_30_1e_3_7_and_1e30() {
    // A scale that is not a power of two cannot give bit-identical taps in general: v × 7 rounded to
    // f32 is a different direction (by up to 5.9e-6°). On a grid with node spacing ≥ 4.5° (the rig's
    // 20 × 24) that moves a weight by ≤ 5.9e-6 / 4.5 ≈ 1.3e-6 in the worst case; 1e-6 is the issue's
    // requirement and holds for these directions (components ≥ 1e-3, so nothing turns subnormal).
    let g = AngleGrid::uniform(20, 24).unwrap();
    let mut r = Rng::new(11);
    let (mut identical, mut total, mut worst) = (0, 0, 0.0f64);
    for _ in 0..2000 {
        let v = dir(r.range(1.0, 88.0), r.range(0.0, 360.0));
        if v.iter().any(|c| c.abs() < 1e-3) {
            continue;
        }
        for mode in MODES {
            for s in [1e-30f32, 1e-3, 7.0, 1e30] {
                let (d, same) = scale_diff(&g, v, s, mode);
                worst = worst.max(d);
                identical += same as u32;
                total += 1;
                assert!(d <= 1e-6, "{v:?} × {s} {mode:?}: |Δw| {d:e}");
            }
        }
    }
    eprintln!("scaled taps bit-identical in {identical} of {total} cases; worst |Δw| {worst:e}");
    // The non-uniform grid has a 1° θ spacing (40°/41°): there the bound is DIR_ERR / 1°.
    let g = grid(
        &[5.0, 12.0, 40.0, 41.0, 80.0],
        &[0.0, 10.0, 30.0, 200.0, 350.0],
    );
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let v = dir(r.range(1.0, 88.0), r.range(0.0, 360.0));
        for s in [1e-30f32, 1e-3, 7.0, 1e30] {
            let (d, _) = scale_diff(&g, v, s, Bilinear);
            worst = worst.max(d);
            assert!(d <= DIR_ERR, "{v:?} × {s}: |Δw| {d:e}");
        }
    }
    eprintln!("non-uniform grid: worst |Δw| {worst:e}");
}

#[test]
fn lookup_angles_outside_its_documented_range_never_panics_nor_gives_negative_or_nan_weights() {
    // `lookup_angles` is public; "weights are ≥ 0 … never NaN" must hold for whatever angles it is
    // handed: θ below 0 or NaN, φ NaN, infinite or outside [0, 360).
    let g = grid(&[10.0, 30.0], &[0.0, 90.0]);
    for (t, p) in [
        (-5.0, 10.0),
        (f64::NAN, 10.0),
        (10.0, f64::NAN),
        (f64::INFINITY, 10.0),
        (f64::NEG_INFINITY, 10.0),
        (20.0, f64::INFINITY),
        (100.0, 10.0),
        (20.0, -30.0),
        (20.0, 720.0),
    ] {
        for mode in MODES {
            let r = std::panic::catch_unwind(|| at(&g, t, p, mode));
            let taps = r.unwrap_or_else(|_| panic!("θ {t} φ {p} {mode:?}: panicked"));
            assert!(
                taps.count <= 4
                    && taps
                        .iter()
                        .all(|(l, w)| l < g.node_count() && (0.0..=1.0).contains(&w)),
                "θ {t} φ {p} {mode:?}: {taps:?}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Grids: non-uniform, one φ, one θ

#[test]
fn non_uniform_spacing_brackets_by_the_actual_angles() {
    // Layers: ring r, azimuth j → 5r + j; pole 25.
    let g = grid(
        &[5.0, 12.0, 40.0, 41.0, 80.0],
        &[0.0, 10.0, 30.0, 200.0, 350.0],
    );
    assert_eq!(g.pole_node(), 25);
    let (a, b) = (100.0 / 170.0, 70.0 / 170.0); // φ 100 between 30 and 200
    for (t, p, want) in [
        (
            40.5,
            100.0,
            vec![(12, 0.5 * a), (13, 0.5 * b), (17, 0.5 * a), (18, 0.5 * b)],
        ),
        // θ 26 halfway between 12 and 40; φ 355 halfway in the wrapped gap 350 → 360.
        (
            26.0,
            355.0,
            vec![(9, 0.25), (5, 0.25), (14, 0.25), (10, 0.25)],
        ),
        // θ 3: pole 0.4, ring 5 gets 0.6; φ 5 halfway between 0 and 10.
        (3.0, 5.0, vec![(25, 0.4), (0, 0.3), (1, 0.3)]),
        // θ 85: fade (90 − 85)/(90 − 80) = 0.5; φ 20 halfway between 10 and 30.
        (85.0, 20.0, vec![(21, 0.25), (22, 0.25)]),
        (41.0, 200.0, vec![(18, 1.0)]),
        (12.0, 350.0, vec![(9, 1.0)]),
    ] {
        let what = format!("θ {t} φ {p}");
        expect_map(&at(&g, t, p, Bilinear), &want, TOL_ANGLES, &what);
        // Through a direction: the 1° spacing of 40/41 allows DIR_ERR / 1°.
        expect_map(&look(&g, t, p, Bilinear), &want, DIR_ERR, &what);
    }
    for (t, p, layer) in [
        (40.4, 100.0, 12), // 40 nearer than 41; 30 (70° away) nearer than 200 (100°)
        (40.6, 120.0, 18), // 41; 200 (80°) nearer than 30 (90°)
        (26.1, 356.0, 10), // 40 (13.9) nearer than 12 (14.1); 0 (4°) nearer than 350 (6°)
        (2.4, 300.0, 25),  // pole
        (2.6, 300.0, 4),   // ring 5, azimuth 350
    ] {
        expect_one(
            &look(&g, t, p, Nearest),
            layer,
            1.0,
            0.0,
            &format!("θ {t} φ {p}"),
        );
    }
}

#[test]
fn a_single_phi_file_is_isotropic_the_taps_do_not_depend_on_phi() {
    // Layers: ring r → r; pole 3.
    let g = grid(&[10.0, 40.0, 70.0], &[45.0]);
    for t in [0.0, 3.0, 10.0, 25.0, 40.0, 69.0, 80.0, 89.99] {
        for mode in MODES {
            let base = at(&g, t, 0.0, mode);
            assert!(base.count <= 2, "{base:?}");
            for k in 0..72 {
                let p = k as f64 * 5.0 + 0.1;
                assert_eq!(at(&g, t, p, mode), base, "θ {t} φ {p} {mode:?}");
                // Through a direction only the angle's rounding differs (spacing ≥ 10°).
                let d = map_diff(&weight_map(&look(&g, t, p, mode)), &weight_map(&base));
                assert!(d <= TOL_DIR, "θ {t} φ {p} {mode:?}: {d:e}");
            }
        }
    }
    expect_map(
        &at(&g, 25.0, 300.0, Bilinear),
        &[(0, 0.5), (1, 0.5)],
        TOL_ANGLES,
        "θ 25",
    );
    expect_map(
        &at(&g, 5.0, 300.0, Bilinear),
        &[(3, 0.5), (0, 0.5)],
        TOL_ANGLES,
        "θ 5",
    );
}

#[test]
fn a_single_theta_file_is_one_ring_between_the_pole_and_the_horizon() {
    // Layers 0, 1, 2 at φ 0, 120, 240; pole 3.
    let g = grid(&[30.0], &[0.0, 120.0, 240.0]);
    for (t, p, want) in [
        (15.0, 60.0, vec![(3, 0.5), (0, 0.25), (1, 0.25)]),
        (30.0, 120.0, vec![(1, 1.0)]),
        (60.0, 180.0, vec![(1, 0.25), (2, 0.25)]),
        (89.9, 0.0, vec![(0, 0.1 / 60.0)]),
    ] {
        expect_map(
            &at(&g, t, p, Bilinear),
            &want,
            TOL_ANGLES,
            &format!("θ {t} φ {p}"),
        );
    }
    expect_one(&at(&g, 14.0, 200.0, Nearest), 3, 1.0, 0.0, "nearest pole");
    expect_one(&at(&g, 16.0, 200.0, Nearest), 2, 1.0, 0.0, "nearest ring");
    expect_one(
        &at(&g, 60.0, 200.0, Nearest),
        2,
        0.5,
        TOL_ANGLES,
        "nearest fade",
    );
}

#[test]
fn a_file_with_one_ring_at_theta_zero_only_is_the_pole_layer_fading_to_the_horizon() {
    let g = grid(&[0.0], &[0.0, 90.0, 180.0, 270.0]);
    assert_eq!(g.pole_node(), 4);
    for t in [0.0, 10.0, 45.0, 80.0, 89.9] {
        for p in [0.0, 45.0, 135.0, 359.0] {
            for mode in MODES {
                expect_one(
                    &at(&g, t, p, mode),
                    4,
                    (90.0 - t) / 90.0,
                    TOL_ANGLES,
                    &format!("θ {t} φ {p} {mode:?}"),
                );
            }
        }
    }
    for mode in MODES {
        expect_one(
            &g.lookup([0.0, 0.0, 1.0], mode).unwrap(),
            4,
            1.0,
            0.0,
            "normal",
        );
    }
    let g = grid(&[0.0], &[0.0]);
    expect_one(
        &at(&g, 30.0, 10.0, Bilinear),
        1,
        2.0 / 3.0,
        TOL_ANGLES,
        "1 × 1",
    );
}

#[test]
fn a_single_ring_at_90_degrees_blends_from_the_pole_without_fading() {
    let g = grid(&[90.0], &[0.0, 180.0]);
    expect_map(
        &at(&g, 45.0, 90.0, Bilinear),
        &[(2, 0.5), (0, 0.25), (1, 0.25)],
        TOL_ANGLES,
        "θ 45",
    );
    let taps = g.lookup([1.0, 0.0, 1e-30], Bilinear).unwrap();
    expect_map(&taps, &[(0, 1.0)], 1e-6, "horizon");
}

// ---------------------------------------------------------------------------------------------------
// Properties over random grids and directions

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 400,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0xAB7F_2024),
        ..ProptestConfig::default()
    }
}

/// A valid θ list: 1..=6 strictly increasing tenths of a degree within [0, 90], sometimes starting at
/// 0 and sometimes ending at 90 (spacing ≥ 0.1°, so the stated tolerances stay finite).
fn theta_list() -> impl Strategy<Value = Vec<f32>> {
    (
        prop::collection::btree_set(1u32..900, 1..=6),
        prop::bool::weighted(0.3),
        prop::bool::weighted(0.3),
    )
        .prop_map(|(mut s, zero, ninety)| {
            if zero {
                let first = *s.iter().next().unwrap();
                s.remove(&first);
                s.insert(0);
            }
            if ninety && s.len() > 1 {
                let last = *s.iter().next_back().unwrap();
                s.remove(&last);
                s.insert(900);
            } else if ninety && !zero {
                s = [900].into();
            }
            s.into_iter().map(|k| k as f32 / 10.0).collect()
        })
}

/// A valid φ list: 1..=6 strictly increasing tenths of a degree within [0, 360), sometimes from 0.
fn phi_list() -> impl Strategy<Value = Vec<f32>> {
    (
        prop::collection::btree_set(1u32..3600, 1..=6),
        prop::bool::weighted(0.3),
    )
        .prop_map(|(mut s, zero)| {
            if zero {
                let first = *s.iter().next().unwrap();
                s.remove(&first);
                s.insert(0);
            }
            s.into_iter().map(|k| k as f32 / 10.0).collect()
        })
}

fn grids() -> impl Strategy<Value = (Vec<f32>, Vec<f32>, AngleGrid)> {
    (theta_list(), phi_list()).prop_map(|(t, p)| {
        let g = AngleGrid::new(t.clone(), p.clone()).unwrap();
        (t, p, g)
    })
}

/// Any finite f32: normal (every exponent), subnormal and zero, both signs.
fn finite_f32() -> impl Strategy<Value = f32> {
    use prop::num::f32::*;
    POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO
}

/// Directions: unit vectors over the whole sphere, or any finite f32 triple.
fn directions() -> impl Strategy<Value = [f32; 3]> {
    prop_oneof![
        (0.0..180.0f64, 0.0..360.0f64).prop_map(|(t, p)| dir(t, p)),
        [finite_f32(), finite_f32(), finite_f32()],
    ]
}

/// The smallest gap between θ nodes (pole at 0, rings > 0, horizon at 90 unless a ring is there).
fn min_theta_gap(theta: &[f32]) -> f64 {
    let mut n = vec![0.0];
    n.extend(theta.iter().filter(|&&t| t > 0.0).map(|&t| t as f64));
    if *n.last().unwrap() < 90.0 {
        n.push(90.0);
    }
    n.windows(2).map(|w| w[1] - w[0]).fold(f64::MAX, f64::min)
}

/// The smallest circular gap between azimuths (360 for one φ).
fn min_phi_gap(phi: &[f32]) -> f64 {
    if phi.len() == 1 {
        return 360.0;
    }
    let mut g = phi[0] as f64 + 360.0 - *phi.last().unwrap() as f64;
    for w in phi.windows(2) {
        g = g.min((w[1] - w[0]) as f64);
    }
    g
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn prop_taps_are_well_formed_for_every_valid_grid_and_finite_direction(
        (theta, _phi, g) in grids(),
        v in directions(),
    ) {
        for mode in MODES {
            let r = g.lookup(v, mode);
            if v.iter().all(|&c| c == 0.0) {
                prop_assert!(matches!(r, Err(Error::InvalidArgument(_))), "{:?}", r);
                continue;
            }
            let taps = r.unwrap();
            let Some((t, _)) = node_angles(v) else {
                prop_assert_eq!(taps, Taps::default());
                continue;
            };
            prop_assert!(taps.count >= 1);
            if mode == Nearest {
                prop_assert_eq!(taps.count, 1);
            } else {
                prop_assert!(taps.count <= 4);
            }
            for (l, w) in taps.iter() {
                prop_assert!(l < g.node_count(), "{:?}", taps);
                prop_assert!(w.is_finite() && w >= 0.0, "{:?}", taps);
            }
            // Sum: 1, or the fade factor past the last node. Tolerance: ≤ 4 f32 roundings (2.4e-7) plus
            // the difference between this test's atan2 angle and the lookup's acos angle (≤ 2e-6°)
            // times the fade slope 1/(90 − θ_last) ≤ 10.
            let want = ref_fade(&theta, t);
            let sum = taps.weight_sum() as f64;
            prop_assert!((sum - want).abs() <= 3e-5, "θ {} sum {} want {}", t, sum, want);
        }
    }

    #[test]
    fn prop_bilinear_weights_equal_the_rules_computed_independently(
        (theta, phi, g) in grids(),
        t in 0.0..90.0f64,
        p in 0.0..360.0f64,
    ) {
        // Exact angles: only f32 rounding of ≤ 4 weights (each ≤ 6e-8, two may share a layer).
        let got = weight_map(&at(&g, t, p, Bilinear));
        let want = ref_bilinear(&theta, &phi, t, p);
        prop_assert!(map_diff(&got, &want) <= 2e-7, "θ {} φ {}: {:?} vs {:?}", t, p, got, want);
        // Through an f32 direction: the angle moves by ≤ DIR_ERR; a weight by ≤ DIR_ERR over the
        // smallest spacing it depends on.
        let v = dir(t, p);
        let (vt, vp) = node_angles(v).unwrap_or((90.0, p));
        let got = weight_map(&g.lookup(v, Bilinear).unwrap());
        let want = ref_bilinear(&theta, &phi, vt, vp);
        let tol = 1e-6 + 2.0 * DIR_ERR / min_theta_gap(&theta) + 2.0 * DIR_ERR / min_phi_gap(&phi);
        prop_assert!(map_diff(&got, &want) <= tol, "θ {} φ {}: {:?} vs {:?}", t, p, got, want);
    }

    #[test]
    fn prop_nearest_is_the_node_nearest_in_theta_then_the_azimuth_nearest_in_circular_phi(
        (theta, phi, g) in grids(),
        t in 0.0..90.0f64,
        p in 0.0..360.0f64,
    ) {
        let taps = at(&g, t, p, Nearest);
        let (layer, w) = ref_nearest(&theta, &phi, t, p);
        prop_assert_eq!(taps.count, 1);
        prop_assert_eq!(taps.nodes[0], layer, "θ {} φ {}", t, p);
        prop_assert!((taps.weights[0] as f64 - w).abs() <= 1e-7);
    }

    #[test]
    fn prop_the_value_is_continuous_at_the_pole_from_every_azimuth(
        (theta, _phi, g) in grids(),
        eps in 1e-6..1.0f64,
        p1 in 0.0..360.0f64,
        p2 in 0.0..360.0f64,
        seed in any::<u64>(),
    ) {
        let c = colours(g.node_count(), seed);
        let v1 = value(&look(&g, eps, p1, Bilinear), &c);
        let v2 = value(&look(&g, eps, p2, Bilinear), &c);
        // |v1 − v2| ≤ C·ε with C = 1/θ_first (colours in [0, 1]): see
        // the_value_is_continuous_at_the_normal_from_every_azimuth. With only a θ = 0 ring the value
        // does not depend on φ at all (C = 0; the fade's slope 1/90 times the angle error remains).
        let bound = match first_node(&theta) {
            Some(t1) => (eps + 2.0 * DIR_ERR) / t1 + 1e-6,
            None => 2.0 * DIR_ERR / 90.0 + 1e-6,
        };
        prop_assert!((v1 - v2).abs() <= bound, "{} vs {} (bound {})", v1, v2, bound);
    }

    #[test]
    fn prop_the_value_is_continuous_across_the_phi_seam(
        (theta, phi, g) in grids(),
        t in 0.5..89.5f64,
        delta in 1e-4..0.1f64,
        seed in any::<u64>(),
    ) {
        let c = colours(g.node_count(), seed);
        let a = value(&look(&g, t, 360.0 - delta, Bilinear), &c);
        let b = value(&look(&g, t, delta, Bilinear), &c);
        // 2δ of azimuth apart: ≤ (2δ + 2·DIR_ERR)/(smallest φ gap); the two directions' θ differ by
        // ≤ 2·DIR_ERR, moving ring weights by that over the smallest θ spacing.
        let bound = (2.0 * delta + 2.0 * DIR_ERR) / min_phi_gap(&phi)
            + 2.0 * DIR_ERR / min_theta_gap(&theta) + 1e-6;
        prop_assert!((a - b).abs() <= bound, "{} vs {} (bound {})", a, b, bound);
        // And the exact limit: just below 360 equals 0.
        let a = value(&at(&g, t, 360.0 - 1e-9, Bilinear), &c);
        let b = value(&at(&g, t, 0.0, Bilinear), &c);
        prop_assert!((a - b).abs() <= 1e-9 / min_phi_gap(&phi) + 1e-6);
    }

    #[test]
    fn prop_the_value_fades_to_zero_at_the_horizon_unless_a_ring_is_at_90(
        (theta, _phi, g) in grids(),
        eps in 1e-5..1.0f64,
        p in 0.0..360.0f64,
        seed in any::<u64>(),
    ) {
        let c = colours(g.node_count(), seed);
        let taps = look(&g, 90.0 - eps, p, Bilinear);
        let last = *theta.last().unwrap() as f64;
        // Near the horizon θ from an f32 direction is good to ≤ 1e-6° (z ≈ ε rad is rounded relatively).
        if last < 90.0 {
            let want = if 90.0 - eps > last { eps / (90.0 - last) } else { 1.0 };
            let slope = 1.0 / (90.0 - last);
            let sum = taps.weight_sum() as f64;
            prop_assert!((sum - want).abs() <= 1e-6 + 1e-6 * slope, "sum {} want {}", sum, want);
            prop_assert!(value(&taps, &c) <= want + 1e-6 + 1e-6 * slope);
        } else {
            prop_assert!((taps.weight_sum() as f64 - 1.0).abs() <= 1e-6);
        }
    }

    #[test]
    fn prop_scaled_inputs_give_the_same_taps(
        (theta, phi, g) in grids(),
        t in 0.0..90.0f64,
        p in 0.0..360.0f64,
        k in -90i32..=100,
        s_any in -30.0..30.0f64,
        which in 0usize..5,
    ) {
        // Components either 0 or ≥ 1e-6 in magnitude, so no scale here makes them subnormal.
        let v = dir(t, p).map(|c| if c.abs() < 1e-6 { 0.0 } else { c });
        prop_assume!(v[2] > 0.0);
        for mode in MODES {
            // Exact scaling (power of two): bit-identical taps.
            let s = 2.0f32.powi(k);
            prop_assert_eq!(g.lookup(v.map(|c| c * s), mode).unwrap(), g.lookup(v, mode).unwrap());
            // Inexact scaling: the scaled f32 vector is another direction by ≤ DIR_ERR; per-layer
            // weights may move by that over the smallest spacing (the fade's slope is a θ spacing).
            let s = [1e-30f32, 1e-3, 7.0, 1e30, 10f64.powf(s_any) as f32][which];
            let (d, _) = scale_diff(&g, v, s, mode);
            let tol = 1e-6 + DIR_ERR / min_theta_gap(&theta) + DIR_ERR / min_phi_gap(&phi);
            // Nearest may flip between two nodes when the direction sits within DIR_ERR of the midway
            // point; elsewhere it must be unchanged.
            if mode == Bilinear {
                prop_assert!(d <= tol, "×{}: {:e} > {:e}", s, d, tol);
            } else if d > tol {
                let (nt, np) = node_angles(v).unwrap();
                let near_tie = theta.windows(2).any(|w| (nt - (w[0] + w[1]) as f64 / 2.0).abs() < DIR_ERR)
                    || (nt - first_node(&theta).unwrap_or(0.0) / 2.0).abs() < DIR_ERR
                    || phi.iter().enumerate().any(|(j, &a)| {
                        let b = phi[(j + 1) % phi.len()];
                        let mid = (a as f64 + (b as f64 - a as f64).rem_euclid(360.0) / 2.0) % 360.0;
                        circ(np, mid) < DIR_ERR
                    });
                prop_assert!(near_tie, "nearest ×{}: {:e}", s, d);
            }
        }
    }

    #[test]
    fn prop_no_nan_or_infinity_ever_leaves_the_lookup(
        (_theta, _phi, g) in grids(),
        v in [finite_f32(), finite_f32(), finite_f32()],
    ) {
        for mode in MODES {
            match g.lookup(v, mode) {
                Ok(taps) => {
                    prop_assert!(taps.count <= 4);
                    prop_assert!(taps.weights.iter().all(|w| w.is_finite() && *w >= 0.0), "{:?}", taps);
                    prop_assert!(taps.weight_sum() <= 1.0 + 1e-6);
                }
                Err(e) => {
                    prop_assert!(v.iter().all(|&c| c == 0.0), "{:?}: {}", v, e);
                    prop_assert!(matches!(e, Error::InvalidArgument(_)));
                }
            }
            if let Ok(Some(a)) = direction_angles(v, "light") {
                prop_assert!((0.0..=90.0).contains(&a.theta_deg) && (0.0..360.0).contains(&a.phi_deg), "{:?}", a);
            }
        }
    }
}
