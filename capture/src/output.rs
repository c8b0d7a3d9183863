//! Writing pictures: PNGs go to a temporary name next to the target and are renamed into place, so a
//! failed or interrupted run never leaves a half-written picture under the final name.

use crate::error::{Context, Result};
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageBuffer, Pixel, PixelWithColorType};
use std::path::{Path, PathBuf};

/// The temporary name used while `path` is written.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// How hard the PNG encoder works.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PngEffort {
    /// Fast, larger files: intermediate frames.
    Fast,
    /// Slow, smallest files: pictures people keep (previews, contact sheets, README images).
    Small,
}

/// Saves `img` as a PNG at `path` atomically (temp + rename).
pub fn save_png<P>(
    img: &ImageBuffer<P, Vec<P::Subpixel>>,
    path: &Path,
    effort: PngEffort,
) -> Result<()>
where
    P: Pixel + PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
{
    let tmp = temp_path(path);
    let level = match effort {
        PngEffort::Fast => CompressionType::Fast,
        PngEffort::Small => CompressionType::Best,
    };
    let res = std::fs::File::create(&tmp)
        .map_err(image::ImageError::IoError)
        .and_then(|f| {
            let mut w = std::io::BufWriter::new(f);
            img.write_with_encoder(PngEncoder::new_with_quality(
                &mut w,
                level,
                FilterType::Adaptive,
            ))?;
            w.into_inner()
                .map_err(|e| image::ImageError::IoError(e.into_error()))?
                .sync_all()
                .map_err(image::ImageError::IoError)
        })
        .with_context(|| {
            format!(
                "cannot write {} (is the folder there and writable?)",
                tmp.display()
            )
        })
        .and_then(|_| {
            std::fs::rename(&tmp, path)
                .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
        });
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// Linear → 8-bit sRGB, after multiplying by `exposure`; clamped.
pub fn srgb8(linear: f32, exposure: f32) -> u8 {
    let e = abtf::texel::linear_to_srgb(linear * exposure);
    (e * 255.0 + 0.5) as u8
}

/// Writes `bytes` to `path` atomically: a temporary name next to it, fsync, rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let tmp = temp_path(path);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    if let Err(e) = written.and_then(|()| std::fs::rename(&tmp, path)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("cannot write {}", path.display()));
    }
    Ok(())
}
