//! The C ABI end to end on small files written here.

use super::boundary::tests::last_error;
use super::*;
use abtf_core::limits::Limits;
use abtf_core::lookup::Interpolation;
use abtf_core::reader::MaterialFile;
use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

#[test]
fn null_arguments_are_refused_naming_the_argument() {
    unsafe {
        // Any non-NULL value: a failed open must overwrite it with NULL.
        let mut m = std::ptr::NonNull::<AbtfMaterial>::dangling().as_ptr();
        assert_eq!(abtf_open(null(), &mut m), AbtfStatus::NullArgument);
        assert!(m.is_null(), "out_material is NULL after a failure");
        assert!(
            last_error().contains("path_utf8 is NULL"),
            "{}",
            last_error()
        );
        assert_eq!(
            abtf_open(c"x".as_ptr(), null_mut()),
            AbtfStatus::NullArgument
        );
        assert!(last_error().contains("out_material"));
        assert_eq!(abtf_default_limits(null_mut()), AbtfStatus::NullArgument);
        assert!(last_error().contains("out_limits"));

        let mut info = AbtfInfo {
            width: 7,
            ..Default::default()
        };
        assert_eq!(abtf_get_info(null(), &mut info), AbtfStatus::NullArgument);
        assert_eq!(info, AbtfInfo::default(), "out_info is zeroed on failure");
        assert!(last_error().contains("material is NULL"));

        let mut rgb = [9.0f32; 3];
        let light = [0.0f32, 0.0, 1.0];
        let st = abtf_evaluate(
            null(),
            0.5,
            0.5,
            light.as_ptr(),
            null(),
            1,
            rgb.as_mut_ptr(),
        );
        assert_eq!(st, AbtfStatus::NullArgument);
        assert_eq!(rgb, [0.0; 3]);

        let mut lookup = AbtfLookup::default();
        let st = abtf_lookup(null(), light.as_ptr(), 1, &mut lookup);
        assert_eq!(st, AbtfStatus::NullArgument);
        let mut n = 0usize;
        assert_eq!(abtf_layer_size(null(), 0, &mut n), AbtfStatus::NullArgument);
        let mut byte = 0u8;
        let st = abtf_read_layer(null(), 0, 0, (&mut byte as *mut u8).cast(), 1);
        assert_eq!(st, AbtfStatus::NullArgument);
        assert_eq!(
            abtf_read_layer(null(), 0, 0, null_mut(), 0),
            AbtfStatus::NullArgument
        );
        assert!(last_error().contains("dst is NULL"));
        abtf_close(null_mut());
    }
}

#[test]
fn paths_that_are_not_utf8_are_invalid_arguments() {
    let mut m = null_mut();
    let st = unsafe { abtf_open(c"\xff\xfe.abtf".as_ptr(), &mut m) };
    assert_eq!(st, AbtfStatus::InvalidArgument);
    assert!(last_error().contains("not valid UTF-8"));
}

#[test]
fn a_missing_file_is_an_io_error() {
    let mut m = null_mut();
    let st = unsafe { abtf_open(c"/nonexistent/abtf/missing.abtf".as_ptr(), &mut m) };
    assert_eq!(st, AbtfStatus::Io);
    assert!(m.is_null());
    assert!(last_error().contains("missing.abtf"));
}

#[test]
fn unknown_interpolation_modes_are_invalid_arguments() {
    assert_eq!(interpolation(0).unwrap(), Interpolation::Nearest);
    assert_eq!(interpolation(1).unwrap(), Interpolation::Bilinear);
    let f = interpolation(7).unwrap_err();
    assert_eq!(f.status, AbtfStatus::InvalidArgument);
    assert!(f.message.contains("mode 7"));
    assert_eq!(AbtfInterpolation::Nearest as u32, 0);
    assert_eq!(AbtfInterpolation::Bilinear as u32, 1);
}

