//! `abtf tile IN --out OUT --method wrap [--band B] [--json]`: a material that wraps seamlessly, so a
//! small sample tiles a large surface without a seam at every tile border (issue 11, first part).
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
//! Seam visibility (reported, and checked by the tests): the mean squared difference of neighbouring
//! texels across the tile border of a repeated tile ÷ the same inside the tile, over the feature
//! vector; 1 where a border looks like any other pair of neighbours, far above 1 for a plainly repeated
//! photograph.

use crate::error::{CliError, Context, Result};
use abtf::{MaterialFile, NodeSource, Representation, WriteOptions, Writer};
use serde::Serialize;
use std::path::Path;

/// Nodes whose RGB make up a texel's feature vector (at most).
pub const FEATURE_NODES: u32 = 16;

/// What `abtf tile` did.
#[derive(Clone, Debug, Serialize)]
pub struct TileReport {
    pub method: &'static str,
    pub input: String,
    pub output: String,
    /// Source and tile size, texels.
    pub source_size: [u32; 2],
    pub tile_size: [u32; 2],
    /// Overlap band, texels, per axis [x, y].
    pub band: [u32; 2],
    /// The tile's physical size, mm (the source's mm per texel × the tile's texels).
    pub tile_size_mm: [f64; 2],
    /// Seam visibility of the source repeated as it is, and of the tile.
    pub seam_visibility_plain: f64,
    pub seam_visibility: f64,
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

/// Seam visibility of a `tw × th` tile repeated, whose texel (x, y) has the features of source texel
/// `at(x, y)`: border neighbour pairs ÷ inside neighbour pairs, mean squared feature difference.
fn seam_visibility(
    f: &Features,
    tw: usize,
    th: usize,
    at: impl Fn(usize, usize) -> (usize, usize),
) -> f64 {
    let (mut inside, mut ni, mut border, mut nb) = (0f64, 0u64, 0f64, 0u64);
    for y in 0..th {
        for x in 0..tw {
            let here = at(x, y);
            let right = f.dist(here, at((x + 1) % tw, y));
            let up = f.dist(here, at(x, (y + 1) % th));
            for (d, on_border) in [(right, x + 1 == tw), (up, y + 1 == th)] {
                if on_border {
                    border += d;
                    nb += 1;
                } else {
                    inside += d;
                    ni += 1;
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

/// Makes `input` wrap seamlessly into `output`. `band`: the overlap band in texels (default an eighth
/// of the smaller side).
pub fn wrap(input: &Path, output: &Path, band: Option<u32>) -> Result<TileReport> {
    let file =
        MaterialFile::open(input).with_context(|| format!("cannot open {}", input.display()))?;
    if let Representation::Pca { .. } = file.representation() {
        return Err(CliError::msg(format!(
            "{} is a PCA ({}): tile its raw layers first (abtf convert --representation rgba16f), then \
             convert the tile back",
            input.display(),
            file.representation().name()
        )));
    }
    let (w, h) = (file.width(), file.height());
    let b = band.unwrap_or_else(|| default_band(w, h));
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
    let map = wrap_map(&f, b as usize, b as usize);
    let plain = seam_visibility(&f, f.w, f.h, |x, y| (x, y));
    let tiled = seam_visibility(&f, map.tw, map.th, |x, y| {
        let (sx, sy) = map.src[y * map.tw + x];
        (sx as usize, sy as usize)
    });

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
    let opts = WriteOptions {
        texel_format: file.texel_format(),
        block: file.block_format(),
        mips: file.mip_count() > 1,
        compression: compression_of(&file)?,
        metadata,
        ..WriteOptions::default()
    };
    let (tw, th) = (map.tw as u32, map.th as u32);
    let mut writer = Writer::create(output, grid.clone(), tw, th, opts)
        .with_context(|| format!("cannot write {}", output.display()))?;
    for node in 0..grid.measured_node_count() {
        let img = src.node(node).context("reading a layer")?;
        let mut out = abtf::LinearImage::filled(tw, th, [0.0; 4]);
        for (t, &(sx, sy)) in out.texels.iter_mut().zip(&map.src) {
            *t = img.texels[(sy * w + sx) as usize];
        }
        writer.push_layer(&out).context("writing a layer")?;
    }
    writer
        .finish()
        .with_context(|| format!("cannot finish {}", output.display()))?;
    Ok(TileReport {
        method: "wrap",
        input: input.display().to_string(),
        output: output.display().to_string(),
        source_size: [w, h],
        tile_size: [tw, th],
        band: [b, b],
        tile_size_mm: mm,
        seam_visibility_plain: plain,
        seam_visibility: tiled,
    })
}

impl TileReport {
    pub fn to_text(&self) -> String {
        format!(
            "{} ({}×{}) → {} ({}×{} texels, {:.2} × {:.2} mm, band {}): seam visibility {:.3} \
             (repeated as it was: {:.3})",
            self.input,
            self.source_size[0],
            self.source_size[1],
            self.output,
            self.tile_size[0],
            self.tile_size[1],
            self.tile_size_mm[0],
            self.tile_size_mm[1],
            self.band[0],
            self.seam_visibility,
            self.seam_visibility_plain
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

    #[test]
    fn feature_nodes_spread_over_the_grid() {
        assert_eq!(feature_nodes(3), vec![0, 1, 2]);
        let n = feature_nodes(480);
        assert_eq!(n.len(), 16);
        assert_eq!((n[0], n[15]), (0, 450));
    }
}
