//! The directions the harness asks about: every hard case the lookup has a rule for, and seeded random
//! ones. Both are turned into [`Item`]s for each mode.

use crate::pipeline::Item;
use abtf::AngleGrid;

/// Where a light direction came from (for the report of a failure).
#[derive(Clone, Debug)]
pub struct Case {
    pub what: String,
    pub light: [f32; 3],
}

/// A unit direction for (θ, φ) in degrees, rounded to f32.
pub fn dir(theta_deg: f64, phi_deg: f64) -> [f32; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    ]
}

/// Every hard case for `grid`: the pole from many azimuths and at tiny tilts, φ = 0 / 359.999 / the
/// grid's azimuths, the wrapped seam gap, on and between rings, between the pole and the first ring,
/// grazing past the last ring, z = 0 / −0 / slightly negative, the zero vector, NaN and ±∞
/// components, huge and tiny scales, denormals, and exact ties on axes and diagonals.
pub fn hard_cases(grid: &AngleGrid) -> Vec<Case> {
    let mut c = Vec::new();
    let mut add = |what: String, light: [f32; 3]| c.push(Case { what, light });
    let theta: Vec<f64> = grid.theta_deg().iter().map(|&t| t as f64).collect();
    let phi: Vec<f64> = grid.phi_deg().iter().map(|&p| p as f64).collect();
    let ring_nodes: Vec<f64> = theta.iter().copied().filter(|&t| t > 0.0).collect();
    let t_first = ring_nodes.first().copied().unwrap_or(90.0);
    let t_last = *theta.last().unwrap();

    // The pole.
    for l in [
        [0.0, 0.0, 1.0],
        [-0.0, -0.0, 1.0],
        [0.0, -0.0, 1.0],
        [-0.0, 0.0, 1.0],
        [0.0, 0.0, 1e-30],
        [0.0, 0.0, 3e30],
        [0.0, 0.0, f32::MAX],
        [0.0, 0.0, f32::MIN_POSITIVE],
    ] {
        add(format!("pole {l:?}"), l);
    }
    for k in 0..24 {
        let p = k as f64 * 15.0 + 0.5;
        for tilt in [1e-6, 1e-4, 1e-2, 0.1] {
            add(format!("pole tilt {tilt}° at φ {p}"), dir(tilt, p));
        }
    }
    add("x = 1e-7".into(), [1e-7, 0.0, 1.0]);
    add("y = -1e-20".into(), [0.0, -1e-20, 1.0]);
    add("xy = 1e-38".into(), [1e-38, 1e-38, 1.0]);

    // Azimuths: 0, just below 360, the grid's own, the seam gap.
    let mid_theta = if ring_nodes.len() > 1 {
        0.5 * (ring_nodes[0] + ring_nodes[1])
    } else {
        0.5 * (t_first + 90.0)
    };
    for t in [t_first * 0.5 + 0.3, mid_theta, 0.5 * (t_last + 90.0)] {
        add(format!("φ 0 at θ {t}"), dir(t, 0.0));
        add(format!("φ 359.999 at θ {t}"), dir(t, 359.999));
        add(format!("φ -0 at θ {t}"), {
            let d = dir(t, 0.0);
            [d[0], -0.0, d[2]]
        });
        for &p in &phi {
            add(format!("grid φ {p} at θ {t}"), dir(t, p));
            add(format!("grid φ {p} + 1e-3 at θ {t}"), dir(t, p + 1e-3));
        }
        let (first, last) = (phi[0], phi[phi.len() - 1]);
        let gap = first + 360.0 - last;
        for f in [0.001, 0.25, 0.49, 0.51, 0.75, 0.999] {
            let p = (last + f * gap).rem_euclid(360.0);
            add(format!("seam gap {f} (φ {p}) at θ {t}"), dir(t, p));
        }
    }

    // θ: on rings, between rings, between the pole and the first ring, grazing.
    for &t in &theta {
        if t < 90.0 {
            add(format!("on ring θ {t}"), dir(t, 17.0));
            add(format!("on ring θ {t} + 1e-4"), dir(t + 1e-4, 200.0));
        }
    }
    for w in ring_nodes.windows(2) {
        for f in [0.1, 0.5, 0.9] {
            let t = w[0] + f * (w[1] - w[0]);
            add(format!("between rings θ {t}"), dir(t, 123.0));
        }
    }
    for f in [0.01, 0.25, 0.5, 0.75, 0.99] {
        let t = f * t_first;
        add(format!("pole..first ring θ {t}"), dir(t, 250.0));
    }
    for t in [0.5 * (t_last + 90.0), 89.0, 89.9, 89.9999] {
        if t > t_last {
            add(format!("grazing θ {t}"), dir(t, 311.0));
        }
    }
    add("grazing z 1e-6".into(), [1.0, 0.0, 1e-6]);
    add("grazing z 1e-30".into(), [1.0, 1.0, 1e-30]);

    // The horizon and below.
    for l in [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, -0.0],
        [1.0, 0.0, -1e-7],
        [1.0, 0.0, -1e-30],
        [0.3, -0.2, -0.9],
        [0.0, 0.0, -1.0],
    ] {
        add(format!("horizon/below {l:?}"), l);
    }

    // Invalid input.
    let (nan, inf) = (f32::NAN, f32::INFINITY);
    for l in [
        [0.0, 0.0, 0.0],
        [-0.0, -0.0, -0.0],
        [nan, 0.0, 1.0],
        [0.0, nan, 1.0],
        [0.0, 0.0, nan],
        [nan, nan, nan],
        [inf, 0.0, 1.0],
        [0.0, -inf, 1.0],
        [0.0, 0.0, inf],
        [0.0, 0.0, -inf],
        [inf, inf, inf],
        [f32::from_bits(0x7fc0_1234), 0.5, 0.5],
    ] {
        add(format!("invalid {l:?}"), l);
    }

    // Scales.
    for s in [1e-37f32, 1e-20, 1e-3, 7.0, 1e20, 3e38] {
        let d = dir(33.0, 77.0);
        add(format!("scale {s}"), [d[0] * s, d[1] * s, d[2] * s]);
    }
    add("huge mixed".into(), [-3e38, 1e38, 3.4e38]);
    add("tiny mixed".into(), [1e-37, 2e-37, 3e-37]);

    // Exact ties: axes and diagonals give exact 0/45/90/... in both f32 and f64.
    for z in [1.0f32, 0.5, 2.0, 1e-3, 1e3] {
        for (x, y) in [
            (1.0f32, 0.0f32),
            (0.0, 1.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
            (-1.0, -1.0),
            (1.0, -1.0),
        ] {
            add(format!("axis/diagonal ({x}, {y}, {z})"), [x, y, z]);
        }
    }
    c
}

