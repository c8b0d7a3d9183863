//! `abtf tile IN --out OUT [--method wrap|wang] [--band B] [--tile T] [--seed S] [--json]`: a
//! material that covers a large surface from a small sample without a seam at every tile border
//! (`wrap`) and without a visible grid of repeats (`wang`) — issue 11.
//!
//! A BTF's cut must be right under every light, so the seam is chosen on a per-texel feature vector
//! that spans the layers — the linear RGB of up to [`FEATURE_NODES`] nodes spread evenly over the grid
//! — and the same geometric operation is applied to every layer.
//!
//! **wrap**: on each axis the last `B` columns (rows) of the sample overlap its first `B`; a
//! minimum-error boundary cut through that band (Efros & Freeman 2001: dynamic programming over a
//! connected path, the 1-D case of Kwatra et al. 2003's graph cut) decides, per row (column), where the
//! tile switches from the overlapping end to the start. The tile is `B` texels smaller per axis; its
//! right edge continues into its left edge as the sample itself did (they were neighbours), and the
//! only new adjacencies are along the cut, where the two copies agree best. Every output texel is a copy
//! of one source texel: its response under every light is a measured texel's, never a blend.
//!
//! **wang**: a set of 16 Wang tiles (two edge colours per axis; Cohen et al. 2003) of `T × T`
//! texels, stored as the 4 × 4 atlas of [`abtf::tiling`] (Wei 2004's packing: every atlas neighbour
//! has a matching edge, so the atlas itself wraps and its filtering across tile edges reads what a
//! layout neighbour would). Each edge colour is a `T × T` sub-region of the sample centred on the edge
//! (Cohen's diamond): a tile's texels near its top edge come from the top colour's region, those of
//! the tile above near its bottom edge from the same region on the other side of the centre line — so
//! every tile border is two neighbouring source texels. Inside a tile, the four edge regions meet along
//! minimum-error cuts near the diagonals (dynamic programming over anti-diagonals, pinned at the centre
//! and the corners), and a fifth region, the tile's own, is pasted over the middle along a
//! minimum-error closed cut (a ring DP in square polar coordinates): that is what keeps neighbouring
//! tiles from sharing most of their texels, i.e. what removes the repetition. The sub-regions are
//! chosen by a seeded genetic search ("genetic variation of subregion-based texture composition", the
//! seed paper's future work): a population of edge-region placements evolves by crossover and
//! mutation toward the least total cut error, plus a penalty for regions whose centre lines (the
//! layout's tile borders, repeated all over the surface) are atypical of the sample; each tile's own
//! region is the cheapest of 24 seeded candidates kept half a tile from the regions already taken.
//! Every texel is still a copy of one source texel.
//!
//! Measures (reported, and checked by the tests), on an 8 × 8 layout of tiles over the feature vector:
//! - seam visibility: the mean squared difference of neighbouring texels across tile borders ÷ the
//!   same inside tiles; 1 where a border looks like any other pair of neighbours, far above 1 for a
//!   plainly repeated photograph;
//! - repetition: the normalised autocorrelation (Pearson, mean removed) of the layout with itself
//!   shifted by one tile period, averaged over x and y: 1.0 for plain repetition (and for `wrap`, which
//!   is periodic), low for a layout that does not repeat.

use abtf::{MaterialFile, NodeSource, WriteOptions, Writer};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::progress::Progress;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Nodes whose RGB make up a texel's feature vector (at most).
pub const FEATURE_NODES: u32 = 16;

/// What `abtf tile` did.
#[derive(Clone, Debug, Serialize)]
pub struct TileReport {
    pub method: &'static str,
    pub input: String,
    pub output: String,
    /// Source and output material size, texels (for `wang` the output is the 4 × 4 atlas).
    pub source_size: [u32; 2],
    pub output_size: [u32; 2],
    /// One surface tile, texels (`wrap`: the whole output; `wang`: one atlas tile).
    pub tile_size: [u32; 2],
    /// Distinct tiles: 1 (`wrap`) or 16 (`wang`).
    pub tiles: u32,
    /// Overlap band, texels, per axis [x, y] (`wrap`; 0 for `wang`).
    pub band: [u32; 2],
    /// One surface tile's physical size, mm (the source's mm per texel × the tile's texels).
    pub tile_size_mm: [f64; 2],
    /// The seed of the search (`wang`) and of the measured layout.
    pub seed: u32,
    /// Seam visibility and repetition (module doc) of the source repeated as it is, and of the result,
    /// on an 8 × 8 layout.
    pub seam_visibility_plain: f64,
    pub seam_visibility: f64,
    pub repetition_plain: f64,
    pub repetition: f64,
    /// `wrap`: the repetition of the tile under stochastic hex tiling (render `--stochastic`, the
    /// ABTF_TILING_HEX keyword) with the report's seed; None for `wang` (laid out by its own hash).
    pub repetition_stochastic: Option<f64>,
    /// `wrap`: under hex tiling, the RMS difference between a blended texel and its dominant tap's
    /// own texel ÷ the features' RMS spread (angular consistency of the blend; 0 = a measured lobe).
    pub stochastic_lobe_error: Option<f64>,
    /// A BC source's blocks: how many the tile copied unchanged and how many it had to re-encode.
    pub blocks: BlockCopies,
    /// Wall time of the whole command (reading, search, writing), seconds, and per megatexel × layer
    /// of the source (informative; the benchmarks are in docs/benchmarks.md).
    pub seconds: f64,
    pub us_per_megatexel_layer: f64,
}

/// Per-texel features of a `w × h` material: `dims` floats a texel, rows bottom first.
struct Features {
    w: usize,
    h: usize,
    dims: usize,
    data: Vec<f32>,
}

impl Features {
    fn of(src: &NodeSource<'_>, nodes: &[u32]) -> Result<Features> {
        let (w, h) = src.size();
        let (w, h) = (w as usize, h as usize);
        let dims = nodes.len() * 3;
        let mut data = vec![0f32; w * h * dims];
        for (k, &n) in nodes.iter().enumerate() {
            let img = src
                .node(n)
                .context("reading a node for the seam features")?;
            for (i, t) in img.texels.iter().enumerate() {
                data[i * dims + k * 3..i * dims + k * 3 + 3].copy_from_slice(&t[..3]);
            }
        }
        Ok(Features { w, h, dims, data })
    }

    fn at(&self, x: usize, y: usize) -> &[f32] {
        let i = (y * self.w + x) * self.dims;
        &self.data[i..i + self.dims]
    }

    /// The mean squared feature difference of horizontally and vertically neighbouring texels.
    fn mean_neighbour_dist(&self) -> f64 {
        let (mut sum, mut n) = (0f64, 0u64);
        for y in 0..self.h {
            for x in 0..self.w {
                if x + 1 < self.w {
                    sum += self.dist((x, y), (x + 1, y));
                    n += 1;
                }
                if y + 1 < self.h {
                    sum += self.dist((x, y), (x, y + 1));
                    n += 1;
                }
            }
        }
        sum / n.max(1) as f64
    }

    /// The mean squared feature difference across the centre line of an edge region centred at `c`
    /// of half side `half`: between rows c.1 − 1 and c.1 (`horizontal`) or columns c.0 − 1 and c.0.
    fn line_dist(&self, c: (usize, usize), half: usize, horizontal: bool) -> f64 {
        let sum: f64 = (0..2 * half)
            .map(|i| {
                if horizontal {
                    let x = c.0 - half + i;
                    self.dist((x, c.1 - 1), (x, c.1))
                } else {
                    let y = c.1 - half + i;
                    self.dist((c.0 - 1, y), (c.0, y))
                }
            })
            .sum();
        sum / (2 * half) as f64
    }

