//! Environment light (native/src/sh.rs): a texel's measured response projected onto L2 spherical
//! harmonics, for shading against a renderer's ambient probe (Unity's unity_SHAr … unity_SHC).

use super::boundary::{non_null, status_boundary, AbtfStatus, Failure};
use super::material::{material_ref, AbtfMaterial};
use abtf_core::sh;
use std::ffi::c_void;

/// RGBA slices `abtf_sh_project` writes per mip: 9 coefficients × RGB = 27 values per texel.
pub const ABTF_SH_SLICES: u32 = 7;
const _: () = assert!(ABTF_SH_SLICES == sh::SH_SLICES);

/// Projects every texel of mip `mip` onto real spherical harmonics L2 (native/src/sh.rs: the bilinear
/// lookup's response over the upper hemisphere, cosine included, no extra weighting) and writes the
/// coefficients as `ABTF_SH_SLICES` slices of RGBA16F little-endian texels (slice after slice, each
/// the mip's width × height, rows bottom first like the layers): value k = 3 j + c (coefficient j in
/// the order 1; y, z, x; xy, yz, 3z² − 1, xz, x² − y²; channel c = R, G, B) in slice k / 4, component
/// k % 4; the last slice's alpha is 0. `dst_len` must be at least ABTF_SH_SLICES × width × height × 8
/// bytes (the mip's size: max(1, width >> mip) × max(1, height >> mip)). Raw and PCA files both
/// project (a PCA through its reconstructed nodes). Reads every node once: as long as reading the
/// material; call it off the main thread.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_sh_project(
    material: *const AbtfMaterial,
    mip: u32,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_sh_project", || {
        let dst = non_null(dst, "dst")?.cast::<u8>();
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        if mip >= m.mip_count() {
            return Err(Failure::invalid(format!(
                "mip {mip} is out of range: the file has {} mips",
                m.mip_count()
            )));
        }
        let (w, h) = (
            (m.width() >> mip).max(1) as usize,
            (m.height() >> mip).max(1) as usize,
        );
        let need = ABTF_SH_SLICES as usize * w * h * 8;
        if dst_len < need {
            return Err(Failure::invalid(format!(
                "dst_len is {dst_len} bytes; {} slices of {w} × {h} RGBA16F texels need {need}",
                ABTF_SH_SLICES
            )));
        }
        let (_, _, texels) = sh::project(m, mip, |_, _| {})?;
        let bytes = sh::slices_f16_bytes(&texels);
        debug_assert_eq!(bytes.len(), need);
        // SAFETY: dst_len ≥ need = bytes.len() writable bytes by contract; a separate Rust buffer.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), dst, bytes.len()) };
        Ok(())
    })
}
