//! `abtf assemble`: captured images + FRAMES.csv → an .abtf file.
//!
//! Everything that can be checked cheaply is checked before the output is created (the manifest, every
//! image's header and size, the crop). Images are then decoded in batches in parallel and pushed to the
//! streaming [`abtf::Writer`] in layer order, so memory holds one batch, not the whole capture. An error
//! anywhere drops the writer, which deletes its temporary file: no output is left behind.

use crate::manifest::{Frame, Manifest};
use abtf::{Compression, LinearImage, Metadata, TexelFormat, WriteOptions, Writer};
use abtf_capture::args::{Roi, SizeMm};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::progress::Progress;
use image::DynamicImage;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// How 8-bit input values are turned into linear values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputColor {
    /// 8-bit values are sRGB-encoded: decode with the sRGB curve.
    Srgb,
    /// 8-bit values are linear: divide by 255.
    Linear,
}

/// What `abtf assemble` was asked to do.
#[derive(Clone, Debug)]
pub struct AssembleOptions {
    pub manifest: PathBuf,
    pub out: PathBuf,
    pub color: InputColor,
    pub texel_format: TexelFormat,
    /// Store BC7 / BC6H blocks instead (`texel_format` is then the blocks' decoded format).
    pub block: Option<abtf::BlockFormat>,
    pub block_quality: abtf::BlockQuality,
    pub mips: bool,
    pub compression: Compression,
    pub roi: Option<Roi>,
    /// Physical size; `None`: 100 mm wide, height by aspect.
    pub size_mm: Option<SizeMm>,
    /// Sample name; `None`: the output file's stem.
    pub name: Option<String>,
    /// ISO 8601 capture date, if known.
    pub capture_date: Option<String>,
    pub quiet: bool,
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembled {
    pub width: u32,
    pub height: u32,
    pub layers: u32,
}

/// Runs the whole assembly.
pub fn assemble(opts: &AssembleOptions) -> Result<Assembled> {
    let manifest = Manifest::load(&opts.manifest)?;
    let (img_w, img_h) = check_sizes(&manifest.frames)?;
    let (width, height) = match opts.roi {
        Some(r) => {
            r.check(img_w, img_h).map_err(CliError::msg)?;
            (r.width, r.height)
        }
        None => (img_w, img_h),
    };

    let size_mm = match opts.size_mm {
        Some(s) => [s.width, s.height],
        None => [100.0, 100.0 * height as f64 / width as f64],
    };
    let name = opts.name.clone().unwrap_or_else(|| default_name(&opts.out));
    let metadata = Metadata {
        name,
        size_mm,
        capture_date: opts.capture_date.clone(),
        cosine_included: true,
        software: concat!("abtf-capture ", env!("CARGO_PKG_VERSION")).into(),
        ..Metadata::default()
    };
    let write = WriteOptions {
        texel_format: opts.texel_format,
        block: opts.block,
        block_quality: opts.block_quality,
        mips: opts.mips,
        compression: opts.compression,
        metadata,
        ..WriteOptions::default()
    };
    let grid = manifest.grid.clone();
    let layers = grid.node_count();
    let mut writer = Writer::create(&opts.out, grid, width, height, write)
        .with_context(|| format!("cannot start writing {}", opts.out.display()))?;

    let progress = Progress::new(manifest.frames.len() as u64, "images", opts.quiet);
    // A batch a little larger than the thread count keeps every core busy while the writer encodes.
    let batch = rayon::current_num_threads().clamp(1, 64) * 2;
    for chunk in manifest.frames.chunks(batch) {
        let decoded: Vec<Result<LinearImage>> = chunk
            .par_iter()
            .map(|f| load_frame(f, opts.color, opts.roi))
            .collect();
        for (frame, image) in chunk.iter().zip(decoded) {
            let image = image?;
            writer.push_layer(&image).with_context(|| {
                format!("row {}: cannot write {}", frame.row, frame.written_path)
            })?;
            progress.inc(1);
        }
    }
    writer
        .finish()
        .with_context(|| format!("cannot finish {}", opts.out.display()))?;
    progress.finish();
    Ok(Assembled {
        width,
        height,
        layers,
    })
}

/// Reads every image's header: all must exist, decode as images and share one size.
fn check_sizes(frames: &[Frame]) -> Result<(u32, u32)> {
    let sizes: Vec<Result<(u32, u32)>> = frames.par_iter().map(image_size).collect();
    let mut first: Option<(&Frame, (u32, u32))> = None;
    // Report problems in file order, so the message names the first bad row.
    let mut by_row: Vec<(&Frame, Result<(u32, u32)>)> = frames.iter().zip(sizes).collect();
    by_row.sort_by_key(|(f, _)| f.row);
    for (frame, size) in by_row {
        let size = size?;
        match first {
            None => first = Some((frame, size)),
            Some((f0, s0)) if s0 != size => {
                return Err(CliError::msg(format!(
                    "row {}: image {} is {}×{} but row {} ({}) is {}×{} — all images must be the same size",
                    frame.row, frame.written_path, size.0, size.1, f0.row, f0.written_path, s0.0, s0.1
                )))
            }
            Some(_) => {}
        }
    }
    Ok(first.expect("a manifest has rows").1)
}

fn open_reader(frame: &Frame) -> Result<image::ImageReader<std::io::BufReader<std::fs::File>>> {
    let unreadable = || {
        format!(
            "row {}: cannot read image {} ({})",
            frame.row,
            frame.written_path,
            frame.path.display()
        )
    };
    image::ImageReader::open(&frame.path)
        .with_context(unreadable)?
        .with_guessed_format()
        .with_context(unreadable)
}

fn image_size(frame: &Frame) -> Result<(u32, u32)> {
    open_reader(frame)?.into_dimensions().with_context(|| {
        format!(
            "row {}: {} is not a readable PNG, JPEG, TIFF or EXR image",
            frame.row, frame.written_path
        )
    })
}

/// Decodes one frame to linear RGBA, cropped, rows bottom first.
pub fn load_frame(frame: &Frame, color: InputColor, roi: Option<Roi>) -> Result<LinearImage> {
    let img = open_reader(frame)?.decode().with_context(|| {
        format!(
            "row {}: cannot decode image {}",
            frame.row, frame.written_path
        )
    })?;
    let (w, h) = (img.width(), img.height());
    let roi = roi.unwrap_or(Roi {
        x: 0,
        y: 0,
        width: w,
        height: h,
    });
    roi.check(w, h)
        .map_err(|m| CliError::msg(format!("row {}: {m}", frame.row)))?;
    Ok(to_linear(&img, color, roi))
}

/// Converts a decoded image (rows top first) to a linear image of the `roi` (rows bottom first):
/// 8-bit by `color`, 16-bit as linear /65535, float as linear.
pub fn to_linear(img: &DynamicImage, color: InputColor, roi: Roi) -> LinearImage {
    let lut: Vec<f32> = (0..256)
        .map(|i| match color {
            InputColor::Srgb => abtf::texel::srgb_to_linear(i as f32 / 255.0),
            InputColor::Linear => i as f32 / 255.0,
        })
        .collect();
    let (w, h) = (roi.width, roi.height);
    let mut texels = Vec::with_capacity(w as usize * h as usize);
    let rows = (0..h).rev().map(|y| roi.y + y);
    match img {
        DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)
        | DynamicImage::ImageRgb8(_)
        | DynamicImage::ImageRgba8(_) => {
            let rgba = img.to_rgba8();
            for y in rows {
                for x in roi.x..roi.x + w {
                    let p = rgba.get_pixel(x, y).0;
                    let a = p[3] as f32 / 255.0;
                    texels.push([
                        lut[p[0] as usize],
                        lut[p[1] as usize],
                        lut[p[2] as usize],
                        a,
                    ]);
                }
            }
        }
        DynamicImage::ImageLuma16(_)
        | DynamicImage::ImageLumaA16(_)
        | DynamicImage::ImageRgb16(_)
        | DynamicImage::ImageRgba16(_) => {
            let rgba = img.to_rgba16();
            for y in rows {
                for x in roi.x..roi.x + w {
                    texels.push(rgba.get_pixel(x, y).0.map(|c| c as f32 / 65535.0));
                }
            }
        }
        _ => {
            let rgba = img.to_rgba32f();
            for y in rows {
                for x in roi.x..roi.x + w {
                    // NaN or ±∞ (possible in EXR) pass through: the writer refuses them, naming the row.
                    texels.push(rgba.get_pixel(x, y).0);
                }
            }
        }
    }
    LinearImage {
        width: w,
        height: h,
        texels,
    }
}

/// The sample name used when `--name` is not given: the output file's stem.
pub fn default_name(out: &Path) -> String {
    out.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}
