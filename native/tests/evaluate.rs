//! `Material::evaluate`, the CPU reference, as specifications: texel sampling within a layer, the
//! observer fall-off, sRGB decoding before blending, the hard light cases end to end, and the issue's
//! "done when" criterion (the bilinear blend of the four surrounding layers, computed independently).
//!
//! Texel values in the sampling tests are dyadic fractions that RGBA16F stores exactly and whose
//! averages f32 computes exactly, and the test images are 4 × 2 so texel centres (i + 0.5)/4 and
//! (j + 0.5)/2 are exact in f32: those tests compare bit for bit.

mod common;

use abtf_core::texel::srgb_to_linear;
use abtf_core::Interpolation::{Bilinear, Nearest};
use abtf_core::{AngleGrid, Error, LinearImage, Material, ObserverFalloff, TexelFormat};
use common::*;

/// 4 × 2, every texel distinct; row 0 (the bottom row) first.
fn pattern(seed: f32) -> LinearImage {
    let mut img = LinearImage::filled(4, 2, [0.0; 4]);
    for y in 0..2u32 {
        for x in 0..4u32 {
            img.texels[(y * 4 + x) as usize] = [
                seed + x as f32 * 0.25 + y as f32 * 2.0,
                0.5 + y as f32 * 0.125 + x as f32 * 0.03125,
                seed * 0.5 + x as f32 * 0.0625,
                1.0,
            ];
        }
    }
    img
}

/// θ = [30, 60], φ = [0, 180]: layers 0, 1 (ring 30), 2, 3 (ring 60), pole 4; layer k is pattern(k).
fn patterned(format: TexelFormat, falloff: ObserverFalloff) -> (tempfile::TempDir, Material) {
    let grid = AngleGrid::new(vec![30.0, 60.0], vec![0.0, 180.0]).unwrap();
    let layers: Vec<_> = (0..4).map(|k| pattern(k as f32)).collect();
    write_and_open(&grid, &layers, format, falloff)
}

/// A light whose Nearest tap is layer 0 with weight exactly 1 (ring 30 is not the last ring).
const LIGHT_LAYER0: (f64, f64) = (31.0, 2.0);
const UP: [f32; 3] = [0.0, 0.0, 1.0];

fn rgb(t: [f32; 4]) -> [f32; 3] {
    [t[0], t[1], t[2]]
}

fn avg(ts: &[[f32; 4]]) -> [f32; 3] {
    // Pairwise, as exact dyadic arithmetic: (a + b)/2 and ((a + b)/2 + (c + d)/2)/2.
    let mid = |a: [f32; 4], b: [f32; 4]| [0, 1, 2, 3].map(|i| a[i] + (b[i] - a[i]) * 0.5);
    match ts {
        [a, b] => rgb(mid(*a, *b)),
        [a, b, c, d] => rgb(mid(mid(*a, *b), mid(*c, *d))),
        _ => unreachable!(),
    }
}

fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
}

// ---------------------------------------------------------------------------------------------------
// Within a layer

#[test]
fn evaluate_at_texel_centres_returns_the_texel_exactly() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let img = pattern(0.0);
    let light = dir(LIGHT_LAYER0.0, LIGHT_LAYER0.1);
    assert_eq!(m.lookup(light, Nearest).unwrap().nodes[0], 0);
    for y in 0..2 {
        for x in 0..4 {
            let (u, v) = ((x as f32 + 0.5) / 4.0, (y as f32 + 0.5) / 2.0);
            let got = m.evaluate(u, v, light, UP, Nearest).unwrap();
            assert_eq!(got, rgb(img.get(x, y)), "texel ({x}, {y}) at ({u}, {v})");
        }
    }
}

#[test]
fn u_zero_is_the_left_edge_and_v_zero_is_the_bottom_row_which_is_stored_first() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let img = pattern(0.0);
    let light = dir(LIGHT_LAYER0.0, LIGHT_LAYER0.1);
    let at = |u: f32, v: f32| m.evaluate(u, v, light, UP, Nearest).unwrap();
    // texels[0] is the bottom-left texel: just right of u = 0, just above v = 0.
    assert_eq!(at(0.125, 0.25), rgb(img.texels[0]));
    assert_eq!(at(0.875, 0.25), rgb(img.texels[3]), "bottom right");
    assert_eq!(
        at(0.125, 0.75),
        rgb(img.texels[4]),
        "top left (second stored row)"
    );
    assert_eq!(at(0.875, 0.75), rgb(img.texels[7]), "top right");
}