    fn dist(&self, a: (usize, usize), b: (usize, usize)) -> f64 {
        self.at(a.0, a.1)
            .iter()
            .zip(self.at(b.0, b.1))
            .map(|(p, q)| ((p - q) as f64).powi(2))
            .sum()
    }
}

/// Nodes spread evenly over the measured grid (every node when there are few).
fn feature_nodes(measured: u32) -> Vec<u32> {
    let n = measured.clamp(1, FEATURE_NODES);
    (0..n).map(|i| i * measured / n).collect()
}

/// The minimum-error connected cut through a band: `cost(i, t)` for band position `i < band` along
/// `t < len`; returns per `t` the first band position taken from the start copy (`0..=band - 1`).
fn min_cut(band: usize, len: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let mut acc = vec![0f64; band * len];
    for t in 0..len {
        for i in 0..band {
            let best = if t == 0 {
                0.0
            } else {
                let lo = i.saturating_sub(1);
                let hi = (i + 1).min(band - 1);
                (lo..=hi)
                    .map(|j| acc[(t - 1) * band + j])
                    .fold(f64::INFINITY, f64::min)
            };
            acc[t * band + i] = cost(i, t) + best;
        }
    }
    let mut cut = vec![0usize; len];
    let last = &acc[(len - 1) * band..];
    cut[len - 1] = (0..band)
        .min_by(|&a, &b| last[a].total_cmp(&last[b]))
        .unwrap_or(0);
    for t in (0..len - 1).rev() {
        let c = cut[t + 1];
        let lo = c.saturating_sub(1);
        let hi = (c + 1).min(band - 1);
        cut[t] = (lo..=hi)
            .min_by(|&a, &b| acc[t * band + a].total_cmp(&acc[t * band + b]))
            .unwrap_or(c);
    }
    cut
}

/// The wrap map: for each tile texel (x, y), the source texel it copies.
struct WrapMap {
    tw: usize,
    th: usize,
    src: Vec<(u32, u32)>,
}

/// [`min_cut`] restricted to cuts `1..band`: at least the first band position comes from the end copy
/// and at least the last from the start copy, so the tile's last column (row) continues into its first
/// exactly as in the sample.
fn inner_cut(band: usize, len: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    min_cut(band - 1, len, |i, t| cost(i + 1, t))
        .into_iter()
        .map(|c| c + 1)
        .collect()
}

fn wrap_map(f: &Features, bx: usize, by: usize) -> WrapMap {
    let (w, h) = (f.w, f.h);
    // Columns: the band's texel i is source column i (start copy) or w - bx + i (end copy); per row,
    // positions before the cut come from the end copy.
    let cut_x = inner_cut(bx, h, |i, y| f.dist((i, y), (w - bx + i, y)));
    let tw = w - bx;
    let col = |x: usize, y: usize| {
        if x < cut_x[y] {
            x + w - bx
        } else {
            x
        }
    };
    // Rows of the column-wrapped image, the same way.
    let cut_y = inner_cut(by, tw, |j, x| {
        f.dist((col(x, j), j), (col(x, h - by + j), h - by + j))
    });
    let th = h - by;
    let mut src = Vec::with_capacity(tw * th);
    for y in 0..th {
        for (x, &cy) in cut_y.iter().enumerate() {
            let sy = if y < cy { y + h - by } else { y };
            src.push((col(x, sy) as u32, sy as u32));
        }
    }
    WrapMap { tw, th, src }
}

/// Tiles per axis of the layout the measures use.
pub const MEASURE_LAYOUT: usize = 8;

/// The source texel each texel of a `cells × cells` layout of `tw × th` tiles shows (row-major, bottom
/// row first): cell (cx, cy) shows texel (x, y) as source texel `at(cx, cy, x, y)`.
fn layout(
    cells: usize,
    tw: usize,
    th: usize,
    at: impl Fn(usize, usize, usize, usize) -> (usize, usize),
) -> Vec<(usize, usize)> {
    let (lw, lh) = (cells * tw, cells * th);
    (0..lh)
        .flat_map(|y| (0..lw).map(move |x| (x, y)))
        .map(|(x, y)| at(x / tw, y / th, x % tw, y % th))
        .collect()
}

/// Seam visibility (module doc) of a layout (from [`layout`]) `cells` tiles wide: the mean squared
/// feature difference of neighbours across tile borders ÷ that of neighbours inside tiles.
fn seam_visibility(
    f: &Features,
    idx: &[(usize, usize)],
    cells: usize,
    tw: usize,
    th: usize,
) -> f64 {
    let (lw, lh) = (cells * tw, cells * th);
    let px = |x: usize, y: usize| idx[y * lw + x];
    let (mut inside, mut ni, mut border, mut nb) = (0f64, 0u64, 0f64, 0u64);
    for y in 0..lh {
        for x in 0..lw {
            let here = px(x, y);
            for (next, on_border) in [
                (x + 1 < lw).then(|| (px(x + 1, y), (x + 1) % tw == 0)),
                (y + 1 < lh).then(|| (px(x, y + 1), (y + 1) % th == 0)),
            ]
            .into_iter()
            .flatten()
            {
                let d = f.dist(here, next);
                if on_border {
                    (border, nb) = (border + d, nb + 1);
                } else {
                    (inside, ni) = (inside + d, ni + 1);
                }
            }
        }
    }
    let inside = inside / ni.max(1) as f64;
    let border = border / nb.max(1) as f64;
    if inside > 0.0 {
        border / inside
    } else if border > 0.0 {
        f64::INFINITY
    } else {
        1.0
    }
}

/// Seam visibility and repetition (module doc) of an 8 × 8 layout of `tw × th` tiles: cell (cx, cy)
/// shows texel (x, y) as source texel `at(cx, cy, x, y)`.
fn layout_measures(
    f: &Features,
    tw: usize,
    th: usize,
    at: impl Fn(usize, usize, usize, usize) -> (usize, usize),
) -> (f64, f64) {
    let n = MEASURE_LAYOUT;
    let idx = layout(n, tw, th, at);
    let seam = seam_visibility(f, &idx, n, tw, th);
    let lw = n * tw;
    let value = |x: usize, y: usize| {
        let p = idx[y * lw + x];
        f.at(p.0, p.1)
    };
    let (repetition, _) = period_correlation(lw, n * th, f.dims, tw, th, value);
    (seam, repetition)
}

