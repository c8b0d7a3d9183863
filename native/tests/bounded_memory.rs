//! Bounded memory (issue 24, item 5): turning a PCA file's nodes into values (`NodeSource`: what
//! `abtf validate`, `diff`, `contact-sheet` and PCA → raw conversion use) and converting raw → PCA
//! take memory that does not grow with the number of coefficient slices — a node image plus at most
//! one stored slice, or a band of rows — and give bit-identical results to the whole-file way
//! (`PcaImage`: every slice decoded to f32 up front; `pca_fit::project`: every texel's accumulators).
//!
//! Memory is counted, not timed: this test binary's allocator counts the bytes live on each thread,
//! and the peak above the start is compared with a bound a whole-file decode exceeds several times
//! over. The measured work runs on the test's own thread (none of it spawns threads), so tests running
//! side by side do not disturb each other's counts.

use abtf_core::convert::{convert, write_projection, ConvertOptions};
use abtf_core::pca::{CoefficientFormat, Representation};
use abtf_core::pca_fit::{self, FitOptions};
use abtf_core::source::{PcaImage, BAND_TEXELS};
use abtf_core::{
    write_material, AngleGrid, Compression, LinearImage, MaterialFile, NodeSource, TexelFormat,
    WriteOptions,
};
use abtf_testkit::alloc::CountingAlloc;
use std::cell::Cell;
use std::path::{Path, PathBuf};

thread_local! {
    // Const-initialised, no destructor: safe to touch from inside the allocator.
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn count(delta: isize) {
    let _ = LIVE.try_with(|live| {
        let v = live.get() + delta;
        live.set(v);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(v)));
    });
}

#[global_allocator]
static ALLOCATOR: CountingAlloc = CountingAlloc::new(count);

/// Runs `f`; returns its result and the most bytes that were live at once on this thread while it
/// ran, above what was live when it started.
fn peak_during<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let start = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(start));
    let r = f();
    let peak = PEAK.with(|p| p.get());
    (r, (peak - start).max(0) as usize)
}

/// A material that needs all 16 basis functions: every node a different mix of eight texel patterns.
fn layers(grid: &AngleGrid, w: u32, h: u32) -> Vec<LinearImage> {
    (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for y in 0..h {
                for x in 0..w {
                    let mut rgb = [0.05f32; 3];
                    for p in 0..8u32 {
                        let hash = (x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663))
                            .wrapping_add(p.wrapping_mul(83_492_791))
                            .wrapping_mul(2_654_435_761);
                        let pattern = (hash >> 8) as f32 / (1u32 << 24) as f32;
                        let weight = ((l * 7 + p * 3) % 11) as f32 / 11.0;
                        rgb[(p % 3) as usize] += 0.1 * weight * pattern;
                    }
                    img.texels[(y * w + x) as usize] = [rgb[0], rgb[1], rgb[2], 1.0];
                }
            }
            img
        })
        .collect()
}

fn grid() -> AngleGrid {
    AngleGrid::uniform(4, 6).unwrap()
}

fn raw_file(dir: &Path, w: u32, h: u32, compression: Compression) -> PathBuf {
    let path = dir.join(format!("raw-{w}x{h}-{compression:?}.abtf"));
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        compression,
        ..WriteOptions::default()
    };
    write_material(&path, grid(), &layers(&grid(), w, h), opts).unwrap();
    path
}

fn pca(coefficients: CoefficientFormat) -> Representation {
    Representation::Pca {
        basis: 16,
        coefficients,
    }
}

/// `src` converted to `to` at `dst`.
fn converted(src: &Path, dst: PathBuf, to: Representation, opts: &ConvertOptions) -> PathBuf {
    convert(&MaterialFile::open(src).unwrap(), &dst, to, opts).unwrap();
    dst
}

fn bits(img: &LinearImage) -> Vec<[u32; 4]> {
    img.texels.iter().map(|t| t.map(f32::to_bits)).collect()
}

