//! The Catmull-Rom lookup's rules (`native/src/lookup.rs`, "Catmull-Rom"; FORMAT.md § 7.1), as
//! specifications in the style of lookup_rules.rs: each name states a rule, each body checks numbers.
//!
//! Expected values come from an independent reference written here from FORMAT.md: brackets by linear
//! scan, the cubic in polynomial form (a + b·x + c·x² + e·x³ solved from the end values and tangents,
//! not the Hermite basis the code uses), clamps applied by hand.
#![allow(clippy::needless_range_loop, clippy::double_ended_iterator_last)] // tables indexed by position

mod common;

use abtf_core::lookup::Angles;
use abtf_core::Interpolation::{Bilinear, CatmullRom};
use abtf_core::{AngleGrid, Error, LinearImage, TexelFormat, WideTaps};
use common::Rng;
use common::*;
use proptest::prelude::*;

fn grid(t: &[f32], p: &[f32]) -> AngleGrid {
    AngleGrid::new(t.to_vec(), p.to_vec()).unwrap()
}

fn wide(g: &AngleGrid, t: f64, p: f64) -> WideTaps {
    g.lookup_wide_angles(Angles {
        theta_deg: t,
        phi_deg: p,
    })
}

/// The blend for a material whose layer `l` is the constant `colours[l]`.
fn blend(w: &WideTaps, colours: &[f64]) -> f64 {
    w.combine(|l| Ok::<_, ()>([colours[l as usize] as f32; 3]))
        .unwrap()[0]
}

/// Colours rounded to f32 (what `combine` sees), so the reference works on the same values.
fn colours32(n: u32, seed: u64) -> Vec<f64> {
    let mut r = Rng::new(seed | 1);
    (0..n).map(|_| r.unit() as f32 as f64).collect()
}

/// The cubic through (x1, p1), (x2, p2) with slopes m1, m2, in polynomial form, at x.
fn hermite_poly(x1: f64, x2: f64, p1: f64, p2: f64, m1: f64, m2: f64, x: f64) -> f64 {
    let d = x2 - x1;
    let slope = (p2 - p1) / d;
    let c = (3.0 * slope - 2.0 * m1 - m2) / d;
    let e = (m1 + m2 - 2.0 * slope) / (d * d);
    let y = x - x1;
    p1 + m1 * y + c * y * y + e * y * y * y
}

/// Catmull-Rom through four (knot, value) pairs at x in [k1, k2], clamped to [p1, p2]'s range.
fn ref_cr(k: [f64; 4], p: [f64; 4], x: f64) -> f64 {
    let m1 = (p[2] - p[0]) / (k[2] - k[0]);
    let m2 = (p[3] - p[1]) / (k[3] - k[1]);
    let v = hermite_poly(k[1], k[2], p[1], p[2], m1, m2, x);
    v.max(p[1].min(p[2])).min(p[1].max(p[2]))
}

/// A ring's value at φ by the rules: the bracket by linear scan (across the seam), unwrapped knots.
fn ref_ring(phi: &[f32], ring: usize, colours: &[f64], p: f64) -> f64 {
    let n = phi.len();
    let c = |j: i64| colours[ring * n + j.rem_euclid(n as i64) as usize];
    if n == 1 {
        return c(0);
    }
    let at = |k: i64| {
        phi[k.rem_euclid(n as i64) as usize] as f64 + 360.0 * k.div_euclid(n as i64) as f64
    };
    // The unwrapped bracket a(j) <= x < a(j + 1) for x = p or p + 360.
    for j in 0..n as i64 {
        for x in [p, p + 360.0] {
            if at(j) <= x && x < at(j + 1) {
                let ks = [at(j - 1), at(j), at(j + 1), at(j + 2)];
                return ref_cr(ks, [c(j - 1), c(j), c(j + 1), c(j + 2)], x);
            }
        }
    }
    unreachable!("φ {p} has no bracket")
}

