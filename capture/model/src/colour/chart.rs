//! The ColorChecker Classic as the rig sees it: 24 patches in 6 columns × 4 rows, row 0 (dark skin …
//! bluish green) at the top, row 3 the neutrals from white to black; each patch a centred rectangle
//! of [`PATCH_FRACTION`] of its cell on the chart's black frame. `abtf simulate --colour-target` fills
//! the sample square with it; `abtf calibrate` reads each patch over the central
//! [`MEASURED_FRACTION`] of its cell, in the processed file (so every rotation and the whole
//! correction chain are in the measurement).
//!
//! A real chart is processed the same way: shoot it filling the ROI (or give its rectangle with
//! `abtf calibrate --chart`), square to the image, in any of the four quarter turns ([`Turn`]).

use super::delta_e::{d65_white, lab_from_xyz, Lab};
use super::spectral::{chart_patches, rec709_from_xyz, xyz_d65, Vec3};
use std::sync::OnceLock;

pub const COLUMNS: u32 = 6;
pub const ROWS: u32 = 4;
pub const PATCHES: usize = (COLUMNS * ROWS) as usize;
/// The patch's share of its cell's width and of its height.
pub const PATCH_FRACTION: f64 = 0.8;
/// The measured share of a cell's width and height (centred, inside the patch).
pub const MEASURED_FRACTION: f64 = 0.5;
/// Reflectance of the chart's black frame (spectrally flat).
pub const FRAME_REFLECTANCE: f64 = 0.03;
/// The chart's side as a share of the simulated sample square (`abtf simulate --colour-target`): the
/// default ROI is 0.45 / 0.69 of it, so the chart lies inside the ROI with room for a rotation centre
/// off by a tenth of the ROI.
pub const SIMULATED_CHART_FRACTION: f64 = 0.52;
/// The neutral patches (white 9.5 … black 2), whose colour the white balance makes neutral.
pub const NEUTRALS: std::ops::Range<usize> = 18..24;

/// How the chart lies in the processed target: turned clockwise by this many quarter turns from
/// upright (dark skin top left). `abtf calibrate` tries every turn and keeps the one whose patches read
/// as the chart's colours; `abtf simulate --chart-turn DEG` shoots a turned chart.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Turn(u32);

impl Turn {
    pub const ALL: [Turn; 4] = [Turn(0), Turn(1), Turn(2), Turn(3)];

    /// The turn of `deg` degrees clockwise (0, 90, 180 or 270).
    pub fn from_degrees(deg: u32) -> Option<Turn> {
        (deg % 90 == 0 && deg < 360).then_some(Turn(deg / 90))
    }

    pub fn degrees(self) -> u32 {
        90 * self.0
    }

    /// The grid as seen: (columns, rows).
    pub fn grid(self) -> (u32, u32) {
        if self.0 % 2 == 0 {
            (COLUMNS, ROWS)
        } else {
            (ROWS, COLUMNS)
        }
    }

    /// Where patch `p`'s cell lies in the grid as seen: (column, row from the top).
    pub fn cell(self, p: usize) -> (u32, u32) {
        let (r, c) = (p as u32 / COLUMNS, p as u32 % COLUMNS);
        match self.0 {
            0 => (c, r),
            1 => (ROWS - 1 - r, c),
            2 => (COLUMNS - 1 - c, ROWS - 1 - r),
            _ => (r, COLUMNS - 1 - c),
        }
    }

    /// Patch `p`'s cell in a chart lying so in the rectangle `rect` (x, y of the top-left corner,
    /// width, height; texels, y down): (x, y, width, height).
    pub fn cell_rect(self, rect: [f64; 4], p: usize) -> [f64; 4] {
        let ((cols, rows), (c, r)) = (self.grid(), self.cell(p));
        let (cw, ch) = (rect[2] / cols as f64, rect[3] / rows as f64);
        [rect[0] + c as f64 * cw, rect[1] + r as f64 * ch, cw, ch]
    }