/// Every node, at every mip, through `NodeSource` (band by band / slice by slice) is the whole-file
/// reconstruction (`PcaImage`) to the bit: widths that leave a short last band, a band of one row
/// (wider than `BAND_TEXELS`), one column; uncompressed, compressed and mixed slices; f16 and u8.
#[test]
fn node_source_reconstructs_pca_nodes_bit_identically_to_the_whole_file_decode() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h) in [
        (300, 70),
        (BAND_TEXELS as u32 / 2 + 5, 3),
        (1, 9),
        (128, 128),
    ] {
        let src = raw_file(dir.path(), w, h, Compression::None);
        for (coefficients, compression, mips) in [
            (CoefficientFormat::Half, Compression::None, false),
            (CoefficientFormat::Half, Compression::Lz4, true),
            (CoefficientFormat::Unorm8, Compression::Zstd, false),
            (CoefficientFormat::Unorm8, Compression::None, true),
        ] {
            let opts = ConvertOptions {
                compression: Some(compression),
                mips: Some(mips),
                ..ConvertOptions::default()
            };
            let name = format!("pca-{w}x{h}-{coefficients:?}-{compression:?}-{mips}.abtf");
            let path = converted(&src, dir.path().join(name), pca(coefficients), &opts);
            let f = MaterialFile::open(&path).unwrap();
            assert_eq!(f.slice_count(), 8);
            for mip in 0..f.mip_count() {
                let whole = PcaImage::read_mip(&f, mip).unwrap();
                let source = NodeSource::at_mip(&f, mip).unwrap();
                for node in 0..source.node_count() {
                    let got = source.node(node).unwrap();
                    let want = whole.node(node);
                    assert_eq!((got.width, got.height), (want.width, want.height));
                    assert!(
                        bits(&got) == bits(&want),
                        "{w}×{h} {coefficients:?} {compression:?} mip {mip} node {node}"
                    );
                }
            }
        }
    }
}

/// Reading a slice by bands still checks its checksum (FORMAT.md § 9: every time a blob is read): a
/// byte of an uncompressed slice changed on disk after the source was made fails the next node with
/// the checksum error naming the slice, not with wrong values; a compressed slice is read whole and
/// checked as before.
#[test]
fn a_slice_changed_after_the_source_was_made_fails_the_node_with_a_checksum_error() {
    use std::io::{Read, Seek, SeekFrom, Write};
    let dir = tempfile::tempdir().unwrap();
    let src = raw_file(dir.path(), 300, 70, Compression::None);
    for compression in [Compression::None, Compression::Lz4] {
        let opts = ConvertOptions {
            compression: Some(compression),
            ..ConvertOptions::default()
        };
        let name = format!("pca-{compression:?}.abtf");
        let path = converted(
            &src,
            dir.path().join(name),
            pca(CoefficientFormat::Half),
            &opts,
        );
        let f = MaterialFile::open(&path).unwrap();
        let source = NodeSource::new(&f).unwrap();
        source.node(5).unwrap();
        // A byte near the end of slice 3 (its last band), flipped in place.
        let e = f.entry(3, 0).unwrap();
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .unwrap();
        let at = e.offset + e.stored_len - 3;
        let mut b = [0u8];
        file.seek(SeekFrom::Start(at)).unwrap();
        file.read_exact(&mut b).unwrap();
        file.seek(SeekFrom::Start(at)).unwrap();
        file.write_all(&[b[0] ^ 0x10]).unwrap();
        drop(file);
        match source.node(5) {
            Err(abtf_core::Error::Checksum(what)) => {
                assert_eq!(what, "layer 3 mip 0", "{compression:?}")
            }
            other => panic!("{compression:?}: {:?}", other.map(|_| ())),
        }
    }
}

