//! `abtf synthesize`: the sample model ([`SampleModel`], crate abtf-model) rendered for every light of
//! a rig-like grid, written as frames + a FRAMES.csv manifest.

use crate::error::{Context, Result};
use crate::output::{save_png, write_atomic, PngEffort};
use crate::progress::Progress;
use crate::CliError;
use abtf::AngleGrid;
pub use abtf_model::{Patch, SampleModel, Vec3};
use image::{ImageBuffer, Rgb};
use std::path::{Path, PathBuf};

/// Output bit depth of the frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameFormat {
    /// 8-bit sRGB-encoded PNG (assemble with `--color srgb`, the default).
    Png8,
    /// 16-bit linear PNG.
    Png16,
}

/// What `abtf synthesize` was asked to do.
#[derive(Clone, Debug)]
pub struct SynthesizeOptions {
    pub out: PathBuf,
    pub size: u32,
    pub thetas: u32,
    pub phis: u32,
    pub format: FrameFormat,
    /// One patch kind over the whole frame ([`SampleModel::single_patch`]), or None for the 2 × 2 board.
    pub patch: Option<Patch>,
    pub quiet: bool,
}

/// Largest frame side accepted, pixels.
pub const MAX_SIZE: u32 = 8192;

/// The frame's file name for (θ, φ), relative to the output folder.
pub fn frame_name(theta: f32, phi: f32) -> String {
    format!("frames/t{theta:06.3}_p{phi:07.3}.png")
}

/// Writes DIR/frames/*.png and DIR/frames.csv; returns the manifest's path.
pub fn synthesize(opts: &SynthesizeOptions) -> Result<PathBuf> {
    if opts.size == 0 || opts.size > MAX_SIZE {
        return Err(CliError::msg(format!(
            "--size {} is outside 1..={MAX_SIZE} pixels",
            opts.size
        )));
    }
    let grid = AngleGrid::uniform(opts.thetas, opts.phis)
        .context("--thetas and --phis must both be at least 1")?;
    let frames_dir = opts.out.join("frames");
    std::fs::create_dir_all(&frames_dir)
        .with_context(|| format!("cannot create {}", frames_dir.display()))?;
    let model = match opts.patch {
        None => SampleModel::new(opts.size),
        Some(p) => SampleModel::single_patch(opts.size, p),
    };
    let progress = Progress::new(grid.measured_node_count() as u64, "frames", opts.quiet);
    let mut csv = String::from("path,theta_deg,phi_deg\n");
    for layer in 0..grid.measured_node_count() {
        let (theta, phi) = grid.node_angles(layer).expect("a grid layer");
        let name = frame_name(theta, phi);
        let (t, p) = ((theta as f64).to_radians(), (phi as f64).to_radians());
        let light = [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()];
        let frame = model.frame(light);
        write_frame(&frame, opts.size, opts.format, &opts.out.join(&name))?;
        csv.push_str(&format!("{name},{theta},{phi}\n"));
        progress.inc(1);
    }
    progress.finish();
    let manifest = opts.out.join("frames.csv");
    write_text(&manifest, &csv)?;
    Ok(manifest)
}

/// Writes one frame (linear RGB, rows bottom first) as a PNG (rows top first).
fn write_frame(frame: &[Vec3], size: u32, format: FrameFormat, path: &Path) -> Result<()> {
    let top_first = (0..size).rev().flat_map(|y| {
        let row = &frame[(y * size) as usize..((y + 1) * size) as usize];
        row.iter().flat_map(|p| p.iter().copied())
    });
    match format {
        FrameFormat::Png16 => {
            let data: Vec<u16> = top_first
                .map(|c| (c.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16)
                .collect();
            let img: ImageBuffer<Rgb<u16>, Vec<u16>> =
                ImageBuffer::from_raw(size, size, data).expect("sized buffer");
            save_png(&img, path, PngEffort::Fast)
        }
        FrameFormat::Png8 => {
            let data: Vec<u8> = top_first
                .map(|c| crate::output::srgb8(c as f32, 1.0))
                .collect();
            let img: ImageBuffer<Rgb<u8>, Vec<u8>> =
                ImageBuffer::from_raw(size, size, data).expect("sized buffer");
            save_png(&img, path, PngEffort::Fast)
        }
    }
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_patch_fills_the_whole_sample_and_the_board_is_not_it() {
        let dir = tempfile::tempdir().unwrap();
        let opts = |name: &str, patch| SynthesizeOptions {
            out: dir.path().join(name),
            size: 24,
            thetas: 2,
            phis: 3,
            format: FrameFormat::Png16,
            patch,
            quiet: true,
        };
        synthesize(&opts("paint", Some(Patch::Paint))).unwrap();
        synthesize(&opts("board", None)).unwrap();
        let grid = AngleGrid::uniform(2, 3).unwrap();
        for layer in [0, 4] {
            let (theta, phi) = grid.node_angles(layer).unwrap();
            let name = frame_name(theta, phi);
            let (t, p) = ((theta as f64).to_radians(), (phi as f64).to_radians());
            let light = [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()];
            let want = dir.path().join(format!("want{layer}.png"));
            let frame = SampleModel::single_patch(24, Patch::Paint).frame(light);
            write_frame(&frame, 24, FrameFormat::Png16, &want).unwrap();
            let read = |p: PathBuf| std::fs::read(p).unwrap();
            assert_eq!(read(dir.path().join("paint").join(&name)), read(want));
            assert_ne!(
                read(dir.path().join("paint").join(&name)),
                read(dir.path().join("board").join(&name))
            );
        }
    }
}