/// Denormal directions: the reference (f64) accepts them; a GPU that flushes denormals sees zero.
pub fn denormal_cases() -> Vec<Case> {
    [
        [0.0, 0.0, 1e-40],
        [1e-40, 0.0, 1e-40],
        [0.0, 0.0, f32::from_bits(1)],
    ]
    .into_iter()
    .map(|l| Case {
        what: format!("denormal {l:?}"),
        light: l,
    })
    .collect()
}

pub use abtf_testkit::Rng;

/// A direction uniform on the sphere, flipped into the upper hemisphere with probability
/// `upper`, scaled by 10^[−30, 30].
pub fn random_direction(rng: &mut Rng, upper: f64) -> [f32; 3] {
    let z = rng.range(-1.0, 1.0);
    let a = rng.range(0.0, std::f64::consts::TAU);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let z = if rng.unit() < upper {
        z.abs()
    } else {
        -z.abs()
    };
    let s = 10f64.powf(rng.range(-30.0, 30.0));
    [
        (r * a.cos() * s) as f32,
        (r * a.sin() * s) as f32,
        (z * s) as f32,
    ]
}

/// Items for `lights` in `mode`: random uv (also outside [0, 1]), random views (some below the
/// horizon, some along the normal) and random valid fall-off parameters.
pub fn items(lights: &[Case], mode: u32, rng: &mut Rng) -> Vec<Item> {
    lights
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let view = match i % 11 {
                0 => [0.0, 0.0, 2.5],
                1 => [0.2, 0.1, -0.5],
                _ => random_direction(rng, 0.97),
            };
            let exponent = if i % 13 == 0 {
                0.0
            } else {
                rng.range(0.0, 8.0)
            };
            Item {
                light: [c.light[0], c.light[1], c.light[2], 0.0],
                view: [view[0], view[1], view[2], 0.0],
                uv_falloff: [
                    rng.range(-3.0, 4.0) as f32,
                    rng.range(-3.0, 4.0) as f32,
                    rng.unit() as f32,
                    exponent as f32,
                ],
                mode: [mode, 0, 0, 0],
            }
        })
        .collect()
}

/// Items with invalid or edge views (zero, NaN, ±∞, z ≤ 0, along the normal) for a valid light.
pub fn view_cases(mode: u32) -> Vec<Item> {
    let (nan, inf) = (f32::NAN, f32::INFINITY);
    [
        [0.0, 0.0, 0.0],
        [nan, 0.0, 1.0],
        [0.0, inf, 1.0],
        [0.0, 0.0, -inf],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, -0.0],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1e-30],
        [0.0, 0.0, 3e38],
        [1e-30, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ]
    .into_iter()
    .map(|v| Item {
        light: [0.3, 0.2, 0.9, 0.0],
        view: [v[0], v[1], v[2], 0.0],
        uv_falloff: [0.3, 0.7, 0.6, 2.0],
        mode: [mode, 0, 0, 0],
    })
    .collect()
}
