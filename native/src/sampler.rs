//! Sampling within one layer: bilinear in (u, v), texel centres at (i + 0.5) / size, repeat addressing
//! (materials tile), u = 0 at the image's left edge, v = 0 at its bottom edge (Unity's convention).
//! Texels are decoded to linear before filtering, as a GPU does for sRGB images.

use crate::texel::TexelFormat;

/// A decoded-on-demand view of one layer's mip-0 texels.
#[derive(Clone, Copy)]
pub struct LayerView<'a> {
    pub texels: &'a [u8],
    pub format: TexelFormat,
    pub width: u32,
    pub height: u32,
}

impl LayerView<'_> {
    /// Linear RGBA at (u, v); `u` and `v` must be finite (any value: they wrap).
    pub fn sample(&self, u: f32, v: f32) -> [f32; 4] {
        let (x0, x1, fx) = wrap_axis(u, self.width);
        let (y0, y1, fy) = wrap_axis(v, self.height);
        let t = |x: usize, y: usize| {
            let at = (y * self.width as usize + x) * self.format.bytes_per_texel();
            self.format.decode(self.texels, at)
        };
        let (a, b, c, d) = (t(x0, y0), t(x1, y0), t(x0, y1), t(x1, y1));
        let mut out = [0.0f32; 4];
        for i in 0..4 {
            let bottom = a[i] + (b[i] - a[i]) * fx;
            let top = c[i] + (d[i] - c[i]) * fx;
            out[i] = bottom + (top - bottom) * fy;
        }
        out
    }
}

/// The two texel indices around coordinate `c` on an axis of `n` texels (wrapping) and the weight of
/// the second: the sampler's addressing, for callers that filter their own per-texel data.
pub fn wrap_axis(c: f32, n: u32) -> (usize, usize, f32) {
    let x = c as f64 * n as f64 - 0.5;
    let fl = x.floor();
    let frac = (x - fl) as f32;
    let i0 = (fl.rem_euclid(n as f64)) as usize % n as usize;
    let i1 = (i0 + 1) % n as usize;
    (i0, i1, frac)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texel_centres_are_exact_and_edges_wrap() {
        // 2×1 image: left texel 0.0, right texel 1.0 (linear).
        let texels = [0u8, 0, 0, 255, 255, 255, 255, 255];
        let view = LayerView {
            texels: &texels,
            format: TexelFormat::Rgba8Unorm,
            width: 2,
            height: 1,
        };
        assert_eq!(view.sample(0.25, 0.5)[0], 0.0);
        assert_eq!(view.sample(0.75, 0.5)[0], 1.0);
        assert_eq!(view.sample(0.5, 0.5)[0], 0.5);
        // u = 0 lies between the right texel (wrapped) and the left one.
        assert_eq!(view.sample(0.0, 0.5)[0], 0.5);
        assert_eq!(view.sample(1.25, 7.5)[0], 0.0);
        assert_eq!(view.sample(-0.25, 0.5)[0], 1.0);
    }
}