/// The Catmull-Rom value of the rules at (θ, φ) for constant-colour layers.
fn ref_value_cr(theta: &[f32], phi: &[f32], colours: &[f64], t: f64, p: f64) -> f64 {
    let pole = colours[theta.len() * phi.len()];
    let first = if theta[0] == 0.0 { 1 } else { 0 };
    let mut nodes: Vec<(f64, Option<usize>)> = vec![(0.0, None)];
    nodes.extend((first..theta.len()).map(|r| (theta[r] as f64, Some(r))));
    let value = |node: (f64, Option<usize>)| match node.1 {
        None => pole,
        Some(r) => ref_ring(phi, r, colours, p),
    };
    let last = *nodes.last().unwrap();
    if nodes.len() == 1 || t >= last.0 {
        return value(last) * ref_fade(theta, t);
    }
    let k = (0..nodes.len()).rfind(|&i| nodes[i].0 <= t).unwrap() as i64;
    let at = |i: i64| nodes[i.clamp(0, nodes.len() as i64 - 1) as usize];
    let ids = [k - 1, k, k + 1, k + 2].map(at);
    ref_cr(ids.map(|n| n.0), ids.map(value), t)
}

// ---------------------------------------------------------------------------------------------------
// Fixed cases

#[test]
fn catmull_rom_interpolates_the_measured_images_at_every_grid_point() {
    let g = grid(&[10.0, 30.0, 45.0, 70.0], &[0.0, 60.0, 150.0, 200.0, 300.0]);
    let colours = colours32(g.node_count(), 7);
    for (t, &th) in g.theta_deg().iter().enumerate() {
        for (p, &ph) in g.phi_deg().iter().enumerate() {
            let w = wide(&g, th as f64, ph as f64);
            let v = blend(&w, &colours);
            let want = colours[g.node(t as u32, p as u32) as usize];
            assert_eq!(v, want, "θ {th} φ {ph}: {w:?}");
        }
    }
}

#[test]
fn midway_on_a_uniform_grid_the_weights_are_minus_one_sixteenth_nine_sixteenths() {
    // Rings every 10° from 10°, azimuths every 30°: θ 25 is half-way in segment 20..30, φ 45 in 30..60.
    let g = AngleGrid::new(
        (1..=8).map(|i| i as f32 * 10.0).collect(),
        (0..12).map(|i| i as f32 * 30.0).collect(),
    )
    .unwrap();
    let w = wide(&g, 25.0, 45.0);
    assert_eq!((w.rows, w.cols, w.pole_rows), (4, 4, 0));
    let expect = [-1.0 / 16.0, 9.0 / 16.0, 9.0 / 16.0, -1.0 / 16.0];
    for (i, e) in expect.iter().enumerate() {
        assert!((w.row_weights[i] as f64 - e).abs() < 1e-7, "{w:?}");
        assert!((w.col_weights[i] as f64 - e).abs() < 1e-7, "{w:?}");
    }
    // Rows: rings 10, 20, 30, 40 (indices 0..3); columns: azimuths 0, 30, 60, 90.
    assert_eq!(w.layer(0, 0), g.node(0, 0));
    assert_eq!(w.layer(3, 3), g.node(3, 3));
    assert_eq!(w.scale, 1.0);
    assert_eq!(w.distinct_reads(), 16);
}

#[test]
fn below_the_first_ring_the_rows_are_pole_pole_first_second_with_the_clamped_end_weights() {
    // Uniform 10° rings from 10°: θ 5 is half-way pole → ring 10; knots 0, 0, 10, 20.
    let g = AngleGrid::new(
        (1..=4).map(|i| i as f32 * 10.0).collect(),
        vec![0.0, 90.0, 180.0, 270.0],
    )
    .unwrap();
    let w = wide(&g, 5.0, 100.0);
    assert_eq!(w.pole_rows, 0b0011);
    assert_eq!(w.layer(0, 0), g.pole_node());
    assert_eq!(w.layer(1, 2), g.pole_node());
    // s = 0.5, A = 1, B = 1/2: (−1/8, 9/16, 5/8, −1/16).
    let expect = [-0.125, 0.5625, 0.625, -0.0625];
    for (i, e) in expect.iter().enumerate() {
        assert!((w.row_weights[i] as f64 - e).abs() < 1e-7, "{w:?}");
    }
    // A pole row is read once; a repeated row not at all: 1 + 4 + 4.
    assert_eq!(w.distinct_reads(), 9);
}