/// Repetition (module doc) of the 8 × 8 layout of a `tw × th` tile under stochastic hex tiling
/// ([`abtf::tiling::hex_taps`], what `ABTF_TILING_HEX` draws): every layout texel is the weighted
/// blend of the tile's features at the three hex taps (bilinear, repeat), as a renderer samples it.
/// Also the angular error of the blend: RMS over the layout of (blend − the dominant tap's own
/// sample) ÷ RMS of the features about their mean — how far a blended texel's response over the
/// feature nodes' lights is from the nearest measured texel's (0 where one tap has all the weight).
fn stochastic_repetition(
    f: &Features,
    tw: usize,
    th: usize,
    at: impl Fn(usize, usize) -> (usize, usize),
    seed: u32,
) -> (f64, f64) {
    let dims = f.dims;
    let tile: Vec<f32> = (0..th)
        .flat_map(|y| (0..tw).map(move |x| (x, y)))
        .flat_map(|(x, y)| {
            let (sx, sy) = at(x, y);
            f.at(sx, sy).to_vec()
        })
        .collect();
    let n = MEASURE_LAYOUT;
    let (lw, lh) = (n * tw, n * th);
    let mut img = vec![0f32; lw * lh * dims];
    let mut dominant = vec![0f32; dims];
    let mut blend_err = 0f64;
    for y in 0..lh {
        for x in 0..lw {
            let p = [(x as f32 + 0.5) / tw as f32, (y as f32 + 0.5) / th as f32];
            let out = &mut img[(y * lw + x) * dims..(y * lw + x + 1) * dims];
            let taps = abtf::tiling::hex_taps(p, seed);
            let top = (0..3)
                .max_by(|&a, &b| taps[a].1.total_cmp(&taps[b].1))
                .unwrap_or(0);
            for (k, (uv, w)) in taps.into_iter().enumerate() {
                // Bilinear with the sampler's repeat addressing.
                let (x0, x1, ax) = abtf::sampler::wrap_axis(uv[0], tw as u32);
                let (y0, y1, ay) = abtf::sampler::wrap_axis(uv[1], th as u32);
                for (xi, yi, kw) in [
                    (x0, y0, (1.0 - ax) * (1.0 - ay)),
                    (x1, y0, ax * (1.0 - ay)),
                    (x0, y1, (1.0 - ax) * ay),
                    (x1, y1, ax * ay),
                ] {
                    let t = (yi * tw + xi) * dims;
                    for (o, v) in out.iter_mut().zip(&tile[t..t + dims]) {
                        *o += w * kw * v;
                    }
                    if k == top {
                        for (d, v) in dominant.iter_mut().zip(&tile[t..t + dims]) {
                            *d += kw * v;
                        }
                    }
                }
            }
            for (d, o) in dominant.iter_mut().zip(out.iter()) {
                blend_err += ((*o - *d) as f64).powi(2);
                *d = 0.0;
            }
        }
    }
    let px = |x: usize, y: usize| &img[(y * lw + x) * dims..(y * lw + x + 1) * dims];
    let (repetition, spread) = period_correlation(lw, lh, dims, tw, th, px);
    let lobe_error = if spread > 0.0 {
        (blend_err / spread).sqrt()
    } else {
        0.0
    };
    (repetition, lobe_error)
}

/// The repetition measure of an `lw × lh` image of `dims`-vectors given by `value(x, y)`: the Pearson
/// correlation (mean removed, per component) of the image with itself shifted by one period, averaged
/// over x (shift `tw`) and y (shift `th`); and the image's total squared spread about its mean.
fn period_correlation<'a>(
    lw: usize,
    lh: usize,
    dims: usize,
    tw: usize,
    th: usize,
    value: impl Fn(usize, usize) -> &'a [f32],
) -> (f64, f64) {
    let mut mean = vec![0f64; dims];
    for y in 0..lh {
        for x in 0..lw {
            for (m, v) in mean.iter_mut().zip(value(x, y)) {
                *m += *v as f64;
            }
        }
    }
    mean.iter_mut().for_each(|m| *m /= (lw * lh) as f64);
    let mut spread = 0f64;
    for y in 0..lh {
        for x in 0..lw {
            for (v, m) in value(x, y).iter().zip(&mean) {
                spread += (*v as f64 - m).powi(2);
            }
        }
    }
    let corr = |dx: usize, dy: usize| {
        let (mut ab, mut aa, mut bb) = (0f64, 0f64, 0f64);
        for y in 0..lh - dy {
            for x in 0..lw - dx {
                for ((a, b), m) in value(x, y).iter().zip(value(x + dx, y + dy)).zip(&mean) {
                    let (a, b) = (*a as f64 - m, *b as f64 - m);
                    ab += a * b;
                    aa += a * a;
                    bb += b * b;
                }
            }
        }
        if aa > 0.0 && bb > 0.0 {
            ab / (aa * bb).sqrt()
        } else {
            1.0
        }
    };
    (0.5 * (corr(tw, 0) + corr(0, th)), spread)
}

/// The compression the file's blobs use: the first compressed blob's (a writer stores a blob raw when
/// compression would not shrink it, so one raw blob says nothing), none when every blob is raw.
fn compression_of(file: &MaterialFile) -> Result<abtf::Compression> {
    for layer in 0..file.slice_count() {
        for mip in 0..file.mip_count() {
            let code = file
                .entry(layer, mip)
                .context("reading the layer table")?
                .compression;
            if let Some(c) =
                abtf::Compression::from_code(code).filter(|&c| c != abtf::Compression::None)
            {
                return Ok(c);
            }
        }
    }
    Ok(abtf::Compression::None)
}

/// The default band: an eighth of the smaller side, at least 2 texels.
fn default_band(w: u32, h: u32) -> u32 {
    (w.min(h) / 8).max(2)
}

/// Opens a material to tile (raw layers, BC blocks or a PCA), refusing a Wang atlas.
fn open_source(input: &Path) -> Result<MaterialFile> {
    let file =
        MaterialFile::open(input).with_context(|| format!("cannot open {}", input.display()))?;
    if !matches!(file.tiling(), abtf::Tiling::Repeat) {
        return Err(CliError::msg(format!(
            "{} is already a Wang tile atlas: tile the sample it was made from",
            input.display()
        )));
    }
    Ok(file)
}

/// What writing a mapped material did to its BC blocks (mip 0, over every layer): a raw or PCA
/// file's texels are all copied byte for byte, so both counts are 0 for them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct BlockCopies {
    /// Blocks copied from the source unchanged: the whole 4 × 4 block is one source block, moved.
    pub copied: u64,
    /// Blocks encoded anew from the mapped texels: a cut runs through them, or their source texels
    /// are not one aligned block.
    pub reencoded: u64,
}

/// Mip 0 of one mapped slice in the source's own encoding. `bytes`: the source slice's mip 0 as
/// stored (texels or blocks); `mapped`: the output slice decoded, texel i the source texel `map[i]`
/// (the domain the writer takes: linear for layers, stored for PCA slices). Texels are copied byte
/// for byte; a BC block is copied where the output block is a whole source block moved (each of
/// its 16 texels the matching texel of one aligned source block), and encoded from `mapped` where
/// it is not.
fn mapped_mip0(
    file: &MaterialFile,
    bytes: &[u8],
    mapped: &abtf::LinearImage,
    map: &[(u32, u32)],
    copies: &mut BlockCopies,
) -> Vec<u8> {
    let (w, h) = (file.width(), file.height());
    let (ow, oh) = (mapped.width, mapped.height);
    let Some(block) = file.block_format() else {
        let bpt = match file.pca() {
            Some(basis) => basis.format().storage().bytes_per_texel(),
            None => file.texel_format().bytes_per_texel(),
        };
        let mut out = vec![0u8; map.len() * bpt];
        for (o, &(sx, sy)) in out.chunks_exact_mut(bpt).zip(map) {
            let at = (sy * w + sx) as usize * bpt;
            o.copy_from_slice(&bytes[at..at + bpt]);
        }
        return out;
    };
    const B: u32 = 4;
    let (sbw, obw, obh) = (w.div_ceil(B), ow.div_ceil(B), oh.div_ceil(B));
    // The source block a whole output block is, if it is one.
    let source_block = |bx: u32, by: u32| -> Option<(u32, u32)> {
        if (bx + 1) * B > ow || (by + 1) * B > oh {
            return None;
        }
        let (sx0, sy0) = map[(by * B * ow + bx * B) as usize];
        if sx0 % B != 0 || sy0 % B != 0 || sx0 + B > w || sy0 + B > h {
            return None;
        }
        let moved = (0..B).all(|dy| {
            (0..B)
                .all(|dx| map[((by * B + dy) * ow + bx * B + dx) as usize] == (sx0 + dx, sy0 + dy))
        });
        moved.then_some((sx0 / B, sy0 / B))
    };
    let sources: Vec<Option<(u32, u32)>> = (0..obh)
        .flat_map(|by| (0..obw).map(move |bx| (bx, by)))
        .map(|(bx, by)| source_block(bx, by))
        .collect();
    let mut out = if sources.iter().all(Option::is_some) {
        vec![0u8; sources.len() * abtf::block::BLOCK_BYTES]
    } else {
        abtf::block::encode::encode_image(mapped, block, abtf::BlockQuality::Default)
    };
    let n = abtf::block::BLOCK_BYTES;
    for (o, src) in out.chunks_exact_mut(n).zip(&sources) {
        match *src {
            Some((sbx, sby)) => {
                let at = (sby * sbw + sbx) as usize * n;
                o.copy_from_slice(&bytes[at..at + n]);
                copies.copied += 1;
            }
            None => copies.reencoded += 1,
        }
    }
    out
}

