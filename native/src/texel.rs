//! Texel formats stored in a file and their conversion to and from linear RGBA.
//!
//! sRGB encoding applies to R, G and B only; alpha is always linear. Decoding happens per texel, before
//! any filtering or blending, exactly like a GPU sampling an `*_SRGB` image.

use half::f16;
use std::sync::OnceLock;

/// How one texel is stored. The numbers are the on-disk codes (native/FORMAT.md, "texel_format").
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TexelFormat {
    /// 4 × u8, R G B A; RGB sRGB-encoded, A linear. Vulkan `R8G8B8A8_SRGB`, Unity `RGBA32` with sRGB.
    Rgba8Srgb = 1,
    /// 4 × u8, R G B A, all linear. Vulkan `R8G8B8A8_UNORM`.
    Rgba8Unorm = 2,
    /// 4 × IEEE 754 binary16, R G B A, linear. Vulkan `R16G16B16A16_SFLOAT`, Unity `RGBAHalf`.
    Rgba16Float = 3,
}

impl TexelFormat {
    /// Every format, in code order.
    pub const ALL: [TexelFormat; 3] = [
        TexelFormat::Rgba8Srgb,
        TexelFormat::Rgba8Unorm,
        TexelFormat::Rgba16Float,
    ];

    /// The format for an on-disk code, or `None` for a code this reader does not know.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            1 => Some(TexelFormat::Rgba8Srgb),
            2 => Some(TexelFormat::Rgba8Unorm),
            3 => Some(TexelFormat::Rgba16Float),
            _ => None,
        }
    }

    /// The on-disk code.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// Bytes per texel (4 or 8).
    pub fn bytes_per_texel(self) -> usize {
        match self {
            TexelFormat::Rgba8Srgb | TexelFormat::Rgba8Unorm => 4,
            TexelFormat::Rgba16Float => 8,
        }
    }

    /// Short lower-case name used by the CLI and the metadata ("rgba8-srgb", "rgba8", "rgba16f").
    pub fn name(self) -> &'static str {
        match self {
            TexelFormat::Rgba8Srgb => "rgba8-srgb",
            TexelFormat::Rgba8Unorm => "rgba8",
            TexelFormat::Rgba16Float => "rgba16f",
        }
    }

    /// Decodes the texel at byte offset `at` of `bytes` to linear RGBA.
    #[inline]
    pub fn decode(self, bytes: &[u8], at: usize) -> [f32; 4] {
        match self {
            TexelFormat::Rgba8Srgb => {
                let lut = srgb_to_linear_lut();
                [
                    lut[bytes[at] as usize],
                    lut[bytes[at + 1] as usize],
                    lut[bytes[at + 2] as usize],
                    bytes[at + 3] as f32 / 255.0,
                ]
            }
            TexelFormat::Rgba8Unorm => [
                bytes[at] as f32 / 255.0,
                bytes[at + 1] as f32 / 255.0,
                bytes[at + 2] as f32 / 255.0,
                bytes[at + 3] as f32 / 255.0,
            ],
            TexelFormat::Rgba16Float => {
                // A hostile file may hold infinite or NaN halves: they read as 0, so no NaN reaches a blend.
                let h = |i: usize| {
                    finite_or_zero(
                        f16::from_le_bytes([bytes[at + 2 * i], bytes[at + 2 * i + 1]]).to_f32(),
                    )
                };
                [h(0), h(1), h(2), h(3)]
            }
        }
    }

    /// Decodes `out.len()` texels from the start of `bytes`: [`TexelFormat::decode`] of each, to the
    /// bit, with the halves of RGBA16F converted in bulk (vectorised where the CPU can) instead of
    /// one at a time.
    pub fn decode_into(self, bytes: &[u8], out: &mut [[f32; 4]]) {
        let bpt = self.bytes_per_texel();
        let bytes = &bytes[..out.len() * bpt];
        match self {
            TexelFormat::Rgba16Float => {
                use half::slice::{HalfBitsSliceExt, HalfFloatSliceExt};
                const RUN: usize = 64;
                let (mut bits, mut wide) = ([0u16; 4 * RUN], [0f32; 4 * RUN]);
                for (b, o) in bytes.chunks(8 * RUN).zip(out.chunks_mut(RUN)) {
                    let m = 4 * o.len();
                    for (h, pair) in bits[..m].iter_mut().zip(b.chunks_exact(2)) {
                        *h = u16::from_le_bytes([pair[0], pair[1]]);
                    }
                    bits[..m]
                        .reinterpret_cast::<f16>()
                        .convert_to_f32_slice(&mut wide[..m]);
                    for (t, v) in o.iter_mut().zip(wide[..m].chunks_exact(4)) {
                        let z = finite_or_zero;
                        *t = [z(v[0]), z(v[1]), z(v[2]), z(v[3])];
                    }
                }
            }
            _ => {
                for (i, t) in out.iter_mut().enumerate() {
                    *t = self.decode(bytes, i * bpt);
                }
            }
        }
    }

    /// Encodes linear RGBA into `out` (exactly `bytes_per_texel` bytes). 8-bit formats clamp to [0, 1]
    /// and round to nearest; RGBA16F rounds to nearest half.
    #[inline]
    pub fn encode(self, rgba: [f32; 4], out: &mut [u8]) {
        match self {
            TexelFormat::Rgba8Srgb => {
                for c in 0..3 {
                    out[c] = unorm8(linear_to_srgb(rgba[c]));
                }
                out[3] = unorm8(rgba[3]);
            }
            TexelFormat::Rgba8Unorm => {
                for c in 0..4 {
                    out[c] = unorm8(rgba[c]);
                }
            }
            TexelFormat::Rgba16Float => {
                for c in 0..4 {
                    // Clamp to the largest finite half so no value becomes ±infinity on disk.
                    let v = finite_or_zero(rgba[c]).clamp(-HALF_MAX, HALF_MAX);
                    out[2 * c..2 * c + 2].copy_from_slice(&f16::from_f32(v).to_le_bytes());
                }
            }
        }
    }
}

