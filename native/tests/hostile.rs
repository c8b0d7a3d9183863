//! Hostile files: each variant of a small valid file must fail with the variant of [`abtf_core::Error`] that
//! blames the right party and a message naming the problem — never a panic, a hang or an allocation sized
//! by the file before it was checked. The corpus in tests/corpus/ (fuzzer finds and hand-made variants)
//! is replayed at the end.

#[path = "common/hostile_bytes.rs"]
mod hostile_bytes;

use abtf_core::layout::*;
use abtf_core::*;
use hostile_bytes::*;

fn open(b: &[u8]) -> Result<MaterialFile> {
    MaterialFile::from_bytes(b.to_vec(), Limits::default())
}

fn format_err(b: &[u8], needle: &str) {
    match open(b) {
        Err(Error::Format(m)) => assert!(m.contains(needle), "message {m:?} lacks {needle:?}"),
        other => panic!("expected Format containing {needle:?}, got {other:?}"),
    }
}

fn unsupported_err(b: &[u8], needle: &str) {
    match open(b) {
        Err(Error::Unsupported(m)) => assert!(m.contains(needle), "message {m:?} lacks {needle:?}"),
        other => panic!("expected Unsupported containing {needle:?}, got {other:?}"),
    }
}

fn limit_err_with(b: &[u8], limits: Limits, needle: &str) {
    match MaterialFile::from_bytes(b.to_vec(), limits) {
        Err(Error::Limit(m)) => assert!(m.contains(needle), "message {m:?} lacks {needle:?}"),
        other => panic!("expected Limit containing {needle:?}, got {other:?}"),
    }
}

fn checksum_err(b: &[u8], needle: &str) {
    match open(b) {
        Err(Error::Checksum(m)) => assert!(m.contains(needle), "message {m:?} lacks {needle:?}"),
        other => panic!("expected Checksum containing {needle:?}, got {other:?}"),
    }
}

#[test]
fn the_small_file_is_valid_and_its_helpers_round_trip() {
    let b = small_file();
    let f = open(&b).unwrap();
    assert_eq!((f.width(), f.height(), f.slice_count()), (8, 8, 5));
    // Re-sealing an untouched file changes nothing.
    let mut same = b.clone();
    reseal(&mut same);
    assert_eq!(same, b);
    let layers = open_read_evaluate(b, Limits::default()).unwrap();
    assert_eq!(layers.len(), 5);
}

// ---- signature, versions, header --------------------------------------------------------------------

#[test]
fn a_wrong_signature_is_a_format_error() {
    let mut b = small_file();
    b[1] = b'X';
    format_err(&b, "signature");
    format_err(
        b"GIF89a this is not a material at all, but it is long enough to hold a header",
        "signature",
    );
}

#[test]
fn major_version_2_is_unsupported() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.version_major = 2);
    unsupported_err(&b, "version 2.0");
}

#[test]
fn a_higher_minor_version_opens() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.version_minor = 7);
    let f = open(&b).unwrap();
    assert_eq!(f.version(), (1, 7));
}

#[test]
fn header_length_and_flags_other_than_v1s_are_refused() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.header_len = 128);
    format_err(&b, "header length 128");
    let mut b = small_file();
    patch_header(&mut b, |h| h.flags = 4);
    unsupported_err(&b, "flags 0x00000004");
    let mut b = small_file();
    patch_header(&mut b, |h| h.chunk_table_offset = 96);
    format_err(&b, "chunk table starts at 96");
}

#[test]
fn a_changed_header_byte_is_a_header_checksum_error() {
    let mut b = small_file();
    b[16] ^= 1; // width, CRC not recomputed
    checksum_err(&b, "header");
    // The chunk table is covered by the same CRC.
    let mut b = small_file();
    b[HEADER_LEN + 24] ^= 0x80;
    checksum_err(&b, "chunk table");
}

#[test]
fn huge_dimensions_hit_the_dimension_limit_not_an_allocation() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.width = 1 << 31);
    limit_err_with(&b, Limits::default(), "width 2147483648");
    let mut b = small_file();
    patch_header(&mut b, |h| h.height = u32::MAX);
    limit_err_with(&b, Limits::default(), "height 4294967295");
    let mut b = small_file();
    patch_header(&mut b, |h| h.width = 0);
    limit_err_with(&b, Limits::default(), "width 0");
}

#[test]
fn a_mip_count_beyond_the_chain_is_a_format_error() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.mip_count = 5); // 8×8 has 4 levels
    format_err(&b, "mip count 5");
    let mut b = small_file();
    patch_header(&mut b, |h| h.mip_count = 0);
    format_err(&b, "mip count 0");
}

#[test]
fn unknown_texel_format_is_unsupported() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.texel_format = 99);
    unsupported_err(&b, "texel format code 99");
}

// ---- grid and layer counts --------------------------------------------------------------------------

#[test]
fn a_layer_count_that_disagrees_with_the_grid_is_a_format_error() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.layer_count = 6);
    format_err(&b, "layer count 6 ≠ θ count 2 × φ count 2 + 1");
    let mut b = small_file();
    patch_header(&mut b, |h| h.layer_count = 4);
    format_err(&b, "layer count 4");
}

#[test]
fn a_grid_with_holes_is_a_format_error() {
    // Three θ × two φ claimed, but only the 5 layers of a 2 × 2 grid stored.
    let mut b = small_file();
    set_angles(&mut b, &[20.0, 40.0, 60.0], &[0.0, 180.0]);
    format_err(&b, "layer count 5 ≠ θ count 3 × φ count 2 + 1");
    // The counts agree with the layers, but the LAYR table has fewer entries than the grid needs.
    let mut b = small_file();
    let table = chunk_data(&b, TAG_LAYERS);
    set_chunk_data(&mut b, TAG_LAYERS, &table[..4 * LAYER_ENTRY_LEN]);
    format_err(
        &b,
        "the LAYR chunk is 128 bytes; 5 layers × 1 mips need 160",
    );
}

