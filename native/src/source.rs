//! Nodes into values, whatever the representation: the one way every consumer (diff, contact sheet,
//! conversion, validation, the CLI's reports) gets the linear image of a grid node.
//!
//! A *node* is a point of the angle grid ([`crate::AngleGrid::node`], plus the pole node): what a
//! lookup returns. A *slice* is what the file stores per texel array ([`MaterialFile::read_layer`]): for
//! a raw file one layer per node (slice i is node i), for a PCA file the coefficient slices, from which
//! every node is reconstructed with the basis ([`crate::pca`]).

use crate::error::{Error, Result};
use crate::image::{mip_size, LinearImage};
use crate::pca::{PcaBasis, Representation};
use crate::reader::MaterialFile;

/// Turns nodes of one file into linear images at one mip level, one node at a time.
///
/// Memory does not grow with the number of nodes or slices: a raw node is its one stored layer,
/// decoded; a PCA node is reconstructed into its image one coefficient slice at a time
/// ([`PcaBasis::accumulate`]), each slice read a band of [`BAND_TEXELS`] texels at a time when it is
/// stored uncompressed (straight from the file) or whole when compressed (one slice, decompressed, at a
/// time). So a node costs its image plus at most one stored slice, whatever k — instead of every
/// coefficient slice decoded to f32 up front ([`PcaImage`], k / 2 × 16 bytes a texel). The price: a PCA
/// node reads (and a compressed one decompresses) every slice again.
pub struct NodeSource<'a> {
    file: &'a MaterialFile,
    mip: u32,
    pca: Option<PcaBasis>,
}

/// Texels of one band of rows read from an uncompressed coefficient slice at a time (at least one row).
pub const BAND_TEXELS: usize = 16384;

impl<'a> NodeSource<'a> {
    /// The nodes of `file` at mip 0.
    pub fn new(file: &'a MaterialFile) -> Result<Self> {
        NodeSource::at_mip(file, 0)
    }

    /// The nodes of `file` at mip `mip` (a PCA reconstructs them from that mip of its coefficient
    /// slices; the reconstruction is linear, so this is the mip of the reconstructed node up to the
    /// clamp to non-negative radiance).
    pub fn at_mip(file: &'a MaterialFile, mip: u32) -> Result<Self> {
        if mip >= file.mip_count() {
            return Err(Error::invalid(format!(
                "mip {mip} is out of range (the file has {} mips)",
                file.mip_count()
            )));
        }
        let pca = match file.pca() {
            None => None,
            Some(basis) => {
                // Every slice read whole once, one at a time (checksums, decompression): a damaged
                // file fails here, as it did when every slice was decoded up front (each node's reads
                // check them again).
                let mut buf = alloc_bytes(file.layer_len(mip)?, "one coefficient slice")?;
                for s in 0..basis.slice_count() {
                    file.read_layer(s, mip, &mut buf)?;
                }
                Some(basis.clone())
            }
        };
        Ok(NodeSource { file, mip, pca })
    }

    /// The file underneath.
    pub fn file(&self) -> &MaterialFile {
        self.file
    }

    /// How the file stores its values.
    pub fn representation(&self) -> Representation {
        self.file.representation()
    }

    /// Every node of the grid: θ count × φ count + the pole node.
    pub fn node_count(&self) -> u32 {
        self.file.grid().node_count()
    }

    /// Width and height of the images this source gives, texels.
    pub fn size(&self) -> (u32, u32) {
        mip_size(self.file.width(), self.file.height(), self.mip)
    }

    /// The linear RGBA image of `node` (rows bottom first). Raw: the stored layer, decoded (sRGB →
    /// linear). PCA: the reconstruction, never negative, A = 1. A node ≥ [`NodeSource::node_count`] is
    /// an invalid argument.
    pub fn node(&self, node: u32) -> Result<LinearImage> {
        if node >= self.node_count() {
            return Err(Error::invalid(format!(
                "node {node} is out of range (the grid has {} nodes: {} θ × {} φ + the pole)",
                self.node_count(),
                self.file.grid().theta_count(),
                self.file.grid().phi_count()
            )));
        }
        match &self.pca {
            None => decode_slice(self.file, node, self.mip),
            Some(basis) => self.reconstruct(basis, node),
        }
    }