#[test]
fn as_theta_goes_to_zero_the_value_converges_to_the_pole_layer_from_every_azimuth() {
    let g = grid(&[12.0, 30.0, 60.0], &[5.0, 100.0, 190.0, 280.0]);
    let colours = colours32(g.node_count(), 11);
    let pole = colours[g.pole_node() as usize];
    for k in 0..36 {
        let p = k as f64 * 10.0 + 0.3;
        assert_eq!(blend(&wide(&g, 0.0, p), &colours), pole, "φ {p}");
        for t in [1e-6, 1e-4, 1e-2] {
            let v = blend(&wide(&g, t, p), &colours);
            assert!(
                (v - pole).abs() <= 2.0 * t / 12.0,
                "θ {t} φ {p}: {v} vs {pole}"
            );
        }
    }
}

#[test]
fn the_phi_seam_is_continuous_and_wraps_with_unwrapped_angles() {
    // φ does not start at 0: the gap 280° → 10° (+360°) wraps.
    let g = grid(&[20.0, 50.0], &[10.0, 100.0, 190.0, 280.0]);
    let colours = colours32(g.node_count(), 3);
    for t in [10.0, 35.0, 70.0] {
        let a = blend(&wide(&g, t, 359.999), &colours);
        let b = blend(&wide(&g, t, 0.001), &colours);
        assert!((a - b).abs() < 1e-4, "θ {t}: {a} vs {b}");
        // In the gap the columns are 190, 280, 10, 100 (indices 2, 3, 0, 1).
        let w = wide(&g, t, 330.0);
        let row = if w.rows == 1 { 0 } else { 2 };
        let cols: Vec<u32> = (0..4).map(|c| w.layer(row, c) % 4).collect();
        assert_eq!(cols, vec![2, 3, 0, 1], "{w:?}");
        for p in [300.0, 330.0, 355.0, 5.0] {
            let want = ref_value_cr(g.theta_deg(), g.phi_deg(), &colours, t, p);
            let got = blend(&wide(&g, t, p), &colours);
            assert!((got - want).abs() < 1e-6, "θ {t} φ {p}: {got} vs {want}");
        }
    }
}

#[test]
fn beyond_the_last_ring_one_row_fades_linearly_to_exactly_zero_at_90_degrees() {
    let g = grid(&[20.0, 40.0, 60.0], &[0.0, 120.0, 240.0]);
    let colours = colours32(g.node_count(), 5);
    for (t, f) in [
        (60.0, 1.0),
        (67.5, 0.75),
        (75.0, 0.5),
        (89.0, 1.0 / 30.0),
        (90.0, 0.0),
    ] {
        let w = wide(&g, t, 77.0);
        assert_eq!(w.rows, 1, "θ {t}");
        assert!((w.scale as f64 - f).abs() < 1e-7, "θ {t}: {}", w.scale);
        let ring = ref_ring(g.phi_deg(), 2, &colours, 77.0);
        let v = blend(&w, &colours);
        assert!((v - ring * f).abs() < 1e-6, "θ {t}: {v} vs {}", ring * f);
    }
    assert_eq!(blend(&wide(&g, 90.0, 77.0), &colours), 0.0);
    // With the last ring at 90° there is no fade.
    let g = grid(&[30.0, 90.0], &[0.0, 180.0]);
    assert_eq!(wide(&g, 90.0, 10.0).scale, 1.0);
}

