//! Texel formats on the GPU. Files hold RGBA8 (sRGB or linear) or RGBA16F, which are GPU-ready as they
//! are; block compression (BC) is only ever chosen on a device whose BC feature is on.

use super::device::DeviceCaps;
use crate::texel::TexelFormat;
use ash::vk;

/// The Vulkan format whose texels are byte-for-byte a file's texels.
pub fn texel_vk_format(t: TexelFormat) -> vk::Format {
    match t {
        TexelFormat::Rgba8Srgb => vk::Format::R8G8B8A8_SRGB,
        TexelFormat::Rgba8Unorm => vk::Format::R8G8B8A8_UNORM,
        TexelFormat::Rgba16Float => vk::Format::R16G16B16A16_SFLOAT,
    }
}

/// Whether `f` is one of the BC1–BC7 block-compressed formats (they need `textureCompressionBC`).
pub fn is_block_compressed(f: vk::Format) -> bool {
    (vk::Format::BC1_RGB_UNORM_BLOCK.as_raw()..=vk::Format::BC7_SRGB_BLOCK.as_raw())
        .contains(&f.as_raw())
}

/// The format the uploader uses for a file's texels on a device.
///
/// `prefer_block_compression` asks for BC where the device allows it. Today's files hold no BC data and
/// the uploader does not transcode, so the answer is always the file's own uncompressed format; the
/// point of this function is the gate: a device without BC (`caps.texture_compression_bc == false`)
/// never gets a BC format, whatever the caller prefers.
pub fn upload_format(
    t: TexelFormat,
    prefer_block_compression: bool,
    caps: &DeviceCaps,
) -> vk::Format {
    let _may_use_bc = prefer_block_compression && caps.texture_compression_bc;
    // A BC transcoder would return a BC format here when `_may_use_bc`; there is none yet.
    texel_vk_format(t)
}

/// Whether an image of format `image` can receive a file's texels of format `t` by a plain copy: the
/// same format, or its sRGB/UNORM twin for RGBA8 (Unity picks one by the texture's colour space; the
/// bytes are the same, the sampler's decoding differs).
pub(crate) fn accepts(image: vk::Format, t: TexelFormat) -> bool {
    let own = texel_vk_format(t);
    image == own
        || matches!(
            (image, own),
            (vk::Format::R8G8B8A8_UNORM, vk::Format::R8G8B8A8_SRGB)
                | (vk::Format::R8G8B8A8_SRGB, vk::Format::R8G8B8A8_UNORM)
        )
}
