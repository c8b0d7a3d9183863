//! `abtf contact-sheet`: every grid node as a labelled thumbnail on one picture (for a PCA file the
//! reconstructed nodes, through [`abtf::NodeSource`]).
//!
//! Row 0 holds the pole node (θ = 0, labelled "pole"); then one row per θ ring, one column per φ.
//! Thumbnails are box-filtered in linear space from the smallest stored mip that is at least the
//! thumbnail's size, then sRGB-encoded.

use abtf::image::mip_size;
use abtf::{AngleGrid, LinearImage, MaterialFile, NodeSource};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::font::{draw_text, text_width, GLYPH_H};
use abtf_capture::output::{save_png, srgb8, PngEffort};
use abtf_capture::progress::Progress;
use image::RgbImage;
use rayon::prelude::*;
use std::path::Path;

/// Space between and around cells, pixels.
pub const PAD: u32 = 6;
/// Scale of the label font (one font pixel = this many picture pixels).
pub const LABEL_SCALE: u32 = 1;
/// Height of one label line, pixels.
pub const LINE_H: u32 = GLYPH_H * LABEL_SCALE + 2;
/// Largest thumbnail width accepted, pixels.
pub const MAX_THUMB: u32 = 2048;
const BACKGROUND: [u8; 3] = [18, 18, 22];
const LABEL_COLOR: [u8; 3] = [200, 200, 205];
/// θ and φ are drawn in an accent colour so they never read as digits.
const SYMBOL_COLOR: [u8; 3] = [240, 170, 60];

/// Where everything goes on the sheet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SheetLayout {
    pub thumb_w: u32,
    pub thumb_h: u32,
    /// Columns: the φ count.
    pub cols: u32,
    /// Rows: the pole row plus one per θ ring.
    pub rows: u32,
    /// Lines per label: 1 ("θ30 φ120") when every label fits the thumbnail's width, else 2.
    pub label_lines: u32,
}

impl SheetLayout {
    /// The layout for a `width × height` material on `grid` with thumbnails `thumb` pixels wide
    /// (height by aspect).
    pub fn new(width: u32, height: u32, thumb: u32, grid: &AngleGrid) -> Self {
        SheetLayout::of(
            width,
            height,
            thumb,
            grid.theta_deg(),
            grid.phi_deg(),
            grid.theta_count() + 1,
        )
    }

    /// The layout of a sheet of `rows` rows and one column per `phi_deg` (at least one) whose labels
    /// name the angles `theta_deg` × `phi_deg`: [`SheetLayout::new`] for cells that are not a file's
    /// nodes (`abtf scan --view`'s frames so far).
    pub fn of(
        width: u32,
        height: u32,
        thumb: u32,
        theta_deg: &[f32],
        phi_deg: &[f32],
        rows: u32,
    ) -> Self {
        let thumb_h = ((thumb as f64 * height as f64 / width as f64).round() as u32).max(1);
        let fits = theta_deg.iter().all(|&t| {
            phi_deg
                .iter()
                .all(|&p| text_width(&label_text(t, p, 3), LABEL_SCALE) <= thumb)
        });
        SheetLayout {
            thumb_w: thumb,
            thumb_h,
            cols: (phi_deg.len() as u32).max(1),
            rows,
            label_lines: if fits { 1 } else { 2 },
        }
    }

    /// Height of the label strip under each thumbnail, pixels.
    pub fn label_h(&self) -> u32 {
        self.label_lines * LINE_H + 2
    }

    /// Size of the whole sheet in pixels.
    pub fn size(&self) -> (u32, u32) {
        (
            PAD + self.cols * (self.thumb_w + PAD),
            PAD + self.rows * (self.thumb_h + self.label_h() + PAD),
        )
    }

    /// Top-left corner of the thumbnail in cell (row, col).
    pub fn origin(&self, row: u32, col: u32) -> (u32, u32) {
        (
            PAD + col * (self.thumb_w + PAD),
            PAD + row * (self.thumb_h + self.label_h() + PAD),
        )
    }

    /// The label lines of a measured layer, each shortened (fewer decimals) until it fits.
    pub fn label(&self, theta: f32, phi: f32) -> Vec<String> {
        let fit = |make: &dyn Fn(usize) -> String| {
            [3, 2, 1, 0]
                .iter()
                .map(|&d| make(d))
                .find(|t| text_width(t, LABEL_SCALE) <= self.thumb_w)
                .unwrap_or_else(|| make(0))
        };
        if self.label_lines == 1 {
            vec![fit(&|d| label_text(theta, phi, d))]
        } else {
            vec![
                fit(&|d| format!("θ{}", angle_text(theta, d))),
                fit(&|d| format!("φ{}", angle_text(phi, d))),
            ]
        }
    }
}