#[test]
fn evaluate_midway_between_texels_returns_their_average() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let img = pattern(0.0);
    let t = |x, y| img.get(x, y);
    let light = dir(LIGHT_LAYER0.0, LIGHT_LAYER0.1);
    let at = |u: f32, v: f32| m.evaluate(u, v, light, UP, Nearest).unwrap();
    assert_eq!(at(0.25, 0.25), avg(&[t(0, 0), t(1, 0)]), "between columns");
    assert_eq!(
        at(0.75, 0.75),
        avg(&[t(2, 1), t(3, 1)]),
        "between columns, top"
    );
    assert_eq!(at(0.125, 0.5), avg(&[t(0, 0), t(0, 1)]), "between rows");
    assert_eq!(
        at(0.5, 0.5),
        avg(&[t(1, 0), t(2, 0), t(1, 1), t(2, 1)]),
        "between four"
    );
    // The edges wrap: u = 0 is midway between the last column and the first, v = 0 between the top
    // row and the bottom one.
    assert_eq!(at(0.0, 0.25), avg(&[t(3, 0), t(0, 0)]), "u = 0");
    assert_eq!(at(0.125, 0.0), avg(&[t(0, 1), t(0, 0)]), "v = 0");
    assert_eq!(
        at(1.0, 1.0),
        avg(&[t(3, 1), t(0, 1), t(3, 0), t(0, 0)]),
        "corner"
    );
}

#[test]
fn texture_coordinates_repeat_u_plus_1_and_v_minus_3_give_the_same_value() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let light = dir(40.0, 100.0);
    let at = |u: f32, v: f32| m.evaluate(u, v, light, UP, Bilinear).unwrap();
    // Dyadic coordinates: u + 1 and v − 3 are exact in f32, so the value is bit-identical.
    for (u, v) in [
        (0.125, 0.25),
        (0.25, 0.5),
        (0.0, 0.0),
        (0.8125, 0.9375),
        (0.5, 0.0),
    ] {
        assert_eq!(at(u + 1.0, v - 3.0), at(u, v), "({u}, {v})");
        assert_eq!(at(u - 5.0, v + 2.0), at(u, v), "({u}, {v})");
    }
    // Any coordinates: u + 1 rounds in f32 (≤ 1.2e-7, i.e. ≤ 5e-7 texel on 4 texels; v − 3 ≤ 2.4e-7,
    // ≤ 5e-7 texel), and neighbouring texels differ by ≤ 2.5 here, so values agree to ≤ 2e-6.
    let mut r = Rng::new(21);
    for _ in 0..500 {
        let (u, v) = (r.unit() as f32, r.unit() as f32);
        assert!(
            close(at(u + 1.0, v - 3.0), at(u, v), 2e-6),
            "({u}, {v}): {:?} vs {:?}",
            at(u + 1.0, v - 3.0),
            at(u, v)
        );
    }
}

// ---------------------------------------------------------------------------------------------------
// sRGB

#[test]
fn srgb_layers_are_decoded_to_linear_before_blending_layers() {
    // One φ; ring 30 is black (code 0), ring 60 white (code 255). θ 45 is a 50/50 blend.
    let grid = AngleGrid::new(vec![30.0, 60.0], vec![0.0]).unwrap();
    let layers = [
        LinearImage::filled(2, 2, [0.0, 0.0, 0.0, 1.0]),
        LinearImage::filled(2, 2, [1.0, 1.0, 1.0, 1.0]),
    ];
    let (_d, m) = write_and_open(&grid, &layers, TexelFormat::Rgba8Srgb, NO_FALLOFF);
    assert_eq!(m.read_layer_vec(0, 0).unwrap()[..4], [0, 0, 0, 255]);
    assert_eq!(m.read_layer_vec(1, 0).unwrap()[..4], [255, 255, 255, 255]);
    let got = m.evaluate(0.3, 0.7, dir(45.0, 10.0), UP, Bilinear).unwrap();
    // 0.5 linear (not srgb_to_linear(0.5) ≈ 0.214); the weight through an f32 direction is good to
    // 5.9e-6° / 30° ≈ 2e-7.
    assert!(close(got, [0.5; 3], 1e-6), "{got:?}");
    assert!((srgb_to_linear(0.5) - 0.5).abs() > 0.2);
}