    /// PCA node `node`: Σ over the slices, in slice order, of the decoded coefficients × the basis at
    /// the node, accumulated in the image itself (Y, Co, Cg in R, G, B), then YCoCg → RGB, clamped,
    /// A = 1 — [`PcaImage::node`] to the bit, without every slice in memory.
    fn reconstruct(&self, basis: &PcaBasis, node: u32) -> Result<LinearImage> {
        let (width, height) = self.size();
        let (w, n) = (width as usize, width as usize * height as usize);
        let (r, c) = basis.node_of(node);
        let b: Vec<f32> = (0..basis.basis_count())
            .map(|j| basis.value(j, r, c))
            .collect();
        let mut texels = Vec::new();
        texels
            .try_reserve_exact(n)
            .map_err(|_| Error::OutOfMemory(format!("{n} texels for node {node}")))?;
        texels.resize(n, [0f32; 4]);
        let format = self.file.texel_format();
        let bpt = format.bytes_per_texel();
        let band_rows = (BAND_TEXELS / w.max(1)).max(1);
        // Decoded coefficients of one run of texels at a time (on the stack).
        const RUN: usize = 256;
        let add = |s: u32, bytes: &[u8], acc: &mut [[f32; 4]]| {
            let mut coeffs = [[0f32; 4]; RUN];
            for (bytes, acc) in bytes.chunks(RUN * bpt).zip(acc.chunks_mut(RUN)) {
                let coeffs = &mut coeffs[..acc.len()];
                format.decode_into(bytes, coeffs);
                for (a, &c) in acc.iter_mut().zip(coeffs.iter()) {
                    let mut yc = [a[0], a[1], a[2]];
                    basis.accumulate(s, basis.decode(s, c), &b, &mut yc);
                    a[..3].copy_from_slice(&yc);
                }
            }
        };
        let band_texels = band_rows * w;
        let slices = basis.slice_count();
        let mut rows = Vec::with_capacity(slices as usize);
        for s in 0..slices {
            match self.file.blob_rows(s, self.mip)? {
                Some(r) => rows.push(r),
                None => break,
            }
        }
        if rows.len() == slices as usize {
            // Every slice stored uncompressed: band by band, each band's rows of every slice straight
            // from the file (the band's accumulators stay in cache; each slice's checksum is checked
            // as its last band is read).
            let mut band = vec![0u8; band_texels.min(n) * bpt];
            for acc in texels.chunks_mut(band_texels) {
                let bytes = &mut band[..acc.len() * bpt];
                for (s, r) in rows.iter_mut().enumerate() {
                    r.read(bytes)?;
                    add(s as u32, bytes, acc);
                }
            }
        } else {
            // Some slice compressed: slice by slice, each one whole (one at a time, the buffer
            // reused). The order of the additions per texel is the same.
            let mut whole = alloc_bytes(n * bpt, "one coefficient slice")?;
            for s in 0..slices {
                self.file.read_layer(s, self.mip, &mut whole)?;
                for (acc, bytes) in texels
                    .chunks_mut(band_texels)
                    .zip(whole.chunks(band_texels * bpt))
                {
                    add(s, bytes, acc);
                }
            }
        }
        for t in &mut texels {
            let rgb = PcaBasis::finish([t[0], t[1], t[2]]);
            *t = [rgb[0], rgb[1], rgb[2], 1.0];
        }
        Ok(LinearImage {
            width,
            height,
            texels,
        })
    }
}

/// A zeroed buffer of `n` bytes, or [`Error::OutOfMemory`] instead of an abort.
fn alloc_bytes(n: usize, what: &str) -> Result<Vec<u8>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| Error::OutOfMemory(format!("{n} bytes for {what}")))?;
    v.resize(n, 0);
    Ok(v)
}