/// A 4×2 RGBA8 file on θ = [0, 30, 60], φ = [0, 180], layer i filled with i / 8; returns its path.
fn small_file(dir: &std::path::Path) -> std::ffi::CString {
    use abtf_core::{AngleGrid, LinearImage, TexelFormat, WriteOptions};
    let grid = AngleGrid::new(vec![0.0, 30.0, 60.0], vec![0.0, 180.0]).unwrap();
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|i| LinearImage::filled(4, 2, [i as f32 / 8.0, 0.5, 0.25, 1.0]))
        .collect();
    let path = dir.join("small.abtf");
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba8Unorm,
        ..WriteOptions::default()
    };
    abtf_core::write_material(&path, grid, &layers, opts).unwrap();
    std::ffi::CString::new(path.to_str().unwrap()).unwrap()
}

#[test]
fn a_written_material_reads_through_the_abi() {
    let dir = tempfile::tempdir().unwrap();
    let path = small_file(dir.path());
    unsafe {
        let mut m = null_mut();
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut info = AbtfInfo::default();
        assert_eq!(abtf_get_info(m, &mut info), AbtfStatus::Ok);
        assert_eq!((info.width, info.height, info.layer_count), (4, 2, 7));
        assert_eq!(
            (info.pole_node, info.bytes_per_texel, info.layer_bytes),
            (6, 4, 32)
        );

        let mut n = 0;
        assert_eq!(abtf_layer_size(m, 0, &mut n), AbtfStatus::Ok);
        assert_eq!(n, 32);
        let mut buf = vec![0u8; n];
        let st = abtf_read_layer(m, 4, 0, buf.as_mut_ptr().cast(), n);
        assert_eq!(st, AbtfStatus::Ok);
        assert_eq!(&buf[..4], &[128, 128, 64, 255]);
        let st = abtf_read_layer(m, 4, 0, buf.as_mut_ptr().cast(), n - 1);
        assert_eq!(st, AbtfStatus::InvalidArgument);
        assert!(last_error().contains("needs 32 bytes"), "{}", last_error());
        let st = abtf_read_layer(m, 7, 0, buf.as_mut_ptr().cast(), n);
        assert_eq!(st, AbtfStatus::InvalidArgument);

        // θ = 45°, φ = 90°: half ring 30, half ring 60; half φ 0, half φ 180.
        let t = 45f32.to_radians();
        let light = [0.0, t.sin(), t.cos()];
        let mut lookup = AbtfLookup::default();
        assert_eq!(
            abtf_lookup(m, light.as_ptr(), 1, &mut lookup),
            AbtfStatus::Ok
        );
        assert_eq!(lookup.count, 4);
        assert_eq!(lookup.nodes, [2, 3, 4, 5]);
        for w in lookup.weights {
            assert!((w - 0.25).abs() < 1e-5, "{w}");
        }
        // Split at 3 layers per array: layers 2, 3, 4, 5 are (0, 2), (1, 0), (1, 1), (1, 2).
        let mut split = AbtfSplitLookup::default();
        assert_eq!(
            abtf_lookup_split(m, light.as_ptr(), 1, 3, &mut split),
            AbtfStatus::Ok
        );
        assert_eq!(split.count, 4);
        assert_eq!(split.arrays, [0, 1, 1, 1]);
        assert_eq!(split.slices, [2, 0, 1, 2]);
        assert_eq!(split.weights, lookup.weights);
        // 0 means one array holding every layer.
        assert_eq!(
            abtf_lookup_split(m, light.as_ptr(), 1, 0, &mut split),
            AbtfStatus::Ok
        );
        assert_eq!((split.arrays, split.slices), ([0; 4], lookup.nodes));
        let zero = [0.0f32; 3];
        assert_eq!(
            abtf_lookup_split(m, zero.as_ptr(), 1, 3, &mut split),
            AbtfStatus::InvalidArgument
        );
        assert_eq!(split, AbtfSplitLookup::default());
        let up = [0.0f32, 0.0, 1.0];
        let mut rgb = [0.0f32; 3];
        let st = abtf_evaluate(
            m,
            0.5,
            0.5,
            light.as_ptr(),
            up.as_ptr(),
            1,
            rgb.as_mut_ptr(),
        );
        assert_eq!(st, AbtfStatus::Ok);
        // Layers 2..=5 hold 2/8..5/8, stored as 8-bit: the blend is their mean, 3.5 / 8.
        assert!((rgb[0] - 3.5 / 8.0).abs() < 2e-3, "{rgb:?}");

        let zero = [0.0f32; 3];
        rgb = [1.0; 3];
        let st = abtf_evaluate(m, 0.5, 0.5, zero.as_ptr(), up.as_ptr(), 1, rgb.as_mut_ptr());
        assert_eq!(st, AbtfStatus::InvalidArgument);
        assert_eq!(rgb, [0.0; 3]);
        let st = abtf_evaluate(
            m,
            0.5,
            0.5,
            light.as_ptr(),
            up.as_ptr(),
            7,
            rgb.as_mut_ptr(),
        );
        assert_eq!(st, AbtfStatus::InvalidArgument);

        let mut len = 0;
        let st = abtf_get_metadata_json(m, null_mut(), 0, &mut len);
        assert_eq!(st, AbtfStatus::InvalidArgument);
        let mut json = vec![0 as c_char; len + 1];
        let st = abtf_get_metadata_json(m, json.as_mut_ptr(), json.len(), &mut len);
        assert_eq!(st, AbtfStatus::Ok);
        let text = CStr::from_ptr(json.as_ptr()).to_str().unwrap();
        assert_eq!(text.len(), len);
        assert!(text.contains("\"observer_falloff\""));
        abtf_close(m);
    }
}

