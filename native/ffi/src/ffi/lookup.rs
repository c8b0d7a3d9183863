//! The θ/φ lookup through the C ABI: which nodes of the angle grid a light direction selects, and with
//! which weights (native/src/lookup.rs holds the rules).

use super::boundary::{non_null, status_boundary, vec3, AbtfStatus, Failure, FfiResult};
use super::material::{material_ref, AbtfMaterial};
use abtf_core::lookup::{Interpolation, Taps};

/// How to blend the measured images for a light direction (see native/src/lookup.rs for the rules).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfInterpolation {
    /// One image: the nearest node in (θ, φ).
    Nearest = 0,
    /// Up to four images: linear in θ between rings, linear in φ within each ring.
    Bilinear = 1,
    /// Up to sixteen images: Catmull-Rom in θ (4 nodes) and φ (4 azimuths), each stage clamped to its
    /// two bracketing values so the result never leaves the range of its samples. Its taps need
    /// `abtf_lookup_wide` (`abtf_lookup` refuses this mode); `abtf_evaluate` takes it.
    CatmullRom = 2,
}

/// An `AbtfInterpolation` value passed in from C (checked: an unknown value is
/// ABTF_STATUS_INVALID_ARGUMENT).
pub type AbtfInterpolationCode = u32;

/// The grid nodes and weights a light direction selects (`abtf_lookup`). The colour is
/// Σ weights[i] · value(nodes[i]) over i < count; unused slots have node 0 and weight 0. For a raw file
/// node i's value is stored layer i; for a PCA it is reconstructed from the coefficient slices and the
/// basis at that node (`abtf_get_pca_info`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfLookup {
    /// Used slots, 0..=4 (0 for a light at or below the horizon).
    pub count: u32,
    /// Node indices, into 0..`AbtfInfo::node_count` (not slices of a PCA file).
    pub nodes: [u32; 4],
    /// Weights, ≥ 0; they sum to 1, except in the grazing fade past the last ring (where they sum to
    /// the fade factor) and below the horizon (0).
    pub weights: [f32; 4],
}

impl From<Taps> for AbtfLookup {
    fn from(t: Taps) -> Self {
        AbtfLookup {
            count: t.count,
            nodes: t.nodes,
            weights: t.weights,
        }
    }
}

/// The Catmull-Rom taps (`abtf_lookup_wide`): up to 4 rows (θ nodes) × 4 columns (azimuths). The colour
/// is **not** a plain weighted sum; per RGB channel:
/// 1. each row r < rows: if bit r of `pole_row_mask` is set, the sample of `nodes[r * 4]` (the pole
///    node); else if cols is 1, the sample of `nodes[r * 4]`; else
///    R_r = Σ_c col_weights[c] · sample(nodes[r * 4 + c]), clamped to [min, max] of the samples of
///    columns 1 and 2;
/// 2. if rows is 4: V = Σ_r row_weights[r] · R_r, clamped to [min, max] of R_1 and R_2; if rows is 1:
///    V = R_0;
/// 3. the colour is scale · V.
///
/// So it never leaves the range of the (up to) 2 × 2 bracketing samples. A row that repeats the row
/// before it (same nodes: the clamped ends of θ) need not be sampled again. Unused entries are 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfLookupWide {
    /// Rows used: 0 (light at or below the horizon), 1 (grazing past the last ring, or a file with only
    /// a θ = 0 ring) or 4 (rows 1 and 2 bracket θ).
    pub rows: u32,
    /// Columns used: 0 (no rows), 1 (a file with one φ) or 4 (columns 1 and 2 bracket φ).
    pub cols: u32,
    /// Bit r set: row r is the pole node (its nodes are the pole node; its value is that sample).
    pub pole_row_mask: u32,
    /// Node indices (into 0..`AbtfInfo::node_count`), `nodes[r * 4 + c]`.
    pub nodes: [u32; 16],
    /// Catmull-Rom weights of the rows; may be negative; sum to 1.
    pub row_weights: [f32; 4],
    /// Catmull-Rom weights of the columns (the same for every ring row); may be negative; sum to 1.
    pub col_weights: [f32; 4],
    /// Factor applied last: the grazing fade past the last ring (1 inside the rings, 0 with no rows).
    pub scale: f32,
}

impl From<abtf_core::lookup::WideTaps> for AbtfLookupWide {
    fn from(t: abtf_core::lookup::WideTaps) -> Self {
        AbtfLookupWide {
            rows: t.rows,
            cols: t.cols,
            pole_row_mask: t.pole_rows,
            nodes: t.nodes,
            row_weights: t.row_weights,
            col_weights: t.col_weights,
            scale: t.scale,
        }
    }
}

/// `abtf_lookup` for a material split over several texture arrays (`abtf_array_split`): each tap as
/// (array, slice inside it) and weight. Unused slots are 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfSplitLookup {
    /// Used slots, 0..=4.
    pub count: u32,
    /// The texture array of each tap.
    pub arrays: [u32; 4],
    /// The slice inside that array.
    pub slices: [u32; 4],
    /// Weights, as in `AbtfLookup`.
    pub weights: [f32; 4],
}

pub(crate) fn interpolation(mode: AbtfInterpolationCode) -> FfiResult<Interpolation> {
    Interpolation::from_code(mode).ok_or_else(|| {
        Failure::invalid(format!(
            "mode {mode} is not an AbtfInterpolation (0 = NEAREST, 1 = BILINEAR, 2 = CATMULL_ROM)"
        ))
    })
}

