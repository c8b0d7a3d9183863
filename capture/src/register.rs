//! Registration of a rotated frame back to the 0° frame (shared/FACTS.md, "Registering a rotated
//! frame"): start from the table's reached angle and the calibrated rotation centre, refine with sparse
//! optical flow (pyramidal Lucas–Kanade) on 8-bit conversions of the reference-lighting frames, with
//! saturated and specular pixels masked, and a RANSAC fit of a similarity (default) or a homography.
//!
//! Coordinates here are OpenCV's: pixel (i, j)'s centre is at (i, j), x right, y down. The rig and the
//! session state the rotation centre with the origin at the top-left pixel's *corner*; subtract 0.5
//! ([`table_turn`] does).

use crate::error::{CliError, Result};
use glam::{DMat2, DMat3, DVec2, DVec3};
use opencv::core::{self, Mat, Point2f, Scalar, Size, TermCriteria, Vector};
use opencv::prelude::*;
use opencv::{calib3d, imgproc, video};

/// A planar projective transform, row-major 3 × 3, mapping a point of one frame to another. The
/// entries are the interface (the session's metadata, OpenCV); the arithmetic is glam's [`DMat3`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub m: [[f64; 3]; 3],
}

/// A transform whose determinant keeps less than this fraction of the terms it is the sum of
/// (expanded along a column) has lost it to rounding: numerically singular, no inverse. At 1e-10
/// the determinant still has about six correct digits. Scale-free (a transform and a multiple of it
/// are the same map) and blind to the translation, which plays no part in invertibility.
const SINGULAR_CANCELLATION: f64 = 1e-10;

impl Transform {
    pub fn identity() -> Transform {
        Transform::from_mat3(DMat3::IDENTITY)
    }

    /// A 2 × 3 affine matrix as a transform.
    pub fn affine(a: [[f64; 3]; 2]) -> Transform {
        Transform {
            m: [a[0], a[1], [0.0, 0.0, 1.0]],
        }
    }

    /// The row-major entries of glam's (column-major) matrix.
    fn from_mat3(m: DMat3) -> Transform {
        Transform {
            m: [0, 1, 2].map(|r| m.row(r).to_array()),
        }
    }

    /// As glam's matrix.
    fn mat3(&self) -> DMat3 {
        let m = &self.m;
        DMat3::from_rows(m[0].into(), m[1].into(), m[2].into())
    }

    /// Rotation of the picture by `angle_deg` counter-clockwise *as seen on the table from above* (v
    /// up), about `centre` in OpenCV pixel coordinates (y down).
    pub fn rotation_about(angle_deg: f64, centre: (f64, f64)) -> Transform {
        let (s, c) = angle_deg.to_radians().sin_cos();
        // In image coordinates (y down) a counter-clockwise turn seen from above is [[c, s], [−s, c]].
        let (cx, cy) = centre;
        Transform {
            m: [
                [c, s, cx - c * cx - s * cy],
                [-s, c, cy + s * cx - c * cy],
                [0.0, 0.0, 1.0],
            ],
        }
    }

    /// Maps a point.
    pub fn apply(&self, p: (f64, f64)) -> (f64, f64) {
        let q = self.mat3() * DVec3::new(p.0, p.1, 1.0);
        (q.x / q.z, q.y / q.z)
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn then_after(&self, other: &Transform) -> Transform {
        Transform::from_mat3(self.mat3() * other.mat3())
    }

    /// The inverse, or an error naming why there is none: an entry that is not finite, a zero
    /// determinant, one lost to rounding ([`SINGULAR_CANCELLATION`]), or an inverse that overflows.
    pub fn inverse(&self) -> Result<Transform> {
        let m = self.mat3();
        let no_inverse = |why: String| {
            CliError::msg(format!("the transform {:?} has no inverse: {why}", self.m))
        };
        if !m.is_finite() {
            return Err(no_inverse("an entry is not finite".into()));
        }
        // det = Σ of these terms (glam's determinant: x · (y × z) over the columns).
        let terms = m.x_axis * m.y_axis.cross(m.z_axis);
        let det = m.determinant();
        if det == 0.0 {
            return Err(no_inverse("it is singular (determinant 0)".into()));
        }
        if det.abs() < SINGULAR_CANCELLATION * terms.abs().element_sum() {
            return Err(no_inverse(format!(
                "it is numerically singular (determinant {det:e}, rounding noise beside its terms)"
            )));
        }
        m.try_inverse()
            .map(Transform::from_mat3)
            .ok_or_else(|| no_inverse(format!("its inverse overflows (determinant {det:e})")))
    }

    /// Whether the last row is (0, 0, 1) (so `warpAffine` applies).
    pub fn is_affine(&self) -> bool {
        self.m[2][0].abs() < 1e-12
            && self.m[2][1].abs() < 1e-12
            && (self.m[2][2] - 1.0).abs() < 1e-12
    }

    /// The rotation angle of the linear part, degrees, counter-clockwise seen from above.
    pub fn angle_deg(&self) -> f64 {
        self.m[0][1].atan2(self.m[0][0]).to_degrees()
    }

    /// As an OpenCV matrix: 2 × 3 when affine, else 3 × 3 (CV_64F).
    pub fn to_mat(&self) -> Result<Mat> {
        let rows: Vec<[f64; 3]> = if self.is_affine() {
            self.m[..2].to_vec()
        } else {
            self.m.to_vec()
        };
        Mat::from_slice_2d(&rows).map_err(cv)
    }
}

/// The prior for a frame taken with the table at `angle_deg`: the transform from that frame back to the
/// 0° frame, a turn by −angle about `centre_px` (rig convention: origin at the top-left pixel's corner).
pub fn table_turn(angle_deg: f64, centre_px: (f64, f64)) -> Transform {
    Transform::rotation_about(-angle_deg, (centre_px.0 - 0.5, centre_px.1 - 0.5))
}

/// A correspondence: (point in the moving frame, point in the target frame), OpenCV pixels.
pub type Pair = ((f64, f64), (f64, f64));

/// Which model RANSAC fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// Rotation, uniform scale, translation (estimateAffinePartial2D): 4 degrees of freedom.
    Similarity,
    /// Full projective (findHomography): 8 degrees of freedom; overfits under changed lighting.
    Homography,
    /// A rotary table: every rotation a rigid turn about one centre shared by all rotations (1 degree
    /// of freedom per rotation + 2 for the centre), fitted jointly ([`fit_table`]) on the inliers of a
    /// per-rotation RANSAC similarity.
    Table,
}

