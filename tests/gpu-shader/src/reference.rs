//! The CPU reference through the exported C ABI (`abtf_open`, `abtf_lookup`,
//! `abtf_evaluate_with_falloff`), and how far a direction is from a nearest-mode decision boundary.

use crate::Result;
use abtf::lookup::direction_angles;
use abtf::AngleGrid;
use abtf_ffi::ffi::{
    abtf_close, abtf_evaluate_with_falloff, abtf_lookup, abtf_lookup_wide, abtf_open, AbtfFalloff,
    AbtfLookup, AbtfLookupWide, AbtfMaterial, AbtfStatus,
};
use std::ffi::CString;
use std::path::Path;

/// A material opened through the C ABI; closed on drop.
pub struct CpuMaterial {
    ptr: *mut AbtfMaterial,
}

impl CpuMaterial {
    pub fn open(path: &Path) -> Result<Self> {
        let c = CString::new(path.to_str().ok_or("non-UTF-8 path")?).map_err(|e| e.to_string())?;
        let mut ptr = std::ptr::null_mut();
        // SAFETY: a NUL-terminated path and a writable out pointer.
        let st = unsafe { abtf_open(c.as_ptr(), &mut ptr) };
        if st != AbtfStatus::Ok {
            return Err(format!("abtf_open({}) = {st:?}", path.display()));
        }
        Ok(CpuMaterial { ptr })
    }

    /// `abtf_lookup`: the status and the (zeroed on failure) taps.
    pub fn lookup(&self, light: [f32; 3], mode: u32) -> (AbtfStatus, AbtfLookup) {
        let mut out = AbtfLookup::default();
        // SAFETY: a live material, 3 readable floats, a writable out struct.
        let st = unsafe { abtf_lookup(self.ptr, light.as_ptr(), mode, &mut out) };
        (st, out)
    }

    /// `abtf_lookup_wide` (mode 2): the status and the (zeroed on failure) taps.
    pub fn lookup_wide(&self, light: [f32; 3]) -> (AbtfStatus, AbtfLookupWide) {
        let mut out = AbtfLookupWide::default();
        // SAFETY: a live material, 3 readable floats, a writable out struct.
        let st = unsafe { abtf_lookup_wide(self.ptr, light.as_ptr(), 2, &mut out) };
        (st, out)
    }

    /// `abtf_evaluate_with_falloff`: the status and the (zeroed on failure) linear RGB.
    pub fn evaluate(
        &self,
        uv: [f32; 2],
        light: [f32; 3],
        view: [f32; 3],
        mode: u32,
        falloff: [f32; 2],
    ) -> (AbtfStatus, [f32; 3]) {
        let mut rgb = [f32::NAN; 3];
        let f = AbtfFalloff {
            strength: falloff[0],
            exponent: falloff[1],
        };
        // SAFETY: a live material, readable inputs, 3 writable floats.
        let st = unsafe {
            abtf_evaluate_with_falloff(
                self.ptr,
                uv[0],
                uv[1],
                light.as_ptr(),
                view.as_ptr(),
                mode,
                &f,
                rgb.as_mut_ptr(),
            )
        };
        (st, rgb)
    }
}

impl Drop for CpuMaterial {
    fn drop(&mut self) {
        // SAFETY: opened by abtf_open, closed once.
        unsafe { abtf_close(self.ptr) };
    }
}

/// How far (degrees, in the reference's f64 angles) `light` is from a place where Nearest changes its
/// answer: a θ midpoint between adjacent nodes (the pole node at 0 and the ring nodes), or — when a
/// ring is chosen — a φ midpoint between adjacent azimuths, across the seam too. `None` when the light
/// gives no taps or Nearest cannot flip (one node in θ and one φ).
pub fn nearest_tie_distance(grid: &AngleGrid, light: [f32; 3]) -> Option<f64> {
    let a = direction_angles(light, "light").ok()??;
    let theta: Vec<f64> = grid.theta_deg().iter().map(|&t| t as f64).collect();
    let mut nodes = vec![0.0];
    nodes.extend(theta.iter().copied().filter(|&t| t > 0.0));
    let mut best = f64::INFINITY;
    for w in nodes.windows(2) {
        best = best.min((a.theta_deg - 0.5 * (w[0] + w[1])).abs());
    }
    let pole_chosen = nodes.len() == 1 || a.theta_deg <= 0.5 * nodes[1];
    let phi: Vec<f64> = grid.phi_deg().iter().map(|&p| p as f64).collect();
    if !pole_chosen && phi.len() > 1 {
        let n = phi.len();
        let mut mids: Vec<f64> = phi.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        mids.push((0.5 * (phi[n - 1] + phi[0] + 360.0)).rem_euclid(360.0));
        for m in mids {
            let d = (a.phi_deg - m).rem_euclid(360.0);
            best = best.min(d.min(360.0 - d));
        }
    }
    best.is_finite().then_some(best)
}
