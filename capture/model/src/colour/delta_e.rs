//! CIELAB and the CIEDE2000 colour difference (CIE 142-2001), the latter from the palette crate
//! (`Ciede2000` on `Lab<D65, f64>`); the tests hold it to Sharma, Wu and Dalal's (2005) 34 test pairs to
//! 1e-4 and to the formula written out after that paper (kept in the tests as the cross-check).

use super::spectral::{xyz_from_rec709, Vec3, REC709_TO_XYZ};

/// CIELAB L*, a*, b*.
pub type Lab = [f64; 3];

/// The D65 white of linear Rec. 709 (its (1, 1, 1)) in XYZ: the reference white of every Lab here.
pub fn d65_white() -> Vec3 {
    [0, 1, 2].map(|r| REC709_TO_XYZ[r].iter().sum())
}

/// CIELAB of XYZ relative to the white `white` (CIE 015).
pub fn lab_from_xyz(xyz: Vec3, white: Vec3) -> Lab {
    let f = |t: f64| {
        let d: f64 = 6.0 / 29.0;
        if t > d * d * d {
            t.cbrt()
        } else {
            t / (3.0 * d * d) + 4.0 / 29.0
        }
    };
    let [fx, fy, fz] = [0, 1, 2].map(|k| f(xyz[k] / white[k]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// CIELAB (D65) of a linear Rec. 709 colour.
pub fn lab_from_rec709(c: Vec3) -> Lab {
    lab_from_xyz(xyz_from_rec709(c), d65_white())
}

/// ΔE₀₀ between two CIELAB colours, with the parametric factors kL = kC = kH = 1 (palette's
/// `Ciede2000`; the white point does not enter the formula).
pub fn de2000(lab1: Lab, lab2: Lab) -> f64 {
    use palette::color_difference::Ciede2000;
    let p = |l: Lab| palette::Lab::<palette::white_point::D65, f64>::new(l[0], l[1], l[2]);
    p(lab1).difference(p(lab2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formula written out after Sharma, Wu and Dalal (2005), what `de2000` was before palette.
    fn de2000_written_out(lab1: Lab, lab2: Lab) -> f64 {
        use std::f64::consts::PI;
        let deg = |r: f64| r * 180.0 / PI;
        let rad = |d: f64| d * PI / 180.0;
        let [l1, a1, b1] = lab1;
        let [l2, a2, b2] = lab2;
        let c_bar = ((a1 * a1 + b1 * b1).sqrt() + (a2 * a2 + b2 * b2).sqrt()) / 2.0;
        let c7 = c_bar.powi(7);
        let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
        let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
        let (c1p, c2p) = ((a1p * a1p + b1 * b1).sqrt(), (a2p * a2p + b2 * b2).sqrt());
        let hue = |b: f64, a: f64| {
            if b == 0.0 && a == 0.0 {
                0.0
            } else {
                let h = deg(b.atan2(a));
                if h < 0.0 {
                    h + 360.0
                } else {
                    h
                }
            }
        };
        let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
        let dl = l2 - l1;
        let dc = c2p - c1p;
        let dh = if c1p * c2p == 0.0 {
            0.0
        } else if (h2p - h1p).abs() <= 180.0 {
            h2p - h1p
        } else if h2p - h1p > 180.0 {
            h2p - h1p - 360.0
        } else {
            h2p - h1p + 360.0
        };
        let dhh = 2.0 * (c1p * c2p).sqrt() * rad(dh / 2.0).sin();
        let l_bar = (l1 + l2) / 2.0;
        let cp_bar = (c1p + c2p) / 2.0;
        let hp_bar = if c1p * c2p == 0.0 {
            h1p + h2p
        } else if (h1p - h2p).abs() <= 180.0 {
            (h1p + h2p) / 2.0
        } else if h1p + h2p < 360.0 {
            (h1p + h2p + 360.0) / 2.0
        } else {
            (h1p + h2p - 360.0) / 2.0
        };
        let t = 1.0 - 0.17 * rad(hp_bar - 30.0).cos()
            + 0.24 * rad(2.0 * hp_bar).cos()
            + 0.32 * rad(3.0 * hp_bar + 6.0).cos()
            - 0.20 * rad(4.0 * hp_bar - 63.0).cos();
        let d_theta = 30.0 * (-((hp_bar - 275.0) / 25.0).powi(2)).exp();
        let cp7 = cp_bar.powi(7);
        let rc = 2.0 * (cp7 / (cp7 + 25f64.powi(7))).sqrt();
        let l50 = (l_bar - 50.0).powi(2);
        let sl = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
        let sc = 1.0 + 0.045 * cp_bar;
        let sh = 1.0 + 0.015 * cp_bar * t;
        let rt = -rad(2.0 * d_theta).sin() * rc;
        let (x, y, z) = (dl / sl, dc / sc, dhh / sh);
        (x * x + y * y + z * z + rt * y * z).sqrt()
    }

    /// Sharma, Wu and Dalal (2005), Table 1: every pair to 1e-4, both ways round.
    #[test]
    fn de2000_agrees_with_the_34_test_pairs_of_sharma_wu_and_dalal() {
        let text = include_str!("../../data/colour/sharma2005_ciede2000.txt");
        let mut n = 0;
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            let (a, b) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
            for (p, q) in [(a, b), (b, a)] {
                let got = de2000(p, q);
                assert!((got - v[6]).abs() < 1e-4, "pair {n}: {got} ≠ {}", v[6]);
                let ours = de2000_written_out(p, q);
                assert!(
                    (got - ours).abs() < 1e-9,
                    "pair {n}: palette {got}, written out {ours}"
                );
            }
            n += 1;
        }
        assert_eq!(n, 34);
    }

    /// Palette and the written-out formula agree off the table too: seeded pairs over the whole gamut and
    /// near-neutral pairs (the hue's discontinuity).
    #[test]
    fn de2000_agrees_with_the_written_out_formula_on_seeded_pairs() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0f64;
        for i in 0..20_000 {
            let scale = if i % 4 == 0 { 0.5 } else { 120.0 };
            let a = [
                100.0 * next(),
                scale * (next() - 0.5),
                scale * (next() - 0.5),
            ];
            let b = [
                100.0 * next(),
                scale * (next() - 0.5),
                scale * (next() - 0.5),
            ];
            worst = worst.max((de2000(a, b) - de2000_written_out(a, b)).abs());
        }
        // Measured: 1.4e-4 at worst (20 000 pairs), where the mean hue h̄' jumps by 180° (|h₁' − h₂'|
        // at 180°, Sharma et al. § 3's discontinuity), which the two place on either side in float; a
        // ΔE₀₀ of 1e-4 is far below anything visible or reported (2 decimals).
        assert!(worst < 5e-4, "{worst}");
    }

    #[test]
    fn lab_of_white_and_grey() {
        let w = lab_from_rec709([1.0; 3]);
        assert!((w[0] - 100.0).abs() < 1e-9 && w[1].abs() < 1e-9 && w[2].abs() < 1e-9);
        // 18% grey: L* 49.5.
        let g = lab_from_rec709([0.18; 3]);
        assert!((g[0] - 49.496).abs() < 1e-2, "{g:?}");
        assert_eq!(de2000(g, g), 0.0);
    }
}
