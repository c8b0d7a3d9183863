//! Unity's side of the GPU path, played by the stand-in (src/lib.rs) against the real libabtf.so:
//! plugin load, device events, render events inside frames, Unity's safe frame number, texture arrays
//! Unity owns. The validation layer is on; any message (including objects the plugin leaked on Unity's
//! device, reported when the stand-in destroys it) fails the test.

use abtf::ffi::{
    AbtfArraySplit, AbtfGpuCaps, AbtfInfo, AbtfRenderPath, AbtfStatus, AbtfUpload, AbtfUploadDesc,
    AbtfUploadState,
};
use abtf::unity::interfaces::*;
use abtf::unity::vulkan_interface::RENDER_PASS_ENSURE_OUTSIDE;
use abtf_core::{AngleGrid, Compression, LinearImage, TexelFormat, WriteOptions};
use abtf_unity_standin::plugin::Plugin;
use abtf_unity_standin::{c_path, cdylib_path, serial, Unity, EVENT_ID_BASE};
use ash::vk;
use std::ffi::c_void;
use std::path::Path;
use std::ptr::{null, null_mut};

fn write(
    dir: &Path,
    size: (u32, u32),
    grid: (u32, u32),
    format: TexelFormat,
) -> std::path::PathBuf {
    write_with(dir, "m.abtf", size, grid, None, format)
}

/// [`write`] with a block format (`block`) or texels of `format`.
fn write_with(
    dir: &Path,
    name: &str,
    (w, h): (u32, u32),
    (nt, np): (u32, u32),
    block: Option<abtf_core::BlockFormat>,
    format: TexelFormat,
) -> std::path::PathBuf {
    let grid = AngleGrid::uniform(nt, np).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(w, h, [0.0; 4]);
            for (i, t) in img.texels.iter_mut().enumerate() {
                let v = ((i as u32 * 29 + l * 11) % 101) as f32 / 100.0;
                *t = [v, 1.0 - v, (v * 3.0) % 1.0, 1.0];
            }
            img
        })
        .collect();
    let path = dir.join(name);
    let opts = WriteOptions {
        texel_format: format,
        block,
        block_quality: abtf_core::BlockQuality::Fast,
        mips: true,
        compression: Compression::Lz4,
        ..WriteOptions::default()
    };
    abtf_core::write_material(&path, grid, &layers, opts).unwrap();
    path
}

fn assert_clean(unity: Unity) {
    let log = unity.log.clone();
    drop(unity);
    let m = log.messages();
    assert!(m.is_empty(), "validation messages:\n{}", m.join("\n"));
}

/// Issues the plugin's render event for `job` in frames until it leaves RUNNING (at most `max`).
fn run_frames(unity: &Unity, p: &Plugin, job: *mut AbtfUpload, max: u32) -> (u32, AbtfUploadState) {
    // SAFETY: the plugin's exported functions.
    let (func, id) = unsafe {
        (
            (p.abtf_get_render_event_func)().unwrap(),
            (p.abtf_render_event_id)(),
        )
    };
    for n in 1..=max {
        // SAFETY: the render-event function called inside a frame, as Unity does for
        // CommandBuffer.IssuePluginEventAndData(func, id, job).
        unity.frame(|| unsafe { func(id, job.cast()) });
        // SAFETY: the job is live.
        let (_, state, _) = unsafe { p.progress(job) };
        if state != AbtfUploadState::Running {
            return (n, state);
        }
    }
    (max, AbtfUploadState::Running)
}

