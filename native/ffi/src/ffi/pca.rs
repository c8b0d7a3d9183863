//! The PCA representation (format 1.1, native/FORMAT.md § 12). Additive: a PCA file opens with
//! `abtf_open` like any other, `abtf_get_info` reports texel_format 16 or 17 and layer_count = the
//! coefficient slices, `abtf_read_layer` reads those slices, and `abtf_lookup` / `abtf_evaluate` work
//! unchanged (evaluate reconstructs from the basis).

use super::boundary::{non_null, status_boundary, AbtfStatus, Failure};
use super::material::{material_ref, AbtfMaterial};
use std::ffi::c_void;

/// What a PCA file holds (`abtf_get_pca_info`). For a file of raw layers every field is 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfPcaInfo {
    /// k, the number of basis functions (luminance Y uses all k, chroma Co and Cg the first k / 2).
    pub basis_count: u32,
    /// Coefficient slices, k / 2: the file's layers (`abtf_read_layer`).
    pub coefficient_slices: u32,
    /// How the slices are stored: 3 = RGBA16F, 2 = RGBA8 linear; decoded value = offset + scale ×
    /// stored (see `abtf_get_pca_decode`).
    pub coefficient_format: u32,
    /// Basis texture slices (RGBA16F), k / 4.
    pub basis_slices: u32,
    /// Basis texture width: the azimuths plus a copy of the first (so φ wraps with clamp addressing).
    pub basis_width: u32,
    /// Basis texture height: the pole row plus one row per ring with θ > 0.
    pub basis_height: u32,
    /// Bytes of the whole basis texture (`abtf_read_pca_basis`): basis_slices × width × height × 8.
    pub basis_bytes: u64,
}

/// Fills `*out_info` for a PCA file, or with zeros (and returns ABTF_STATUS_OK) for raw layers.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_info` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_pca_info(
    material: *const AbtfMaterial,
    out_info: *mut AbtfPcaInfo,
) -> AbtfStatus {
    status_boundary("abtf_get_pca_info", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfPcaInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        if let Some(p) = m.pca() {
            let info = AbtfPcaInfo {
                basis_count: p.basis_count(),
                coefficient_slices: p.slice_count(),
                coefficient_format: p.format().storage().code(),
                basis_slices: p.basis_slices(),
                basis_width: p.cols(),
                basis_height: p.rows(),
                basis_bytes: p.texture().len() as u64,
            };
            // SAFETY: as above.
            unsafe { out.write(info) };
        }
        Ok(())
    })
}

/// Copies the basis texture (RGBA16F little-endian; slice-major, each slice `basis_height` rows of
/// `basis_width` texels, row 0 the pole row; what a Texture2DArray of `basis_slices` slices takes) into
/// `dst`. A raw-layer file or `dst_len` < `basis_bytes` is ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_read_pca_basis(
    material: *const AbtfMaterial,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_read_pca_basis", || {
        let dst = non_null(dst, "dst")?.cast::<u8>();
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let p = m
            .pca()
            .ok_or_else(|| Failure::invalid("the material stores raw layers, not a PCA"))?;
        let t = p.texture();
        if dst_len < t.len() {
            return Err(Failure::invalid(format!(
                "dst_len is {dst_len} bytes; the basis needs {}",
                t.len()
            )));
        }
        // SAFETY: dst_len ≥ t.len() writable bytes by contract; a separate Rust buffer.
        unsafe { std::ptr::copy_nonoverlapping(t.as_ptr(), dst, t.len()) };
        Ok(())
    })
}

/// Copies the coefficient decode tables: 4 floats per coefficient slice into each of `scale` and
/// `offset` (`capacity` floats each, at least 4 × coefficient_slices); a slice's decoded coefficients
/// are offset + scale × the sampled (linear) texel. A raw-layer file or a short capacity is
/// ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `scale` and `offset` are NULL or point at `capacity` writable floats.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_pca_decode(
    material: *const AbtfMaterial,
    scale: *mut f32,
    offset: *mut f32,
    capacity: u32,
) -> AbtfStatus {
    status_boundary("abtf_get_pca_decode", || {
        let scale = non_null(scale, "scale")?;
        let offset = non_null(offset, "offset")?;
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let p = m
            .pca()
            .ok_or_else(|| Failure::invalid("the material stores raw layers, not a PCA"))?;
        let (s, o) = (p.decode_scale(), p.decode_offset());
        if (capacity as usize) < s.len() {
            return Err(Failure::invalid(format!(
                "capacity is {capacity}; the decode tables have {} entries",
                s.len()
            )));
        }
        // SAFETY: capacity ≥ len writable floats each, by contract.
        unsafe {
            std::ptr::copy_nonoverlapping(s.as_ptr(), scale, s.len());
            std::ptr::copy_nonoverlapping(o.as_ptr(), offset, o.len());
        }
        Ok(())
    })
}