/// The stored slices that loading `nodes` needs, ascending. Raw: the nodes' own layers. PCA: every
/// coefficient slice (each texel's reconstruction at any node uses all of them), plus the basis.
pub fn slices_for_nodes(file: &MaterialFile, nodes: &[u32]) -> Result<Vec<u32>> {
    let count = file.grid().node_count();
    if let Some(&n) = nodes.iter().find(|&&n| n >= count) {
        return Err(Error::invalid(format!(
            "node {n} is out of range (the grid has {count} nodes)"
        )));
    }
    Ok(match file.pca() {
        Some(p) => (0..p.slice_count()).collect(),
        None => {
            let mut v = nodes.to_vec();
            v.sort_unstable();
            v.dedup();
            v
        }
    })
}

/// Stored slice `slice` at `mip`, decoded to linear RGBA (no PCA decode tables applied).
pub fn decode_slice(src: &MaterialFile, slice: u32, mip: u32) -> Result<LinearImage> {
    let bytes = src.read_layer_vec(slice, mip)?;
    let f = src.texel_format();
    let bpt = f.bytes_per_texel();
    let (width, height) = mip_size(src.width(), src.height(), mip);
    Ok(LinearImage {
        width,
        height,
        texels: (0..bytes.len() / bpt)
            .map(|i| f.decode(&bytes, i * bpt))
            .collect(),
    })
}

/// Samples the decoded coefficients of every slice at (u, v) (bilinear, repeat) from raw slice bytes.
pub fn sample_coefficients(
    basis: &PcaBasis,
    slices: &[&[u8]],
    width: u32,
    height: u32,
    u: f32,
    v: f32,
    out: &mut [[f32; 4]],
) {
    let format = basis.format().storage();
    for (s, (texels, o)) in slices.iter().zip(out.iter_mut()).enumerate() {
        let t = crate::sampler::LayerView {
            texels,
            format,
            width,
            height,
        }
        .sample(u, v);
        *o = basis.decode(s as u32, t);
    }
}

/// A PCA file's decoded coefficient slices (one mip) and basis: reconstructs any node. Holds every
/// slice decoded to f32 (k / 2 × 16 bytes a texel); [`NodeSource`] gives the same nodes, to the bit,
/// without (the reference its tests check it against).
pub struct PcaImage {
    pub basis: PcaBasis,
    /// Decoded coefficients per slice.
    pub slices: Vec<LinearImage>,
}

impl PcaImage {
    /// The coefficient slices at mip 0.
    pub fn read(src: &MaterialFile) -> Result<PcaImage> {
        PcaImage::read_mip(src, 0)
    }

    /// The coefficient slices at `mip`.
    pub fn read_mip(src: &MaterialFile, mip: u32) -> Result<PcaImage> {
        let basis = src
            .pca()
            .ok_or_else(|| Error::invalid("not a PCA file"))?
            .clone();
        let mut slices = Vec::new();
        for s in 0..basis.slice_count() {
            let mut img = decode_slice(src, s, mip)?;
            img.texels.iter_mut().for_each(|t| *t = basis.decode(s, *t));
            slices.push(img);
        }
        Ok(PcaImage { basis, slices })
    }

    /// The reconstruction of `node` (a measured node or the pole node), linear RGBA, A = 1.
    pub fn node(&self, node: u32) -> LinearImage {
        let (r, c) = self.basis.node_of(node);
        let k = self.basis.basis_count();
        let b: Vec<f32> = (0..k).map(|j| self.basis.value(j, r, c)).collect();
        let first = &self.slices[0];
        let mut coeffs = vec![[0f32; 4]; self.slices.len()];
        let texels = (0..first.texels.len())
            .map(|i| {
                for (s, img) in self.slices.iter().enumerate() {
                    coeffs[s] = img.texels[i];
                }
                let rgb = self.basis.reconstruct(&coeffs, &b);
                [rgb[0], rgb[1], rgb[2], 1.0]
            })
            .collect();
        LinearImage {
            width: first.width,
            height: first.height,
            texels,
        }
    }
}

