//! A material ready for evaluation: an open file, a cache of decoded layers, and the CPU reference
//! `evaluate` — the value a shader must produce for (u, v), a light and a view.

use crate::error::{Error, Result};
use crate::lookup::{normalize, AnyTaps, Interpolation, Taps};
use crate::metadata::ObserverFalloff;
use crate::reader::MaterialFile;
use crate::source::PointNodes;
use std::ops::Deref;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Bytes of decoded slices a material keeps for evaluation unless told otherwise (1 GiB).
pub const DEFAULT_CACHE_BUDGET: u64 = 1 << 30;

/// Mip-0 layers kept decoded for evaluation, up to a byte budget (least recently used dropped first).
#[derive(Debug)]
struct LayerCache {
    layers: lru::LruCache<u32, Arc<[u8]>>,
    bytes: u64,
}

impl Default for LayerCache {
    fn default() -> Self {
        LayerCache {
            layers: lru::LruCache::unbounded(),
            bytes: 0,
        }
    }
}

impl LayerCache {
    /// Drops the least recently used slices until `incoming` more bytes fit `budget`.
    fn shrink_to(&mut self, budget: u64, incoming: u64) {
        while self.bytes + incoming > budget {
            match self.layers.pop_lru() {
                Some((_, old)) => self.bytes -= old.len() as u64,
                None => break,
            }
        }
    }
}

/// An open material. Reading methods take `&self` and may run on several threads at once.
#[derive(Debug)]
pub struct Material {
    file: MaterialFile,
    cache: Mutex<LayerCache>,
    cache_budget: AtomicU64,
}

impl Deref for Material {
    type Target = MaterialFile;
    fn deref(&self) -> &MaterialFile {
        &self.file
    }
}

impl From<MaterialFile> for Material {
    fn from(file: MaterialFile) -> Self {
        Material {
            file,
            cache: Mutex::default(),
            cache_budget: AtomicU64::new(DEFAULT_CACHE_BUDGET),
        }
    }
}

