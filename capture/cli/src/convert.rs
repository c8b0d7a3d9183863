//! `abtf convert IN OUT --representation R [--quality Q]`: the same material in another
//! representation — raw RGBA8 sRGB / RGBA8 linear / RGBA16F layers, BC7 (linear or sRGB) / BC6H
//! blocks, or a PCA with k basis functions (`pcaK-f16`, `pcaK-u8`); the work is `abtf::convert`.

use abtf::convert::{convert, ConvertOptions};
use abtf::{Compression, MaterialFile, Representation};
use abtf_capture::error::{Context, Result};
use std::path::Path;

/// Converts `input` to `output`; returns a one-line summary (sizes before and after).
pub fn run(
    input: &Path,
    output: &Path,
    representation: &str,
    block_quality: abtf::BlockQuality,
    compression: Option<Compression>,
) -> Result<String> {
    let to = Representation::parse(representation).context("--representation")?;
    let src =
        MaterialFile::open(input).with_context(|| format!("cannot open {}", input.display()))?;
    let opts = ConvertOptions {
        compression,
        block_quality,
        ..ConvertOptions::default()
    };
    let started = std::time::Instant::now();
    convert(&src, output, to, &opts)
        .with_context(|| format!("cannot convert {} to {}", input.display(), output.display()))?;
    let out = MaterialFile::open(output)
        .with_context(|| format!("cannot reopen {}", output.display()))?;
    Ok(format!(
        "{} ({}, {} bytes) → {} ({}, {} bytes) in {:.1} s",
        input.display(),
        src.representation().name(),
        src.file_len(),
        output.display(),
        out.representation().name(),
        out.file_len(),
        started.elapsed().as_secs_f64()
    ))
}
