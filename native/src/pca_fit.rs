//! Fitting the PCA: a truncated SVD of the (texel × colour channel) × node matrix, in bounded memory.
//!
//! The matrix is never materialised. The basis comes from the Gram matrix `AᵀA` (nodes × nodes, 481²
//! for the rig's grid) of a sample of at most [`FitOptions::max_sample_texels`] texels (all of them when
//! the image is smaller), read one layer at a time; its leading eigenvectors are found by subspace
//! iteration with oversampling and a Rayleigh–Ritz step (nalgebra's symmetric eigensolver). Coefficients are
//! then the least-squares projection of every texel onto the basis *as stored* (rounded to binary16),
//! accumulated layer by layer over a band of rows at a time ([`project_bands`]): memory is the sample
//! (≤ 4 · 3 · 16384 · nodes bytes) plus one f32 per coefficient for each texel of a band
//! ([`FitOptions::band_bytes`]), whatever the number of layers or the size of the image.

use crate::error::{Error, Result};
use crate::grid::AngleGrid;
use crate::image::LinearImage;
use crate::pca::{basis_rows, rgb_to_ycocg, CoefficientFormat, PcaBasis};
use crate::reader::{BlobRows, MaterialFile};
use half::f16;
use nalgebra::{Cholesky, DMatrix, DVectorViewMut, Dyn};

/// How the basis is fitted.
#[derive(Clone, Debug)]
pub struct FitOptions {
    /// The Gram matrix is computed over at most this many texels (a stratified sample).
    pub max_sample_texels: usize,
    /// Subspace iterations.
    pub iterations: u32,
    /// Bytes the projection's per-texel accumulators (2k f32 a texel) may take at once: the texels
    /// are projected a band of rows at a time that fits (at least one row), so a conversion's memory
    /// does not grow with the image ([`project_bands`]). The result does not depend on it.
    pub band_bytes: usize,
}

/// [`FitOptions::band_bytes`] unless told otherwise (32 MiB; a band's coefficients take as much again).
pub const DEFAULT_BAND_BYTES: usize = 32 << 20;

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_sample_texels: 16384,
            iterations: 80,
            band_bytes: DEFAULT_BAND_BYTES,
        }
    }
}

/// A fitted basis: up to `k_max` functions at the grid's nodes, most significant first.
#[derive(Clone, Debug)]
pub struct Fit {
    pub grid: AngleGrid,
    /// `nodes[j][d]`: basis function j at node d (0 the pole, 1 + r·P + p ring node r, azimuth p); unit
    /// length, orthogonal.
    pub nodes: Vec<Vec<f64>>,
    /// The matching eigenvalues of the sample's Gram matrix (energy captured by each function).
    pub energy: Vec<f64>,
}

/// The layer that holds node `d` of `grid`.
pub fn node_layer(grid: &AngleGrid, d: usize) -> u32 {
    if d == 0 {
        return grid.pole_node();
    }
    let first = u32::from(grid.theta_deg()[0] == 0.0);
    let p = grid.phi_count() as usize;
    let (r, az) = ((d - 1) / p, (d - 1) % p);
    grid.node(r as u32 + first, az as u32)
}

/// Number of nodes (columns of the matrix) of `grid`.
pub fn node_count(grid: &AngleGrid) -> usize {
    (basis_rows(grid) as usize - 1) * grid.phi_count() as usize + 1
}

/// One layer of a raw file, decoded to YCoCg per texel.
fn layer_ycocg(file: &MaterialFile, layer: u32) -> Result<Vec<[f32; 3]>> {
    let bytes = file.read_layer_vec(layer, 0)?;
    Ok(texels_ycocg(file, &bytes))
}

/// Stored texels of a raw file decoded to YCoCg.
fn texels_ycocg(file: &MaterialFile, bytes: &[u8]) -> Vec<[f32; 3]> {
    let f = file.texel_format();
    let bpt = f.bytes_per_texel();
    (0..bytes.len() / bpt)
        .map(|i| {
            let t = f.decode(bytes, i * bpt);
            rgb_to_ycocg([t[0], t[1], t[2]])
        })
        .collect()
}

