//! The analytic fit (native/src/fitted.rs, the model in native/src/analytic.rs): what `abtf fit` does,
//! as a job the Unity importer runs beside the measured arrays, so its fallback material and LOD read
//! the same maps the command writes (native/src/analytic_maps.rs, one encoding).
//!
//! `abtf_fit_begin` starts the fit on a thread of its own and returns at once; `abtf_fit_progress`
//! says how far it is; `abtf_fit_wait` blocks until it ends and returns its status; then
//! `abtf_fit_get_info` and `abtf_fit_read_map` read the result; `abtf_fit_free` frees the job (and
//! cancels it first when it still runs).

use super::boundary::{non_null, status_boundary, AbtfStatus, Failure, FfiResult};
use super::material::AbtfMaterial;
use abtf_core::analytic::AnalyticModel;
use abtf_core::analytic_maps::{encode, FitMap, MapScales};
use abtf_core::fitted::{self, FitFileOptions, FitObserver, FittedMaps};
use abtf_core::Material;
use std::ffi::c_void;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};

/// The analytic model of a fit (`AbtfFitOptions::model`, `AbtfFitInfo::model`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AbtfFitModel {
    /// Diffuse only, with the shading normal.
    Lambert = 0,
    /// Diffuse + isotropic GGX specular (F0 colour, roughness).
    Ggx = 1,
    /// Diffuse + anisotropic GGX (KHR_materials_anisotropy's strength and direction).
    GgxAniso = 2,
}

/// An `AbtfFitModel` passed in from C (checked).
pub type AbtfFitModelCode = u32;

/// A map of a fit (`abtf_fit_read_map`); each RGBA8, rows bottom first. The encodings (sRGB or
/// linear per channel, what each channel holds) are native/src/analytic_maps.rs's table.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AbtfFitMap {
    /// Diffuse albedo, sRGB (glTF baseColorTexture at metallic 0; HDRP Lit _BaseColorMap).
    BaseColor = 0,
    /// Tangent-space normal × ½ + ½, +Y = +v (OpenGL, Unity), linear; A = 1.
    Normal = 1,
    /// G perceptual roughness, B metallic 0, R = 1, linear (glTF metallicRoughnessTexture).
    MetallicRoughness = 2,
    /// F0 / (0.04 · specular_color_factor), sRGB (KHR_materials_specular).
    SpecularColor = 3,
    /// RG direction (cos, sin) × ½ + ½, B strength, linear (KHR_materials_anisotropy).
    Anisotropy = 4,
    /// Per-texel RMS error / residual_scale, linear grey.
    Residual = 5,
    /// RGB F0 (sRGB), A smoothness = 1 − roughness (URP Lit / Built-in Standard _SpecGlossMap).
    SpecularSmoothness = 6,
    /// R metallic 0, G occlusion 1, B detail mask 1, A smoothness, linear (HDRP Lit _MaskMap).
    HdrpMask = 7,
    /// Diffuse / (1 − max F0), sRGB: URP Lit's _BaseMap, Built-in's _MainTex and HDRP Lit Specular
    /// Color's _BaseColorMap (all scale the albedo by 1 − max F0 again).
    EnergyConservingBaseColor = 8,
    /// HDRP Lit Anisotropy (a metallic workflow): the base colour, sRGB.
    HdrpAnisoBaseColor = 9,
    /// HDRP Lit Anisotropy's _MaskMap: R metallic, G occlusion 1, B detail mask 1, A smoothness.
    HdrpAnisoMask = 10,
    /// HDRP Lit's _TangentMap: the anisotropy direction (cos, sin, 0) × ½ + ½, linear.
    HdrpTangent = 11,
    /// HDRP Lit's _AnisotropyMap: its anisotropy a (α_T = α (1 + a), α_B = α (1 − a)) in R, G, B.
    HdrpAnisotropy = 12,
}

