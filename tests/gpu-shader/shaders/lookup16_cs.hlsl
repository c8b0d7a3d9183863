// Compute entry for the Catmull-Rom lookup (mode 2): runs AbtfLookup16 / AbtfSampleTaps16 of
// shaders/abtf.hlsl on a batch of items and writes the wide taps and the evaluated RGB. Same bindings as
// lookup_cs.hlsl (the four split arrays are bound but unused); the Rust side is pipeline.rs
// (`WideResult`).
//
// -D ABTF_LAYER_REMAP: the layers are a compacted subset; binding 11 holds the remap table.

[[vk::binding(1, 0)]] StructuredBuffer<float> ThetaDeg;
[[vk::binding(2, 0)]] StructuredBuffer<float> PhiDeg;
#if defined(ABTF_LAYER_REMAP)
[[vk::binding(11, 0)]] StructuredBuffer<int> Remap;
#define ABTF_REMAP(i) Remap[(i)]
#endif

#define ABTF_THETA(i) ThetaDeg[(i)]
#define ABTF_PHI(i) PhiDeg[(i)]
#define ABTF_CATMULL_ROM
#include "abtf.hlsl"

struct Params
{
    AbtfGrid grid;
    AbtfGrid splitGrid;
    uint itemCount;
    float lod;
    uint pad0;
    uint pad1;
};

struct Item
{
    float4 light;
    float4 view;
    float4 uvFalloff;
    uint4 mode;
};

struct WideResult
{
    uint4 head;       // rows, cols, poleRowMask, AbtfEvaluate16 agreed bit for bit with the pieces
    uint4 layer[4];   // [row]: columns 0..3
    float4 rowWeight;
    float4 colWeight;
    float4 rgbScale;  // xyz: evaluated RGB; w: scale
};

[[vk::binding(0, 0)]] ConstantBuffer<Params> P;
[[vk::binding(3, 0)]] StructuredBuffer<Item> Items;
[[vk::binding(4, 0)]] RWStructuredBuffer<WideResult> Results;
[[vk::binding(5, 0)]] Texture2DArray Layers;
[[vk::binding(6, 0)]] SamplerState LayerSampler;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    if (id.x >= P.itemCount)
        return;
    Item it = Items[id.x];
    AbtfTaps16 t = AbtfLookup16(it.light.xyz, P.grid);
    WideResult r;
    r.head = uint4(t.rows, t.cols, t.poleRowMask, 0);
    [unroll] for (uint row = 0; row < 4; ++row)
        r.layer[row] = uint4(t.layer[row * 4], t.layer[row * 4 + 1], t.layer[row * 4 + 2], t.layer[row * 4 + 3]);
    r.rowWeight = float4(t.rowWeight[0], t.rowWeight[1], t.rowWeight[2], t.rowWeight[3]);
    r.colWeight = float4(t.colWeight[0], t.colWeight[1], t.colWeight[2], t.colWeight[3]);
    r.rgbScale = float4(0.0, 0.0, 0.0, t.scale);
#ifndef ABTF_BENCH_LOOKUP_ONLY
    float f = AbtfObserverFalloff(it.view.xyz, it.uvFalloff.z, it.uvFalloff.w);
    if (f > 0.0)
        r.rgbScale.xyz = f * AbtfSampleTaps16(Layers, LayerSampler, it.uvFalloff.xy, P.lod, t);
#ifndef ABTF_BENCH_FRAME
    float3 whole = AbtfEvaluate16(Layers, LayerSampler, it.uvFalloff.xy, P.lod, it.light.xyz, it.view.xyz,
                                  P.grid, it.uvFalloff.z, it.uvFalloff.w);
    r.head.w = all(whole == r.rgbScale.xyz) ? 1u : 0u;
#endif
#endif
    Results[id.x] = r;
}
