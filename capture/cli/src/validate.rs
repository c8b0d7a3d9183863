//! `abtf validate`: opens a file (which checks the header, tables and chunk checksums), reads every
//! stored slice at every mip into one reused buffer, which checks every blob's checksum and
//! decompression, and then turns every grid node into values through [`abtf::NodeSource`] — for a PCA
//! file that reconstructs each node from the coefficient slices and the basis.

use abtf::{MaterialFile, NodeSource};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::progress::Progress;
use std::path::Path;

/// What a successful validation saw.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Validated {
    /// Stored slices (raw layers or PCA coefficient slices).
    pub slices: u32,
    pub mips: u32,
    /// Grid nodes, each turned into values.
    pub nodes: u32,
    /// The representation as `inspect` names it.
    pub representation: String,
}

impl Validated {
    /// The line printed on success.
    pub fn summary(&self) -> String {
        format!(
            "OK: {} slices × {} mips ({}), {} nodes, all checksums match",
            self.slices, self.mips, self.representation, self.nodes
        )
    }
}

/// Checks the whole file; the error names the first bad part ("checksum mismatch in layer 12 mip 0").
pub fn validate(path: &Path, quiet: bool) -> Result<Validated> {
    let f = MaterialFile::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let (slices, mips) = (f.slice_count(), f.mip_count());
    let nodes = f.grid().node_count();
    let mut buf = vec![0u8; f.layer_len(0).context("the layer table")?];
    let progress = Progress::new(slices as u64 + nodes as u64, "slices and nodes", quiet);
    let in_file = |e: abtf::Error| CliError::msg(format!("{e} (in {})", path.display()));
    for slice in 0..slices {
        for mip in 0..mips {
            // abtf's message already names the layer and mip (and the cause): add only the file.
            f.read_layer(slice, mip, &mut buf).map_err(in_file)?;
        }
        progress.inc(1);
    }
    let source = NodeSource::new(&f).map_err(in_file)?;
    for node in 0..nodes {
        let img = source.node(node).map_err(in_file)?;
        if let Some(t) = img.texels.iter().find(|t| t.iter().any(|c| !c.is_finite())) {
            return Err(CliError::msg(format!(
                "node {node} has a non-finite value {t:?} (in {})",
                path.display()
            )));
        }
        progress.inc(1);
    }
    progress.finish();
    Ok(Validated {
        slices,
        mips,
        nodes,
        representation: crate::inspect::representation(&f),
    })
}