/// Writes `output`: `ow × oh` texels, texel i a copy of source texel `map[i]` in every slice, in the
/// source's representation (texel format or blocks, or a PCA's coefficients with its basis), mips
/// and compression, with `metadata` — through the one writer, mip 0 copied ([`mapped_mip0`]), the
/// mips and the pole computed from the copies as for any file.
fn write_mapped(
    file: &MaterialFile,
    output: &Path,
    (ow, oh): (u32, u32),
    map: &[(u32, u32)],
    metadata: abtf::Metadata,
    quiet: bool,
) -> Result<BlockCopies> {
    let grid = file.grid().clone();
    let w = file.width();
    let opts = WriteOptions {
        texel_format: file.texel_format(),
        block: file.block_format(),
        mips: file.mip_count() > 1,
        compression: compression_of(file)?,
        metadata,
        ..WriteOptions::default()
    };
    let cannot_write = || format!("cannot write {}", output.display());
    let (mut writer, slices) = match file.pca() {
        Some(basis) => (
            Writer::create_pca(output, grid, ow, oh, basis.clone(), opts)
                .with_context(cannot_write)?,
            basis.slice_count(),
        ),
        None => (
            Writer::create(output, grid.clone(), ow, oh, opts).with_context(cannot_write)?,
            grid.measured_node_count(),
        ),
    };
    let mut copies = BlockCopies::default();
    let progress = Progress::new(slices as u64, "slices", quiet);
    for slice in 0..slices {
        let bytes = file
            .read_stored_vec(slice, 0)
            .with_context(|| format!("reading slice {slice}"))?;
        // The slice decoded from those bytes, in the writer's domain: a PCA's stored coefficients,
        // a layer's radiance (BC blocks through their texels).
        let (sw, sh) = (file.width(), file.height());
        let mut decoded = abtf::LinearImage::filled(sw, sh, [0.0; 4]);
        match (file.pca(), file.block_format()) {
            (Some(basis), _) => basis
                .format()
                .storage()
                .decode_into(&bytes, &mut decoded.texels),
            (None, Some(b)) => {
                let mut texels = vec![0u8; file.layer_len(0).context("sizing a decoded layer")?];
                b.decode(&bytes, sw, sh, &mut texels);
                b.decoded().decode_into(&texels, &mut decoded.texels);
            }
            (None, None) => file.texel_format().decode_into(&bytes, &mut decoded.texels),
        }
        let mut mapped = abtf::LinearImage::filled(ow, oh, [0.0; 4]);
        for (t, &(sx, sy)) in mapped.texels.iter_mut().zip(map) {
            *t = decoded.texels[(sy * w + sx) as usize];
        }
        let mip0 = mapped_mip0(file, &bytes, &mapped, map, &mut copies);
        writer
            .push_layer_encoded(&mapped, mip0)
            .context("writing a slice")?;
        progress.inc(1);
    }
    progress.finish();
    writer
        .finish()
        .with_context(|| format!("cannot finish {}", output.display()))?;
    Ok(copies)
}

/// Microseconds per megatexel × layer of a `w × h` source of `layers` layers in `seconds`.
fn per_megatexel_layer(seconds: f64, w: u32, h: u32, layers: u32) -> f64 {
    seconds * 1e6 / (w as f64 * h as f64 * layers as f64 / 1e6)
}

/// Makes `input` wrap seamlessly into `output`. `band`: the overlap band in texels (default: chosen
/// between half and twice an eighth of the smaller side, see below).
pub fn wrap(input: &Path, output: &Path, band: Option<u32>, quiet: bool) -> Result<TileReport> {
    let started = Instant::now();
    let file = open_source(input)?;
    let (w, h) = (file.width(), file.height());
    let b = band.unwrap_or_else(|| default_band(w, h));
    let explicit = band.is_some();
    if b < 2 || 2 * b >= w || 2 * b >= h {
        return Err(CliError::msg(format!(
            "an overlap band of {b} texels needs a band of at least 2 and a material of more than \
             {} × {} texels; {} is {w} × {h}",
            2 * b,
            2 * b,
            input.display()
        )));
    }
    let src = NodeSource::new(&file).context("reading the material")?;
    let grid = file.grid().clone();
    let nodes = feature_nodes(grid.measured_node_count());
    let f = Features::of(&src, &nodes)?;
    // The tile's borders are two source lines fixed by the band (columns w − b − 1 | w − b, rows
    // likewise): with the default band, the band from ½ to 2 × the default whose repeated tile's
    // borders look most like its inside (seam visibility of one wrapped tile closest to 1) — a border
    // along a strong edge of the sample would show as a line at every tile.
    // (A 2 × 2 layout holds every border pair of the repeated tile once per copy.)
    let (b, map) = if explicit {
        (b, wrap_map(&f, b as usize, b as usize))
    } else {
        let lo = (b / 2).max(2);
        let hi = (2 * b).min((w.min(h) - 1) / 2).max(lo);
        (lo..=hi)
            .map(|c| {
                let m = wrap_map(&f, c as usize, c as usize);
                let idx = layout(2, m.tw, m.th, |_, _, x, y| {
                    let (sx, sy) = m.src[y * m.tw + x];
                    (sx as usize, sy as usize)
                });
                let v = seam_visibility(&f, &idx, 2, m.tw, m.th);
                (v.max(1e-12).ln().abs(), c, m)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, c, m)| (c, m))
            .expect("a band to try")
    };
    let (seam_plain, rep_plain) = layout_measures(&f, f.w, f.h, |_, _, x, y| (x, y));
    let at = |x: usize, y: usize| {
        let (sx, sy) = map.src[y * map.tw + x];
        (sx as usize, sy as usize)
    };
    let (seam, rep) = layout_measures(&f, map.tw, map.th, |_, _, x, y| at(x, y));
    let (rep_stochastic, lobe_stochastic) = stochastic_repetition(&f, map.tw, map.th, at, 0);

    let mut metadata = file.metadata().clone();
    let mm = [
        metadata.size_mm[0] * map.tw as f64 / w as f64,
        metadata.size_mm[1] * map.th as f64 / h as f64,
    ];
    metadata.size_mm = mm;
    metadata.extra.insert(
        "tiling".into(),
        serde_json::json!({ "method": "wrap", "band_texels": [b, b], "source_size": [w, h] }),
    );
    let (tw, th) = (map.tw as u32, map.th as u32);
    let blocks = write_mapped(&file, output, (tw, th), &map.src, metadata, quiet)?;
    let seconds = started.elapsed().as_secs_f64();
    Ok(TileReport {
        method: "wrap",
        input: input.display().to_string(),
        output: output.display().to_string(),
        source_size: [w, h],
        output_size: [tw, th],
        tile_size: [tw, th],
        tiles: 1,
        band: [b, b],
        tile_size_mm: mm,
        seed: 0,
        seam_visibility_plain: seam_plain,
        seam_visibility: seam,
        repetition_plain: rep_plain,
        repetition: rep,
        repetition_stochastic: Some(rep_stochastic),
        stochastic_lobe_error: Some(lobe_stochastic),
        blocks,
        seconds,
        us_per_megatexel_layer: per_megatexel_layer(seconds, w, h, grid.measured_node_count()),
    })
}

