//! Fitting the analytic material ([`crate::analytic`]) to one texel's measured light stack: every
//! measured direction's value I(l), seen from straight above (v = n, the rig's camera).
//!
//! The unknowns split in two. The linear ones — per channel, the diffuse albedo and F0 — are solved
//! exactly for any choice of the others (weighted least squares of two columns, kept non-negative),
//! so the nonlinear search (Levenberg–Marquardt, nalgebra's Cholesky for its normal equations) only
//! moves the shape: the normal's two slopes, the roughness and, for [`AnalyticModel::GgxAniso`], the
//! anisotropy strength and direction ("variable projection"). While searching, the Fresnel factor is
//! F0 itself (with v = n, (1 − V·H)⁵ ≤ (1 − cos 45°)⁵ = 0.002 for every light above the plane); the
//! reported residual is the exact model's ([`crate::analytic::reflectance`]).
//!
//! The start: photometric stereo on the grey values below the stack's 80th percentile (the specular
//! peaks left out) gives the normal and the albedo; the φ-second moment of what the diffuse part
//! leaves over gives the direction the lobe is stretched along; a few roughnesses are tried. Outliers
//! (cast shadows, inter-reflections, the lobe of a coat the model lacks) are down-weighted by
//! iteratively reweighted least squares with Cauchy weights on the residual's robust scale (1.4826 ×
//! its median absolute value).

use crate::analytic::{alphas, frame, reflectance, AnalyticModel, AnalyticTexel, MIN_ROUGHNESS};
use nalgebra::{SMatrix, SVector};

/// One measured direction of a texel: its unit light direction (tangent frame) and value (linear RGB,
/// π · BRDF · cos θ as the file stores it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSample {
    pub light: [f64; 3],
    pub value: [f64; 3],
}

/// What a fit may change and how hard it tries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSettings {
    pub model: AnalyticModel,
    /// Levenberg–Marquardt iterations per reweighting round.
    pub iterations: u32,
    /// Reweighting rounds after the first (0: plain least squares).
    pub robust_rounds: u32,
}

impl FitSettings {
    /// The settings `abtf fit` uses for `model`.
    pub fn new(model: AnalyticModel) -> FitSettings {
        FitSettings {
            model,
            iterations: 8,
            robust_rounds: 1,
        }
    }
}

/// One texel's fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexelFit {
    pub texel: AnalyticTexel,
    /// The exact model's root-mean-square error over the samples and channels, unweighted.
    pub rms: f32,
    /// Samples the last reweighting gave less than half weight (outliers to the model).
    pub outliers: u32,
}

/// The search's parameter vector: slopes p, q (normal ∝ (−p, −q, 1)), roughness and strength through
/// a logistic map, and the direction in radians. Unused parameters stay at their start.
const K: usize = 5;
type Params = SVector<f64, K>;