impl Model {
    pub fn name(self) -> &'static str {
        match self {
            Model::Similarity => "similarity",
            Model::Homography => "homography",
            Model::Table => "table",
        }
    }
}

/// A linear single-channel image (luminance, dark subtracted) with the pixels that must not be
/// trusted (saturated in any channel).
#[derive(Clone, Debug)]
pub struct GrayFrame {
    pub width: u32,
    pub height: u32,
    /// Row-major, top row first.
    pub data: Vec<f32>,
    /// 1 where a pixel is saturated (or otherwise unusable), same layout.
    pub bad: Vec<u8>,
}

/// Tuning of the registration.
#[derive(Clone, Debug)]
pub struct RegisterOptions {
    pub model: Model,
    /// Corners tracked (goodFeaturesToTrack's cap).
    pub max_corners: i32,
    /// Pixels brighter than this quantile of the target's luminance count as specular and are masked.
    pub specular_quantile: f64,
    /// RANSAC inlier threshold, pixels.
    pub ransac_px: f64,
    /// Forward–backward flow disagreement above which a track is dropped, pixels.
    pub max_fb_px: f32,
    /// Re-warp with the refined transform and track again this many times in all.
    pub passes: u32,
    /// Fewest inliers accepted.
    pub min_inliers: usize,
    /// The fraction of tracks kept, those whose patches differ least between the two frames.
    pub keep_alike: f64,
}

impl Default for RegisterOptions {
    fn default() -> Self {
        RegisterOptions {
            model: Model::Similarity,
            max_corners: 3000,
            specular_quantile: 0.995,
            ransac_px: 0.5,
            max_fb_px: 0.1,
            passes: 2,
            min_inliers: 12,
            // Measured on the simulated session (tests/process_simulated.rs): all tracks 0.045 px RMS,
            // the most alike half 0.030, a quarter 0.017, an eighth 0.017.
            keep_alike: 0.25,
        }
    }
}

/// The outcome for one frame.
#[derive(Clone, Debug)]
pub struct Registration {
    /// Moving frame → target frame.
    pub transform: Transform,
    /// RMS distance of the inliers from the fitted model, pixels.
    pub residual_px: f64,
    pub inliers: usize,
    /// Tracks that survived flow and the forward–backward check.
    pub tracked: usize,
    /// The inlier correspondences of the last pass: (point in the moving frame, point in the target).
    pub pairs: Vec<Pair>,
}

pub(crate) fn cv(e: opencv::Error) -> CliError {
    CliError::with_source("OpenCV failed", e)
}

/// Warps a single-channel float image by `t` (source → destination) into a `size` destination.
pub fn warp_f32(
    data: &[f32],
    width: u32,
    height: u32,
    t: &Transform,
    size: (u32, u32),
    interpolation: i32,
    border: f64,
) -> Result<Vec<f32>> {
    let src = Mat::new_rows_cols_with_data(height as i32, width as i32, data).map_err(cv)?;
    let mut dst = Mat::default();
    let m = t.to_mat()?;
    let dsize = Size::new(size.0 as i32, size.1 as i32);
    if t.is_affine() {
        imgproc::warp_affine(
            &src,
            &mut dst,
            &m,
            dsize,
            interpolation,
            core::BORDER_CONSTANT,
            Scalar::all(border),
        )
    } else {
        imgproc::warp_perspective(
            &src,
            &mut dst,
            &m,
            dsize,
            interpolation,
            core::BORDER_CONSTANT,
            Scalar::all(border),
        )
    }
    .map_err(cv)?;
    Ok(dst.data_typed::<f32>().map_err(cv)?.to_vec())
}

/// 8-bit conversion for flow: √(v / peak), so dark texture keeps contrast; the same `peak` for both
/// images of a pair.
fn to_u8(data: &[f32], peak: f32) -> Vec<u8> {
    data.iter()
        .map(|&v| ((v.max(0.0) / peak).min(1.0).sqrt() * 255.0 + 0.5) as u8)
        .collect()
}

fn quantile(data: &[f32], bad: &[u8], q: f64) -> f32 {
    let mut v: Vec<f32> = data
        .iter()
        .zip(bad)
        .filter(|(_, &b)| b == 0)
        .map(|(&v, _)| v)
        .collect();
    if v.is_empty() {
        return 1.0;
    }
    let k = ((v.len() - 1) as f64 * q) as usize;
    let (_, x, _) = v.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    x.max(f32::MIN_POSITIVE)
}

