//! The pixel scale — millimetres per camera pixel — from the scale marks of the calibration target.
//!
//! The ABTF calibration target (capture/SESSION.md, "Calibration target") is a random speckle with
//! four **scale marks**: black discs of radius [`MARK_RADIUS_MM`], each inside a clear white disc of
//! radius [`MARK_CLEAR_RADIUS_MM`], their centres on the corners of a square of side
//! [`MARK_SPACING_MM`] (print the target, measure that side with a caliper, and give the figure to
//! `abtf calibrate --mark-spacing-mm` where it differs).
//!
//! In every rotation's reference frame the marks are found without knowing the scale (dark, round,
//! in a clear ring, and the largest such: a speckle grain is smaller, and rarely alone), their centres measured to a small fraction of a pixel
//! (the darkness-weighted centroid inside the clear ring: unbiased for a symmetric mark under any
//! symmetric blur), and the square's side in pixels is the mean of its four sides and its two
//! diagonals ÷ √2. A turn of the table moves the marks but not their distances, so each rotation is
//! an independent measurement; the bound is twice their standard error, plus the square's own
//! misfit (a target that is not flat in the image, or pixels that are not square, show as a misfit),
//! plus 0.03 px on the side that no agreement between rotations can rule out (the same blur and
//! threshold in every frame).
//!
//! Assumed: square pixels and no lens distortion over the target (a telecentric or long lens, as
//! the rig's camera straight above has); the scale is the sample plane's, the target lying where the
//! samples lie.

pub use abtf_model::scale::{
    mark_at, mark_distance_mm, MARK_CLEAR_RADIUS_MM, MARK_RADIUS_MM, MARK_SPACING_MM,
};

/// Finding the marks in frames and the scale from them (needs the registration's frames).
#[cfg(feature = "registration")]
mod detect {
    use super::{MARK_RADIUS_MM, MARK_SPACING_MM};
    use crate::register::GrayFrame;

    /// Smallest mark the search accepts, pixels of area (a disc of radius 2.5 px).
    const MIN_MARK_AREA_PX: usize = 20;
    /// How far the square's sides and diagonals ÷ √2 may differ from their mean (relative) before the
    /// marks are not taken for the target's square.
    const SQUARE_TOLERANCE: f64 = 0.05;
    /// How far a mark's radius may differ from the four's mean (relative; the threshold shrinks or
    /// grows a blurred disc a little).
    const RADIUS_TOLERANCE: f64 = 0.2;
    /// How far the radius ÷ side may differ from the target's (relative; a blurred, thresholded disc
    /// measures a little small or large).
    const RATIO_TOLERANCE: f64 = 0.35;
    /// What the square's side is taken to be good to however well the rotations agree, pixels: the
    /// same blur and threshold in every frame can shift every measurement alike (a simulated target
    /// measured 0.01 px long over 130 px).
    const SIDE_FLOOR_PX: f64 = 0.03;
    /// The largest candidates searched for the four (C(24, 4) = 10 626 squares at most).
    const MAX_CANDIDATES: usize = 24;

