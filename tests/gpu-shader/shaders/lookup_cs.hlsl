// Compute entry of the shader harness: runs shaders/abtf.hlsl (included through -I<repo>/shaders) on a
// batch of (light, view, uv, mode, fall-off) items and writes the taps and the evaluated RGB.
// The Rust side (tests/gpu-shader/src/pipeline.rs) mirrors these layouts and bindings.
//
// -D ABTF_BENCH_LOOKUP_ONLY: write only the taps (the lookup's cost without texture sampling).
// -D ABTF_BENCH_FRAME: only the one-array evaluation with fall-off (what a renderer runs per pixel and
//    light), for frame timings.
// -D ABTF_TILING_TEST: uvFalloff.xy is a surface point in tile units (shaders/abtf_tiling.hlsl), mode.y
//    the seed, mode.z the tiling (1: a Wang atlas, AbtfWangUV; 2: hex tiling, AbtfHexTiling). rgb is the
//    tiled evaluation; rgbSplit.xy the Wang atlas uv (Wang) or the three hex weights in rgbSplit.xyz.
//    With ABTF_BENCH_FRAME too: only the tiled evaluation (frame timings per tiling); with
//    ABTF_TILING_WANG_ONLY or ABTF_TILING_HEX_ONLY only that path is compiled (its own SPIR-V counts).

[[vk::binding(1, 0)]] StructuredBuffer<float> ThetaDeg;
[[vk::binding(2, 0)]] StructuredBuffer<float> PhiDeg;
#if defined(ABTF_LAYER_REMAP)
// -D ABTF_LAYER_REMAP: the layers are a compacted subset; binding 11 holds the remap table.
[[vk::binding(11, 0)]] StructuredBuffer<int> Remap;
#define ABTF_REMAP(i) Remap[(i)]
#endif

#define ABTF_THETA(i) ThetaDeg[(i)]
#define ABTF_PHI(i) PhiDeg[(i)]
#include "abtf.hlsl"
#include "abtf_tiling.hlsl"

struct Params
{
    AbtfGrid grid;      // layersPerArray = all layers: one array
    AbtfGrid splitGrid; // the same grid split over up to four arrays
    uint itemCount;
    float lod;
    uint pad0;
    uint pad1;
};

struct Item
{
    float4 light;     // xyz
    float4 view;      // xyz
    float4 uvFalloff; // u, v, strength, exponent
    uint4 mode;       // x
};

struct Result
{
    uint4 layer;
    float4 weight;
    float4 rgb;      // xyz: from one array
    float4 rgbSplit; // xyz: from four arrays
    uint4 count;     // x
};

[[vk::binding(0, 0)]] ConstantBuffer<Params> P;
[[vk::binding(3, 0)]] StructuredBuffer<Item> Items;
[[vk::binding(4, 0)]] RWStructuredBuffer<Result> Results;
[[vk::binding(5, 0)]] Texture2DArray Layers;
[[vk::binding(6, 0)]] SamplerState LayerSampler;
[[vk::binding(7, 0)]] Texture2DArray Split0;
[[vk::binding(8, 0)]] Texture2DArray Split1;
[[vk::binding(9, 0)]] Texture2DArray Split2;
[[vk::binding(10, 0)]] Texture2DArray Split3;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    if (id.x >= P.itemCount)
        return;
    Item it = Items[id.x];
    AbtfTaps taps = AbtfLookup(it.light.xyz, P.grid, it.mode.x);

    Result r;
    r.layer = uint4(taps.layer[0], taps.layer[1], taps.layer[2], taps.layer[3]);
    r.weight = float4(taps.weight[0], taps.weight[1], taps.weight[2], taps.weight[3]);
    r.count = uint4(taps.count, 0, 0, 0);
    r.rgb = float4(0.0, 0.0, 0.0, 0.0);
    r.rgbSplit = float4(0.0, 0.0, 0.0, 0.0);
#if defined(ABTF_TILING_TEST)
    float2 p = it.uvFalloff.xy;
    float f = AbtfObserverFalloff(it.view.xyz, it.uvFalloff.z, it.uvFalloff.w);
#if defined(ABTF_TILING_WANG_ONLY)
    bool wangPath = true;
#elif defined(ABTF_TILING_HEX_ONLY)
    bool wangPath = false;
#else
    bool wangPath = it.mode.z == 1u;
#endif
    if (wangPath)
    {
        float2 uv = AbtfWangUV(p, it.mode.y);
#ifndef ABTF_BENCH_FRAME
        r.rgbSplit.xy = uv;
#endif
        if (f > 0.0)
            r.rgb.xyz = f * AbtfSampleTaps(Layers, LayerSampler, uv, P.lod, taps);
    }
    else
    {
        AbtfHexTaps h = AbtfHexTiling(p, it.mode.y);
#ifndef ABTF_BENCH_FRAME
        r.rgbSplit.xyz = float3(h.weight[0], h.weight[1], h.weight[2]);
#endif
        if (f > 0.0)
        {
            float3 rgb = float3(0.0, 0.0, 0.0);
            [unroll] for (uint k = 0; k < 3; ++k)
                rgb += h.weight[k] * AbtfSampleTaps(Layers, LayerSampler, h.uv[k], P.lod, taps);
            r.rgb.xyz = f * rgb;
        }
    }
#elif !defined(ABTF_BENCH_LOOKUP_ONLY)
    float2 uv = it.uvFalloff.xy;
    float f = AbtfObserverFalloff(it.view.xyz, it.uvFalloff.z, it.uvFalloff.w);
    if (f > 0.0)
    {
        r.rgb.xyz = f * AbtfSampleTaps(Layers, LayerSampler, uv, P.lod, taps);
#ifndef ABTF_BENCH_FRAME
        r.rgbSplit.xyz = f * AbtfSampleTaps4(Split0, Split1, Split2, Split3, LayerSampler, uv, P.lod, taps,
                                             P.splitGrid);
#endif
    }
#ifndef ABTF_BENCH_FRAME
    // The one-call helper must agree with the pieces (same ops, same order).
    float3 whole = AbtfEvaluate(Layers, LayerSampler, uv, P.lod, it.light.xyz, it.view.xyz, P.grid,
                                it.mode.x, it.uvFalloff.z, it.uvFalloff.w);
    r.count.y = all(whole == r.rgb.xyz) ? 1u : 0u;
#endif
#endif
    Results[id.x] = r;
}
