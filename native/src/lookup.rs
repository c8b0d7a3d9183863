//! The θ/φ lookup — the one definition. The HLSL in `shaders/` mirrors this module.
//!
//! A light direction in tangent space (x along u, y along v, z along the normal) becomes θ = acos(z)
//! (computed as atan2(√(x² + y²), z), which keeps full precision near the normal) and φ = atan2(y, x) in
//! [0°, 360°), and then at most four layers with weights.
//!
//! Taps may carry weight 0 (e.g. exactly at the pole, bilinear gives the pole layer with weight 1 and the
//! first ring's two azimuths with weight 0); which layers such slots name is unspecified, so compare
//! taps by their weighted layers only.
//!
//! # Nodes
//! The lookup interpolates between *nodes* along θ:
//! - the **pole node** at θ = 0: the pole layer (mean of ring 0's images), independent of φ;
//! - one **ring node** per ring with θ > 0, valued by interpolating that ring's images in φ;
//!   a ring at θ = 0 is not a ring node: it *is* the pole node (its images are one physical direction);
//! - the **horizon node** at θ = 90°, valued exactly 0 — unless the last ring is at 90°.
//!
//! # Rules
//! - **Bilinear**: linear in θ (degrees) between the two nodes bracketing θ, and within a ring linear
//!   in φ (degrees) between the two azimuths bracketing φ, wrapping across 360°/0°. At most 4 taps.
//! - **Nearest**: the node nearest in θ (ties go to the lower θ) and within a ring the azimuth nearest in
//!   circular φ distance (ties go to the lower index, also across the seam). One tap. "Nearest" is measured in (θ, φ)
//!   coordinates, not along the sphere, so the shader can find it in O(log n) exactly like this code.
//! - **Pole**: below the first ring node, the value blends from the ring toward the pole node, so φ
//!   stops mattering as θ → 0 and the result is continuous at the normal from every azimuth.
//! - **Seam**: φ wraps, so the result is continuous across 0°/360°.
//! - **Grazing**: beyond the last ring node the last node's value fades linearly to exactly 0 at θ = 90°
//!   (never extrapolated); Nearest applies the same fade factor to its one tap.
//! - **Horizon**: a light with z ≤ 0 (after normalising) gives no taps: the result is exactly 0.
//! - **Input**: any non-zero finite vector is normalised first (scaled inputs give identical taps);
//!   a zero, NaN or infinite component is an [`crate::Error::InvalidArgument`].
//!
//! Weights are ≥ 0, sum to 1 except in the grazing fade (where they sum to the fade factor), and are
//! never NaN or infinite.

use crate::error::{Error, Result};
use crate::grid::AngleGrid;

/// How to blend measured images.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// One image: the nearest node in (θ, φ).
    Nearest = 0,
    /// Up to four images: linear in θ between rings, linear in φ within each ring.
    Bilinear = 1,
}

impl Interpolation {
    /// The mode for a C ABI value.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            0 => Some(Interpolation::Nearest),
            1 => Some(Interpolation::Bilinear),
            _ => None,
        }
    }
}

/// Up to four layers and their weights. Unused slots have layer 0 and weight 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Taps {
    pub count: u32,
    pub layers: [u32; 4],
    pub weights: [f32; 4],
}

impl Taps {
    fn push(&mut self, layer: u32, weight: f64) {
        let i = self.count as usize;
        self.layers[i] = layer;
        self.weights[i] = weight as f32;
        self.count += 1;
    }

    /// The used (layer, weight) pairs.
    pub fn iter(&self) -> impl Iterator<Item = (u32, f32)> + '_ {
        (0..self.count as usize).map(|i| (self.layers[i], self.weights[i]))
    }

    /// Sum of the weights: 1, the fade factor when grazing, 0 below the horizon.
    pub fn weight_sum(&self) -> f32 {
        self.iter().map(|(_, w)| w).sum()
    }
}

/// A direction turned into angles, degrees. `None` from [`direction_angles`] means at or below the horizon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angles {
    pub theta_deg: f64,
    pub phi_deg: f64,
}

/// Normalises a tangent-space direction and returns its (θ, φ), or `Ok(None)` when z ≤ 0.
pub fn direction_angles(dir: [f32; 3], what: &str) -> Result<Option<Angles>> {
    let n = normalize(dir, what)?;
    if n[2] <= 0.0 {
        return Ok(None);
    }
    // atan2 of (sin θ, cos θ) keeps full precision near the normal, where acos(z) loses it.
    let theta_deg = n[0].hypot(n[1]).atan2(n[2]).to_degrees();
    let mut phi_deg = n[1].atan2(n[0]).to_degrees();
    if phi_deg < 0.0 {
        phi_deg += 360.0;
    }
    if phi_deg >= 360.0 {
        phi_deg = 0.0;
    }
    Ok(Some(Angles { theta_deg, phi_deg }))
}

/// A unit vector (f64) in the direction of `v`; an error for zero, NaN or infinite input.
pub fn normalize(v: [f32; 3], what: &str) -> Result<[f64; 3]> {
    if v.iter().any(|c| !c.is_finite()) {
        return Err(Error::invalid(format!(
            "the {what} direction {v:?} has a NaN or infinite component"
        )));
    }
    let v = v.map(f64::from);
    // Scale by the largest component first so tiny and huge inputs neither underflow nor overflow.
    let m = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if m == 0.0 {
        return Err(Error::invalid(format!(
            "the {what} direction is the zero vector"
        )));
    }
    let s = v.map(|c| c / m);
    let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Ok(s.map(|c| c / len))
}

