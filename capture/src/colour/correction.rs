//! Camera colour → linear Rec. 709 (D65): a white balance per LED, then one colour correction for
//! all LEDs — a 3 × 3 matrix, or the root-polynomial of degree 2 of Finlayson, Mackiewicz and Hurlbert
//! ("Color correction using root-polynomial regression", IEEE TIP 24(5), 2015): terms r, g, b, √(rg),
//! √(gb), √(rb), so it scales with exposure as a matrix does. Fitted by least squares to a colour
//! target's patches and assessed by leave-one-out CIEDE2000 (each patch predicted by a fit without it,
//! its white balance included).
//!
//! Values are reflectance factors with the light's cosine included (what the file stores): a sample of
//! patch p under an LED at elevation θ is expected to read reference_p · cos θ.

use super::chart::{references, NEUTRALS, PATCHES};
use super::delta_e::{de2000, lab_from_rec709, Lab};
use super::spectral::Vec3;
use nalgebra::{DMatrix, DVector, SVD};
use serde::{Deserialize, Serialize};

/// How camera colour is mapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum CorrectionModel {
    /// Camera RGB taken as Rec. 709 (what the pipeline did before colour calibration).
    None,
    /// Per-LED channel gains only.
    WhiteBalance,
    /// White balance, then a 3 × 3 matrix.
    #[serde(rename = "matrix-3x3")]
    #[value(name = "matrix-3x3")]
    Matrix3x3,
    /// White balance, then the degree-2 root-polynomial (6 terms).
    #[serde(rename = "root-polynomial-2")]
    #[value(name = "root-polynomial-2")]
    RootPolynomial2,
}

impl CorrectionModel {
    pub const ALL: [CorrectionModel; 4] = [
        CorrectionModel::None,
        CorrectionModel::WhiteBalance,
        CorrectionModel::Matrix3x3,
        CorrectionModel::RootPolynomial2,
    ];

    pub fn name(self) -> &'static str {
        match self {
            CorrectionModel::None => "none",
            CorrectionModel::WhiteBalance => "white-balance",
            CorrectionModel::Matrix3x3 => "matrix-3x3",
            CorrectionModel::RootPolynomial2 => "root-polynomial-2",
        }
    }

    /// The regression's terms of a white-balanced colour.
    pub fn terms(self, c: Vec3) -> Vec<f64> {
        let root = |a: f64, b: f64| (a * b).max(0.0).sqrt();
        match self {
            CorrectionModel::None | CorrectionModel::WhiteBalance | CorrectionModel::Matrix3x3 => {
                c.to_vec()
            }
            CorrectionModel::RootPolynomial2 => vec![
                c[0],
                c[1],
                c[2],
                root(c[0], c[1]),
                root(c[1], c[2]),
                root(c[0], c[2]),
            ],
        }
    }

    pub fn term_names(self) -> Vec<String> {
        let names: &[&str] = match self {
            CorrectionModel::RootPolynomial2 => {
                &["r", "g", "b", "sqrt(r*g)", "sqrt(g*b)", "sqrt(r*b)"]
            }
            _ => &["r", "g", "b"],
        };
        names.iter().map(|s| s.to_string()).collect()
    }
}

/// One LED's white balance: camera channel gains (applied first).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LedWhiteBalance {
    /// The LED's index on the arc.
    pub led: u32,
    /// Its elevation from the zenith, degrees.
    pub theta_deg: f64,
    pub gains: [f64; 3],
}

/// A fitted colour correction, as calibration.json and the file's metadata store it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColourCorrection {
    pub model: CorrectionModel,
    /// The regression terms, in the order of each matrix row.
    pub terms: Vec<String>,
    /// Output channel k (Rec. 709 r, g, b) = Σᵢ matrix[k][i] · termᵢ(white-balanced camera colour).
    pub matrix: Vec<Vec<f64>>,
    pub white_balance: Vec<LedWhiteBalance>,
    /// The colour space of the output: linear Rec. 709 / sRGB primaries.
    pub primaries: String,
    /// The illuminant the reference colours are for, and its white point (CIE 1931 xy).
    pub illuminant: String,
    pub white_point_xy: [f64; 2],
}

