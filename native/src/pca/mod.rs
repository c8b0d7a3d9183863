//! The PCA representation (format 1.1, native/FORMAT.md § 12): a material as k basis functions of the
//! light direction, stored at the grid's nodes as a small θ × φ texture, and per-texel coefficients.
//!
//! Colour is decorrelated first (YCoCg, exactly invertible): luminance Y has `k` coefficients, each
//! chroma channel (Co, Cg) the first `k / 2`. For a light direction the ordinary lookup
//! ([`crate::lookup`]) gives taps (nodes and weights); the basis is interpolated with those weights and
//!
//! ```text
//! Y = Σ_j cY_j · b_j(L),  Co = Σ_{j < k/2} cCo_j · b_j(L),  Cg = Σ_{j < k/2} cCg_j · b_j(L)
//! ```
//!
//! turned back into RGB and clamped: the result is never negative, NaN or infinite, whatever the file
//! holds. Because everything is linear, this equals interpolating the reconstructed layers with the
//! same taps — so every lookup rule (pole, seam, grazing fade, horizon) carries over unchanged.
//!
//! Layout: coefficient slices (the file's layers) `0 .. k/4` hold Y coefficients 4 at a time; slices
//! `k/4 .. k/2` hold (Co\[2s\], Co\[2s + 1\], Cg\[2s\], Cg\[2s + 1\]). The basis texture has `k / 4`
//! RGBA16F slices of `rows × cols` texels: row 0 is the pole node (its value repeated), row 1 + r the
//! r-th ring node (rings with θ > 0), column p the azimuth p and column P a copy of column 0, so a GPU
//! can fetch any bilinear 2 × 2 neighbourhood of the lookup — across the φ seam too — with one
//! hardware-filtered sample ([`basis_coord`]).

use crate::error::{Error, Result};
use crate::grid::AngleGrid;
use crate::lookup::Taps;
use crate::texel::TexelFormat;
use half::f16;

/// Texel-format code of a PCA file whose coefficient slices are RGBA16F.
pub const TEXEL_PCA_HALF: u32 = 16;
/// Texel-format code of a PCA file whose coefficient slices are RGBA8 (linear) with a per-component
/// scale and offset.
pub const TEXEL_PCA_UNORM8: u32 = 17;
/// The required chunk holding the basis and the coefficient decoding.
pub const TAG_PCA: [u8; 4] = *b"PCAB";
/// Bytes before the decode tables in the PCAB chunk.
pub const PCA_HEADER_LEN: usize = 24;
/// The colour transform code of YCoCg.
pub const COLOR_YCOCG: u32 = 1;
/// The most basis functions a file may have (the HLSL include handles up to 16).
pub const MAX_BASIS: u32 = 64;
/// The largest finite binary16 value: decode tables and reconstructions stay within ±this.
pub const HALF_MAX: f32 = 65504.0;

/// How coefficient slices are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CoefficientFormat {
    /// RGBA16F: decoded value = offset + scale × half (the writer stores scale 1, offset 0).
    Half,
    /// RGBA8 linear: decoded value = offset + scale × (byte / 255).
    Unorm8,
}

impl CoefficientFormat {
    /// The file's texel-format code.
    pub fn code(self) -> u32 {
        match self {
            CoefficientFormat::Half => TEXEL_PCA_HALF,
            CoefficientFormat::Unorm8 => TEXEL_PCA_UNORM8,
        }
    }

    /// The format for a texel-format code, or `None` for a raw-layer code.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            TEXEL_PCA_HALF => Some(CoefficientFormat::Half),
            TEXEL_PCA_UNORM8 => Some(CoefficientFormat::Unorm8),
            _ => None,
        }
    }

    /// How the slices' texels are encoded (the GPU texture format).
    pub fn storage(self) -> TexelFormat {
        match self {
            CoefficientFormat::Half => TexelFormat::Rgba16Float,
            CoefficientFormat::Unorm8 => TexelFormat::Rgba8Unorm,
        }
    }

    /// "f16" or "u8".
    pub fn name(self) -> &'static str {
        match self {
            CoefficientFormat::Half => "f16",
            CoefficientFormat::Unorm8 => "u8",
        }
    }
}

