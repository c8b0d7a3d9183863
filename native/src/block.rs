//! Block-compressed layers (format 1.2, native/FORMAT.md § 13): BC7 (8-bit colour, linear or sRGB) and
//! BC6H (unsigned half floats, HDR), 16 bytes per 4 × 4 texel block, decoded by the GPU when it samples.
//!
//! The CPU reference decodes a layer's blocks to the texel format the GPU decodes them to —
//! BC7 → RGBA8 (sRGB or linear), BC6H → RGBA16F with A = 1 — and from there every consumer (lookup,
//! evaluate, render, diff, contact sheet, validate) reads the layer as it reads an uncompressed one:
//! sRGB is decoded per texel before filtering, exactly like a GPU sampling a `BC7_SRGB_BLOCK` image.
//! Decoding is bcdec's (bcdec_rs, a safe port fuzzed against the C original); any 16 bytes decode to
//! something (reserved BC7/BC6H modes decode to 0), so a hostile block cannot fail or panic here.
//!
//! Blocks are laid out like texels: rows of blocks bottom first, block row 0 covering texel rows 0–3.
//! A mip of `w × h` texels holds `ceil(w / 4) × ceil(h / 4)` blocks; where `w` or `h` is not a multiple
//! of 4 the encoder fills the block's outside texels by repeating the last column / row (clamp), and a
//! decoder ignores them. Mips go down to 1 × 1 (one block).

use crate::texel::TexelFormat;

/// Bytes of one 4 × 4 block (BC7 and BC6H alike).
pub const BLOCK_BYTES: usize = 16;

/// A block-compressed layer format. The numbers are the on-disk `texel_format` codes.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BlockFormat {
    /// BC7, RGBA all linear. Vulkan `BC7_UNORM_BLOCK`, Unity `BC7` (linear texture).
    Bc7Unorm = 4,
    /// BC7 with sRGB-encoded RGB (A linear). Vulkan `BC7_SRGB_BLOCK`, Unity `BC7` with sRGB.
    Bc7Srgb = 5,
    /// BC6H unsigned float RGB (A reads 1). Vulkan `BC6H_UFLOAT_BLOCK`, Unity `BC6H`.
    Bc6hUfloat = 6,
}

impl BlockFormat {
    /// Every block format, in code order.
    pub const ALL: [BlockFormat; 3] = [
        BlockFormat::Bc7Unorm,
        BlockFormat::Bc7Srgb,
        BlockFormat::Bc6hUfloat,
    ];

    /// The format for an on-disk code, or `None` for a code that is not a block format.
    pub fn from_code(code: u32) -> Option<Self> {
        BlockFormat::ALL.into_iter().find(|f| f.code() == code)
    }

