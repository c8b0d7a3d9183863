//! The standalone Vulkan uploader on a real driver (lavapipe on CI), with the validation layer on:
//! any validation message — including an object leaked when the device is destroyed — fails the test.
//! Readbacks are compared byte for byte with what `abtf_read_layer` decodes.

use abtf::vulkan::{
    readback, upload_format, Gpu, GpuErrorKind, StandaloneOptions, TargetArrays, TargetDesc,
    Upload, UploadOptions, UploadPhase, ValidationLog,
};
use abtf_core::{
    AngleGrid, BlockFormat, BlockQuality, Compression, LinearImage, Material, TexelFormat,
    WriteOptions,
};
use ash::vk;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn validated(opts: StandaloneOptions) -> (Arc<Gpu>, Arc<ValidationLog>) {
    let gpu = Gpu::standalone(&StandaloneOptions {
        validation: true,
        ..opts
    })
    .expect(
        "a Vulkan device with the validation layer (mesa-vulkan-drivers, vulkan-validationlayers)",
    );
    let log = gpu.validation_log();
    (gpu, log)
}

/// Call after every Vulkan object (and the Gpu) is dropped: leaks show up when the device is destroyed.
fn assert_clean(log: &ValidationLog) {
    let m = log.messages();
    assert!(m.is_empty(), "validation messages:\n{}", m.join("\n"));
}

/// A material of `w × h` texels on a θ × φ grid whose every texel differs (by x, y and layer).
fn write(
    dir: &Path,
    name: &str,
    size: (u32, u32),
    grid: (u32, u32),
    texel_format: TexelFormat,
    mips: bool,
    compression: Compression,
) -> Arc<Material> {
    let opts = WriteOptions {
        texel_format,
        mips,
        compression,
        ..WriteOptions::default()
    };
    write_with(dir, name, size, grid, opts)
}

/// [`write`] with any options (block files: `opts.block`).
fn write_with(
    dir: &Path,
    name: &str,
    (w, h): (u32, u32),
    (nt, np): (u32, u32),
    opts: WriteOptions,
) -> Arc<Material> {
    let grid = AngleGrid::uniform(nt, np).unwrap();
    let decoded = opts.block.map_or(opts.texel_format, BlockFormat::decoded);
    let scale = if decoded == TexelFormat::Rgba16Float {
        4.0
    } else {
        1.0
    };
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for y in 0..h {
                for x in 0..w {
                    let f = |k: u32| {
                        let v = (x * 31 + y * 17 + l * 7 + k * 13) % 97;
                        v as f32 / 96.0 * scale
                    };
                    img.texels[(y * w + x) as usize] = [f(0), f(1), f(2), f(3) / scale];
                }
            }
            img
        })
        .collect();
    let path = dir.join(name);
    abtf_core::write_material(&path, grid, &layers, opts).unwrap();
    Arc::new(Material::open(&path).unwrap())
}

/// Uploads and checks every (layer, mip) against the file; returns the upload's final progress.
fn upload_and_compare(
    gpu: &Arc<Gpu>,
    m: &Arc<Material>,
    max_layers_per_array: u32,
    opts: &UploadOptions,
) {
    let desc = TargetDesc::for_material(m, gpu, max_layers_per_array).unwrap();
    let targets = TargetArrays::create(gpu, desc).unwrap();
    let up = Upload::standalone(m.clone(), targets.clone(), opts).unwrap();
    let p = up.wait();
    assert_eq!(p.phase, UploadPhase::Done, "{p:?}");
    assert_eq!(p.bytes_done, p.total_bytes);
    assert_eq!(p.fraction(), 1.0);
    drop(up);
    let bpt = m.texel_format().bytes_per_texel() as u32;
    let got = readback::read_targets(&targets, bpt).unwrap();
    // Block arrays hold the file's blocks as stored; others its (decoded) texels.
    let blocks = abtf::vulkan::is_block_compressed(desc.format);
    for layer in 0..m.slice_count() {
        for mip in 0..m.mip_count() {
            let want = if blocks {
                m.read_stored_vec(layer, mip).unwrap()
            } else {
                m.read_layer_vec(layer, mip).unwrap()
            };
            let i = (layer * m.mip_count() + mip) as usize;
            assert!(
                got[i] == want,
                "{:?} (blocks {blocks}) layer {layer} mip {mip} differs from the file",
                m.texel_format()
            );
        }
    }
}

