// abtf_pca.hlsl — reconstruction of ABTF materials stored as a PCA (native/FORMAT.md § 12), on top of the
// lookup in abtf.hlsl. Specification: native/src/pca/mod.rs (`PcaBasis::interpolate`, `reconstruct`,
// `basis_coord`) and Material::evaluate; tests/gpu-shader holds this file to it on lavapipe.
//
// The includer's contract: everything abtf.hlsl asks for (ABTF_THETA, ABTF_PHI), then
// - the coefficient slices in a Texture2DArray (k / 2 slices; RGBA16F, or RGBA8 UNORM with decode
//   tables), sampled like layers (linear, REPEAT);
// - the basis in a Texture2DArray of k / 4 RGBA16F slices, (phiCount + 1) × basisRows texels, sampled
//   with a linear, CLAMP_TO_EDGE sampler (φ wraps through the file's duplicated first column);
// - an AbtfPcaParams with k, the texture size and the decode tables (abtf_get_pca_info,
//   abtf_get_pca_decode).
//
// Cost per pixel: k / 2 coefficient samples (once, shared by every light); per light: the lookup, one
// hardware-bilinear basis sample per 4 functions (k / 4), and 2k multiply-adds.

#ifndef ABTF_PCA_INCLUDED
#define ABTF_PCA_INCLUDED

#include "abtf.hlsl"

// Most basis functions a variant handles: 16 unless the includer defines it (up to 64, a multiple of
// 4). The loops unroll to this bound with uniform guards, so a variant for 64 costs more per light than
// one for 16 even on k = 4 materials: compile the smallest that fits the materials in use.
#ifndef ABTF_PCA_MAX_BASIS
#define ABTF_PCA_MAX_BASIS 16
#endif
// Decode-table entries in AbtfPcaParams: room for k = 64 in every variant (one constant-buffer layout).
#define ABTF_PCA_TABLE 32

struct AbtfPcaParams
{
    uint basisCount; // k: 4, 8, 12 or 16
    uint basisRows;  // 1 + rings with θ > 0
    uint basisCols;  // phiCount + 1
    uint pad;
    float4 decodeScale[ABTF_PCA_TABLE];  // per coefficient slice: decoded = offset + scale × texel
    float4 decodeOffset[ABTF_PCA_TABLE];
};

// Decoded coefficients of one pixel: [0, k/4) luminance, [k/4, k/2) (Co0, Co1, Cg0, Cg1) pairs.
struct AbtfPcaCoefficients
{
    float4 c[ABTF_PCA_MAX_BASIS / 2];
};

// The basis at one light direction: b[s] holds functions 4s … 4s + 3.
struct AbtfPcaBasisValues
{
    float4 b[ABTF_PCA_MAX_BASIS / 4];
};

// Where the taps sit in the basis texture: a 2 × 2 neighbourhood at (col + 0.5 + colFrac,
// row + 0.5 + rowFrac) texels, times `scale` (the taps' weight sum). valid is false for no weight.
struct AbtfPcaCoord
{
    float2 uv;
    float scale;
    bool valid;
};

uint AbtfPcaRowOf(uint layer, AbtfGrid grid, uint firstRing)
{
    if (layer >= grid.poleLayer)
        return 0u;
    uint t = layer / max(grid.phiCount, 1u);
    return t < firstRing ? 0u : t - firstRing + 1u;
}

