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

/// Linear Rec. 709 RGB → CIELAB (D65 white at Y = 1). Negative inputs count as 0.
pub fn lab(rgb: [f64; 3]) -> [f64; 3] {
    let [r, g, b] = rgb.map(|c| c.max(0.0));
    let x = 0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b;
    let y = 0.212_672_9 * r + 0.715_152_2 * g + 0.072_175_0 * b;
    let z = 0.019_333_9 * r + 0.119_192 * g + 0.950_304_1 * b;
    let f = |t: f64| {
        if t > (6.0f64 / 29.0).powi(3) {
            t.cbrt()
        } else {
            t / (3.0 * (6.0f64 / 29.0).powi(2)) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(x / 0.950_47), f(y), f(z / 1.088_83));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// CIEDE2000 colour difference (Sharma, Wu, Dalal 2005), kL = kC = kH = 1, of two CIELAB colours
/// (palette's implementation).
pub fn delta_e2000(a: [f64; 3], b: [f64; 3]) -> f64 {
    use palette::color_difference::Ciede2000;
    type Lab = palette::Lab<palette::white_point::D65, f64>;
    Lab::new(a[0], a[1], a[2]).difference(Lab::new(b[0], b[1], b[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sharma, Wu and Dalal's 34 test pairs (L*, a*, b* of both colours, ΔE00 to 4 decimals).
    const SHARMA: [([f64; 3], [f64; 3], f64); 34] = [
        ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
        ([50.0, 3.1571, -77.2803], [50.0, 0.0, -82.7485], 2.8615),
        ([50.0, 2.8361, -74.0200], [50.0, 0.0, -82.7485], 3.4412),
        ([50.0, -1.3802, -84.2814], [50.0, 0.0, -82.7485], 1.0000),
        ([50.0, -1.1848, -84.8006], [50.0, 0.0, -82.7485], 1.0000),
        ([50.0, -0.9009, -85.5211], [50.0, 0.0, -82.7485], 1.0000),
        ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
        ([50.0, -1.0, 2.0], [50.0, 0.0, 0.0], 2.3669),
        ([50.0, 2.49, -0.001], [50.0, -2.49, 0.0009], 7.1792),
        ([50.0, 2.49, -0.001], [50.0, -2.49, 0.0010], 7.1792),
        ([50.0, 2.49, -0.001], [50.0, -2.49, 0.0011], 7.2195),
        ([50.0, 2.49, -0.001], [50.0, -2.49, 0.0012], 7.2195),
        ([50.0, -0.001, 2.49], [50.0, 0.0009, -2.49], 4.8045),
        ([50.0, -0.001, 2.49], [50.0, 0.0010, -2.49], 4.8045),
        ([50.0, -0.001, 2.49], [50.0, 0.0011, -2.49], 4.7461),
        ([50.0, 2.5, 0.0], [50.0, 0.0, -2.5], 4.3065),
        ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
        ([50.0, 2.5, 0.0], [61.0, -5.0, 29.0], 22.8977),
        ([50.0, 2.5, 0.0], [56.0, -27.0, -3.0], 31.9030),
        ([50.0, 2.5, 0.0], [58.0, 24.0, 15.0], 19.4535),
        ([50.0, 2.5, 0.0], [50.0, 3.1736, 0.5854], 1.0000),
        ([50.0, 2.5, 0.0], [50.0, 3.2972, 0.0], 1.0000),
        ([50.0, 2.5, 0.0], [50.0, 1.8634, 0.5757], 1.0000),
        ([50.0, 2.5, 0.0], [50.0, 3.2592, 0.3350], 1.0000),
        (
            [60.2574, -34.0099, 36.2677],
            [60.4626, -34.1751, 39.4387],
            1.2644,
        ),
        (
            [63.0109, -31.0961, -5.8663],
            [62.8187, -29.7946, -4.0864],
            1.2630,
        ),
        (
            [61.2901, 3.7196, -5.3901],
            [61.4292, 2.2480, -4.9620],
            1.8731,
        ),
        (
            [35.0831, -44.1164, 3.7933],
            [35.0232, -40.0716, 1.5901],
            1.8645,
        ),
        (
            [22.7233, 20.0904, -46.6940],
            [23.0331, 14.9730, -42.5619],
            2.0373,
        ),
        (
            [36.4612, 47.8580, 18.3852],
            [36.2715, 50.5065, 21.2231],
            1.4146,
        ),
        (
            [90.8027, -2.0831, 1.4410],
            [91.1528, -1.6435, 0.0447],
            1.4441,
        ),
        (
            [90.9257, -0.5406, -0.9208],
            [88.6381, -0.8985, -0.7239],
            1.5381,
        ),
        (
            [6.7747, -0.2908, -2.4247],
            [5.8714, -0.0985, -2.2286],
            0.6377,
        ),
        (
            [2.0776, 0.0795, -1.1350],
            [0.9033, -0.0636, -0.5514],
            0.9082,
        ),
    ];

    #[test]
    fn ciede2000_matches_all_34_of_sharmas_test_pairs_both_ways() {
        for (i, (a, b, want)) in SHARMA.iter().enumerate() {
            for (x, y) in [(a, b), (b, a)] {
                let d = delta_e2000(*x, *y);
                assert!((d - want).abs() < 1e-4, "pair {}: {d} ≠ {want}", i + 1);
            }
        }
    }
}
