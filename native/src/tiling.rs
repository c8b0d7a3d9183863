//! Tiling: how a large surface's coordinates map onto a small material (issue 11; FORMAT.md § 14).
//!
//! - **plain** (no `tiling` in META) and **wrap** (`abtf tile --method wrap`): the material repeats;
//!   surface coordinates in tile units *are* material coordinates (the sampler's repeat addressing).
//! - **wang** (`abtf tile --method wang`): the material is an atlas of 4 × 4 Wang tiles with two edge
//!   colours per axis, packed after Wei (2004, "Tile-based texture mapping on graphics hardware"): the
//!   tile in atlas column `i` has left edge colour `WANG_EDGE_SEQUENCE[i]` and right edge colour
//!   `WANG_EDGE_SEQUENCE[(i + 1) % 4]` (rows likewise, bottom / top), so the sequence 0 0 1 1 is a de
//!   Bruijn cycle: all four (left, right) pairs occur once, every atlas neighbour (wrapping) has a
//!   matching edge, and the 16 tiles are every combination. A surface of tiles is laid out by hashing
//!   each tile *edge* of the surface to a colour ([`wang_edge_colour`]); a cell's four edge colours
//!   pick its atlas tile ([`wang_atlas_uv`]). Neighbouring cells share the edge, hence its colour,
//!   hence a seamless border; the layout never repeats with a period.
//!
//! This module is the specification the HLSL (`shaders/abtf_tiling.hlsl`: `AbtfWangUV`,
//! `AbtfHexTiling`) mirrors: integer
//! hashing in wrapping u32 arithmetic and the same float operations in the same order, so both pick
//! the same tile and the same atlas coordinate bit for bit (held together on lavapipe by
//! tests/gpu-shader/tests/tiling_matches_cpu.rs).

use crate::error::{Error, Result};

/// Tiles per atlas row and column.
pub const WANG_ATLAS_TILES: u32 = 4;
/// Edge colours along an atlas row (column): tile `i`'s low (left / bottom) edge has colour
/// `SEQ[i]`, its high (right / top) edge `SEQ[(i + 1) % 4]`.
pub const WANG_EDGE_SEQUENCE: [u32; 4] = [0, 0, 1, 1];
/// The packing's name in META `tiling.packing`.
pub const WANG_PACKING: &str = "wei2004-debruijn-0011";

/// How a material covers a surface larger than itself.
#[derive(Clone, Debug, PartialEq)]
pub enum Tiling {
    /// No tiling metadata, or a `wrap` tile: the material repeats.
    Repeat,
    /// A 4 × 4 atlas of Wang tiles of `tile` texels each (the material is `4 × tile` texels).
    Wang { tile: [u32; 2] },
}