#[test]
fn srgb_texels_are_decoded_to_linear_before_filtering_within_a_layer() {
    let grid = AngleGrid::new(vec![30.0], vec![0.0]).unwrap();
    let mut img = LinearImage::filled(2, 1, [0.0, 0.0, 0.0, 1.0]);
    img.texels[1] = [1.0; 4];
    let (_d, m) = write_and_open(&grid, &[img], TexelFormat::Rgba8Srgb, NO_FALLOFF);
    // At the ring with Nearest: weight exactly 1 (θ ≤ the last ring, so no fade).
    let got = m.evaluate(0.5, 0.5, dir(20.0, 0.0), UP, Nearest).unwrap();
    // θ 20 is nearer 30 than the pole (0), so one tap on layer 0 with weight 1.
    assert_eq!(m.lookup(dir(20.0, 0.0), Nearest).unwrap().weights[0], 1.0);
    assert_eq!(got, [0.5; 3], "midway between codes 0 and 255");
}

// ---------------------------------------------------------------------------------------------------
// Observer fall-off

const FALLOFFS: [ObserverFalloff; 5] = [
    ObserverFalloff {
        strength: 0.25,
        exponent: 1.0,
    },
    ObserverFalloff {
        strength: 1.0,
        exponent: 1.0,
    },
    ObserverFalloff {
        strength: 1.0,
        exponent: 5.0,
    },
    ObserverFalloff {
        strength: 0.7,
        exponent: 0.0,
    },
    ObserverFalloff {
        strength: 0.5,
        exponent: 0.3,
    },
];

#[test]
fn observer_falloff_is_exactly_one_for_a_view_along_the_normal() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let light = dir(40.0, 100.0);
    for f in FALLOFFS {
        for view in [
            UP,
            [0.0, 0.0, 7.0],
            [0.0, 0.0, 3e38],
            [0.0, 0.0, 1e-40],
            [1e-30, 0.0, 1.0],
        ] {
            for (u, v) in [(0.125, 0.25), (0.3, 0.9)] {
                let with = m.evaluate_with(u, v, light, view, Bilinear, &f).unwrap();
                let none = m
                    .evaluate_with(u, v, light, UP, Bilinear, &NO_FALLOFF)
                    .unwrap();
                assert_eq!(
                    with.map(f32::to_bits),
                    none.map(f32::to_bits),
                    "{f:?} {view:?}"
                );
            }
        }
    }
}

#[test]
fn observer_falloff_is_one_minus_strength_times_one_minus_cos_theta_v_to_the_exponent() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let light = dir(40.0, 100.0);
    let base = m
        .evaluate_with(0.3, 0.6, light, UP, Bilinear, &NO_FALLOFF)
        .unwrap();
    for f in FALLOFFS {
        for tv in [10.0, 45.0, 60.0, 80.0, 89.9] {
            let view = dir(tv, 33.0);
            // cos θv of the f32 view vector, in f64.
            let (t, _) = node_angles(view).unwrap();
            let c = t.to_radians().cos();
            let want = 1.0 - f.strength as f64 * (1.0 - c.powf(f.exponent as f64));
            let got = m
                .evaluate_with(0.3, 0.6, light, view, Bilinear, &f)
                .unwrap();
            for i in 0..3 {
                // f32 output: relative 2^-24 for the product, plus the f64 → f32 of cos θv.
                let exp = base[i] as f64 * want;
                assert!(
                    (got[i] as f64 - exp).abs() <= 1e-6 * exp.abs().max(1e-3),
                    "{f:?} θv {tv}: {} vs {exp}",
                    got[i]
                );
            }
        }
    }
    // Worked values: θv 60 (cos ½) with strength ½, exponent 2 → 1 − ½·(1 − ¼) = 0.625.
    let f = ObserverFalloff {
        strength: 0.5,
        exponent: 2.0,
    };
    let got = m
        .evaluate_with(0.3, 0.6, light, [3f32.sqrt(), 0.0, 1.0], Bilinear, &f)
        .unwrap();
    assert!(
        close(got, base.map(|b| b * 0.625), 1e-6),
        "{got:?} vs {base:?}"
    );
}