impl ColourCorrection {
    /// Which white balance serves the LED `led` at `theta_deg`.
    pub fn led_slot(&self, led: u32, theta_deg: f64) -> Option<usize> {
        self.white_balance
            .iter()
            .position(|w| w.led == led && (w.theta_deg - theta_deg).abs() < 0.01)
    }

    /// The corrected colour of camera colour `c` under the LED of white-balance slot `slot`.
    pub fn apply(&self, slot: usize, c: Vec3) -> Vec3 {
        let g = self.white_balance[slot].gains;
        let wb = [c[0] * g[0], c[1] * g[1], c[2] * g[2]];
        if matches!(
            self.model,
            CorrectionModel::None | CorrectionModel::WhiteBalance
        ) {
            return wb;
        }
        let t = self.model.terms(wb);
        [0, 1, 2].map(|k| self.matrix[k].iter().zip(&t).map(|(m, x)| m * x).sum())
    }

    /// Checks a correction read from a file: finite numbers, a matrix of the model's shape.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.model.term_names().len();
        let shaped = match self.model {
            CorrectionModel::None | CorrectionModel::WhiteBalance => true,
            _ => self.matrix.len() == 3 && self.matrix.iter().all(|r| r.len() == n),
        };
        if !shaped {
            return Err(format!(
                "the {} correction needs a 3 × {n} matrix",
                self.model.name()
            ));
        }
        if self.white_balance.is_empty() {
            return Err("the colour correction has no white balance for any LED".into());
        }
        let finite = self.matrix.iter().flatten().all(|v| v.is_finite())
            && self.white_balance.iter().all(|w| {
                w.theta_deg.is_finite() && w.gains.iter().all(|g| g.is_finite() && *g > 0.0)
            });
        if !finite {
            return Err(
                "the colour correction's matrix and gains must be finite (gains positive)".into(),
            );
        }
        Ok(())
    }
}

/// One measurement of the target: patch `patch` under LED slot `led` (index into the LED list), its
/// texels' camera colours (reflectance units, cosine included; every turn) and their mean, and the
/// LED's cos θ.
///
/// The correction is fitted to the mean of its terms over the texels, not to the terms of the mean:
/// `abtf process` corrects every texel, and a root-polynomial's terms of a noisy dark channel are
/// not linear in it.
#[derive(Clone, Debug)]
pub struct Sample {
    pub led: usize,
    pub patch: usize,
    pub measured: Vec3,
    pub texels: Vec<Vec3>,
    pub cos: f64,
}

impl Sample {
    pub fn new(led: usize, patch: usize, texels: Vec<Vec3>, cos: f64) -> Sample {
        let n = texels.len().max(1) as f64;
        let measured = [0, 1, 2].map(|k| texels.iter().map(|t| t[k]).sum::<f64>() / n);
        Sample {
            led,
            patch,
            measured,
            texels,
            cos,
        }
    }
}

fn expected(s: &Sample) -> Vec3 {
    references()[s.patch].0.map(|c| c * s.cos)
}

/// Iterations the SVD may take before the fit is called singular (a handful per singular value
/// converge; this bounds what a pathological input could cost).
const SVD_MAX_ITERATIONS: usize = 1000;

/// Least squares `x` minimising |a x − b|² (`rows`: the rows of a) by nalgebra's SVD of `a` itself,
/// not of the normal equations (whose condition number is the square of a's). `None` when a is
/// rank-deficient — fewer rows than unknowns, or a singular value at or below LAPACK's rank
/// tolerance max(rows, unknowns) · ε · σ_max — or when an entry or the solution is not finite.
fn least_squares(rows: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    let m = rows.first()?.len();
    if rows.len() != b.len()
        || rows
            .iter()
            .any(|r| r.len() != m || !r.iter().all(|v| v.is_finite()))
        || !b.iter().all(|v| v.is_finite())
    {
        return None;
    }
    let a = DMatrix::from_fn(rows.len(), m, |i, j| rows[i][j]);
    let svd = SVD::try_new_unordered(a, true, true, f64::EPSILON, SVD_MAX_ITERATIONS)?;
    let largest = svd.singular_values.max();
    let tolerance = rows.len().max(m) as f64 * f64::EPSILON * largest;
    if svd.rank(tolerance) < m {
        return None;
    }
    let x = svd.solve(&DVector::from_column_slice(b), tolerance).ok()?;
    x.iter()
        .all(|v| v.is_finite())
        .then(|| x.iter().copied().collect())
}

