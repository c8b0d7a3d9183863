//! A linear RGBA float image, the in-memory form layers take before encoding.

/// Linear RGBA (radiance ratios, cos θ included for captured data), rows stored bottom row first so that
/// texel (x, y) sits at u = (x + 0.5) / width, v = (y + 0.5) / height — Unity's convention.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    pub width: u32,
    pub height: u32,
    /// `width * height` texels, row-major, bottom row first.
    pub texels: Vec<[f32; 4]>,
}

impl LinearImage {
    /// An image filled with one colour.
    pub fn filled(width: u32, height: u32, rgba: [f32; 4]) -> Self {
        LinearImage {
            width,
            height,
            texels: vec![rgba; width as usize * height as usize],
        }
    }

    /// The texel at column `x`, row `y` (row 0 is the bottom row).
    pub fn get(&self, x: u32, y: u32) -> [f32; 4] {
        self.texels[y as usize * self.width as usize + x as usize]
    }

    /// The next level of a mip chain: half size (at least 1), each texel the mean of the 2 × 2 block
    /// under it, computed in linear space; odd edges reuse the last row or column.
    pub fn downsample(&self) -> LinearImage {
        let w = (self.width / 2).max(1);
        let h = (self.height / 2).max(1);
        let mut texels = Vec::with_capacity(w as usize * h as usize);
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0f32; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let sx = (2 * x + dx).min(self.width - 1);
                    let sy = (2 * y + dy).min(self.height - 1);
                    let t = self.get(sx, sy);
                    for c in 0..4 {
                        acc[c] += t[c];
                    }
                }
                texels.push(acc.map(|a| a * 0.25));
            }
        }
        LinearImage {
            width: w,
            height: h,
            texels,
        }
    }
}

/// Number of levels in a full mip chain for a `width × height` image: floor(log2(max)) + 1.
pub fn full_mip_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Size in texels of mip `level` of a `width × height` image.
pub fn mip_size(width: u32, height: u32, level: u32) -> (u32, u32) {
    ((width >> level).max(1), (height >> level).max(1))
}