#[test]
fn zero_theta_or_phi_counts_are_a_format_error() {
    let mut b = small_file();
    patch_header(&mut b, |h| {
        h.theta_count = 0;
        h.layer_count = 1;
    });
    format_err(&b, "no θ or no φ");
}

// ---- angles -----------------------------------------------------------------------------------------

#[test]
fn angles_that_break_the_grid_rules_are_format_errors_naming_the_angle() {
    let cases: [(&[f32], &[f32], &str); 6] = [
        (
            &[60.0, 30.0],
            &[0.0, 180.0],
            "θ must be strictly increasing",
        ),
        (&[30.0, 30.0], &[0.0, 180.0], "θ[1] = 30°"),
        (&[f32::NAN, 60.0], &[0.0, 180.0], "θ[0] = NaN°"),
        (
            &[30.0, 90.5],
            &[0.0, 180.0],
            "θ[1] = 90.5° is outside [0, 90]",
        ),
        (
            &[30.0, 60.0],
            &[0.0, 360.0],
            "φ[1] = 360° is outside [0, 360)",
        ),
        (&[30.0, 60.0], &[-1.0, 180.0], "φ[0] = -1°"),
    ];
    for (theta, phi, needle) in cases {
        let mut b = small_file();
        set_angles(&mut b, theta, phi);
        format_err(&b, needle);
    }
    let mut b = small_file();
    set_angles(&mut b, &[30.0, f32::INFINITY], &[0.0, 180.0]);
    format_err(&b, "θ[1] = inf°");
    // θ = 90 exactly is allowed.
    let mut b = small_file();
    set_angles(&mut b, &[30.0, 90.0], &[0.0, 180.0]);
    open(&b).unwrap();
}

#[test]
fn an_angle_chunk_of_the_wrong_size_is_a_format_error() {
    let mut b = small_file();
    let mut angles = chunk_data(&b, TAG_ANGLES);
    angles.truncate(12);
    set_chunk_data(&mut b, TAG_ANGLES, &angles);
    format_err(&b, "the ANGL chunk is 12 bytes; 2 θ + 2 φ need 16");
    let mut b = small_file();
    let mut angles = chunk_data(&b, TAG_ANGLES);
    angles.extend_from_slice(&[0; 4]);
    set_chunk_data(&mut b, TAG_ANGLES, &angles);
    format_err(&b, "chunk ANGL is 20 bytes (expected 16)");
}

// ---- chunks -----------------------------------------------------------------------------------------

#[test]
fn a_changed_chunk_byte_is_a_chunk_checksum_error() {
    for tag in [TAG_ANGLES, TAG_META, TAG_LAYERS] {
        let mut b = small_file();
        let (_, e) = find_chunk(&b, tag);
        b[e.offset as usize + 2] ^= 0x10;
        checksum_err(&b, &format!("chunk {}", e.tag_name()));
    }
}

#[test]
fn an_unknown_required_chunk_is_unsupported() {
    let mut b = small_file();
    append_chunk(
        &mut b,
        *b"XTRA",
        CHUNK_REQUIRED,
        b"something we cannot read",
    );
    unsupported_err(&b, "required chunk XTRA");
    let mut b = small_file();
    append_chunk(&mut b, [0, 1, 0xff, b'a'], CHUNK_REQUIRED | 2, b"");
    unsupported_err(&b, "required chunk 0x0001ff61");
}

#[test]
fn an_unknown_optional_chunk_is_skipped() {
    let original = small_file();
    let mut b = original.clone();
    append_chunk(
        &mut b,
        *b"thmb",
        0,
        b"a thumbnail this reader does not know",
    );
    assert_eq!(header(&b).chunk_count, 4);
    let f = open(&b).unwrap();
    for layer in 0..f.slice_count() {
        let want = open(&original).unwrap().read_layer_vec(layer, 0).unwrap();
        assert_eq!(f.read_layer_vec(layer, 0).unwrap(), want);
    }
}

#[test]
fn a_chunk_that_appears_twice_or_is_missing_is_a_format_error() {
    let mut b = small_file();
    let angles = chunk_data(&b, TAG_ANGLES);
    append_chunk(&mut b, TAG_ANGLES, CHUNK_REQUIRED, &angles);
    format_err(&b, "chunk ANGL appears twice");
    // Rename LAYR into an unknown optional chunk: the layer table is then missing.
    let mut b = small_file();
    let (i, mut e) = find_chunk(&b, TAG_LAYERS);
    e.tag = *b"layr";
    e.flags = 0;
    set_chunk_entry(&mut b, i, e);
    format_err(&b, "the LAYR chunk is missing");
}

#[test]
fn too_many_chunks_hit_the_chunk_limit() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.chunk_count = 65);
    limit_err_with(&b, Limits::default(), "65 chunks");
    let b = small_file();
    let limits = Limits {
        max_chunks: 2,
        ..Limits::default()
    };
    limit_err_with(&b, limits, "3 chunks (allowed 2)");
}

#[test]
fn a_file_with_no_chunks_is_a_format_error() {
    let mut b = small_file();
    patch_header(&mut b, |h| h.chunk_count = 0);
    format_err(&b, "chunk");
}