impl Material {
    /// Opens a file with the default limits.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        Ok(MaterialFile::open(path)?.into())
    }

    /// The open file underneath.
    pub fn file(&self) -> &MaterialFile {
        &self.file
    }

    /// Sets how many bytes of decoded slices evaluation may keep ([`DEFAULT_CACHE_BUDGET`] until
    /// set); slices beyond it are dropped at once, oldest first. A slice being evaluated stays alive
    /// while in use, so 0 keeps nothing between calls but still evaluates. Safe to call while other
    /// threads evaluate.
    pub fn set_cache_budget(&self, bytes: u64) {
        self.cache_budget.store(bytes, Ordering::Relaxed);
        let mut c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        c.shrink_to(bytes, 0);
    }

    /// The decode-cache budget in bytes.
    pub fn cache_budget(&self) -> u64 {
        self.cache_budget.load(Ordering::Relaxed)
    }

    /// Bytes of decoded slices the cache holds now.
    pub fn cached_bytes(&self) -> u64 {
        self.cache.lock().unwrap_or_else(|p| p.into_inner()).bytes
    }

    /// The taps for a tangent-space light direction: see [`crate::lookup`].
    pub fn lookup(&self, light: [f32; 3], mode: Interpolation) -> Result<Taps> {
        self.grid().lookup(light, mode)
    }

    /// The CPU reference: linear RGB for texture coordinates (u, v) (repeat), a tangent-space light and
    /// view direction (any non-zero length), using the file's observer fall-off.
    pub fn evaluate(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        mode: Interpolation,
    ) -> Result<[f32; 3]> {
        self.evaluate_with(u, v, light, view, mode, &self.metadata().observer_falloff)
    }

    /// [`Material::evaluate`] with an explicit observer fall-off (an override of the file's).
    pub fn evaluate_with(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        mode: Interpolation,
        falloff: &ObserverFalloff,
    ) -> Result<[f32; 3]> {
        let n = check_evaluate_inputs(u, v, view, falloff)?;
        let taps = self.grid().lookup_any(light, mode)?;
        if let Some(pca) = self.pca() {
            return self.evaluate_pca(pca, u, v, &taps, falloff.factor(n[2]));
        }
        self.shade(u, v, &taps, view, falloff, |layer| self.cached_layer(layer))
    }

    /// The PCA path of [`Material::evaluate_with`]: the coefficient slices (all of them, through
    /// the decode cache) as [`PointNodes`], blended, clamped (never negative or NaN), times the
    /// fall-off `f`.
    fn evaluate_pca(
        &self,
        pca: &crate::pca::PcaBasis,
        u: f32,
        v: f32,
        taps: &AnyTaps,
        f: f64,
    ) -> Result<[f32; 3]> {
        if f.is_nan() || f <= 0.0 {
            return Ok([0.0; 3]);
        }
        let slices: Vec<Arc<[u8]>> = (0..pca.slice_count())
            .map(|s| self.cached_layer(s))
            .collect::<Result<_>>()?;
        let views: Vec<&[u8]> = slices.iter().map(|s| &s[..]).collect();
        let nodes = PointNodes::pca(pca, &views, (self.width(), self.height()), (u, v));
        let rgb = nodes.blend(taps)?;
        Ok(rgb.map(|c| crate::pca::clamp_radiance((c * f) as f32)))
    }

    /// The evaluation shared by the full material and a compacted subset of it ([`crate::CompactLayers`]): `texels(i)` gives the
    /// decoded mip 0 of the tap index `i` (an original layer, or a compacted slice). The same
    /// arithmetic in the same order on the same bytes, so both give bit-identical results.
    pub(crate) fn shade(
        &self,
        u: f32,
        v: f32,
        taps: &AnyTaps,
        view: [f32; 3],
        falloff: &ObserverFalloff,
        texels: impl Fn(u32) -> Result<Arc<[u8]>>,
    ) -> Result<[f32; 3]> {
        if !(u.is_finite() && v.is_finite()) {
            return Err(Error::invalid(format!(
                "texture coordinates ({u}, {v}) must be finite"
            )));
        }
        falloff.validate()?;
        let view = normalize(view, "view")?;
        let f = falloff.factor(view[2]);
        let nodes = PointNodes::Raw {
            texels,
            format: self.texel_format(),
            size: (self.width(), self.height()),
            uv: (u, v),
        };
        let rgb = if f > 0.0 {
            nodes.blend(taps)?
        } else {
            [0.0; 3]
        };
        Ok(rgb.map(|c| (c * f) as f32))
    }

    /// Mip 0 of `layer`, decoded, from the cache or the file.
    pub fn cached_layer(&self, layer: u32) -> Result<Arc<[u8]>> {
        if let Some(hit) = self
            .cache
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .layers
            .get(&layer)
        {
            return Ok(hit.clone());
        }
        let data: Arc<[u8]> = self.read_layer_vec(layer, 0)?.into();
        let mut c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        let len = data.len() as u64;
        let budget = self.cache_budget();
        c.shrink_to(budget, len);
        // A slice larger than the whole budget is returned but not kept. Another thread may have
        // decoded the same slice meanwhile: count its bytes once.
        if len <= budget {
            if let Some(old) = c.layers.put(layer, data.clone()) {
                c.bytes -= old.len() as u64;
            }
            c.bytes += len;
        }
        Ok(data)
    }
}

/// What every evaluation checks before the lookup: finite texture coordinates, a valid fall-off and a
/// usable view direction (returned normalised).
pub(crate) fn check_evaluate_inputs(
    u: f32,
    v: f32,
    view: [f32; 3],
    falloff: &ObserverFalloff,
) -> Result<[f64; 3]> {
    if !(u.is_finite() && v.is_finite()) {
        return Err(Error::invalid(format!(
            "texture coordinates ({u}, {v}) must be finite"
        )));
    }
    falloff.validate()?;
    normalize(view, "view")
}