#[test]
fn a_view_at_or_below_the_horizon_gives_exactly_zero() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let mut falloffs = FALLOFFS.to_vec();
    falloffs.push(NO_FALLOFF);
    for f in falloffs {
        for view in [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, -0.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, -1e-30],
            [0.0, -3e38, -1e-45],
        ] {
            for mode in MODES {
                let got = m
                    .evaluate_with(0.3, 0.6, dir(40.0, 100.0), view, mode, &f)
                    .unwrap();
                assert_eq!(got, [0.0; 3], "{f:?} {view:?}");
            }
        }
    }
}

#[test]
fn evaluate_with_overrides_the_files_falloff() {
    let file_falloff = ObserverFalloff {
        strength: 1.0,
        exponent: 1.0,
    };
    let (_d, m) = patterned(TexelFormat::Rgba16Float, file_falloff);
    assert_eq!(m.metadata().observer_falloff, file_falloff);
    let light = dir(40.0, 100.0);
    let view = [3f32.sqrt(), 0.0, 1.0]; // θv 60°, cos ½
    let base = m
        .evaluate_with(0.3, 0.6, light, UP, Bilinear, &NO_FALLOFF)
        .unwrap();
    let file = m.evaluate(0.3, 0.6, light, view, Bilinear).unwrap();
    assert!(close(file, base.map(|b| b * 0.5), 1e-6), "file's: {file:?}");
    let off = m
        .evaluate_with(0.3, 0.6, light, view, Bilinear, &NO_FALLOFF)
        .unwrap();
    assert_eq!(off, base, "strength 0 turns it off");
    let f = ObserverFalloff {
        strength: 0.5,
        exponent: 2.0,
    };
    let o = m
        .evaluate_with(0.3, 0.6, light, view, Bilinear, &f)
        .unwrap();
    assert!(close(o, base.map(|b| b * 0.625), 1e-6), "override: {o:?}");
}

// ---------------------------------------------------------------------------------------------------
// Light and input cases end to end

#[test]
fn light_at_or_below_the_horizon_evaluates_to_exactly_zero() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    for light in [
        [1.0, 0.0, 0.0],
        [1.0, 0.0, -0.0],
        [0.0, 0.0, -1.0],
        [0.2, 0.3, -1e-30],
        [-3e38, 1e-45, -1e-45],
    ] {
        for mode in MODES {
            for view in [UP, dir(70.0, 10.0)] {
                let got = m.evaluate(0.3, 0.6, light, view, mode).unwrap();
                assert_eq!(got, [0.0; 3], "{light:?} {mode:?}");
            }
        }
    }
}

#[test]
fn zero_nan_or_infinite_light_or_view_is_an_invalid_argument() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let good = dir(40.0, 100.0);
    let below = [0.0, 0.0, -1.0];
    let bad = [
        [0.0, 0.0, 0.0],
        [-0.0, 0.0, -0.0],
        [f32::NAN, 0.0, 1.0],
        [0.0, f32::NAN, 1.0],
        [0.0, 0.0, f32::NAN],
        [f32::INFINITY, 0.0, 1.0],
        [0.0, f32::NEG_INFINITY, 1.0],
        [0.0, 0.0, f32::INFINITY],
    ];
    let invalid = |r: abtf_core::Result<[f32; 3]>| matches!(r, Err(Error::InvalidArgument(_)));
    for b in bad {
        for mode in MODES {
            assert!(invalid(m.evaluate(0.3, 0.6, b, UP, mode)), "light {b:?}");
            assert!(invalid(m.evaluate(0.3, 0.6, good, b, mode)), "view {b:?}");
            // A bad view is refused even when the light is below the horizon, and vice versa.
            assert!(invalid(m.evaluate(0.3, 0.6, below, b, mode)), "view {b:?}");
            assert!(invalid(m.evaluate(0.3, 0.6, b, below, mode)), "light {b:?}");
        }
    }
    for (u, v) in [
        (f32::NAN, 0.5),
        (0.5, f32::INFINITY),
        (f32::NEG_INFINITY, 0.0),
    ] {
        assert!(invalid(m.evaluate(u, v, good, UP, Bilinear)), "({u}, {v})");
    }
    for (strength, exponent) in [
        (1.5, 1.0),
        (-0.1, 1.0),
        (f32::NAN, 1.0),
        (0.5, -1.0),
        (0.5, f32::INFINITY),
    ] {
        let f = ObserverFalloff { strength, exponent };
        assert!(
            invalid(m.evaluate_with(0.3, 0.6, good, UP, Bilinear, &f)),
            "{f:?}"
        );
    }
}