#[test]
fn a_chunk_past_the_end_or_overflowing_is_a_format_error() {
    let len = small_file().len() as u64;
    let mut b = small_file();
    let (i, mut e) = find_chunk(&b, TAG_META);
    e.offset = len;
    set_chunk_entry(&mut b, i, e);
    format_err(&b, "chunk META");
    format_err(&b, "runs past the end");
    let mut b = small_file();
    let (i, mut e) = find_chunk(&b, TAG_ANGLES);
    e.offset = u64::MAX - 10;
    set_chunk_entry(&mut b, i, e);
    format_err(&b, "chunk ANGL offset overflows");
}

#[test]
fn a_chunk_overlapping_the_header_is_a_format_error() {
    // ANGL pointed at the header's first 16 bytes, with a CRC that matches them.
    let mut b = small_file();
    let (i, mut e) = find_chunk(&b, TAG_ANGLES);
    e.offset = 0;
    e.crc32 = crc32fast::hash(&b[..16]);
    set_chunk_entry(&mut b, i, e);
    // The header bytes read as angles are garbage, so the grid check may fire first; either way the
    // file is refused as malformed.
    assert!(matches!(open(&b), Err(Error::Format(_))), "{:?}", open(&b));
}

// ---- metadata ---------------------------------------------------------------------------------------

