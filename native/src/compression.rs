//! Per-blob lossless compression. Every blob is compressed on its own so blobs decode in parallel.
//! LZ4 is the block format (no frame, no size prefix): written by lz4_flex, read by the reference C
//! decoder.

use crate::layout::Compression;
use std::cell::RefCell;

thread_local! {
    /// Per-thread buffer for stored (compressed) bytes, reused across reads so a layer read does not
    /// allocate and zero megabytes each time. It keeps the largest blob this thread has read.
    static SCRATCH: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
    /// Per-thread zstd decoding context (creating one costs more than decoding a small blob).
    static ZSTD: RefCell<Option<zstd::bulk::Decompressor<'static>>> = const { RefCell::new(None) };
}

/// Runs `f` with a scratch buffer of exactly `n` bytes (its content is unspecified), or with `Err(n)`
/// when it cannot be allocated.
pub fn with_scratch<R>(n: usize, f: impl FnOnce(Result<&mut [u8], usize>) -> R) -> R {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut buf) => {
            if buf.len() < n {
                let extra = n - buf.len();
                if buf.try_reserve_exact(extra).is_err() {
                    return f(Err(n));
                }
                buf.resize(n, 0);
            }
            f(Ok(&mut buf[..n]))
        }
        // Re-entered (cannot happen today): fall back to a fresh buffer.
        Err(_) => {
            let mut v = Vec::new();
            if v.try_reserve_exact(n).is_err() {
                return f(Err(n));
            }
            v.resize(n, 0);
            f(Ok(&mut v))
        }
    })
}

/// Compresses `raw`; `None` when the result would not be smaller (the writer then stores it raw).
#[cfg(feature = "write")]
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
        Compression::None => {
            if stored.len() != dst.len() {
                return Err(format!(
                    "a raw blob of {} bytes cannot fill {} bytes",
                    stored.len(),
                    dst.len()
                ));
            }
            dst.copy_from_slice(stored);
            stored.len()
        }
        Compression::Lz4 => {
            // The reference C decoder (LZ4_decompress_safe: never reads or writes outside the two
            // buffers, whatever the input), 1.25–1.34× lz4_flex's on photo-like layers
            // (docs/benchmarks.md).
            // LZ4_MAX_INPUT_SIZE (lz4.h): the largest block LZ4 encodes or decodes.
            const LZ4_MAX: usize = 0x7E00_0000;
            if dst.len() > LZ4_MAX || stored.len() > LZ4_MAX {
                return Err(format!(
                    "an LZ4 blob of {} bytes decoding to {} exceeds LZ4's block limit of {LZ4_MAX} bytes",
                    stored.len(),
                    dst.len()
                ));
            }
            lz4::block::decompress_to_buffer(stored, Some(dst.len() as i32), dst)
                .map_err(|e| format!("LZ4 data is corrupt: {e}"))?
        }
        Compression::Zstd => ZSTD
            .with(|cell| {
                let mut slot = cell.borrow_mut();
                if slot.is_none() {
                    *slot = Some(zstd::bulk::Decompressor::new()?);
                }
                slot.as_mut().unwrap().decompress_to_buffer(stored, dst)
            })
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