/// An `AbtfFitMap` passed in from C (checked).
pub type AbtfFitMapCode = u32;

const _: () = {
    assert!(AbtfFitMap::BaseColor as u32 == FitMap::BaseColor as u32);
    assert!(AbtfFitMap::Normal as u32 == FitMap::Normal as u32);
    assert!(AbtfFitMap::MetallicRoughness as u32 == FitMap::MetallicRoughness as u32);
    assert!(AbtfFitMap::SpecularColor as u32 == FitMap::SpecularColor as u32);
    assert!(AbtfFitMap::Anisotropy as u32 == FitMap::Anisotropy as u32);
    assert!(AbtfFitMap::Residual as u32 == FitMap::Residual as u32);
    assert!(AbtfFitMap::SpecularSmoothness as u32 == FitMap::SpecularSmoothness as u32);
    assert!(AbtfFitMap::HdrpMask as u32 == FitMap::HdrpMask as u32);
    assert!(
        AbtfFitMap::EnergyConservingBaseColor as u32 == FitMap::EnergyConservingBaseColor as u32
    );
    assert!(AbtfFitMap::HdrpAnisoBaseColor as u32 == FitMap::HdrpAnisoBaseColor as u32);
    assert!(AbtfFitMap::HdrpAnisoMask as u32 == FitMap::HdrpAnisoMask as u32);
    assert!(AbtfFitMap::HdrpTangent as u32 == FitMap::HdrpTangent as u32);
    assert!(AbtfFitMap::HdrpAnisotropy as u32 == FitMap::HdrpAnisotropy as u32);
    assert!(FitMap::ALL.len() == 13);
};

/// What to fit (`abtf_fit_begin`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AbtfFitOptions {
    /// The model asked for (`AbtfFitModel`); a one-rotation file fits GGX for GGX_ANISO (see
    /// `AbtfFitInfo::model`).
    pub model: AbtfFitModelCode,
    /// The mip whose nodes are fitted (0 = full size).
    pub mip: u32,
    /// The maps' longer side at most, texels (the mip box-filtered by an integer factor); 0 = the
    /// mip's size.
    pub max_side: u32,
}

/// How far a fit is (`abtf_fit_progress`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct AbtfFitProgress {
    /// 1 once the job has ended (done, failed or cancelled), else 0.
    pub finished: u32,
    /// Measured nodes read so far, of `node_count`.
    pub nodes_read: u32,
    pub node_count: u32,
    /// Texels fitted so far, of `texel_count`.
    pub texels_fitted: u64,
    pub texel_count: u64,
}

/// A finished fit (`abtf_fit_get_info`): its size, model and error statistics (the same figures as
/// `abtf fit`'s fit.json, in the file's units: π · BRDF · cos θ).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct AbtfFitInfo {
    /// The maps' size, texels.
    pub width: u32,
    pub height: u32,
    /// The model fitted (`AbtfFitModel`).
    pub model: u32,
    /// 1 when the model differs from the one asked for (a one-rotation file: no anisotropy).
    pub model_changed: u32,
    /// Measured directions per texel.
    pub directions: u32,
    pub _reserved: u32,
    /// Over every texel, direction and channel: 10 log10(1 / MSE).
    pub psnr_db: f64,
    /// Per-texel RMS error: mean, 95th percentile, maximum.
    pub rms_mean: f64,
    pub rms_p95: f64,
    pub rms_max: f64,
    /// The share of samples the robust rounds down-weighted (outliers to the model).
    pub outlier_fraction: f64,
    /// `AbtfFitMap::SpecularColor` holds F0 / (0.04 · this).
    pub specular_color_factor: f64,
    /// `AbtfFitMap::Residual`'s white, as an RMS error.
    pub residual_scale: f64,
}

/// A fit job (`abtf_fit_begin` … `abtf_fit_free`). Opaque.
pub struct AbtfFit {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
}