// ---------------------------------------------------------------------------------------------------
// Wang tiles.

/// The search's seeded generator: SplitMix64 from rand_xoshiro (the rand project's, on the same
/// rand_core as the test kit's PCG), so the search is the same for the same seed on every machine —
/// and the same stream as the hand-written SplitMix64 it replaces, so tiles made before are made
/// again bit for bit (with PCG instead, one of three gravel seeds of tests/tile_cli.rs misses the
/// seam bound: the search is seed-sensitive).
struct Rng(rand_xoshiro::SplitMix64);

impl Rng {
    fn new(seed: u64) -> Rng {
        use rand_core::SeedableRng;
        Rng(rand_xoshiro::SplitMix64::seed_from_u64(seed))
    }

    fn next(&mut self) -> u64 {
        use rand_core::Rng as _;
        self.0.next_u64()
    }

    /// Uniform in `lo..=hi` (the modulo bias is below 2⁻⁴⁰ for the ranges a search uses).
    fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next() % (hi - lo + 1) as u64) as usize
    }

    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
}

/// Where the four edge colours' `T × T` regions are centred in the source: `h[c]` for the top /
/// bottom edges of colour c, `v[c]` for the left / right edges. A centre (cx, cy) is the corner
/// between texels: the region is `cx - T/2 .. cx + T/2` × `cy - T/2 .. cy + T/2`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EdgeRegions {
    h: [(usize, usize); 2],
    v: [(usize, usize); 2],
}

impl EdgeRegions {
    /// Region `i` of h[0], h[1], v[0], v[1].
    fn gene(&mut self, i: usize) -> &mut (usize, usize) {
        if i < 2 {
            &mut self.h[i]
        } else {
            &mut self.v[i - 2]
        }
    }

    fn gene_of(mut self, i: usize) -> (usize, usize) {
        *self.gene(i)
    }
}

/// What a tile texel copies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Label {
    North,
    East,
    South,
    West,
}

/// The geometry of a Wang set: tile side `t` (even), the source size, the edge regions.
struct WangGeometry {
    t: usize,
    w: usize,
    h: usize,
}

impl WangGeometry {
    fn half(&self) -> usize {
        self.t / 2
    }

    /// The source texel tile texel (x, y) copies under `label`, for a tile of these edge colours
    /// (w, e, s, n).
    fn source(
        &self,
        regions: &EdgeRegions,
        colours: [usize; 4],
        label: Label,
        x: usize,
        y: usize,
    ) -> (usize, usize) {
        let (t, hf) = (self.t, self.half());
        let [w, e, s, n] = colours;
        match label {
            // The top region's lower half: its centre row is the tile's top edge.
            Label::North => (regions.h[n].0 + x - hf, regions.h[n].1 + y - t),
            Label::South => (regions.h[s].0 + x - hf, regions.h[s].1 + y),
            Label::East => (regions.v[e].0 + x - t, regions.v[e].1 + y - hf),
            Label::West => (regions.v[w].0 + x, regions.v[w].1 + y - hf),
        }
    }

    /// Whether an edge region centred at `c` fits in the source.
    fn fits(&self, c: (usize, usize)) -> bool {
        let hf = self.half();
        c.0 >= hf && c.0 + hf <= self.w && c.1 >= hf && c.1 + hf <= self.h
    }

    fn random_centre(&self, rng: &mut Rng) -> (usize, usize) {
        let hf = self.half();
        (rng.range(hf, self.w - hf), rng.range(hf, self.h - hf))
    }
}

/// The four quadrants of a tile: (east, north).
const QUADRANTS: [(bool, bool); 4] = [(true, true), (false, true), (true, false), (false, false)];

/// The minimum-error cut of one quadrant between its horizontal-edge region (`a`: N or S) and its
/// vertical-edge region (`b`: E or W): per anti-diagonal k = u + v of the quadrant's local (u, v)
/// (u away from the centre toward the vertical edge, v toward the horizontal edge) the seam position
/// d_k = v − u, a connected path (|d_k+1 − d_k| = 1) from the tile centre (k = 0) to the tile corner
/// (k = 2·T/2 − 2), both pinned at d = 0. Returns the path and its cost.
fn quadrant_cut(
    f: &Features,
    half: usize,
    (east, north): (bool, bool),
    a: impl Fn(usize, usize) -> (usize, usize),
    b: impl Fn(usize, usize) -> (usize, usize),
) -> (Vec<i32>, f64) {
    let xy = |u: usize, v: usize| {
        let x = if east { half + u } else { half - 1 - u };
        let y = if north { half + v } else { half - 1 - v };
        (x, y)
    };
    let ks = 2 * half - 1;
    let span = 2 * half - 1; // d in -(half-1)..=half-1
    let off = half as i32 - 1;
    let mut acc = vec![f64::INFINITY; ks * span];
    let limit = |k: usize| k.min(2 * half - 2 - k) as i32;
    for k in 0..ks {
        let m = limit(k);
        let mut d = -m;
        while d <= m {
            let (u, v) = (((k as i32 - d) / 2) as usize, ((k as i32 + d) / 2) as usize);
            let (x, y) = xy(u, v);
            let cost = f.dist(a(x, y), b(x, y));
            let best = if k == 0 {
                0.0
            } else {
                let prev = |dd: i32| {
                    if dd.abs() <= limit(k - 1) {
                        acc[(k - 1) * span + (dd + off) as usize]
                    } else {
                        f64::INFINITY
                    }
                };
                prev(d - 1).min(prev(d + 1))
            };
            acc[k * span + (d + off) as usize] = cost + best;
            d += 2;
        }
    }
    let mut path = vec![0i32; ks];
    let total = acc[(ks - 1) * span + off as usize];
    for k in (0..ks - 1).rev() {
        let next = path[k + 1];
        let m = limit(k);
        let pick = [next - 1, next + 1]
            .into_iter()
            .filter(|d| d.abs() <= m)
            .min_by(|p, q| {
                acc[k * span + (p + off) as usize].total_cmp(&acc[k * span + (q + off) as usize])
            })
            .expect("a connected path exists");
        path[k] = pick;
    }
    (path, total)
}

/// The label a quadrant cut gives its local texel (u, v): the horizontal-edge region above the path,
/// the vertical-edge region below, the path texel to the side it leans to (so edge rows and columns
/// always copy their own edge's region; the corner texel goes to the horizontal edge).
fn quadrant_label(path: &[i32], u: usize, v: usize) -> bool {
    let (k, d) = (u + v, v as i32 - u as i32);
    let dk = path[k];
    d > dk || (d == dk && dk >= 0)
}