    /// Four scale marks found in one frame.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Marks {
        /// Centres, pixels (x right, y down, origin at the top-left pixel's corner), in order around
        /// the square.
        pub centres: [(f64, f64); 4],
        /// The marks' mean radius, pixels (from their area).
        pub radius_px: f64,
        /// The square's side, pixels: the mean of the four sides and the two diagonals ÷ √2.
        pub side_px: f64,
        /// The six estimates' RMS deviation from `side_px`, relative.
        pub misfit: f64,
    }

    /// The pixel scale measured over a session's frames.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Scale {
        /// Millimetres per pixel in the sample plane.
        pub mm_per_px: f64,
        /// Its bound, millimetres per pixel.
        pub uncertainty_mm_per_px: f64,
        /// The spacing the marks were taken to have, millimetres.
        pub mark_spacing_mm: f64,
        /// Per frame: the square's side, pixels.
        pub side_px: Vec<f64>,
        /// The marks' mean radius, pixels (the target's mark radius in mm ÷ `mm_per_px`, if the right
        /// target was shot).
        pub radius_px: f64,
    }

    /// A dark connected region of a frame.
    struct Blob {
        area: usize,
        /// Centroid, pixels (pixel centres at +0.5).
        cx: f64,
        cy: f64,
        /// Second central moment Ixx + Iyy, pixels² × area.
        inertia: f64,
        touches_border: bool,
    }

    /// The `q` quantile of `v` (sorted copy).
    fn quantile(v: &[f32], q: f64) -> f32 {
        let mut s: Vec<f32> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if s.is_empty() {
            return 0.0;
        }
        s.sort_by(f32::total_cmp);
        s[((s.len() - 1) as f64 * q).round() as usize]
    }

    /// The dark regions of `f` below `threshold` (4-connected).
    fn blobs(f: &GrayFrame, threshold: f32) -> Vec<Blob> {
        let (w, h) = (f.width as usize, f.height as usize);
        let dark = |i: usize| f.bad[i] == 0 && f.data[i] < threshold;
        let mut seen = vec![false; w * h];
        let mut out = Vec::new();
        let mut stack = Vec::new();
        for start in 0..w * h {
            if seen[start] || !dark(start) {
                continue;
            }
            seen[start] = true;
            stack.push(start);
            let (mut n, mut sx, mut sy, mut sxx, mut syy) = (0usize, 0.0, 0.0, 0.0, 0.0);
            let mut border = false;
            while let Some(i) = stack.pop() {
                let (x, y) = (i % w, i / w);
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                n += 1;
                sx += px;
                sy += py;
                sxx += px * px;
                syy += py * py;
                border |= x == 0 || y == 0 || x + 1 == w || y + 1 == h;
                let mut visit = |j: usize| {
                    if !seen[j] && dark(j) {
                        seen[j] = true;
                        stack.push(j);
                    }
                };
                if x > 0 {
                    visit(i - 1);
                }
                if x + 1 < w {
                    visit(i + 1);
                }
                if y > 0 {
                    visit(i - w);
                }
                if y + 1 < h {
                    visit(i + w);
                }
            }
            let nf = n as f64;
            let (cx, cy) = (sx / nf, sy / nf);
            out.push(Blob {
                area: n,
                cx,
                cy,
                inertia: (sxx - nf * cx * cx) + (syy - nf * cy * cy),
                touches_border: border,
            });
        }
        out
    }

    /// The values of `f` in the annulus `r0 ≤ d < r1` about `c` (usable pixels inside the frame).
    fn annulus(f: &GrayFrame, c: (f64, f64), r0: f64, r1: f64) -> Vec<f32> {
        let (w, h) = (f.width as i64, f.height as i64);
        let mut v = Vec::new();
        let (x0, x1) = ((c.0 - r1).floor() as i64, (c.0 + r1).ceil() as i64);
        let (y0, y1) = ((c.1 - r1).floor() as i64, (c.1 + r1).ceil() as i64);
        for y in y0.max(0)..y1.min(h) {
            for x in x0.max(0)..x1.min(w) {
                let d = ((x as f64 + 0.5 - c.0).powi(2) + (y as f64 + 0.5 - c.1).powi(2)).sqrt();
                let i = (y * w + x) as usize;
                if d >= r0 && d < r1 && f.bad[i] == 0 {
                    v.push(f.data[i]);
                }
            }
        }
        v
    }

    /// The darkness-weighted centroid of the mark about `c` (radius `r` px): inside 1.4 r, weight
    /// `white − value` (clamped at 0), `white` the clear ring's median. Twice, re-centred.
    fn refine(f: &GrayFrame, mut c: (f64, f64), r: f64) -> (f64, f64) {
        let w = f.width as i64;
        for _ in 0..3 {
            let white = quantile(&annulus(f, c, 1.45 * r, 1.85 * r), 0.5) as f64;
            let reach = 1.4 * r;
            let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
            let (x0, x1) = ((c.0 - reach).floor() as i64, (c.0 + reach).ceil() as i64);
            let (y0, y1) = ((c.1 - reach).floor() as i64, (c.1 + reach).ceil() as i64);
            for y in y0.max(0)..y1.min(f.height as i64) {
                for x in x0.max(0)..x1.min(w) {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    if (px - c.0).powi(2) + (py - c.1).powi(2) > reach * reach {
                        continue;
                    }
                    let i = (y * w + x) as usize;
                    let k = if f.bad[i] == 0 {
                        (white - f.data[i] as f64).max(0.0)
                    } else {
                        0.0
                    };
                    sw += k;
                    sx += k * px;
                    sy += k * py;
                }
            }
            if sw > 0.0 {
                c = (sx / sw, sy / sw);
            }
        }
        c
    }

    /// Finds the target's four scale marks in one frame (dark-subtracted luminance).
    pub fn find_marks(f: &GrayFrame) -> Result<Marks, String> {
        let black = quantile(&f.data, 0.02);
        let white = quantile(&f.data, 0.98);
        if white <= black {
            return Err("the frame has no contrast (no black and white to tell marks by)".into());
        }
        let threshold = 0.5 * (black + white);
        let mut found: Vec<((f64, f64), f64)> = Vec::new();
        for b in blobs(f, threshold) {
            if b.area < MIN_MARK_AREA_PX || b.touches_border {
                continue;
            }
            let a = b.area as f64;
            // A disc has Ixx + Iyy = A² / (2π); anything less compact has more.
            let compactness = 2.0 * std::f64::consts::PI * b.inertia / (a * a);
            if !(0.85..=1.15).contains(&compactness) {
                continue;
            }
            let r = (a / std::f64::consts::PI).sqrt();
            // The clear ring: nothing dark between 1.35 r and 1.85 r (the clear disc ends at 2 r).
            let ring = annulus(f, (b.cx, b.cy), 1.35 * r, 1.85 * r);
            if ring.is_empty() {
                continue;
            }
            let bright = ring.iter().filter(|&&v| v >= threshold).count();
            if (bright as f64) < 0.98 * ring.len() as f64 {
                continue;
            }
            found.push((refine(f, (b.cx, b.cy), r), r));
        }
        if found.len() < 4 {
            return Err(format!(
                "found {} scale mark(s) where the calibration target has 4 (round black marks, each in a \
                 clear white ring, on the corners of a square): shoot the ABTF calibration target \
                 (capture/SESSION.md) with all four marks in view",
                found.len()
            ));
        }
        // A lone speckle grain can look like a mark; four of them of one size on a square of the
        // target's proportions do not. The largest candidates first; the best square wins.
        found.sort_by(|a, b| b.1.total_cmp(&a.1));
        found.truncate(MAX_CANDIDATES);
        let n = found.len();
        let mut best: Option<Marks> = None;
        let mut closest = f64::INFINITY;
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    for l in k + 1..n {
                        let four = [found[i], found[j], found[k], found[l]];
                        let (marks, worst) = square(four);
                        closest = closest.min(worst);
                        let ratio =
                            marks.radius_px / marks.side_px / (MARK_RADIUS_MM / MARK_SPACING_MM);
                        let radii_agree = four
                            .iter()
                            .all(|m| (m.1 / marks.radius_px - 1.0).abs() <= RADIUS_TOLERANCE);
                        if worst <= SQUARE_TOLERANCE
                            && radii_agree
                            && (1.0 - RATIO_TOLERANCE..=1.0 + RATIO_TOLERANCE).contains(&ratio)
                            && best.as_ref().is_none_or(|b| marks.misfit < b.misfit)
                        {
                            best = Some(marks);
                        }
                    }
                }
            }
        }
        best.ok_or_else(|| {
            let radii: Vec<String> = found.iter().map(|m| format!("{:.1}", m.1)).collect();
            format!(
                "found {n} round marks in clear rings (radii [{}] px) but no four of one size that lie on \
                 a square with the target's proportions (the mark's radius 1/{} of the square's side; \
                 the closest square was {:.1} % off): the target is not flat under the camera, a mark \
                 is hidden, or it is not the ABTF calibration target (capture/SESSION.md)",
                radii.join(", "),
                MARK_SPACING_MM / MARK_RADIUS_MM,
                100.0 * closest
            )
        })
    }

    /// Four marks (centre, radius) ordered around their mean, the square's side from its four sides
    /// and two diagonals ÷ √2, and the worst of those six's relative deviation from the side.
    fn square(mut four: [((f64, f64), f64); 4]) -> (Marks, f64) {
        let mx = four.iter().map(|m| m.0 .0).sum::<f64>() / 4.0;
        let my = four.iter().map(|m| m.0 .1).sum::<f64>() / 4.0;
        four.sort_by(|a, b| {
            let ta = (a.0 .1 - my).atan2(a.0 .0 - mx);
            let tb = (b.0 .1 - my).atan2(b.0 .0 - mx);
            ta.total_cmp(&tb)
        });
        let c: [(f64, f64); 4] = four.map(|m| m.0);
        let d = |i: usize, j: usize| ((c[i].0 - c[j].0).powi(2) + (c[i].1 - c[j].1).powi(2)).sqrt();
        let estimates = [
            d(0, 1),
            d(1, 2),
            d(2, 3),
            d(3, 0),
            d(0, 2) / std::f64::consts::SQRT_2,
            d(1, 3) / std::f64::consts::SQRT_2,
        ];
        let side = estimates.iter().sum::<f64>() / 6.0;
        let deviation = estimates.map(|e| e / side - 1.0);
        let worst = deviation.iter().map(|e| e.abs()).fold(0.0, f64::max);
        let misfit = (deviation.iter().map(|e| e * e).sum::<f64>() / 6.0).sqrt();
        (
            Marks {
                centres: c,
                radius_px: four.iter().map(|m| m.1).sum::<f64>() / 4.0,
                side_px: side,
                misfit,
            },
            worst,
        )
    }

    /// Measures the pixel scale over `frames` (each rotation's reference frame of a calibration-target
    /// session), the marks' square having side `mark_spacing_mm`.
    pub fn measure(frames: &[GrayFrame], mark_spacing_mm: f64) -> Result<Scale, String> {
        if !(mark_spacing_mm.is_finite() && mark_spacing_mm > 0.0) {
            return Err(format!(
                "the scale marks' spacing {mark_spacing_mm} mm must be a positive length"
            ));
        }
        if frames.is_empty() {
            return Err("no frames to measure the pixel scale in".into());
        }
        let marks = frames
            .iter()
            .enumerate()
            .map(|(j, f)| find_marks(f).map_err(|e| format!("rotation {j}: {e}")))
            .collect::<Result<Vec<Marks>, String>>()?;
        let side: Vec<f64> = marks.iter().map(|m| m.side_px).collect();
        let n = side.len() as f64;
        let mean = side.iter().sum::<f64>() / n;
        // The standard error of the mean over rotations (0 with one rotation: the misfit then bounds).
        let se = if side.len() > 1 {
            (side.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt() / mean
        } else {
            0.0
        };
        let misfit = marks.iter().map(|m| m.misfit).sum::<f64>() / n;
        let mm_per_px = mark_spacing_mm / mean;
        Ok(Scale {
            mm_per_px,
            uncertainty_mm_per_px: mm_per_px * (2.0 * se + misfit + SIDE_FLOOR_PX / mean),
            mark_spacing_mm,
            side_px: side,
            radius_px: marks.iter().map(|m| m.radius_px).sum::<f64>() / n,
        })
    }
}
#[cfg(feature = "registration")]
pub use detect::{find_marks, measure, Marks, Scale};

