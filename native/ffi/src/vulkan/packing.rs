//! The upload packing: every (layer, mip) of a material ("piece") placed into staging-slot-sized chunks.
//! Pieces that fit a slot are packed whole (decoded straight into the mapped slot); a piece larger than
//! a slot is split into bands of rows, each band a chunk of its own. A block file's pieces are its
//! stored 4 × 4 blocks (FORMAT.md § 13) where the arrays are of its block format: a "row" is then a row
//! of blocks, four texel rows.

use super::error::{GpuError, GpuResult};
use super::memory::mib;
use abtf_core::array_split::ArraySplit;
use abtf_core::image::mip_size;
use abtf_core::reader::MaterialFile;

/// Copy offsets inside a slot are multiples of this (vkCmdCopyBufferToImage needs a multiple of 4 and
/// of the texel size, 8 for RGBA16F, or of the block size, 16 for BC6H / BC7).
pub(crate) const REGION_ALIGN: u64 = 16;

/// The slot size aimed for when the cap allows more (docs/gpu.md, benchmarks).
pub(crate) const PREFERRED_SLOT_BYTES: u64 = 8 << 20;

/// One (layer, mip) of the material.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    pub layer: u32,
    pub mip: u32,
    pub array: u32,
    pub slice: u32,
    /// Mip extent, texels.
    pub width: u32,
    pub height: u32,
    /// Rows as stored: texel rows, or rows of blocks for `stored` block pieces.
    pub rows: u32,
    /// Bytes as copied (`rows × row_bytes`).
    pub bytes: u64,
    pub row_bytes: u64,
    /// The file's stored blocks (`read_stored`), not decoded texels (`read_layer`).
    pub stored: bool,
}

impl Piece {
    /// Texel rows `y .. y + height` of the mip that stored rows `row0 .. row0 + rows` cover (the last
    /// block row stops at the mip's edge).
    pub fn texel_rows(&self, row0: u32, rows: u32) -> (u32, u32) {
        // A row of blocks is four texel rows.
        let per_row = if self.stored { 4 } else { 1 };
        let y = row0 * per_row;
        (y, (rows * per_row).min(self.height - y))
    }
}

/// Rows `row0 .. row0 + rows` of a piece, at `offset` in the slot.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Region {
    pub piece: usize,
    pub row0: u32,
    pub rows: u32,
    pub offset: u64,
    /// The whole piece (decoded straight into the slot) or a band of a larger one.
    pub whole: bool,
}

/// What one slot holds at a time.
#[derive(Clone, Debug, Default)]
pub(crate) struct Chunk {
    pub regions: Vec<Region>,
    /// Texel bytes in the chunk (progress counts these).
    pub bytes: u64,
}

#[derive(Debug)]
pub(crate) struct Packing {
    pub pieces: Vec<Piece>,
    pub chunks: Vec<Chunk>,
    pub total_bytes: u64,
    /// Pieces split into bands, with their band counts.
    pub banded: Vec<(usize, u32)>,
}

fn align(x: u64) -> u64 {
    x.div_ceil(REGION_ALIGN) * REGION_ALIGN
}

/// The pieces of `layers` of `file` (every layer, or a scene's subset): layer `layers[i]` goes to position i of the
/// split (array i / per, slice i % per), mips in order. `blocks`: copy a block file's stored blocks
/// (arrays of its block format) rather than its decoded texels.
pub(crate) fn pieces_of(
    file: &MaterialFile,
    layers: &[u32],
    split: &ArraySplit,
    blocks: bool,
) -> GpuResult<Vec<Piece>> {
    if blocks && file.block_format().is_none() {
        return Err(GpuError::invalid(format!(
            "the arrays are block-compressed; the file's layers are {:?} texels",
            file.texel_format()
        )));
    }
    let bpt = file.texel_format().bytes_per_texel() as u64;
    let mut out = Vec::with_capacity(layers.len() * file.mip_count() as usize);
    for (position, &layer) in layers.iter().enumerate() {
        if layer >= file.slice_count() {
            return Err(GpuError::invalid(format!(
                "layer {layer} is out of range: the file has {} layers",
                file.slice_count()
            )));
        }
        let (array, slice) = split.locate(position as u32)?;
        for mip in 0..file.mip_count() {
            let (width, height) = mip_size(file.width(), file.height(), mip);
            let (rows, row_bytes) = if blocks {
                (height.div_ceil(4), width.div_ceil(4) as u64 * 16)
            } else {
                (height, width as u64 * bpt)
            };
            out.push(Piece {
                layer,
                mip,
                array,
                slice,
                width,
                height,
                rows,
                bytes: rows as u64 * row_bytes,
                row_bytes,
                stored: blocks,
            });
        }
    }
    Ok(out)
}

/// The slot size for a ring of `slots` slots within `cap` bytes: at most `cap / slots`, but no larger
/// than a material this small needs.
pub(crate) fn slot_bytes(pieces: &[Piece], cap: u64, slots: u32) -> GpuResult<u64> {
    let slots = slots.max(1) as u64;
    let per_slot = (cap / slots) / REGION_ALIGN * REGION_ALIGN;
    let widest_row = pieces.iter().map(|p| p.row_bytes).max().unwrap_or(0);
    if per_slot < align(widest_row) {
        return Err(GpuError::invalid(format!(
            "a staging cap of {cap} bytes over {slots} slots leaves {per_slot} bytes per slot; one row \
             of mip 0 needs {widest_row} (raise the cap to at least {})",
            align(widest_row) * slots
        )));
    }
    let total: u64 = pieces.iter().map(|p| align(p.bytes)).sum();
    let largest = pieces.iter().map(|p| align(p.bytes)).max().unwrap_or(0);
    // Small slots pipeline finely and keep the ring's pages hot (a fresh mapping costs a page fault per
    // 4 KiB on first touch); a slot still holds the largest piece whole when the cap allows.
    let enough = largest
        .max(PREFERRED_SLOT_BYTES.min(total.div_ceil(slots)))
        .max(REGION_ALIGN);
    Ok(per_slot.min(align(enough)))
}