/// The nodes of one material at one texture coordinate (u, v) — the point form of [`NodeSource`],
/// what the CPU reference ([`crate::Material::evaluate`]) blends, for any representation.
///
/// - Raw: node i is stored layer i (or, for a compacted subset, the slice holding it: `texels` maps
///   the node to its decoded mip-0 bytes), sampled bilinearly with repeat at (u, v).
/// - PCA: the coefficient slices are sampled at (u, v) once; node i is Σ coefficient × the basis at
///   node i, YCoCg → RGB, never negative.
// One lives on the stack for one evaluation; boxing the PCA coefficients would allocate per call.
#[allow(clippy::large_enum_variant)]
pub(crate) enum PointNodes<'a, T> {
    Raw {
        texels: T,
        format: crate::texel::TexelFormat,
        size: (u32, u32),
        uv: (f32, f32),
    },
    Pca {
        basis: &'a PcaBasis,
        /// The first `n` entries are the slices' decoded coefficients at (u, v) (on the stack: one
        /// evaluation allocates nothing here).
        coeffs: [[f32; 4]; crate::pca::MAX_BASIS as usize / 2],
        n: usize,
    },
}

/// What a raw form's `texels` is; the PCA form has none.
pub(crate) type SliceTexels = fn(u32) -> Result<std::sync::Arc<[u8]>>;

impl<'a> PointNodes<'a, SliceTexels> {
    /// The PCA form: `slices` are the decoded mip-0 coefficient slices (all of them), `size` their
    /// width and height.
    pub(crate) fn pca(
        basis: &'a PcaBasis,
        slices: &[&[u8]],
        size: (u32, u32),
        (u, v): (f32, f32),
    ) -> Self {
        let mut coeffs = [[0f32; 4]; crate::pca::MAX_BASIS as usize / 2];
        let n = slices.len().min(coeffs.len());
        sample_coefficients(basis, slices, size.0, size.1, u, v, &mut coeffs[..n]);
        PointNodes::Pca { basis, coeffs, n }
    }
}

impl<T: Fn(u32) -> Result<std::sync::Arc<[u8]>>> PointNodes<'_, T> {
    /// The linear RGB of `node` at (u, v).
    pub(crate) fn node(&self, node: u32) -> Result<[f32; 3]> {
        match self {
            PointNodes::Raw {
                texels,
                format,
                size,
                uv,
            } => {
                let t = texels(node)?;
                let s = crate::sampler::LayerView {
                    texels: &t,
                    format: *format,
                    width: size.0,
                    height: size.1,
                }
                .sample(uv.0, uv.1);
                Ok([s[0], s[1], s[2]])
            }
            PointNodes::Pca { basis, coeffs, n } => {
                let (r, c) = basis.node_of(node);
                let mut b = [0f32; crate::pca::MAX_BASIS as usize];
                let k = basis.basis_count() as usize;
                for (j, o) in b.iter_mut().enumerate().take(k) {
                    *o = basis.value(j as u32, r, c);
                }
                Ok(basis.reconstruct(&coeffs[..*n], &b))
            }
        }
    }

    /// The taps' blend of the nodes (before the observer fall-off). Raw, nearest / bilinear:
    /// Σ weight × node, zero weights skipped (they add exactly +0 and read nothing). PCA, nearest /
    /// bilinear: the basis is blended with the weights and reconstructed once — what the shader does;
    /// the same as blending the nodes' reconstructions except where a node clamps at 0. Catmull-Rom
    /// (both): its clamped two-stage blend over the node values.
    pub(crate) fn blend(&self, taps: &crate::lookup::AnyTaps) -> Result<[f64; 3]> {
        use crate::lookup::AnyTaps;
        match (self, taps) {
            (_, AnyTaps::Wide(w)) => w.combine(|n| self.node(n)),
            (PointNodes::Pca { basis, coeffs, n }, AnyTaps::Four(t)) => {
                if t.count == 0 {
                    return Ok([0.0; 3]);
                }
                let mut b = [0f32; crate::pca::MAX_BASIS as usize];
                let k = basis.basis_count() as usize;
                basis.interpolate(t, &mut b[..k]);
                Ok(basis.reconstruct(&coeffs[..*n], &b).map(f64::from))
            }
            (PointNodes::Raw { .. }, AnyTaps::Four(t)) => {
                let mut rgb = [0.0f64; 3];
                for (node, w) in t.iter() {
                    if w == 0.0 {
                        continue;
                    }
                    let s = self.node(node)?;
                    for c in 0..3 {
                        rgb[c] += w as f64 * s[c] as f64;
                    }
                }
                Ok(rgb)
            }
        }
    }
}