#[test]
fn unity_on_vulkan_uploads_into_its_own_texture_arrays() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let path = c_path(&write(dir.path(), (24, 16), (3, 3), TexelFormat::Rgba8Srgb));
    let unity = Unity::start(RENDERER_VULKAN);
    let p = Plugin::load(&cdylib_path());
    // SAFETY (whole block): the plugin's C ABI with valid pointers, as the C# package calls it.
    unsafe {
        (p.UnityPluginLoad)(unity.interfaces());
        assert!(unity.has_device_callback());
        assert_eq!((p.abtf_render_path)(), AbtfRenderPath::Vulkan);
        assert_eq!((p.abtf_render_event_id)(), EVENT_ID_BASE);
        let cfg = unity
            .event_config(EVENT_ID_BASE)
            .expect("ConfigureEvent was called");
        assert_eq!(cfg.render_pass_precondition, RENDER_PASS_ENSURE_OUTSIDE);
        let mut caps = AbtfGpuCaps::default();
        assert_eq!((p.abtf_gpu_caps)(&mut caps), AbtfStatus::Ok);
        assert!(caps.max_array_layers >= 2048, "{caps:?}");

        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut info = AbtfInfo::default();
        assert_eq!((p.abtf_get_info)(m, &mut info), AbtfStatus::Ok);
        assert_eq!((info.layer_count, info.mip_count), (10, 5));
        // C# splits at 4 layers per array (as if SystemInfo.maxTextureArraySlices were 4).
        let mut split = AbtfArraySplit::default();
        assert_eq!((p.abtf_array_split)(m, 4, &mut split), AbtfStatus::Ok);
        assert_eq!(
            (
                split.array_count,
                split.layers_per_array,
                split.last_array_layers
            ),
            (3, 4, 2)
        );
        let textures = arrays_for(&unity, &split, (24, 16), 5, vk::Format::R8G8B8A8_SRGB);
        let desc = AbtfUploadDesc {
            textures: textures.as_ptr(),
            texture_count: textures.len() as u32,
            layers_per_array: 4,
            staging_bytes: 4096, // 4 slots of 1 KiB: many frames, bands for mip 0 (1.5 KiB)
            staging_slots: 4,
            worker_threads: 2,
        };
        let mut job = null_mut();
        let st = (p.abtf_upload_begin)(m, &desc, &mut job);
        assert_eq!(st, AbtfStatus::Ok, "{}", p.last_error());
        // The material may be closed while the job runs: the job keeps it.
        (p.abtf_close)(m);
        let (frames, state) = run_frames(&unity, &p, job, 10_000);
        assert_eq!(
            state,
            AbtfUploadState::Done,
            "after {frames} frames: {}",
            p.last_error()
        );
        assert!(
            frames > 3,
            "staging this small takes many frames, took {frames}"
        );
        let (fraction, _, st) = p.progress(job);
        assert_eq!((fraction, st), (1.0, AbtfStatus::Ok));
        (p.abtf_upload_free)(job);
        // Unity tracks the layout the plugin asked for.
        assert_eq!(
            unity.tracked_layout(textures[0]),
            vk::ImageLayout::TRANSFER_DST_OPTIMAL
        );

        // Every layer and mip, at the location abtf_layer_location gives, is what abtf_read_layer says.
        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let arrays: Vec<_> = textures.iter().map(|&t| unity.read_texture(t, 4)).collect();
        for layer in 0..info.layer_count {
            let (mut a, mut s) = (0, 0);
            assert_eq!(
                (p.abtf_layer_location)(m, layer, 4, &mut a, &mut s),
                AbtfStatus::Ok
            );
            assert_eq!((a, s), (layer / 4, layer % 4));
            for mip in 0..info.mip_count {
                let got = &arrays[a as usize][(s * info.mip_count + mip) as usize];
                let mut want = vec![0u8; got.len()];
                let st = (p.abtf_read_layer)(m, layer, mip, want.as_mut_ptr().cast(), want.len());
                assert_eq!(st, AbtfStatus::Ok);
                assert!(got == &want, "layer {layer} mip {mip} differs");
            }
        }
        (p.abtf_close)(m);
        (p.UnityPluginUnload)();
        assert!(!unity.has_device_callback());
    }
    assert_clean(unity);
}