/// The next band of `rows` rows from `first_row` on of mip 0 of `layer`, decoded to YCoCg: from the
/// layer's reader when it is stored uncompressed (bands read in order, its checksum checked with the
/// last), else read whole (checksum checked) and cut.
fn rows_ycocg(
    file: &MaterialFile,
    layer: u32,
    reader: Option<&mut BlobRows<'_>>,
    (first_row, rows): (u32, u32),
    buf: &mut Vec<u8>,
) -> Result<Vec<[f32; 3]>> {
    let row = file.width() as usize * file.texel_format().bytes_per_texel();
    let (start, len) = (first_row as usize * row, rows as usize * row);
    if rows == file.height() {
        return layer_ycocg(file, layer);
    }
    if let Some(r) = reader {
        buf.resize(len, 0);
        r.read(buf)?;
        return Ok(texels_ycocg(file, buf));
    }
    let whole = file.read_layer_vec(layer, 0)?;
    Ok(texels_ycocg(file, &whole[start..start + len]))
}

fn raw_only(file: &MaterialFile) -> Result<()> {
    if file.pca().is_some() {
        return Err(Error::invalid(
            "the file is already a PCA; convert it to raw layers first",
        ));
    }
    Ok(())
}

/// Fits up to `k_max` basis functions to a raw-layer file.
pub fn fit(file: &MaterialFile, k_max: u32, opts: &FitOptions) -> Result<Fit> {
    raw_only(file)?;
    let grid = file.grid().clone();
    let d = node_count(&grid);
    let n = file.width() as usize * file.height() as usize;
    let s = n.min(opts.max_sample_texels.max(1));
    // Stratified sample: one texel from each of `s` equal runs, jittered by a hash so regular patterns
    // do not alias with the stride.
    let sample: Vec<usize> = (0..s)
        .map(|i| {
            let (a, b) = (i * n / s, ((i + 1) * n / s).max(i * n / s + 1));
            let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 33;
            a + (h as usize) % (b - a)
        })
        .collect();
    let rows = 3 * s;
    let mut a = vec![0f32; d * rows];
    let f = file.texel_format();
    let bpt = f.bytes_per_texel();
    let mut bytes = Vec::new();
    for node in 0..d {
        // One layer's stored bytes at a time; only the sampled texels are decoded.
        bytes.resize(file.layer_len(0)?, 0);
        file.read_layer(node_layer(&grid, node), 0, &mut bytes)?;
        let col = &mut a[node * rows..(node + 1) * rows];
        for (i, &t) in sample.iter().enumerate() {
            let c = f.decode(&bytes, t * bpt);
            col[3 * i..3 * i + 3].copy_from_slice(&rgb_to_ycocg([c[0], c[1], c[2]]));
        }
    }
    drop(bytes);
    let mut g = vec![0f64; d * d];
    for i in 0..d {
        for j in i..d {
            let v = dot(&a[i * rows..(i + 1) * rows], &a[j * rows..(j + 1) * rows]);
            g[i * d + j] = v;
            g[j * d + i] = v;
        }
    }
    drop(a);
    let k = (k_max as usize).min(d);
    let (mut vectors, mut values) = top_eigenvectors(&g, d, k, opts.iterations);
    // A grid with fewer nodes than functions asked for: the rest are zero (they carry nothing).
    while vectors.len() < k_max as usize {
        vectors.push(vec![0.0; d]);
        values.push(0.0);
    }
    Ok(Fit {
        grid,
        nodes: vectors,
        energy: values,
    })
}

/// Σ x·y in f64, from f32 lanes summed in short runs (vectorises, keeps f64 accuracy overall).
fn dot(x: &[f32], y: &[f32]) -> f64 {
    let mut total = 0.0f64;
    for (cx, cy) in x.chunks(256).zip(y.chunks(256)) {
        let mut lanes = [0f32; 8];
        let mut ix = cx.chunks_exact(8);
        let mut iy = cy.chunks_exact(8);
        for (a, b) in (&mut ix).zip(&mut iy) {
            for l in 0..8 {
                lanes[l] += a[l] * b[l];
            }
        }
        let mut sum: f64 = lanes.iter().map(|&v| v as f64).sum();
        for (a, b) in ix.remainder().iter().zip(iy.remainder()) {
            sum += (*a as f64) * (*b as f64);
        }
        total += sum;
    }
    total
}

