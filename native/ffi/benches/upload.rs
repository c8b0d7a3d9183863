//! Upload throughput of the Vulkan path (standalone device, no validation), printed as a table for
//! docs/gpu.md. Not a timed test: run `cargo bench -p abtf-ffi --features vulkan --bench upload`.
//!
//! In one run, on one device:
//! - memcpy: the material's decoded bytes (already in RAM) copied into a mapped host-visible staging
//!   buffer — the ceiling for anything that stages through host memory;
//! - upload: `Upload::standalone` of an uncompressed and an LZ4 file, end to end (read, decode, stage,
//!   copy, final layout transition);
//! - decode only: every (layer, mip) decoded into RAM on the same number of threads;
//! - GPU copy only: one command buffer copying the whole material from a filled staging buffer;
//! - pipelined total against max(decode, copy);
//! - the same material as BC6H blocks (an eighth of the bytes), uploaded end to end as blocks.

use abtf::vulkan::{
    Gpu, StandaloneOptions, TargetArrays, TargetDesc, Upload, UploadOptions, UploadPhase,
};
use abtf_core::{AngleGrid, Compression, LinearImage, Material, TexelFormat, WriteOptions};
use ash::vk;
use std::sync::Arc;
use std::time::{Duration, Instant};

const RUNS: usize = 3;

fn write(dir: &std::path::Path, name: &str, compression: Compression) -> Arc<Material> {
    write_block(dir, name, compression, None)
}

fn write_block(
    dir: &std::path::Path,
    name: &str,
    compression: Compression,
    block: Option<abtf_core::BlockFormat>,
) -> Arc<Material> {
    let (w, h) = (512u32, 512u32);
    let grid = AngleGrid::uniform(6, 8).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for y in 0..h {
                for x in 0..w {
                    // A smooth field with fine structure, like a measured fabric.
                    let fx = x as f32 / w as f32;
                    let fy = y as f32 / h as f32;
                    let weave = (((x / 3) ^ (y / 3)) & 1) as f32 * 0.05;
                    let lit = 0.2 + 0.6 * (fx * 3.0 + l as f32 * 0.3).sin().abs() * fy;
                    img.texels[(y * w + x) as usize] = [lit + weave, lit * 0.8, lit * 0.6, 1.0];
                }
            }
            img
        })
        .collect();
    let path = dir.join(name);
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        block,
        block_quality: abtf_core::BlockQuality::Fast,
        mips: true,
        compression,
        ..WriteOptions::default()
    };
    abtf_core::write_material(&path, grid, &layers, opts).unwrap();
    Arc::new(Material::open(&path).unwrap())
}

fn best(mut f: impl FnMut() -> Duration) -> Duration {
    (0..RUNS).map(|_| f()).min().unwrap()
}

fn gbps(bytes: u64, d: Duration) -> f64 {
    bytes as f64 / d.as_secs_f64() / 1e9
}

/// A host-visible, coherent buffer of `size` bytes, mapped: (buffer, memory, pointer).
fn staging(gpu: &Gpu, size: u64) -> (vk::Buffer, vk::DeviceMemory, *mut u8) {
    let dev = gpu.device();
    // SAFETY: valid create infos; destroyed by the caller.
    unsafe {
        let buffer = dev
            .create_buffer(
                &vk::BufferCreateInfo::default()
                    .size(size)
                    .usage(vk::BufferUsageFlags::TRANSFER_SRC),
                None,
            )
            .unwrap();
        let reqs = dev.get_buffer_memory_requirements(buffer);
        let props = gpu.memory_properties();
        let want = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        let index = (0..props.memory_type_count)
            .find(|&i| {
                reqs.memory_type_bits & (1 << i) != 0
                    && props.memory_types[i as usize].property_flags.contains(want)
            })
            .unwrap();
        let memory = dev
            .allocate_memory(
                &vk::MemoryAllocateInfo::default()
                    .allocation_size(reqs.size)
                    .memory_type_index(index),
                None,
            )
            .unwrap();
        dev.bind_buffer_memory(buffer, memory, 0).unwrap();
        let ptr = dev
            .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
            .unwrap()
            .cast();
        (buffer, memory, ptr)
    }
}