#[test]
fn an_upload_cancelled_midway_then_freed_and_closed_leaks_nothing_on_unitys_device() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let path = c_path(&write(
        dir.path(),
        (64, 64),
        (4, 6),
        TexelFormat::Rgba16Float,
    ));
    let unity = Unity::start(RENDERER_VULKAN);
    let p = Plugin::load(&cdylib_path());
    // SAFETY (whole block): the plugin's C ABI with valid pointers.
    unsafe {
        (p.UnityPluginLoad)(unity.interfaces());
        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let tex = unity.create_texture_array((64, 64), 25, 7, vk::Format::R16G16B16A16_SFLOAT);
        let desc = AbtfUploadDesc {
            textures: &tex,
            texture_count: 1,
            layers_per_array: 0,
            staging_bytes: 16 << 10,
            staging_slots: 2,
            worker_threads: 1,
        };
        let mut job = null_mut();
        assert_eq!(
            (p.abtf_upload_begin)(m, &desc, &mut job),
            AbtfStatus::Ok,
            "{}",
            p.last_error()
        );
        let (func, id) = (
            (p.abtf_get_render_event_func)().unwrap(),
            (p.abtf_render_event_id)(),
        );
        // Run until something has landed, then cancel with copies still in flight.
        for _ in 0..10_000 {
            unity.frame(|| func(id, job.cast()));
            if p.progress(job).0 > 0.0 {
                break;
            }
        }
        unity.frame(|| func(id, job.cast()));
        let (f, state, _) = p.progress(job);
        assert!(
            f > 0.0 && f < 1.0 && state == AbtfUploadState::Running,
            "{f} {state:?}"
        );
        assert_eq!((p.abtf_upload_cancel)(job), AbtfStatus::Ok);
        // Free it and close the material while Unity's frames still read its staging memory.
        (p.abtf_upload_free)(job);
        (p.abtf_close)(m);
        // An event for the freed job does nothing; the next frames retire its staging memory.
        for _ in 0..4 {
            unity.frame(|| func(id, job.cast()));
        }
        // A second job, left running, is ended by the device's Shutdown event.
        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut job2 = null_mut();
        assert_eq!((p.abtf_upload_begin)(m, &desc, &mut job2), AbtfStatus::Ok);
        (p.abtf_close)(m);
        unity.frame(|| func(id, job2.cast()));
        unity.device_event(DEVICE_EVENT_SHUTDOWN);
        assert_eq!((p.abtf_render_path)(), AbtfRenderPath::Cpu);
        let (_, state, st) = p.progress(job2);
        assert!(
            matches!(state, AbtfUploadState::Failed | AbtfUploadState::Cancelled),
            "{state:?}"
        );
        if state == AbtfUploadState::Failed {
            assert_eq!(st, AbtfStatus::Gpu);
            assert!(p.last_error().contains("shut down"), "{}", p.last_error());
        }
        (p.abtf_upload_free)(job2);
        (p.UnityPluginUnload)();
    }
    assert_clean(unity);
}

#[test]
fn other_renderers_take_the_cpu_path() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let path = c_path(&write(dir.path(), (8, 8), (1, 2), TexelFormat::Rgba8Unorm));
    let unity = Unity::start(RENDERER_D3D11);
    let p = Plugin::load(&cdylib_path());
    // SAFETY (whole block): the plugin's C ABI with valid pointers.
    unsafe {
        (p.UnityPluginLoad)(unity.interfaces());
        assert_eq!((p.abtf_render_path)(), AbtfRenderPath::Cpu);
        let mut caps = AbtfGpuCaps::default();
        assert_eq!((p.abtf_gpu_caps)(&mut caps), AbtfStatus::Unsupported);
        assert!(p.last_error().contains("Direct3D 11"), "{}", p.last_error());
        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let desc = AbtfUploadDesc {
            textures: null(),
            texture_count: 0,
            layers_per_array: 0,
            staging_bytes: 0,
            staging_slots: 0,
            worker_threads: 0,
        };
        let mut job = std::ptr::dangling_mut::<AbtfUpload>();
        assert_eq!(
            (p.abtf_upload_begin)(m, &desc, &mut job),
            AbtfStatus::Unsupported
        );
        assert!(job.is_null());
        assert!(
            p.last_error().contains("abtf_read_layer"),
            "{}",
            p.last_error()
        );
        // The render event is harmless on the CPU path, whatever the data.
        let func = (p.abtf_get_render_event_func)().unwrap();
        unity.frame(|| func(0, 0xdead_beef_usize as *mut c_void));
        (p.abtf_close)(m);
        (p.UnityPluginUnload)();
    }
    assert_clean(unity);
}