#[test]
fn metadata_that_is_not_json_is_a_format_error() {
    let mut b = small_file();
    set_chunk_data(&mut b, TAG_META, b"{\"name\": not json");
    format_err(&b, "the META chunk is not valid metadata JSON");
    let mut b = small_file();
    set_chunk_data(&mut b, TAG_META, &[0xff, 0xfe, 0x00]);
    format_err(&b, "META");
    let mut b = small_file();
    set_chunk_data(&mut b, TAG_META, br#"{"size_mm": [-1, 10]}"#);
    format_err(&b, "the META chunk: invalid argument: physical size");
    let nested = "[".repeat(10_000);
    let mut b = small_file();
    set_chunk_data(&mut b, TAG_META, nested.as_bytes());
    format_err(&b, "META");
}

#[test]
fn metadata_over_the_limit_is_a_limit_error() {
    let mut b = small_file();
    let big = format!(r#"{{"notes": "{}"}}"#, "x".repeat(2 << 20));
    set_chunk_data(&mut b, TAG_META, big.as_bytes());
    limit_err_with(
        &b,
        Limits::default(),
        "chunk META is 2097165 bytes (limit 1048576)",
    );
    let b = small_file();
    let limits = Limits {
        max_metadata_bytes: 16,
        ..Limits::default()
    };
    limit_err_with(&b, limits, "(limit 16)");
}

// ---- layer table ------------------------------------------------------------------------------------

#[test]
fn a_layer_past_the_end_is_a_format_error() {
    let mut b = small_file();
    let len = b.len() as u64;
    patch_layer_entry(&mut b, 3, |e| e.offset = len.div_ceil(256) * 256);
    format_err(&b, "layer 3 mip 0");
    format_err(&b, "runs past the end");
    // A blob whose last byte is just past the end.
    let mut b = small_file();
    b.truncate(b.len() - 1);
    reseal(&mut b);
    format_err(&b, "layer 4 mip 0 (offset");
}

#[test]
fn a_blob_offset_overflowing_u64_is_a_format_error() {
    let mut b = small_file();
    patch_layer_entry(&mut b, 1, |e| e.offset = u64::MAX - 10);
    format_err(&b, "layer 1 mip 0");
    // Aligned, so the alignment check passes and offset + length itself overflows.
    let mut b = small_file();
    patch_layer_entry(&mut b, 1, |e| e.offset = !255u64);
    format_err(
        &b,
        "layer 1 mip 0 (offset 18446744073709551360, 256 bytes) runs past the end",
    );
}

#[test]
fn a_misaligned_blob_is_a_format_error() {
    let mut b = small_file();
    patch_layer_entry(&mut b, 2, |e| e.offset += 4);
    format_err(&b, "layer 2 mip 0: offset");
    format_err(&b, "is not a multiple of 256");
}

#[test]
fn two_layers_sharing_bytes_is_a_format_error() {
    let mut b = small_file();
    let first = layer_entries(&b)[0];
    patch_layer_entry(&mut b, 2, |e| *e = first);
    format_err(&b, "layer 2 mip 0");
    format_err(&b, "overlaps layer 0 mip 0");
}

#[test]
fn a_blob_overlapping_the_layer_table_is_a_format_error() {
    let mut b = small_file();
    let at = move_chunk_to_aligned_end(&mut b, TAG_LAYERS);
    b.resize(at as usize + 256, 0);
    patch_layer_entry(&mut b, 0, |e| {
        e.offset = at;
        e.crc32 = 0;
    });
    format_err(&b, "overlaps chunk LAYR");
    // And a blob over the header.
    let mut b = small_file();
    patch_layer_entry(&mut b, 0, |e| e.offset = 0);
    format_err(&b, "overlaps the header");
}

#[test]
fn a_decoded_length_that_disagrees_with_the_image_size_is_a_format_error() {
    let mut b = small_file();
    patch_layer_entry(&mut b, 1, |e| {
        e.decoded_len = 1 << 40;
        e.stored_len = 1 << 40;
    });
    format_err(
        &b,
        "layer 1 mip 0: decoded length 1099511627776 ≠ 8×8 texels × 4 bytes",
    );
}

#[test]
fn unknown_compression_is_unsupported() {
    let mut b = small_file();
    patch_layer_entry(&mut b, 4, |e| e.compression = 7);
    unsupported_err(&b, "layer 4 mip 0: compression code 7");
}

#[test]
fn a_compressed_blob_not_smaller_than_its_texels_is_a_format_error() {
    for (code, name) in [(1, "lz4"), (2, "zstd")] {
        let mut b = small_file();
        patch_layer_entry(&mut b, 0, |e| e.compression = code); // stored = decoded = 256
        format_err(
            &b,
            &format!("stored length 256 does not fit {name} compression"),
        );
        let mut b = small_file();
        patch_layer_entry(&mut b, 0, |e| {
            e.compression = code;
            e.stored_len = 0;
        });
        format_err(&b, "stored length 0");
    }
    let mut b = small_file();
    patch_layer_entry(&mut b, 0, |e| e.stored_len = 100); // raw must store every byte
    format_err(
        &b,
        "stored length 100 does not fit none compression of 256 bytes",
    );
}

fn compressed_file(c: Compression) -> Vec<u8> {
    let b = write_bytes(&small_grid(), 16, 16, false, c, true);
    assert!(layer_entries(&b).iter().all(|e| e.compression == c as u32));
    b
}

/// Replaces blob `i`'s stored bytes (same length) and fixes its CRC, so only decoding can notice.
fn corrupt_payload(b: &mut Vec<u8>, i: usize, f: impl FnOnce(&mut [u8])) {
    let e = layer_entries(b)[i];
    let blob = &mut b[e.offset as usize..(e.offset + e.stored_len) as usize];
    f(blob);
    let crc = crc32fast::hash(blob);
    patch_layer_entry(b, i, |e| e.crc32 = crc);
}

#[test]
fn a_corrupt_lz4_payload_with_a_correct_crc_fails_at_read_as_format() {
    let mut b = compressed_file(Compression::Lz4);
    corrupt_payload(&mut b, 1, |p| p.fill(0xff));
    let f = open(&b).unwrap();
    f.read_layer_vec(0, 0).unwrap();
    match f.read_layer_vec(1, 0) {
        Err(Error::Format(m)) => assert!(m.contains("layer 1 mip 0: LZ4 data is corrupt"), "{m}"),
        other => panic!("{other:?}"),
    }
    // A stream cut short (length and CRC consistent) decodes to too few bytes.
    let mut b = compressed_file(Compression::Lz4);
    let e = layer_entries(&b)[2];
    let half = e.stored_len / 2;
    let crc = crc32fast::hash(&b[e.offset as usize..(e.offset + half) as usize]);
    patch_layer_entry(&mut b, 2, |e| {
        e.stored_len = half;
        e.crc32 = crc;
    });
    match open(&b).unwrap().read_layer_vec(2, 0) {
        Err(Error::Format(m)) => assert!(m.starts_with("layer 2 mip 0: "), "{m}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_corrupt_zstd_payload_with_a_correct_crc_fails_at_read_as_format() {
    let mut b = compressed_file(Compression::Zstd);
    corrupt_payload(&mut b, 3, |p| p[..4].fill(0)); // the frame magic
    match open(&b).unwrap().read_layer_vec(3, 0) {
        Err(Error::Format(m)) => assert!(m.contains("layer 3 mip 0: zstd data is corrupt"), "{m}"),
        other => panic!("{other:?}"),
    }
    // A frame that decodes to a different size than the table says.
    let mut b = compressed_file(Compression::Zstd);
    let other = zstd::bulk::compress(&[7u8; 100], 3).unwrap();
    let e = layer_entries(&b)[0];
    let at = e.offset as usize;
    b[at..at + other.len()].copy_from_slice(&other);
    let crc = crc32fast::hash(&other);
    patch_layer_entry(&mut b, 0, |e| {
        e.stored_len = other.len() as u64;
        e.crc32 = crc;
    });
    assert!(matches!(
        open(&b).unwrap().read_layer_vec(0, 0),
        Err(Error::Format(_))
    ));
}

#[test]
fn a_changed_blob_byte_is_a_layer_checksum_error_naming_layer_and_mip() {
    let mut b = write_bytes(&small_grid(), 8, 8, true, Compression::None, false);
    let f = open(&b).unwrap();
    assert_eq!(f.mip_count(), 4);
    let e = f.entry(2, 1).unwrap();
    b[e.offset as usize + 5] ^= 0x01;
    let f = open(&b).unwrap(); // layer CRCs are checked at read time
    match f.read_layer_vec(2, 1) {
        Err(Error::Checksum(m)) => assert_eq!(m, "layer 2 mip 1"),
        other => panic!("{other:?}"),
    }
    f.read_layer_vec(2, 0).unwrap();
    f.read_layer_vec(1, 1).unwrap();
    // Compressed blobs are checked before decoding.
    let mut b = compressed_file(Compression::Lz4);
    let e = layer_entries(&b)[4];
    b[e.offset as usize] ^= 0x40;
    match open(&b).unwrap().read_layer_vec(4, 0) {
        Err(Error::Checksum(m)) => assert_eq!(m, "layer 4 mip 0"),
        other => panic!("{other:?}"),
    }
}

// ---- limits -----------------------------------------------------------------------------------------

#[test]
fn lowered_limits_refuse_the_file_as_limit_errors() {
    let b = small_file();
    let d = Limits::default();
    limit_err_with(&b, Limits { max_layers: 4, ..d }, "5 layers (allowed 4)");
    limit_err_with(
        &b,
        Limits {
            max_grid_nodes: 3,
            ..d
        },
        "grid has 4 nodes (allowed 3)",
    );
    limit_err_with(
        &b,
        Limits {
            max_dimension: 4,
            ..d
        },
        "width 8 (allowed 1..=4)",
    );
    limit_err_with(
        &b,
        Limits {
            max_total_bytes: 1000,
            ..d
        },
        "the layers decode to 1280 bytes (allowed 1000)",
    );
    limit_err_with(
        &b,
        Limits {
            max_layer_bytes: 255,
            ..d
        },
        "one layer is 256 bytes (allowed 255)",
    );
    // Exactly at the limits still opens.
    let exact = Limits {
        max_layers: 5,
        max_grid_nodes: 4,
        max_dimension: 8,
        max_total_bytes: 1280,
        max_layer_bytes: 256,
        max_chunks: 3,
        max_metadata_bytes: chunk_data(&b, TAG_META).len() as u64,
    };
    MaterialFile::from_bytes(b, exact).unwrap();
}

#[test]
fn sixteen_thousand_square_rgba16f_layers_hit_the_layer_byte_limit() {
    let mut b = small_file();
    patch_header(&mut b, |h| {
        h.width = 16384;
        h.height = 16384;
        h.texel_format = TexelFormat::Rgba16Float.code();
    });
    limit_err_with(&b, Limits::default(), "one layer is 2147483648 bytes");
}

// ---- truncation -------------------------------------------------------------------------------------

fn every_blob_end(b: &[u8]) -> u64 {
    layer_entries(b)
        .iter()
        .map(|e| e.offset + e.stored_len)
        .max()
        .unwrap()
}

fn check_every_truncation(b: &[u8]) {
    let full = open_read_evaluate(b.to_vec(), Limits::default()).unwrap();
    let data_end = every_blob_end(b);
    for len in 0..b.len() {
        let got = open_read_evaluate(b[..len].to_vec(), Limits::default());
        if (len as u64) < data_end {
            let e = got.expect_err(&format!("a file cut to {len} bytes must fail"));
            assert!(
                matches!(e, Error::Format(_)),
                "cut to {len} bytes: expected Format, got {e:?}"
            );
            let m = e.to_string();
            assert!(
                m.contains("end of the") || m.contains("shorter than"),
                "cut to {len} bytes: {m}"
            );
        } else {
            // Only blob padding is gone: the file is whole.
            assert_eq!(got.unwrap(), full, "cut to {len} bytes");
        }
    }
}

#[test]
fn every_truncation_fails_cleanly_or_keeps_every_byte_of_data() {
    check_every_truncation(&small_file());
    check_every_truncation(&compressed_file(Compression::Lz4));
    check_every_truncation(&compressed_file(Compression::Zstd));
    check_every_truncation(&write_bytes(
        &small_grid(),
        8,
        8,
        true,
        Compression::None,
        false,
    ));
}

#[test]
fn truncated_files_on_disk_fail_at_open() {
    let b = small_file();
    let dir = tempfile::tempdir().unwrap();
    for len in [
        0,
        10,
        63,
        64,
        100,
        159,
        160,
        500,
        b.len() - 256,
        b.len() - 1,
    ] {
        let path = dir.path().join(format!("cut{len}.abtf"));
        std::fs::write(&path, &b[..len]).unwrap();
        match MaterialFile::open(&path) {
            Err(Error::Format(_)) => {}
            other => panic!("cut to {len}: {other:?}"),
        }
    }
}

#[test]
fn a_file_truncated_after_open_fails_at_read_not_with_a_crash() {
    // Positional reads, not a memory map: someone truncating the file under us gives an I/O error.
    let b = small_file();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shrinks.abtf");
    std::fs::write(&path, &b).unwrap();
    let f = MaterialFile::open(&path).unwrap();
    let last = f.entry(4, 0).unwrap();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .unwrap()
        .set_len(last.offset + 10)
        .unwrap();
    f.read_layer_vec(0, 0).unwrap();
    match f.read_layer_vec(4, 0) {
        Err(Error::Io { context, .. }) => assert!(context.contains("layer 4 mip 0"), "{context}"),
        other => panic!("{other:?}"),
    }
}

// ---- tiling (format 1.3) ----------------------------------------------------------------------------

/// The small file (8 × 8) as a Wang atlas of 4 × 4 tiles of 2 × 2 texels, written by the writer.
fn wang_file() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wang.abtf");
    let grid = small_grid();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|i| pattern(8, 8, i))
        .collect();
    let mut metadata = Metadata::default();
    metadata.extra.insert(
        "tiling".into(),
        wang_tiling("wei2004-debruijn-0011", [2, 2], [2, 2]),
    );
    let opts = WriteOptions {
        metadata,
        ..WriteOptions::default()
    };
    write_material(&path, grid, &layers, opts).unwrap();
    std::fs::read(&path).unwrap()
}

fn wang_tiling(packing: &str, colours: [u32; 2], tile: [u32; 2]) -> serde_json::Value {
    serde_json::json!({ "method": "wang", "packing": packing, "colours": colours, "tile_texels": tile })
}

#[test]
fn a_wang_atlas_is_version_1_3_and_its_tiling_is_checked_against_the_size() {
    let b = wang_file();
    let f = open(&b).unwrap();
    assert_eq!(f.version(), (1, 3));
    assert_eq!(*f.tiling(), Tiling::Wang { tile: [2, 2] });
    assert_eq!(
        open_read_evaluate(b.clone(), Limits::default())
            .unwrap()
            .len(),
        5
    );
    let meta = |t: serde_json::Value| {
        let mut m = b.clone();
        set_chunk_data(
            &mut m,
            TAG_META,
            serde_json::json!({ "tiling": t }).to_string().as_bytes(),
        );
        m
    };
    // A tile size that does not make up the 8 × 8 material: the file contradicts itself.
    let bad = meta(wang_tiling("wei2004-debruijn-0011", [2, 2], [3, 2]));
    format_err(
        &bad,
        "a Wang atlas of 4 × 4 tiles of 3 × 2 texels must be 12 × 8",
    );
    let bad = meta(wang_tiling("wei2004-debruijn-0011", [2, 2], [0, 2]));
    format_err(&bad, "positive integers");
    let bad = meta(serde_json::json!({ "method": "wang", "packing": "wei2004-debruijn-0011" }));
    format_err(&bad, "`colours` must be [x, y]");
    // What this reader cannot lay out: refused as unsupported, naming it.
    unsupported_err(
        &meta(wang_tiling("corner-tiles", [2, 2], [2, 2])),
        "Wang packing",
    );
    unsupported_err(
        &meta(wang_tiling("wei2004-debruijn-0011", [3, 3], [2, 2])),
        "[3, 3] Wang edge colours",
    );
    unsupported_err(
        &meta(serde_json::json!({ "method": "hex" })),
        "method \"hex\"",
    );
    format_err(
        &meta(serde_json::json!({ "band": 3 })),
        "no `method` string",
    );
    // A wrap tile's tiling is informative: it opens as a repeating material.
    let wrap = meta(serde_json::json!({ "method": "wrap", "band_texels": [2, 2] }));
    assert_eq!(*open(&wrap).unwrap().tiling(), Tiling::Repeat);
}

// ---- the corpus -------------------------------------------------------------------------------------

fn corpus_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

/// Every file in tests/corpus/ opens or fails cleanly; one that opens reads every layer and mip and
/// evaluates the awkward directions without panicking, under both default and small limits.
#[test]
fn every_corpus_file_opens_or_fails_cleanly() {
    let mut n = 0;
    let mut opened = 0;
    let mut entries: Vec<_> = std::fs::read_dir(corpus_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|x| x != "md"))
        .collect();
    entries.sort();
    for path in entries {
        let bytes = std::fs::read(&path).unwrap();
        assert!(
            bytes.len() <= 64 << 10,
            "{path:?} is too big for the corpus"
        );
        for limits in [Limits::default(), small_limits()] {
            let result = std::panic::catch_unwind(|| open_read_evaluate(bytes.clone(), limits));
            match result {
                Ok(Ok(_)) => opened += 1,
                Ok(Err(_)) => {}
                Err(_) => panic!("{path:?} panicked"),
            }
        }
        // From disk too, through the positional-read path.
        let _ = MaterialFile::open(&path).map(|f| {
            for layer in 0..f.slice_count() {
                let _ = f.read_layer_vec(layer, 0);
            }
        });
        n += 1;
    }
    assert!(n >= 5, "the corpus has only {n} files");
    assert!(
        opened > 0,
        "no corpus file opens: the replay checks nothing past open"
    );
}

/// The checked-in hand-made corpus files are exactly what these generators write today, so the replay
/// keeps testing current files. After a deliberate format or writer change, rerun with ABTF_BLESS=1 to
/// rewrite them.
#[test]
fn the_hand_made_corpus_is_what_the_generators_write() {
    let dir = corpus_dir();
    let bless = std::env::var_os("ABTF_BLESS").is_some_and(|v| v == "1");
    let put = |name: &str, b: &[u8]| {
        assert!(b.len() < 8192, "{name} is {} bytes", b.len());
        let path = dir.join(name);
        if bless {
            std::fs::write(&path, b).unwrap();
        } else {
            let on_disk = std::fs::read(&path).unwrap_or_default();
            assert!(
                on_disk == b,
                "{} differs from what its generator writes: rerun with ABTF_BLESS=1 if the change is deliberate",
                path.display()
            );
        }
    };
    put("valid-small.abtf", &small_file());
    put(
        "valid-lz4.abtf",
        &write_bytes(&small_grid(), 16, 16, false, Compression::Lz4, true),
    );
    put(
        "valid-zstd-theta0.abtf",
        &write_bytes(
            &AngleGrid::new(vec![0.0, 45.0, 90.0], vec![10.0]).unwrap(),
            16,
            16,
            false,
            Compression::Zstd,
            true,
        ),
    );
    put(
        "valid-mips-one-ring.abtf",
        &write_bytes(
            &AngleGrid::new(vec![70.0], vec![90.0, 359.0]).unwrap(),
            4,
            2,
            true,
            Compression::None,
            false,
        ),
    );
    let dir_tmp = tempfile::tempdir().unwrap();
    let hdr = dir_tmp.path().join("hdr.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        mips: true,
        ..WriteOptions::default()
    };
    let layers: Vec<_> = (0..2).map(|i| pattern(4, 4, i)).collect();
    let grid = AngleGrid::new(vec![90.0], vec![0.0, 180.0]).unwrap();
    write_material(&hdr, grid, &layers, opts).unwrap();
    put("valid-rgba16f-mips.abtf", &std::fs::read(&hdr).unwrap());
    let mut b = small_file();
    patch_header(&mut b, |h| h.width = 1 << 31);
    put("huge-width.abtf", &b);
    let mut b = small_file();
    patch_layer_entry(&mut b, 1, |e| e.offset = !255u64);
    put("blob-offset-overflow.abtf", &b);
    let mut b = small_file();
    let first = layer_entries(&b)[0];
    patch_layer_entry(&mut b, 2, |e| *e = first);
    put("blobs-overlap.abtf", &b);
    let mut b = small_file();
    set_angles(&mut b, &[30.0, f32::NAN], &[0.0, 180.0]);
    put("theta-nan.abtf", &b);
    let mut b = compressed_file(Compression::Lz4);
    corrupt_payload(&mut b, 1, |p| p.fill(0xff));
    put("lz4-corrupt-crc-ok.abtf", &b);
    let mut b = small_file();
    append_chunk(&mut b, *b"thmb", 0, b"optional");
    put("unknown-optional-chunk.abtf", &b);
    let cr = catmull_rom_file();
    put("valid-catmull-rom-4x4.abtf", &cr);
    for (name, repr, mips) in [
        ("valid-pca8-f16.abtf", "pca8-f16", false),
        ("valid-pca4-u8-mips.abtf", "pca4-u8", true),
    ] {
        put(name, &pca_file(&cr, repr, mips));
    }
    let mut b = pca_file(&cr, "pca8-f16", false);
    // The decode scale of coefficient slice 0 set to the largest it may be: the file is valid, its
    // reconstructions are wild — they must still come back clamped, finite and non-negative.
    let mut d = chunk_data(&b, abtf_core::pca::TAG_PCA);
    let at = abtf_core::pca::PCA_HEADER_LEN;
    d[at..at + 4].copy_from_slice(&abtf_core::pca::HALF_MAX.to_le_bytes());
    set_chunk_data(&mut b, abtf_core::pca::TAG_PCA, &d);
    put("pca-huge-decode-scale.abtf", &b);
    put("valid-wang-atlas-8x8.abtf", &wang_file());
    // Block formats (format 1.2): BC7 sRGB with mips down to 1 × 1, BC6H at 5 × 3 (padded blocks)
    // compressed with LZ4, and two hostile ones.
    put(
        "valid-bc7-srgb-mips.abtf",
        &converted(&small_file(), "bc7-srgb", true, Compression::None),
    );
    let odd = write_bytes(&small_grid(), 5, 3, false, Compression::None, false);
    let bc6 = converted(&odd, "bc6h", false, Compression::Lz4);
    put("valid-bc6h-5x3-lz4.abtf", &bc6);
    // Every block's bytes replaced by 0 (BC7: no mode bit set, the reserved "mode 8" that decodes to
    // 0 on every GPU), the checksums right: the blocks decode to zeros, nothing panics or turns NaN.
    let mut b = converted(&small_file(), "bc7", false, Compression::None);
    for i in 0..layer_entries(&b).len() {
        corrupt_payload(&mut b, i, |p| p.fill(0));
    }
    put("bc7-garbage-blocks.abtf", &b);
    // A block file whose layer table claims texel-sized layers.
    let mut b = converted(&small_file(), "bc7", false, Compression::None);
    patch_layer_entry(&mut b, 0, |e| {
        e.decoded_len = 8 * 8 * 4;
        e.stored_len = 8 * 8 * 4;
    });
    put("bc7-texel-sized-layer.abtf", &b);
}

/// `raw` (a file's bytes) converted to the block format `repr` by the library's converter.
fn converted(raw: &[u8], repr: &str, mips: bool, compression: Compression) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let (src, dst) = (dir.path().join("raw.abtf"), dir.path().join("bc.abtf"));
    std::fs::write(&src, raw).unwrap();
    let opts = abtf_core::convert::ConvertOptions {
        mips: Some(mips),
        compression: Some(compression),
        block_quality: abtf_core::BlockQuality::Fast,
        ..Default::default()
    };
    let r = abtf_core::pca::Representation::parse(repr).unwrap();
    abtf_core::convert::convert(&MaterialFile::open(&src).unwrap(), &dst, r, &opts).unwrap();
    std::fs::read(&dst).unwrap()
}