#[test]
fn a_flipped_layer_byte_is_a_checksum_error_naming_the_layer() {
    let dir = tempfile::tempdir().unwrap();
    let path = small_file(dir.path());
    let p = std::path::Path::new(path.to_str().unwrap());
    let offset = MaterialFile::open(p).unwrap().entry(3, 0).unwrap().offset as usize;
    let mut bytes = std::fs::read(p).unwrap();
    bytes[offset + 1] ^= 0x10;
    std::fs::write(p, bytes).unwrap();
    unsafe {
        let mut m = null_mut();
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut buf = [0x55u8; 32];
        let st = abtf_read_layer(m, 3, 0, buf.as_mut_ptr().cast(), buf.len());
        assert_eq!(st, AbtfStatus::Checksum);
        assert!(last_error().contains("layer 3 mip 0"), "{}", last_error());
        assert_eq!(buf, [0; 32], "no unverified texels are left in the buffer");
        abtf_close(m);
    }
}

#[test]
fn the_header_declares_this_abi_version() {
    let header = include_str!("../../../include/abtf.h");
    assert!(header.contains(&format!("#define ABTF_ABI_VERSION {ABTF_ABI_VERSION}\n")));
    assert_eq!(abtf_abi_version(), 2);
}

#[test]
fn default_limits_match_the_readers() {
    let mut l = AbtfLimits::default();
    assert_eq!(unsafe { abtf_default_limits(&mut l) }, AbtfStatus::Ok);
    assert_eq!(Limits::from(l), Limits::default());
}

/// A corpus file (native/tests/corpus) as a C path.
fn corpus(name: &str) -> std::ffi::CString {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/corpus")
        .join(name);
    std::ffi::CString::new(p.to_str().unwrap()).unwrap()
}

