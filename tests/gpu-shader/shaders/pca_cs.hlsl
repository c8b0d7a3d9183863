// Compute entry for shaders/abtf_pca.hlsl: evaluates a PCA material for a batch of items (the same Item
// layout as lookup_cs.hlsl) with the hardware-bilinear basis sample and with per-tap point loads.
// The Rust side is tests/gpu-shader/src/pca.rs.
//
// -D ABTF_BENCH_FRAME: only the filtered evaluation (what a renderer runs), for frame timings.

[[vk::binding(1, 0)]] StructuredBuffer<float> ThetaDeg;
[[vk::binding(2, 0)]] StructuredBuffer<float> PhiDeg;

#define ABTF_THETA(i) ThetaDeg[(i)]
#define ABTF_PHI(i) PhiDeg[(i)]
#include "abtf_pca.hlsl"

struct Params
{
    AbtfGrid grid;
    AbtfPcaParams pca;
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

struct Result
{
    float4 rgb;      // xyz: hardware-bilinear basis (AbtfPcaEvaluate)
    float4 rgbLoad;  // xyz: per-tap point loads of the basis
};

[[vk::binding(0, 0)]] ConstantBuffer<Params> P;
[[vk::binding(3, 0)]] StructuredBuffer<Item> Items;
[[vk::binding(4, 0)]] RWStructuredBuffer<Result> Results;
[[vk::binding(5, 0)]] Texture2DArray Coefficients;
[[vk::binding(6, 0)]] SamplerState CoefficientSampler;
[[vk::binding(7, 0)]] Texture2DArray Basis;
[[vk::binding(8, 0)]] SamplerState BasisSampler;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    if (id.x >= P.itemCount)
        return;
    Item it = Items[id.x];
    Result r;
    r.rgb = float4(0.0, 0.0, 0.0, 0.0);
    r.rgbLoad = float4(0.0, 0.0, 0.0, 0.0);
    r.rgb.xyz = AbtfPcaEvaluate(Coefficients, CoefficientSampler, Basis, BasisSampler, it.uvFalloff.xy, P.lod,
                                it.light.xyz, it.view.xyz, P.grid, it.mode.x, P.pca, it.uvFalloff.z,
                                it.uvFalloff.w);
#ifndef ABTF_BENCH_FRAME
    float f = AbtfObserverFalloff(it.view.xyz, it.uvFalloff.z, it.uvFalloff.w);
    AbtfTaps taps = AbtfLookup(it.light.xyz, P.grid, it.mode.x);
    if (f > 0.0 && taps.count > 0)
    {
        AbtfPcaBasisValues v = AbtfPcaLoadBasis(Basis, taps, P.grid, P.pca);
        float3 c = AbtfPcaReconstruct(AbtfPcaSampleCoefficients(Coefficients, CoefficientSampler,
                                                                it.uvFalloff.xy, P.lod, P.pca), v, P.pca);
        r.rgbLoad.xyz = float3(AbtfPcaClamp(f * c.x), AbtfPcaClamp(f * c.y), AbtfPcaClamp(f * c.z));
    }
#endif
    Results[id.x] = r;
}