impl AngleGrid {
    /// The taps for a tangent-space light direction (any length). See the module docs for the rules.
    pub fn lookup(&self, light: [f32; 3], mode: Interpolation) -> Result<Taps> {
        Ok(match direction_angles(light, "light")? {
            None => Taps::default(),
            Some(a) => self.lookup_angles(a, mode),
        })
    }

    /// The taps for a direction already in angles, degrees. θ below 0 counts as 0 and above 90 as below
    /// the horizon (no taps); φ is wrapped into [0, 360); a NaN or infinite angle gives no taps.
    pub fn lookup_angles(&self, a: Angles, mode: Interpolation) -> Taps {
        if !(a.theta_deg.is_finite() && a.phi_deg.is_finite()) || a.theta_deg > 90.0 {
            return Taps::default();
        }
        let mut phi_deg = a.phi_deg.rem_euclid(360.0);
        if phi_deg >= 360.0 {
            phi_deg = 0.0;
        }
        let a = Angles {
            theta_deg: a.theta_deg.max(0.0),
            phi_deg,
        };
        let theta = self.theta_deg();
        // Ring nodes are the rings with θ > 0; a θ = 0 ring is the pole node.
        let first = if theta[0] == 0.0 { 1 } else { 0 };
        let last = theta.len() - 1;
        let t = a.theta_deg;
        let mut taps = Taps::default();

        if first > last {
            // Only a θ = 0 ring: the pole node fading to the horizon.
            taps.push(self.pole_layer(), fade(t, 0.0));
            return taps;
        }
        let t_first = theta[first] as f64;
        let t_last = theta[last] as f64;

        match mode {
            Interpolation::Bilinear => {
                if t < t_first {
                    let w = t / t_first;
                    taps.push(self.pole_layer(), 1.0 - w);
                    self.ring_bilinear(first, a.phi_deg, w, &mut taps);
                } else if t >= t_last {
                    self.ring_bilinear(last, a.phi_deg, fade(t, t_last), &mut taps);
                } else {
                    // theta[first..=last] brackets t: find i with theta[i] <= t < theta[i + 1].
                    let i = first + theta[first..].partition_point(|&x| x as f64 <= t) - 1;
                    let (t0, t1) = (theta[i] as f64, theta[i + 1] as f64);
                    let w = (t - t0) / (t1 - t0);
                    self.ring_bilinear(i, a.phi_deg, 1.0 - w, &mut taps);
                    self.ring_bilinear(i + 1, a.phi_deg, w, &mut taps);
                }
            }
            Interpolation::Nearest => {
                let ring = if t < t_first {
                    // The pole node sits at θ = 0; ties go to the lower θ.
                    if t <= t_first - t {
                        None
                    } else {
                        Some(first)
                    }
                } else if t >= t_last {
                    Some(last)
                } else {
                    let i = first + theta[first..].partition_point(|&x| x as f64 <= t) - 1;
                    let (t0, t1) = (theta[i] as f64, theta[i + 1] as f64);
                    Some(if t1 - t < t - t0 { i + 1 } else { i })
                };
                match ring {
                    None => taps.push(self.pole_layer(), 1.0),
                    Some(r) => {
                        let (p0, p1, w) = self.phi_bracket(a.phi_deg);
                        // Ties go to the lower index (p1 < p0 only across the seam).
                        let p = if w > 0.5 || (w == 0.5 && p1 < p0) {
                            p1
                        } else {
                            p0
                        };
                        let weight = if r == last { fade(t, t_last) } else { 1.0 };
                        taps.push(self.layer(r as u32, p), weight);
                    }
                }
            }
        }
        taps
    }

    /// Adds ring `r` interpolated in φ, scaled by `scale`: two taps, or one when the file has one φ.
    fn ring_bilinear(&self, r: usize, phi: f64, scale: f64, taps: &mut Taps) {
        let (p0, p1, w) = self.phi_bracket(phi);
        if p0 == p1 {
            taps.push(self.layer(r as u32, p0), scale);
        } else {
            taps.push(self.layer(r as u32, p0), scale * (1.0 - w));
            taps.push(self.layer(r as u32, p1), scale * w);
        }
    }

    /// The azimuth indices bracketing `phi` (wrapping across 360°) and the weight of the second one.
    fn phi_bracket(&self, phi: f64) -> (u32, u32, f64) {
        let p = self.phi_deg();
        let n = p.len();
        if n == 1 {
            return (0, 0, 0.0);
        }
        let (first, last) = (p[0] as f64, p[n - 1] as f64);
        if phi < first || phi >= last {
            // The wrapped gap from the last azimuth to the first + 360°.
            let span = first + 360.0 - last;
            let off = if phi >= last {
                phi - last
            } else {
                phi + 360.0 - last
            };
            return ((n - 1) as u32, 0, (off / span).clamp(0.0, 1.0));
        }
        let j = p.partition_point(|&x| x as f64 <= phi) - 1;
        let (a, b) = (p[j] as f64, p[j + 1] as f64);
        (
            j as u32,
            j as u32 + 1,
            ((phi - a) / (b - a)).clamp(0.0, 1.0),
        )
    }
}

/// The grazing fade: 1 at `from` degrees, falling linearly to 0 at θ = 90°; 1 when `from` is 90°.
fn fade(theta: f64, from: f64) -> f64 {
    if from >= 90.0 || theta <= from {
        1.0
    } else {
        ((90.0 - theta) / (90.0 - from)).clamp(0.0, 1.0)
    }
}
