//! How a material covers a surface larger than itself (FORMAT.md § 14, `abtf_core::tiling`): a Wang tile
//! atlas, which the shaders lay out with `AbtfWangUV` (keyword ABTF_TILING_WANG), or a repeating
//! material, which they may tile stochastically (ABTF_TILING_HEX).

use super::boundary::{non_null, status_boundary, AbtfStatus};
use super::material::{material_ref, AbtfMaterial};
use abtf_core::tiling::{wang_atlas_uv, Tiling, WANG_ATLAS_TILES};

/// `AbtfTilingInfo.method`: an ordinary (or `abtf tile --method wrap`) material; it repeats.
pub const ABTF_TILING_REPEAT: u32 = 0;
/// `AbtfTilingInfo.method`: a 4 × 4 atlas of Wang tiles (format 1.3).
pub const ABTF_TILING_WANG: u32 = 1;

/// How the material tiles (`abtf_get_tiling`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfTilingInfo {
    /// ABTF_TILING_REPEAT (0) or ABTF_TILING_WANG (1).
    pub method: u32,
    /// Tiles per atlas row and column: 4 for a Wang atlas (surface tile units = material uv × 4), 1
    /// otherwise.
    pub atlas_tiles: u32,
    /// One surface tile, texels (the whole material unless Wang).
    pub tile_width: u32,
    pub tile_height: u32,
}

/// Fills `*out_info` with how the material tiles.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_info` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_tiling(
    material: *const AbtfMaterial,
    out_info: *mut AbtfTilingInfo,
) -> AbtfStatus {
    status_boundary("abtf_get_tiling", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfTilingInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let info = match m.tiling() {
            Tiling::Wang { tile } => AbtfTilingInfo {
                method: ABTF_TILING_WANG,
                atlas_tiles: WANG_ATLAS_TILES,
                tile_width: tile[0],
                tile_height: tile[1],
            },
            Tiling::Repeat => AbtfTilingInfo {
                method: ABTF_TILING_REPEAT,
                atlas_tiles: 1,
                tile_width: m.width(),
                tile_height: m.height(),
            },
        };
        // SAFETY: as above.
        unsafe { out.write(info) };
        Ok(())
    })
}

/// The Wang atlas uv of surface point `p` (tile units) for layout `seed`: the CPU reference of the
/// shaders' `AbtfWangUV` (bit for bit). `p` and `out_uv` hold 2 floats.
///
/// # Safety
/// Pointers follow the alignment rule. `p` is NULL or points at 2 readable floats, `out_uv` at 2
/// writable ones.
#[no_mangle]
pub unsafe extern "C" fn abtf_wang_atlas_uv(
    p: *const f32,
    seed: u32,
    out_uv: *mut f32,
) -> AbtfStatus {
    status_boundary("abtf_wang_atlas_uv", || {
        let p = non_null(p, "p")?;
        let out = non_null(out_uv, "out_uv")?;
        // SAFETY: 2 readable floats by contract.
        let q = unsafe { [*p, *p.add(1)] };
        let uv = wang_atlas_uv(q, seed);
        // SAFETY: 2 writable floats by contract.
        unsafe {
            out.write(uv[0]);
            out.add(1).write(uv[1]);
        }
        Ok(())
    })
}
