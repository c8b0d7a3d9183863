// abtf_tiling.hlsl — how a large surface's coordinates map onto an ABTF material: a Wang tile atlas laid
// out without repeats (abtf tile --method wang), or stochastic hex tiling of a repeating material.
//
// Specification: native/src/tiling.rs (the one definition) and native/FORMAT.md § 14. This file mirrors
// it operation for operation — integer hashing in wrapping uint arithmetic, the same float operations
// in the same order (`precise`, so no compiler contracts them into fused multiply-adds) — so the CPU
// reference and the shader pick the same tile and the same atlas coordinate bit for bit;
// tests/gpu-shader/tests/tiling_matches_cpu.rs holds them together on lavapipe.
//
// Units: `p` is a surface point in tile units (1 = one surface tile: for a Wang atlas one of its 4 × 4
// tiles, otherwise the whole material). Results are the material uv the layers are sampled at (REPEAT
// addressing), as in abtf.hlsl. The same uv (or the same three uvs and weights) serve every layer, so the
// angular lookup is untouched: each light direction sees the same texel, or the same blend of texels.
//
// Derivatives: a Wang atlas uv jumps at every cell border, so take the mip from the surface point's
// derivatives (AbtfTiledUvDerivatives) rather than from ddx/ddy of the atlas uv.
//
// No includes, no Unity macros: compiles standalone with glslang and with FXC/DXC inside Unity.

#ifndef ABTF_TILING_INCLUDED
#define ABTF_TILING_INCLUDED

// Tiles per atlas row and column (WANG_ATLAS_TILES).
#define ABTF_WANG_ATLAS_TILES 4
// Hex lattice density (HEX_DENSITY, 2√3) and the blend sharpening exponent (HEX_SHARPNESS = 4).
#define ABTF_HEX_DENSITY 3.4641016

// Wellons' lowbias32 (tiling::hash32).
uint AbtfHash32(uint h)
{
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}

// The colour (0 or 1) of a surface tile edge: axis 0 the vertical edge left of cell (x, y), axis 1 the
// horizontal edge below it (tiling::wang_edge_colour).
uint AbtfWangEdgeColour(int x, int y, uint axis, uint seed)
{
    uint h = AbtfHash32(seed ^ (axis * 0x9e3779b9u));
    h = AbtfHash32(h ^ asuint(y));
    h = AbtfHash32(h ^ asuint(x));
    return (h >> 31) & 1u;
}

// The atlas column (row) of the tile with low edge colour `lo` and high edge colour `hi`: the inverse of
// the packing's edge sequence 0 0 1 1 (tiling::wang_atlas_index).
uint AbtfWangAtlasIndex(uint lo, uint hi)
{
    return 2u * lo + (lo ^ hi);
}

// The atlas tile (column, row) surface cell `c` shows (tiling::wang_cell_tile).
uint2 AbtfWangCellTile(int2 c, uint seed)
{
    uint w = AbtfWangEdgeColour(c.x, c.y, 0u, seed);
    uint e = AbtfWangEdgeColour(c.x + 1, c.y, 0u, seed);
    uint s = AbtfWangEdgeColour(c.x, c.y, 1u, seed);
    uint n = AbtfWangEdgeColour(c.x, c.y + 1, 1u, seed);
    return uint2(AbtfWangAtlasIndex(w, e), AbtfWangAtlasIndex(s, n));
}

// Atlas uv of surface point `p` (tiling::wang_atlas_uv): the cell's tile, at the point's place in it.
float2 AbtfWangUV(float2 p, uint seed)
{
    precise float2 c = floor(p);
    uint2 tile = AbtfWangCellTile(int2(c), seed);
    precise float2 f = p - c;
    precise float2 uv = (float2(tile) + f) * 0.25;
    return uv;
}

// The three samples of stochastic hex tiling (tiling::hex_taps).
struct AbtfHexTaps
{
    float2 uv[3];
    float weight[3];
};

// A lattice vertex's material offset, each coordinate in [0, 1) (tiling::hex_offset).
float2 AbtfHexOffset(int2 v, uint seed)
{
    uint h = AbtfHash32(AbtfHash32(AbtfHash32(seed ^ 0x68e31da4u) ^ asuint(v.y)) ^ asuint(v.x));
    uint g = AbtfHash32(h ^ 0x1b873593u);
    return float2((float)(h >> 8), (float)(g >> 8)) * (1.0 / 16777216.0);
}

// Stochastic hex tiling of a repeating material (Mikkelsen 2022): p lies in a triangle of a skewed hex
// lattice; its three vertices offset the material by their own hashed amounts and blend by sharpened
// barycentric weights that sum to 1 and vanish where a vertex leaves the triangle.
AbtfHexTaps AbtfHexTiling(float2 p, uint seed)
{
    precise float2 st = p * ABTF_HEX_DENSITY;
    precise float2 sk = float2(st.x - 0.57735026 * st.y, 1.1547005 * st.y);
    precise float2 base = floor(sk);
    precise float fx = sk.x - base.x;
    precise float fy = sk.y - base.y;
    precise float fz = 1.0 - fx - fy;
    float s = fz < 0.0 ? 1.0 : 0.0;
    precise float s2 = 2.0 * s - 1.0;
    precise float w0 = -fz * s2;
    precise float w1 = s - fy * s2;
    precise float w2 = s - fx * s2;
    int2 b = int2(base);
    int si = (int)s;
    int2 v[3] = { int2(b.x + si, b.y + si), int2(b.x + si, b.y + 1 - si), int2(b.x + 1 - si, b.y + si) };
    float w[3] = { w0, w1, w2 };
    precise float sharp[3];
    [unroll] for (uint k = 0; k < 3; ++k)
    {
        precise float x = max(w[k], 0.0);
        precise float q = x * x;
        sharp[k] = q * q;
    }
    precise float sum = sharp[0] + sharp[1] + sharp[2];
    // The material repeats with period 1: offsetting the fractional part keeps uv small (precision).
    precise float2 pf = p - floor(p);
    AbtfHexTaps t;
    [unroll] for (uint j = 0; j < 3; ++j)
    {
        precise float2 uv = pf + AbtfHexOffset(v[j], seed);
        t.uv[j] = uv;
        t.weight[j] = sharp[j] / sum;
    }
    return t;
}

// The derivatives of the material uv a tiled lookup samples, from those of the surface point (tile
// units): a Wang atlas tile is a quarter of the material per axis; hex tiling and plain repetition keep
// them. Use these for the mip (the hardware's own derivatives of a Wang uv jump at cell borders).
float2 AbtfTiledUvDerivatives(float2 dP, bool wang)
{
    return wang ? dP * 0.25 : dP;
}

#endif // ABTF_TILING_INCLUDED
