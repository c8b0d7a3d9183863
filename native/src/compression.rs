//! Per-blob lossless compression. Every blob is compressed on its own so blobs decode in parallel.

use crate::layout::Compression;

/// Compresses `raw`; `None` when the result would not be smaller (the writer then stores it raw).
pub fn compress(c: Compression, raw: &[u8]) -> Option<Vec<u8>> {
    let out = match c {
        Compression::None => return None,
        Compression::Lz4 => lz4_flex::block::compress(raw),
        Compression::Zstd => zstd::bulk::compress(raw, 3).ok()?,
    };
    (out.len() < raw.len()).then_some(out)
}

/// Decompresses `stored` into exactly `dst.len()` bytes; anything else is an error message.
pub fn decompress(c: Compression, stored: &[u8], dst: &mut [u8]) -> Result<(), String> {
    let n = match c {
        Compression::None => unreachable!("raw blobs are not decompressed"),
        Compression::Lz4 => lz4_flex::block::decompress_into(stored, dst)
            .map_err(|e| format!("LZ4 data is corrupt: {e}"))?,
        Compression::Zstd => zstd::bulk::Decompressor::new()
            .and_then(|mut d| d.decompress_to_buffer(stored, dst))
            .map_err(|e| format!("zstd data is corrupt: {e}"))?,
    };
    if n != dst.len() {
        return Err(format!(
            "{} data decodes to {n} bytes, expected {}",
            c.name(),
            dst.len()
        ));
    }
    Ok(())
}