/// Registers `moving` onto `target`, starting from `prior` (moving → target).
pub fn register(
    target: &GrayFrame,
    moving: &GrayFrame,
    prior: &Transform,
    opts: &RegisterOptions,
) -> Result<Registration> {
    let (w, h) = (target.width, target.height);
    let peak = quantile(&target.data, &target.bad, opts.specular_quantile);
    // Usable pixels of the target: not saturated, not specular; dilated so windows avoid them too.
    let target_ok: Vec<u8> = target
        .data
        .iter()
        .zip(&target.bad)
        .map(|(&v, &b)| if b == 0 && v < peak { 0 } else { 255 })
        .collect();
    let target_ok = invert(&dilate(&target_ok, w, h, 7)?);
    let target8 = to_u8(&target.data, peak);
    let bad_moving: Vec<f32> = moving.bad.iter().map(|&b| b as f32).collect();
    let mut current = *prior;
    let mut last = None;
    let mut pairs = Vec::new();
    for _ in 0..opts.passes.max(1) {
        let warped = warp_f32(
            &moving.data,
            moving.width,
            moving.height,
            &current,
            (w, h),
            imgproc::INTER_CUBIC,
            0.0,
        )?;
        let moving_bad = warped_bad_mask(moving, &bad_moving, &warped, &current, (w, h), peak)?;
        let moving8 = to_u8(&warped, peak);
        let mask: Vec<u8> = target_ok
            .iter()
            .zip(&moving_bad)
            .map(|(&t, &m)| if t == 255 && m == 0 { 255 } else { 0 })
            .collect();
        let (from, to) = track(&target8, &moving8, &mask, w, h, opts)?;
        // `from` in the target, `to` in the warped moving frame: fit warped → target.
        let (correction, inlier_idx) = fit(&to, &from, opts)?;
        let unwarp = current.inverse()?;
        pairs = inlier_idx
            .iter()
            .map(|&i| {
                (
                    unwarp.apply((to[i].x as f64, to[i].y as f64)),
                    (from[i].x as f64, from[i].y as f64),
                )
            })
            .collect();
        current = correction.then_after(&current);
        let residual = {
            let sq: f64 = inlier_idx
                .iter()
                .map(|&i| {
                    let p = correction.apply((to[i].x as f64, to[i].y as f64));
                    (p.0 - from[i].x as f64).powi(2) + (p.1 - from[i].y as f64).powi(2)
                })
                .sum();
            (sq / inlier_idx.len().max(1) as f64).sqrt()
        };
        last = Some((residual, inlier_idx.len(), from.len()));
    }
    let (residual_px, inliers, tracked) = last.expect("at least one pass");
    Ok(Registration {
        transform: current,
        residual_px,
        inliers,
        tracked,
        pairs,
    })
}

fn invert(m: &[u8]) -> Vec<u8> {
    m.iter().map(|&v| 255 - v).collect()
}

fn dilate(m: &[u8], w: u32, h: u32, k: i32) -> Result<Vec<u8>> {
    let src = Mat::new_rows_cols_with_data(h as i32, w as i32, m).map_err(cv)?;
    let kernel = imgproc::get_structuring_element(
        imgproc::MORPH_ELLIPSE,
        Size::new(k, k),
        core::Point::new(-1, -1),
    )
    .map_err(cv)?;
    let mut dst = Mat::default();
    imgproc::dilate(
        &src,
        &mut dst,
        &kernel,
        core::Point::new(-1, -1),
        1,
        core::BORDER_CONSTANT,
        Scalar::all(0.0),
    )
    .map_err(cv)?;
    Ok(dst.data_typed::<u8>().map_err(cv)?.to_vec())
}