impl Tiling {
    /// Parses META's `tiling` member (None: no member). `size` is the material's mip-0 size; a Wang
    /// atlas must be exactly 4 × 4 tiles of the stated size.
    pub fn from_meta(value: Option<&serde_json::Value>, size: [u32; 2]) -> Result<Tiling> {
        let Some(v) = value else {
            return Ok(Tiling::Repeat);
        };
        let bad = |what: String| Error::format(format!("META tiling: {what}"));
        let method = v
            .get("method")
            .and_then(|m| m.as_str())
            .ok_or_else(|| bad("no `method` string".into()))?;
        match method {
            "wrap" => Ok(Tiling::Repeat),
            "wang" => {
                let packing = v.get("packing").and_then(|p| p.as_str());
                if packing != Some(WANG_PACKING) {
                    return Err(Error::Unsupported(format!(
                        "META tiling: Wang packing {packing:?} (this reader knows \"{WANG_PACKING}\")"
                    )));
                }
                let pair = |key: &str| -> Result<[u32; 2]> {
                    let a = v
                        .get(key)
                        .and_then(|t| t.as_array())
                        .filter(|a| a.len() == 2)
                        .ok_or_else(|| bad(format!("`{key}` must be [x, y]")))?;
                    let n = |i: usize| {
                        a[i].as_u64()
                            .filter(|&n| n >= 1 && n <= u32::MAX as u64)
                            .map(|n| n as u32)
                            .ok_or_else(|| bad(format!("`{key}` must hold positive integers")))
                    };
                    Ok([n(0)?, n(1)?])
                };
                let colours = pair("colours")?;
                if colours != [2, 2] {
                    return Err(Error::Unsupported(format!(
                        "META tiling: {colours:?} Wang edge colours (this reader knows [2, 2])"
                    )));
                }
                let tile = pair("tile_texels")?;
                let [w, h] = size;
                if tile[0].checked_mul(WANG_ATLAS_TILES) != Some(w)
                    || tile[1].checked_mul(WANG_ATLAS_TILES) != Some(h)
                {
                    return Err(bad(format!(
                        "a Wang atlas of 4 × 4 tiles of {} × {} texels must be {} × {}; the \
                         material is {w} × {h}",
                        tile[0],
                        tile[1],
                        tile[0] as u64 * 4,
                        tile[1] as u64 * 4
                    )));
                }
                Ok(Tiling::Wang { tile })
            }
            other => Err(Error::Unsupported(format!(
                "META tiling: method \"{other}\" (this reader knows wrap and wang)"
            ))),
        }
    }

    /// Material coordinates (the sampler's u, v; repeat addressing) of surface point `p` in tile
    /// units (u = 1 is one tile: the material's `size_mm` for Repeat, one Wang tile for Wang).
    pub fn material_uv(&self, p: [f32; 2], seed: u32) -> [f32; 2] {
        match self {
            Tiling::Repeat => p,
            Tiling::Wang { .. } => wang_atlas_uv(p, seed),
        }
    }

    /// The normative members of META `tiling` for a Wang atlas of `tile`-texel tiles (FORMAT.md § 14);
    /// writers add informative ones.
    pub fn wang_meta(tile: [u32; 2]) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        m.insert("method".into(), "wang".into());
        m.insert("packing".into(), WANG_PACKING.into());
        m.insert("colours".into(), serde_json::json!([2, 2]));
        m.insert("tile_texels".into(), serde_json::json!(tile));
        m
    }
}

/// The minor version a writer declares for a `size` material whose metadata is `metadata`: 1.3 for a
/// Wang atlas (whatever its representation), `otherwise` for everything else. A malformed tiling is
/// the caller's error.
#[cfg(feature = "write")]
pub(crate) fn written_minor(
    metadata: &crate::Metadata,
    size: [u32; 2],
    otherwise: u16,
) -> Result<u16> {
    match Tiling::from_meta(metadata.extra.get("tiling"), size)
        .map_err(|e| Error::invalid(e.to_string()))?
    {
        Tiling::Wang { .. } => Ok(crate::layout::VERSION_MINOR_WANG),
        Tiling::Repeat => Ok(otherwise),
    }
}

/// A 32-bit integer hash with good avalanche (Wellons' "lowbias32"): wrapping u32 arithmetic, the
/// same in HLSL (`AbtfHash32`).
pub fn hash32(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    h
}

/// The colour (0 or 1) of a surface tile edge. `axis` 0: the vertical edge on the left of cell
/// (x, y); 1: the horizontal edge below cell (x, y). Negative cells hash as their two's complement.
pub fn wang_edge_colour(x: i32, y: i32, axis: u32, seed: u32) -> u32 {
    let h = hash32(seed ^ axis.wrapping_mul(0x9e37_79b9));
    let h = hash32(h ^ y as u32);
    let h = hash32(h ^ x as u32);
    (h >> 31) & 1
}

/// The atlas column (row) of the tile whose low edge has colour `low` and high edge `high`: the
/// inverse of [`WANG_EDGE_SEQUENCE`] (0 0 → 0, 0 1 → 1, 1 1 → 2, 1 0 → 3).
pub fn wang_atlas_index(low: u32, high: u32) -> u32 {
    2 * low + (low ^ high)
}

