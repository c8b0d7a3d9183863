// Compute entry for shaders/abtf_sh.hlsl: the ambient response of a batch of texels under one Unity SH
// probe, through the very functions the Unity shaders call (AbtfShSample, AbtfShAmbient). The Rust
// side is tests/gpu-shader/src/sh.rs.

#include "abtf_sh.hlsl"

struct Params
{
    float4 probe[7]; // unity_SHAr, SHAg, SHAb, SHBr, SHBg, SHBb, SHC
    uint itemCount;
    uint pad0;
    uint pad1;
    uint pad2;
};

struct Item
{
    float4 uvLod; // u, v, lod, -
    float4 t;     // the tangent frame in world space
    float4 b;
    float4 n;
};

[[vk::binding(0, 0)]] ConstantBuffer<Params> P;
[[vk::binding(1, 0)]] StructuredBuffer<Item> Items;
[[vk::binding(2, 0)]] RWStructuredBuffer<float4> Results;
[[vk::binding(3, 0)]] Texture2DArray Sh;
[[vk::binding(4, 0)]] SamplerState ShSampler;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    if (id.x >= P.itemCount)
        return;
    Item it = Items[id.x];
    AbtfShProbe probe = AbtfShProbeOf(P.probe[0], P.probe[1], P.probe[2], P.probe[3], P.probe[4], P.probe[5],
                                      P.probe[6]);
    AbtfShCoefficients f = AbtfShSample(Sh, ShSampler, it.uvLod.xy, it.uvLod.z);
    Results[id.x] = float4(AbtfShAmbient(f, probe, it.t.xyz, it.b.xyz, it.n.xyz), 0.0);
}