#[test]
fn block_files_upload_their_blocks_bit_exact_whole_and_in_bands_of_block_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (gpu, log) = validated(StandaloneOptions::default());
    assert!(gpu.caps().texture_compression_bc, "lavapipe samples BC");
    for b in BlockFormat::ALL {
        // Odd, non-square: mips 37×22 (10 × 6 blocks, the last column and row padded), 18×11, 9×5,
        // 4×2, 2×1, 1×1 (one block each from 4×2 on).
        let opts = WriteOptions {
            block: Some(b),
            block_quality: BlockQuality::Fast,
            mips: true,
            compression: Compression::Lz4,
            ..WriteOptions::default()
        };
        let m = write_with(
            dir.path(),
            &format!("{}.abtf", b.name()),
            (37, 22),
            (2, 3),
            opts,
        );
        let desc = TargetDesc::for_material(&m, &gpu, 0).unwrap();
        assert_eq!(desc.format, abtf::vulkan::block_vk_format(b));
        upload_and_compare(&gpu, &m, 0, &UploadOptions::default());
        // 10 blocks × 16 B = 160 B a block row, 960 B mip 0: slots of 320 B take two block rows, so
        // mip 0 goes in three bands, the last row of blocks cut at texel row 22.
        let opts = UploadOptions {
            staging_bytes: 4 * 320,
            slots: 4,
            workers: 2,
        };
        upload_and_compare(&gpu, &m, 0, &opts);
        // Two arrays (4 + 3 layers).
        upload_and_compare(&gpu, &m, 4, &UploadOptions::default());
    }
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn every_texel_format_and_mip_chain_reads_back_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let (gpu, log) = validated(StandaloneOptions::default());
    for format in TexelFormat::ALL {
        for mips in [false, true] {
            for compression in [Compression::None, Compression::Lz4, Compression::Zstd] {
                let name = format!("{format:?}-{mips}-{compression:?}.abtf");
                // Odd, non-square: mips 37×20, 18×10, 9×5, 4×2, 2×1, 1×1.
                let m = write(
                    dir.path(),
                    &name,
                    (37, 20),
                    (2, 3),
                    format,
                    mips,
                    compression,
                );
                assert_eq!(m.mip_count(), if mips { 6 } else { 1 });
                upload_and_compare(&gpu, &m, 0, &UploadOptions::default());
            }
        }
    }
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn a_staging_ring_smaller_than_a_layer_streams_it_in_bands() {
    let dir = tempfile::tempdir().unwrap();
    let (gpu, log) = validated(StandaloneOptions::default());
    let m = write(
        dir.path(),
        "bands.abtf",
        (64, 48),
        (2, 4),
        TexelFormat::Rgba16Float,
        true,
        Compression::Lz4,
    );
    // A layer is 64 × 48 × 8 = 24 KiB; four slots of 2 KiB hold four rows each.
    let opts = UploadOptions {
        staging_bytes: 8 << 10,
        slots: 4,
        workers: 2,
    };
    upload_and_compare(&gpu, &m, 0, &opts);
    // One slot, one worker: no overlap at all, still correct.
    let opts = UploadOptions {
        staging_bytes: 4 << 10,
        slots: 1,
        workers: 1,
    };
    upload_and_compare(&gpu, &m, 0, &opts);
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn layers_beyond_the_array_limit_are_split_over_several_arrays() {
    let dir = tempfile::tempdir().unwrap();
    // The device's real limit is 2048; this one reports 4.
    let (gpu, log) = validated(StandaloneOptions {
        max_array_layers: Some(4),
        ..StandaloneOptions::default()
    });
    assert_eq!(gpu.caps().max_array_layers, 4);
    // 3 × 3 grid + pole = 10 layers: arrays of 4, 4 and 2.
    let m = write(
        dir.path(),
        "split.abtf",
        (16, 8),
        (3, 3),
        TexelFormat::Rgba8Srgb,
        true,
        Compression::None,
    );
    let desc = TargetDesc::for_material(&m, &gpu, 0).unwrap();
    assert_eq!(
        (desc.split.array_count, desc.split.layers_per_array),
        (3, 4)
    );
    assert_eq!(desc.split.locate(9).unwrap(), (2, 1));
    upload_and_compare(&gpu, &m, 0, &UploadOptions::default());
    // Asking for more layers per array than the device allows is clamped to the device's limit.
    let desc = TargetDesc::for_material(&m, &gpu, 100).unwrap();
    assert_eq!(desc.split.layers_per_array, 4);
    // Creating arrays larger than the limit directly is refused before Vulkan sees them.
    let mut big = desc;
    big.split = abtf_core::array_split::ArraySplit::new(10, 10).unwrap();
    let e = TargetArrays::create(&gpu, big).unwrap_err();
    assert_eq!(e.kind, GpuErrorKind::InvalidArgument);
    assert!(e.message.contains("maxImageArrayLayers 4"), "{}", e.message);
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn an_upload_cancelled_midway_then_closed_leaks_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (gpu, log) = validated(StandaloneOptions::default());
    // 49 layers of 256 × 256 RGBA16F with mips (~683 KiB each): ~33 MiB through 4 × 64 KiB slots.
    let m = write(
        dir.path(),
        "cancel.abtf",
        (256, 256),
        (6, 8),
        TexelFormat::Rgba16Float,
        true,
        Compression::Lz4,
    );
    let desc = TargetDesc::for_material(&m, &gpu, 0).unwrap();
    let targets = TargetArrays::create(&gpu, desc).unwrap();
    let opts = UploadOptions {
        staging_bytes: 256 << 10,
        slots: 4,
        workers: 1,
    };
    let up = Upload::standalone(m.clone(), targets.clone(), &opts).unwrap();
    let start = Instant::now();
    loop {
        let p = up.progress();
        assert_eq!(
            p.phase,
            UploadPhase::Running,
            "finished before it could be cancelled"
        );
        if p.bytes_done > 0 {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(1));
    }
    up.cancel();
    let p = up.wait();
    assert_eq!(p.phase, UploadPhase::Cancelled);
    assert!(p.bytes_done < p.total_bytes, "{p:?}");
    assert!(p.error.is_none());
    // Close the material first (the job keeps its own reference), then the job, images and device.
    drop(m);
    drop(up);
    drop(targets);
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn an_array_larger_than_device_memory_is_a_gpu_error_and_leaks_nothing() {
    let (gpu, log) = validated(StandaloneOptions::default());
    // 4096² RGBA16F is 128 MiB per layer: 24 layers are 3 GiB, more than lavapipe's 2 GiB heap.
    let desc = TargetDesc {
        width: 4096,
        height: 4096,
        mip_count: 1,
        format: vk::Format::R16G16B16A16_SFLOAT,
        split: abtf_core::array_split::ArraySplit::new(24, 0).unwrap(),
    };
    let e = TargetArrays::create(&gpu, desc).unwrap_err();
    assert_eq!(e.kind, GpuErrorKind::Gpu, "{e:?}");
    assert!(
        e.message.contains("VK_ERROR_OUT_OF_DEVICE_MEMORY") && e.message.contains("array image 0"),
        "{}",
        e.message
    );
    // Two arrays of 1.5 GiB: each fits the heap, both do not. Whether the driver refuses the second
    // (then the first is destroyed again) or, like lavapipe, over-commits host memory, nothing leaks.
    let desc = TargetDesc {
        split: abtf_core::array_split::ArraySplit::new(24, 12).unwrap(),
        ..desc
    };
    match TargetArrays::create(&gpu, desc) {
        Ok(t) => assert_eq!(t.images().len(), 2),
        Err(e) => {
            assert_eq!(e.kind, GpuErrorKind::Gpu, "{e:?}");
            eprintln!("second array refused: {e}");
        }
    }
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn a_device_without_bc_support_is_never_handed_bc_data() {
    let dir = tempfile::tempdir().unwrap();
    let (gpu, log) = validated(StandaloneOptions {
        enable_bc: false,
        ..StandaloneOptions::default()
    });
    assert!(!gpu.caps().texture_compression_bc);
    for t in TexelFormat::ALL {
        for b in [None].into_iter().chain(BlockFormat::ALL.map(Some)) {
            let f = upload_format(t, b, gpu.caps());
            assert!(!abtf::vulkan::is_block_compressed(f), "{t:?} {b:?} → {f:?}");
        }
    }
    // A BC array is refused before any Vulkan call (validation would flag it otherwise).
    let desc = TargetDesc {
        width: 16,
        height: 16,
        mip_count: 1,
        format: vk::Format::BC7_UNORM_BLOCK,
        split: abtf_core::array_split::ArraySplit::new(2, 0).unwrap(),
    };
    let e = TargetArrays::create(&gpu, desc).unwrap_err();
    assert_eq!(e.kind, GpuErrorKind::Unsupported);
    assert!(e.message.contains("textureCompressionBC"), "{}", e.message);
    // Uploads still work, uncompressed.
    let m = write(
        dir.path(),
        "nobc.abtf",
        (8, 8),
        (1, 2),
        TexelFormat::Rgba8Unorm,
        false,
        Compression::None,
    );
    upload_and_compare(&gpu, &m, 0, &UploadOptions::default());
    // A BC7 file goes up as its decoded RGBA8 texels.
    let opts = WriteOptions {
        block: Some(BlockFormat::Bc7Srgb),
        block_quality: BlockQuality::Fast,
        ..WriteOptions::default()
    };
    let m = write_with(dir.path(), "bc7-nobc.abtf", (12, 8), (1, 2), opts);
    let desc = TargetDesc::for_material(&m, &gpu, 0).unwrap();
    assert_eq!(desc.format, vk::Format::R8G8B8A8_SRGB);
    upload_and_compare(&gpu, &m, 0, &UploadOptions::default());
    drop(gpu);
    assert_clean(&log);

    // The same driver with the feature on reports it.
    let (gpu, log) = validated(StandaloneOptions::default());
    assert!(gpu.caps().texture_compression_bc, "lavapipe supports BC");
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn targets_that_do_not_fit_the_material_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (gpu, log) = validated(StandaloneOptions::default());
    let m = write(
        dir.path(),
        "shape.abtf",
        (8, 4),
        (1, 2),
        TexelFormat::Rgba8Srgb,
        true,
        Compression::None,
    );
    let good = TargetDesc::for_material(&m, &gpu, 0).unwrap();
    for (bad, what) in [
        (TargetDesc { width: 9, ..good }, "9×4"),
        (
            TargetDesc {
                mip_count: 1,
                ..good
            },
            "1 mips",
        ),
        (
            TargetDesc {
                format: vk::Format::R16G16B16A16_SFLOAT,
                ..good
            },
            "R16G16B16A16_SFLOAT",
        ),
    ] {
        let t = TargetArrays::create(&gpu, bad).unwrap();
        let e = Upload::standalone(m.clone(), t, &UploadOptions::default()).unwrap_err();
        assert_eq!(e.kind, GpuErrorKind::InvalidArgument);
        assert!(e.message.contains(what), "{}", e.message);
    }
    // A staging cap too small for one row of mip 0 (8 texels × 4 bytes = 32 bytes) over 4 slots.
    let t = TargetArrays::create(&gpu, good).unwrap();
    let opts = UploadOptions {
        staging_bytes: 64,
        ..UploadOptions::default()
    };
    let e = Upload::standalone(m.clone(), t, &opts).unwrap_err();
    assert_eq!(e.kind, GpuErrorKind::InvalidArgument);
    assert!(e.message.contains("one row"), "{}", e.message);
    drop(gpu);
    assert_clean(&log);
}

#[test]
fn a_scene_subset_uploads_only_its_layers_compacted_in_remap_order() {
    use abtf_core::{Interpolation, LayerPlan, Scene, SceneLight};
    let dir = tempfile::tempdir().unwrap();
    // Split at 4 layers per array too, so the compacted slices cross arrays.
    let (gpu, log) = validated(StandaloneOptions {
        max_array_layers: Some(4),
        ..StandaloneOptions::default()
    });
    let m = write(
        dir.path(),
        "subset.abtf",
        (12, 8),
        (6, 8),
        TexelFormat::Rgba16Float,
        true,
        Compression::Zstd,
    );
    let scene = Scene {
        lights: vec![SceneLight::Key {
            theta_deg: 40.0,
            phi_deg: 100.0,
            cone_deg: 4.0,
        }],
        interpolation: Interpolation::CatmullRom,
        ..Scene::default()
    };
    let plan = LayerPlan::for_material(&m, &scene).unwrap();
    let subset = &plan.subset;
    assert!(
        subset.len() > 4 && subset.len() < m.slice_count() as usize / 2,
        "{subset:?}"
    );
    let desc = TargetDesc::for_subset(&m, &gpu, subset.len() as u32, 0).unwrap();
    assert_eq!(desc.split.layer_count, subset.len() as u32);
    let targets = TargetArrays::create(&gpu, desc).unwrap();
    let up = Upload::standalone_subset(
        m.clone(),
        targets.clone(),
        subset,
        &UploadOptions::default(),
    )
    .unwrap();
    let p = up.wait();
    assert_eq!(p.phase, UploadPhase::Done, "{p:?}");
    let per_layer: u64 = (0..m.mip_count())
        .map(|mip| m.entry(0, mip).unwrap().decoded_len)
        .sum();
    assert_eq!(p.total_bytes, subset.len() as u64 * per_layer);
    assert_eq!(p.total_bytes, plan.bytes);
    drop(up);
    let got = readback::read_targets(&targets, 8).unwrap();
    for (slice, &layer) in subset.layers().iter().enumerate() {
        assert_eq!(subset.remap()[layer as usize], slice as i32);
        for mip in 0..m.mip_count() {
            let want = m.read_layer_vec(layer, mip).unwrap();
            let i = slice * m.mip_count() as usize + mip as usize;
            assert!(got[i] == want, "slice {slice} (layer {layer}) mip {mip}");
        }
    }
    // Arrays shaped for the whole file do not take a subset.
    let full = TargetArrays::create(&gpu, TargetDesc::for_material(&m, &gpu, 0).unwrap()).unwrap();
    let e =
        Upload::standalone_subset(m.clone(), full, subset, &UploadOptions::default()).unwrap_err();
    assert_eq!(e.kind, GpuErrorKind::InvalidArgument);
    assert!(e.message.contains("split covers"), "{}", e.message);
    drop(targets);
    drop(gpu);
    assert_clean(&log);
}