// The basis-texture coordinate of Nearest / Bilinear taps (the pole first, then per ring the azimuth
// pair in bracket order). Mirrors abtf::pca::basis_coord.
AbtfPcaCoord AbtfPcaBasisCoord(AbtfTaps taps, AbtfGrid grid, AbtfPcaParams p)
{
    AbtfPcaCoord o;
    o.uv = float2(0.0, 0.0);
    o.scale = 0.0;
    o.valid = false;
    uint firstRing = ABTF_THETA(0) == 0.0 ? 1u : 0u;
    float sum = 0.0;
    uint row = 0xffffffffu;
    uint top = 0u;
    [unroll] for (uint i = 0; i < 4; ++i)
    {
        if (i < taps.count)
        {
            sum += taps.weight[i];
            uint r = AbtfPcaRowOf(taps.layer[i], grid, firstRing);
            row = min(row, r);
            if (taps.layer[i] < grid.poleLayer)
                top = max(top, r);
        }
    }
    if (!(sum > 0.0))
        return o;
    float hi = 0.0;
    // The φ pair of the highest ring (or of the lowest ring when the highest weighs nothing).
    float topW = 0.0;
    [unroll] for (uint j = 0; j < 4; ++j)
    {
        if (j < taps.count)
        {
            uint r = AbtfPcaRowOf(taps.layer[j], grid, firstRing);
            if (r > row)
                hi += taps.weight[j];
            if (taps.layer[j] < grid.poleLayer && r == top)
                topW += taps.weight[j];
        }
    }
    uint pairRow = top;
    if (!(topW > 0.0))
        pairRow = 0xffffffffu; // the first ring tap's row, found below
    uint n = 0;
    uint col = 0;
    float w0 = 0.0;
    float w1 = 0.0;
    [unroll] for (uint k = 0; k < 4; ++k)
    {
        if (k < taps.count && taps.layer[k] < grid.poleLayer)
        {
            uint r = AbtfPcaRowOf(taps.layer[k], grid, firstRing);
            if (pairRow == 0xffffffffu)
                pairRow = r;
            if (r == pairRow)
            {
                if (n == 0)
                {
                    col = taps.layer[k] - (taps.layer[k] / grid.phiCount) * grid.phiCount;
                    w0 = taps.weight[k];
                }
                else if (n == 1)
                {
                    w1 = taps.weight[k];
                }
                n += 1;
            }
        }
    }
    float colFrac = (n > 1 && w0 + w1 > 0.0) ? w1 / (w0 + w1) : 0.0;
    float rowFrac = hi / sum;
    o.uv = float2(((float)col + 0.5 + colFrac) / (float)p.basisCols,
                  ((float)row + 0.5 + rowFrac) / (float)p.basisRows);
    o.scale = sum;
    o.valid = true;
    return o;
}

// The basis at the taps with one hardware-bilinear sample per four functions.
AbtfPcaBasisValues AbtfPcaSampleBasis(Texture2DArray basis, SamplerState clampLinear, AbtfTaps taps,
                                      AbtfGrid grid, AbtfPcaParams p, out bool valid)
{
    AbtfPcaBasisValues v;
    [unroll] for (uint s = 0; s < ABTF_PCA_MAX_BASIS / 4; ++s)
        v.b[s] = float4(0.0, 0.0, 0.0, 0.0);
    AbtfPcaCoord c = AbtfPcaBasisCoord(taps, grid, p);
    valid = c.valid;
    if (!c.valid)
        return v;
    [unroll] for (uint t = 0; t < ABTF_PCA_MAX_BASIS / 4; ++t)
    {
        if (t < p.basisCount / 4)
            v.b[t] = c.scale * basis.SampleLevel(clampLinear, float3(c.uv, (float)t), 0.0);
    }
    return v;
}

// The basis at the taps by point loads, one per tap and four functions (any tap list; the exact
// per-tap sum of the CPU reference).
AbtfPcaBasisValues AbtfPcaLoadBasis(Texture2DArray basis, AbtfTaps taps, AbtfGrid grid, AbtfPcaParams p)
{
    AbtfPcaBasisValues v;
    [unroll] for (uint s = 0; s < ABTF_PCA_MAX_BASIS / 4; ++s)
        v.b[s] = float4(0.0, 0.0, 0.0, 0.0);
    uint firstRing = ABTF_THETA(0) == 0.0 ? 1u : 0u;
    [unroll] for (uint i = 0; i < 4; ++i)
    {
        if (i < taps.count)
        {
            uint layer = taps.layer[i];
            uint row = AbtfPcaRowOf(layer, grid, firstRing);
            uint col = layer >= grid.poleLayer ? 0u : layer - (layer / grid.phiCount) * grid.phiCount;
            [unroll] for (uint t = 0; t < ABTF_PCA_MAX_BASIS / 4; ++t)
            {
                if (t < p.basisCount / 4)
                    v.b[t] += taps.weight[i] * basis.Load(int4(col, row, t, 0));
            }
        }
    }
    return v;
}