#[test]
fn light_at_or_below_the_horizon_gives_no_rows_and_exactly_zero() {
    let g = grid(&[20.0, 40.0], &[0.0, 90.0, 180.0, 270.0]);
    for l in [
        [1.0, 0.0, 0.0],
        [1.0, 0.0, -0.0],
        [0.3, 0.2, -1e-7],
        [0.0, 0.0, -1.0],
    ] {
        let w = g.lookup_wide(l).unwrap();
        assert_eq!(w, WideTaps::default(), "{l:?}");
        assert_eq!(blend(&w, &[1.0; 9]), 0.0);
    }
    assert_eq!(wide(&g, 90.5, 0.0), WideTaps::default());
}

#[test]
fn zero_nan_and_infinite_lights_are_invalid_arguments_and_the_four_tap_lookup_refuses_catmull_rom()
{
    let g = grid(&[20.0, 40.0], &[0.0, 180.0]);
    for l in [[0.0; 3], [f32::NAN, 0.0, 1.0], [0.0, f32::INFINITY, 1.0]] {
        assert!(
            matches!(g.lookup_wide(l), Err(Error::InvalidArgument(_))),
            "{l:?}"
        );
    }
    let e = g.lookup([0.0, 0.0, 1.0], CatmullRom).unwrap_err();
    assert!(e.to_string().contains("lookup_wide"), "{e}");
    // NaN angles give no rows rather than NaN weights.
    assert_eq!(wide(&g, f64::NAN, 0.0), WideTaps::default());
    assert_eq!(wide(&g, 30.0, f64::INFINITY), WideTaps::default());
}

#[test]
fn a_single_phi_file_has_one_column_and_does_not_depend_on_phi() {
    let g = grid(&[10.0, 35.0, 70.0], &[42.0]);
    let colours = colours32(g.node_count(), 13);
    for t in [3.0, 20.0, 50.0, 80.0] {
        let a = wide(&g, t, 0.0);
        assert_eq!(a.cols, 1);
        for p in [42.0, 100.0, 359.0] {
            assert_eq!(wide(&g, t, p), a, "θ {t} φ {p}");
        }
        let want = ref_value_cr(g.theta_deg(), g.phi_deg(), &colours, t, 0.0);
        assert!((blend(&a, &colours) - want).abs() < 1e-6);
    }
}

#[test]
fn a_single_theta_file_is_linear_between_the_pole_and_its_ring_since_both_ends_clamp() {
    let g = grid(&[50.0], &[0.0, 45.0, 120.0, 240.0]);
    let colours = colours32(g.node_count(), 17);
    let pole = colours[g.pole_node() as usize];
    for t in [0.0, 10.0, 25.0, 49.9] {
        let ring = ref_ring(g.phi_deg(), 0, &colours, 77.0);
        let want = pole + (ring - pole) * t / 50.0;
        let got = blend(&wide(&g, t, 77.0), &colours);
        assert!((got - want).abs() < 1e-6, "θ {t}: {got} vs {want}");
    }
}

#[test]
fn a_file_with_only_a_theta_zero_ring_is_the_pole_layer_fading_to_the_horizon() {
    let g = grid(&[0.0], &[0.0, 120.0, 240.0]);
    let w = wide(&g, 45.0, 10.0);
    assert_eq!((w.rows, w.cols, w.pole_rows), (1, 1, 1));
    assert_eq!(w.layer(0, 0), g.pole_node());
    assert!((w.scale - 0.5).abs() < 1e-7);
}

#[test]
fn a_theta_zero_ring_is_the_pole_node_and_its_own_layers_are_never_read() {
    let g = grid(&[0.0, 30.0, 60.0], &[0.0, 90.0, 180.0, 270.0]);
    let mut r = Rng::new(99);
    for _ in 0..2000 {
        let w = wide(&g, r.range(0.0, 90.0), r.range(0.0, 360.0));
        assert!(w.iter_nodes().all(|l| l >= 4), "{w:?}");
    }
}

