//! Texel formats on the GPU. Files hold RGBA8 (sRGB or linear), RGBA16F or BC7 / BC6H blocks
//! (FORMAT.md § 13), all GPU-ready as they are; block formats are only ever chosen on a device whose
//! `textureCompressionBC` feature is on (elsewhere the blocks are decoded to their texels first).

use super::device::DeviceCaps;
use abtf_core::block::BlockFormat;
use abtf_core::texel::TexelFormat;
use ash::vk;

/// The Vulkan format whose texels are byte-for-byte a file's texels.
pub fn texel_vk_format(t: TexelFormat) -> vk::Format {
    match t {
        TexelFormat::Rgba8Srgb => vk::Format::R8G8B8A8_SRGB,
        TexelFormat::Rgba8Unorm => vk::Format::R8G8B8A8_UNORM,
        TexelFormat::Rgba16Float => vk::Format::R16G16B16A16_SFLOAT,
    }
}

/// The Vulkan format whose blocks are byte-for-byte a block file's blocks (Vulkan spec, "Block-Compressed
/// Image Formats": BC6H / BC7 as Direct3D defines them).
pub fn block_vk_format(b: BlockFormat) -> vk::Format {
    match b {
        BlockFormat::Bc7Unorm => vk::Format::BC7_UNORM_BLOCK,
        BlockFormat::Bc7Srgb => vk::Format::BC7_SRGB_BLOCK,
        BlockFormat::Bc6hUfloat => vk::Format::BC6H_UFLOAT_BLOCK,
    }
}

/// Whether `f` is one of the BC1–BC7 block-compressed formats (they need `textureCompressionBC`).
pub fn is_block_compressed(f: vk::Format) -> bool {
    (vk::Format::BC1_RGB_UNORM_BLOCK.as_raw()..=vk::Format::BC7_SRGB_BLOCK.as_raw())
        .contains(&f.as_raw())
}

/// The format the uploader uses for a file on a device: a block file's own block format where the
/// device samples BC (`caps.texture_compression_bc`), otherwise the file's (decoded) texel format `t`
/// ([`abtf_core::MaterialFile::texel_format`]). A device without BC never gets a BC format.
pub fn upload_format(t: TexelFormat, block: Option<BlockFormat>, caps: &DeviceCaps) -> vk::Format {
    match block {
        Some(b) if caps.texture_compression_bc => block_vk_format(b),
        _ => texel_vk_format(t),
    }
}

/// Whether an image of format `image` can receive a file's texels of format `t` by a plain copy: the
/// same format, or its sRGB/UNORM twin for RGBA8 (Unity picks one by the texture's colour space; the
/// bytes are the same, the sampler's decoding differs). For a block file (`block`) an image of its
/// block format (or the BC7 sRGB/UNORM twin) takes the blocks; an uncompressed image of the decoded
/// format `t` takes the decoded texels.
pub(crate) fn accepts(image: vk::Format, t: TexelFormat, block: Option<BlockFormat>) -> bool {
    if let Some(b) = block {
        let own = block_vk_format(b);
        if image == own
            || matches!(
                (image, own),
                (vk::Format::BC7_UNORM_BLOCK, vk::Format::BC7_SRGB_BLOCK)
                    | (vk::Format::BC7_SRGB_BLOCK, vk::Format::BC7_UNORM_BLOCK)
            )
        {
            return true;
        }
    }
    let own = texel_vk_format(t);
    image == own
        || matches!(
            (image, own),
            (vk::Format::R8G8B8A8_UNORM, vk::Format::R8G8B8A8_SRGB)
                | (vk::Format::R8G8B8A8_SRGB, vk::Format::R8G8B8A8_UNORM)
        )
}