/// The radii (texels, square "polar" radius max(|dx|, |dy|) from the tile centre) a tile's own region
/// may end at: from 75 % of the half side, always short of the edge rows.
fn centre_radii(half: usize) -> (usize, usize) {
    // Never the edge rows (ρ = half − 0.5 must stay outside): at most half − 1.
    let lo = ((0.75 * half as f64).ceil() as usize).min(half - 1).max(1);
    let hi = (half - 1).max(lo);
    (lo, hi)
}

/// Angle samples of the closed cut.
fn centre_samples(half: usize) -> usize {
    (8 * centre_radii(half).1).max(16)
}

/// The minimum-error closed cut around the tile centre between the tile's own region (`c`) and what
/// the edge regions put there (`base`): radius r_a per angle sample a, |r_a+1 − r_a| ≤ 1, closing on
/// itself. Returns the radii and the cost.
fn centre_cut(
    f: &Features,
    t: usize,
    base: impl Fn(usize, usize) -> (usize, usize),
    c: impl Fn(usize, usize) -> (usize, usize),
) -> (Vec<usize>, f64) {
    let half = t / 2;
    let (lo, hi) = centre_radii(half);
    let m = centre_samples(half);
    let nr = hi - lo + 1;
    // cost[a][r]: the texel just inside radius lo + r along angle a.
    let mut cost = vec![0f64; m * nr];
    for a in 0..m {
        let ang = std::f64::consts::TAU * a as f64 / m as f64;
        let (ca, sa) = (ang.cos(), ang.sin());
        let s = ca.abs().max(sa.abs());
        for r in 0..nr {
            let rad = (lo + r) as f64 - 0.5;
            let x = ((half as f64 + ca / s * rad).floor() as usize).min(t - 1);
            let y = ((half as f64 + sa / s * rad).floor() as usize).min(t - 1);
            cost[a * nr + r] = f.dist(base(x, y), c(x, y));
        }
    }
    let mut best: (f64, Vec<usize>) = (f64::INFINITY, Vec::new());
    for r0 in 0..nr {
        let mut acc = vec![f64::INFINITY; m * nr];
        acc[r0] = cost[r0];
        for a in 1..m {
            for r in 0..nr {
                let lo_r = r.saturating_sub(1);
                let hi_r = (r + 1).min(nr - 1);
                let p = (lo_r..=hi_r)
                    .map(|q| acc[(a - 1) * nr + q])
                    .fold(f64::INFINITY, f64::min);
                acc[a * nr + r] = cost[a * nr + r] + p;
            }
        }
        let last = (r0.saturating_sub(1)..=(r0 + 1).min(nr - 1))
            .min_by(|&p, &q| acc[(m - 1) * nr + p].total_cmp(&acc[(m - 1) * nr + q]))
            .expect("a radius");
        let total = acc[(m - 1) * nr + last];
        if total < best.0 {
            let mut path = vec![0usize; m];
            path[m - 1] = last;
            for a in (0..m - 1).rev() {
                let nx = path[a + 1];
                path[a] = if a == 0 {
                    r0
                } else {
                    (nx.saturating_sub(1)..=(nx + 1).min(nr - 1))
                        .min_by(|&p, &q| acc[a * nr + p].total_cmp(&acc[a * nr + q]))
                        .expect("a radius")
                };
            }
            best = (total, path.into_iter().map(|r| r + lo).collect());
        }
    }
    (best.1, best.0)
}

/// Whether tile texel (x, y) lies inside the closed cut `radii`.
fn inside_centre(t: usize, radii: &[usize], x: usize, y: usize) -> bool {
    let half = (t / 2) as f64;
    let (dx, dy) = (x as f64 + 0.5 - half, y as f64 + 0.5 - half);
    let rho = dx.abs().max(dy.abs());
    let m = radii.len();
    let a = (dy.atan2(dx) / std::f64::consts::TAU * m as f64).round() as i64;
    rho < radii[a.rem_euclid(m as i64) as usize] as f64
}

/// The quadrant cuts of every (quadrant, horizontal colour, vertical colour): 16 paths, and the
/// total cost — the genetic search's fitness.
type QuadrantCuts = Vec<Vec<i32>>;

fn quadrant_cuts(f: &Features, g: &WangGeometry, r: &EdgeRegions) -> (QuadrantCuts, f64) {
    let mut cuts = Vec::with_capacity(16);
    let mut total = 0.0;
    for &(east, north) in &QUADRANTS {
        for hc in 0..2 {
            for vc in 0..2 {
                // Colours (w, e, s, n) with the quadrant's two edges set; the others are unused.
                let colours = [vc, vc, hc, hc];
                let (la, lb) = (
                    if north { Label::North } else { Label::South },
                    if east { Label::East } else { Label::West },
                );
                let (path, cost) = quadrant_cut(
                    f,
                    g.half(),
                    (east, north),
                    |x, y| g.source(r, colours, la, x, y),
                    |x, y| g.source(r, colours, lb, x, y),
                );
                cuts.push(path);
                total += cost;
            }
        }
    }
    (cuts, total)
}

fn quadrant_index(east: bool, north: bool, hc: usize, vc: usize) -> usize {
    let q = QUADRANTS
        .iter()
        .position(|&p| p == (east, north))
        .expect("a quadrant");
    q * 4 + hc * 2 + vc
}

/// A tile's labels from the edge regions alone (before its own region is pasted in).
fn edge_label(
    g: &WangGeometry,
    cuts: &QuadrantCuts,
    colours: [usize; 4],
    x: usize,
    y: usize,
) -> Label {
    let half = g.half();
    let (east, north) = (x >= half, y >= half);
    let u = if east { x - half } else { half - 1 - x };
    let v = if north { y - half } else { half - 1 - y };
    let [w, e, s, n] = colours;
    let (hc, vc) = (if north { n } else { s }, if east { e } else { w });
    if quadrant_label(&cuts[quadrant_index(east, north, hc, vc)], u, v) {
        if north {
            Label::North
        } else {
            Label::South
        }
    } else if east {
        Label::East
    } else {
        Label::West
    }
}

/// Minimum Chebyshev distance between two regions of the same role (edge colours of one axis, tiles'
/// own regions), texels: half a tile, as far as the source allows.
fn separation(g: &WangGeometry) -> usize {
    (g.t / 2).min((g.w - g.t).max(g.h - g.t))
}

fn chebyshev(a: (usize, usize), b: (usize, usize)) -> usize {
    a.0.abs_diff(b.0).max(a.1.abs_diff(b.1))
}