/// Block files (format 1.2) from the corpus: the valid ones give every layer and mip decoded and the
/// blocks as stored; garbage blocks decode to finite values; a texel-sized layer is a format error
/// that says how many blocks the layer needs.
#[test]
fn block_corpus_files_decode_or_fail_naming_the_blocks() {
    for (name, format, size) in [
        ("valid-bc7-srgb-mips.abtf", BlockFormat::Bc7Srgb, (8, 8)),
        ("valid-bc6h-5x3-lz4.abtf", BlockFormat::Bc6hUfloat, (5, 3)),
        ("bc7-garbage-blocks.abtf", BlockFormat::Bc7Unorm, (8, 8)),
    ] {
        let f = MaterialFile::open(corpus_dir().join(name)).unwrap();
        assert_eq!(f.block_format(), Some(format), "{name}");
        assert_eq!(f.version(), (1, 2));
        assert_eq!((f.width(), f.height()), size);
        for mip in 0..f.mip_count() {
            let (w, h) = abtf_core::image::mip_size(size.0, size.1, mip);
            assert_eq!(
                f.stored_layer_len(mip).unwrap(),
                16 * w.div_ceil(4) as usize * h.div_ceil(4) as usize
            );
            assert_eq!(
                f.layer_len(mip).unwrap(),
                (w * h) as usize * format.decoded().bytes_per_texel()
            );
            for layer in 0..f.slice_count() {
                let texels = f.read_layer_vec(layer, mip).unwrap();
                let bpt = format.decoded().bytes_per_texel();
                for t in texels.chunks_exact(bpt) {
                    let v = format.decoded().decode(t, 0);
                    assert!(
                        v.iter().all(|c| c.is_finite() && *c >= 0.0),
                        "{name}: {v:?}"
                    );
                }
                assert_eq!(
                    f.read_stored_vec(layer, mip).unwrap().len(),
                    f.stored_layer_len(mip).unwrap()
                );
            }
        }
        let m = Material::from(f);
        for light in AWKWARD_DIRECTIONS {
            let v = m
                .evaluate(0.3, 0.7, light, [0.0, 0.0, 1.0], Interpolation::Bilinear)
                .unwrap();
            assert!(v.iter().all(|c| c.is_finite()), "{name}: {v:?}");
        }
    }
    let garbage = MaterialFile::open(corpus_dir().join("bc7-garbage-blocks.abtf")).unwrap();
    assert!(garbage
        .read_layer_vec(0, 0)
        .unwrap()
        .iter()
        .all(|&b| b == 0));
    let e = MaterialFile::open(corpus_dir().join("bc7-texel-sized-layer.abtf")).unwrap_err();
    assert!(matches!(e, Error::Format(_)), "{e}");
    assert!(
        e.to_string()
            .contains("decoded length 256 ≠ 4 blocks of 8×8 texels × 16 bytes"),
        "{e}"
    );
}