#[test]
fn non_uniform_spacing_uses_the_actual_angles() {
    let theta = [7.5f32, 20.0, 41.0, 63.25, 80.0];
    let phi = [15.0f32, 40.0, 100.0, 200.0, 290.5];
    let g = grid(&theta, &phi);
    let colours = colours32(g.node_count(), 23);
    let mut r = Rng::new(5);
    for _ in 0..3000 {
        let (t, p) = (r.range(0.0, 90.0), r.range(0.0, 360.0));
        let want = ref_value_cr(&theta, &phi, &colours, t, p);
        let got = blend(&wide(&g, t, p), &colours);
        assert!((got - want).abs() < 1e-6, "θ {t} φ {p}: {got} vs {want}");
    }
}

#[test]
fn on_uniform_spacing_quadratics_are_reproduced_and_linear_functions_on_any_spacing() {
    // Layer value = f(θ): a monotone quadratic on uniform rings (exact for Catmull-Rom on segments with
    // both neighbours — the clamped end segments have one-sided tangents — and inside every bracket so
    // the clamp is idle), then a linear function on non-uniform rings (exact everywhere).
    for (theta, f, (lo, hi)) in [
        (
            (1..=8).map(|i| i as f32 * 10.0).collect::<Vec<_>>(),
            (|t: f64| 0.1 + (t / 100.0) * (t / 100.0)) as fn(f64) -> f64,
            (10.0, 70.0),
        ),
        (
            vec![7.5, 20.0, 41.0, 63.25, 80.0],
            |t: f64| 0.2 + t / 200.0,
            (0.0, 80.0),
        ),
    ] {
        let phi = [0.0f32, 90.0, 180.0, 270.0];
        let g = grid(&theta, &phi);
        let mut colours = vec![0.0; g.node_count() as usize];
        for (r, &t) in theta.iter().enumerate() {
            for p in 0..4 {
                colours[g.node(r as u32, p) as usize] = f(t as f64);
            }
        }
        colours[g.pole_node() as usize] = f(0.0);
        for k in 0..200 {
            let t = lo + (hi - lo) * k as f64 / 200.0;
            let got = blend(&wide(&g, t, 33.0), &colours);
            assert!((got - f(t)).abs() < 1e-6, "θ {t}: {got} vs {}", f(t));
        }
    }
}

#[test]
fn the_value_is_continuous_across_rings_and_azimuths() {
    let g = grid(
        &[8.0, 21.0, 33.0, 52.0, 70.0],
        &[0.0, 50.0, 130.0, 200.0, 260.0, 330.0],
    );
    let colours = colours32(g.node_count(), 41);
    for &t in &g.theta_deg()[..4] {
        let (a, b) = (t as f64 - 1e-7, t as f64 + 1e-7);
        for p in [10.0, 99.0, 345.0] {
            let (va, vb) = (
                blend(&wide(&g, a, p), &colours),
                blend(&wide(&g, b, p), &colours),
            );
            assert!((va - vb).abs() < 1e-5, "ring {t} φ {p}: {va} vs {vb}");
        }
    }
    for &p in g.phi_deg() {
        let (a, b) = ((p as f64 - 1e-7).rem_euclid(360.0), p as f64 + 1e-7);
        let (va, vb) = (
            blend(&wide(&g, 40.0, a), &colours),
            blend(&wide(&g, 40.0, b), &colours),
        );
        assert!((va - vb).abs() < 1e-5, "azimuth {p}: {va} vs {vb}");
    }
}