#[cfg(all(test, feature = "registration"))]
mod tests {
    use super::*;
    use crate::register::GrayFrame;

    /// A frame of `n` marks of radius `r` px on the corners of a square of side `side` px about
    /// `centre`, turned by `turn_deg`, on a speckle of blobs, anti-aliased by 8 × 8 supersampling.
    fn frame(
        size: u32,
        centre: (f64, f64),
        side: f64,
        r: f64,
        turn_deg: f64,
        n: usize,
    ) -> GrayFrame {
        let (s, c) = turn_deg.to_radians().sin_cos();
        let h = side / 2.0;
        let marks: Vec<(f64, f64)> = [(-h, -h), (h, -h), (h, h), (-h, h)][..n]
            .iter()
            .map(|&(x, y)| (centre.0 + c * x - s * y, centre.1 + s * x + c * y))
            .collect();
        let value = |x: f64, y: f64| -> f64 {
            for m in &marks {
                let d = ((x - m.0).powi(2) + (y - m.1).powi(2)).sqrt();
                if d < 2.0 * r {
                    return if d < r { 0.05 } else { 0.85 };
                }
            }
            // Speckle: value noise on a 4 px lattice, thresholded at half (grains of 2–4 px).
            let hash = |i: i64, j: i64| {
                let mut h = (i.wrapping_mul(0x9E37_79B9) ^ j.wrapping_mul(0x85EB_CA6B)) as u64;
                h ^= h >> 15;
                h = h.wrapping_mul(0x2C1B_3C6D_297A_5E4B);
                h ^= h >> 29;
                (h % 1000) as f64 / 1000.0
            };
            let (u, v) = (x / 4.0, y / 4.0);
            let (i, j) = (u.floor() as i64, v.floor() as i64);
            let (fu, fv) = (u - u.floor(), v - v.floor());
            let k = hash(i, j) * (1.0 - fu) * (1.0 - fv)
                + hash(i + 1, j) * fu * (1.0 - fv)
                + hash(i, j + 1) * (1.0 - fu) * fv
                + hash(i + 1, j + 1) * fu * fv;
            if k > 0.5 {
                0.05
            } else {
                0.85
            }
        };
        let mut data = Vec::new();
        for py in 0..size {
            for px in 0..size {
                let mut acc = 0.0;
                for k in 0..64 {
                    let (sx, sy) = ((k % 8) as f64 + 0.5, (k / 8) as f64 + 0.5);
                    acc += value(px as f64 + sx / 8.0, py as f64 + sy / 8.0);
                }
                data.push((acc / 64.0) as f32 * 1000.0);
            }
        }
        GrayFrame {
            width: size,
            height: size,
            bad: vec![0; data.len()],
            data,
        }
    }

