//! A compacted stack of decoded layers: the mip-0 texels of a [`LayerSubset`] of a material, which
//! evaluates exactly like the whole material for every light whose taps it holds (the CPU twin of a
//! compacted texture array read through the remap table).

use crate::error::{Error, Result};
use crate::lookup::Interpolation;
use crate::material::Material;
use crate::metadata::ObserverFalloff;
use crate::subset::LayerSubset;
use std::sync::Arc;

/// A compacted stack of decoded layers ([`CompactLayers::load`]): evaluates through the remap.
#[derive(Debug)]
pub struct CompactLayers {
    pub(crate) material: Arc<Material>,
    pub(crate) subset: LayerSubset,
    /// Mip 0 of each slice, decoded.
    pub(crate) texels: Vec<Arc<[u8]>>,
}

impl CompactLayers {
    /// Decodes mip 0 of the subset's layers into a compacted stack (slice i = `subset.layers()[i]`)
    /// that evaluates exactly like the whole material for every light whose taps it holds.
    pub fn load(material: &Arc<Material>, subset: &LayerSubset) -> Result<CompactLayers> {
        subset.check_for(material.slice_count())?;
        let mut texels = Vec::with_capacity(subset.len());
        for &layer in subset.layers() {
            texels.push(Arc::<[u8]>::from(material.read_layer_vec(layer, 0)?));
        }
        Ok(CompactLayers {
            material: material.clone(),
            subset: subset.clone(),
            texels,
        })
    }

    pub fn subset(&self) -> &LayerSubset {
        &self.subset
    }

    /// Mip 0 texels of slice `slice` (GPU-ready, as `abtf_read_layer` gives them).
    pub fn slice_texels(&self, slice: u32) -> Option<&[u8]> {
        self.texels.get(slice as usize).map(|t| &t[..])
    }

    /// Decoded bytes held (mip 0 of every slice).
    pub fn bytes(&self) -> u64 {
        self.texels.iter().map(|t| t.len() as u64).sum()
    }

    /// [`Material::evaluate`] through the subset, with the file's observer fall-off. A light whose
    /// taps need a layer that is not loaded is an invalid argument.
    pub fn evaluate(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        mode: Interpolation,
    ) -> Result<[f32; 3]> {
        let falloff = self.material.metadata().observer_falloff;
        self.evaluate_with(u, v, light, view, mode, &falloff)
    }

    /// [`Material::evaluate_with`] through the subset.
    pub fn evaluate_with(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        mode: Interpolation,
        falloff: &ObserverFalloff,
    ) -> Result<[f32; 3]> {
        crate::material::check_evaluate_inputs(u, v, view, falloff)?;
        let taps = self.material.grid().lookup_any(light, mode)?;
        let taps = self.subset.remap_any(&taps)?;
        self.material.shade(u, v, &taps, view, falloff, |slice| {
            self.texels.get(slice as usize).cloned().ok_or_else(|| {
                Error::invalid(format!("slice {slice} is beyond the compacted stack"))
            })
        })
    }
}