/// The largest finite binary16 value.
const HALF_MAX: f32 = 65504.0;

fn finite_or_zero(x: f32) -> f32 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

fn unorm8(x: f32) -> u8 {
    (finite_or_zero(x).clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1): encoded [0, 1] → linear [0, 1].
pub fn srgb_to_linear(e: f32) -> f32 {
    if e <= 0.04045 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

/// The inverse of [`srgb_to_linear`]: linear → sRGB-encoded, clamped to [0, 1].
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = finite_or_zero(l).clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

fn srgb_to_linear_lut() -> &'static [f32; 256] {
    static LUT: OnceLock<[f32; 256]> = OnceLock::new();
    LUT.get_or_init(|| {
        let mut lut = [0.0; 256];
        for (i, v) in lut.iter_mut().enumerate() {
            *v = srgb_to_linear(i as f32 / 255.0);
        }
        lut
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bulk_decoding_is_texel_decoding_to_the_bit() {
        // Every binary16 pattern (NaN and infinities read as 0), and every byte of the 8-bit formats,
        // in runs that end short of the bulk converter's.
        let bytes: Vec<u8> = (0..=u16::MAX).flat_map(|h| h.to_le_bytes()).collect();
        for format in [
            TexelFormat::Rgba16Float,
            TexelFormat::Rgba8Unorm,
            TexelFormat::Rgba8Srgb,
        ] {
            let bpt = format.bytes_per_texel();
            for texels in [bytes.len() / bpt, 1, 67] {
                let mut out = vec![[f32::NAN; 4]; texels];
                format.decode_into(&bytes, &mut out);
                for (i, t) in out.iter().enumerate() {
                    let want = format.decode(&bytes, i * bpt);
                    assert_eq!(
                        t.map(f32::to_bits),
                        want.map(f32::to_bits),
                        "{format:?} {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn every_8bit_srgb_code_survives_decode_then_encode() {
        let mut out = [0u8; 4];
        for code in 0..=255u8 {
            let lin = TexelFormat::Rgba8Srgb.decode(&[code, code, code, code], 0);
            TexelFormat::Rgba8Srgb.encode(lin, &mut out);
            assert_eq!(out, [code; 4]);
        }
    }

    #[test]
    fn half_floats_hold_values_above_one() {
        let mut out = [0u8; 8];
        TexelFormat::Rgba16Float.encode([3.5, 0.25, 0.0, 1.0], &mut out);
        assert_eq!(
            TexelFormat::Rgba16Float.decode(&out, 0),
            [3.5, 0.25, 0.0, 1.0]
        );
    }
}
