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
//!
//! # Catmull-Rom ([`Interpolation::CatmullRom`], [`AngleGrid::lookup_wide`])
//! A higher order over the angles, 16 layers at most, described by [`WideTaps`] (4 θ rows × 4 φ columns)
//! rather than [`Taps`]:
//! - **Nodes** along θ are the pole node (θ = 0) and the ring nodes, as above; there is no horizon node.
//!   For θ in the segment between nodes k and k + 1, the rows are nodes k − 1, k, k + 1, k + 2; at the
//!   ends the missing node is the end node repeated (row 0 = row 1 on the first segment, row 3 = row 2
//!   on the last), which makes a segment with no outer neighbours exactly linear.
//! - **Columns** are the azimuths j − 1, j, j + 1, j + 2 around the bracket (j, j + 1) of bilinear,
//!   wrapping across the seam with unwrapped angles (φ − 360°, φ + 360°), so φ is continuous at 0°/360°.
//!   With one φ there is one column; with 2 or 3 azimuths columns repeat layers (at angles 360° apart).
//! - **Weights** are those of non-uniform Catmull-Rom: the cubic Hermite segment between the two
//!   middle knots with tangents (p[i+1] − p[i−1]) / (x[i+1] − x[i−1]) at the actual angles (degrees),
//!   so non-uniform spacing is honoured. They may be negative; each set sums to 1.
//! - **Blend** (two stages, per RGB channel): each ring row's value is Σ col_weight × sample, clamped
//!   to [min, max] of its two middle samples (columns 1 and 2); a pole row's value is the pole layer's
//!   sample. The θ value is Σ row_weight × row value, clamped to [min, max] of the two middle rows'
//!   values (rows 1 and 2). **So the result never leaves the range of the 2 × 2 bracketing samples**
//!   and is never negative when they are not; it is continuous (each clamp's bounds contain the value
//!   the cubic takes at the knots) and interpolates the samples at the grid points.
//! - **Pole**: below the first ring node the rows are pole, pole, first ring, second ring; φ stops
//!   mattering as θ → 0 exactly as for bilinear.
//! - **Grazing**: beyond the last ring node there is one row, the last ring (Catmull-Rom in φ), times
//!   the same linear fade as bilinear ([`WideTaps::scale`]); with a last ring at 90° no fade.
//! - **Horizon / input**: as above (z ≤ 0: no rows, exactly 0; zero/NaN/∞: invalid argument).
//! - A file with only a θ = 0 ring: one row, one column, the pole layer, times the fade from 0°.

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
    /// Up to sixteen images: Catmull-Rom in θ over 4 nodes and in φ over 4 azimuths, each stage
    /// clamped to the range of its two bracketing values so it never overshoots ([`WideTaps`]).
    CatmullRom = 2,
}

impl Interpolation {
    /// The mode for a C ABI value.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            0 => Some(Interpolation::Nearest),
            1 => Some(Interpolation::Bilinear),
            2 => Some(Interpolation::CatmullRom),
            _ => None,
        }
    }
}

/// Up to four layers and their weights. Unused slots have layer 0 and weight 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Taps {
    pub count: u32,
    pub nodes: [u32; 4],
    pub weights: [f32; 4],
}

impl Taps {
    fn push(&mut self, layer: u32, weight: f64) {
        let i = self.count as usize;
        self.nodes[i] = layer;
        self.weights[i] = weight as f32;
        self.count += 1;
    }

    /// The used (layer, weight) pairs.
    pub fn iter(&self) -> impl Iterator<Item = (u32, f32)> + '_ {
        (0..self.count as usize).map(|i| (self.nodes[i], self.weights[i]))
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
    ///
    /// [`Interpolation::CatmullRom`] needs up to 16 layers: it is an invalid argument here; use
    /// [`AngleGrid::lookup_wide`].
    pub fn lookup(&self, light: [f32; 3], mode: Interpolation) -> Result<Taps> {
        if mode == Interpolation::CatmullRom {
            return Err(Error::invalid(
                "Catmull-Rom gives up to 16 taps, more than Taps holds: use lookup_wide",
            ));
        }
        Ok(match direction_angles(light, "light")? {
            None => Taps::default(),
            Some(a) => self.lookup_angles(a, mode),
        })
    }

