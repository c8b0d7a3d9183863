//! `abtf validate`: opens a file (which checks the header, tables and chunk checksums) and reads every
//! layer at every mip into one reused buffer, which checks every blob's checksum and decompression.

use crate::error::{CliError, Context, Result};
use crate::progress::Progress;
use abtf::MaterialFile;
use std::path::Path;

/// What a successful validation saw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Validated {
    pub layers: u32,
    pub mips: u32,
}

impl Validated {
    /// The line printed on success.
    pub fn summary(&self) -> String {
        format!(
            "OK: {} layers × {} mips, all checksums match",
            self.layers, self.mips
        )
    }
}

/// Checks the whole file; the error names the first bad part ("checksum mismatch in layer 12 mip 0").
pub fn validate(path: &Path, quiet: bool) -> Result<Validated> {
    let f = MaterialFile::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let (layers, mips) = (f.layer_count(), f.mip_count());
    let mut buf = vec![0u8; f.layer_len(0).context("the layer table")?];
    let progress = Progress::new(layers as u64, "layers", quiet);
    for layer in 0..layers {
        for mip in 0..mips {
            // abtf's message already names the layer and mip (and the cause): add only the file.
            f.read_layer(layer, mip, &mut buf)
                .map_err(|e| CliError::msg(format!("{e} (in {})", path.display())))?;
        }
        progress.inc(1);
    }
    progress.finish();
    Ok(Validated { layers, mips })
}