struct Counters {
    nodes: AtomicU64,
    texels: AtomicU64,
    cancel: AtomicBool,
}

impl FitObserver for Counters {
    fn nodes_read(&self, n: u64) {
        self.nodes.fetch_add(n, Ordering::Relaxed);
    }
    fn texels_fitted(&self, n: u64) {
        self.texels.fetch_add(n, Ordering::Relaxed);
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

struct Fitted {
    maps: FittedMaps,
    info: AbtfFitInfo,
    scales: MapScales,
}

struct Shared {
    counters: Counters,
    node_count: u32,
    texel_count: u64,
    result: Mutex<Option<Result<Fitted, (AbtfStatus, String)>>>,
    ended: Condvar,
}

fn model_of(code: AbtfFitModelCode) -> FfiResult<AnalyticModel> {
    match code {
        0 => Ok(AnalyticModel::Lambert),
        1 => Ok(AnalyticModel::Ggx),
        2 => Ok(AnalyticModel::GgxAniso),
        _ => Err(Failure::invalid(format!(
            "model {code} is not an AbtfFitModel (0 lambert, 1 ggx, 2 ggx-aniso)"
        ))),
    }
}

fn code_of(model: AnalyticModel) -> u32 {
    match model {
        AnalyticModel::Lambert => AbtfFitModel::Lambert as u32,
        AnalyticModel::Ggx => AbtfFitModel::Ggx as u32,
        AnalyticModel::GgxAniso => AbtfFitModel::GgxAniso as u32,
    }
}

/// Starts fitting `material` (native/src/fitted.rs: every texel's measured directions, through the
/// decoder for a PCA or BC file) on a thread of its own and writes the job to `*out_job` (NULL on
/// failure). The job keeps the material alive: `abtf_close` may come first. A bad option (an unknown
/// model, a mip out of range) fails here; a failure while fitting (a damaged layer, no disk for the
/// scratch file in the system's temporary folder) is what `abtf_fit_wait` returns.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `options` is NULL or readable; `out_job` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_begin(
    material: *const AbtfMaterial,
    options: *const AbtfFitOptions,
    out_job: *mut *mut AbtfFit,
) -> AbtfStatus {
    status_boundary("abtf_fit_begin", || {
        let out = non_null(out_job, "out_job")?;
        // SAFETY: writable by contract.
        unsafe { out.write(std::ptr::null_mut()) };
        let o = non_null(options, "options")?;
        // SAFETY: readable by contract.
        let o = unsafe { o.read() };
        let m = non_null(material, "material")?;
        // SAFETY: non-NULL, and a live Box<AbtfMaterial> by contract; the job shares the material.
        let arc: Arc<Material> = unsafe { (*m).inner.clone() };
        let requested = model_of(o.model)?;
        if o.mip >= arc.mip_count() {
            return Err(Failure::invalid(format!(
                "mip {} is out of range: the file has {} mips",
                o.mip,
                arc.mip_count()
            )));
        }
        let (mw, mh) = (
            (arc.width() >> o.mip).max(1),
            (arc.height() >> o.mip).max(1),
        );
        let (_, w, h) = fitted::fitted_size(mw, mh, o.max_side);
        let shared = Arc::new(Shared {
            counters: Counters {
                nodes: AtomicU64::new(0),
                texels: AtomicU64::new(0),
                cancel: AtomicBool::new(false),
            },
            node_count: arc.grid().measured_node_count(),
            texel_count: u64::from(w) * u64::from(h),
            result: Mutex::new(None),
            ended: Condvar::new(),
        });
        let worker = shared.clone();
        let opts = FitFileOptions {
            mip: o.mip,
            max_side: o.max_side,
            scratch_dir: None,
            exclude_nodes: Vec::new(),
        };
        let thread = std::thread::Builder::new()
            .name("abtf-fit".into())
            .spawn(move || {
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    fit(&arc, requested, &opts, &worker.counters)
                }))
                .unwrap_or_else(|_| {
                    Err((
                        AbtfStatus::Panic,
                        "panic while fitting (a bug in libabtf; please report it)".to_string(),
                    ))
                });
                *worker.result.lock().unwrap_or_else(|p| p.into_inner()) = Some(outcome);
                worker.ended.notify_all();
            })
            .map_err(|e| {
                Failure::new(
                    AbtfStatus::OutOfMemory,
                    format!("cannot start the fit's thread: {e}"),
                )
            })?;
        let job = Box::into_raw(Box::new(AbtfFit {
            shared,
            thread: Some(thread),
        }));
        // SAFETY: writable by contract.
        unsafe { out.write(job) };
        Ok(())
    })
}