    /// The taps for a direction already in angles, degrees. θ below 0 counts as 0 and above 90 as below
    /// the horizon (no taps); φ is wrapped into [0, 360); a NaN or infinite angle gives no taps.
    /// [`Interpolation::CatmullRom`] gives no taps here (use [`AngleGrid::lookup_wide_angles`]).
    pub fn lookup_angles(&self, a: Angles, mode: Interpolation) -> Taps {
        let Some(a) = clean_angles(a) else {
            return Taps::default();
        };
        let theta = self.theta_deg();
        // Ring nodes are the rings with θ > 0; a θ = 0 ring is the pole node.
        let first = if theta[0] == 0.0 { 1 } else { 0 };
        let last = theta.len() - 1;
        let t = a.theta_deg;
        let mut taps = Taps::default();

        if first > last {
            // Only a θ = 0 ring: the pole node fading to the horizon.
            taps.push(self.pole_node(), fade(t, 0.0));
            return taps;
        }
        let t_first = theta[first] as f64;
        let t_last = theta[last] as f64;

        match mode {
            Interpolation::Bilinear => {
                if t < t_first {
                    let w = t / t_first;
                    taps.push(self.pole_node(), 1.0 - w);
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
            Interpolation::CatmullRom => {}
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
                    None => taps.push(self.pole_node(), 1.0),
                    Some(r) => {
                        let (p0, p1, w) = self.phi_bracket(a.phi_deg);
                        // Ties go to the lower index (p1 < p0 only across the seam).
                        let p = if w > 0.5 || (w == 0.5 && p1 < p0) {
                            p1
                        } else {
                            p0
                        };
                        let weight = if r == last { fade(t, t_last) } else { 1.0 };
                        taps.push(self.node(r as u32, p), weight);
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
            taps.push(self.node(r as u32, p0), scale);
        } else {
            taps.push(self.node(r as u32, p0), scale * (1.0 - w));
            taps.push(self.node(r as u32, p1), scale * w);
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

/// θ below 0 as 0, φ wrapped into [0, 360); `None` (no taps) for θ > 90 or a NaN/infinite angle.
fn clean_angles(a: Angles) -> Option<Angles> {
    if !(a.theta_deg.is_finite() && a.phi_deg.is_finite()) || a.theta_deg > 90.0 {
        return None;
    }
    let mut phi_deg = a.phi_deg.rem_euclid(360.0);
    if phi_deg >= 360.0 {
        phi_deg = 0.0;
    }
    Some(Angles {
        theta_deg: a.theta_deg.max(0.0),
        phi_deg,
    })
}

/// The Catmull-Rom lookup's answer: up to 4 rows (θ nodes) × 4 columns (azimuths) of layers, the θ
/// weights per row, the φ weights per column (the same for every ring row) and a final scale (the
/// grazing fade). See the module docs for the rules and [`WideTaps::combine`] for the blend, which is
/// *not* a plain weighted sum: each stage is clamped to its two middle values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WideTaps {
    /// Rows used: 0 (at or below the horizon), 1 (grazing past the last ring, or a file with only a
    /// θ = 0 ring), or 4 (rows 1 and 2 are the nodes bracketing θ).
    pub rows: u32,
    /// Columns used in every row: 0 (no rows), 1 (a file with one φ), or 4 (columns 1 and 2 are the
    /// azimuths bracketing φ).
    pub cols: u32,
    /// Bit r is set when row r is the pole node: its value is the pole layer's sample (no φ blend);
    /// such a row names the pole layer in each of its `cols` columns.
    pub pole_rows: u32,
    /// `nodes[r * 4 + c]` for r < rows, c < cols; unused slots are 0. A row may repeat the row
    /// before it (the clamped ends of θ), and columns may repeat layers when the file has < 4 φ.
    pub nodes: [u32; 16],
    /// Catmull-Rom weights of the rows (may be negative; they sum to 1). Unused: 0.
    pub row_weights: [f32; 4],
    /// Catmull-Rom weights of the columns (may be negative; they sum to 1). Unused: 0.
    pub col_weights: [f32; 4],
    /// Applied after both clamps: the grazing fade factor (1 inside the rings), 0 with no rows.
    pub scale: f32,
}

impl WideTaps {
    /// The layer at row `r`, column `c`.
    pub fn layer(&self, r: usize, c: usize) -> u32 {
        self.nodes[r * 4 + c]
    }

    /// Every layer the blend reads (r < rows, c < cols; a pole row once), in slot order, duplicates
    /// included.
    pub fn iter_nodes(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.rows as usize).flat_map(move |r| {
            let cols = if self.pole_rows & (1 << r) != 0 {
                1
            } else {
                self.cols as usize
            };
            (0..cols).map(move |c| self.layer(r, c))
        })
    }

    /// The distinct texture reads the blend needs (what a shader pays): a pole row or a row repeating
    /// the one before it costs nothing extra.
    pub fn distinct_reads(&self) -> u32 {
        let mut n = 0;
        for r in 0..self.rows as usize {
            if r > 0 && self.row_repeats(r) {
                continue;
            }
            n += if self.pole_rows & (1 << r) != 0 {
                1
            } else {
                self.cols
            };
        }
        n
    }

    /// Whether row `r` (> 0) names the same node as row r − 1.
    fn row_repeats(&self, r: usize) -> bool {
        self.nodes[r * 4..r * 4 + 4] == self.nodes[(r - 1) * 4..r * 4]
    }

    /// The blend of the module docs, per channel, in f64: `sample(layer)` gives a layer's linear value
    /// at the point being shaded (called once per distinct read). Rows: Σ col_weight × sample clamped
    /// to the two middle samples (a pole row: its sample); then Σ row_weight × row clamped to the two
    /// middle rows; then × scale. Never panics, whatever the samples (NaN bounds are ignored).
    pub fn combine<E>(
        &self,
        mut sample: impl FnMut(u32) -> std::result::Result<[f32; 3], E>,
    ) -> std::result::Result<[f64; 3], E> {
        if self.rows == 0 {
            return Ok([0.0; 3]);
        }
        let mut row_values = [[0.0f64; 3]; 4];
        for r in 0..self.rows as usize {
            if r > 0 && self.row_repeats(r) {
                row_values[r] = row_values[r - 1];
                continue;
            }
            row_values[r] = if self.pole_rows & (1 << r) != 0 || self.cols <= 1 {
                sample(self.layer(r, 0))?.map(f64::from)
            } else {
                let mut s = [[0.0f64; 3]; 4];
                for (c, sc) in s.iter_mut().enumerate() {
                    *sc = sample(self.layer(r, c))?.map(f64::from);
                }
                blend4(&s, &self.col_weights)
            };
        }
        let v = if self.rows == 1 {
            row_values[0]
        } else {
            blend4(&row_values, &self.row_weights)
        };
        Ok(v.map(|c| c * self.scale as f64))
    }
}

/// The taps of any mode: [`Taps`] for nearest and bilinear, [`WideTaps`] for Catmull-Rom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyTaps {
    Four(Taps),
    Wide(WideTaps),
}

impl AnyTaps {
    /// The layers a blend reads: the taps with a non-zero weight (nearest, bilinear; a zero weight
    /// adds nothing), or every layer the wide blend names (its clamps read them even at weight 0).
    pub fn nodes_read(&self) -> Vec<u32> {
        match self {
            AnyTaps::Four(t) => t
                .iter()
                .filter(|&(_, w)| w != 0.0)
                .map(|(l, _)| l)
                .collect(),
            AnyTaps::Wide(w) => w.iter_nodes().collect(),
        }
    }
}

impl AngleGrid {
    /// [`AngleGrid::lookup`] or, for Catmull-Rom, [`AngleGrid::lookup_wide`].
    pub fn lookup_any(&self, light: [f32; 3], mode: Interpolation) -> Result<AnyTaps> {
        Ok(match mode {
            Interpolation::CatmullRom => AnyTaps::Wide(self.lookup_wide(light)?),
            _ => AnyTaps::Four(self.lookup(light, mode)?),
        })
    }

    /// [`AngleGrid::lookup_angles`] or, for Catmull-Rom, [`AngleGrid::lookup_wide_angles`].
    pub fn lookup_any_angles(&self, a: Angles, mode: Interpolation) -> AnyTaps {
        match mode {
            Interpolation::CatmullRom => AnyTaps::Wide(self.lookup_wide_angles(a)),
            _ => AnyTaps::Four(self.lookup_angles(a, mode)),
        }
    }
}

/// Σ w[i] · v[i] per channel, clamped to [min, max] of v[1] and v[2] (the bracketing pair).
fn blend4(v: &[[f64; 3]; 4], w: &[f32; 4]) -> [f64; 3] {
    let mut out = [0.0f64; 3];
    for (ch, o) in out.iter_mut().enumerate() {
        let sum: f64 = (0..4).map(|i| w[i] as f64 * v[i][ch]).sum();
        let (a, b) = (v[1][ch], v[2][ch]);
        // max/min rather than clamp: clamp panics on NaN bounds; these ignore them.
        *o = sum.max(a.min(b)).min(a.max(b));
    }
    out
}

/// Non-uniform Catmull-Rom weights of the values at knots `k` (k0 ≤ k1 < k2 ≤ k3, a clamped end
/// repeating its knot) for the point `s` ∈ [0, 1] of the way from k1 to k2: the cubic Hermite segment
/// with tangents (p2 − p0) / (k2 − k0) at k1 and (p3 − p1) / (k3 − k1) at k2. They sum to 1.
fn catmull_rom_weights(k: [f64; 4], s: f64) -> [f64; 4] {
    let d = k[2] - k[1];
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    let a = d / (k[2] - k[0]);
    let b = d / (k[3] - k[1]);
    // `+ 0.0` turns a −0 weight (at s = 0 or 1) into +0.
    [
        -h10 * a + 0.0,
        h00 - h11 * b + 0.0,
        h01 + h10 * a + 0.0,
        h11 * b + 0.0,
    ]
}

impl AngleGrid {
    /// The Catmull-Rom taps for a tangent-space light direction (any length): see the module docs.
    /// Zero, NaN or infinite components are an invalid argument; at or below the horizon, no rows.
    pub fn lookup_wide(&self, light: [f32; 3]) -> Result<WideTaps> {
        Ok(match direction_angles(light, "light")? {
            None => WideTaps::default(),
            Some(a) => self.lookup_wide_angles(a),
        })
    }

    /// [`AngleGrid::lookup_wide`] for a direction already in angles, degrees, with the conventions of
    /// [`AngleGrid::lookup_angles`].
    #[allow(clippy::needless_range_loop)] // rows and columns index several parallel arrays
    pub fn lookup_wide_angles(&self, a: Angles) -> WideTaps {
        let Some(a) = clean_angles(a) else {
            return WideTaps::default();
        };
        let theta = self.theta_deg();
        let first = if theta[0] == 0.0 { 1 } else { 0 };
        let last = theta.len() - 1;
        let t = a.theta_deg;
        let mut w = WideTaps::default();
        if first > last {
            w.rows = 1;
            w.cols = 1;
            w.pole_rows = 1;
            w.nodes[0] = self.pole_node();
            w.row_weights[0] = 1.0;
            w.col_weights[0] = 1.0;
            w.scale = fade(t, 0.0) as f32;
            return w;
        }
        // φ: the columns and their weights, shared by every ring row.
        let (cols, col_weights) = self.phi_columns(a.phi_deg);
        w.cols = if self.phi_count() == 1 { 1 } else { 4 };
        let n = w.cols as usize;
        for (out, &cw) in w.col_weights[..n].iter_mut().zip(&col_weights[..n]) {
            *out = cw as f32;
        }
        let t_last = theta[last] as f64;
        // θ nodes: node 0 the pole, node n ≥ 1 ring first + n − 1.
        let node_count = last - first + 2;
        let node_theta = |n: usize| {
            if n == 0 {
                0.0
            } else {
                theta[first + n - 1] as f64
            }
        };
        let set_row = |w: &mut WideTaps, r: usize, node: usize| {
            if node == 0 {
                w.pole_rows |= 1 << r;
                w.nodes[r * 4..r * 4 + w.cols as usize].fill(self.pole_node());
            } else {
                let n = w.cols as usize;
                for (slot, &j) in w.nodes[r * 4..r * 4 + n].iter_mut().zip(&cols[..n]) {
                    *slot = self.node((first + node - 1) as u32, j);
                }
            }
        };
        if t >= t_last {
            w.rows = 1;
            set_row(&mut w, 0, node_count - 1);
            w.row_weights[0] = 1.0;
            w.scale = fade(t, t_last) as f32;
            return w;
        }
        // The segment k with node_theta(k) <= t < node_theta(k + 1), 0 <= k < node_count − 1.
        let k = theta[first..].partition_point(|&x| x as f64 <= t);
        let nodes = [k.saturating_sub(1), k, k + 1, (k + 2).min(node_count - 1)];
        let knots = nodes.map(node_theta);
        let s = (t - knots[1]) / (knots[2] - knots[1]);
        let rw = catmull_rom_weights(knots, s.clamp(0.0, 1.0));
        w.rows = 4;
        for (r, &n) in nodes.iter().enumerate() {
            set_row(&mut w, r, n);
            w.row_weights[r] = rw[r] as f32;
        }
        w.scale = 1.0;
        w
    }

    /// The four azimuth indices around the bilinear bracket of `phi` (j − 1, j, j + 1, j + 2, wrapping)
    /// and their Catmull-Rom weights at unwrapped angles. With one φ: index 0, weight 1.
    fn phi_columns(&self, phi: f64) -> ([u32; 4], [f64; 4]) {
        let n = self.phi_count() as i64;
        if n == 1 {
            return ([0; 4], [1.0, 0.0, 0.0, 0.0]);
        }
        let p = self.phi_deg();
        let (j, _, s) = self.phi_bracket(phi);
        // Unwrapped azimuth k: φ[k mod n] + 360° · floor(k / n).
        let at = |k: i64| p[k.rem_euclid(n) as usize] as f64 + 360.0 * k.div_euclid(n) as f64;
        let j = j as i64;
        let ks = [j - 1, j, j + 1, j + 2];
        let w = catmull_rom_weights(ks.map(at), s);
        (ks.map(|k| k.rem_euclid(n) as u32), w)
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