/// A 4 × 4 grid (θ 15…75 × φ 0…270) of 4 × 4 patterned RGBA8 sRGB texels: enough rings and azimuths
/// for Catmull-Rom's full 4 × 4 taps away from the ends.
fn catmull_rom_file() -> Vec<u8> {
    let grid = AngleGrid::new(vec![15.0, 35.0, 55.0, 75.0], vec![0.0, 90.0, 180.0, 270.0]).unwrap();
    write_bytes(&grid, 4, 4, false, Compression::None, false)
}

/// `raw` (a file's bytes) converted to the PCA `repr` by the library's converter.
fn pca_file(raw: &[u8], repr: &str, mips: bool) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let (src, dst) = (dir.path().join("raw.abtf"), dir.path().join("pca.abtf"));
    std::fs::write(&src, raw).unwrap();
    let opts = abtf_core::convert::ConvertOptions {
        mips: Some(mips),
        ..Default::default()
    };
    let r = abtf_core::pca::Representation::parse(repr).unwrap();
    abtf_core::convert::convert(&MaterialFile::open(&src).unwrap(), &dst, r, &opts).unwrap();
    std::fs::read(&dst).unwrap()
}

/// A PCA and a Catmull-Rom file open, and every node turns into finite, non-negative values; the
/// lookup names nodes, which for a PCA are not stored slices.
#[test]
fn pca_and_catmull_rom_corpus_files_open_and_give_every_node() {
    for name in [
        "valid-catmull-rom-4x4.abtf",
        "valid-pca8-f16.abtf",
        "valid-pca4-u8-mips.abtf",
        "pca-huge-decode-scale.abtf",
    ] {
        let b = std::fs::read(corpus_dir().join(name)).unwrap();
        let f = open(&b).unwrap();
        let pca = f.pca().map(|p| p.slice_count());
        match name {
            "valid-catmull-rom-4x4.abtf" => assert_eq!((pca, f.slice_count()), (None, 17)),
            "valid-pca4-u8-mips.abtf" => assert_eq!((pca, f.mip_count()), (Some(2), 3)),
            _ => assert_eq!((pca, f.slice_count()), (Some(4), 4)),
        }
        let source = NodeSource::new(&f).unwrap();
        assert_eq!(source.node_count(), 17);
        for node in 0..17 {
            let img = source.node(node).unwrap();
            assert!(img
                .texels
                .iter()
                .all(|t| t.iter().all(|c| c.is_finite() && *c >= 0.0)));
        }
        match source.node(17) {
            Err(Error::InvalidArgument(m)) => assert!(m.contains("node 17 is out of range"), "{m}"),
            other => panic!("{other:?}"),
        }
        let m = Material::from(f);
        let t = 45f32.to_radians();
        let taps = m
            .lookup(
                [t.sin() * 0.6, t.sin() * 0.8, t.cos()],
                Interpolation::Bilinear,
            )
            .unwrap();
        assert_eq!(taps.count, 4);
        assert!(taps.iter().all(|(n, _)| n < 17));
        let wide = m.grid().lookup_wide([0.3, 0.4, 0.8]).unwrap();
        assert_eq!((wide.rows, wide.cols), (4, 4), "{name}");
        let rgb = m
            .evaluate(
                0.3,
                0.6,
                [0.3, 0.4, 0.8],
                [0.0, 0.0, 1.0],
                Interpolation::CatmullRom,
            )
            .unwrap();
        assert!(rgb.iter().all(|c| c.is_finite() && *c >= 0.0), "{rgb:?}");
    }
}

