//! Limits a reader enforces before it allocates anything whose size comes from a file, and the one check
//! of a file's shape against them that the reader and the writer share (so every file written reads back).

use crate::error::{Error, Result};

/// Upper bounds on what a file may ask of the reader. The defaults accept any real capture (a 20 × 72
/// grid of 8192² RGBA16F layers with mips) and refuse hostile sizes; raise them for bigger files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest width or height of mip 0, texels.
    pub max_dimension: u32,
    /// Most stored slices (raw: grid layers + the pole layer; PCA: coefficient slices).
    pub max_layers: u32,
    /// Most grid nodes, θ count × φ count (the pole node not counted). Bounds the angle table, the PCA
    /// basis and every per-node table a consumer builds.
    pub max_grid_nodes: u32,
    /// Most decoded bytes of one layer's mip 0.
    pub max_layer_bytes: u64,
    /// Most decoded bytes over all layers and mips.
    pub max_total_bytes: u64,
    /// Largest `META` chunk, bytes.
    pub max_metadata_bytes: u64,
    /// Most chunks in the chunk table.
    pub max_chunks: u32,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_dimension: 16384,
            max_layers: 8192,
            max_grid_nodes: 1 << 16,
            max_layer_bytes: 1 << 30,
            max_total_bytes: 256 << 30,
            max_metadata_bytes: 1 << 20,
            max_chunks: 64,
        }
    }
}

/// What a file asks of its reader, as its header states it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    /// Mip 0 size, texels.
    pub width: u32,
    pub height: u32,
    pub theta_count: u32,
    pub phi_count: u32,
    /// Stored slices (the header's layer count).
    pub slice_count: u32,
    pub mip_count: u32,
    pub bytes_per_texel: u32,
    /// Length of the `META` chunk, bytes.
    pub metadata_bytes: u64,
    pub chunk_count: u32,
}

impl Limits {
    /// θ count × φ count with checked arithmetic, refused above [`Limits::max_grid_nodes`].
    pub fn check_grid(&self, theta_count: u32, phi_count: u32) -> Result<u32> {
        theta_count
            .checked_mul(phi_count)
            .filter(|&n| n <= self.max_grid_nodes)
            .ok_or_else(|| {
                Error::Limit(format!(
                    "a {theta_count} × {phi_count} grid has {} nodes (allowed {})",
                    theta_count as u64 * phi_count as u64,
                    self.max_grid_nodes
                ))
            })
    }

    /// Every limit a reader checks against a header, in checked arithmetic; the error names the first
    /// one exceeded.
    pub fn check(&self, s: &Shape) -> Result<()> {
        if s.chunk_count > self.max_chunks {
            return Err(Error::Limit(format!(
                "{} chunks (allowed {})",
                s.chunk_count, self.max_chunks
            )));
        }
        for (what, v) in [("width", s.width), ("height", s.height)] {
            if v == 0 || v > self.max_dimension {
                return Err(Error::Limit(format!(
                    "{what} {v} (allowed 1..={})",
                    self.max_dimension
                )));
            }
        }
        self.check_grid(s.theta_count, s.phi_count)?;
        if s.slice_count > self.max_layers {
            return Err(Error::Limit(format!(
                "{} layers (allowed {})",
                s.slice_count, self.max_layers
            )));
        }
        let layer0 = s.width as u64 * s.height as u64 * s.bytes_per_texel as u64;
        if layer0 > self.max_layer_bytes {
            return Err(Error::Limit(format!(
                "one layer is {layer0} bytes (allowed {})",
                self.max_layer_bytes
            )));
        }
        if s.metadata_bytes > self.max_metadata_bytes {
            return Err(Error::Limit(format!(
                "the metadata is {} bytes (allowed {})",
                s.metadata_bytes, self.max_metadata_bytes
            )));
        }
        let per_slice = (0..s.mip_count).try_fold(0u64, |acc, m| {
            let (w, h) = crate::image::mip_size(s.width, s.height, m);
            (w as u64 * h as u64)
                .checked_mul(s.bytes_per_texel as u64)
                .and_then(|b| acc.checked_add(b))
        });
        let total = per_slice.and_then(|b| b.checked_mul(s.slice_count as u64));
        match total {
            Some(t) if t <= self.max_total_bytes => Ok(()),
            _ => Err(Error::Limit(format!(
                "the layers decode to {} bytes (allowed {})",
                total.map_or("more than 2^64".into(), |t| t.to_string()),
                self.max_total_bytes
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> Shape {
        Shape {
            width: 64,
            height: 32,
            theta_count: 8,
            phi_count: 12,
            slice_count: 97,
            mip_count: 1,
            bytes_per_texel: 4,
            metadata_bytes: 100,
            chunk_count: 3,
        }
    }

    #[test]
    fn a_grid_whose_node_count_overflows_u32_is_a_limit_error_not_a_wrap() {
        let e = Limits::default().check_grid(65536, 65536).unwrap_err();
        assert!(matches!(e, Error::Limit(_)), "{e}");
        assert!(e.to_string().contains("4294967296 nodes"), "{e}");
    }

    #[test]
    fn the_grid_size_is_bounded() {
        let l = Limits {
            max_grid_nodes: 96,
            ..Limits::default()
        };
        assert_eq!(l.check_grid(8, 12).unwrap(), 96);
        assert!(l.check_grid(8, 13).is_err());
        assert!(l.check(&shape()).is_ok());
    }

    #[test]
    fn total_bytes_count_every_mip_of_every_slice() {
        // 64×32 with its 7 mips: 2048 + 512 + 128 + 32 + 8 + 2 + 1 = 2731 texels × 4 bytes × 97 slices.
        let s = Shape {
            mip_count: 7,
            ..shape()
        };
        let exact = Limits {
            max_total_bytes: 2731 * 4 * 97,
            ..Limits::default()
        };
        assert!(exact.check(&s).is_ok());
        let less = Limits {
            max_total_bytes: 2731 * 4 * 97 - 1,
            ..Limits::default()
        };
        assert!(matches!(less.check(&s), Err(Error::Limit(_))));
    }
}