/// The genetic search for the edge regions: the population evolves toward the least total
/// quadrant-cut error, regions of one axis kept `separation` apart.
fn search_edge_regions(
    f: &Features,
    g: &WangGeometry,
    rng: &mut Rng,
) -> (EdgeRegions, QuadrantCuts) {
    const POPULATION: usize = 16;
    const GENERATIONS: usize = 12;
    const ELITE: usize = 4;
    let sep = separation(g);
    let valid = |r: &EdgeRegions| {
        r.h.iter().chain(&r.v).all(|&c| g.fits(c))
            && chebyshev(r.h[0], r.h[1]) >= sep
            && chebyshev(r.v[0], r.v[1]) >= sep
    };
    let random = |rng: &mut Rng| loop {
        let r = EdgeRegions {
            h: [g.random_centre(rng), g.random_centre(rng)],
            v: [g.random_centre(rng), g.random_centre(rng)],
        };
        if valid(&r) {
            return r;
        }
    };
    // Fitness: the mean cut error per path texel and, since every tile border of a layout is one of
    // the four regions' centre lines (two per axis, repeated all over the surface), how far each
    // line's neighbour difference is from the sample's typical one (log ratio squared) — a border
    // along a strong edge of the sample would show as a repeated line. Both relative to the typical
    // neighbour difference.
    let typical = f.mean_neighbour_dist().max(1e-30);
    let path_texels = 16.0 * (2 * g.half() - 1) as f64;
    let fitness = |r: &EdgeRegions| {
        let cut = quadrant_cuts(f, g, r).1 / path_texels / typical;
        let lines: f64 = (0..2)
            .map(|c| {
                let h = f.line_dist(r.h[c], g.half(), true) / typical;
                let v = f.line_dist(r.v[c], g.half(), false) / typical;
                h.max(1e-6).ln().powi(2) + v.max(1e-6).ln().powi(2)
            })
            .sum();
        cut + lines
    };
    let mut pop: Vec<(f64, EdgeRegions)> = (0..POPULATION)
        .map(|_| {
            let r = random(rng);
            (fitness(&r), r)
        })
        .collect();
    for _ in 0..GENERATIONS {
        pop.sort_by(|a, b| a.0.total_cmp(&b.0));
        pop.truncate(ELITE);
        while pop.len() < POPULATION {
            let (p, q) = (rng.range(0, ELITE - 1), rng.range(0, ELITE - 1));
            let (a, b) = (pop[p].1, pop[q].1);
            // Crossover: each region from either parent; mutation: a shift of up to a quarter tile,
            // or now and then a fresh region.
            let mut child = a;
            for i in 0..4 {
                if rng.chance(0.5) {
                    *child.gene(i) = b.gene_of(i);
                }
                if rng.chance(0.1) {
                    *child.gene(i) = g.random_centre(rng);
                } else if rng.chance(0.3) {
                    let q = (g.t / 4).max(1);
                    let c = child.gene_of(i);
                    let nx = (c.0 + rng.range(0, 2 * q)).saturating_sub(q);
                    let ny = (c.1 + rng.range(0, 2 * q)).saturating_sub(q);
                    *child.gene(i) = (nx, ny);
                }
            }
            if valid(&child) {
                pop.push((fitness(&child), child));
            }
        }
    }
    pop.sort_by(|a, b| a.0.total_cmp(&b.0));
    let best = pop[0].1;
    let cuts = quadrant_cuts(f, g, &best).0;
    (best, cuts)
}

/// One Wang tile's map: per texel (row-major, bottom row first) the source texel, and its own region.
struct WangTile {
    map: Vec<(u32, u32)>,
    centre: (usize, usize),
}

/// Builds the 16 tiles in atlas order (row-major from the bottom-left) on the chosen edge regions;
/// each tile's own region is the cheapest of `CANDIDATES` seeded candidates kept apart from those of
/// the tiles before it.
fn build_tiles(
    f: &Features,
    g: &WangGeometry,
    regions: &EdgeRegions,
    cuts: &QuadrantCuts,
    rng: &mut Rng,
) -> Vec<WangTile> {
    const CANDIDATES: usize = 24;
    let t = g.t;
    let sep = separation(g);
    let mut taken: Vec<(usize, usize)> = Vec::new();
    let mut tiles = Vec::with_capacity(16);
    for j in 0..4usize {
        for i in 0..4usize {
            let seq = abtf::tiling::WANG_EDGE_SEQUENCE;
            let colours = [
                seq[i] as usize,
                seq[(i + 1) % 4] as usize,
                seq[j] as usize,
                seq[(j + 1) % 4] as usize,
            ];
            // What the edge regions put at each texel: the same for every candidate below.
            let base_map: Vec<(usize, usize)> = (0..t)
                .flat_map(|y| (0..t).map(move |x| (x, y)))
                .map(|(x, y)| g.source(regions, colours, edge_label(g, cuts, colours, x, y), x, y))
                .collect();
            let base = |x: usize, y: usize| base_map[y * t + x];
            let mut best: Option<(f64, (usize, usize), Vec<usize>)> = None;
            let mut tries = 0;
            let mut found = 0;
            while found < CANDIDATES && tries < CANDIDATES * 8 {
                tries += 1;
                let c = (rng.range(0, g.w - t), rng.range(0, g.h - t));
                let apart = taken.iter().all(|&o| chebyshev(o, c) >= sep);
                if !apart && tries < CANDIDATES * 6 {
                    continue;
                }
                found += 1;
                let (radii, cost) = centre_cut(f, t, base, |x, y| (c.0 + x, c.1 + y));
                if best.as_ref().is_none_or(|b| cost < b.0) {
                    best = Some((cost, c, radii));
                }
            }
            let (_, centre, radii) = best.expect("at least one candidate");
            taken.push(centre);
            let mut map = Vec::with_capacity(t * t);
            for y in 0..t {
                for x in 0..t {
                    let (sx, sy) = if inside_centre(t, &radii, x, y) {
                        (centre.0 + x, centre.1 + y)
                    } else {
                        base(x, y)
                    };
                    map.push((sx as u32, sy as u32));
                }
            }
            tiles.push(WangTile { map, centre });
        }
    }
    tiles
}

/// The default Wang tile side: a quarter of the smaller side (room for 20 distinct regions), a
/// multiple of 8 where that leaves at least 8 (so three mip levels stay inside tiles), else even and
/// at least 4.
fn default_wang_tile(w: u32, h: u32) -> u32 {
    let q = w.min(h) / 4;
    if q >= 8 {
        q / 8 * 8
    } else {
        (q / 2 * 2).max(4)
    }
}

