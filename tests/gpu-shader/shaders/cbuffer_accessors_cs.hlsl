// The include contract with the angle lists in a constant buffer as float4 arrays (how a Unity
// material would set them: Material.SetVectorArray), and every public function called once.
// Compile-only: the test checks that glslang and the driver accept it.

#define ABTF_MAX_ANGLES 64
cbuffer AbtfAngles : register(b0)
{
    float4 _AbtfTheta[ABTF_MAX_ANGLES / 4];
    float4 _AbtfPhi[ABTF_MAX_ANGLES / 4];
    uint4 _AbtfCounts; // thetaCount, phiCount, poleLayer, layersPerArray
};
#define ABTF_THETA(i) _AbtfTheta[(i) >> 2][(i) & 3]
#define ABTF_PHI(i) _AbtfPhi[(i) >> 2][(i) & 3]
#include "abtf.hlsl"
#include "abtf.hlsl" // the guard makes a second include harmless

Texture2DArray _AbtfLayers0 : register(t0);
Texture2DArray _AbtfLayers1 : register(t1);
Texture2DArray _AbtfLayers2 : register(t2);
Texture2DArray _AbtfLayers3 : register(t3);
SamplerState sampler_AbtfLayers0 : register(s0);
RWStructuredBuffer<float4> _Out : register(u0);

[numthreads(8, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    AbtfGrid g;
    g.thetaCount = _AbtfCounts.x;
    g.phiCount = _AbtfCounts.y;
    g.poleLayer = _AbtfCounts.z;
    g.layersPerArray = _AbtfCounts.w;
    float3 l = normalize(float3(id.x, 1.0, 2.0));
    AbtfTaps t = AbtfLookup(l, g, ABTF_MODE_BILINEAR);
    AbtfTaps n = AbtfLookup(l, g, ABTF_MODE_NEAREST);
    float f = AbtfObserverFalloff(float3(0.1, 0.2, 1.0), 0.25, 1.0);
    float3 a = AbtfSampleTaps(_AbtfLayers0, sampler_AbtfLayers0, float2(0.5, 0.5), 0.0, t);
    float3 b = AbtfSampleTaps4(_AbtfLayers0, _AbtfLayers1, _AbtfLayers2, _AbtfLayers3, sampler_AbtfLayers0,
                               float2(0.5, 0.5), 0.0, n, g);
    float3 c = AbtfEvaluate(_AbtfLayers0, sampler_AbtfLayers0, float2(0.25, 0.75), 0.0, l,
                            float3(0.0, 0.0, 1.0), g, ABTF_MODE_BILINEAR, 0.25, 1.0);
    _Out[id.x] = float4(f * (a + b) + c, (float)(t.count + n.count));
}