/// Corners of `a` (within `mask`) tracked into `b` and back; returns the pairs that agree.
fn track(
    a: &[u8],
    b: &[u8],
    mask: &[u8],
    w: u32,
    h: u32,
    opts: &RegisterOptions,
) -> Result<(Vec<Point2f>, Vec<Point2f>)> {
    let (rows, cols) = (h as i32, w as i32);
    let ma = Mat::new_rows_cols_with_data(rows, cols, a).map_err(cv)?;
    let mb = Mat::new_rows_cols_with_data(rows, cols, b).map_err(cv)?;
    let mm = Mat::new_rows_cols_with_data(rows, cols, mask).map_err(cv)?;
    let mut corners: Vector<Point2f> = Vector::new();
    imgproc::good_features_to_track(
        &ma,
        &mut corners,
        opts.max_corners,
        0.002,
        // Spread the corners over the frame: at least 3 px apart, more on large frames.
        (w.max(h) as f64 / 128.0).max(3.0),
        &mm,
        3,
        false,
        0.04,
    )
    .map_err(cv)?;
    if corners.len() < opts.min_inliers {
        return Err(CliError::msg(format!(
            "only {} trackable corners outside saturated and specular areas (at least {} needed): \
             the reference frame has too little texture",
            corners.len(),
            opts.min_inliers
        )));
    }
    let criteria = TermCriteria::new(core::TermCriteria_COUNT + core::TermCriteria_EPS, 50, 1e-4)
        .map_err(cv)?;
    let win = Size::new(21, 21);
    let flow = |from: &opencv::boxed_ref::BoxedRef<Mat>,
                to: &opencv::boxed_ref::BoxedRef<Mat>,
                pts: &Vector<Point2f>|
     -> Result<(Vector<Point2f>, Vector<u8>, Vector<f32>)> {
        let mut next: Vector<Point2f> = pts.clone();
        let mut status: Vector<u8> = Vector::new();
        let mut err: Vector<f32> = Vector::new();
        video::calc_optical_flow_pyr_lk(
            from,
            to,
            pts,
            &mut next,
            &mut status,
            &mut err,
            win,
            3,
            criteria,
            video::OPTFLOW_USE_INITIAL_FLOW,
            1e-4,
        )
        .map_err(cv)?;
        Ok((next, status, err))
    };
    let (fwd, s1, e1) = flow(&ma, &mb, &corners)?;
    let (back, s2, _) = flow(&mb, &ma, &fwd)?;
    // Patches whose appearance changed most with the light (LK's mean absolute difference) bias the
    // fit: keep the most alike fraction.
    let mut errs: Vec<f32> = e1.iter().collect();
    let k = ((errs.len() as f64 * opts.keep_alike).ceil() as usize).clamp(1, errs.len());
    let (_, &mut limit, _) = errs.select_nth_unstable_by(k - 1, f32::total_cmp);
    let mut from = Vec::new();
    let mut to = Vec::new();
    for i in 0..corners.len() {
        let (p, q, r) = (
            corners.get(i).map_err(cv)?,
            fwd.get(i).map_err(cv)?,
            back.get(i).map_err(cv)?,
        );
        let ok = s1.get(i).map_err(cv)? == 1 && s2.get(i).map_err(cv)? == 1;
        let fb = ((p.x - r.x).powi(2) + (p.y - r.y).powi(2)).sqrt();
        let inside = q.x >= 0.0 && q.y >= 0.0 && q.x < w as f32 && q.y < h as f32;
        if ok && inside && fb <= opts.max_fb_px && e1.get(i).map_err(cv)? <= limit {
            from.push(p);
            to.push(q);
        }
    }
    Ok((from, to))
}

/// RANSAC fit `src → dst`; returns the model and the inliers' indices.
fn fit(
    src: &[Point2f],
    dst: &[Point2f],
    opts: &RegisterOptions,
) -> Result<(Transform, Vec<usize>)> {
    if src.len() < opts.min_inliers {
        return Err(CliError::msg(format!(
            "only {} corners could be followed between the rotated and the 0° reference frame (at \
             least {} needed): the prior (reached angle, rotation centre) is too far off or the \
             lighting differs too much",
            src.len(),
            opts.min_inliers
        )));
    }
    let s: Vector<Point2f> = Vector::from_slice(src);
    let d: Vector<Point2f> = Vector::from_slice(dst);
    let mut inliers = Mat::default();
    let m = match opts.model {
        Model::Similarity | Model::Table => calib3d::estimate_affine_partial_2d(
            &s,
            &d,
            &mut inliers,
            calib3d::RANSAC,
            opts.ransac_px,
            4000,
            0.999,
            20,
        ),
        Model::Homography => calib3d::find_homography_ext(
            &s,
            &d,
            calib3d::RANSAC,
            opts.ransac_px,
            &mut inliers,
            4000,
            0.999,
        ),
    }
    .map_err(cv)?;
    if m.empty() {
        return Err(CliError::msg(format!(
            "RANSAC found no {} consistent with the tracked corners",
            opts.model.name()
        )));
    }
    let v = m.data_typed::<f64>().map_err(cv)?;
    let t = match opts.model {
        Model::Similarity | Model::Table => {
            Transform::affine([[v[0], v[1], v[2]], [v[3], v[4], v[5]]])
        }
        Model::Homography => Transform {
            m: [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]],
        },
    };
    let flags = inliers.data_typed::<u8>().map_err(cv)?;
    let idx: Vec<usize> = flags
        .iter()
        .enumerate()
        .filter(|(_, &f)| f != 0)
        .map(|(i, _)| i)
        .collect();
    if idx.len() < opts.min_inliers {
        return Err(CliError::msg(format!(
            "only {} of {} tracked corners fit one {} (at least {} needed)",
            idx.len(),
            src.len(),
            opts.model.name(),
            opts.min_inliers
        )));
    }
    Ok((t, idx))
}

/// Least-squares rotation centre from transforms that each turn frame j onto frame 0: for each,
/// t = (I − L) c, with L its linear part and t its translation. Returns OpenCV coordinates, or `None`
/// when no transform turns by enough to tell.
pub fn fit_centre(transforms: &[Transform]) -> Option<(f64, f64)> {
    // Normal equations Σ KᵀK c = Σ Kᵀt, K = I − L.
    let (mut a, mut b) = (DMat2::ZERO, DVec2::ZERO);
    for t in transforms {
        let m = t.mat3();
        let k = DMat2::IDENTITY - DMat2::from_mat3(m);
        a += k.transpose() * k;
        b += k.transpose() * m.z_axis.truncate();
    }
    if a.determinant().abs() < 1e-6 {
        return None;
    }
    let c = a.inverse() * b;
    Some((c.x, c.y))
}

/// A turn's 2 × 2 rotation matrix (row-major, image coordinates).
pub type Turn = [[f64; 2]; 2];