/// Found by the fuzzer (resealed input): an RGBA16F file whose layer 1 mip 0 holds a NaN binary16
/// texel. The file passes every check at open (texel values are not scanned); `evaluate` returned NaN
/// for lights that tap layer 1 until non-finite halves were made finite at decode.
#[test]
fn evaluate_stays_finite_on_a_file_with_a_nan_half_texel() {
    let b = std::fs::read(corpus_dir().join("fuzz-rgba16f-nan-texel.abtf")).unwrap();
    let m = Material::from(open(&b).unwrap());
    for light in AWKWARD_DIRECTIONS {
        for mode in [
            Interpolation::Nearest,
            Interpolation::Bilinear,
            Interpolation::CatmullRom,
        ] {
            for k in 0..84 {
                let (u, v) = match k {
                    81 => (0.5, 0.5),
                    82 => (0.0, 1.0),
                    83 => (-3.25, 1e7),
                    _ => ((k % 9) as f32 / 8.0, (k / 9) as f32 / 8.0),
                };
                let rgb = m.evaluate(u, v, light, [0.1, -0.2, 1.0], mode).unwrap();
                assert!(
                    rgb.iter().all(|c| c.is_finite()),
                    "({u}, {v}) {light:?} {mode:?}: {rgb:?}"
                );
            }
        }
    }
}