/// An angle for a label: whole degrees without decimals, otherwise up to `decimals` places.
pub fn angle_text(a: f32, decimals: usize) -> String {
    let s = format!("{a:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// "θ30 φ120", angles with up to `decimals` places.
fn label_text(theta: f32, phi: f32, decimals: usize) -> String {
    format!(
        "θ{} φ{}",
        angle_text(theta, decimals),
        angle_text(phi, decimals)
    )
}

/// Box-filters a linear image (rows bottom first, as stored) to `tw × th`, returning rows top first.
fn box_filter(src: &[[f32; 3]], sw: u32, sh: u32, tw: u32, th: u32) -> Vec<[f32; 3]> {
    let (fx, fy) = (sw as f64 / tw as f64, sh as f64 / th as f64);
    let mut out = Vec::with_capacity(tw as usize * th as usize);
    for ty in 0..th {
        // Output row ty (top first) covers stored rows counted from the top.
        let (y0, y1) = (ty as f64 * fy, (ty + 1) as f64 * fy);
        for tx in 0..tw {
            let (x0, x1) = (tx as f64 * fx, (tx + 1) as f64 * fx);
            let mut acc = [0.0f64; 3];
            let mut wsum = 0.0;
            let mut y = y0.floor() as u32;
            while (y as f64) < y1 && y < sh {
                let wy = (y1.min(y as f64 + 1.0) - y0.max(y as f64)).max(0.0);
                let stored_row = sh - 1 - y;
                let mut x = x0.floor() as u32;
                while (x as f64) < x1 && x < sw {
                    let wx = (x1.min(x as f64 + 1.0) - x0.max(x as f64)).max(0.0);
                    let t = src[(stored_row * sw + x) as usize];
                    for c in 0..3 {
                        acc[c] += wx * wy * t[c] as f64;
                    }
                    wsum += wx * wy;
                    x += 1;
                }
                y += 1;
            }
            out.push(acc.map(|a| (a / wsum.max(1e-12)) as f32));
        }
    }
    out
}

fn check_thumb(thumb: u32) -> Result<()> {
    if thumb == 0 || thumb > MAX_THUMB {
        return Err(CliError::msg(format!(
            "--thumb {thumb} is outside 1..={MAX_THUMB} pixels"
        )));
    }
    Ok(())
}

/// Makes the sheet and writes it; returns its size.
pub fn contact_sheet(input: &Path, out: &Path, thumb: u32, quiet: bool) -> Result<(u32, u32)> {
    check_thumb(thumb)?;
    let f =
        MaterialFile::open(input).with_context(|| format!("cannot open {}", input.display()))?;
    let sheet = sheet(&f, &input.display().to_string(), thumb, quiet)?;
    save_png(&sheet, out, PngEffort::Small)?;
    Ok(sheet.dimensions())
}

/// The sheet of an open file (`name`: how errors name it), `thumb` pixels a thumbnail wide (1..=
/// [`MAX_THUMB`]); `quiet`: no progress bar.
pub fn sheet(f: &MaterialFile, name: &str, thumb: u32, quiet: bool) -> Result<RgbImage> {
    check_thumb(thumb)?;
    let grid = f.grid().clone();
    let layout = SheetLayout::new(f.width(), f.height(), thumb, &grid);
    let (sheet_w, sheet_h) = layout.size();
    if sheet_w as u64 * sheet_h as u64 > 1 << 28 {
        return Err(CliError::msg(format!(
            "the sheet would be {sheet_w}×{sheet_h} pixels; use a smaller --thumb"
        )));
    }
    // The smallest mip still at least as large as the thumbnail (so the box filter only shrinks).
    let mip = (0..f.mip_count())
        .rev()
        .find(|&m| {
            let (w, h) = mip_size(f.width(), f.height(), m);
            w >= layout.thumb_w && h >= layout.thumb_h
        })
        .unwrap_or(0);
    let (mw, mh) = mip_size(f.width(), f.height(), mip);

    // (node, row, col, label)
    let mut cells = vec![(grid.pole_node(), 0, 0, vec!["pole".to_string()])];
    for node in 0..grid.measured_node_count() {
        let (t, p) = grid.node_angles(node).expect("a measured node");
        let (row, col) = (node / grid.phi_count() + 1, node % grid.phi_count());
        cells.push((node, row, col, layout.label(t, p)));
    }
    // Nodes, not stored slices: a PCA file shows its reconstruction.
    let source = NodeSource::at_mip(f, mip).with_context(|| format!("cannot read {name}"))?;
    let progress = Progress::new(cells.len() as u64, "nodes", quiet);
    // Each thumbnail goes onto the sheet as soon as it is filtered: the memory is the sheet (the
    // output, 3 bytes a pixel) and one node image per thread, whatever the number of nodes.
    let sheet = std::sync::Mutex::new(blank(&layout));
    cells
        .par_iter()
        .try_for_each(|&(node, row, col, _)| -> Result<()> {
            let img = source
                .node(node)
                .with_context(|| format!("cannot read node {node} of {name}"))?;
            debug_assert_eq!((img.width, img.height), (mw, mh));
            let thumb = thumbnail(&img, layout.thumb_w, layout.thumb_h);
            drop(img);
            let mut sheet = sheet.lock().unwrap_or_else(|e| e.into_inner());
            put_thumbnail(&mut sheet, &layout, row, col, &thumb);
            drop(sheet);
            progress.inc(1);
            Ok(())
        })?;
    progress.finish();

    let mut sheet = sheet.into_inner().unwrap_or_else(|e| e.into_inner());
    for (_, row, col, lines) in &cells {
        put_label(&mut sheet, &layout, *row, *col, lines);
    }
    Ok(sheet)
}

/// An empty sheet of `layout`'s size.
pub fn blank(layout: &SheetLayout) -> RgbImage {
    let (w, h) = layout.size();
    RgbImage::from_pixel(w, h, image::Rgb(BACKGROUND))
}

/// A linear image (rows bottom first, as stored) as a `tw × th` thumbnail: box-filtered in linear
/// space, sRGB-encoded, rows top first.
pub fn thumbnail(img: &LinearImage, tw: u32, th: u32) -> Vec<[u8; 3]> {
    let lin: Vec<[f32; 3]> = img.texels.iter().map(|t| [t[0], t[1], t[2]]).collect();
    box_filter(&lin, img.width, img.height, tw, th)
        .into_iter()
        .map(|t| t.map(|c| srgb8(c, 1.0)))
        .collect()
}

/// Puts a [`thumbnail`] of `layout`'s size into cell (`row`, `col`).
pub fn put_thumbnail(
    sheet: &mut RgbImage,
    layout: &SheetLayout,
    row: u32,
    col: u32,
    thumb: &[[u8; 3]],
) {
    let (ox, oy) = layout.origin(row, col);
    for y in 0..layout.thumb_h {
        for x in 0..layout.thumb_w {
            let t = thumb[(y * layout.thumb_w + x) as usize];
            sheet.put_pixel(ox + x, oy + y, image::Rgb(t));
        }
    }
}

/// Writes `lines` (one or two, [`SheetLayout::label`]) under cell (`row`, `col`), clipped to its width.
pub fn put_label(sheet: &mut RgbImage, layout: &SheetLayout, row: u32, col: u32, lines: &[String]) {
    let sheet_h = sheet.height();
    let (ox, oy) = layout.origin(row, col);
    let clip = (ox as i64, ox as i64 + layout.thumb_w as i64);
    for (i, text) in lines.iter().enumerate() {
        let tx = ox as i64 + (layout.thumb_w as i64 - text_width(text, LABEL_SCALE) as i64) / 2;
        let ty = (oy + layout.thumb_h + 2 + i as u32 * LINE_H) as i64;
        draw_text(text, tx.max(clip.0), ty, LABEL_SCALE, |x, y, c| {
            if x >= clip.0 && x < clip.1 && y >= 0 && (y as u32) < sheet_h {
                let color = if c == 'θ' || c == 'φ' {
                    SYMBOL_COLOR
                } else {
                    LABEL_COLOR
                };
                sheet.put_pixel(x as u32, y as u32, image::Rgb(color));
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_take_two_lines_and_fewer_decimals_when_thumbnails_are_narrow() {
        let grid = AngleGrid::new(vec![5.625, 30.0], vec![0.0, 120.0]).unwrap();
        let wide = SheetLayout::new(64, 32, 200, &grid);
        assert_eq!((wide.label_lines, wide.thumb_h), (1, 100));
        assert_eq!(wide.label(30.0, 120.0), ["θ30 φ120"]);
        assert_eq!(wide.label(5.625, 0.0), ["θ5.625 φ0"]);
        let narrow = SheetLayout::new(64, 32, 30, &grid);
        assert_eq!(narrow.label_lines, 2);
        assert_eq!(narrow.label(5.625, 120.0), ["θ5.62", "φ120"]);
        assert_eq!(
            narrow.size(),
            (6 + 2 * 36, 6 + 3 * (15 + 2 * LINE_H + 2 + 6))
        );
    }

    #[test]
    fn box_filter_averages_and_flips_rows_to_top_first() {
        // 2×2 stored bottom first: bottom row 0, top row 1.
        let src = [[0.0; 3], [0.0; 3], [1.0; 3], [1.0; 3]];
        assert_eq!(box_filter(&src, 2, 2, 1, 1), vec![[0.5; 3]]);
        assert_eq!(box_filter(&src, 2, 2, 1, 2), vec![[1.0; 3], [0.0; 3]]);
    }
}
