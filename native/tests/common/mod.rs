//! Shared fixtures for the lookup and evaluate specifications.
//!
//! Everything here is written from the rules in `native/src/lookup.rs`'s module docs, independently of
//! the code under test: directions are built from angles in f64, angles are recovered from vectors with
//! `atan2(hypot(x, y), z)` (not `acos(z)`), and [`ref_bilinear`] / [`ref_nearest`] compute the taps a
//! correct lookup must give by walking the node list linearly (not by binary search).
#![allow(dead_code)]

use abtf_core::{AngleGrid, Interpolation, Material, Metadata, ObserverFalloff, Taps, TexelFormat};
use abtf_core::{LinearImage, WriteOptions};
use std::collections::BTreeMap;

/// A tangent-space unit direction for polar angle `theta` and azimuth `phi` (degrees), computed in f64
/// and rounded once to f32.
pub fn dir(theta_deg: f64, phi_deg: f64) -> [f32; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    ]
}

/// (θ, φ) in degrees of an f32 vector, computed independently of the crate (`atan2` for θ, which is
/// well conditioned at the pole); `None` at or below the horizon or for the zero vector.
pub fn node_angles(v: [f32; 3]) -> Option<(f64, f64)> {
    let v = v.map(f64::from);
    let m = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if m == 0.0 || !m.is_finite() {
        return None;
    }
    let s = v.map(|c| c / m);
    if s[2] <= 0.0 {
        return None;
    }
    let theta = s[0].hypot(s[1]).atan2(s[2]).to_degrees();
    let mut phi = s[1].atan2(s[0]).to_degrees().rem_euclid(360.0);
    if phi >= 360.0 {
        phi = 0.0;
    }
    Some((theta, phi))
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Node {
    Pole,
    Ring(usize),
    Horizon,
}

/// The θ nodes of the rules: the pole at 0, one node per ring with θ > 0, and the horizon at 90° unless
/// the last ring is at 90°.
fn nodes(theta: &[f32]) -> Vec<(f64, Node)> {
    let mut n = vec![(0.0, Node::Pole)];
    for (i, &t) in theta.iter().enumerate() {
        if t > 0.0 {
            n.push((t as f64, Node::Ring(i)));
        }
    }
    if *theta.last().unwrap() < 90.0 {
        n.push((90.0, Node::Horizon));
    }
    n
}

/// The azimuth indices bracketing `phi` circularly and the weight of the second, by linear scan.
fn ref_phi_bracket(phi_list: &[f32], phi: f64) -> (usize, usize, f64) {
    let n = phi_list.len();
    if n == 1 {
        return (0, 0, 0.0);
    }
    for j in 0..n {
        let k = (j + 1) % n;
        let gap = (phi_list[k] as f64 - phi_list[j] as f64).rem_euclid(360.0);
        let gap = if gap == 0.0 { 360.0 } else { gap };
        let off = (phi - phi_list[j] as f64).rem_euclid(360.0);
        if off < gap {
            return (j, k, off / gap);
        }
    }
    // Only reachable through rounding right at an azimuth: that azimuth, weight 1.
    let j = (0..n)
        .min_by(|&a, &b| {
            circ(phi, phi_list[a] as f64)
                .partial_cmp(&circ(phi, phi_list[b] as f64))
                .unwrap()
        })
        .unwrap();
    (j, j, 0.0)
}

/// Circular distance between two azimuths in degrees, in [0, 180].
pub fn circ(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn add(map: &mut BTreeMap<u32, f64>, layer: u32, w: f64) {
    *map.entry(layer).or_insert(0.0) += w;
}

/// The bilinear taps the rules call for at (θ, φ) degrees, as layer → weight.
pub fn ref_bilinear(theta: &[f32], phi: &[f32], t: f64, p: f64) -> BTreeMap<u32, f64> {
    let np = phi.len() as u32;
    let pole = theta.len() as u32 * np;
    let nodes = nodes(theta);
    let k = (0..nodes.len() - 1)
        .find(|&k| t <= nodes[k + 1].0)
        .unwrap_or(nodes.len() - 2);
    let (a0, n0) = nodes[k];
    let (a1, n1) = nodes[k + 1];
    let w = ((t - a0) / (a1 - a0)).clamp(0.0, 1.0);
    let mut out = BTreeMap::new();
    for (node, weight) in [(n0, 1.0 - w), (n1, w)] {
        match node {
            Node::Pole => add(&mut out, pole, weight),
            Node::Horizon => {}
            Node::Ring(r) => {
                let (j0, j1, wp) = ref_phi_bracket(phi, p);
                add(&mut out, r as u32 * np + j0 as u32, weight * (1.0 - wp));
                add(&mut out, r as u32 * np + j1 as u32, weight * wp);
            }
        }
    }
    out
}

/// The grazing fade factor of the rules: 1 up to the last θ node, then linear to 0 at 90°; 1 when the
/// last ring is at 90°. (With only a θ = 0 ring the last node is the pole, so it fades from 0°.)
pub fn ref_fade(theta: &[f32], t: f64) -> f64 {
    let last = *theta.last().unwrap() as f64;
    if last >= 90.0 || t <= last {
        1.0
    } else {
        ((90.0 - t) / (90.0 - last)).clamp(0.0, 1.0)
    }
}

/// The one nearest tap the rules call for: the node nearest in θ (ties to the lower θ), then the
/// azimuth nearest in circular distance (ties to the lower index), weighted by the grazing fade.
pub fn ref_nearest(theta: &[f32], phi: &[f32], t: f64, p: f64) -> (u32, f64) {
    let np = phi.len() as u32;
    let pole = theta.len() as u32 * np;
    let mut best = (f64::INFINITY, Node::Pole);
    for (a, node) in nodes(theta) {
        if node != Node::Horizon && (t - a).abs() < best.0 {
            best = ((t - a).abs(), node);
        }
    }
    let layer = match best.1 {
        Node::Ring(r) => {
            let mut bj = (f64::INFINITY, 0usize);
            for (j, &q) in phi.iter().enumerate() {
                if circ(p, q as f64) < bj.0 {
                    bj = (circ(p, q as f64), j);
                }
            }
            r as u32 * np + bj.1 as u32
        }
        _ => pole,
    };
    (layer, ref_fade(theta, t))
}

/// The taps as layer → weight (duplicates summed), for comparing with a reference.
pub fn weight_map(taps: &Taps) -> BTreeMap<u32, f64> {
    let mut m = BTreeMap::new();
    for (l, w) in taps.iter() {
        add(&mut m, l, w as f64);
    }
    m
}

/// The largest difference between two layer → weight maps over the union of their layers.
pub fn map_diff(a: &BTreeMap<u32, f64>, b: &BTreeMap<u32, f64>) -> f64 {
    a.keys()
        .chain(b.keys())
        .map(|k| (a.get(k).copied().unwrap_or(0.0) - b.get(k).copied().unwrap_or(0.0)).abs())
        .fold(0.0, f64::max)
}

/// Σ w · colour[layer]: the value a constant-colour-per-layer material would show.
pub fn value(taps: &Taps, colours: &[f64]) -> f64 {
    taps.iter()
        .map(|(l, w)| w as f64 * colours[l as usize])
        .sum()
}

/// Σ w · colour[layer] for a reference map.
pub fn ref_value(map: &BTreeMap<u32, f64>, colours: &[f64]) -> f64 {
    map.iter().map(|(&l, &w)| w * colours[l as usize]).sum()
}

/// The tests' seeded generator (one for the whole workspace).
pub use abtf_testkit::Rng;

/// Writes `layers` (grid layers in layer order; the writer adds the pole layer) to a temporary file and
/// opens it. The directory must outlive the material.
pub fn write_and_open(
    grid: &AngleGrid,
    layers: &[LinearImage],
    format: TexelFormat,
    falloff: ObserverFalloff,
) -> (tempfile::TempDir, Material) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.abtf");
    let opts = WriteOptions {
        texel_format: format,
        mips: false,
        metadata: Metadata {
            observer_falloff: falloff,
            ..Metadata::default()
        },
        ..WriteOptions::default()
    };
    abtf_core::write_material(&path, grid.clone(), layers, opts).unwrap();
    let m = Material::open(&path).unwrap();
    (dir, m)
}

/// The fall-off that leaves colours untouched.
pub const NO_FALLOFF: ObserverFalloff = ObserverFalloff {
    strength: 0.0,
    exponent: 1.0,
};

/// Both interpolation modes.
pub const MODES: [Interpolation; 2] = [Interpolation::Nearest, Interpolation::Bilinear];