/// The atlas tile (column, row) a surface cell shows.
pub fn wang_cell_tile(cx: i32, cy: i32, seed: u32) -> [u32; 2] {
    let w = wang_edge_colour(cx, cy, 0, seed);
    let e = wang_edge_colour(cx.wrapping_add(1), cy, 0, seed);
    let s = wang_edge_colour(cx, cy, 1, seed);
    let n = wang_edge_colour(cx, cy.wrapping_add(1), 1, seed);
    [wang_atlas_index(w, e), wang_atlas_index(s, n)]
}

/// Atlas coordinates of surface point `p` (tile units): the cell's tile, at the point's place in the
/// cell. Float operations as in HLSL: `c = floor(p)`, `f = p - c`, `uv = (tile + f) * 0.25`.
/// Non-finite `p` gives non-finite uv (the caller refuses it, as for any uv).
pub fn wang_atlas_uv(p: [f32; 2], seed: u32) -> [f32; 2] {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return [f32::NAN, f32::NAN];
    }
    let c = [p[0].floor(), p[1].floor()];
    // Saturating casts, as HLSL's float → int conversion of an in-range value; beyond ±2³¹ tiles the
    // cell index saturates (the CPU and the shader agree on both: the harness tests in range).
    let tile = wang_cell_tile(c[0] as i32, c[1] as i32, seed);
    let q = 1.0 / WANG_ATLAS_TILES as f32;
    [
        (tile[0] as f32 + (p[0] - c[0])) * q,
        (tile[1] as f32 + (p[1] - c[1])) * q,
    ]
}

/// Hex-lattice vertices per tile unit along x before skewing (Mikkelsen 2022's default rate, 2√3).
pub const HEX_DENSITY: f32 = 3.464_101_6;
/// Exponent sharpening the barycentric blend weights (Mikkelsen's contrast fall-off, fixed): the
/// larger, the less of the surface is a three-way blend. Computed as (w²)².
pub const HEX_SHARPNESS: i32 = 4;

/// Stochastic hex tiling of a plain (repeating) material (Mikkelsen 2022, "Practical Real-Time
/// Hex-Tiling"; the `ABTF_TILING_HEX` keyword, `AbtfHexTaps` in HLSL): surface point `p` (tile units)
/// lies in a triangle of a skewed hex lattice; each of its three vertices offsets the material by its
/// own hashed amount, and the three samples blend by sharpened barycentric weights that sum to 1 and
/// vanish where a vertex leaves the triangle, so the result is continuous. The offsets are the same
/// for every layer, so each light direction's image is the same blend of the same three texels: the
/// angular response is a blend of (up to) three measured lobes, never a mix of directions.
///
/// Returns (material uv, weight) for the three vertices. Non-finite `p`: NaN coordinates.
pub fn hex_taps(p: [f32; 2], seed: u32) -> [([f32; 2], f32); 3] {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return [([f32::NAN; 2], 0.0); 3];
    }
    let st = [p[0] * HEX_DENSITY, p[1] * HEX_DENSITY];
    // Skew: the lattice of equilateral triangles as the integer grid (x − y/√3, 2y/√3).
    let sk = [st[0] - 0.577_350_26 * st[1], 1.154_700_5 * st[1]];
    let base = [sk[0].floor(), sk[1].floor()];
    let fx = sk[0] - base[0];
    let fy = sk[1] - base[1];
    let fz = 1.0 - fx - fy;
    // Upper (s = 1) or lower (s = 0) triangle of the skewed cell.
    let s = if fz < 0.0 { 1.0f32 } else { 0.0 };
    let s2 = 2.0 * s - 1.0;
    let w = [-fz * s2, s - fy * s2, s - fx * s2];
    let (bx, by) = (base[0] as i32, base[1] as i32);
    let si = s as i32;
    let verts = [
        [bx + si, by + si],
        [bx + si, by + 1 - si],
        [bx + 1 - si, by + si],
    ];
    // w⁴ as (w²)², the operations HLSL does (HEX_SHARPNESS = 4).
    // The material repeats with period 1: offsetting the fractional part keeps the coordinate small
    // (precision) on a large surface, and samples the same texels.
    let pf = [p[0] - p[0].floor(), p[1] - p[1].floor()];
    let sharp = w.map(|x| {
        let q = x.max(0.0) * x.max(0.0);
        q * q
    });
    let sum = sharp[0] + sharp[1] + sharp[2];
    let mut out = [([0.0f32; 2], 0.0f32); 3];
    for k in 0..3 {
        let o = hex_offset(verts[k][0], verts[k][1], seed);
        out[k] = ([pf[0] + o[0], pf[1] + o[1]], sharp[k] / sum);
    }
    out
}