// The decoded coefficients at uv (bilinear, like a layer): k / 2 samples.
AbtfPcaCoefficients AbtfPcaSampleCoefficients(Texture2DArray coeffs, SamplerState samp, float2 uv, float lod,
                                              AbtfPcaParams p)
{
    AbtfPcaCoefficients c;
    [unroll] for (uint s = 0; s < ABTF_PCA_MAX_BASIS / 2; ++s)
    {
        c.c[s] = float4(0.0, 0.0, 0.0, 0.0);
        if (s < p.basisCount / 2)
            c.c[s] = p.decodeOffset[s] + p.decodeScale[s] * coeffs.SampleLevel(samp, float3(uv, (float)s), lod);
    }
    return c;
}

// A reconstructed channel made safe: NaN or ≤ 0 → 0, above the largest half → 65504.
float AbtfPcaClamp(float x)
{
    return x > 0.0 ? min(x, 65504.0) : 0.0;
}

// Linear RGB from coefficients and basis values: Y over k functions, Co / Cg over k / 2; never negative
// or NaN.
float3 AbtfPcaReconstruct(AbtfPcaCoefficients c, AbtfPcaBasisValues v, AbtfPcaParams p)
{
    uint q = p.basisCount / 4;
    float y = 0.0;
    float co = 0.0;
    float cg = 0.0;
    [unroll] for (uint s = 0; s < ABTF_PCA_MAX_BASIS / 4; ++s)
    {
        if (s < q)
        {
            y += dot(c.c[s], v.b[s]);
            // Chroma slice s pairs with functions 2s, 2s + 1.
            float4 cc = c.c[q + s];
            float4 bs = v.b[s >> 1];
            float2 pair = (s & 1u) == 0u ? bs.xy : bs.zw;
            co += dot(cc.xy, pair);
            cg += dot(cc.zw, pair);
        }
    }
    float t = y - cg;
    return float3(AbtfPcaClamp(t + co), AbtfPcaClamp(y + cg), AbtfPcaClamp(t - co));
}

// The whole evaluation (the CPU's Material::evaluate_with on a PCA file): coefficients at uv, basis at the
// light (hardware bilinear), reconstruction, observer fall-off.
float3 AbtfPcaEvaluate(Texture2DArray coeffs, SamplerState samp, Texture2DArray basis, SamplerState clampLinear,
                       float2 uv, float lod, float3 lightTS, float3 viewTS, AbtfGrid grid, uint mode,
                       AbtfPcaParams p, float strength, float exponent)
{
    float f = AbtfObserverFalloff(viewTS, strength, exponent);
    if (!(f > 0.0))
        return float3(0.0, 0.0, 0.0);
    AbtfTaps taps = AbtfLookup(lightTS, grid, mode);
    bool valid;
    AbtfPcaBasisValues v = AbtfPcaSampleBasis(basis, clampLinear, taps, grid, p, valid);
    if (!valid)
        return float3(0.0, 0.0, 0.0);
    float3 rgb = AbtfPcaReconstruct(AbtfPcaSampleCoefficients(coeffs, samp, uv, lod, p), v, p);
    return float3(AbtfPcaClamp(f * rgb.x), AbtfPcaClamp(f * rgb.y), AbtfPcaClamp(f * rgb.z));
}

#endif // ABTF_PCA_INCLUDED