    #[test]
    fn the_marks_square_is_measured_to_a_hundredth_of_a_pixel_at_any_turn() {
        for (turn, centre) in [
            (0.0, (100.3, 98.7)),
            (37.0, (101.6, 99.2)),
            (200.0, (97.1, 102.9)),
        ] {
            let f = frame(200, centre, 110.0, 6.3, turn, 4);
            let m = find_marks(&f).expect("four marks");
            assert!(
                (m.side_px - 110.0).abs() < 0.01,
                "turn {turn}: side {}",
                m.side_px
            );
            assert!((m.radius_px - 6.3).abs() < 0.3, "radius {}", m.radius_px);
            let mx = m.centres.iter().map(|c| c.0).sum::<f64>() / 4.0;
            let my = m.centres.iter().map(|c| c.1).sum::<f64>() / 4.0;
            assert!((mx - centre.0).abs() < 0.01 && (my - centre.1).abs() < 0.01);
        }
    }

    #[test]
    fn the_scale_and_its_bound_come_from_every_rotation() {
        let frames: Vec<GrayFrame> = (0..5)
            .map(|j| frame(180, (90.0, 91.0), 100.0, 5.0, j as f64 * 72.0, 4))
            .collect();
        let s = measure(&frames, 90.0).unwrap();
        assert!((s.mm_per_px - 0.9).abs() < 0.9e-4, "{}", s.mm_per_px);
        assert!(s.uncertainty_mm_per_px > 0.0 && s.uncertainty_mm_per_px < 0.9e-3);
        assert_eq!(s.side_px.len(), 5);
    }