/// A PCA `NodeSource` over every node holds one node image plus at most one stored slice (and the
/// decompressor's buffer for it) and a band of rows — not the k / 2 = 8 slices decoded to f32 that
/// the whole-file decode holds (which this bound rejects: checked below, so the test would catch its
/// return).
#[test]
fn a_pca_node_source_holds_one_node_and_one_slice_not_every_slice() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (256u32, 128u32);
    let n = (w * h) as usize;
    let src = raw_file(dir.path(), w, h, Compression::None);
    for (coefficients, compression) in [
        (CoefficientFormat::Half, Compression::None),
        (CoefficientFormat::Half, Compression::Lz4),
        (CoefficientFormat::Unorm8, Compression::Zstd),
    ] {
        let opts = ConvertOptions {
            compression: Some(compression),
            ..ConvertOptions::default()
        };
        let name = format!("pca-{coefficients:?}-{compression:?}.abtf");
        let path = converted(&src, dir.path().join(name), pca(coefficients), &opts);
        let f = MaterialFile::open(&path).unwrap();
        let slice = f.layer_len(0).unwrap();
        let image = n * 16;
        // The node image, one stored slice and the compressed bytes' scratch, a band, the basis.
        let bound = image + 2 * slice + BAND_TEXELS * 16 + (64 << 10);
        let (nodes, peak) = peak_during(|| {
            let source = NodeSource::new(&f).unwrap();
            let mut nodes = 0;
            for node in 0..source.node_count() {
                let img = source.node(node).unwrap();
                assert_eq!(img.texels.len(), n);
                nodes += 1;
            }
            nodes
        });
        assert_eq!(nodes, grid().node_count());
        assert!(
            peak <= bound,
            "{coefficients:?} {compression:?}: {peak} bytes live at once, bound {bound} (one node \
             image is {image}, one stored slice {slice})"
        );
        // The whole-file decode, for contrast: every slice as f32.
        let (_, whole) = peak_during(|| {
            let all = PcaImage::read(&f).unwrap();
            all.node(0).texels.len()
        });
        assert!(
            whole > 2 * bound,
            "the bound must tell the whole-file decode ({whole} bytes) from the streaming one"
        );
    }
}

/// Raw → PCA conversion projects a band of rows at a time (`FitOptions::band_bytes`) into a
/// temporary file and writes one slice at a time: its peak is a few slice images, not the k × 2
/// accumulators + k / 2 slices of f32 per texel of the whole image, and the file it writes is the
/// same, byte for byte, whatever the band (and the same as the in-memory `project` + `write_projection`).
#[test]
fn raw_to_pca_conversion_projects_in_bands_and_writes_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (256u32, 128u32);
    let n = (w * h) as usize;
    for (compression, coefficients) in [
        (Compression::None, CoefficientFormat::Half),
        (Compression::Lz4, CoefficientFormat::Unorm8),
    ] {
        let src_path = raw_file(dir.path(), w, h, compression);
        let src = MaterialFile::open(&src_path).unwrap();
        let to = pca(coefficients);
        let fit = FitOptions {
            // A small sample so the fit's matrix does not hide the projection's memory.
            max_sample_texels: 1024,
            ..FitOptions::default()
        };
        let with_band = |band_bytes: usize, name: &str| {
            let opts = ConvertOptions {
                compression: Some(Compression::None),
                mips: Some(true),
                fit: FitOptions {
                    band_bytes,
                    ..fit.clone()
                },
                ..ConvertOptions::default()
            };
            let dst = dir.path().join(name);
            let ((), peak) = peak_during(|| convert(&src, &dst, to, &opts).unwrap());
            (std::fs::read(&dst).unwrap(), peak)
        };
        // One row per band; a band of 40 rows (the last one short); the whole image at once.
        let (one_row, peak) = with_band(1, "one-row.abtf");
        let (forty, _) = with_band(40 * w as usize * 32 * 4, "forty.abtf");
        let (whole, _) = with_band(usize::MAX, "whole.abtf");
        assert!(one_row == whole && forty == whole, "{compression:?}");
        // The in-memory way writes the same file.
        let fitted = pca_fit::fit(&src, 16, &fit).unwrap();
        let p = pca_fit::project(&src, &fitted, 16, coefficients).unwrap();
        let mem = dir.path().join("in-memory.abtf");
        write_projection(
            &mem,
            src.grid(),
            src.metadata(),
            &p,
            true,
            Compression::None,
        )
        .unwrap();
        assert!(std::fs::read(&mem).unwrap() == whole, "{compression:?}");
        // A slice read back and its mips (f32), its encoding, a layer read and decoded for the fit.
        let image = n * 16;
        let bound = 3 * image + (256 << 10);
        let accumulators = n * 32 * 4;
        assert!(
            peak <= bound,
            "{compression:?}: {peak} bytes live at once, bound {bound} (one f32 image is {image}; \
             the whole image's accumulators alone are {accumulators})"
        );
        assert!(accumulators + 8 * image > 2 * bound);
    }
}