#[test]
fn a_scene_subset_uploads_compacted_into_unitys_arrays() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    // 3 × 3 grid + pole = 10 layers; the scene needs 4 of them.
    let path = c_path(&write(dir.path(), (16, 8), (3, 3), TexelFormat::Rgba8Unorm));
    let layers = [1u32, 4, 5, 9];
    let unity = Unity::start(RENDERER_VULKAN);
    let p = Plugin::load(&cdylib_path());
    // SAFETY (whole block): the plugin's C ABI with valid pointers.
    unsafe {
        (p.UnityPluginLoad)(unity.interfaces());
        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut info = AbtfInfo::default();
        assert_eq!((p.abtf_get_info)(m, &mut info), AbtfStatus::Ok);
        // Arrays of 3 layers: the 4 compacted slices span two arrays (3 + 1).
        let textures: Vec<*mut c_void> = [3u32, 1]
            .iter()
            .map(|&n| {
                unity.create_texture_array((16, 8), n, info.mip_count, vk::Format::R8G8B8A8_UNORM)
            })
            .collect();
        let desc = AbtfUploadDesc {
            textures: textures.as_ptr(),
            texture_count: 2,
            layers_per_array: 3,
            staging_bytes: 0,
            staging_slots: 0,
            worker_threads: 1,
        };
        // Bad lists are refused before anything starts.
        let mut job = null_mut();
        for bad in [&[4u32, 1][..], &[1, 1], &[1, 10]] {
            let st =
                (p.abtf_upload_begin_subset)(m, &desc, bad.as_ptr(), bad.len() as u32, &mut job);
            assert_eq!(st, AbtfStatus::InvalidArgument, "{bad:?}");
            assert!(job.is_null());
        }
        let st = (p.abtf_upload_begin_subset)(m, &desc, layers.as_ptr(), 4, &mut job);
        assert_eq!(st, AbtfStatus::Ok, "{}", p.last_error());
        let (frames, state) = run_frames(&unity, &p, job, 10_000);
        assert_eq!(
            state,
            AbtfUploadState::Done,
            "after {frames} frames: {}",
            p.last_error()
        );
        (p.abtf_upload_free)(job);
        let arrays: Vec<_> = textures.iter().map(|&t| unity.read_texture(t, 4)).collect();
        for (i, &layer) in layers.iter().enumerate() {
            let (a, s) = (i / 3, (i % 3) as u32);
            for mip in 0..info.mip_count {
                let got = &arrays[a][(s * info.mip_count + mip) as usize];
                let mut want = vec![0u8; got.len()];
                let st = (p.abtf_read_layer)(m, layer, mip, want.as_mut_ptr().cast(), want.len());
                assert_eq!(st, AbtfStatus::Ok);
                assert!(got == &want, "slice {i} (layer {layer}) mip {mip} differs");
            }
        }
        (p.abtf_close)(m);
        (p.UnityPluginUnload)();
    }
    assert_clean(unity);
}

/// Unity's texture arrays for `split`, as the C# package creates them.
fn arrays_for(
    unity: &Unity,
    split: &AbtfArraySplit,
    size: (u32, u32),
    mips: u32,
    format: vk::Format,
) -> Vec<*mut c_void> {
    (0..split.array_count)
        .map(|a| {
            let layers = if a + 1 == split.array_count {
                split.last_array_layers
            } else {
                split.layers_per_array
            };
            unity.create_texture_array(size, layers, mips, format)
        })
        .collect()
}