/// The linear part of an affine transform.
pub fn linear(t: &Transform) -> Turn {
    [[t.m[0][0], t.m[0][1]], [t.m[1][0], t.m[1][1]]]
}

/// The centre (OpenCV coordinates) that best explains corner pairs as turns by known angles: each set
/// `(r, pairs)` holds a rotation matrix `r` (row-major 2 × 2, image coordinates) and pairs (moving →
/// target) with q − c = r (p − c). Linear least squares: (I − r) c = q − r p. `None` when the turns
/// are too small to tell the centre.
pub fn fit_centre_at_angles(sets: &[(Turn, &[Pair])]) -> Option<(f64, f64)> {
    // Normal equations Σ KᵀK c = Σ Kᵀ(q − r p), K = I − r.
    let (mut a, mut b) = (DMat2::ZERO, DVec2::ZERO);
    for (m, pairs) in sets {
        let r = DMat2::from_cols_array_2d(m).transpose();
        let kt = (DMat2::IDENTITY - r).transpose();
        let ktk = kt * kt.transpose();
        for &((px, py), (qx, qy)) in pairs.iter() {
            a += ktk;
            b += kt * (DVec2::new(qx, qy) - r * DVec2::new(px, py));
        }
    }
    let det = a.determinant();
    // Scale-free test: the normal matrix of a turn by R over n pairs is n (2 − 2 cos R) I.
    let trace = a.x_axis.x + a.y_axis.y;
    if !(det.is_finite() && trace > 0.0) || det < 1e-12 * trace * trace {
        return None;
    }
    let c = a.inverse() * b;
    Some((c.x, c.y))
}

/// The rigid turn about `c` that best maps the `pairs` (moving → target), least squares.
pub fn turn_about(pairs: &[Pair], c: (f64, f64)) -> Transform {
    let (mut sc, mut ss) = (0.0, 0.0);
    for &((px, py), (qx, qy)) in pairs {
        let (a, b) = (px - c.0, py - c.1);
        let (u, v) = (qx - c.0, qy - c.1);
        sc += a * u + b * v;
        ss += a * v - b * u;
    }
    // q − c = [[cos, −sin], [sin, cos]] (p − c) in image coordinates.
    let t = ss.atan2(sc);
    let (s, co) = t.sin_cos();
    Transform::affine([
        [co, -s, c.0 - co * c.0 + s * c.1],
        [s, co, c.1 - s * c.0 - co * c.1],
    ])
}

/// The rotary-table model fitted jointly: one centre for all rotations and one angle per rotation,
/// minimising the squared distances of all correspondences (alternating: angles given the centre, then
/// the centre given the angles, which is linear). `sets[j]` are rotation j's pairs (moving → target);
/// an empty set (the target's own rotation) gets the identity. Starts from `centre` (OpenCV
/// coordinates); returns the centre and the transforms.
pub fn fit_table(sets: &[Vec<Pair>], centre: (f64, f64)) -> ((f64, f64), Vec<Transform>) {
    let mut c = centre;
    for _ in 0..50 {
        let ts: Vec<Transform> = sets
            .iter()
            .map(|p| {
                if p.is_empty() {
                    Transform::identity()
                } else {
                    turn_about(p, c)
                }
            })
            .collect();
        // q − R p = (I − R) c for every pair: the centre at these angles.
        let at: Vec<(Turn, &[Pair])> = ts
            .iter()
            .zip(sets)
            .map(|(t, p)| (linear(t), p.as_slice()))
            .collect();
        let Some(next) = fit_centre_at_angles(&at) else {
            break;
        };
        let moved = (next.0 - c.0).hypot(next.1 - c.1);
        c = next;
        if moved < 1e-7 {
            break;
        }
    }
    let ts = sets
        .iter()
        .map(|p| {
            if p.is_empty() {
                Transform::identity()
            } else {
                turn_about(p, c)
            }
        })
        .collect();
    (c, ts)
}

/// Tuning of the ECC comparison method ([`register_ecc`]).
#[derive(Clone, Debug)]
pub struct EccOptions {
    /// Iterations per pyramid level (ECC can crawl for seconds under changed lighting: FACTS.md).
    pub max_iterations: i32,
    /// Stop when the correlation improves by less than this.
    pub eps: f64,
    /// Pyramid levels (1 = full resolution only; each level halves the size).
    pub levels: u32,
    /// As [`RegisterOptions::specular_quantile`]: brighter pixels are masked.
    pub specular_quantile: f64,
    /// findTransformECC's Gaussian pre-filter size.
    pub gauss_filter: i32,
}

impl Default for EccOptions {
    fn default() -> Self {
        EccOptions {
            max_iterations: 60,
            eps: 1e-6,
            levels: 3,
            specular_quantile: 0.995,
            gauss_filter: 5,
        }
    }
}

/// The masks and 8-bit/normalised views both comparison methods start from: the moving frame warped
/// by `prior` into the target's frame, and which pixels of either are usable (not saturated, not
/// specular, inside the moving frame), dilated by 7 px.
struct Prepared {
    w: u32,
    h: u32,
    /// √(v / peak) in [0, 1], target and warped moving frame.
    target: Vec<f32>,
    warped: Vec<f32>,
    /// 255 where both are usable.
    mask: Vec<u8>,
}