    /// The on-disk code.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The CLI name: "bc7", "bc7-srgb", "bc6h".
    pub fn name(self) -> &'static str {
        match self {
            BlockFormat::Bc7Unorm => "bc7",
            BlockFormat::Bc7Srgb => "bc7-srgb",
            BlockFormat::Bc6hUfloat => "bc6h",
        }
    }

    /// The texel format a GPU decodes these blocks to, and the one the CPU reference decodes them to.
    pub fn decoded(self) -> TexelFormat {
        match self {
            BlockFormat::Bc7Unorm => TexelFormat::Rgba8Unorm,
            BlockFormat::Bc7Srgb => TexelFormat::Rgba8Srgb,
            BlockFormat::Bc6hUfloat => TexelFormat::Rgba16Float,
        }
    }

    /// Whether the format holds values above 1 (BC6H).
    pub fn is_hdr(self) -> bool {
        self == BlockFormat::Bc6hUfloat
    }

    /// Bytes of a `width × height` mip: `ceil(w / 4) × ceil(h / 4)` blocks of 16 bytes.
    pub fn stored_len(self, width: u32, height: u32) -> u64 {
        width.div_ceil(4) as u64 * height.div_ceil(4) as u64 * BLOCK_BYTES as u64
    }

    /// Decodes the blocks of a `width × height` mip into tightly packed texels of
    /// [`BlockFormat::decoded`] (rows bottom first) in `out`, which holds exactly
    /// `width × height × bytes per texel`. `blocks` holds exactly [`BlockFormat::stored_len`] bytes
    /// (the reader checked both).
    pub fn decode(self, blocks: &[u8], width: u32, height: u32, out: &mut [u8]) {
        let (w, h) = (width as usize, height as usize);
        let bpt = self.decoded().bytes_per_texel();
        debug_assert_eq!(blocks.len() as u64, self.stored_len(width, height));
        debug_assert_eq!(out.len(), w * h * bpt);
        let cols = w.div_ceil(4);
        let mut rgba8 = [0u8; 64];
        let mut rgb16 = [0u16; 48];
        for (i, block) in blocks.chunks_exact(BLOCK_BYTES).enumerate() {
            let (bx, by) = (4 * (i % cols), 4 * (i / cols));
            match self {
                BlockFormat::Bc7Unorm | BlockFormat::Bc7Srgb => {
                    bcdec_rs::bc7(block, &mut rgba8, 16)
                }
                BlockFormat::Bc6hUfloat => bcdec_rs::bc6h_half(block, &mut rgb16, 12, false),
            }
            for y in 0..4.min(h - by) {
                for x in 0..4.min(w - bx) {
                    let at = ((by + y) * w + bx + x) * bpt;
                    let t = &mut out[at..at + bpt];
                    match self {
                        BlockFormat::Bc7Unorm | BlockFormat::Bc7Srgb => {
                            t.copy_from_slice(&rgba8[(y * 4 + x) * 4..(y * 4 + x) * 4 + 4])
                        }
                        BlockFormat::Bc6hUfloat => {
                            let s = &rgb16[(y * 4 + x) * 3..(y * 4 + x) * 3 + 3];
                            for c in 0..3 {
                                t[2 * c..2 * c + 2].copy_from_slice(&s[c].to_le_bytes());
                            }
                            t[6..8].copy_from_slice(&half::f16::ONE.to_le_bytes());
                        }
                    }
                }
            }
        }
    }
}

/// How hard the encoder searches (`--quality`): more modes, partitions and endpoint refinements cost
/// time and buy PSNR (docs/benchmarks.md has the throughput of each).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BlockQuality {
    /// BC7 "opaque very fast" / BC6H "very fast" of Intel's ISPC Texture Compressor.
    Fast,
    /// BC7 "basic" / BC6H "basic".
    #[default]
    Default,
    /// BC7 "slow" / BC6H "slow".
    Slow,
}

impl BlockQuality {
    /// Every quality, fastest first.
    pub const ALL: [BlockQuality; 3] = [
        BlockQuality::Fast,
        BlockQuality::Default,
        BlockQuality::Slow,
    ];

    /// The CLI name: "fast", "default", "slow".
    pub fn name(self) -> &'static str {
        match self {
            BlockQuality::Fast => "fast",
            BlockQuality::Default => "default",
            BlockQuality::Slow => "slow",
        }
    }

    /// Parses [`BlockQuality::name`]'s output.
    pub fn parse(s: &str) -> crate::Result<BlockQuality> {
        BlockQuality::ALL
            .into_iter()
            .find(|q| q.name() == s)
            .ok_or_else(|| {
                crate::Error::invalid(format!("unknown quality `{s}` (fast, default or slow)"))
            })
    }
}

/// The encoder: the `block_compression` crate's CPU port of Intel's ISPC Texture Compressor kernels
/// (pure Rust, so it builds for every target we ship, the Windows GNU one included; `intel_tex_2`,
/// the same kernels precompiled, has no libraries for `x86_64-pc-windows-gnu`).
#[cfg(feature = "write")]
pub mod encode {
    use super::{BlockFormat, BlockQuality};
    use crate::image::LinearImage;
    use block_compression::{encode, BC6HSettings, BC7Settings, CompressionVariant};

    /// Encodes a linear image into blocks of `format` (rows bottom first, the padding rule of the module
    /// documentation). BC7 quantises to the decoded 8-bit format first (sRGB-encoded for
    /// [`BlockFormat::Bc7Srgb`]), so the encoder minimises the error a GPU shows; BC6H encodes halves
    /// (clamped to [0, 65504]: BC6H unsigned holds no negatives). Bands of block rows are encoded on
    /// every core ([`encode_image_on`]); the blocks do not depend on the thread count.
    pub fn encode_image(
        image: &LinearImage,
        format: BlockFormat,
        quality: BlockQuality,
    ) -> Vec<u8> {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        encode_image_on(image, format, quality, threads)
    }