/// Uploads all of `path` into `formats`-typed arrays of Unity's, `per` layers an array; returns the
/// final state, the arrays read back (`layer × mips + mip`) and the error.
fn upload_into(
    unity: &Unity,
    p: &Plugin,
    path: &std::ffi::CStr,
    format: vk::Format,
    per: u32,
) -> (AbtfUploadState, Vec<Vec<Vec<u8>>>, String) {
    // SAFETY (whole block): the plugin's C ABI with valid pointers, as the C# package calls it.
    unsafe {
        let mut m = null_mut();
        assert_eq!((p.abtf_open)(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut info = AbtfInfo::default();
        assert_eq!((p.abtf_get_info)(m, &mut info), AbtfStatus::Ok);
        let mut split = AbtfArraySplit::default();
        assert_eq!((p.abtf_array_split)(m, per, &mut split), AbtfStatus::Ok);
        let size = (info.width, info.height);
        let textures = arrays_for(unity, &split, size, info.mip_count, format);
        let desc = AbtfUploadDesc {
            textures: textures.as_ptr(),
            texture_count: textures.len() as u32,
            layers_per_array: per,
            staging_bytes: 2048, // bands of block rows for mip 0
            staging_slots: 4,
            worker_threads: 2,
        };
        let mut job = null_mut();
        let st = (p.abtf_upload_begin)(m, &desc, &mut job);
        assert_eq!(st, AbtfStatus::Ok, "{}", p.last_error());
        (p.abtf_close)(m);
        let (_, state) = run_frames(unity, p, job, 10_000);
        let error = p.last_error();
        (p.abtf_upload_free)(job);
        let arrays = if state == AbtfUploadState::Done {
            textures.iter().map(|&t| unity.read_texture(t, 8)).collect()
        } else {
            Vec::new()
        };
        (state, arrays, error)
    }
}

#[test]
fn block_files_go_into_unitys_bc_arrays_as_their_blocks_and_decoded_where_unity_cannot() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let unity = Unity::start(RENDERER_VULKAN);
    let p = Plugin::load(&cdylib_path());
    // SAFETY: the plugin's load entry point with Unity's interfaces.
    unsafe { (p.UnityPluginLoad)(unity.interfaces()) };
    // 24 × 16 (whole blocks), 3 × 3 + pole = 10 layers over arrays of 4: BC7 sRGB arrays take the blocks.
    let bc7 = write_with(
        dir.path(),
        "bc7.abtf",
        (24, 16),
        (3, 3),
        Some(abtf_core::BlockFormat::Bc7Srgb),
        TexelFormat::Rgba8Srgb,
    );
    let (state, arrays, error) =
        upload_into(&unity, &p, &c_path(&bc7), vk::Format::BC7_SRGB_BLOCK, 4);
    assert_eq!(state, AbtfUploadState::Done, "{error}");
    let file = abtf_core::MaterialFile::open(&bc7).unwrap();
    let mips = file.mip_count();
    for layer in 0..file.slice_count() {
        for mip in 0..mips {
            let got = &arrays[(layer / 4) as usize][((layer % 4) * mips + mip) as usize];
            assert!(
                got == &file.read_stored_vec(layer, mip).unwrap(),
                "BC7 layer {layer} mip {mip} differs from the stored blocks"
            );
        }
    }
    // An RGBA8 array for a BC file Unity could take as BC: refused, naming what it copies.
    let (state, _, error) = upload_into(&unity, &p, &c_path(&bc7), vk::Format::R8G8B8A8_SRGB, 4);
    assert_eq!(state, AbtfUploadState::Failed);
    assert!(error.contains("bc7-srgb blocks"), "{error}");
    // 22 × 14 is no whole number of blocks: Unity has no BC6H texture of it, so the decoded texels go
    // into RGBAHalf arrays, and a BC6H array is refused.
    let bc6h = write_with(
        dir.path(),
        "bc6h.abtf",
        (22, 14),
        (2, 2),
        Some(abtf_core::BlockFormat::Bc6hUfloat),
        TexelFormat::Rgba16Float,
    );
    let path = c_path(&bc6h);
    let (state, arrays, error) = upload_into(&unity, &p, &path, vk::Format::R16G16B16A16_SFLOAT, 8);
    assert_eq!(state, AbtfUploadState::Done, "{error}");
    let file = abtf_core::MaterialFile::open(&bc6h).unwrap();
    let mips = file.mip_count();
    for layer in 0..file.slice_count() {
        for mip in 0..mips {
            let got = &arrays[0][(layer * mips + mip) as usize];
            assert!(
                got == &file.read_layer_vec(layer, mip).unwrap(),
                "BC6H layer {layer} mip {mip} differs from its decoded texels"
            );
        }
    }
    let (state, _, error) = upload_into(&unity, &p, &path, vk::Format::BC6H_UFLOAT_BLOCK, 8);
    assert_eq!(state, AbtfUploadState::Failed);
    assert!(error.contains("Rgba16Float texels"), "{error}");
    // SAFETY: the plugin's unload entry point.
    unsafe { (p.UnityPluginUnload)() };
    assert_clean(unity);
}