fn pieces(m: &Material) -> Vec<(u32, u32)> {
    (0..m.slice_count())
        .flat_map(|l| (0..m.mip_count()).map(move |mip| (l, mip)))
        .collect()
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let gpu = Gpu::standalone(&StandaloneOptions::default()).unwrap();
    let raw = write(dir.path(), "raw.abtf", Compression::None);
    let lz4 = write(dir.path(), "lz4.abtf", Compression::Lz4);
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let total: u64 = pieces(&raw)
        .iter()
        .map(|&(_, mip)| raw.layer_len(mip).unwrap() as u64)
        .sum();
    let file_len = |m: &Material| std::fs::metadata(m.source_name()).unwrap().len();
    println!(
        "device: {}; {} cores; material: {}×{} RGBA16F, {} layers × {} mips = {:.1} MiB decoded \
         (LZ4 file {:.1} MiB)",
        gpu.caps().device_name,
        workers,
        raw.width(),
        raw.height(),
        raw.slice_count(),
        raw.mip_count(),
        total as f64 / (1 << 20) as f64,
        file_len(&lz4) as f64 / (1 << 20) as f64,
    );

    // memcpy into mapped staging memory, from decoded data already in RAM.
    let decoded: Vec<Vec<u8>> = pieces(&raw)
        .iter()
        .map(|&(l, mip)| raw.read_layer_vec(l, mip).unwrap())
        .collect();
    let (buffer, memory, ptr) = staging(&gpu, total);
    let memcpy = best(|| {
        let t = Instant::now();
        let mut off = 0usize;
        for d in &decoded {
            // SAFETY: `total` mapped bytes; the pieces add up to `total`.
            unsafe { std::ptr::copy_nonoverlapping(d.as_ptr(), ptr.add(off), d.len()) };
            off += d.len();
        }
        t.elapsed()
    });

    // GPU copy only: the filled staging buffer into the arrays, one command buffer.
    let desc = TargetDesc::for_material(&raw, &gpu, 0).unwrap();
    let targets = TargetArrays::create(&gpu, desc).unwrap();
    let copy = best(|| gpu_copy(&gpu, &targets, &raw, buffer));
    // SAFETY: idle (gpu_copy waits); created above.
    unsafe {
        gpu.device().unmap_memory(memory);
        gpu.device().destroy_buffer(buffer, None);
        gpu.device().free_memory(memory, None);
    }
    drop(decoded);

    println!();
    println!("| measurement | uncompressed | LZ4 |");
    println!("| --- | --- | --- |");
    println!(
        "| memcpy into mapped staging | {:.2} GB/s | (same bytes) |",
        gbps(total, memcpy)
    );
    println!(
        "| GPU copy only (staging → arrays) | {:.2} GB/s | (same) |",
        gbps(total, copy)
    );
    let mut rows = Vec::new();
    for (name, m) in [("uncompressed", &raw), ("LZ4", &lz4)] {
        let decode = best(|| decode_only(m, workers));
        // Into the same arrays as the copy-only measurement (lavapipe's image memory is host memory:
        // fresh arrays would add a page fault per 4 KiB on first write to every run).
        let upload = best(|| {
            let t = Instant::now();
            let up =
                Upload::standalone(m.clone(), targets.clone(), &UploadOptions::default()).unwrap();
            let p = up.wait();
            let d = t.elapsed();
            assert_eq!(p.phase, UploadPhase::Done, "{p:?}");
            d
        });
        rows.push((name, decode, upload));
    }
    let cell = |f: &dyn Fn(Duration, Duration) -> String| {
        rows.iter()
            .map(|&(_, d, u)| f(d, u))
            .collect::<Vec<_>>()
            .join(" | ")
    };
    println!(
        "| decode only ({workers} threads) | {} |",
        cell(&|d, _| format!("{:.2} GB/s ({:.0} ms)", gbps(total, d), ms(d)))
    );
    println!(
        "| upload, end to end | {} |",
        cell(&|_, u| format!("{:.2} GB/s ({:.0} ms)", gbps(total, u), ms(u)))
    );
    println!(
        "| upload ÷ memcpy throughput (target ≥ 0.7) | {} |",
        cell(&|_, u| format!("{:.2}", memcpy.as_secs_f64() / u.as_secs_f64()))
    );
    println!(
        "| total ÷ max(decode, GPU copy) (target ≤ 1.2) | {} |",
        cell(&|d, u| format!("{:.2}", u.as_secs_f64() / d.max(copy).as_secs_f64()))
    );
    // The same material as BC6H blocks: the arrays are BC6H, the pieces are the stored blocks.
    let bc6h = write_block(
        dir.path(),
        "bc6h.abtf",
        Compression::None,
        Some(abtf_core::BlockFormat::Bc6hUfloat),
    );
    let block_bytes: u64 = pieces(&bc6h)
        .iter()
        .map(|&(_, mip)| bc6h.stored_layer_len(mip).unwrap() as u64)
        .sum();
    let desc = TargetDesc::for_material(&bc6h, &gpu, 0).unwrap();
    assert_eq!(desc.format, vk::Format::BC6H_UFLOAT_BLOCK);
    let bc_targets = TargetArrays::create(&gpu, desc).unwrap();
    let bc_upload = best(|| {
        let t = Instant::now();
        let up = Upload::standalone(bc6h.clone(), bc_targets.clone(), &UploadOptions::default())
            .unwrap();
        let p = up.wait();
        let d = t.elapsed();
        assert_eq!(p.phase, UploadPhase::Done, "{p:?}");
        d
    });
    println!(
        "| BC6H blocks ({:.1} MiB), upload end to end | {:.2} GB/s of blocks ({:.0} ms; {:.2}× the uncompressed upload's time) | |",
        block_bytes as f64 / (1 << 20) as f64,
        gbps(block_bytes, bc_upload),
        ms(bc_upload),
        bc_upload.as_secs_f64() / rows[0].2.as_secs_f64()
    );
    println!(
        "\n(best of {RUNS} runs each; GPU copy {:.0} ms, memcpy {:.0} ms)",
        ms(copy),
        ms(memcpy)
    );
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn decode_only(m: &Material, workers: usize) -> Duration {
    let ps = pieces(m);
    let t = Instant::now();
    std::thread::scope(|s| {
        for w in 0..workers {
            let ps = &ps;
            s.spawn(move || {
                let mut buf = vec![0u8; m.layer_len(0).unwrap()];
                for &(l, mip) in ps.iter().skip(w).step_by(workers) {
                    m.read_layer(l, mip, &mut buf).unwrap();
                }
            });
        }
    });
    t.elapsed()
}

fn gpu_copy(gpu: &Gpu, targets: &TargetArrays, m: &Material, buffer: vk::Buffer) -> Duration {
    let dev = gpu.device();
    let mut regions = Vec::new();
    let mut off = 0u64;
    for (l, mip) in pieces(m) {
        let (w, h) = abtf_core::image::mip_size(m.width(), m.height(), mip);
        regions.push(
            vk::BufferImageCopy::default()
                .buffer_offset(off)
                .image_subresource(vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: mip,
                    base_array_layer: l,
                    layer_count: 1,
                })
                .image_extent(vk::Extent3D {
                    width: w,
                    height: h,
                    depth: 1,
                }),
        );
        off += m.layer_len(mip).unwrap() as u64;
    }
    // SAFETY: plain recording and submission on our own device; everything is waited for and freed.
    unsafe {
        let pool = dev
            .create_command_pool(
                &vk::CommandPoolCreateInfo::default().queue_family_index(gpu.queue_family()),
                None,
            )
            .unwrap();
        let cmd = dev
            .allocate_command_buffers(
                &vk::CommandBufferAllocateInfo::default()
                    .command_pool(pool)
                    .command_buffer_count(1),
            )
            .unwrap()[0];
        let fence = dev
            .create_fence(&vk::FenceCreateInfo::default(), None)
            .unwrap();
        dev.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
            .unwrap();
        let b = vk::ImageMemoryBarrier::default()
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(targets.images()[0])
            .subresource_range(vk::ImageSubresourceRange {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                base_mip_level: 0,
                level_count: vk::REMAINING_MIP_LEVELS,
                base_array_layer: 0,
                layer_count: vk::REMAINING_ARRAY_LAYERS,
            });
        dev.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TOP_OF_PIPE,
            vk::PipelineStageFlags::TRANSFER,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &[b],
        );
        dev.cmd_copy_buffer_to_image(
            cmd,
            buffer,
            targets.images()[0],
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &regions,
        );
        dev.end_command_buffer(cmd).unwrap();
        let cmds = [cmd];
        let t = Instant::now();
        dev.queue_submit(
            dev_queue(gpu),
            &[vk::SubmitInfo::default().command_buffers(&cmds)],
            fence,
        )
        .unwrap();
        dev.wait_for_fences(&[fence], true, u64::MAX).unwrap();
        let d = t.elapsed();
        dev.destroy_fence(fence, None);
        dev.destroy_command_pool(pool, None);
        d
    }
}

fn dev_queue(gpu: &Gpu) -> vk::Queue {
    // SAFETY: family and index 0 exist; no upload is running while the benchmark submits.
    unsafe { gpu.device().get_device_queue(gpu.queue_family(), 0) }
}