#[test]
fn a_pca_file_reports_nodes_apart_from_slices_and_refuses_split_lookups() {
    // valid-pca8-f16: a 4 × 4 grid (17 nodes) stored as 4 coefficient slices.
    let path = corpus("valid-pca8-f16.abtf");
    unsafe {
        let mut m = null_mut();
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let mut info = AbtfInfo::default();
        assert_eq!(abtf_get_info(m, &mut info), AbtfStatus::Ok);
        assert_eq!(
            (info.layer_count, info.node_count, info.pole_node),
            (4, 17, 16)
        );
        assert_eq!(info.texel_format, abtf_core::pca::TEXEL_PCA_HALF);
        // θ 45°, φ 45°: between rings 35 and 55, azimuths 0 and 90 — nodes beyond the 4 slices.
        let t = 45f32.to_radians();
        let light = [t.sin() * 0.5f32.sqrt(), t.sin() * 0.5f32.sqrt(), t.cos()];
        let mut lookup = AbtfLookup::default();
        assert_eq!(
            abtf_lookup(m, light.as_ptr(), 1, &mut lookup),
            AbtfStatus::Ok
        );
        assert_eq!(lookup.count, 4);
        assert_eq!(lookup.nodes, [4, 5, 8, 9]);
        let mut split = AbtfSplitLookup {
            count: 9,
            ..Default::default()
        };
        let st = abtf_lookup_split(m, light.as_ptr(), 1, 0, &mut split);
        assert_eq!(st, AbtfStatus::InvalidArgument);
        assert_eq!(split, AbtfSplitLookup::default());
        assert!(last_error().contains("PCA"), "{}", last_error());
        // A scene plan of a PCA lists its nodes and loads every slice, with no remap.
        let light = AbtfSceneLight {
            kind: AbtfSceneLightKind::Key as u32,
            theta_deg: 45.0,
            phi_deg: 45.0,
            cone_deg: 2.0,
            direction: [0.0; 3],
        };
        let scene = AbtfScene {
            lights: &light,
            light_count: 1,
            interpolation: 1,
            anisotropy: 1,
            observer_falloff: 0,
            normal_cone_deg: 0.0,
            surface_frame: [0.0; 9],
        };
        let (mut layers, mut remap) = ([9u32; 4], [9i32; 4]);
        let mut plan = AbtfPlanInfo::default();
        let st = abtf_plan(
            m,
            &scene,
            layers.as_mut_ptr(),
            4,
            remap.as_mut_ptr(),
            4,
            &mut plan,
        );
        assert_eq!(st, AbtfStatus::Ok, "{}", last_error());
        assert_eq!((plan.layer_count, plan.material_layer_count), (4, 4));
        assert!(plan.node_count >= 4 && plan.node_count < 17, "{plan:?}");
        assert_eq!((layers, remap), ([0, 1, 2, 3], [0, 1, 2, 3]));
        assert_eq!(plan.keywords & AbtfKeyword::LayerRemap as u32, 0);
        abtf_close(m);
    }
}

#[test]
fn the_decode_cache_is_bounded_per_material_from_c() {
    let dir = tempfile::tempdir().unwrap();
    let path = small_file(dir.path());
    unsafe {
        let mut m = null_mut();
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let (light, up) = ([0.3f32, 0.4, 0.8], [0.0f32, 0.0, 1.0]);
        let mut rgb = [0f32; 3];
        let st = abtf_evaluate(
            m,
            0.5,
            0.5,
            light.as_ptr(),
            up.as_ptr(),
            1,
            rgb.as_mut_ptr(),
        );
        assert_eq!(st, AbtfStatus::Ok);
        let material = &(*m).inner;
        assert!(material.cached_bytes() >= 32, "the taps' layers are cached");
        let mut previous = 0u64;
        assert_eq!(
            abtf_set_decode_cache_budget(m, 32, &mut previous),
            AbtfStatus::Ok
        );
        assert_eq!(previous, abtf_core::material::DEFAULT_CACHE_BUDGET);
        assert_eq!(
            material.cached_bytes(),
            32,
            "shrunk at once to one 32-byte layer"
        );
        let mut again = [0f32; 3];
        let st = abtf_evaluate(
            m,
            0.5,
            0.5,
            light.as_ptr(),
            up.as_ptr(),
            1,
            again.as_mut_ptr(),
        );
        assert_eq!(
            (st, again),
            (AbtfStatus::Ok, rgb),
            "same values under a tight budget"
        );
        assert!(material.cached_bytes() <= 32);
        assert_eq!(
            abtf_set_decode_cache_budget(m, 0, null_mut()),
            AbtfStatus::Ok
        );
        assert_eq!(material.cached_bytes(), 0);
        assert_eq!(
            abtf_set_decode_cache_budget(null(), 0, &mut previous),
            AbtfStatus::NullArgument
        );
        assert_eq!(previous, 0, "out_previous is zeroed on failure");
        abtf_close(m);
    }
}