/// A mode whose taps fit `AbtfLookup` (4 slots): not CATMULL_ROM.
pub(crate) fn four_tap_interpolation(mode: AbtfInterpolationCode) -> FfiResult<Interpolation> {
    match interpolation(mode)? {
        Interpolation::CatmullRom => Err(Failure::invalid(
            "mode 2 (CATMULL_ROM) gives up to 16 taps, more than AbtfLookup holds: use abtf_lookup_wide",
        )),
        m => Ok(m),
    }
}

/// The grid nodes and weights for a tangent-space light direction `light_ts` (3 floats: x along u, y
/// along v, z along the normal; any non-zero finite length). The indices are nodes (0..node_count of
/// `AbtfInfo`), for every representation; for a raw file node i is stored layer i. A light at or below the horizon gives count 0.
/// `mode` is an `AbtfInterpolation` value. A zero, NaN or infinite direction or an unknown mode is
/// ABTF_STATUS_INVALID_ARGUMENT; on any failure `*out_lookup` is all zeros.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `light_ts` is NULL or points at 3 floats; `out_lookup` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_lookup(
    material: *const AbtfMaterial,
    light_ts: *const f32,
    mode: AbtfInterpolationCode,
    out_lookup: *mut AbtfLookup,
) -> AbtfStatus {
    status_boundary("abtf_lookup", || {
        let out = non_null(out_lookup, "out_lookup")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfLookup::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: NULL or 3 floats by contract.
        let light = unsafe { vec3(light_ts, "light_ts")? };
        let mode = four_tap_interpolation(mode)?;
        let taps = m.lookup(light, mode)?;
        // SAFETY: as above.
        unsafe { out.write(taps.into()) };
        Ok(())
    })
}

/// The Catmull-Rom taps (mode 2, ABTF_INTERPOLATION_CATMULL_ROM) for a tangent-space light direction
/// `light_ts` (3 floats, any non-zero finite length); see `AbtfLookupWide` for how to blend them. `mode`
/// must be ABTF_INTERPOLATION_CATMULL_ROM (the other modes' taps come from `abtf_lookup`). A light at
/// or below the horizon gives rows 0. A zero, NaN or infinite direction or another mode is
/// ABTF_STATUS_INVALID_ARGUMENT; on any failure `*out_lookup` is all zeros.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `light_ts` is NULL or points at 3 floats; `out_lookup` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_lookup_wide(
    material: *const AbtfMaterial,
    light_ts: *const f32,
    mode: AbtfInterpolationCode,
    out_lookup: *mut AbtfLookupWide,
) -> AbtfStatus {
    status_boundary("abtf_lookup_wide", || {
        let out = non_null(out_lookup, "out_lookup")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfLookupWide::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: NULL or 3 floats by contract.
        let light = unsafe { vec3(light_ts, "light_ts")? };
        if interpolation(mode)? != Interpolation::CatmullRom {
            return Err(Failure::invalid(format!(
                "mode {mode}: abtf_lookup_wide serves CATMULL_ROM (2); use abtf_lookup for the others"
            )));
        }
        let taps = m.grid().lookup_wide(light)?;
        // SAFETY: as above.
        unsafe { out.write(taps.into()) };
        Ok(())
    })
}

/// `abtf_lookup` for a material split at `max_layers_per_array` layers per texture array (as given to
/// `abtf_array_split`; 0 means one array): each tap comes back as (array, slice). Errors as for
/// `abtf_lookup`; on any failure `*out_lookup` is all zeros. Only for raw files, where node i is stored
/// layer i: on a PCA file (texel format 16 / 17) a node is no stored slice, and this is
/// ABTF_STATUS_INVALID_ARGUMENT (sample every coefficient slice and the basis; `abtf_get_pca_info`).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `light_ts` is NULL or points at 3 floats; `out_lookup` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_lookup_split(
    material: *const AbtfMaterial,
    light_ts: *const f32,
    mode: AbtfInterpolationCode,
    max_layers_per_array: u32,
    out_lookup: *mut AbtfSplitLookup,
) -> AbtfStatus {
    status_boundary("abtf_lookup_split", || {
        let out = non_null(out_lookup, "out_lookup")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfSplitLookup::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: NULL or 3 floats by contract.
        let light = unsafe { vec3(light_ts, "light_ts")? };
        let mode = four_tap_interpolation(mode)?;
        if m.pca().is_some() {
            return Err(Failure::invalid(
                "the material is a PCA: its lookup names grid nodes, which are not stored slices, so                  there is no (array, slice) per tap; read every coefficient slice and the basis                  (abtf_get_pca_info) instead",
            ));
        }
        let split = abtf_core::array_split::ArraySplit::new(m.slice_count(), max_layers_per_array)?;
        let taps = m.lookup(light, mode)?;
        let mut r = AbtfSplitLookup {
            count: taps.count,
            weights: taps.weights,
            ..AbtfSplitLookup::default()
        };
        for (i, (layer, _)) in taps.iter().enumerate() {
            (r.arrays[i], r.slices[i]) = split.locate(layer)?;
        }
        // SAFETY: as above.
        unsafe { out.write(r) };
        Ok(())
    })
}
