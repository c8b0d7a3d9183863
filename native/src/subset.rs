//! A subset of a material's layers, compacted: what a scene needs ([`crate::plan`]) uploaded into a
//! smaller texture array. Slice i of the compacted array holds original layer `layers()[i]`; the
//! *remap* table sends an original layer to its slice, or −1 when it is not loaded. The lookup is
//! unchanged: its taps go through the remap ([`LayerSubset::remap_taps`], [`LayerSubset::remap_wide`];
//! `ABTF_REMAP` in shaders/abtf.hlsl), so a light whose taps are all loaded shades bit for bit as
//! with the whole material.

use crate::error::{Error, Result};
use crate::lookup::{AnyTaps, Taps, WideTaps};

/// Which layers are loaded, in ascending order, and the remap from original layers to slices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LayerSubset {
    layers: Vec<u32>,
    remap: Vec<i32>,
}

impl LayerSubset {
    /// The subset of a material with `layer_count` layers holding `layers` (any order; duplicates are
    /// merged). A layer ≥ `layer_count` is an invalid argument.
    pub fn new(layer_count: u32, layers: impl IntoIterator<Item = u32>) -> Result<Self> {
        if layer_count as u64 > i32::MAX as u64 {
            return Err(Error::invalid(format!(
                "{layer_count} layers do not fit a remap table"
            )));
        }
        let mut present = vec![false; layer_count as usize];
        for l in layers {
            let slot = present.get_mut(l as usize).ok_or_else(|| {
                Error::invalid(format!(
                    "layer {l} is out of range: the material has {layer_count} layers"
                ))
            })?;
            *slot = true;
        }
        let mut list = Vec::new();
        let mut remap = vec![-1i32; layer_count as usize];
        for (l, &p) in present.iter().enumerate() {
            if p {
                remap[l] = list.len() as i32;
                list.push(l as u32);
            }
        }
        Ok(LayerSubset {
            layers: list,
            remap,
        })
    }

    /// Every layer (the identity remap).
    pub fn all(layer_count: u32) -> Result<Self> {
        LayerSubset::new(layer_count, 0..layer_count)
    }

    /// The loaded layers, ascending: slice i holds layer `layers()[i]`.
    pub fn layers(&self) -> &[u32] {
        &self.layers
    }

    /// Original layer → slice, or −1 when not loaded; one entry per layer of the material.
    pub fn remap(&self) -> &[i32] {
        &self.remap
    }

    /// Number of loaded layers (slices of the compacted array).
    pub fn len(&self) -> usize {
        self.layers.len()
    }

    pub fn is_empty(&self) -> bool {
        self.layers.is_empty()
    }

    /// Stored slices of the whole material (not of the subset).
    pub fn slice_count(&self) -> u32 {
        self.remap.len() as u32
    }

    /// The slice holding `layer`, or `None` when it is not loaded (or out of range).
    pub fn slice_of(&self, layer: u32) -> Option<u32> {
        match self.remap.get(layer as usize) {
            Some(&s) if s >= 0 => Some(s as u32),
            _ => None,
        }
    }

    pub(crate) fn check_for(&self, layer_count: u32) -> Result<()> {
        if self.slice_count() != layer_count {
            return Err(Error::invalid(format!(
                "the subset is of a material with {} slices; this one has {layer_count}",
                self.slice_count()
            )));
        }
        Ok(())
    }

    fn slice_or_err(&self, layer: u32) -> Result<u32> {
        self.slice_of(layer).ok_or_else(|| {
            Error::invalid(format!(
                "layer {layer} is not loaded: the light is outside the subset's plan"
            ))
        })
    }

    /// Reads the subset's layers at `mip` from `file` into one compacted buffer: slice i (layer
    /// `layers()[i]`) at offset i × layer size, GPU-ready texels as `abtf_read_layer` gives them — the
    /// data of a Texture2DArray of `len()` slices (e.g. `SetPixelData` per slice). Checksums are
    /// checked. (Opening the file checked all its layers' bytes against the limits; a subset is less.)
    pub fn read_compacted(&self, file: &crate::MaterialFile, mip: u32) -> Result<Vec<u8>> {
        self.check_for(file.slice_count())?;
        let per = file.layer_len(mip)?;
        let total = per.checked_mul(self.len()).ok_or_else(|| {
            Error::Limit(format!("{} layers of {per} bytes overflow", self.len()))
        })?;
        let mut out = vec![0u8; total];
        for (chunk, &layer) in out.chunks_exact_mut(per.max(1)).zip(&self.layers) {
            file.read_layer(layer, mip, chunk)?;
        }
        Ok(out)
    }

    /// The taps with layers replaced by slices. A tap with weight 0 whose layer is not loaded becomes
    /// slice 0 (it adds nothing); one with a non-zero weight is an invalid argument.
    pub fn remap_taps(&self, taps: &Taps) -> Result<Taps> {
        let mut out = *taps;
        for i in 0..taps.count as usize {
            out.nodes[i] = match self.slice_of(taps.nodes[i]) {
                Some(s) => s,
                None if taps.weights[i] == 0.0 => 0,
                None => return Err(self.slice_or_err(taps.nodes[i]).unwrap_err()),
            };
        }
        Ok(out)
    }

    /// The wide taps with layers replaced by slices; every layer they name must be loaded (the clamps
    /// read them even at weight 0), else an invalid argument.
    pub fn remap_wide(&self, taps: &WideTaps) -> Result<WideTaps> {
        let mut out = *taps;
        for r in 0..taps.rows as usize {
            for c in 0..taps.cols as usize {
                out.nodes[r * 4 + c] = self.slice_or_err(taps.layer(r, c))?;
            }
        }
        Ok(out)
    }

    /// [`LayerSubset::remap_taps`] or [`LayerSubset::remap_wide`].
    pub fn remap_any(&self, taps: &AnyTaps) -> Result<AnyTaps> {
        Ok(match taps {
            AnyTaps::Four(t) => AnyTaps::Four(self.remap_taps(t)?),
            AnyTaps::Wide(w) => AnyTaps::Wide(self.remap_wide(w)?),
        })
    }
}
