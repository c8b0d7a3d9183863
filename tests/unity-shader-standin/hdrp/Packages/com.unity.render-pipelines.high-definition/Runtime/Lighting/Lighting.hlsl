// Stand-in for HDRP's Runtime/Lighting/Lighting.hlsl (17.0.3): the light structures of
// LightDefinition.cs.hlsl (GPULIGHTTYPE_* lines 42-49; DirectionalLightData, LightData lines 160-200,
// EnvLightData: only the members this stand-in's loop and the ABTF material read), and HDShadow.hlsl's
// shadow context and GetRectAreaShadowAttenuation (line 97).
#ifndef UNITY_LIGHTING_INCLUDED
#define UNITY_LIGHTING_INCLUDED
#define GPULIGHTTYPE_DIRECTIONAL (0)
#define GPULIGHTTYPE_POINT (1)
#define GPULIGHTTYPE_SPOT (2)
#define GPULIGHTTYPE_PROJECTOR_PYRAMID (3)
#define GPULIGHTTYPE_PROJECTOR_BOX (4)
#define GPULIGHTTYPE_TUBE (5)
#define GPULIGHTTYPE_RECTANGLE (6)
#define GPULIGHTTYPE_DISC (7)
#define SHADOW_TYPE real
struct DirectionalLightData
{
    float3 positionRWS;
    uint lightLayers;
    float lightDimmer;
    float3 forward;
    float3 color;
    int shadowIndex;
    float3 shadowTint;
    float penumbraTint;
    float diffuseDimmer;
    float specularDimmer;
    real minRoughness;
};
struct LightData
{
    float3 positionRWS;
    uint lightLayers;
    float lightDimmer;
    real angleScale;
    real angleOffset;
    float3 forward;
    int lightType;
    float3 right;
    float penumbraTint;
    real range;
    int shadowIndex;
    float3 up;
    float rangeAttenuationScale;
    float3 color;
    float rangeAttenuationBias;
    float3 shadowTint;
    float shadowDimmer;
    real minRoughness;
    real4 size;
    float diffuseDimmer;
    float specularDimmer;
};
struct EnvLightData
{
    uint lightLayers;
    float3 capturePositionRWS;
};
struct HDShadowContext
{
    float unused;
};
Texture2D _ShadowmapAreaAtlas;
SamplerComparisonState s_linear_clamp_compare_sampler;
float GetRectAreaShadowAttenuation(HDShadowContext shadowContext, float2 positionSS, float3 positionWS, float3 normalWS, int shadowDataIndex, float3 L, float L_dist)
{
    return _ShadowmapAreaAtlas.SampleCmpLevelZero(s_linear_clamp_compare_sampler, positionSS * 1e-3, L_dist).x;
}
// CommonShadow.hlsl / LightLoop: the shadow colour with its tint (Lighting/LightEvaluation.hlsl:406).
real3 ComputeShadowColor(real shadow, real3 shadowTint, real penumbraFlag)
{
    return lerp(shadowTint, float3(1.0, 1.0, 1.0), shadow);
}
#endif