/// What a file stores: measured layers, or a PCA of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Representation {
    /// One image per measured direction (format 1.0).
    Raw(TexelFormat),
    /// One image per measured direction in BC7 / BC6H blocks (format 1.2, [`crate::block`]).
    Block(crate::block::BlockFormat),
    /// `basis` basis functions with coefficients in `coefficients` (format 1.1).
    Pca {
        basis: u32,
        coefficients: CoefficientFormat,
    },
}

impl Representation {
    /// Every representation the report and tests sweep: the raw formats, the block formats, then PCA
    /// with 4, 8, 12, 16 basis functions in each coefficient format.
    pub fn all() -> Vec<Representation> {
        let mut v: Vec<_> = TexelFormat::ALL
            .iter()
            .map(|&f| Representation::Raw(f))
            .collect();
        v.extend(crate::block::BlockFormat::ALL.map(Representation::Block));
        for coefficients in [CoefficientFormat::Half, CoefficientFormat::Unorm8] {
            for basis in [4, 8, 12, 16] {
                v.push(Representation::Pca {
                    basis,
                    coefficients,
                });
            }
        }
        v
    }

    /// The CLI name: "rgba8-srgb", "rgba8", "rgba16f", "bc7", "bc7-srgb", "bc6h", or "pca{k}-f16" /
    /// "pca{k}-u8".
    pub fn name(self) -> String {
        match self {
            Representation::Raw(f) => f.name().to_string(),
            Representation::Block(f) => f.name().to_string(),
            Representation::Pca {
                basis,
                coefficients,
            } => format!("pca{basis}-{}", coefficients.name()),
        }
    }

    /// Parses [`Representation::name`]'s output.
    pub fn parse(s: &str) -> Result<Representation> {
        if let Some(f) = TexelFormat::ALL.iter().find(|f| f.name() == s) {
            return Ok(Representation::Raw(*f));
        }
        if let Some(f) = crate::block::BlockFormat::ALL
            .iter()
            .find(|f| f.name() == s)
        {
            return Ok(Representation::Block(*f));
        }
        let bad = || {
            Error::invalid(format!(
                "unknown representation `{s}` (rgba8-srgb, rgba8, rgba16f, bc7, bc7-srgb, bc6h, or \
                 pcaK-f16 / pcaK-u8 with K a multiple of 4 from 4 to {MAX_BASIS}, e.g. pca8-f16)"
            ))
        };
        let rest = s.strip_prefix("pca").ok_or_else(bad)?;
        let (k, c) = rest.split_once('-').ok_or_else(bad)?;
        let basis: u32 = k.parse().map_err(|_| bad())?;
        let coefficients = match c {
            "f16" => CoefficientFormat::Half,
            "u8" => CoefficientFormat::Unorm8,
            _ => return Err(bad()),
        };
        if basis == 0 || basis % 4 != 0 || basis > MAX_BASIS {
            return Err(bad());
        }
        Ok(Representation::Pca {
            basis,
            coefficients,
        })
    }
}

/// The parsed PCAB chunk: the basis at the grid's nodes and the coefficient decoding.
#[derive(Clone, Debug, PartialEq)]
pub struct PcaBasis {
    basis_count: u32,
    rows: u32,
    cols: u32,
    phi_count: u32,
    /// 1 when the grid's first ring is at θ = 0 (that ring is the pole node, not a row).
    first_ring: u32,
    pole_layer: u32,
    format: CoefficientFormat,
    /// Per coefficient slice and component: decoded = offset + scale × stored.
    scale: Vec<f32>,
    offset: Vec<f32>,
    /// The basis texture as stored (RGBA16F, `basis_count / 4` slices × rows × cols).
    texture: Vec<u8>,
    /// The same, decoded: `[slice][row][col][component]`.
    values: Vec<f32>,
}

/// Rows of the basis texture for `grid`: the pole row and one per ring with θ > 0.
pub fn basis_rows(grid: &AngleGrid) -> u32 {
    let first = u32::from(grid.theta_deg()[0] == 0.0);
    1 + grid.theta_count() - first
}