/// Makes a Wang tile set of `input` into `output` (the 4 × 4 atlas of FORMAT.md § 14). `tile`: the
/// tile side in texels (even, ≥ 4, at most the smaller side; default [`default_wang_tile`]).
pub fn wang(
    input: &Path,
    output: &Path,
    tile: Option<u32>,
    seed: u32,
    quiet: bool,
) -> Result<TileReport> {
    let started = Instant::now();
    let file = open_source(input)?;
    let (w, h) = (file.width(), file.height());
    let t = tile.unwrap_or_else(|| default_wang_tile(w, h));
    if t < 4 || t % 2 != 0 || t > w.min(h) {
        return Err(CliError::msg(format!(
            "a Wang tile of {t} texels must be even, at least 4 and at most the material's smaller \
             side; {} is {w} × {h} (a tile of up to half the smaller side keeps the edge regions \
             apart)",
            input.display()
        )));
    }
    let src = NodeSource::new(&file).context("reading the material")?;
    let grid = file.grid().clone();
    let nodes = feature_nodes(grid.measured_node_count());
    let f = Features::of(&src, &nodes)?;
    let g = WangGeometry {
        t: t as usize,
        w: w as usize,
        h: h as usize,
    };
    if !quiet {
        abtf_capture::note!(
            "searching the edge regions of 16 Wang tiles of {t} × {t} texels (seed {seed})"
        );
    }
    let mut rng = Rng::new(seed as u64 ^ 0x5eed_0000_0000_0000);
    let (regions, cuts) = search_edge_regions(&f, &g, &mut rng);
    let tiles = build_tiles(&f, &g, &regions, &cuts, &mut rng);

    let tu = t as usize;
    let aw = 4 * tu;
    let mut map = vec![(0u32, 0u32); aw * aw];
    for (k, tile) in tiles.iter().enumerate() {
        let (i, j) = (k % 4, k / 4);
        for y in 0..tu {
            for x in 0..tu {
                map[(j * tu + y) * aw + i * tu + x] = tile.map[y * tu + x];
            }
        }
    }
    let (seam_plain, rep_plain) = layout_measures(&f, f.w, f.h, |_, _, x, y| (x, y));
    let (seam, rep) = layout_measures(&f, tu, tu, |cx, cy, x, y| {
        let [i, j] = abtf::tiling::wang_cell_tile(cx as i32, cy as i32, seed);
        let (sx, sy) = tiles[(j * 4 + i) as usize].map[y * tu + x];
        (sx as usize, sy as usize)
    });

    let mut metadata = file.metadata().clone();
    let mm_per = [
        metadata.size_mm[0] / w as f64,
        metadata.size_mm[1] / h as f64,
    ];
    let tile_mm = [mm_per[0] * t as f64, mm_per[1] * t as f64];
    metadata.size_mm = [tile_mm[0] * 4.0, tile_mm[1] * 4.0];
    let pt = |c: (usize, usize)| [c.0, c.1];
    let mut tiling = abtf::Tiling::wang_meta([t, t]);
    for (k, v) in [
        ("tile_mm", serde_json::json!(tile_mm)),
        ("source_size", serde_json::json!([w, h])),
        ("seed", serde_json::json!(seed)),
        (
            "edge_regions",
            serde_json::json!({
                "horizontal": [pt(regions.h[0]), pt(regions.h[1])],
                "vertical": [pt(regions.v[0]), pt(regions.v[1])],
            }),
        ),
        (
            "tile_regions",
            serde_json::json!(tiles.iter().map(|t| pt(t.centre)).collect::<Vec<_>>()),
        ),
    ] {
        tiling.insert(k.into(), v);
    }
    metadata
        .extra
        .insert("tiling".into(), serde_json::Value::Object(tiling));
    let side = 4 * t;
    let blocks = write_mapped(&file, output, (side, side), &map, metadata, quiet)?;
    let seconds = started.elapsed().as_secs_f64();
    Ok(TileReport {
        method: "wang",
        input: input.display().to_string(),
        output: output.display().to_string(),
        source_size: [w, h],
        output_size: [side, side],
        tile_size: [t, t],
        tiles: 16,
        band: [0, 0],
        tile_size_mm: tile_mm,
        seed,
        seam_visibility_plain: seam_plain,
        seam_visibility: seam,
        repetition_plain: rep_plain,
        repetition: rep,
        repetition_stochastic: None,
        stochastic_lobe_error: None,
        blocks,
        seconds,
        us_per_megatexel_layer: per_megatexel_layer(seconds, w, h, grid.measured_node_count()),
    })
}

impl TileReport {
    pub fn to_text(&self) -> String {
        format!(
            "{} ({}×{}) → {} ({} {}: {} tile(s) of {}×{} texels, {:.2} × {:.2} mm): seam visibility \
             {:.3} (repeated as it was: {:.3}), repetition {:.3} (as it was: {:.3}){}; {:.1} s",
            self.input,
            self.source_size[0],
            self.source_size[1],
            self.output,
            self.method,
            if self.method == "wang" {
                format!("atlas {}×{}", self.output_size[0], self.output_size[1])
            } else {
                format!("band {}", self.band[0])
            },
            self.tiles,
            self.tile_size[0],
            self.tile_size[1],
            self.tile_size_mm[0],
            self.tile_size_mm[1],
            self.seam_visibility,
            self.seam_visibility_plain,
            self.repetition,
            self.repetition_plain,
            if self.blocks.copied + self.blocks.reencoded > 0 {
                format!(
                    "; BC blocks at mip 0: {} copied, {} re-encoded (a cut runs through them)",
                    self.blocks.copied, self.blocks.reencoded
                )
            } else {
                String::new()
            },
            self.seconds
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cut_follows_the_cheapest_connected_path() {
        // A band of 4 over 5 rows whose zero-cost positions step by one: the cut takes them.
        let zero = [0usize, 1, 2, 2, 3];
        let cut = min_cut(4, 5, |i, t| if i == zero[t] { 0.0 } else { 1.0 });
        assert_eq!(cut, zero.to_vec());
        // A jump of two is not connected: the path pays once rather than jumping.
        let cut = min_cut(4, 2, |i, t| {
            if (t == 0 && i == 0) || (t == 1 && i == 3) {
                0.0
            } else {
                1.0
            }
        });
        assert!(cut[0].abs_diff(cut[1]) <= 1, "{cut:?}");
    }

    /// Features of a `w × h` material with a different random vector per texel (so any two texels
    /// differ and the cuts have something to choose).
    fn random_features(w: usize, h: usize, seed: u64) -> Features {
        let mut rng = Rng::new(seed);
        let dims = 6;
        let data = (0..w * h * dims)
            .map(|_| (rng.next() >> 40) as f32 / (1u64 << 24) as f32)
            .collect();
        Features { w, h, dims, data }
    }

    #[test]
    fn every_wang_tile_border_is_two_neighbouring_source_texels() {
        for (t, w, h, seed) in [
            (4usize, 9usize, 8usize, 1u64),
            (6, 13, 12, 2),
            (8, 16, 20, 3),
            (12, 30, 25, 4),
        ] {
            let f = random_features(w, h, seed);
            let g = WangGeometry { t, w, h };
            let mut rng = Rng::new(seed);
            let (regions, cuts) = search_edge_regions(&f, &g, &mut rng);
            let tiles = build_tiles(&f, &g, &regions, &cuts, &mut rng);
            let hf = t / 2;
            let seq = abtf::tiling::WANG_EDGE_SEQUENCE.map(|c| c as usize);
            for (k, tile) in tiles.iter().enumerate() {
                let (i, j) = (k % 4, k / 4);
                let (we, e, s, n) = (seq[i], seq[(i + 1) % 4], seq[j], seq[(j + 1) % 4]);
                let at = |x: usize, y: usize| {
                    let (sx, sy) = tile.map[y * t + x];
                    (sx as usize, sy as usize)
                };
                for x in 0..t {
                    // Top row: the row below the top colour's centre line; bottom row: the row on it.
                    assert_eq!(
                        at(x, t - 1),
                        (regions.h[n].0 + x - hf, regions.h[n].1 - 1),
                        "t {t} tile {k} top {x}"
                    );
                    assert_eq!(
                        at(x, 0),
                        (regions.h[s].0 + x - hf, regions.h[s].1),
                        "t {t} tile {k} bottom {x}"
                    );
                }
                // Side columns, corners excepted (a corner texel belongs to its horizontal edge: the
                // Wang corner problem, one texel per corner).
                for y in 1..t - 1 {
                    assert_eq!(
                        at(t - 1, y),
                        (regions.v[e].0 - 1, regions.v[e].1 + y - hf),
                        "t {t} tile {k} right {y}"
                    );
                    assert_eq!(
                        at(0, y),
                        (regions.v[we].0, regions.v[we].1 + y - hf),
                        "t {t} tile {k} left {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_centre_cut_never_reaches_the_edge_rows() {
        for half in 2..40 {
            let (lo, hi) = centre_radii(half);
            assert!(lo >= 1 && lo <= hi && hi < half, "half {half}: {lo}..{hi}");
            let t = 2 * half;
            let radii = vec![hi; centre_samples(half)];
            for i in 0..t {
                for (x, y) in [(i, 0), (i, t - 1), (0, i), (t - 1, i)] {
                    assert!(!inside_centre(t, &radii, x, y), "half {half}: ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn feature_nodes_spread_over_the_grid() {
        assert_eq!(feature_nodes(3), vec![0, 1, 2]);
        let n = feature_nodes(480);
        assert_eq!(n.len(), 16);
        assert_eq!((n[0], n[15]), (0, 450));
    }
}