#[test]
fn evaluate_with_falloff_zeroes_out_rgb_on_every_failure() {
    let dir = tempfile::tempdir().unwrap();
    let path = small_file(dir.path());
    unsafe {
        let mut m = null_mut();
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let (light, up) = ([0.3f32, 0.4, 0.8], [0.0f32, 0.0, 1.0]);
        let f = AbtfFalloff {
            strength: 0.5,
            exponent: 2.0,
        };
        let bad = AbtfFalloff {
            strength: 2.0,
            exponent: 1.0,
        };
        let zero = [0f32; 3];
        for (falloff, light, want) in [
            (null(), light.as_ptr(), AbtfStatus::NullArgument),
            (&f as *const _, null(), AbtfStatus::NullArgument),
            (
                &bad as *const _,
                light.as_ptr(),
                AbtfStatus::InvalidArgument,
            ),
            (&f as *const _, zero.as_ptr(), AbtfStatus::InvalidArgument),
        ] {
            let mut rgb = [7f32; 3];
            let st = abtf_evaluate_with_falloff(
                m,
                0.5,
                0.5,
                light,
                up.as_ptr(),
                1,
                falloff,
                rgb.as_mut_ptr(),
            );
            assert_eq!((st, rgb), (want, [0.0; 3]));
        }
        abtf_close(m);
    }
}

#[test]
fn a_fit_job_gives_the_cores_maps_and_outlives_its_material() {
    use abtf_core::analytic::AnalyticModel;
    use abtf_core::analytic_maps::{encode, FitMap, MapScales};
    use abtf_core::fitted;
    let dir = tempfile::tempdir().unwrap();
    let path = small_file(dir.path());
    let mut m = null_mut();
    let mut job = null_mut();
    // SAFETY: valid pointers throughout; the material is closed while the job still holds it.
    unsafe {
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let bad = AbtfFitOptions {
            model: 3,
            mip: 0,
            max_side: 0,
        };
        assert_eq!(
            abtf_fit_begin(m, &bad, &mut job),
            AbtfStatus::InvalidArgument
        );
        assert!(job.is_null());
        assert!(
            last_error().contains("not an AbtfFitModel"),
            "{}",
            last_error()
        );
        let opts = AbtfFitOptions {
            model: AbtfFitModel::GgxAniso as u32,
            mip: 0,
            max_side: 2,
        };
        assert_eq!(abtf_fit_begin(m, &opts, &mut job), AbtfStatus::Ok);
        abtf_close(m);
        assert_eq!(abtf_fit_wait(job), AbtfStatus::Ok);
        let mut p = AbtfFitProgress::default();
        assert_eq!(abtf_fit_progress(job, &mut p), AbtfStatus::Ok);
        assert_eq!((p.finished, p.nodes_read, p.node_count), (1, 6, 6));
        assert_eq!((p.texels_fitted, p.texel_count), (2, 2));
        let mut info = AbtfFitInfo::default();
        assert_eq!(abtf_fit_get_info(job, &mut info), AbtfStatus::Ok);
        // 4 × 2 with at most 2 texels a side: box-filtered by 2.
        assert_eq!((info.width, info.height, info.directions), (2, 1, 6));
        // The file's two rotations are a half turn apart: no anisotropy to measure, so GGX, and said so.
        assert_eq!(info.model, AbtfFitModel::Ggx as u32);
        assert_eq!(info.model_changed, 1);
        let file = MaterialFile::open(path.to_str().unwrap()).unwrap();
        let core = fitted::fit_file(
            &file,
            AnalyticModel::Ggx,
            &fitted::FitFileOptions {
                mip: 0,
                max_side: 2,
                scratch_dir: None,
                exclude_nodes: Vec::new(),
            },
            &fitted::Unobserved,
        )
        .unwrap();
        let stats = fitted::error_stats(&core, 6);
        assert_eq!(info.psnr_db, stats.psnr_db);
        let scales = MapScales::for_fit(&core.texels, stats.p99);
        for map in FitMap::ALL {
            let want: Vec<u8> = encode(map, &core.texels, &core.rms, &scales)
                .into_iter()
                .flatten()
                .collect();
            let mut got = vec![0u8; 8];
            assert_eq!(
                abtf_fit_read_map(job, map as u32, got.as_mut_ptr().cast(), 8),
                AbtfStatus::Ok
            );
            assert_eq!(got, want, "{map:?}");
            assert_eq!(
                abtf_fit_read_map(job, map as u32, got.as_mut_ptr().cast(), 7),
                AbtfStatus::InvalidArgument
            );
        }
        assert_eq!(
            abtf_fit_read_map(job, 13, null_mut::<u8>().wrapping_add(1).cast(), 8),
            AbtfStatus::InvalidArgument
        );
        assert_eq!(abtf_fit_wait(null()), AbtfStatus::NullArgument);
        abtf_fit_free(job);
        abtf_fit_free(null_mut());
    }
}