fn prepare(
    target: &GrayFrame,
    moving: &GrayFrame,
    prior: &Transform,
    quantile_q: f64,
) -> Result<Prepared> {
    let (w, h) = (target.width, target.height);
    let peak = quantile(&target.data, &target.bad, quantile_q);
    let target_bad: Vec<u8> = target
        .data
        .iter()
        .zip(&target.bad)
        .map(|(&v, &b)| if b == 0 && v < peak { 0 } else { 255 })
        .collect();
    let target_bad = dilate(&target_bad, w, h, 7)?;
    let warped = warp_f32(
        &moving.data,
        moving.width,
        moving.height,
        prior,
        (w, h),
        imgproc::INTER_LINEAR,
        0.0,
    )?;
    let bad_moving: Vec<f32> = moving.bad.iter().map(|&b| b as f32).collect();
    let moving_bad = warped_bad_mask(moving, &bad_moving, &warped, prior, (w, h), peak)?;
    let mask = target_bad
        .iter()
        .zip(&moving_bad)
        .map(|(&t, &m)| if t == 0 && m == 0 { 255 } else { 0 })
        .collect();
    let norm = |d: &[f32]| -> Vec<f32> {
        d.iter()
            .map(|&v| (v.max(0.0) / peak).min(1.0).sqrt())
            .collect()
    };
    Ok(Prepared {
        w,
        h,
        target: norm(&target.data),
        warped: norm(&warped),
        mask,
    })
}

/// Gradient magnitude (3 × 3 Sobel) of a single-channel f32 image.
fn gradient_magnitude(src: &Mat) -> Result<Mat> {
    let (mut gx, mut gy, mut mag) = (Mat::default(), Mat::default(), Mat::default());
    imgproc::sobel(
        src,
        &mut gx,
        core::CV_32F,
        1,
        0,
        3,
        1.0,
        0.0,
        core::BORDER_REPLICATE,
    )
    .map_err(cv)?;
    imgproc::sobel(
        src,
        &mut gy,
        core::CV_32F,
        0,
        1,
        3,
        1.0,
        0.0,
        core::BORDER_REPLICATE,
    )
    .map_err(cv)?;
    core::magnitude(&gx, &gy, &mut mag).map_err(cv)?;
    Ok(mag)
}

/// Which pixels of the moving frame warped by `t` into a `size` target are unusable (255): saturated
/// (`bad_moving`, its saturation flags as f32), specular (≥ `peak` in `warped`, the warped frame) or
/// outside the moving frame — dilated by 7 px so tracking windows avoid them too.
fn warped_bad_mask(
    moving: &GrayFrame,
    bad_moving: &[f32],
    warped: &[f32],
    t: &Transform,
    size: (u32, u32),
    peak: f32,
) -> Result<Vec<u8>> {
    // Outside the moving frame counts as bad, like saturated pixels.
    let warped_bad = warp_f32(
        bad_moving,
        moving.width,
        moving.height,
        t,
        size,
        imgproc::INTER_LINEAR,
        1.0,
    )?;
    let mask: Vec<u8> = warped_bad
        .iter()
        .zip(warped)
        .map(|(&b, &v)| if b > 0.0 || v >= peak { 255 } else { 0 })
        .collect();
    dilate(&mask, size.0, size.1, 7)
}