    #[test]
    fn three_marks_or_a_speckle_without_marks_are_refused_by_count() {
        let three = frame(200, (100.0, 100.0), 110.0, 6.0, 10.0, 3);
        let e = find_marks(&three).unwrap_err();
        assert!(
            e.contains("no four of one size that lie on a square"),
            "{e}"
        );
        let none = frame(200, (100.0, 100.0), 110.0, 6.0, 10.0, 0);
        let e = find_marks(&none).unwrap_err();
        assert!(e.contains("no four of one size"), "{e}");
        let e = measure(&[none], 90.0).unwrap_err();
        assert!(e.starts_with("rotation 0: found"), "{e}");
        // Nothing round at all (a black half, a white half): said by count.
        let mut blank = three.clone();
        let w = blank.width as usize;
        for (i, v) in blank.data.iter_mut().enumerate() {
            *v = if i % w < w / 2 { 50.0 } else { 850.0 };
        }
        let e = find_marks(&blank).unwrap_err();
        assert!(e.contains("found 0 scale mark(s)"), "{e}");
    }

    #[test]
    fn a_spacing_that_is_not_a_length_is_refused() {
        let f = frame(200, (100.0, 100.0), 110.0, 6.0, 0.0, 4);
        for bad in [0.0, -90.0, f64::NAN, f64::INFINITY] {
            assert!(measure(std::slice::from_ref(&f), bad)
                .unwrap_err()
                .contains("must be a positive length"));
        }
    }

    #[test]
    fn marks_off_their_square_are_refused() {
        let mut f = frame(200, (100.0, 100.0), 110.0, 6.0, 0.0, 4);
        // Move one mark: paint over it, and paint it 12 px further out.
        let w = f.width as usize;
        let paint = |f: &mut GrayFrame, c: (f64, f64), r: f64, v: f32| {
            for y in 0..f.height as usize {
                for x in 0..w {
                    let d =
                        ((x as f64 + 0.5 - c.0).powi(2) + (y as f64 + 0.5 - c.1).powi(2)).sqrt();
                    if d < r {
                        f.data[y * w + x] = v;
                    }
                }
            }
        };
        paint(&mut f, (155.0, 155.0), 12.0, 850.0);
        paint(&mut f, (167.0, 167.0), 12.0, 850.0);
        paint(&mut f, (167.0, 167.0), 6.0, 50.0);
        let e = find_marks(&f).unwrap_err();
        assert!(
            e.contains("no four of one size that lie on a square"),
            "{e}"
        );
    }

    #[test]
    fn the_drawing_is_the_documented_target() {
        let h = MARK_SPACING_MM / 2.0;
        assert_eq!(mark_at((h, h)), Some(1.0));
        assert_eq!(mark_at((-h + MARK_RADIUS_MM + 1.0, h)), Some(0.0));
        assert_eq!(mark_at((0.0, 0.0)), None);
        assert_eq!(mark_at((h + MARK_CLEAR_RADIUS_MM + 0.1, h)), None);
    }
}
