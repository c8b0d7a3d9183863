//! Errors against ground truth (PSNR, max abs, CIEDE2000) and the held-out directions they are taken at.

use abtf_testkit::Rng;

/// A held-out query: a light direction uniform over the upper hemisphere (solid angle) and a texel.
#[derive(Clone, Copy, Debug)]
pub struct Query {
    pub light: [f64; 3],
    pub x: u32,
    pub y: u32,
}

/// `directions` random lights, each at `per_direction` random texels of a `size × size` image.
pub fn queries(seed: u64, directions: usize, per_direction: usize, size: u32) -> Vec<Query> {
    let mut rng = Rng::new(seed);
    let mut v = Vec::with_capacity(directions * per_direction);
    for _ in 0..directions {
        let z = rng.unit().max(1e-6);
        let a = rng.unit() * std::f64::consts::TAU;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let light = [r * a.cos(), r * a.sin(), z];
        for _ in 0..per_direction {
            v.push(Query {
                light,
                x: rng.below(size as u64) as u32,
                y: rng.below(size as u64) as u32,
            });
        }
    }
    v
}

/// Accumulated error of estimates against truth (linear RGB, peak 1 for PSNR).
#[derive(Clone, Debug, Default)]
pub struct ErrorStats {
    n: u64,
    sq: f64,
    max_abs: f64,
    de: f64,
}

impl ErrorStats {
    pub fn add(&mut self, truth: [f64; 3], estimate: [f32; 3]) {
        for c in 0..3 {
            let d = estimate[c] as f64 - truth[c];
            self.sq += d * d;
            self.max_abs = self.max_abs.max(d.abs());
        }
        self.de += delta_e2000(lab(truth), lab(estimate.map(f64::from)));
        self.n += 1;
    }
    /// PSNR in dB with peak 1 (a white diffuser), MSE over every sample and channel.
    pub fn psnr(&self) -> f64 {
        let mse = self.sq / (3 * self.n.max(1)) as f64;
        if mse <= 0.0 {
            f64::INFINITY
        } else {
            10.0 * (1.0 / mse).log10()
        }
    }
    pub fn max_abs(&self) -> f64 {
        self.max_abs
    }
    /// Mean CIEDE2000 over samples (colours in CIELAB with white = reflectance factor 1).
    pub fn mean_delta_e(&self) -> f64 {
        self.de / self.n.max(1) as f64
    }
}

/// Linear Rec. 709 RGB → CIELAB (D65 white at Y = 1). Negative inputs count as 0. The one definition
/// is abtf_capture::colour::delta_e (its tests check Sharma, Wu and Dalal's 34 pairs).
pub fn lab(rgb: [f64; 3]) -> [f64; 3] {
    abtf_capture::colour::delta_e::lab_from_rec709(rgb.map(|c| c.max(0.0)))
}

/// CIEDE2000 colour difference (Sharma, Wu, Dalal 2005), kL = kC = kH = 1, of two CIELAB colours.
pub fn delta_e2000(a: [f64; 3], b: [f64; 3]) -> f64 {
    abtf_capture::colour::delta_e::de2000(a, b)
}