    /// The upright chart's coordinates (s right, t up, in [0, 1]) of the point seen at (s, t) on the
    /// turned chart.
    pub fn upright(self, s: f64, t: f64) -> (f64, f64) {
        match self.0 {
            0 => (s, t),
            1 => (1.0 - t, s),
            2 => (1.0 - s, 1.0 - t),
            _ => (t, 1.0 - s),
        }
    }
}

/// How `abtf simulate --colour-target` lays the chart on the plate: turned, and with a patch torn off
/// (a damaged chart; the frame shows through).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ChartSetup {
    pub turn: Turn,
    /// The torn-off patch, 0-based in chart order.
    pub missing: Option<usize>,
}

/// The patch at chart coordinates (s, t) ∈ [0, 1)², s right and t up; `None` on the frame.
pub fn patch_at(s: f64, t: f64) -> Option<usize> {
    if !(0.0..1.0).contains(&s) || !(0.0..1.0).contains(&t) {
        return None;
    }
    let (cx, cy) = (s * COLUMNS as f64, (1.0 - t) * ROWS as f64);
    let (col, row) = (cx.floor(), cy.floor());
    let margin = (1.0 - PATCH_FRACTION) / 2.0;
    let inside = |f: f64| (margin..1.0 - margin).contains(&f);
    if inside(cx - col) && inside(cy - row) {
        Some((row as u32 * COLUMNS + col as u32) as usize)
    } else {
        None
    }
}

/// Each patch's colour under D65: linear Rec. 709 reflectance and CIELAB (D65 white).
pub fn references() -> &'static [(Vec3, Lab); PATCHES] {
    static R: OnceLock<[(Vec3, Lab); PATCHES]> = OnceLock::new();
    R.get_or_init(|| {
        let (_, spectra) = chart_patches();
        std::array::from_fn(|p| {
            let xyz = xyz_d65(&spectra[p]);
            (rec709_from_xyz(xyz), lab_from_xyz(xyz, d65_white()))
        })
    })
}

/// The patch names in chart order.
pub fn names() -> &'static [String] {
    chart_patches().0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_puts_dark_skin_top_left_and_black_bottom_right() {
        assert_eq!(patch_at(0.5 / 6.0, 1.0 - 0.5 / 4.0), Some(0));
        assert_eq!(patch_at(1.0 - 0.5 / 6.0, 0.5 / 4.0), Some(23));
        assert_eq!(patch_at(1.0 / 6.0, 0.5), None, "the frame between columns");
        assert_eq!(patch_at(1.0, 0.5), None);
    }

    #[test]
    fn every_turn_puts_each_patch_in_the_cell_it_names() {
        for turn in Turn::ALL {
            let (cols, rows) = turn.grid();
            for p in 0..PATCHES {
                let (c, r) = turn.cell(p);
                let s = (c as f64 + 0.5) / cols as f64;
                let t = 1.0 - (r as f64 + 0.5) / rows as f64;
                let (su, tu) = turn.upright(s, t);
                assert_eq!(patch_at(su, tu), Some(p), "{}° patch {p}", turn.degrees());
            }
            assert_eq!(Turn::from_degrees(turn.degrees()), Some(turn));
        }
        // A quarter turn clockwise: dark skin top right, the neutrals down the left from white.
        let q = Turn::from_degrees(90).unwrap();
        assert_eq!((q.cell(0), q.cell(18), q.grid()), ((3, 0), (0, 0), (4, 6)));
        assert_eq!(Turn::from_degrees(45), None);
        assert_eq!(Turn::from_degrees(360), None);
    }

    #[test]
    fn reference_colours_match_the_published_lab_of_ohtas_chart() {
        // Ohta's dark skin and white under D65, 2°: L* a* b* (37.30, 13.69, 15.57), (95.47, −0.36, 0.79)
        // (colour-science's sd_to_XYZ of the same table).
        let r = references();
        for (p, want) in [(0, [37.304, 13.690, 15.570]), (18, [95.465, -0.361, 0.793])] {
            let got = r[p].1;
            for k in 0..3 {
                assert!((got[k] - want[k]).abs() < 0.05, "patch {p}: {got:?}");
            }
        }
    }
}