    /// [`encode_image`] on at most `threads` threads (≥ 1; 1 encodes on the calling thread). Every
    /// block is encoded on its own (the kernels look at nothing outside the block), so the image is cut
    /// into bands of whole block rows, one per thread.
    pub fn encode_image_on(
        image: &LinearImage,
        format: BlockFormat,
        quality: BlockQuality,
        threads: usize,
    ) -> Vec<u8> {
        let (w, h) = (image.width as usize, image.height as usize);
        let (pw, ph) = (w.div_ceil(4) * 4, h.div_ceil(4) * 4);
        let texel = format.decoded();
        let bpt = texel.bytes_per_texel();
        // The padded image, outside texels repeating the last column / row.
        let mut padded = vec![0u8; pw * ph * bpt];
        for y in 0..ph {
            for x in 0..pw {
                let t = image.texels[y.min(h - 1) * w + x.min(w - 1)];
                let at = (y * pw + x) * bpt;
                texel.encode(t.map(|c| c.max(0.0)), &mut padded[at..at + bpt]);
            }
        }
        let mut blocks = vec![0u8; format.stored_len(w as u32, h as u32) as usize];
        let block_rows = ph / 4;
        let per_band = block_rows.div_ceil(threads.clamp(1, block_rows));
        let texel_band = per_band * 4 * pw * bpt;
        let block_band = per_band * (pw / 4) * 16;
        let bands = padded.chunks(texel_band).zip(blocks.chunks_mut(block_band));
        let variant = variant(format, quality, &padded);
        if per_band >= block_rows {
            for (texels, out) in bands {
                encode_band(variant, format, texels, out, pw);
            }
        } else {
            std::thread::scope(|scope| {
                for (texels, out) in bands {
                    scope.spawn(move || encode_band(variant, format, texels, out, pw));
                }
            });
        }
        blocks
    }

    /// The kernel and its settings for `format` at `quality` (BC7's alpha settings when any texel of
    /// `padded`, the quantised RGBA8 image, is not opaque).
    fn variant(format: BlockFormat, quality: BlockQuality, padded: &[u8]) -> CompressionVariant {
        match format {
            BlockFormat::Bc7Unorm | BlockFormat::Bc7Srgb => {
                let opaque = padded.chunks_exact(4).all(|t| t[3] == 255);
                CompressionVariant::BC7(match (quality, opaque) {
                    (BlockQuality::Fast, true) => BC7Settings::opaque_very_fast(),
                    (BlockQuality::Default, true) => BC7Settings::opaque_basic(),
                    (BlockQuality::Slow, true) => BC7Settings::opaque_slow(),
                    (BlockQuality::Fast, false) => BC7Settings::alpha_very_fast(),
                    (BlockQuality::Default, false) => BC7Settings::alpha_basic(),
                    (BlockQuality::Slow, false) => BC7Settings::alpha_slow(),
                })
            }
            BlockFormat::Bc6hUfloat => CompressionVariant::BC6H(match quality {
                BlockQuality::Fast => BC6HSettings::very_fast(),
                BlockQuality::Default => BC6HSettings::basic(),
                BlockQuality::Slow => BC6HSettings::slow(),
            }),
        }
    }