#[test]
fn the_blend_never_leaves_the_range_of_the_bracketing_samples_even_for_extreme_values() {
    // Arbitrary per-layer values, extremes included: the result stays within [min, max] of the 2 × 2
    // bracketing samples (so within all its samples, and ≥ 0 when they are).
    let g = grid(&[10.0, 30.0, 45.0, 70.0], &[0.0, 60.0, 150.0, 200.0, 300.0]);
    let extremes = [0.0f32, 1e-38, 1e-45, 1.0, 65504.0, 3.0e38, f32::MAX];
    let mut r = Rng::new(1234);
    for i in 0..20_000 {
        let values: Vec<f32> = (0..g.node_count())
            .map(|_| match r.below(3) {
                0 => extremes[r.below(extremes.len() as u64) as usize],
                1 => r.unit() as f32,
                _ => (r.unit() * 1e6) as f32,
            })
            .collect();
        let w = wide(&g, r.range(0.0, 90.0), r.range(0.0, 360.0));
        let v = w.combine(|l| Ok::<_, ()>([values[l as usize]; 3])).unwrap()[0];
        let named: Vec<f64> = w.iter_nodes().map(|l| values[l as usize] as f64).collect();
        let lo = named.iter().copied().fold(f64::INFINITY, f64::min) * w.scale as f64;
        let hi = named.iter().copied().fold(0.0, f64::max) * w.scale as f64;
        assert!(v.is_finite() && v >= 0.0, "#{i}: {v}");
        assert!(v >= lo && v <= hi, "#{i}: {v} outside [{lo}, {hi}] ({w:?})");
        // And within the bracketing 2 × 2 (rows 1, 2 × columns 1, 2) when there are 4 rows.
        if w.rows == 4 && w.cols == 4 {
            let mut b = Vec::new();
            for row in 1..3 {
                for col in 1..3 {
                    let c = if w.pole_rows & (1 << row) != 0 {
                        0
                    } else {
                        col
                    };
                    b.push(values[w.layer(row, c) as usize] as f64);
                }
            }
            let (blo, bhi) = (
                b.iter().copied().fold(f64::INFINITY, f64::min),
                b.iter().copied().fold(0.0, f64::max),
            );
            assert!(
                v >= blo && v <= bhi,
                "#{i}: {v} outside the bracket [{blo}, {bhi}]"
            );
        }
    }
}

#[test]
fn evaluate_stays_within_its_samples_range_on_files_with_extreme_texels() {
    // RGBA8 and RGBA16F files whose texels jump between 0 and the format's maximum: bilinear in (u, v)
    // then the clamped cubic never leaves [min, max] of the taps' samples and never goes negative.
    let g = grid(&[10.0, 30.0, 50.0, 70.0], &[0.0, 90.0, 180.0, 270.0]);
    for (format, top) in [
        (TexelFormat::Rgba8Unorm, 1.0f32),
        (TexelFormat::Rgba16Float, 65504.0),
    ] {
        let mut r = Rng::new(77);
        let layers: Vec<_> = (0..g.measured_node_count())
            .map(|_| {
                let mut img = LinearImage::filled(4, 4, [0.0; 4]);
                for t in img.texels.iter_mut() {
                    let v = |r: &mut Rng| match r.below(3) {
                        0 => 0.0,
                        1 => top,
                        _ => r.unit() as f32 * top,
                    };
                    *t = [v(&mut r), v(&mut r), v(&mut r), 1.0];
                }
                img
            })
            .collect();
        let (_dir, m) = write_and_open(&g, &layers, format, NO_FALLOFF);
        for _ in 0..3000 {
            let light = dir(r.range(0.0, 89.0), r.range(0.0, 360.0));
            let (u, v) = (r.unit() as f32, r.unit() as f32);
            let got = m
                .evaluate(u, v, light, [0.0, 0.0, 1.0], CatmullRom)
                .unwrap();
            let w = m.grid().lookup_wide(light).unwrap();
            for (ch, &g) in got.iter().enumerate() {
                let samples: Vec<f64> = w
                    .iter_nodes()
                    .map(|l| {
                        let t = m.cached_layer(l).unwrap();
                        let view = abtf_core::sampler::LayerView {
                            texels: &t,
                            format,
                            width: 4,
                            height: 4,
                        };
                        view.sample(u, v)[ch] as f64 * w.scale as f64
                    })
                    .collect();
                let lo = samples.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = samples.iter().copied().fold(0.0, f64::max);
                let g = g as f64;
                let slack = 1e-6 * hi.max(1.0);
                assert!(
                    g >= 0.0 && g >= lo - slack && g <= hi + slack,
                    "{format:?} {g} not in [{lo}, {hi}]"
                );
            }
        }
    }
}