fn logistic(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

fn logit(y: f64) -> f64 {
    let y = y.clamp(1e-4, 1.0 - 1e-4);
    (y / (1.0 - y)).ln()
}

fn roughness_of(x: f64) -> f32 {
    (f64::from(MIN_ROUGHNESS) + (1.0 - f64::from(MIN_ROUGHNESS)) * logistic(x)) as f32
}

fn roughness_param(r: f32) -> f64 {
    logit((f64::from(r) - f64::from(MIN_ROUGHNESS)) / (1.0 - f64::from(MIN_ROUGHNESS)))
}

/// Slopes beyond this (a normal 84° off the surface's) are not searched.
const MAX_SLOPE: f64 = 10.0;

fn shape(model: AnalyticModel, x: &Params) -> AnalyticTexel {
    let (p, q) = (
        x[0].clamp(-MAX_SLOPE, MAX_SLOPE),
        x[1].clamp(-MAX_SLOPE, MAX_SLOPE),
    );
    let l = (p * p + q * q + 1.0).sqrt();
    let normal = [(-p / l) as f32, (-q / l) as f32, (1.0 / l) as f32];
    let mut t = AnalyticTexel {
        normal,
        ..AnalyticTexel::default()
    };
    if model != AnalyticModel::Lambert {
        t.specular = 1.0;
        t.roughness = roughness_of(x[2]);
    }
    if model == AnalyticModel::GgxAniso {
        t.anisotropy = logistic(x[3]) as f32;
        t.anisotropy_angle = x[4].rem_euclid(std::f64::consts::TAU) as f32;
    }
    t
}

fn active(model: AnalyticModel) -> usize {
    match model {
        AnalyticModel::Lambert => 2,
        AnalyticModel::Ggx => 3,
        AnalyticModel::GgxAniso => 5,
    }
}

const VIEW: [f64; 3] = [0.0, 0.0, 1.0];

/// The half vector of each sample's light with the view straight down (+z): fixed for the whole fit.
fn halves(samples: &[FitSample], out: &mut Vec<[f64; 3]>) {
    out.clear();
    out.extend(samples.iter().map(|s| {
        let h = [s.light[0], s.light[1], s.light[2] + 1.0];
        let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        if len > 0.0 {
            [h[0] / len, h[1] / len, h[2] / len]
        } else {
            [0.0, 0.0, 1.0]
        }
    }));
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The per-sample columns for a shape: the diffuse basis N·L and the specular basis π · D · Vis · N·L.
/// The same numbers as [`lobe`] with the view +z (the rig's camera), with what does not depend on the
/// sample taken out of the loop: the half vectors (`h`), N·V, and Vis's view term.
fn columns(
    t: &AnalyticTexel,
    samples: &[FitSample],
    h: &[[f64; 3]],
    diffuse: &mut Vec<f64>,
    spec: &mut Vec<f64>,
) {
    diffuse.clear();
    spec.clear();
    let Some((n, tt, b)) = frame(t) else {
        diffuse.resize(samples.len(), 0.0);
        spec.resize(samples.len(), 0.0);
        return;
    };
    let (at, ab) = alphas(t);
    let a2 = at * ab;
    let nv = n[2];
    // |(α_t T·V, α_b B·V, N·V)| with V = +z.
    let view_term = ((at * tt[2]).powi(2) + (ab * b[2]).powi(2) + nv * nv).sqrt();
    let with_lobe = t.specular > 0.0 && nv > 0.0;
    for (s, h) in samples.iter().zip(h) {
        let l = s.light;
        let nl = dot3(n, l);
        if nl <= 0.0 || l[2] <= 0.0 {
            diffuse.push(0.0);
            spec.push(0.0);
            continue;
        }
        diffuse.push(nl);
        if !with_lobe {
            spec.push(0.0);
            continue;
        }
        let f = [ab * dot3(tt, *h), at * dot3(b, *h), a2 * dot3(n, *h)];
        let w2 = a2 / dot3(f, f);
        let d = a2 * w2 * w2 / std::f64::consts::PI;
        let gl = nv * ((at * dot3(tt, l)).powi(2) + (ab * dot3(b, l)).powi(2) + nl * nl).sqrt();
        let vis = 0.5 / (nl * view_term + gl);
        let r = std::f64::consts::PI * d * vis * nl;
        spec.push(if r.is_finite() { r } else { 0.0 });
    }
}

/// Weighted non-negative least squares of y_c ≈ a_c·A + b_c·B (b_c ≤ 1) for the three channels at
/// once (the columns' sums are the channels' common part): returns (a_c, b_c) per channel.
fn solve_linear(
    w: &[f64],
    samples: &[FitSample],
    a: &[f64],
    b: &[f64],
    with_b: bool,
) -> [(f64, f64); 3] {
    let (mut saa, mut sab, mut sbb) = (0.0, 0.0, 0.0);
    let (mut sya, mut syb) = ([0.0; 3], [0.0; 3]);
    for (i, smp) in samples.iter().enumerate() {
        let (wa, wb) = (w[i] * a[i], w[i] * b[i]);
        saa += wa * a[i];
        sab += wa * b[i];
        sbb += wb * b[i];
        for c in 0..3 {
            sya[c] += wa * smp.value[c];
            syb[c] += wb * smp.value[c];
        }
    }
    [0, 1, 2].map(|c| {
        let (sya, syb) = (sya[c], syb[c]);
        let only_a = || if saa > 0.0 { (sya / saa).max(0.0) } else { 0.0 };
        if !with_b || sbb <= 0.0 {
            return (only_a(), 0.0);
        }
        let det = saa * sbb - sab * sab;
        let (mut ca, mut cb) = if det > 1e-12 * saa * sbb {
            ((sya * sbb - syb * sab) / det, (syb * saa - sya * sab) / det)
        } else {
            (only_a(), 0.0)
        };
        if ca < 0.0 {
            ca = 0.0;
            cb = syb / sbb;
        }
        if !(0.0..=1.0).contains(&cb) {
            cb = cb.clamp(0.0, 1.0);
            ca = if saa > 0.0 {
                ((sya - cb * sab) / saa).max(0.0)
            } else {
                0.0
            };
        }
        (ca, cb)
    })
}

/// Scratch buffers of one texel's search (reused across texels on a thread).
#[derive(Default)]
pub struct FitScratch {
    halves: Vec<[f64; 3]>,
    diffuse: Vec<f64>,
    spec: Vec<f64>,
    weights: Vec<f64>,
    residual: Vec<f64>,
    trial: Vec<f64>,
    jacobian: Vec<[f64; K]>,
}

/// The weight of the prior that keeps the normal flat where the samples do not say otherwise: two extra
/// residuals, this times each slope. Where the lights measure a slope it costs next to nothing (a 45°
/// tilt adds 1e-6 to a sum of squares of typically 1e-2); where they cannot — every light in one plane,
/// as a one-rotation file's or one whose rotations are a half turn apart, leaves the slope across that
/// plane trading against the albedo alone — it holds that slope at 0 instead of letting round-off
/// decide it (issue 27: a fit with half the rotations held out went to 5 dB at them without it).
const SLOPE_PRIOR: f64 = 1e-3;

/// The same kind of prior on the anisotropy strength, toward an isotropic lobe: where the measured
/// azimuths cannot tell a round lobe from a thin line between them (a line of α_b at its floor, along an
/// azimuth no light measured, costs the data nothing and is enormous there), the round one is kept.
/// A brushed metal's measured anisotropy outweighs it by orders of magnitude.
const ANISOTROPY_PRIOR: f64 = 1e-2;

/// The weighted residuals (3 per sample, then the two slope-prior terms and the anisotropy's) of the best linear part for
/// shape `x`, into `out`; returns the linear part (per channel: folded albedo, F0) and the weighted
/// sum of squares.
fn residuals(
    model: AnalyticModel,
    x: &Params,
    samples: &[FitSample],
    s: &mut FitScratch,
    out: &mut Vec<f64>,
) -> ([(f64, f64); 3], f64) {
    let t = shape(model, x);
    let (mut d, mut sp) = (std::mem::take(&mut s.diffuse), std::mem::take(&mut s.spec));
    columns(&t, samples, &s.halves, &mut d, &mut sp);
    let lin = solve_linear(
        &s.weights,
        samples,
        &d,
        &sp,
        model != AnalyticModel::Lambert,
    );
    out.clear();
    let mut cost = 0.0;
    for (i, smp) in samples.iter().enumerate() {
        let sw = s.weights[i].sqrt();
        for (c, &(a, b)) in lin.iter().enumerate() {
            let r = sw * (a * d[i] + b * sp[i] - smp.value[c]);
            cost += r * r;
            out.push(r);
        }
    }
    for slope in [x[0], x[1]] {
        let r = SLOPE_PRIOR * slope.clamp(-MAX_SLOPE, MAX_SLOPE);
        cost += r * r;
        out.push(r);
    }
    if model == AnalyticModel::GgxAniso {
        let r = ANISOTROPY_PRIOR * logistic(x[3]);
        cost += r * r;
        out.push(r);
    }
    s.diffuse = d;
    s.spec = sp;
    (lin, cost)
}

/// Levenberg–Marquardt from `x` with the current weights; returns the final shape and cost.
fn minimise(
    model: AnalyticModel,
    mut x: Params,
    samples: &[FitSample],
    iterations: u32,
    s: &mut FitScratch,
) -> (Params, f64) {
    let k = active(model);
    let mut res = std::mem::take(&mut s.residual);
    let mut trial = std::mem::take(&mut s.trial);
    let mut jac = std::mem::take(&mut s.jacobian);
    let (_, mut cost) = residuals(model, &x, samples, s, &mut res);
    let mut lambda = 1e-2;
    for _ in 0..iterations {
        // Forward differences, one column per active parameter.
        jac.clear();
        jac.resize(res.len(), [0.0; K]);
        for j in 0..k {
            let h = 1e-5 * (1.0 + x[j].abs());
            let mut xh = x;
            xh[j] += h;
            residuals(model, &xh, samples, s, &mut trial);
            for (row, (rt, r0)) in jac.iter_mut().zip(trial.iter().zip(&res)) {
                row[j] = (rt - r0) / h;
            }
        }
        let mut jtj = SMatrix::<f64, K, K>::zeros();
        let mut jtr = Params::zeros();
        for (row, r) in jac.iter().zip(&res) {
            for a in 0..k {
                jtr[a] += row[a] * r;
                for b in a..k {
                    jtj[(a, b)] += row[a] * row[b];
                }
            }
        }
        for a in 0..k {
            for b in 0..a {
                jtj[(a, b)] = jtj[(b, a)];
            }
        }
        let mut improved = false;
        for _ in 0..6 {
            let mut m = jtj;
            for a in 0..K {
                m[(a, a)] = if a < k {
                    jtj[(a, a)] * (1.0 + lambda) + 1e-12
                } else {
                    1.0
                };
            }
            let Some(ch) = m.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = ch.solve(&(-jtr));
            let xn = x + step;
            let (_, cn) = residuals(model, &xn, samples, s, &mut trial);
            if cn.is_finite() && cn < cost {
                let gain = cost - cn;
                x = xn;
                std::mem::swap(&mut res, &mut trial);
                let done = gain <= 1e-6 * cost.max(1e-30);
                cost = cn;
                lambda = (lambda * 0.3).max(1e-7);
                improved = true;
                if done {
                    lambda = f64::NAN;
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved || lambda.is_nan() {
            break;
        }
    }
    s.residual = res;
    s.trial = trial;
    s.jacobian = jac;
    (x, cost)
}

/// Photometric stereo on the grey values below the 80th percentile: (normal slopes, albedo moment).
fn photometric_stereo(samples: &[FitSample]) -> (f64, f64, f64) {
    let grey = |s: &FitSample| (s.value[0] + s.value[1] + s.value[2]) / 3.0;
    let mut values: Vec<f64> = samples.iter().map(grey).collect();
    values.sort_by(f64::total_cmp);
    let cut = values
        .get((values.len() * 4 / 5).min(values.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0.0);
    let mut ata = SMatrix::<f64, 3, 3>::zeros();
    let mut aty = SVector::<f64, 3>::zeros();
    for s in samples {
        let y = grey(s);
        if y > cut || s.light[2] <= 0.0 {
            continue;
        }
        let l = SVector::<f64, 3>::from(s.light);
        ata += l * l.transpose();
        aty += l * y;
    }
    for d in 0..3 {
        ata[(d, d)] += 1e-9;
    }
    let g = ata.cholesky().map(|c| c.solve(&aty)).unwrap_or_default();
    if g[2] <= 0.2 * g.norm() || !g.iter().all(|v| v.is_finite()) {
        return (0.0, 0.0, g[2].max(0.0));
    }
    (-g[0] / g[2], -g[1] / g[2], g.norm())
}

/// The direction the leftover (non-diffuse) energy spreads along: half the angle of its φ second
/// moment, radians, and the moment's strength 0..1.
fn spread_direction(samples: &[FitSample], normal: [f64; 3], albedo: f64) -> (f64, f64) {
    let (mut c2, mut s2, mut e) = (0.0, 0.0, 0.0);
    for s in samples {
        let l = s.light;
        let sin_t = l[0].hypot(l[1]);
        if sin_t < 1e-6 {
            continue;
        }
        let nl = (normal[0] * l[0] + normal[1] * l[1] + normal[2] * l[2]).max(0.0);
        let left = ((s.value[0] + s.value[1] + s.value[2]) / 3.0 - albedo * nl).max(0.0) * sin_t;
        let phi = l[1].atan2(l[0]);
        c2 += left * (2.0 * phi).cos();
        s2 += left * (2.0 * phi).sin();
        e += left;
    }
    if e <= 0.0 {
        return (0.0, 0.0);
    }
    (0.5 * s2.atan2(c2), (c2.hypot(s2) / e).min(1.0))
}

/// Fits one texel (module docs). `samples` holds every measured direction of the texel; `start`, when
/// given (a neighbour's or a coarser level's fit), replaces the photometric-stereo start.
pub fn fit_texel(
    samples: &[FitSample],
    settings: &FitSettings,
    start: Option<&AnalyticTexel>,
    s: &mut FitScratch,
) -> TexelFit {
    let model = settings.model;
    halves(samples, &mut s.halves);
    s.weights.clear();
    s.weights.resize(samples.len(), 1.0);
    let mut x = Params::zeros();
    match start {
        Some(t) => {
            let nz = f64::from(t.normal[2]).max(0.1);
            x[0] = -f64::from(t.normal[0]) / nz;
            x[1] = -f64::from(t.normal[1]) / nz;
            x[2] = roughness_param(t.roughness);
            x[3] = logit(f64::from(t.anisotropy));
            x[4] = f64::from(t.anisotropy_angle);
        }
        None => {
            let (p, q, albedo) = photometric_stereo(samples);
            x[0] = p;
            x[1] = q;
            let l = (p * p + q * q + 1.0).sqrt();
            let n = [-p / l, -q / l, 1.0 / l];
            let (angle, moment) = spread_direction(samples, n, albedo);
            x[3] = logit((0.2 + moment).min(0.9));
            x[4] = angle;
            if model != AnalyticModel::Lambert {
                // A few roughnesses; keep the best start.
                let mut best = (f64::INFINITY, 0.0);
                let mut out = Vec::new();
                for r in [0.15f32, 0.35, 0.7] {
                    let mut xr = x;
                    xr[2] = roughness_param(r);
                    let (_, c) = residuals(model, &xr, samples, s, &mut out);
                    if c < best.0 {
                        best = (c, xr[2]);
                    }
                }
                x[2] = best.1;
            }
        }
    }
    let (mut x, _) = minimise(model, x, samples, settings.iterations, s);
    let mut outliers = 0;
    for _ in 0..settings.robust_rounds {
        let mut out = Vec::new();
        residuals(model, &x, samples, s, &mut out);
        // Per-sample residual magnitude (the current weights divided back out).
        let mags: Vec<f64> = (0..samples.len())
            .map(|i| {
                let w = s.weights[i].sqrt().max(1e-12);
                let r = &out[3 * i..3 * i + 3];
                (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt() / w
            })
            .collect();
        let mut sorted = mags.clone();
        sorted.sort_by(f64::total_cmp);
        let scale = 1.4826 * sorted[sorted.len() / 2];
        let c = 2.385 * scale.max(1e-4);
        outliers = 0;
        for (w, m) in s.weights.iter_mut().zip(&mags) {
            *w = 1.0 / (1.0 + (m / c) * (m / c));
            if *w < 0.5 {
                outliers += 1;
            }
        }
        x = minimise(model, x, samples, settings.iterations / 2, s).0;
    }
    let mut out = Vec::new();
    let (lin, _) = residuals(model, &x, samples, s, &mut out);
    let mut texel = shape(model, &x);
    let f0 = [lin[0].1, lin[1].1, lin[2].1];
    texel.diffuse = [0, 1, 2].map(|c| lin[c].0 as f32);
    texel.f0 = f0.map(|v| v as f32);
    let mut sum = 0.0;
    for smp in samples {
        let r = reflectance(&texel, smp.light, VIEW);
        for (m, y) in r.iter().zip(&smp.value) {
            sum += (m - y) * (m - y);
        }
    }
    let rms = (sum / (3 * samples.len()).max(1) as f64).sqrt() as f32;
    TexelFit {
        texel,
        rms,
        outliers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::{light_direction, lobe};

    /// The rig's directions: 20 rings from 2.25° to 87.75°, `phi` azimuths, and the pole.
    fn directions(phi: u32) -> Vec<[f64; 3]> {
        let mut d = vec![[0.0, 0.0, 1.0]];
        for t in 0..20 {
            let theta = 2.25 + 4.5 * t as f32;
            for p in 0..phi {
                d.push(light_direction(theta, 360.0 * p as f32 / phi as f32));
            }
        }
        d
    }

    fn measure(t: &AnalyticTexel, dirs: &[[f64; 3]]) -> Vec<FitSample> {
        dirs.iter()
            .map(|&l| FitSample {
                light: l,
                value: reflectance(t, l, VIEW),
            })
            .collect()
    }

    fn angle_diff_deg(a: f32, b: f32) -> f32 {
        // Directions are lines: modulo 180°.
        let d = (a - b).to_degrees().rem_euclid(180.0);
        d.min(180.0 - d)
    }

    #[test]
    fn an_anisotropic_texel_made_by_the_model_is_found_again() {
        let dirs = directions(24);
        for (truth_angle, strength, roughness) in [(0.3f32, 0.8f32, 0.35f32), (2.0, 0.6, 0.5)] {
            let truth = AnalyticTexel {
                diffuse: [0.2, 0.1, 0.05],
                f0: [0.7, 0.6, 0.5],
                specular: 1.0,
                roughness,
                anisotropy: strength,
                anisotropy_angle: truth_angle,
                normal: [0.1, -0.05, (1.0f32 - 0.0125).sqrt()],
            };
            let samples = measure(&truth, &dirs);
            let fit = fit_texel(
                &samples,
                &FitSettings::new(AnalyticModel::GgxAniso),
                None,
                &mut FitScratch::default(),
            );
            let t = fit.texel;
            assert!(fit.rms < 2e-3, "rms {} for {truth:?}: {t:?}", fit.rms);
            assert!(
                angle_diff_deg(t.anisotropy_angle, truth_angle) < 3.0,
                "{t:?} vs {truth:?}"
            );
            assert!((t.roughness - roughness).abs() < 0.05, "{t:?}");
            assert!((t.anisotropy - strength).abs() < 0.08, "{t:?}");
            for c in 0..3 {
                assert!((t.f0[c] - truth.f0[c]).abs() < 0.05, "{t:?}");
                assert!((t.diffuse[c] - truth.diffuse[c]).abs() < 0.02, "{t:?}");
                assert!((t.normal[c] - truth.normal[c]).abs() < 0.02, "{t:?}");
            }
        }
    }

    /// One texel of a scan of gravel with relief (§ 10 of the report: `abtf simulate --sample
    /// capture/tests/photos/gravel.png --relief 3`, 6 LEDs × 8 rotations, then `abtf tile --method
    /// wang`; texel 497): (θ, φ, value, held out). Every other rotation held out leaves four azimuths a
    /// quarter turn apart, which cannot tell a round lobe from a thin line along the diagonal between
    /// them; without the anisotropy prior this texel fitted such a line (strength 0.9998, roughness at
    /// its floor, F0 1) and predicted 441 at a held-out light whose value is 0.3.
    const GRAVEL_TEXEL: [(f32, f32, [f64; 3], bool); 48] = [
        (2.2500, 0.0000, [0.253662, 0.253662, 0.253662], false),
        (2.2500, 45.0000, [0.250244, 0.250244, 0.250244], true),
        (2.2500, 90.0000, [0.251709, 0.251709, 0.251709], false),
        (2.2500, 135.0000, [0.256836, 0.256836, 0.256836], true),
        (2.2500, 180.0000, [0.263184, 0.263184, 0.263184], false),
        (2.2500, 225.0000, [0.267334, 0.267334, 0.267334], true),
        (2.2500, 270.0000, [0.266113, 0.266113, 0.266113], false),
        (2.2500, 315.0000, [0.260010, 0.260010, 0.260010], true),
        (15.7500, 0.0000, [0.208496, 0.208496, 0.208496], false),
        (15.7500, 45.0000, [0.195190, 0.195190, 0.195190], true),
        (15.7500, 90.0000, [0.203979, 0.203979, 0.203979], false),
        (15.7500, 135.0000, [0.226196, 0.226196, 0.226196], true),
        (15.7500, 180.0000, [0.261230, 0.261230, 0.261230], false),
        (15.7500, 225.0000, [0.299805, 0.299805, 0.299805], true),
        (15.7500, 270.0000, [0.299072, 0.299072, 0.299072], false),
        (15.7500, 315.0000, [0.246948, 0.246948, 0.246948], true),
        (29.2500, 0.0000, [0.167969, 0.167969, 0.167969], false),
        (29.2500, 45.0000, [0.146118, 0.146118, 0.146118], true),
        (29.2500, 90.0000, [0.153442, 0.153442, 0.153442], false),
        (29.2500, 135.0000, [0.182251, 0.182251, 0.182251], true),
        (29.2500, 180.0000, [0.237793, 0.237793, 0.237793], false),
        (29.2500, 225.0000, [0.301270, 0.301270, 0.301270], true),
        (29.2500, 270.0000, [0.311279, 0.311279, 0.311279], false),
        (29.2500, 315.0000, [0.214600, 0.214600, 0.214600], true),
        (47.2500, 0.0000, [0.116089, 0.116089, 0.116089], false),
        (47.2500, 45.0000, [0.082886, 0.082886, 0.082886], true),
        (47.2500, 90.0000, [0.085876, 0.085876, 0.085876], false),
        (47.2500, 135.0000, [0.123901, 0.123901, 0.123901], true),
        (47.2500, 180.0000, [0.189453, 0.189453, 0.189453], false),
        (47.2500, 225.0000, [0.273682, 0.273682, 0.273682], true),
        (47.2500, 270.0000, [0.286865, 0.286865, 0.286865], false),
        (47.2500, 315.0000, [0.167480, 0.167480, 0.167480], true),
        (60.7500, 0.0000, [0.070923, 0.070923, 0.070923], false),
        (60.7500, 45.0000, [0.031464, 0.031464, 0.031464], true),
        (60.7500, 90.0000, [0.033966, 0.033966, 0.033966], false),
        (60.7500, 135.0000, [0.077271, 0.077271, 0.077271], true),
        (60.7500, 180.0000, [0.139771, 0.139771, 0.139771], false),
        (60.7500, 225.0000, [0.227783, 0.227783, 0.227783], true),
        (60.7500, 270.0000, [0.240356, 0.240356, 0.240356], false),
        (60.7500, 315.0000, [0.129395, 0.129395, 0.129395], true),
        (74.2500, 0.0000, [0.027832, 0.027832, 0.027832], false),
        (74.2500, 45.0000, [0.002689, 0.002689, 0.002689], true),
        (74.2500, 90.0000, [0.000000, 0.000000, 0.000000], false),
        (74.2500, 135.0000, [0.028351, 0.028351, 0.028351], true),
        (74.2500, 180.0000, [0.092957, 0.092957, 0.092957], false),
        (74.2500, 225.0000, [0.163086, 0.163086, 0.163086], true),
        (74.2500, 270.0000, [0.177734, 0.177734, 0.177734], false),
        (74.2500, 315.0000, [0.086121, 0.086121, 0.086121], true),
    ];

    #[test]
    fn a_lobe_between_the_measured_azimuths_stays_round() {
        let kept: Vec<FitSample> = GRAVEL_TEXEL
            .iter()
            .filter(|s| !s.3)
            .map(|&(t, p, value, _)| FitSample {
                light: light_direction(t, p),
                value,
            })
            .collect();
        let fit = fit_texel(
            &kept,
            &FitSettings::new(AnalyticModel::GgxAniso),
            None,
            &mut FitScratch::default(),
        );
        assert!(fit.texel.anisotropy < 0.5, "{:?}", fit.texel);
        let mut worst = 0.0f64;
        for &(t, p, value, held) in &GRAVEL_TEXEL {
            if held {
                let r = reflectance(&fit.texel, light_direction(t, p), VIEW);
                worst = worst.max((r[0] - value[0]).abs());
            }
        }
        assert!(
            worst < 0.15,
            "worst held-out error {worst}: {:?}",
            fit.texel
        );
    }

    /// The fit's fast columns are the model's lobe (`analytic::lobe`) with the view straight down.
    #[test]
    fn the_fast_columns_are_the_models_lobe() {
        let dirs = directions(24);
        let samples: Vec<FitSample> = dirs
            .iter()
            .map(|&l| FitSample {
                light: l,
                value: [0.0; 3],
            })
            .collect();
        let mut h = Vec::new();
        halves(&samples, &mut h);
        for (normal, strength, angle) in [
            ([0.0f32, 0.0, 1.0], 0.0f32, 0.0f32),
            ([0.2, -0.1, 0.9747], 0.7, 1.2),
            ([-0.5, 0.3, 0.8124], 0.95, 4.0),
        ] {
            let t = AnalyticTexel {
                specular: 1.0,
                roughness: 0.3,
                anisotropy: strength,
                anisotropy_angle: angle,
                normal,
                ..AnalyticTexel::default()
            };
            let (mut d, mut sp) = (Vec::new(), Vec::new());
            columns(&t, &samples, &h, &mut d, &mut sp);
            let (n, tt, b) = frame(&t).unwrap();
            let (at, ab) = alphas(&t);
            for (i, smp) in samples.iter().enumerate() {
                let nl = (dot3(n, smp.light)).max(0.0);
                let want = std::f64::consts::PI * lobe(n, tt, b, at, ab, smp.light, VIEW) * nl;
                assert!(
                    (sp[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{i}: {} vs {want}",
                    sp[i]
                );
                assert!((d[i] - nl).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn a_lambertian_texel_gives_its_albedo_and_normal() {
        let truth = AnalyticTexel {
            diffuse: [0.6, 0.3, 0.1],
            normal: [0.2, 0.1, (1.0f32 - 0.05).sqrt()],
            ..AnalyticTexel::default()
        };
        let samples = measure(&truth, &directions(12));
        for model in [AnalyticModel::Lambert, AnalyticModel::Ggx] {
            let fit = fit_texel(
                &samples,
                &FitSettings::new(model),
                None,
                &mut FitScratch::default(),
            );
            assert!(fit.rms < 2e-3, "{model:?}: {fit:?}");
            for c in 0..3 {
                assert!(
                    (fit.texel.diffuse[c] - truth.diffuse[c]).abs() < 0.01,
                    "{fit:?}"
                );
                assert!(
                    (fit.texel.normal[c] - truth.normal[c]).abs() < 0.01,
                    "{fit:?}"
                );
            }
        }
    }

    /// Shadowed samples (the value 0 where the model says light) are outliers the robust rounds
    /// down-weight: the fit stays the shadow-free one.
    #[test]
    fn shadows_are_down_weighted() {
        let truth = AnalyticTexel {
            diffuse: [0.5, 0.5, 0.5],
            ..AnalyticTexel::default()
        };
        let mut samples = measure(&truth, &directions(12));
        let mut shadowed = 0;
        for s in samples.iter_mut() {
            // A wall to the east casts a shadow on low lights from there.
            if s.light[0] > 0.6 && s.light[2] < 0.5 {
                s.value = [0.0; 3];
                shadowed += 1;
            }
        }
        assert!(shadowed > 10);
        let fit = fit_texel(
            &samples,
            &FitSettings::new(AnalyticModel::Lambert),
            None,
            &mut FitScratch::default(),
        );
        assert!(fit.outliers as usize >= shadowed / 2, "{fit:?}");
        for c in 0..3 {
            assert!((fit.texel.diffuse[c] - 0.5).abs() < 0.03, "{fit:?}");
            assert!(
                (fit.texel.normal[c] - truth.normal[c]).abs() < 0.03,
                "{fit:?}"
            );
        }
    }

    #[test]
    fn black_nan_free_and_degenerate_stacks_give_a_finite_fit() {
        let dirs = directions(4);
        for value in [[0.0; 3], [1e-9; 3]] {
            let samples: Vec<FitSample> = dirs
                .iter()
                .map(|&l| FitSample { light: l, value })
                .collect();
            for model in [
                AnalyticModel::Lambert,
                AnalyticModel::Ggx,
                AnalyticModel::GgxAniso,
            ] {
                let fit = fit_texel(
                    &samples,
                    &FitSettings::new(model),
                    None,
                    &mut FitScratch::default(),
                );
                let t = fit.texel;
                assert!(fit.rms.is_finite());
                for v in t.diffuse.iter().chain(&t.f0).chain(&t.normal) {
                    assert!(v.is_finite(), "{model:?}: {t:?}");
                }
                assert!(t.normal[2] > 0.0);
            }
        }
    }
}