/// A lattice vertex's material offset, each coordinate in [0, 1) (a multiple of 2⁻²⁴: exact in f32).
pub fn hex_offset(vx: i32, vy: i32, seed: u32) -> [f32; 2] {
    let h = hash32(hash32(hash32(seed ^ 0x68e3_1da4) ^ vy as u32) ^ vx as u32);
    let g = hash32(h ^ 0x1b87_3593);
    let unit = 1.0 / 16_777_216.0;
    [(h >> 8) as f32 * unit, (g >> 8) as f32 * unit]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_packing_holds_every_edge_pair_once_and_wraps_with_matching_edges() {
        let mut seen = [[false; 2]; 2];
        for i in 0..4 {
            let (lo, hi) = (WANG_EDGE_SEQUENCE[i], WANG_EDGE_SEQUENCE[(i + 1) % 4]);
            assert!(!seen[lo as usize][hi as usize]);
            seen[lo as usize][hi as usize] = true;
            assert_eq!(wang_atlas_index(lo, hi), i as u32);
        }
    }

    #[test]
    fn neighbouring_cells_agree_on_their_shared_edge() {
        for seed in [0u32, 7, 0xdead_beef] {
            for cy in -20..20 {
                for cx in -20..20 {
                    let [i, j] = wang_cell_tile(cx, cy, seed);
                    let [ri, _] = wang_cell_tile(cx + 1, cy, seed);
                    let [_, uj] = wang_cell_tile(cx, cy + 1, seed);
                    // This cell's right colour is the right neighbour's left colour.
                    assert_eq!(
                        WANG_EDGE_SEQUENCE[(i as usize + 1) % 4],
                        WANG_EDGE_SEQUENCE[ri as usize]
                    );
                    assert_eq!(
                        WANG_EDGE_SEQUENCE[(j as usize + 1) % 4],
                        WANG_EDGE_SEQUENCE[uj as usize]
                    );
                }
            }
        }
    }

    #[test]
    fn every_tile_is_used_about_equally_and_the_seed_changes_the_layout() {
        let mut count = [0u32; 16];
        let mut differ = 0;
        for cy in 0..64 {
            for cx in 0..64 {
                let [i, j] = wang_cell_tile(cx, cy, 3);
                count[(j * 4 + i) as usize] += 1;
                differ += (wang_cell_tile(cx, cy, 4) != [i, j]) as u32;
            }
        }
        // 4096 cells / 16 tiles = 256 expected each.
        assert!(count.iter().all(|&c| (180..=330).contains(&c)), "{count:?}");
        assert!(differ > 3000, "{differ}");
    }

    #[test]
    fn atlas_coordinates_stay_inside_the_cells_tile() {
        let t = Tiling::Wang { tile: [8, 8] };
        for &(x, y) in &[
            (0.0f32, 0.0f32),
            (0.999, 0.5),
            (-0.25, 3.75),
            (1e4 + 0.5, -1e4),
        ] {
            let uv = t.material_uv([x, y], 9);
            let [i, j] = wang_cell_tile(x.floor() as i32, y.floor() as i32, 9);
            assert!(
                (uv[0] * 4.0 - i as f32 - (x - x.floor())).abs() < 1e-3,
                "{uv:?}"
            );
            assert!(
                (uv[1] * 4.0 - j as f32 - (y - y.floor())).abs() < 1e-3,
                "{uv:?}"
            );
        }
        assert!(wang_atlas_uv([f32::NAN, 0.0], 0)[0].is_nan());
        assert_eq!(Tiling::Repeat.material_uv([3.5, -2.0], 1), [3.5, -2.0]);
    }

    #[test]
    fn hex_weights_sum_to_one_and_vary_continuously() {
        let mut prev: Option<[([f32; 2], f32); 3]> = None;
        for i in 0..20_000 {
            let p = [i as f32 * 0.000_37 - 3.0, 1.7 - i as f32 * 0.000_11];
            let taps = hex_taps(p, 11);
            let sum: f32 = taps.iter().map(|t| t.1).sum();
            assert!((sum - 1.0).abs() < 1e-5, "{sum}");
            assert!(taps.iter().all(|t| t.1 >= 0.0));
            // The blend of a smooth field (u + v of the offsets' fractional parts would jump, so
            // use the weights themselves per offset): where the set of vertices changes, the vertex
            // leaving has weight ~0.
            if let Some(q) = prev {
                for t in &taps {
                    // The same offset vertex: the same uv modulo the material's period 1.
                    let near = |a: f32, b: f32| ((a - b) - (a - b).round()).abs() < 1e-2;
                    let same = q
                        .iter()
                        .any(|u| near(u.0[0], t.0[0]) && near(u.0[1], t.0[1]));
                    assert!(same || t.1 < 1e-3, "a vertex appeared with weight {}", t.1);
                }
            }
            prev = Some(taps);
        }
        assert!(hex_taps([f32::INFINITY, 0.0], 0)[0].0[0].is_nan());
    }

    #[test]
    fn meta_parsing_checks_method_packing_colours_and_size() {
        let j = |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap();
        assert_eq!(Tiling::from_meta(None, [8, 8]).unwrap(), Tiling::Repeat);
        let ok = j(
            r#"{"method":"wang","packing":"wei2004-debruijn-0011","colours":[2,2],"tile_texels":[8,6]}"#,
        );
        assert_eq!(
            Tiling::from_meta(Some(&ok), [32, 24]).unwrap(),
            Tiling::Wang { tile: [8, 6] }
        );
        // What writers put there is exactly the normative form.
        let normative = serde_json::Value::Object(Tiling::wang_meta([8, 6]));
        assert_eq!(normative, ok);
        let e = Tiling::from_meta(Some(&ok), [32, 25]).unwrap_err();
        assert!(e.to_string().contains("must be 32 × 24"), "{e}");
        let e = Tiling::from_meta(Some(&j(r#"{"method":"hex"}"#)), [32, 32]).unwrap_err();
        assert!(matches!(e, Error::Unsupported(_)), "{e}");
        let three = j(
            r#"{"method":"wang","packing":"wei2004-debruijn-0011","colours":[3,3],"tile_texels":[8,8]}"#,
        );
        assert!(Tiling::from_meta(Some(&three), [32, 32]).is_err());
        let e = Tiling::from_meta(Some(&j(r#"{"method":"wang","packing":"wei2004-debruijn-0011","colours":[2,2],"tile_texels":[0,8]}"#)), [32, 32]).unwrap_err();
        assert!(e.to_string().contains("positive"), "{e}");
        let e = Tiling::from_meta(Some(&j(r#"{"nothing":1}"#)), [32, 32]).unwrap_err();
        assert!(e.to_string().contains("method"), "{e}");
    }
}