/// The comparison method of shared/FACTS.md: ECC (findTransformECC, Euclidean motion) on gradient
/// magnitude, highlights and saturated pixels masked, coarse to fine over [`EccOptions::levels`], with
/// capped iterations. Slow; `abtf process` uses [`register`] — this is for the benchmark and the
/// method table in docs/capture.md. `residual_px`, `inliers`, `tracked` and `pairs` are empty (0):
/// ECC has no correspondences.
pub fn register_ecc(
    target: &GrayFrame,
    moving: &GrayFrame,
    prior: &Transform,
    opts: &EccOptions,
) -> Result<Registration> {
    let p = prepare(target, moving, prior, opts.specular_quantile)?;
    let (rows, cols) = (p.h as i32, p.w as i32);
    let t0 = Mat::new_rows_cols_with_data(rows, cols, &p.target).map_err(cv)?;
    let m0 = Mat::new_rows_cols_with_data(rows, cols, &p.warped).map_err(cv)?;
    let k0 = Mat::new_rows_cols_with_data(rows, cols, &p.mask).map_err(cv)?;
    // warp: template (target) point → input (warped moving) point, at the current level.
    let mut warp = [[1.0f64, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let levels = opts.levels.max(1);
    for level in (0..levels).rev() {
        let f = 0.5f64.powi(level as i32);
        let resize = |src: &opencv::boxed_ref::BoxedRef<Mat>, interp: i32| -> Result<Mat> {
            let mut dst = Mat::default();
            if level == 0 {
                src.copy_to(&mut dst).map_err(cv)?;
            } else {
                imgproc::resize(src, &mut dst, Size::new(0, 0), f, f, interp).map_err(cv)?;
            }
            Ok(dst)
        };
        let tg = gradient_magnitude(&resize(&t0, imgproc::INTER_AREA)?)?;
        let mg = gradient_magnitude(&resize(&m0, imgproc::INTER_AREA)?)?;
        let mask = resize(&k0, imgproc::INTER_NEAREST)?;
        // A point x at full resolution is x·f + (f − 1)/2 at this level: carry the warp over.
        let off = (f - 1.0) / 2.0;
        let at_level = |w: &[[f64; 3]; 2]| {
            let mut o = *w;
            for (r, row) in o.iter_mut().enumerate() {
                // x_l = f x + off; x' = A x + t  ⇒  x'_l = A x_l + f t + off − A·(off, off)
                row[2] = f * w[r][2] + off - (w[r][0] + w[r][1]) * off;
            }
            o
        };
        let from_level = |w: &[[f64; 3]; 2]| {
            let mut o = *w;
            for (r, row) in o.iter_mut().enumerate() {
                row[2] = (w[r][2] - off + (w[r][0] + w[r][1]) * off) / f;
            }
            o
        };
        let l = at_level(&warp);
        let mut wm = Mat::from_slice_2d(&[
            [l[0][0] as f32, l[0][1] as f32, l[0][2] as f32],
            [l[1][0] as f32, l[1][1] as f32, l[1][2] as f32],
        ])
        .map_err(cv)?;
        let criteria = TermCriteria::new(
            core::TermCriteria_COUNT + core::TermCriteria_EPS,
            opts.max_iterations,
            opts.eps,
        )
        .map_err(cv)?;
        video::find_transform_ecc(
            &tg,
            &mg,
            &mut wm,
            video::MOTION_EUCLIDEAN,
            criteria,
            &mask,
            opts.gauss_filter,
        )
        .map_err(|e| CliError::with_source("ECC did not converge", e))?;
        let v = wm.data_typed::<f32>().map_err(cv)?;
        warp = from_level(&[
            [v[0] as f64, v[1] as f64, v[2] as f64],
            [v[3] as f64, v[4] as f64, v[5] as f64],
        ]);
    }
    // `warp` maps target → warped moving; the correction is its inverse.
    let correction = Transform::affine(warp).inverse()?;
    Ok(Registration {
        transform: correction.then_after(prior),
        residual_px: 0.0,
        inliers: 0,
        tracked: 0,
        pairs: Vec::new(),
    })
}

/// Tuning of the feature-matching comparison method ([`register_features`]).
#[derive(Clone, Debug)]
pub struct FeatureOptions {
    /// AKAZE detector threshold.
    pub threshold: f32,
    /// Lowe's ratio test.
    pub ratio: f32,
    pub ransac_px: f64,
    pub min_inliers: usize,
    pub specular_quantile: f64,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        FeatureOptions {
            threshold: 0.0005,
            ratio: 0.8,
            ransac_px: 1.0,
            min_inliers: 12,
            specular_quantile: 0.995,
        }
    }
}

/// The feature-matching comparison method: AKAZE keypoints (binary MLDB descriptors) on the target
/// and on the moving frame pre-warped by `prior`, brute-force Hamming matching with a ratio test, and a
/// RANSAC similarity. For the benchmark and the method table in docs/capture.md.
pub fn register_features(
    target: &GrayFrame,
    moving: &GrayFrame,
    prior: &Transform,
    opts: &FeatureOptions,
) -> Result<Registration> {
    use opencv::features2d::{self, Feature2DTrait};
    let p = prepare(target, moving, prior, opts.specular_quantile)?;
    let (rows, cols) = (p.h as i32, p.w as i32);
    let to8 = |d: &[f32]| -> Vec<u8> { d.iter().map(|&v| (v * 255.0 + 0.5) as u8).collect() };
    let (t8, m8) = (to8(&p.target), to8(&p.warped));
    let mt = Mat::new_rows_cols_with_data(rows, cols, &t8).map_err(cv)?;
    let mm = Mat::new_rows_cols_with_data(rows, cols, &m8).map_err(cv)?;
    let mk = Mat::new_rows_cols_with_data(rows, cols, &p.mask).map_err(cv)?;
    let mut akaze = features2d::AKAZE::create(
        features2d::AKAZE_DescriptorType::DESCRIPTOR_MLDB,
        0,
        3,
        opts.threshold,
        4,
        4,
        features2d::KAZE_DiffusivityType::DIFF_PM_G2,
    )
    .map_err(cv)?;
    let (mut kt, mut km) = (
        Vector::<core::KeyPoint>::new(),
        Vector::<core::KeyPoint>::new(),
    );
    let (mut dt, mut dm) = (Mat::default(), Mat::default());
    akaze
        .detect_and_compute(&mt, &mk, &mut kt, &mut dt, false)
        .map_err(cv)?;
    akaze
        .detect_and_compute(&mm, &mk, &mut km, &mut dm, false)
        .map_err(cv)?;
    if kt.len() < opts.min_inliers || km.len() < opts.min_inliers {
        return Err(CliError::msg(format!(
            "only {} and {} AKAZE keypoints (at least {} needed)",
            kt.len(),
            km.len(),
            opts.min_inliers
        )));
    }
    let matcher = features2d::BFMatcher::create(core::NORM_HAMMING, false).map_err(cv)?;
    let mut knn: Vector<Vector<core::DMatch>> = Vector::new();
    matcher
        .knn_train_match(&dm, &dt, &mut knn, 2, &core::no_array(), false)
        .map_err(cv)?;
    let (mut src, mut dst) = (Vec::new(), Vec::new());
    for m in knn.iter() {
        if m.len() < 2 {
            continue;
        }
        let (a, b) = (m.get(0).map_err(cv)?, m.get(1).map_err(cv)?);
        if a.distance < opts.ratio * b.distance {
            src.push(km.get(a.query_idx as usize).map_err(cv)?.pt());
            dst.push(kt.get(a.train_idx as usize).map_err(cv)?.pt());
        }
    }
    let fit_opts = RegisterOptions {
        model: Model::Similarity,
        ransac_px: opts.ransac_px,
        min_inliers: opts.min_inliers,
        ..RegisterOptions::default()
    };
    let tracked = src.len();
    let (correction, idx) = fit(&src, &dst, &fit_opts)?;
    let unwarp = prior.inverse()?;
    let pairs: Vec<Pair> = idx
        .iter()
        .map(|&i| {
            (
                unwarp.apply((src[i].x as f64, src[i].y as f64)),
                (dst[i].x as f64, dst[i].y as f64),
            )
        })
        .collect();
    let sq: f64 = idx
        .iter()
        .map(|&i| {
            let q = correction.apply((src[i].x as f64, src[i].y as f64));
            (q.0 - dst[i].x as f64).powi(2) + (q.1 - dst[i].y as f64).powi(2)
        })
        .sum();
    let transform = correction.then_after(prior);
    if !transform.m.iter().flatten().all(|v| v.is_finite()) {
        return Err(CliError::msg(format!(
            "feature matching gave a degenerate transform from {} matches",
            idx.len()
        )));
    }
    Ok(Registration {
        transform,
        residual_px: (sq / idx.len().max(1) as f64).sqrt(),
        inliers: idx.len(),
        tracked,
        pairs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_turn_moves_points_like_the_simulated_camera() {
        // The simulated camera: a point at (du, dv) from the centre (v up) seen at 0° is seen at
        // (−dv, du) after +90°. The prior maps the 90° frame back to 0°.
        let centre = (30.0, 35.0);
        let t = table_turn(90.0, centre);
        let (x, y) = (40.5, 20.5);
        let (du, dv) = (x - centre.0, centre.1 - y);
        let (x90, y90) = (centre.0 - dv, centre.1 - du);
        let back = t.apply((x90 - 0.5, y90 - 0.5));
        assert!(
            (back.0 - (x - 0.5)).abs() < 1e-9 && (back.1 - (y - 0.5)).abs() < 1e-9,
            "{back:?}"
        );
        let i = t.inverse().unwrap().then_after(&t);
        assert!((i.m[0][0] - 1.0).abs() < 1e-12 && i.m[0][2].abs() < 1e-9);
    }

    #[test]
    fn a_singular_or_non_finite_transform_has_no_inverse_and_the_error_says_why() {
        let why = |t: Transform| t.inverse().unwrap_err().to_string();
        let e = why(Transform::affine([[1.0, 2.0, 5.0], [2.0, 4.0, 7.0]]));
        assert!(
            e.contains("has no inverse: it is singular (determinant 0)"),
            "{e}"
        );
        // Rows parallel to within 1e-13: what is left of the determinant is rounding noise.
        let e = why(Transform::affine([
            [1.0, 1.0, 0.0],
            [1.0, 1.0 + 1e-13, 0.0],
        ]));
        assert!(e.contains("numerically singular"), "{e}");
        let mut t = Transform::identity();
        t.m[1][2] = f64::NAN;
        assert!(why(t).contains("an entry is not finite"), "{}", why(t));
        t.m[1][2] = f64::INFINITY;
        assert!(why(t).contains("an entry is not finite"), "{}", why(t));
        let e = why(Transform::affine([[1e-160, 0.0, 0.0], [0.0, 1e-160, 0.0]]));
        assert!(e.contains("its inverse overflows"), "{e}");
        // Neither a small scale nor a large translation makes a transform singular.
        let t = Transform::affine([[1e-3, 2e-4, 5000.0], [-2e-4, 1e-3, -3000.0]]);
        let i = t.inverse().unwrap().then_after(&t);
        for (r, row) in i.m.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                // The translation is the difference of numbers near 5e6: rounding at 1e-9.
                assert!((v - f64::from(r == c)).abs() < 1e-8, "{:?}", i.m);
            }
        }
    }

    #[test]
    fn the_centre_is_recovered_from_turns_about_it() {
        let c = (131.3, 120.7);
        let ts: Vec<Transform> = [10.0, 60.0, 200.0]
            .iter()
            .map(|&a| Transform::rotation_about(a, c))
            .collect();
        let f = fit_centre(&ts).unwrap();
        assert!((f.0 - c.0).abs() < 1e-9 && (f.1 - c.1).abs() < 1e-9);
        assert!(fit_centre(&[Transform::identity()]).is_none());
    }

    #[test]
    fn the_table_model_recovers_the_centre_and_angles_from_correspondences() {
        let c = (131.3, 120.7);
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|i| (40.0 + 3.0 * i as f64, 200.0 - 2.5 * i as f64))
            .collect();
        let sets: Vec<Vec<Pair>> = [0.0, 61.0, -118.0]
            .iter()
            .map(|&a| {
                if a == 0.0 {
                    return Vec::new();
                }
                let t = Transform::rotation_about(a, c);
                pts.iter().map(|&p| (p, t.apply(p))).collect()
            })
            .collect();
        let (fc, ts) = fit_table(&sets, (128.0, 128.0));
        assert!(
            (fc.0 - c.0).abs() < 1e-6 && (fc.1 - c.1).abs() < 1e-6,
            "{fc:?}"
        );
        assert!(
            (ts[1].angle_deg() - 61.0).abs() < 1e-6,
            "{}",
            ts[1].angle_deg()
        );
    }
}
