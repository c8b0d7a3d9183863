//! Limits a reader enforces before it allocates anything whose size comes from a file.

/// Upper bounds on what a file may ask of the reader. The defaults accept any real capture (a 20 × 72
/// grid of 8192² RGBA16F layers with mips) and refuse hostile sizes; raise them for bigger files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest width or height of mip 0, texels.
    pub max_dimension: u32,
    /// Most layers (grid layers + the pole layer).
    pub max_layers: u32,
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
            max_layer_bytes: 1 << 30,
            max_total_bytes: 256 << 30,
            max_metadata_bytes: 1 << 20,
            max_chunks: 64,
        }
    }
}