#[test]
fn unnormalised_light_and_view_give_the_same_colour() {
    let (_d, m) = patterned(TexelFormat::Rgba16Float, ObserverFalloff::default());
    let mut r = Rng::new(8);
    for _ in 0..300 {
        let light = dir(r.range(0.0, 89.0), r.range(0.0, 360.0));
        let view = dir(r.range(0.0, 89.0), r.range(0.0, 360.0));
        let (u, v) = (r.unit() as f32, r.unit() as f32);
        let base = m.evaluate(u, v, light, view, Bilinear).unwrap();
        // Powers of two scale exactly: bit-identical.
        for s in [2f32.powi(-60), 0.5, 8.0, 2f32.powi(70)] {
            let l = light.map(|c| c * s);
            let w = view.map(|c| c * s);
            if l.iter().chain(&w).all(|c| *c == 0.0 || c.abs() > 1e-37) {
                assert_eq!(m.evaluate(u, v, l, w, Bilinear).unwrap(), base, "× {s}");
            }
        }
        // Other scales round the vector in f32 (≤ 5.9e-6° turn): weights move ≤ 5.9e-6 / 30° spacing,
        // texels are ≤ 10, so colours agree to ≤ 1e-5.
        for s in [1e-30f32, 1e-3, 7.0, 1e30] {
            let got = m
                .evaluate(u, v, light.map(|c| c * s), view.map(|c| c * s), Bilinear)
                .unwrap();
            assert!(close(got, base, 1e-5), "× {s}: {got:?} vs {base:?}");
        }
    }
}

#[test]
fn a_value_beyond_the_binary16_range_never_turns_evaluate_into_nan() {
    // 1e5 is finite in f32 but above binary16's largest finite value (65504). The writer must refuse
    // it or store something finite; either way evaluate — even at the neighbouring texel's centre, where
    // that texel has weight 0 — must not return NaN or infinity.
    let grid = AngleGrid::new(vec![30.0], vec![0.0]).unwrap();
    let mut img = LinearImage::filled(2, 1, [1.0; 4]);
    img.texels[1] = [1e5, 1e5, 1e5, 1.0];
    let dir_ = tempfile::tempdir().unwrap();
    let path = dir_.path().join("hdr.abtf");
    let opts = abtf_core::WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        ..abtf_core::WriteOptions::default()
    };
    match abtf_core::write_material(&path, grid, &[img], opts) {
        Err(e) => assert!(matches!(e, Error::InvalidArgument(_)), "{e}"),
        Ok(()) => {
            let m = Material::open(&path).unwrap();
            for (u, v) in [(0.25, 0.5), (0.75, 0.5), (0.5, 0.5)] {
                for mode in MODES {
                    let got = m.evaluate(u, v, UP, UP, mode).unwrap();
                    assert!(
                        got.iter().all(|x| x.is_finite()),
                        "({u}, {v}) {mode:?}: {got:?}"
                    );
                }
            }
        }
    }
}