/// Fits `model` to the samples not of patch `exclude`, for `leds` (arc index, θ) in slot order.
pub fn fit(
    samples: &[Sample],
    leds: &[(u32, f64)],
    model: CorrectionModel,
    exclude: Option<usize>,
) -> Result<ColourCorrection, String> {
    let used: Vec<&Sample> = samples
        .iter()
        .filter(|s| Some(s.patch) != exclude)
        .collect();
    let white_balance = leds
        .iter()
        .enumerate()
        .map(|(slot, &(led, theta_deg))| {
            let gains = if model == CorrectionModel::None {
                [1.0; 3]
            } else {
                let neutral: Vec<&&Sample> = used
                    .iter()
                    .filter(|s| s.led == slot && NEUTRALS.contains(&s.patch))
                    .collect();
                // Per channel, the gain g minimising Σ (g · measured − expected)² over the neutrals.
                let g = [0, 1, 2].map(|k| {
                    let num: f64 = neutral.iter().map(|s| s.measured[k] * expected(s)[k]).sum();
                    let den: f64 = neutral.iter().map(|s| s.measured[k] * s.measured[k]).sum();
                    num / den
                });
                if !g.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(format!(
                        "LED {led} (θ {theta_deg}°): the neutral patches give no white balance (are \
                         they dark, or missing?)"
                    ));
                }
                g
            };
            Ok(LedWhiteBalance {
                led,
                theta_deg,
                gains,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    // The mean over a sample's texels of the terms of their white-balanced colours.
    let n_terms = model.terms([0.0; 3]).len();
    let terms = |s: &Sample| {
        let g = white_balance[s.led].gains;
        let mut sum = vec![0.0; n_terms];
        for t in &s.texels {
            for (a, b) in sum
                .iter_mut()
                .zip(model.terms([0, 1, 2].map(|k| t[k] * g[k])))
            {
                *a += b;
            }
        }
        let n = s.texels.len().max(1) as f64;
        sum.into_iter().map(|v| v / n).collect::<Vec<f64>>()
    };
    let matrix = match model {
        CorrectionModel::None | CorrectionModel::WhiteBalance => Vec::new(),
        _ => {
            let rows: Vec<Vec<f64>> = used.iter().map(|s| terms(s)).collect();
            (0..3)
                .map(|k| {
                    let b: Vec<f64> = used.iter().map(|s| expected(s)[k]).collect();
                    least_squares(&rows, &b).ok_or_else(|| {
                        format!(
                            "the {} fit is singular: the patches' colours do not span the camera's",
                            model.name()
                        )
                    })
                })
                .collect::<Result<Vec<_>, String>>()?
        }
    };
    Ok(ColourCorrection {
        model,
        terms: model.term_names(),
        matrix,
        white_balance,
        primaries: "ITU-R BT.709 (linear)".into(),
        illuminant: "CIE D65".into(),
        white_point_xy: [0.3127, 0.3290],
    })
}

/// The corrected colour of patch `patch` at normal incidence: each LED's corrected texels (as
/// `abtf process` corrects them) averaged, ÷ its cos θ, averaged over the LEDs.
pub fn corrected_patch(c: &ColourCorrection, samples: &[Sample], patch: usize) -> Vec3 {
    let of: Vec<Vec3> = samples
        .iter()
        .filter(|s| s.patch == patch)
        .map(|s| {
            let n = s.texels.len().max(1) as f64;
            let sum = s.texels.iter().fold([0.0; 3], |acc, t| {
                let v = c.apply(s.led, *t);
                [acc[0] + v[0], acc[1] + v[1], acc[2] + v[2]]
            });
            sum.map(|v| v / n / s.cos)
        })
        .collect();
    let n = of.len().max(1) as f64;
    [0, 1, 2].map(|k| of.iter().map(|v| v[k]).sum::<f64>() / n)
}

/// The chart as read without noise, at normal incidence of the camera, by each of `cameras` (one LED
/// slot each, at elevations `thetas_deg`): what `abtf calibrate` measures of a perfect capture. Ranks
/// sensors and lights (the report's table, the tests) apart from the rest of the chain.
pub fn ideal_samples(
    cameras: &[super::spectral::SpectralCamera],
    thetas_deg: &[f64],
) -> (Vec<Sample>, Vec<(u32, f64)>) {
    let mut out = Vec::new();
    for (slot, (cam, &theta)) in cameras.iter().zip(thetas_deg).enumerate() {
        let cos = theta.to_radians().cos();
        for (p, rgb) in cam.patches.iter().enumerate() {
            out.push(Sample::new(slot, p, vec![rgb.map(|v| v * cos)], cos));
        }
    }
    let leds = thetas_deg
        .iter()
        .enumerate()
        .map(|(i, &t)| (i as u32, t))
        .collect();
    (out, leds)
}

/// ΔE₀₀ statistics over the patches.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stats {
    pub mean_de2000: f64,
    pub max_de2000: f64,
}

impl Stats {
    pub fn of(des: &[f64]) -> Stats {
        Stats {
            mean_de2000: des.iter().sum::<f64>() / des.len().max(1) as f64,
            max_de2000: des.iter().copied().fold(0.0, f64::max),
        }
    }
}

/// One patch's result: its reference, its leave-one-out corrected colour and their difference.
#[derive(Clone, Debug, Serialize)]
pub struct PatchResult {
    pub name: String,
    pub reference_lab: Lab,
    pub measured_lab: Lab,
    pub de2000: f64,
    pub fitted_de2000: f64,
}

/// A model's fit on all patches and its leave-one-out assessment.
#[derive(Clone, Debug, Serialize)]
pub struct Assessment {
    pub model: CorrectionModel,
    pub fitted: Stats,
    pub leave_one_out: Stats,
    pub patches: Vec<PatchResult>,
    #[serde(skip)]
    pub correction: ColourCorrection,
}

/// Fits `model` on every patch and once per patch without it.
pub fn assess(
    samples: &[Sample],
    leds: &[(u32, f64)],
    model: CorrectionModel,
) -> Result<Assessment, String> {
    let all = fit(samples, leds, model, None)?;
    let names = super::chart::names();
    let mut patches = Vec::with_capacity(PATCHES);
    for (p, name) in names.iter().enumerate().take(PATCHES) {
        let held_out = fit(samples, leds, model, Some(p))?;
        let reference_lab = references()[p].1;
        let measured_lab = lab_from_rec709(corrected_patch(&held_out, samples, p));
        let fitted_lab = lab_from_rec709(corrected_patch(&all, samples, p));
        patches.push(PatchResult {
            name: name.clone(),
            reference_lab,
            measured_lab,
            de2000: de2000(reference_lab, measured_lab),
            fitted_de2000: de2000(reference_lab, fitted_lab),
        });
    }
    let loo: Vec<f64> = patches.iter().map(|p| p.de2000).collect();
    let fitted: Vec<f64> = patches.iter().map(|p| p.fitted_de2000).collect();
    Ok(Assessment {
        model,
        fitted: Stats::of(&fitted),
        leave_one_out: Stats::of(&loo),
        patches,
        correction: all,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colour::spectral::{white_led, Sensor, SpectralCamera};

    /// The chart read by the default sensor under two LEDs (no noise): what calibrate measures.
    fn samples(tilts: &[f64], thetas: &[f64]) -> (Vec<Sample>, Vec<(u32, f64)>) {
        let cams: Vec<SpectralCamera> = tilts
            .iter()
            .map(|&t| SpectralCamera::new(Sensor::default(), &white_led(t)))
            .collect();
        ideal_samples(&cams, thetas)
    }

    #[test]
    fn the_held_out_error_is_the_sensors_the_default_one_meets_the_bound_and_the_d5100_does_not() {
        // Noiseless, the rig's nominal LED and one a little bluer: what the spectra allow.
        let floor = |name: &str| {
            let sensor = Sensor::from_name(name).unwrap();
            let cams = [0.0, 0.05].map(|t| SpectralCamera::new(sensor, &white_led(t)));
            let (s, leds) = ideal_samples(&cams, &[20.0, 60.0]);
            assess(&s, &leds, CorrectionModel::RootPolynomial2)
                .unwrap()
                .leave_one_out
        };
        let canon = floor("canon-eos-5d-mark-ii");
        assert!(
            canon.mean_de2000 <= 0.85 && canon.max_de2000 <= 2.5,
            "{canon:?}"
        );
        // The D5100's sensitivities (NPL) leave about 1.2 mean, 3.7 max (cyan) however it is fitted.
        let nikon = floor("nikon-d5100");
        assert!(
            (1.1..1.35).contains(&nikon.mean_de2000) && (3.4..4.1).contains(&nikon.max_de2000),
            "{nikon:?}"
        );
    }

    #[test]
    fn a_camera_that_is_a_matrix_away_from_rec709_is_corrected_exactly() {
        // Samples made by a known matrix from the references: every model with a matrix recovers them.
        let m = [[0.8, 0.15, 0.05], [0.1, 0.7, 0.2], [0.02, 0.1, 0.9]];
        let inv = crate::colour::spectral::invert3(&m).unwrap();
        let mut s = Vec::new();
        for p in 0..PATCHES {
            s.push(Sample::new(
                0,
                p,
                vec![crate::colour::spectral::mul(&inv, references()[p].0)],
                1.0,
            ));
        }
        let a = assess(&s, &[(0, 0.0)], CorrectionModel::Matrix3x3).unwrap();
        assert!(a.leave_one_out.max_de2000 < 1e-4, "{:?}", a.leave_one_out);
    }

    #[test]
    fn correction_beats_white_balance_which_beats_nothing_and_the_white_balance_is_per_led() {
        let (s, leds) = samples(&[0.0, 0.05], &[20.0, 60.0]);
        let r: Vec<Assessment> = CorrectionModel::ALL
            .iter()
            .map(|&m| assess(&s, &leds, m).unwrap())
            .collect();
        let loo = |i: usize| r[i].leave_one_out.mean_de2000;
        assert!(
            loo(0) > 2.0 * loo(1) && loo(1) > 3.0 * loo(2) && loo(2) >= loo(3) * 0.9,
            "{:?}",
            r.iter().map(|a| a.leave_one_out).collect::<Vec<_>>()
        );
        let wb = &r[3].correction.white_balance;
        assert_ne!(
            wb[0].gains, wb[1].gains,
            "two LEDs of different colour, two white balances"
        );
        // Fitted is never worse than held out.
        for a in &r[1..] {
            assert!(a.fitted.mean_de2000 <= a.leave_one_out.mean_de2000 + 1e-9);
        }
    }

    #[test]
    fn least_squares_solves_a_full_rank_system_and_refuses_a_rank_deficient_one() {
        // Overdetermined and consistent: the exact solution.
        let rows = vec![
            vec![1.0, 0.0, 2.0],
            vec![0.0, 1.0, -1.0],
            vec![1.0, 1.0, 0.0],
            vec![3.0, -2.0, 1.0],
        ];
        let x = [0.5, -2.0, 1.5];
        let b: Vec<f64> = rows
            .iter()
            .map(|r| r.iter().zip(x).map(|(a, x)| a * x).sum())
            .collect();
        let got = least_squares(&rows, &b).unwrap();
        for (g, w) in got.iter().zip(x) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        // A column that is the sum of two others, a zero column, fewer rows than unknowns, a NaN.
        let dependent: Vec<Vec<f64>> = rows.iter().map(|r| vec![r[0], r[1], r[0] + r[1]]).collect();
        assert_eq!(least_squares(&dependent, &b), None);
        let zero: Vec<Vec<f64>> = rows.iter().map(|r| vec![r[0], 0.0, r[2]]).collect();
        assert_eq!(least_squares(&zero, &b), None);
        assert_eq!(least_squares(&rows[..2], &b[..2]), None);
        let mut nan = rows.clone();
        nan[1][2] = f64::NAN;
        assert_eq!(least_squares(&nan, &b), None);
    }

    #[test]
    fn dark_neutrals_give_a_clear_error_not_a_nan() {
        let (mut s, leds) = samples(&[0.0], &[30.0]);
        for x in s.iter_mut().filter(|x| NEUTRALS.contains(&x.patch)) {
            *x = Sample::new(x.led, x.patch, vec![[0.0; 3]], x.cos);
        }
        let e = fit(&s, &leds, CorrectionModel::Matrix3x3, None).unwrap_err();
        assert!(e.contains("neutral"), "{e}");
    }
}