fn fit(
    m: &Material,
    requested: AnalyticModel,
    opts: &FitFileOptions,
    counters: &Counters,
) -> Result<Fitted, (AbtfStatus, String)> {
    let (model, _notes) = fitted::fitted_model(m, requested, &[]);
    let maps = fitted::fit_file(m, model, opts, counters)
        .map_err(|e| (AbtfStatus::from(&e), e.to_string()))?;
    let directions = m.grid().measured_node_count();
    let stats = fitted::error_stats(&maps, directions);
    let scales = MapScales::for_fit(&maps.texels, stats.p99);
    let info = AbtfFitInfo {
        width: maps.width,
        height: maps.height,
        model: code_of(model),
        model_changed: u32::from(model != requested),
        directions,
        _reserved: 0,
        psnr_db: stats.psnr_db,
        rms_mean: stats.mean,
        rms_p95: stats.p95,
        rms_max: stats.max,
        outlier_fraction: stats.outlier_fraction,
        specular_color_factor: scales.specular_color_factor,
        residual_scale: scales.residual_scale,
    };
    Ok(Fitted { maps, info, scales })
}

/// # Safety
/// `job` is NULL or a live job.
unsafe fn job_ref<'a>(job: *const AbtfFit) -> FfiResult<&'a AbtfFit> {
    let j = non_null(job, "job")?;
    // SAFETY: non-NULL, and a live Box<AbtfFit> by contract.
    Ok(unsafe { &*j })
}

/// Writes how far the job is to `*out_progress`. Never blocks.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `job` is NULL or a live job; `out_progress` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_progress(
    job: *const AbtfFit,
    out_progress: *mut AbtfFitProgress,
) -> AbtfStatus {
    status_boundary("abtf_fit_progress", || {
        let out = non_null(out_progress, "out_progress")?;
        // SAFETY: live by contract.
        let s = &unsafe { job_ref(job)? }.shared;
        let finished = s.result.lock().unwrap_or_else(|p| p.into_inner()).is_some();
        let p = AbtfFitProgress {
            finished: u32::from(finished),
            nodes_read: s.counters.nodes.load(Ordering::Relaxed) as u32,
            node_count: s.node_count,
            texels_fitted: s.counters.texels.load(Ordering::Relaxed),
            texel_count: s.texel_count,
        };
        // SAFETY: writable by contract.
        unsafe { out.write(p) };
        Ok(())
    })
}

/// Blocks until the job ends; returns ABTF_STATUS_OK for a finished fit, or the fit's failure (with
/// the last-error message): the reader's status for a damaged file, ABTF_STATUS_INVALID_ARGUMENT
/// "the fit was cancelled" after `abtf_fit_cancel`.
///
/// # Safety
/// `job` is NULL or a live job.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_wait(job: *const AbtfFit) -> AbtfStatus {
    status_boundary("abtf_fit_wait", || {
        // SAFETY: live by contract.
        let s = &unsafe { job_ref(job)? }.shared;
        let mut r = s.result.lock().unwrap_or_else(|p| p.into_inner());
        while r.is_none() {
            r = s.ended.wait(r).unwrap_or_else(|p| p.into_inner());
        }
        match r.as_ref().expect("ended") {
            Ok(_) => Ok(()),
            Err((status, message)) => Err(Failure::new(*status, message.clone())),
        }
    })
}