/// Constant-colour layers: layer k gets `colours[k]`. Returns the material and the colours as decoded
/// (exact for the chosen values: k/256 in RGBA16F, decoded 8-bit codes in sRGB).
fn constant_colour_material(
    grid: &AngleGrid,
    format: TexelFormat,
    seed: u64,
) -> (tempfile::TempDir, Material, Vec<[f64; 3]>) {
    let mut r = Rng::new(seed);
    let colours: Vec<[f32; 3]> = (0..grid.measured_node_count())
        .map(|_| match format {
            // k/256 for k < 1024: exact in binary16, and up to ~4 (HDR values above 1).
            TexelFormat::Rgba16Float => [0; 3].map(|_| r.below(1024) as f32 / 256.0),
            // An 8-bit code decoded: encoding it again gives the same code.
            _ => [0; 3].map(|_| srgb_to_linear(r.below(256) as f32 / 255.0)),
        })
        .collect();
    let layers: Vec<_> = colours
        .iter()
        .map(|c| LinearImage::filled(2, 2, [c[0], c[1], c[2], 1.0]))
        .collect();
    let (d, m) = write_and_open(grid, &layers, format, NO_FALLOFF);
    (d, m, colours.iter().map(|c| c.map(f64::from)).collect())
}

#[test]
fn at_the_normal_evaluate_returns_the_mean_of_ring_zero_and_approaches_it_from_every_azimuth() {
    for theta in [vec![10.0, 30.0, 60.0], vec![0.0, 20.0, 50.0]] {
        let grid = AngleGrid::new(theta.clone(), vec![0.0, 90.0, 180.0, 270.0]).unwrap();
        let (_d, m, c) = constant_colour_material(&grid, TexelFormat::Rgba16Float, 4);
        let mean = [0, 1, 2].map(|i| (0..4).map(|k| c[k][i]).sum::<f64>() / 4.0);
        let pole = m.evaluate(0.5, 0.5, UP, UP, Bilinear).unwrap();
        // The pole layer is stored in binary16: relative error ≤ 2^-11.
        for i in 0..3 {
            assert!(
                (pole[i] as f64 - mean[i]).abs() <= mean[i] * 4.9e-4 + 1e-7,
                "{theta:?}: pole {pole:?} vs mean {mean:?}"
            );
        }
        assert_eq!(m.evaluate(0.5, 0.5, UP, UP, Nearest).unwrap(), pole);
        let t1 = if theta[0] == 0.0 { theta[1] } else { theta[0] } as f64;
        for eps in [1.0, 1e-2, 1e-4] {
            for k in 0..72 {
                let got = m
                    .evaluate(0.5, 0.5, dir(eps, k as f64 * 5.0), UP, Bilinear)
                    .unwrap();
                // Colours ≤ 4: the value is within 4·θ/θ_first of the pole (+ angle rounding).
                let bound = 4.0 * (eps + 1.2e-5) / t1 + 1e-6;
                assert!(
                    close(got, pole, bound as f32),
                    "θ {eps}: {got:?} vs {pole:?}"
                );
            }
        }
    }
}

#[test]
fn past_the_last_ring_evaluate_fades_the_ring_value_to_zero_at_the_horizon() {
    let grid = AngleGrid::new(vec![10.0, 30.0, 60.0], vec![0.0, 90.0, 180.0, 270.0]).unwrap();
    let (_d, m, c) = constant_colour_material(&grid, TexelFormat::Rgba16Float, 6);
    // θ 75, φ 45: half of the 60° ring's value, which is the mean of azimuths 0 and 90 (layers 8, 9).
    let got = m.evaluate(0.5, 0.5, dir(75.0, 45.0), UP, Bilinear).unwrap();
    let want = [0, 1, 2].map(|i| (0.5 * 0.5 * (c[8][i] + c[9][i])) as f32);
    assert!(close(got, want, 1e-5), "{got:?} vs {want:?}");
    let got = m
        .evaluate(0.5, 0.5, [1.0, 1.0, 1e-30], UP, Bilinear)
        .unwrap();
    assert!(got.iter().all(|&x| (0.0..1e-28).contains(&x)), "{got:?}");
}

// ---------------------------------------------------------------------------------------------------
// Done when