/// The `k` leading eigenpairs of the symmetric positive semi-definite `g` (d × d): subspace iteration on
/// k + 8 vectors, then Rayleigh–Ritz. Vectors are unit length; each is signed so its largest-magnitude
/// entry is positive (deterministic output).
fn top_eigenvectors(g: &[f64], d: usize, k: usize, iterations: u32) -> (Vec<Vec<f64>>, Vec<f64>) {
    let m = (k + 8).min(d);
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut q: Vec<Vec<f64>> = (0..m)
        .map(|_| {
            (0..d)
                .map(|_| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                })
                .collect()
        })
        .collect();
    orthonormalize(&mut q);
    let apply = |v: &[f64]| -> Vec<f64> {
        (0..d)
            .map(|i| {
                let row = &g[i * d..(i + 1) * d];
                row.iter().zip(v).map(|(a, b)| a * b).sum()
            })
            .collect()
    };
    for _ in 0..iterations {
        q = q.iter().map(|v| apply(v)).collect();
        orthonormalize(&mut q);
    }
    let gq: Vec<Vec<f64>> = q.iter().map(|v| apply(v)).collect();
    let mut h = vec![0f64; m * m];
    for i in 0..m {
        for j in 0..m {
            h[i * m + j] = q[i].iter().zip(&gq[j]).map(|(a, b)| a * b).sum();
        }
    }
    let (values, vecs) = symmetric_eigen(&h, m);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    let mut out = Vec::with_capacity(k);
    let mut energy = Vec::with_capacity(k);
    for &c in order.iter().take(k) {
        let mut v = vec![0f64; d];
        for (i, qi) in q.iter().enumerate() {
            let w = vecs[i * m + c];
            for (o, x) in v.iter_mut().zip(qi) {
                *o += w * x;
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
        let big = v
            .iter()
            .copied()
            .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
        let sign = if big < 0.0 { -1.0 } else { 1.0 };
        out.push(v.iter().map(|x| sign * x / norm).collect());
        energy.push(values[c].max(0.0));
    }
    (out, energy)
}

/// Modified Gram–Schmidt, twice ("twice is enough" for orthogonality to working precision). A vector
/// that (nearly) lies in the span of the previous ones — the matrix has lower rank than the subspace —
/// is replaced by a unit axis not yet spanned.
fn orthonormalize(q: &mut [Vec<f64>]) {
    let d = q[0].len();
    let mut axis = 0;
    for i in 0..q.len() {
        loop {
            let before = q[i].iter().map(|x| x * x).sum::<f64>().sqrt();
            for _pass in 0..2 {
                for j in 0..i {
                    let p: f64 = q[i].iter().zip(&q[j]).map(|(a, b)| a * b).sum();
                    let (head, tail) = q.split_at_mut(i);
                    for (x, y) in tail[0].iter_mut().zip(&head[j]) {
                        *x -= p * y;
                    }
                }
            }
            let n = q[i].iter().map(|x| x * x).sum::<f64>().sqrt();
            if n > 1e-10 * before && n > 1e-250 {
                q[i].iter_mut().for_each(|x| *x /= n);
                break;
            }
            if axis >= d {
                // More vectors than dimensions cannot happen (m ≤ d); keep what we have.
                break;
            }
            q[i] = (0..d).map(|e| f64::from(e == axis)).collect();
            axis += 1;
        }
    }
}

/// Eigen-decomposition of the symmetric m × m `a` (row-major; nalgebra's symmetric QR algorithm):
/// (eigenvalues, eigenvectors as columns of an m × m row-major matrix).
fn symmetric_eigen(a: &[f64], m: usize) -> (Vec<f64>, Vec<f64>) {
    let e = nalgebra::DMatrix::from_row_slice(m, m, a).symmetric_eigen();
    let mut v = vec![0f64; m * m];
    for i in 0..m {
        for c in 0..m {
            v[i * m + c] = e.eigenvectors[(i, c)];
        }
    }
    (e.eigenvalues.iter().copied().collect(), v)
}

/// The coefficient images of a file for the first `k` functions of `fit`, and the basis they go with.
pub struct Projection {
    pub basis: PcaBasis,
    /// `k / 2` slices of decoded (linear) coefficients, rows bottom first (see [`crate::pca`]).
    pub slices: Vec<LinearImage>,
}

/// A pivot of the Cholesky factorisation of BᵀB that is not positive (a stored basis function that
/// rounding made dependent on the earlier ones) is replaced by this, so such a function gets a
/// finite, small coefficient instead of NaN.
const PIVOT_FLOOR: f64 = 1e-12;

/// Solves the small normal equations (BᵀB) x = r in place for each texel, with B the stored basis:
/// nalgebra's Cholesky factorisation of BᵀB, once, then two triangular solves per texel.
struct NormalEquations {
    n: usize,
    cholesky: Cholesky<f64, Dyn>,
}

impl NormalEquations {
    fn new(b: &[Vec<f64>], n: usize) -> NormalEquations {
        let gram = DMatrix::from_fn(n, n, |i, j| {
            b[i].iter().zip(&b[j]).map(|(x, y)| x * y).sum()
        });
        // `new_with_substitute` fails only where the substitute has no square root.
        let cholesky =
            Cholesky::new_with_substitute(gram, PIVOT_FLOOR).expect("the pivot floor is positive");
        NormalEquations { n, cholesky }
    }

    fn solve(&self, r: &mut [f32]) {
        let n = self.n;
        let mut y = [0f64; 64];
        for (y, &r) in y.iter_mut().zip(&r[..n]) {
            *y = r as f64;
        }
        self.cholesky
            .solve_mut(&mut DVectorViewMut::from_slice(&mut y[..n], n));
        for (r, &y) in r.iter_mut().zip(&y[..n]) {
            *r = y as f32;
        }
    }
}

/// Projects every texel of `file` onto the first `k` functions of `fit` (k a multiple of 4, at most
/// the fit's count) and quantises the decode tables for `format`. Holds every slice in memory (what
/// [`Projection`] is); a conversion streams them instead ([`project_bands`]).
pub fn project(
    file: &MaterialFile,
    fit: &Fit,
    k: u32,
    format: CoefficientFormat,
) -> Result<Projection> {
    let (w, h) = (file.width(), file.height());
    let mut slices: Vec<LinearImage> = Vec::new();
    let basis = project_bands(file, fit, k, format, DEFAULT_BAND_BYTES, |first, band| {
        if slices.is_empty() {
            slices = (0..band.len())
                .map(|_| LinearImage::filled(w, h, [0.0; 4]))
                .collect();
        }
        for (img, b) in slices.iter_mut().zip(band) {
            img.texels[first..first + b.len()].copy_from_slice(b);
        }
        Ok(())
    })?;
    Ok(Projection { basis, slices })
}

/// [`project`] a band of rows at a time, in memory that does not grow with the image: the band's
/// accumulators (2k f32 a texel, at most `band_bytes`, at least one row) and one layer's band of rows
/// (read by rows from an uncompressed layer, its checksum checked with its last band; a compressed
/// one is read whole once per band). Each
/// texel's figures are those of a whole-image projection (every texel is solved on its own, the nodes
/// summed in the same order), so the band size changes nothing. `sink(first, slices)` gets every
/// band in order: `slices[s]` holds the band's decoded coefficients of slice s, texels `first ..` of
/// the image (rows bottom first). Returns the basis with its decode tables (for `Unorm8` the range of
/// each slice and component over every texel).
pub fn project_bands(
    file: &MaterialFile,
    fit: &Fit,
    k: u32,
    format: CoefficientFormat,
    band_bytes: usize,
    mut sink: impl FnMut(usize, &[Vec<[f32; 4]>]) -> Result<()>,
) -> Result<PcaBasis> {
    raw_only(file)?;
    if k == 0 || k % 4 != 0 || k as usize > fit.nodes.len() {
        return Err(Error::invalid(format!(
            "{k} basis functions: a multiple of 4 up to the {} fitted",
            fit.nodes.len()
        )));
    }
    if file.grid() != &fit.grid {
        return Err(Error::invalid("the fit was made for another grid"));
    }
    let grid = &fit.grid;
    let d = node_count(grid);
    let ku = k as usize;
    let kc = ku / 2;
    // The basis as the file will hold it: rounded to binary16.
    let stored: Vec<Vec<f64>> = fit.nodes[..ku]
        .iter()
        .map(|v| {
            v.iter()
                .map(|&x| f16::from_f32(x as f32).to_f64())
                .collect()
        })
        .collect();
    let (w, h) = (file.width(), file.height());
    let per = ku + 2 * kc; // Y: k, Co: k/2, Cg: k/2
    let band_rows = (band_bytes / (w as usize * per * 4).max(1)).clamp(1, h as usize) as u32;
    let full = NormalEquations::new(&stored, ku);
    let chroma = NormalEquations::new(&stored[..kc], kc);
    let q = ku / 4;
    // Per slice and component: the range over every texel, in texel order (for Unorm8's tables).
    let mut range = vec![(f32::MAX, f32::MIN); 4 * 2 * q];
    let mut buf = Vec::new();
    // One reader per uncompressed layer, read band after band (none when one band is the image).
    let mut readers = Vec::with_capacity(d);
    for node in 0..d {
        readers.push(if band_rows < h {
            file.blob_rows(node_layer(grid, node), 0)?
        } else {
            None
        });
    }
    let mut first_row = 0u32;
    while first_row < h {
        let rows = band_rows.min(h - first_row);
        let n = w as usize * rows as usize;
        let mut acc = Vec::new();
        acc.try_reserve_exact(n * per)
            .map_err(|_| Error::OutOfMemory(format!("{} coefficient accumulators", n * per)))?;
        acc.resize(n * per, 0f32);
        for (node, reader) in readers.iter_mut().enumerate() {
            let layer = node_layer(grid, node);
            let texels = rows_ycocg(file, layer, reader.as_mut(), (first_row, rows), &mut buf)?;
            let b: Vec<f32> = stored.iter().map(|v| v[node] as f32).collect();
            for (t, a) in texels.iter().zip(acc.chunks_exact_mut(per)) {
                let (ay, ac) = a.split_at_mut(ku);
                for j in 0..ku {
                    ay[j] += t[0] * b[j];
                }
                for j in 0..kc {
                    ac[j] += t[1] * b[j];
                    ac[kc + j] += t[2] * b[j];
                }
            }
        }
        for a in acc.chunks_exact_mut(per) {
            let (ay, ac) = a.split_at_mut(ku);
            full.solve(ay);
            let (co, cg) = ac.split_at_mut(kc);
            chroma.solve(co);
            chroma.solve(cg);
        }
        // Slices: Y four at a time, then (Co[2s], Co[2s+1], Cg[2s], Cg[2s+1]).
        let mut slices: Vec<Vec<[f32; 4]>> = (0..2 * q).map(|_| vec![[0.0; 4]; n]).collect();
        for (i, a) in acc.chunks_exact(per).enumerate() {
            for s in 0..q {
                slices[s][i] = [a[4 * s], a[4 * s + 1], a[4 * s + 2], a[4 * s + 3]];
                let (co, cg) = (&a[ku..ku + kc], &a[ku + kc..]);
                slices[q + s][i] = [co[2 * s], co[2 * s + 1], cg[2 * s], cg[2 * s + 1]];
            }
        }
        drop(acc);
        if format == CoefficientFormat::Unorm8 {
            for (s, texels) in slices.iter().enumerate() {
                for c in 0..4 {
                    let r = &mut range[4 * s + c];
                    *r = texels
                        .iter()
                        .fold(*r, |(lo, hi), t| (lo.min(t[c]), hi.max(t[c])));
                }
            }
        }
        sink(first_row as usize * w as usize, &slices)?;
        first_row += rows;
    }
    let mut scale = vec![1f32; 4 * 2 * q];
    let mut offset = vec![0f32; 4 * 2 * q];
    if format == CoefficientFormat::Unorm8 {
        for (i, &(lo, hi)) in range.iter().enumerate() {
            let (lo, hi) = (lo.max(-crate::pca::HALF_MAX), hi.min(crate::pca::HALF_MAX));
            offset[i] = lo;
            scale[i] = (hi - lo).max(0.0);
        }
    }
    PcaBasis::from_nodes(grid, &fit.nodes[..ku], format, scale, offset)
}

impl Projection {
    /// Slice `s`'s texels as stored (before the decode table): what is encoded into the file.
    pub fn stored_slice(&self, s: usize) -> LinearImage {
        let img = &self.slices[s];
        LinearImage {
            width: img.width,
            height: img.height,
            texels: img
                .texels
                .iter()
                .map(|&t| stored_texel(&self.basis, s, t))
                .collect(),
        }
    }
}

/// Decoded coefficients `t` of slice `s` as stored (the decode table undone): what is encoded.
pub fn stored_texel(basis: &PcaBasis, s: usize, t: [f32; 4]) -> [f32; 4] {
    let scale = &basis.decode_scale()[4 * s..4 * s + 4];
    let offset = &basis.decode_offset()[4 * s..4 * s + 4];
    [0, 1, 2, 3].map(|c| {
        if scale[c] > 0.0 {
            (t[c] - offset[c]) / scale[c]
        } else if basis.format() == CoefficientFormat::Half {
            t[c]
        } else {
            0.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::writer::{write_material, WriteOptions};

    /// Bᵀ v: what the projection accumulates for a texel whose values over the nodes are `v`.
    fn rhs(b: &[Vec<f64>], v: &[f64]) -> Vec<f32> {
        b.iter()
            .map(|f| f.iter().zip(v).map(|(p, q)| p * q).sum::<f64>() as f32)
            .collect()
    }

    #[test]
    fn the_normal_equations_give_the_coefficients_and_a_dependent_function_stays_finite() {
        let b = vec![
            vec![0.5, 0.5, 0.5, 0.5, 0.0],
            vec![0.1, -0.6, 0.2, 0.3, 0.7],
            vec![0.3, 0.0, 0.9, -0.2, 0.1],
        ];
        let x = [0.7, -1.2, 0.4];
        let v: Vec<f64> = (0..5)
            .map(|d| (0..3).map(|j| x[j] * b[j][d]).sum())
            .collect();
        let mut r = rhs(&b, &v);
        NormalEquations::new(&b, 3).solve(&mut r);
        for j in 0..3 {
            assert!((r[j] as f64 - x[j]).abs() < 1e-5, "{r:?}");
        }
        // A function repeated and one that is zero: BᵀB is singular, their pivots are 0 and floored,
        // and the coefficients are finite and still reproduce v.
        let b = vec![b[0].clone(), b[0].clone(), vec![0.0; 5], b[1].clone()];
        let v: Vec<f64> = (0..5).map(|d| 0.7 * b[0][d] - 1.2 * b[3][d]).collect();
        let mut r = rhs(&b, &v);
        NormalEquations::new(&b, 4).solve(&mut r);
        assert!(r.iter().all(|c| c.is_finite()), "{r:?}");
        assert_eq!(r[2], 0.0, "{r:?}");
        for (d, want) in v.iter().enumerate() {
            let got: f64 = (0..4).map(|j| r[j] as f64 * b[j][d]).sum();
            assert!(
                (got - want).abs() < 1e-5,
                "node {d}: {got} vs {want} ({r:?})"
            );
        }
    }

    /// Projecting by bands reads every uncompressed layer a band at a time and still checks its
    /// checksum (FORMAT.md § 9): a byte changed on disk after the fit fails the projection with the
    /// checksum error naming the layer.
    #[test]
    fn banded_projection_checks_each_layer_checksum() {
        use std::io::{Seek, SeekFrom, Write};
        let dir = tempfile::tempdir().unwrap();
        let grid = AngleGrid::uniform(2, 3).unwrap();
        let (w, h) = (20, 12);
        let layers: Vec<LinearImage> = (0..grid.measured_node_count())
            .map(|l| {
                let mut img = LinearImage::filled(w, h, [0.0; 4]);
                for (i, t) in img.texels.iter_mut().enumerate() {
                    let v = ((i as u32 * 7 + l * 13) % 29) as f32 / 29.0;
                    *t = [v, 0.5 * v, 1.0 - v, 1.0];
                }
                img
            })
            .collect();
        let path = dir.path().join("raw.abtf");
        write_material(&path, grid, &layers, WriteOptions::default()).unwrap();
        let file = MaterialFile::open(&path).unwrap();
        let fit = fit(&file, 4, &FitOptions::default()).unwrap();
        let one_row = (w as usize) * 8 * 4;
        let mut bands = 0;
        project_bands(&file, &fit, 4, CoefficientFormat::Half, one_row, |_, _| {
            bands += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!(bands, h);
        let e = file.entry(2, 0).unwrap();
        let mut f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.seek(SeekFrom::Start(e.offset + e.stored_len - 1))
            .unwrap();
        f.write_all(&[0x5a]).unwrap();
        drop(f);
        match project_bands(&file, &fit, 4, CoefficientFormat::Half, one_row, |_, _| {
            Ok(())
        }) {
            Err(Error::Checksum(what)) => assert_eq!(what, "layer 2 mip 0"),
            other => panic!("{:?}", other.map(|_| ())),
        }
    }
}