/// Length in bytes of a PCAB chunk for `basis_count` functions on `grid`.
pub fn chunk_len(grid: &AngleGrid, basis_count: u32) -> u64 {
    let slices = basis_count as u64 / 2;
    let texels = (basis_count as u64 / 4) * basis_rows(grid) as u64 * (grid.phi_count() as u64 + 1);
    PCA_HEADER_LEN as u64 + 32 * slices + 8 * texels
}

/// The largest PCAB chunk a file on `grid` may have (with [`MAX_BASIS`] functions).
pub fn max_chunk_len(grid: &AngleGrid) -> u64 {
    chunk_len(grid, MAX_BASIS)
}

impl PcaBasis {
    /// Builds a basis from node values `nodes[j][d]` (node d = 0 the pole, 1 + r·P + p ring node r at
    /// azimuth p) rounded to binary16, with the given decode tables (4 per coefficient slice).
    pub fn from_nodes(
        grid: &AngleGrid,
        nodes: &[Vec<f64>],
        format: CoefficientFormat,
        scale: Vec<f32>,
        offset: Vec<f32>,
    ) -> Result<PcaBasis> {
        let k = nodes.len() as u32;
        let rows = basis_rows(grid);
        let p = grid.phi_count();
        let cols = p + 1;
        let d = (rows - 1) as usize * p as usize + 1;
        if nodes.iter().any(|n| n.len() != d) {
            return Err(Error::invalid(format!(
                "every basis function needs {d} node values"
            )));
        }
        let mut texture = Vec::with_capacity(8 * (k / 4 * rows * cols) as usize);
        for s in 0..k / 4 {
            for r in 0..rows {
                for c in 0..cols {
                    let node = if r == 0 {
                        0
                    } else {
                        1 + (r - 1) as usize * p as usize + (c % p) as usize
                    };
                    for comp in 0..4 {
                        let v = nodes[(4 * s + comp) as usize][node] as f32;
                        let v = v.clamp(-HALF_MAX, HALF_MAX);
                        texture.extend_from_slice(&f16::from_f32(v).to_le_bytes());
                    }
                }
            }
        }
        let mut bytes = Vec::new();
        for v in [k, k / 2, COLOR_YCOCG, rows, cols, 0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        for v in scale.iter().chain(&offset) {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&texture);
        PcaBasis::parse(&bytes, grid, k / 2, format)
    }

    /// Parses and checks a PCAB chunk for a file on `grid` with `slices` coefficient slices.
    pub fn parse(
        b: &[u8],
        grid: &AngleGrid,
        slices: u32,
        format: CoefficientFormat,
    ) -> Result<PcaBasis> {
        let bad = |m: String| Error::format(format!("chunk PCAB: {m}"));
        if b.len() < PCA_HEADER_LEN {
            return Err(bad(format!("{} bytes, shorter than its header", b.len())));
        }
        let u = |i: usize| u32::from_le_bytes(b[4 * i..4 * i + 4].try_into().unwrap());
        let (k, chroma, color, rows, cols, reserved) = (u(0), u(1), u(2), u(3), u(4), u(5));
        if k == 0 || k % 4 != 0 || k > MAX_BASIS {
            return Err(bad(format!(
                "{k} basis functions (a multiple of 4, at most {MAX_BASIS})"
            )));
        }
        if chroma != k / 2 {
            return Err(Error::Unsupported(format!(
                "chunk PCAB: {chroma} chroma basis functions for {k} (this reader knows k / 2)"
            )));
        }
        if color != COLOR_YCOCG {
            return Err(Error::Unsupported(format!(
                "chunk PCAB: colour transform {color} (this reader knows 1 = YCoCg)"
            )));
        }
        if reserved != 0 {
            return Err(bad(format!("reserved field {reserved} (must be 0)")));
        }
        if slices != k / 2 {
            return Err(bad(format!(
                "{slices} coefficient layers; {k} basis functions need {}",
                k / 2
            )));
        }
        if rows != basis_rows(grid) || cols != grid.phi_count() + 1 {
            return Err(bad(format!(
                "a {cols}×{rows} basis texture; the grid needs {}×{}",
                grid.phi_count() + 1,
                basis_rows(grid)
            )));
        }
        let expected = chunk_len(grid, k);
        if b.len() as u64 != expected {
            return Err(bad(format!("{} bytes; expected {expected}", b.len())));
        }
        let floats = |from: usize, n: usize| -> Vec<f32> {
            b[from..from + 4 * n]
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                .collect()
        };
        let n = 4 * slices as usize;
        let scale = floats(PCA_HEADER_LEN, n);
        let offset = floats(PCA_HEADER_LEN + 4 * n, n);
        if let Some(i) = scale
            .iter()
            .chain(&offset)
            .position(|v| !(v.is_finite() && v.abs() <= HALF_MAX))
        {
            return Err(bad(format!(
                "decode table entry {i} is not a finite value within ±{HALF_MAX}"
            )));
        }
        let texture = b[PCA_HEADER_LEN + 8 * n..].to_vec();
        // NaN or infinite halves read as 0, like raw RGBA16F texels.
        let values = texture
            .chunks_exact(2)
            .map(|c| {
                let v = f16::from_le_bytes([c[0], c[1]]).to_f32();
                if v.is_finite() {
                    v
                } else {
                    0.0
                }
            })
            .collect();
        Ok(PcaBasis {
            basis_count: k,
            rows,
            cols,
            phi_count: grid.phi_count(),
            first_ring: u32::from(grid.theta_deg()[0] == 0.0),
            pole_layer: grid.pole_node(),
            format,
            scale,
            offset,
            texture,
            values,
        })
    }

    /// The chunk's bytes (what [`PcaBasis::parse`] reads).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let k = self.basis_count;
        for v in [k, k / 2, COLOR_YCOCG, self.rows, self.cols, 0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        for v in self.scale.iter().chain(&self.offset) {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&self.texture);
        bytes
    }

    /// k, the number of basis functions (luminance uses all, each chroma channel the first k / 2).
    pub fn basis_count(&self) -> u32 {
        self.basis_count
    }
    /// Coefficient slices (the file's layers): k / 2.
    pub fn slice_count(&self) -> u32 {
        self.basis_count / 2
    }
    /// Basis texture slices (RGBA16F): k / 4.
    pub fn basis_slices(&self) -> u32 {
        self.basis_count / 4
    }
    /// Basis texture height: the pole row plus one row per ring node.
    pub fn rows(&self) -> u32 {
        self.rows
    }
    /// Basis texture width: the azimuths plus a copy of the first.
    pub fn cols(&self) -> u32 {
        self.cols
    }
    pub fn format(&self) -> CoefficientFormat {
        self.format
    }
    /// Per coefficient slice and component (4 per slice): decoded = offset + scale × stored.
    pub fn decode_scale(&self) -> &[f32] {
        &self.scale
    }
    pub fn decode_offset(&self) -> &[f32] {
        &self.offset
    }
    /// The basis texture as stored: RGBA16F little-endian, slice-major, rows bottom (pole) first.
    pub fn texture(&self) -> &[u8] {
        &self.texture
    }

    /// Basis function `j` at texture texel (row, col).
    #[inline]
    pub fn value(&self, j: u32, row: u32, col: u32) -> f32 {
        let at = (((j / 4) * self.rows + row) * self.cols + col) * 4 + j % 4;
        self.values[at as usize]
    }

    /// The basis-texture texel (row, col) of a lookup tap's layer.
    #[inline]
    pub fn node_of(&self, layer: u32) -> (u32, u32) {
        if layer >= self.pole_layer {
            return (0, 0);
        }
        let (t, p) = (layer / self.phi_count, layer % self.phi_count);
        if t < self.first_ring {
            (0, 0)
        } else {
            (1 + t - self.first_ring, p)
        }
    }

    /// Every basis function at the direction the taps describe: Σ weight × node value, exactly.
    pub fn interpolate(&self, taps: &Taps, out: &mut [f32]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for (layer, w) in taps.iter() {
            let (r, c) = self.node_of(layer);
            for (j, o) in out.iter_mut().enumerate().take(self.basis_count as usize) {
                *o += w * self.value(j as u32, r, c);
            }
        }
    }

    /// Decodes the stored components of coefficient slice `slice` (linear, as sampled).
    #[inline]
    pub fn decode(&self, slice: u32, stored: [f32; 4]) -> [f32; 4] {
        let at = 4 * slice as usize;
        let (o, k) = (&self.offset[at..at + 4], &self.scale[at..at + 4]);
        // Written out (not `array::map`, which the compiler leaves as a call in hot loops).
        [
            o[0] + k[0] * stored[0],
            o[1] + k[1] * stored[1],
            o[2] + k[2] * stored[2],
            o[3] + k[3] * stored[3],
        ]
    }

    /// Linear RGB from decoded coefficients (`2k` values: k for Y, then k / 2 Co and k / 2 Cg in slice
    /// order, as [`PcaBasis::decode`] gives them) and interpolated basis values: never negative, NaN or
    /// infinite.
    pub fn reconstruct(&self, coeffs: &[[f32; 4]], basis: &[f32]) -> [f32; 3] {
        let mut acc = [0.0f32; 3];
        for (s, &c) in coeffs.iter().enumerate().take(self.slice_count() as usize) {
            self.accumulate(s as u32, c, basis, &mut acc);
        }
        PcaBasis::finish(acc)
    }

    /// One coefficient slice's share of [`PcaBasis::reconstruct`]: adds slice `slice`'s decoded
    /// coefficients `c` times the basis to the running (Y, Co, Cg) in `acc`. Starting from zeros and
    /// adding slices 0, 1, … in order, then [`PcaBasis::finish`], is `reconstruct` to the bit (the same
    /// operations in the same order): what lets a node be reconstructed one slice at a time
    /// ([`crate::source::NodeSource`]) without every slice in memory.
    #[inline]
    pub fn accumulate(&self, slice: u32, c: [f32; 4], basis: &[f32], acc: &mut [f32; 3]) {
        let q = self.basis_count / 4;
        if slice < q {
            let s = slice as usize;
            for (k, &ck) in c.iter().enumerate() {
                acc[0] += ck * basis[4 * s + k];
            }
        } else {
            let s = (slice - q) as usize;
            let (b0, b1) = (basis[2 * s], basis[2 * s + 1]);
            acc[1] += c[0] * b0 + c[1] * b1;
            acc[2] += c[2] * b0 + c[3] * b1;
        }
    }

    /// The end of [`PcaBasis::reconstruct`]: (Y, Co, Cg) summed over every slice → linear RGB, never
    /// negative, NaN or infinite.
    #[inline]
    pub fn finish(acc: [f32; 3]) -> [f32; 3] {
        ycocg_to_rgb(acc).map(clamp_radiance)
    }
}

/// Linear RGB → YCoCg (Y = R/4 + G/2 + B/4, Co = (R − B)/2, Cg = −R/4 + G/2 − B/4).
pub fn rgb_to_ycocg(c: [f32; 3]) -> [f32; 3] {
    [
        0.25 * c[0] + 0.5 * c[1] + 0.25 * c[2],
        0.5 * (c[0] - c[2]),
        -0.25 * c[0] + 0.5 * c[1] - 0.25 * c[2],
    ]
}

/// YCoCg → linear RGB (the exact inverse of [`rgb_to_ycocg`]).
pub fn ycocg_to_rgb(c: [f32; 3]) -> [f32; 3] {
    let t = c[0] - c[2];
    [t + c[1], c[0] + c[2], t - c[1]]
}

/// A reconstructed value made safe: NaN and negatives become 0, anything above [`HALF_MAX`] is
/// [`HALF_MAX`]. (`x > 0` is false for NaN.)
#[inline]
pub fn clamp_radiance(x: f32) -> f32 {
    if x > 0.0 {
        x.min(HALF_MAX)
    } else {
        0.0
    }
}

/// Where a GPU samples the basis texture for a set of taps: one hardware-bilinear sample at texel
/// coordinates (`col + 0.5 + col_frac`, `row + 0.5 + row_frac`), times `scale`. Mirrors
/// `AbtfPcaBasisCoord` in shaders/abtf_pca.hlsl.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasisCoord {
    pub row: u32,
    pub row_frac: f32,
    pub col: u32,
    pub col_frac: f32,
    pub scale: f32,
}

