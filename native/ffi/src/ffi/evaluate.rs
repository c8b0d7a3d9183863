//! The CPU reference evaluation through the C ABI: the linear RGB a shader must produce.

use super::boundary::{non_null, status_boundary, vec3, AbtfStatus, FfiResult};
use super::lookup::{interpolation, AbtfInterpolationCode};
use super::material::{material_ref, AbtfMaterial};
use abtf_core::metadata::ObserverFalloff;

/// The observer fall-off: the factor applied for a view direction with elevation θv is
/// `f = 1 − strength · (1 − cos(θv)^exponent)` for a view above the surface, 0 at or below it.
/// f is 1 for a view along the normal; strength 0 turns the fall-off off.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfFalloff {
    /// In [0, 1].
    pub strength: f32,
    /// Finite, ≥ 0.
    pub exponent: f32,
}

/// The CPU reference: linear RGB at texture coordinates (u, v) (repeat addressing; u = 0 at the
/// image's left edge, v = 0 at its bottom edge) for a tangent-space light and view direction (3 floats
/// each, any non-zero finite length), with the file's observer fall-off. This is the value the shader
/// must produce. A light or view at or below the horizon gives exactly 0.
///
/// Non-finite u/v, a zero/NaN/infinite direction or an unknown `mode` is ABTF_STATUS_INVALID_ARGUMENT;
/// on any failure `out_rgb` is set to 0, 0, 0. Decoded layers are cached inside the material.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `light_ts`, `view_ts` are NULL or point at 3 floats; `out_rgb` is NULL or
/// points at 3 writable floats.
#[no_mangle]
pub unsafe extern "C" fn abtf_evaluate(
    material: *const AbtfMaterial,
    u: f32,
    v: f32,
    light_ts: *const f32,
    view_ts: *const f32,
    mode: AbtfInterpolationCode,
    out_rgb: *mut f32,
) -> AbtfStatus {
    status_boundary("abtf_evaluate", || {
        // SAFETY: forwarded contract.
        unsafe { evaluate(material, u, v, light_ts, view_ts, mode, None, out_rgb) }
    })
}

/// `abtf_evaluate` with an explicit observer fall-off (`*falloff` overrides the file's; an
/// out-of-range strength or exponent is ABTF_STATUS_INVALID_ARGUMENT).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// As `abtf_evaluate`; `falloff` is NULL or points at a readable `AbtfFalloff`.
#[no_mangle]
pub unsafe extern "C" fn abtf_evaluate_with_falloff(
    material: *const AbtfMaterial,
    u: f32,
    v: f32,
    light_ts: *const f32,
    view_ts: *const f32,
    mode: AbtfInterpolationCode,
    falloff: *const AbtfFalloff,
    out_rgb: *mut f32,
) -> AbtfStatus {
    status_boundary("abtf_evaluate_with_falloff", || {
        // Zeroed before any check can fail, so every failure leaves 0, 0, 0 as documented.
        if !out_rgb.is_null() {
            // SAFETY: 3 writable floats by contract.
            unsafe { out_rgb.cast::<[f32; 3]>().write_unaligned([0.0; 3]) };
        }
        let falloff = non_null(falloff, "falloff")?;
        // SAFETY: non-NULL and readable by contract.
        let f = unsafe { falloff.read_unaligned() };
        let f = ObserverFalloff {
            strength: f.strength,
            exponent: f.exponent,
        };
        // SAFETY: forwarded contract.
        unsafe { evaluate(material, u, v, light_ts, view_ts, mode, Some(f), out_rgb) }
    })
}

/// # Safety
/// As `abtf_evaluate`.
#[allow(clippy::too_many_arguments)]
unsafe fn evaluate(
    material: *const AbtfMaterial,
    u: f32,
    v: f32,
    light_ts: *const f32,
    view_ts: *const f32,
    mode: AbtfInterpolationCode,
    falloff: Option<ObserverFalloff>,
    out_rgb: *mut f32,
) -> FfiResult {
    let out = non_null(out_rgb, "out_rgb")?.cast::<[f32; 3]>();
    // SAFETY: 3 writable floats by contract (unaligned writes: C promises only float alignment).
    unsafe { out.write_unaligned([0.0; 3]) };
    // SAFETY: live or NULL by contract.
    let m = unsafe { material_ref(material)? };
    // SAFETY: NULL or 3 floats by contract.
    let (light, view) = unsafe { (vec3(light_ts, "light_ts")?, vec3(view_ts, "view_ts")?) };
    let mode = interpolation(mode)?;
    let rgb = match falloff {
        None => m.evaluate(u, v, light, view, mode)?,
        Some(f) => m.evaluate_with(u, v, light, view, mode, &f)?,
    };
    // SAFETY: as above.
    unsafe { out.write_unaligned(rgb) };
    Ok(())
}