/// Places `pieces` into chunks of at most `slot_bytes`.
pub(crate) fn pack(pieces: Vec<Piece>, slot_bytes: u64) -> GpuResult<Packing> {
    let mut chunks = Vec::new();
    let mut banded = Vec::new();
    let mut cur = Chunk::default();
    let mut used = 0u64;
    for (i, p) in pieces.iter().enumerate() {
        if align(p.bytes) <= slot_bytes {
            if used + p.bytes > slot_bytes {
                chunks.push(std::mem::take(&mut cur));
                used = 0;
            }
            cur.regions.push(Region {
                piece: i,
                row0: 0,
                rows: p.rows,
                offset: used,
                whole: true,
            });
            cur.bytes += p.bytes;
            used = align(used + p.bytes);
            continue;
        }
        let rows_per_band = (slot_bytes / p.row_bytes) as u32;
        if rows_per_band == 0 {
            return Err(GpuError::invalid(format!(
                "a staging slot of {} cannot hold one row ({} bytes) of layer {} mip {}",
                mib(slot_bytes),
                p.row_bytes,
                p.layer,
                p.mip
            )));
        }
        if !cur.regions.is_empty() {
            chunks.push(std::mem::take(&mut cur));
            used = 0;
        }
        let mut bands = 0;
        let mut row0 = 0;
        while row0 < p.rows {
            let rows = rows_per_band.min(p.rows - row0);
            chunks.push(Chunk {
                regions: vec![Region {
                    piece: i,
                    row0,
                    rows,
                    offset: 0,
                    whole: false,
                }],
                bytes: rows as u64 * p.row_bytes,
            });
            row0 += rows;
            bands += 1;
        }
        banded.push((i, bands));
    }
    if !cur.regions.is_empty() {
        chunks.push(cur);
    }
    let total_bytes = pieces.iter().map(|p| p.bytes).sum();
    Ok(Packing {
        pieces,
        chunks,
        total_bytes,
        banded,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(layer: u32, w: u32, h: u32) -> Piece {
        Piece {
            layer,
            mip: 0,
            array: 0,
            slice: layer,
            width: w,
            height: h,
            rows: h,
            bytes: w as u64 * h as u64 * 4,
            row_bytes: w as u64 * 4,
            stored: false,
        }
    }

    /// A 4 × 4-block piece of `w × h` texels.
    fn block_piece(layer: u32, w: u32, h: u32) -> Piece {
        Piece {
            rows: h.div_ceil(4),
            bytes: h.div_ceil(4) as u64 * w.div_ceil(4) as u64 * 16,
            row_bytes: w.div_ceil(4) as u64 * 16,
            stored: true,
            ..piece(layer, w, h)
        }
    }

    #[test]
    fn block_pieces_band_by_rows_of_blocks_and_stop_at_the_mip_edge() {
        // 30 × 30 texels: 8 × 8 blocks of 16 B, 128 B per block row; 384-byte slots take 3 block rows.
        let p = pack(vec![block_piece(0, 30, 30)], 384).unwrap();
        assert_eq!(p.banded, vec![(0, 3)]);
        let rows: Vec<(u32, u32)> = p
            .chunks
            .iter()
            .map(|c| (c.regions[0].row0, c.regions[0].rows))
            .collect();
        assert_eq!(rows, vec![(0, 3), (3, 3), (6, 2)]);
        let piece = &p.pieces[0];
        // Texel rows 0–11, 12–23, and 24–29 (the last block row is cut at the edge, 30).
        assert_eq!(piece.texel_rows(0, 3), (0, 12));
        assert_eq!(piece.texel_rows(3, 3), (12, 12));
        assert_eq!(piece.texel_rows(6, 2), (24, 6));
        assert_eq!(p.total_bytes, 8 * 8 * 16);
        // A 1 × 1 mip is one block.
        let one = block_piece(0, 1, 1);
        assert_eq!((one.bytes, one.texel_rows(0, 1)), (16, (0, 1)));
    }

    #[test]
    fn small_pieces_pack_and_large_ones_split_into_bands() {
        // 3 pieces of 64 B (16 texels), then one of 4 KiB into 256-byte slots.
        let ps = vec![
            piece(0, 4, 4),
            piece(1, 4, 4),
            piece(2, 4, 4),
            piece(3, 32, 32),
        ];
        let p = pack(ps, 256).unwrap();
        assert_eq!(p.chunks[0].regions.len(), 3);
        assert_eq!(p.chunks[0].bytes, 192);
        // 32 texels × 4 B = 128 B per row: 2 rows per band, 16 bands.
        assert_eq!(p.chunks.len(), 1 + 16);
        assert_eq!(p.banded, vec![(3, 16)]);
        assert!(p.chunks[1..].iter().all(|c| c.bytes == 256));
        let covered: u64 = p.chunks.iter().map(|c| c.bytes).sum();
        assert_eq!(covered, p.total_bytes);
    }

    #[test]
    fn a_slot_narrower_than_a_row_is_refused() {
        let ps = vec![piece(0, 64, 1)];
        let e = slot_bytes(&ps, 512, 4).unwrap_err();
        assert!(e.message.contains("one row"), "{}", e.message);
    }

    #[test]
    fn small_materials_get_small_slots() {
        let ps = vec![piece(0, 4, 4), piece(1, 4, 4)];
        assert_eq!(slot_bytes(&ps, 256 << 20, 4).unwrap(), 64);
    }
}
