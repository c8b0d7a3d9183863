// Compute entry: the HDRP material's light loop for one pixel of a flat sample and a light list, as
// unity-package/Shaders/AbtfHDRP.shader computes it, on a real Vulkan driver. The Rust model is
// tests/gpu-shader/src/hdrp.rs (`model`), the test tests/hdrp_lights_match_cpu.rs.
//
// What is ours and runs here as shipped: the measured response (AbtfEvaluate of shaders/abtf.hlsl: the
// lookup, the taps and the observer fall-off, what AbtfShadeLight computes), the area-light
// approximation and range window and the per-light composition (unity-package/ShaderLibrary/
// AbtfHDRPLights.hlsl), the sum and the exposure the forward pass applies last. HDRP's own punctual
// attenuation, which the shader gets from HDRP's EvaluateLight_Punctual, is mirrored here from HDRP
// 17.0.3's formulas (AbtfHdrpPunctual below, cited) — it is HDRP's code in the product, not ours.
//
// The sample lies in the plane z = 0 with its tangent frame the world axes (t = x, b = y, n = z), so a
// world direction is its tangent-space direction.

[[vk::binding(1, 0)]] StructuredBuffer<float> ThetaDeg;
[[vk::binding(2, 0)]] StructuredBuffer<float> PhiDeg;
#define ABTF_THETA(i) ThetaDeg[(i)]
#define ABTF_PHI(i) PhiDeg[(i)]
#include "abtf.hlsl"
#include "../../../unity-package/ShaderLibrary/AbtfHDRPLights.hlsl"

#define HDRP_MAX_LIGHTS 8
#define HDRP_DIRECTIONAL 0
#define HDRP_POINT 1
#define HDRP_SPOT 2
#define HDRP_TUBE 5
#define HDRP_RECTANGLE 6

struct Light
{
    float4 positionType;  // xyz: position (m); w: type (HDRP's GPULIGHTTYPE_*)
    float4 forwardScale;  // xyz: forward (directional: where the light travels); w: rangeAttenuationScale
    float4 colorBias;     // rgb: colour in its physical unit; w: rangeAttenuationBias
    float4 shape;         // x: angleScale, y: angleOffset (spot), zw: size (area)
    float4 shadow;        // x: shadow factor [0, 1]
};

struct Params
{
    AbtfGrid grid;
    uint itemCount;
    uint lightCount;
    float exposure;
    float lod;
    Light lights[HDRP_MAX_LIGHTS];
};

struct Item
{
    float4 positionU;  // xy: the pixel on the sample plane (z = 0), z: u, w: v
    float4 view;       // xyz: toward the camera (unit or not)
    float4 falloff;    // x: strength, y: exponent, z: interpolation mode
};

[[vk::binding(0, 0)]] ConstantBuffer<Params> P;
[[vk::binding(3, 0)]] StructuredBuffer<Item> Items;
[[vk::binding(4, 0)]] RWStructuredBuffer<float4> Results;
[[vk::binding(5, 0)]] Texture2DArray Layers;
[[vk::binding(6, 0)]] SamplerState LayerSampler;

// HDRP's punctual attenuation (LightEvaluation.hlsl EvaluateLight_Punctual → CommonLighting.hlsl
// PunctualLightAttenuation, lines 123-141: SmoothWindowedDistanceAttenuation × SmoothAngleAttenuation),
// for a point or a cone spot: the windowed inverse square, and for a spot saturate(cos × scale + offset)².
float AbtfHdrpPunctual(Light l, float distSq, float3 L)
{
    float attenuation = AbtfRangeWindow(distSq, l.forwardScale.w, l.colorBias.w) / max(distSq, 1e-4);
    if ((int)l.positionType.w == HDRP_SPOT)
    {
        float c = saturate(dot(-L, l.forwardScale.xyz) * l.shape.x + l.shape.y);
        attenuation *= c * c;
    }
    return attenuation;
}

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    if (id.x >= P.itemCount)
        return;
    Item it = Items[id.x];
    float3 position = float3(it.positionU.xy, 0.0);
    float2 uv = it.positionU.zw;
    float3 sum = float3(0.0, 0.0, 0.0);
    for (uint i = 0; i < min(P.lightCount, (uint)HDRP_MAX_LIGHTS); ++i)
    {
        Light l = P.lights[i];
        int type = (int)l.positionType.w;
        float3 L;
        float attenuation;
        if (type == HDRP_DIRECTIONAL)
        {
            L = -l.forwardScale.xyz;
            attenuation = 1.0;
        }
        else
        {
            float3 unL = l.positionType.xyz - position;
            float distSq = dot(unL, unL);
            L = unL * rsqrt(max(distSq, 1e-12));
            if (type == HDRP_POINT || type == HDRP_SPOT)
                attenuation = AbtfHdrpPunctual(l, distSq, L);
            else
                attenuation = AbtfAreaLightIntensity(type == HDRP_RECTANGLE, l.shape.zw, l.forwardScale.xyz, L)
                            * AbtfRangeWindow(distSq, l.forwardScale.w, l.colorBias.w) / max(distSq, 1e-12);
        }
        float3 response = AbtfEvaluate(Layers, LayerSampler, uv, P.lod, L, it.view.xyz, P.grid,
                                       (uint)it.falloff.z, it.falloff.x, it.falloff.y);
        sum += AbtfHdrpLightContribution(response, l.colorBias.rgb, attenuation, l.shadow.x);
    }
    Results[id.x] = float4(sum * P.exposure, 0.0);
}