/// The expected colour for a direction strictly inside the grid, from the angles alone: rings i, i + 1
/// with θ_i ≤ θ < θ_{i+1}, azimuths j, j + 1 (wrapping) around φ, and the four bilinear weights.
fn four_corner_blend(theta: &[f32], phi: &[f32], t: f64, p: f64, c: &[[f64; 3]]) -> [f64; 3] {
    let i = (0..theta.len() - 1)
        .find(|&i| theta[i] as f64 <= t && t < theta[i + 1] as f64)
        .expect("inside the grid");
    let a = (t - theta[i] as f64) / (theta[i + 1] - theta[i]) as f64;
    let n = phi.len();
    let (j0, j1, b) = if n == 1 {
        (0, 0, 0.0)
    } else {
        let j = (0..n)
            .find(|&j| {
                let gap = (phi[(j + 1) % n] as f64 - phi[j] as f64).rem_euclid(360.0);
                (p - phi[j] as f64).rem_euclid(360.0) < gap
            })
            .unwrap();
        let gap = (phi[(j + 1) % n] as f64 - phi[j] as f64).rem_euclid(360.0);
        (j, (j + 1) % n, (p - phi[j] as f64).rem_euclid(360.0) / gap)
    };
    let layer = |r: usize, q: usize| r * n + q;
    let corners = [
        (layer(i, j0), (1.0 - a) * (1.0 - b)),
        (layer(i, j1), (1.0 - a) * b),
        (layer(i + 1, j0), a * (1.0 - b)),
        (layer(i + 1, j1), a * b),
    ];
    [0, 1, 2].map(|ch| corners.iter().map(|&(l, w)| w * c[l][ch]).sum())
}

#[test]
fn done_when_inside_the_grid_evaluate_returns_the_bilinear_blend_of_the_four_surrounding_layer_colours(
) {
    let grids: [(Vec<f32>, Vec<f32>); 4] = [
        (
            vec![5.0, 12.0, 40.0, 41.0, 80.0],
            vec![0.0, 10.0, 30.0, 200.0, 350.0],
        ),
        (vec![10.0, 30.0, 60.0], vec![10.0, 100.0, 190.0, 280.0]),
        (vec![0.0, 20.0, 45.0, 70.0, 90.0], vec![0.0, 120.0, 240.0]),
        (
            AngleGrid::uniform(20, 24).unwrap().theta_deg().to_vec(),
            AngleGrid::uniform(20, 24).unwrap().phi_deg().to_vec(),
        ),
    ];
    let mut worst = 0.0f64;
    for (gi, (theta, phi)) in grids.iter().enumerate() {
        let grid = AngleGrid::new(theta.clone(), phi.clone()).unwrap();
        // "Above the first ring": the first ring with θ > 0 (a θ = 0 ring is the pole).
        let lo = theta.iter().copied().find(|&t| t > 0.0).unwrap() as f64;
        let hi = *theta.last().unwrap() as f64;
        for format in [TexelFormat::Rgba16Float, TexelFormat::Rgba8Srgb] {
            let (_d, m, c) = constant_colour_material(&grid, format, 100 + gi as u64);
            let mut r = Rng::new(1000 + gi as u64);
            for _ in 0..1500 {
                // Strictly inside, away from the first and last ring by 0.01° (well above DIR_ERR).
                let light = dir(r.range(lo + 0.01, hi - 0.01), r.range(0.0, 360.0));
                let (t, p) = node_angles(light).unwrap();
                let (u, v) = (r.range(-3.0, 3.0) as f32, r.range(-3.0, 3.0) as f32);
                let view = dir(r.range(0.0, 85.0), r.range(0.0, 360.0));
                let f = ObserverFalloff {
                    strength: r.unit() as f32,
                    exponent: r.range(0.0, 4.0) as f32,
                };
                let (vt, _) = node_angles(view).unwrap();
                let k =
                    1.0 - f.strength as f64 * (1.0 - vt.to_radians().cos().powf(f.exponent as f64));
                let want = four_corner_blend(theta, phi, t, p, &c).map(|x| x * k);
                let got = m.evaluate_with(u, v, light, view, Bilinear, &f).unwrap();
                for i in 0..3 {
                    let e = (got[i] as f64 - want[i]).abs();
                    worst = worst.max(e);
                    assert!(
                        e <= 1e-3,
                        "grid {gi} {format:?} θ {t} φ {p}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }
    eprintln!("done-when: worst |Δ| {worst:e}");
}