/// The basis-texture coordinate for the taps of a Nearest or Bilinear lookup (which emit the pole
/// first, then per ring the azimuth pair (p0, p1) in bracket order), or `None` when the taps weigh
/// nothing. Sampling there and multiplying by `scale` equals [`PcaBasis::interpolate`] up to rounding.
pub fn basis_coord(taps: &Taps, grid: &AngleGrid) -> Option<BasisCoord> {
    let sum: f32 = taps.iter().map(|(_, w)| w).sum();
    if sum.is_nan() || sum <= 0.0 {
        return None;
    }
    let p = grid.phi_count();
    let pole = grid.pole_node();
    let first = u32::from(grid.theta_deg()[0] == 0.0);
    let row_of = |l: u32| {
        if l >= pole || l / p < first {
            0
        } else {
            l / p - first + 1
        }
    };
    let mut row = u32::MAX;
    for (l, _) in taps.iter() {
        row = row.min(row_of(l));
    }
    let hi: f32 = taps
        .iter()
        .filter(|&(l, _)| row_of(l) > row)
        .map(|(_, w)| w)
        .sum();
    // The φ pair of the highest ring with weight (or of any ring when all are at weight 0).
    let ring_taps: Vec<(u32, f32)> = taps.iter().filter(|&(l, _)| l < pole).collect();
    let (mut col, mut col_frac) = (0, 0.0);
    if let Some(&(l0, _)) = ring_taps.first() {
        let top = ring_taps.iter().map(|&(l, _)| row_of(l)).max().unwrap();
        let pick = |r: u32| -> Vec<(u32, f32)> {
            ring_taps
                .iter()
                .copied()
                .filter(|&(l, _)| row_of(l) == r)
                .collect()
        };
        let mut pair = pick(top);
        if pair.iter().map(|&(_, w)| w).sum::<f32>() <= 0.0 {
            pair = pick(row_of(l0));
        }
        col = pair[0].0 % p;
        if pair.len() > 1 {
            let s = pair[0].1 + pair[1].1;
            if s > 0.0 {
                col_frac = pair[1].1 / s;
            }
        }
    }
    Some(BasisCoord {
        row,
        row_frac: hi / sum,
        col,
        col_frac,
        scale: sum,
    })
}

