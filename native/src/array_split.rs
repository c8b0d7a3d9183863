//! Splitting a material's layers over several texture arrays when it has more layers than one array may
//! hold (`maxImageArrayLayers` on Vulkan, `SystemInfo.maxTextureArraySlices` in Unity). Layer `l` lives
//! in array `l / layers_per_array` at slice `l % layers_per_array`; every array but the last is full.

use crate::error::{Error, Result};

/// How `layer_count` layers are spread over arrays of at most `layers_per_array` layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ArraySplit {
    /// Layers in the material (measured layers + the pole layer).
    pub layer_count: u32,
    /// Layers in every array but the last (≥ 1).
    pub layers_per_array: u32,
    /// Number of arrays (≥ 1).
    pub array_count: u32,
}

impl ArraySplit {
    /// The split of `layer_count` layers into arrays of at most `max_layers_per_array` (0 means "all in
    /// one array"). A `max_layers_per_array` above `layer_count` gives one array of `layer_count`.
    pub fn new(layer_count: u32, max_layers_per_array: u32) -> Result<Self> {
        if layer_count == 0 {
            return Err(Error::invalid("a material has at least one layer"));
        }
        let per = if max_layers_per_array == 0 {
            layer_count
        } else {
            max_layers_per_array.min(layer_count)
        };
        Ok(ArraySplit {
            layer_count,
            layers_per_array: per,
            array_count: layer_count.div_ceil(per),
        })
    }

    /// (array, slice) of `layer`.
    pub fn locate(&self, layer: u32) -> Result<(u32, u32)> {
        if layer >= self.layer_count {
            return Err(Error::invalid(format!(
                "layer {layer} is out of range (the material has {} layers)",
                self.layer_count
            )));
        }
        Ok((layer / self.layers_per_array, layer % self.layers_per_array))
    }

    /// Layers held by `array` (the last one may be partly filled); 0 for an array past the end.
    pub fn layers_in(&self, array: u32) -> u32 {
        if array >= self.array_count {
            0
        } else if array + 1 < self.array_count {
            self.layers_per_array
        } else {
            self.layer_count - array * self.layers_per_array
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers_past_the_limit_go_to_the_next_array() {
        let s = ArraySplit::new(10, 4).unwrap();
        assert_eq!((s.array_count, s.layers_per_array), (3, 4));
        assert_eq!(s.locate(0).unwrap(), (0, 0));
        assert_eq!(s.locate(3).unwrap(), (0, 3));
        assert_eq!(s.locate(4).unwrap(), (1, 0));
        assert_eq!(s.locate(9).unwrap(), (2, 1));
        assert!(s.locate(10).is_err());
        assert_eq!(
            (0..4).map(|a| s.layers_in(a)).collect::<Vec<_>>(),
            [4, 4, 2, 0]
        );
    }

    #[test]
    fn zero_or_a_large_limit_means_one_array() {
        for max in [0, 10, 2048] {
            let s = ArraySplit::new(10, max).unwrap();
            assert_eq!((s.array_count, s.layers_per_array), (1, 10));
            assert_eq!(s.layers_in(0), 10);
        }
        assert!(ArraySplit::new(0, 4).is_err());
    }
}