#[test]
fn at_the_grid_points_catmull_rom_reads_the_one_image_bilinear_reads() {
    let g = grid(&[15.0, 40.0, 65.0], &[0.0, 120.0, 240.0]);
    for &t in g.theta_deg() {
        for &p in g.phi_deg() {
            // Exact angles (an f32 direction would move them off the node).
            let a = Angles {
                theta_deg: t as f64,
                phi_deg: p as f64,
            };
            let lin = g.lookup_angles(a, Bilinear);
            let lin_one: Vec<u32> = lin
                .iter()
                .filter(|&(_, w)| w == 1.0)
                .map(|(l, _)| l)
                .collect();
            let cr = g.lookup_wide_angles(a);
            let cr_one: Vec<u32> = (0..4)
                .flat_map(|r| (0..4).map(move |c| (r, c)))
                .filter(|&(r, c)| cr.row_weights[r] == 1.0 && cr.col_weights[c] == 1.0)
                .map(|(r, c)| cr.layer(r, c))
                .collect();
            assert_eq!(lin_one, cr_one, "θ {t} φ {p}");
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Properties over random grids

fn theta_list() -> impl Strategy<Value = Vec<f32>> {
    (
        prop::collection::btree_set(1u32..=899, 1..7),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(set, zero, ninety)| {
            let mut v: Vec<f32> = set.into_iter().map(|x| x as f32 / 10.0).collect();
            if zero {
                v.insert(0, 0.0);
            }
            if ninety {
                v.push(90.0);
            }
            v
        })
}

fn phi_list() -> impl Strategy<Value = Vec<f32>> {
    prop::collection::btree_set(0u32..3600, 1..9)
        .prop_map(|set| set.into_iter().map(|x| x as f32 / 10.0).collect())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn prop_catmull_rom_equals_the_rules_computed_independently(
        theta in theta_list(), phi in phi_list(), t in 0.0f64..=90.0, p in 0.0f64..360.0, seed in any::<u64>()
    ) {
        let g = AngleGrid::new(theta.clone(), phi.clone()).unwrap();
        let colours = colours32(g.node_count(), seed);
        let w = wide(&g, t, p);
        let got = blend(&w, &colours);
        let want = ref_value_cr(&theta, &phi, &colours, t, p);
        prop_assert!((got - want).abs() < 1e-5, "θ {} φ {}: {} vs {} ({:?})", t, p, got, want, w);
        // Well-formed: counts, layers in range, finite weights summing to 1.
        prop_assert!(w.rows == 1 || w.rows == 4);
        prop_assert!(w.iter_nodes().all(|l| l < g.node_count()));
        let rs: f32 = w.row_weights.iter().sum();
        let cs: f32 = w.col_weights.iter().sum();
        prop_assert!((rs - 1.0).abs() < 1e-5 && (cs - 1.0).abs() < 1e-5, "{:?}", w);
        prop_assert!(w.scale >= 0.0 && w.scale <= 1.0);
    }

    #[test]
    fn prop_scaled_inputs_give_the_same_wide_taps(
        theta in theta_list(), phi in phi_list(), t in 0.0f64..89.0, p in 0.0f64..360.0, e in -60i32..60
    ) {
        let g = AngleGrid::new(theta, phi).unwrap();
        let d = dir(t, p);
        let s = 2f32.powi(e);
        let a = g.lookup_wide(d).unwrap();
        let b = g.lookup_wide(d.map(|c| c * s)).unwrap();
        prop_assert_eq!(a, b);
    }
}