impl PcaBasis {
    /// Basis function `j` sampled bilinearly at `coord` (clamped to the texture's edge), times
    /// `coord.scale`: what the GPU's one filtered sample gives.
    pub fn sample_bilinear(&self, j: u32, coord: &BasisCoord) -> f32 {
        let r1 = (coord.row + 1).min(self.rows - 1);
        let c1 = (coord.col + 1).min(self.cols - 1);
        let (fr, fc) = (coord.row_frac, coord.col_frac);
        let a = self.value(j, coord.row, coord.col);
        let b = self.value(j, coord.row, c1);
        let c = self.value(j, r1, coord.col);
        let d = self.value(j, r1, c1);
        let lo = a + (b - a) * fc;
        let hi = c + (d - c) * fc;
        coord.scale * (lo + (hi - lo) * fr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lookup::Interpolation;

    #[test]
    fn ycocg_round_trips_and_reconstruction_clamps() {
        let c = [0.3, 0.7, 0.1];
        let back = ycocg_to_rgb(rgb_to_ycocg(c));
        for i in 0..3 {
            assert!((back[i] - c[i]).abs() < 1e-7);
        }
        assert_eq!(clamp_radiance(f32::NAN), 0.0);
        assert_eq!(clamp_radiance(-1.0), 0.0);
        assert_eq!(clamp_radiance(f32::INFINITY), HALF_MAX);
    }

    #[test]
    fn representation_names_round_trip() {
        for r in Representation::all() {
            assert_eq!(Representation::parse(&r.name()).unwrap(), r);
        }
        for bad in [
            "pca", "pca3-f16", "pca8", "pca8-f32", "pca0-u8", "pca68-u8", "bc5", "bc7srgb",
        ] {
            assert!(Representation::parse(bad).is_err(), "{bad}");
        }
    }

    /// `reconstruct` (one slice at a time through `accumulate`, then `finish`) is the formula it
    /// replaced — Y over the first k / 4 slices, then Co and Cg — to the bit, for k = 4 … 64.
    #[test]
    fn slice_by_slice_reconstruction_is_the_whole_formula_to_the_bit() {
        fn whole(q: usize, coeffs: &[[f32; 4]], basis: &[f32]) -> [f32; 3] {
            let (mut y, mut co, mut cg) = (0.0f32, 0.0f32, 0.0f32);
            for s in 0..q {
                for c in 0..4 {
                    y += coeffs[s][c] * basis[4 * s + c];
                }
            }
            for s in 0..q {
                let c = coeffs[q + s];
                let (b0, b1) = (basis[2 * s], basis[2 * s + 1]);
                co += c[0] * b0 + c[1] * b1;
                cg += c[2] * b0 + c[3] * b1;
            }
            ycocg_to_rgb([y, co, cg]).map(clamp_radiance)
        }
        let grid = AngleGrid::uniform(8, 12).unwrap();
        let d = (basis_rows(&grid) - 1) as usize * grid.phi_count() as usize + 1;
        let mut seed = 0x9E37_79B9u32;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        for k in (4..=MAX_BASIS).step_by(4) {
            let nodes: Vec<Vec<f64>> = (0..k)
                .map(|_| (0..d).map(|_| next() as f64).collect())
                .collect();
            let s = (k / 2) as usize;
            let pca = PcaBasis::from_nodes(
                &grid,
                &nodes,
                CoefficientFormat::Half,
                vec![1.0; 4 * s],
                vec![0.0; 4 * s],
            )
            .unwrap();
            for _ in 0..500 {
                let coeffs: Vec<[f32; 4]> = (0..s)
                    .map(|_| [next(), next(), next(), next()].map(|x| x * 3.0))
                    .collect();
                let basis: Vec<f32> = (0..k).map(|_| next()).collect();
                let want = whole(k as usize / 4, &coeffs, &basis);
                assert_eq!(
                    pca.reconstruct(&coeffs, &basis).map(f32::to_bits),
                    want.map(f32::to_bits)
                );
            }
        }
    }

    /// The GPU's single filtered sample at `basis_coord` equals the per-tap sum, on every grid shape.
    #[test]
    fn one_bilinear_basis_sample_equals_the_tap_sum() {
        let grids = [
            AngleGrid::uniform(5, 8).unwrap(),
            AngleGrid::new(vec![0.0, 30.0, 60.0], vec![0.0, 90.0, 180.0, 270.0]).unwrap(),
            AngleGrid::new(vec![7.5, 41.0, 80.0], vec![15.0, 100.0, 290.5]).unwrap(),
            AngleGrid::new(vec![10.0, 35.0], vec![42.0]).unwrap(),
            AngleGrid::new(vec![50.0], vec![0.0, 180.0]).unwrap(),
            AngleGrid::new(vec![15.0, 90.0], vec![0.0, 120.0, 240.0]).unwrap(),
            AngleGrid::new(vec![0.0], vec![0.0, 120.0, 240.0]).unwrap(),
        ];
        for grid in grids {
            let d = (basis_rows(&grid) - 1) as usize * grid.phi_count() as usize + 1;
            let nodes: Vec<Vec<f64>> = (0..8)
                .map(|j| {
                    (0..d)
                        .map(|i| ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.3)
                        .collect()
                })
                .collect();
            let pca = PcaBasis::from_nodes(
                &grid,
                &nodes,
                CoefficientFormat::Half,
                vec![1.0; 16],
                vec![0.0; 16],
            )
            .unwrap();
            let mut out = [0.0f32; 8];
            for i in 0..4000 {
                let t = (i as f64 * 0.618_034).fract() * 92.0 - 1.0;
                let ph = (i as f64 * 0.414_213_5).fract() * 360.0;
                for mode in [Interpolation::Nearest, Interpolation::Bilinear] {
                    let taps = grid.lookup_angles(
                        crate::lookup::Angles {
                            theta_deg: t,
                            phi_deg: ph,
                        },
                        mode,
                    );
                    pca.interpolate(&taps, &mut out);
                    match basis_coord(&taps, &grid) {
                        None => assert!(out.iter().all(|&v| v == 0.0)),
                        Some(c) => {
                            for (j, &o) in out.iter().enumerate() {
                                let s = pca.sample_bilinear(j as u32, &c);
                                assert!(
                                    (s - o).abs() < 1e-5,
                                    "{grid:?} θ {t} φ {ph} {mode:?} j {j}: {s} vs {o} ({c:?}, {taps:?})"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}