#[test]
fn a_cancelled_fit_fails_and_has_no_result() {
    use abtf_core::analytic::AnalyticModel;
    use abtf_core::fitted::{fit_file, FitFileOptions, FitObserver};
    use std::sync::atomic::{AtomicU64, Ordering};
    // Cancelled once the first node is read: positional, not timed.
    struct AfterOneNode(AtomicU64);
    impl FitObserver for AfterOneNode {
        fn nodes_read(&self, n: u64) {
            self.0.fetch_add(n, Ordering::Relaxed);
        }
        fn cancelled(&self) -> bool {
            self.0.load(Ordering::Relaxed) >= 1
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = small_file(dir.path());
    let file = MaterialFile::open(path.to_str().unwrap()).unwrap();
    let opts = FitFileOptions {
        mip: 0,
        max_side: 0,
        scratch_dir: None,
        exclude_nodes: Vec::new(),
    };
    let watch = AfterOneNode(AtomicU64::new(0));
    let e = fit_file(&file, AnalyticModel::Ggx, &opts, &watch).unwrap_err();
    assert!(e.to_string().contains("cancelled"), "{e}");
    assert_eq!(watch.0.load(Ordering::Relaxed), 1);
    // Through the C ABI: a job cancelled before it is waited for either finished first or reports the
    // cancellation; either way its status and its result agree.
    let mut m = null_mut();
    let mut job = null_mut();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(abtf_open(path.as_ptr(), &mut m), AbtfStatus::Ok);
        let o = AbtfFitOptions {
            model: 1,
            mip: 0,
            max_side: 0,
        };
        assert_eq!(abtf_fit_begin(m, &o, &mut job), AbtfStatus::Ok);
        assert_eq!(abtf_fit_cancel(job), AbtfStatus::Ok);
        let status = abtf_fit_wait(job);
        let mut info = AbtfFitInfo::default();
        let read = abtf_fit_get_info(job, &mut info);
        if status == AbtfStatus::Ok {
            assert_eq!(read, AbtfStatus::Ok);
        } else {
            assert_eq!(status, AbtfStatus::InvalidArgument);
            assert_eq!(read, AbtfStatus::InvalidArgument);
            assert!(last_error().contains("no result"), "{}", last_error());
        }
        abtf_fit_free(job);
        abtf_close(m);
    }
}