    /// Encodes one band of whole block rows: `texels` (`pw` texels a row, quantised to the decoded
    /// format) into `out`.
    fn encode_band(
        variant: CompressionVariant,
        format: BlockFormat,
        texels: &[u8],
        out: &mut [u8],
        pw: usize,
    ) {
        let bpt = format.decoded().bytes_per_texel();
        let rows = (texels.len() / (pw * bpt)) as u32;
        let pw32 = pw as u32;
        match format {
            BlockFormat::Bc7Unorm | BlockFormat::Bc7Srgb => {
                encode::compress_rgba8(variant, texels, out, pw32, rows, pw32 * 4);
            }
            BlockFormat::Bc6hUfloat => {
                let halves: Vec<half::f16> = texels
                    .chunks_exact(2)
                    .map(|b| half::f16::from_le_bytes([b[0], b[1]]))
                    .collect();
                encode::compress_rgba16(variant, &halves, out, pw32, rows, pw32 * 4);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_do_not_collide_with_texel_or_pca_codes() {
        for f in BlockFormat::ALL {
            assert_eq!(BlockFormat::from_code(f.code()), Some(f));
            assert!(TexelFormat::from_code(f.code()).is_none());
            assert!(crate::pca::CoefficientFormat::from_code(f.code()).is_none());
        }
        assert_eq!(BlockFormat::from_code(3), None);
        assert_eq!(BlockFormat::from_code(7), None);
    }

    #[test]
    fn sizes_round_up_to_whole_blocks() {
        let f = BlockFormat::Bc7Srgb;
        assert_eq!(f.stored_len(4, 4), 16);
        assert_eq!(f.stored_len(1, 1), 16);
        assert_eq!(f.stored_len(5, 3), 2 * 16);
        assert_eq!(f.stored_len(1024, 1024), 1024 * 1024);
    }

    #[test]
    fn hostile_blocks_decode_without_panicking_and_without_nan() {
        // Every mode byte, including BC7's "no mode bit" (0x00) and BC6H's reserved modes.
        for first in 0..=255u8 {
            let mut block = [0xA5u8; 16];
            block[0] = first;
            for f in BlockFormat::ALL {
                let bpt = f.decoded().bytes_per_texel();
                let mut out = vec![0u8; 3 * 2 * bpt];
                f.decode(&block, 3, 2, &mut out);
                for t in out.chunks_exact(bpt) {
                    assert!(f.decoded().decode(t, 0).iter().all(|c| c.is_finite()));
                }
            }
        }
    }

    #[cfg(feature = "write")]
    #[test]
    fn a_flat_colour_survives_every_format_and_size() {
        use crate::image::LinearImage;
        for (w, h) in [(1, 1), (3, 5), (4, 4), (9, 6)] {
            for f in BlockFormat::ALL {
                let img = LinearImage::filled(w, h, [0.25, 0.5, 0.75, 1.0]);
                let blocks = encode::encode_image(&img, f, BlockQuality::Fast);
                assert_eq!(blocks.len() as u64, f.stored_len(w, h));
                let bpt = f.decoded().bytes_per_texel();
                let mut out = vec![0u8; (w * h) as usize * bpt];
                f.decode(&blocks, w, h, &mut out);
                for t in out.chunks_exact(bpt) {
                    let v = f.decoded().decode(t, 0);
                    for c in 0..4 {
                        let want = img.texels[0][c];
                        assert!((v[c] - want).abs() < 0.01, "{f:?} {w}×{h}: {v:?} vs {want}");
                    }
                }
            }
        }
    }

    #[cfg(feature = "write")]
    #[test]
    fn the_blocks_do_not_depend_on_the_thread_count() {
        // 37 × 41 texels: 10 × 11 blocks, cut into 1, 2, 3 and 11 bands (and more threads than rows).
        use crate::image::LinearImage;
        let mut img = LinearImage::filled(37, 41, [0.0; 4]);
        for (i, t) in img.texels.iter_mut().enumerate() {
            let v = ((i * 37) % 101) as f32 / 100.0;
            *t = [
                v,
                (v * 3.0) % 1.0,
                1.0 - v,
                if i % 7 == 0 { 0.5 } else { 1.0 },
            ];
        }
        for f in BlockFormat::ALL {
            let one = encode::encode_image_on(&img, f, BlockQuality::Fast, 1);
            for threads in [2, 3, 11, 64] {
                let many = encode::encode_image_on(&img, f, BlockQuality::Fast, threads);
                assert!(one == many, "{f:?} on {threads} threads");
            }
        }
    }

    #[cfg(feature = "write")]
    #[test]
    fn blocks_sit_bottom_row_first_like_texels() {
        // Bottom half dark, top half bright, 4 × 8: block 0 is the bottom block.
        use crate::image::LinearImage;
        let mut img = LinearImage::filled(4, 8, [0.0, 0.0, 0.0, 1.0]);
        for t in &mut img.texels[16..] {
            *t = [1.0, 1.0, 1.0, 1.0];
        }
        let f = BlockFormat::Bc7Unorm;
        let blocks = encode::encode_image(&img, f, BlockQuality::Fast);
        let mut out = vec![0u8; 4 * 8 * 4];
        f.decode(&blocks, 4, 8, &mut out);
        assert_eq!(out[0], 0);
        assert_eq!(out[4 * 8 * 4 - 4], 255);
        let mut first = [0u8; 64];
        bcdec_rs::bc7(&blocks[..16], &mut first, 16);
        assert_eq!(first[0], 0);
    }
}