/// Asks a running job to stop (at its next node or chunk of texels); `abtf_fit_wait` then returns
/// its "cancelled" failure. A job that has ended is left as it is.
///
/// # Safety
/// `job` is NULL or a live job.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_cancel(job: *const AbtfFit) -> AbtfStatus {
    status_boundary("abtf_fit_cancel", || {
        // SAFETY: live by contract.
        let s = &unsafe { job_ref(job)? }.shared;
        s.counters.cancel.store(true, Ordering::Relaxed);
        Ok(())
    })
}

/// Runs `read` on the finished fit; ABTF_STATUS_INVALID_ARGUMENT while it runs or after it failed.
fn with_result(job: &AbtfFit, read: impl FnOnce(&Fitted) -> FfiResult) -> FfiResult {
    let r = job.shared.result.lock().unwrap_or_else(|p| p.into_inner());
    match r.as_ref() {
        None => Err(Failure::invalid(
            "the fit is still running: call abtf_fit_wait first",
        )),
        Some(Err((_, message))) => Err(Failure::invalid(format!(
            "the fit failed, so it has no result: {message}"
        ))),
        Some(Ok(f)) => read(f),
    }
}

/// Writes the finished fit's size, model and error statistics to `*out_info`.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `job` is NULL or a live job; `out_info` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_get_info(
    job: *const AbtfFit,
    out_info: *mut AbtfFitInfo,
) -> AbtfStatus {
    status_boundary("abtf_fit_get_info", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: live by contract.
        let j = unsafe { job_ref(job)? };
        with_result(j, |f| {
            // SAFETY: writable by contract.
            unsafe { out.write(f.info) };
            Ok(())
        })
    })
}

/// Writes map `map` of the finished fit to `dst`: width × height RGBA8 texels (4 bytes each), rows
/// bottom first; `dst_len` must be at least that.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `job` is NULL or a live job; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_read_map(
    job: *const AbtfFit,
    map: AbtfFitMapCode,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_fit_read_map", || {
        let dst = non_null(dst, "dst")?.cast::<u8>();
        // SAFETY: live by contract.
        let j = unsafe { job_ref(job)? };
        let which = FitMap::from_code(map).ok_or_else(|| {
            Failure::invalid(format!(
                "map {map} is not an AbtfFitMap (0..={})",
                FitMap::ALL.len() - 1
            ))
        })?;
        with_result(j, |f| {
            let need = f.maps.texels.len() * 4;
            if dst_len < need {
                return Err(Failure::invalid(format!(
                    "dst_len is {dst_len} bytes; {} × {} RGBA8 texels need {need}",
                    f.maps.width, f.maps.height
                )));
            }
            let texels = encode(which, &f.maps.texels, &f.maps.rms, &f.scales);
            // SAFETY: dst_len ≥ need writable bytes by contract; a separate Rust buffer.
            unsafe { std::ptr::copy_nonoverlapping(texels.as_ptr().cast::<u8>(), dst, need) };
            Ok(())
        })
    })
}

/// Frees a job (NULL is ignored); a running job is cancelled and waited for first.
///
/// # Safety
/// `job` is NULL or a live job, not used again afterwards.
#[no_mangle]
pub unsafe extern "C" fn abtf_fit_free(job: *mut AbtfFit) {
    super::boundary::boundary("abtf_fit_free", (), || {
        if job.is_null() {
            return;
        }
        // SAFETY: a live Box<AbtfFit> by contract, not used again.
        let mut j = unsafe { Box::from_raw(job) };
        j.shared.counters.cancel.store(true, Ordering::Relaxed);
        if let Some(t) = j.thread.take() {
            let _ = t.join();
        }
    })
}
