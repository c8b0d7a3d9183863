//! A "camera" that returns pre-shot frames from a folder, in file-name order: for re-processing old
//! captures and for rigs whose camera software saves files itself.

use super::{Camera, Frame};
use crate::error::{CliError, Context, Result};
use std::path::{Path, PathBuf};

/// Replays PNG/TIFF frames (8- or 16-bit, grey or RGB) from a folder, sorted by file name.
pub struct FolderCamera {
    folder: PathBuf,
    files: Vec<PathBuf>,
    next: usize,
}

impl FolderCamera {
    /// Lists the image files of `folder` (by extension: png, tif, tiff).
    pub fn open(folder: &Path) -> Result<Self> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
            .with_context(|| format!("cannot list the frame folder {}", folder.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                    matches!(e.to_ascii_lowercase().as_str(), "png" | "tif" | "tiff")
                })
            })
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(CliError::msg(format!(
                "the frame folder {} holds no .png or .tif files",
                folder.display()
            )));
        }
        Ok(FolderCamera {
            folder: folder.to_path_buf(),
            files,
            next: 0,
        })
    }

    /// Frames not yet returned.
    pub fn remaining(&self) -> usize {
        self.files.len() - self.next
    }
}

impl Camera for FolderCamera {
    fn describe(&self) -> String {
        format!(
            "folder {} ({} frames)",
            self.folder.display(),
            self.files.len()
        )
    }

    /// Returns the next file's pixels; `exposure_us` is recorded as given (the files carry none).
    fn capture(&mut self, exposure_us: u32) -> Result<Frame> {
        let path = self.files.get(self.next).ok_or_else(|| {
            CliError::msg(format!(
                "the frame folder {} has run out of frames after {}",
                self.folder.display(),
                self.files.len()
            ))
        })?;
        let img =
            image::open(path).with_context(|| format!("cannot read frame {}", path.display()))?;
        self.next += 1;
        let (width, height) = (img.width(), img.height());
        let (channels, bit_depth, data): (u8, u8, Vec<u16>) = match img {
            image::DynamicImage::ImageLuma8(b) => {
                (1, 8, b.into_raw().into_iter().map(u16::from).collect())
            }
            image::DynamicImage::ImageLuma16(b) => (1, 16, b.into_raw()),
            image::DynamicImage::ImageRgb16(b) => (3, 16, b.into_raw()),
            image::DynamicImage::ImageRgba16(_) => (3, 16, img.into_rgb16().into_raw()),
            other => (
                3,
                8,
                other
                    .into_rgb8()
                    .into_raw()
                    .into_iter()
                    .map(u16::from)
                    .collect(),
            ),
        };
        Ok(Frame {
            width,
            height,
            channels,
            bit_depth,
            data,
            exposure_us,
        })
    }
}
