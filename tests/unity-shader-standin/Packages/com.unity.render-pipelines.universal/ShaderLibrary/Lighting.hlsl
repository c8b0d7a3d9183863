// Stand-in (declarations only) of URP 14 (Unity 2022.3) ShaderLibrary/Lighting.hlsl (RealtimeLights.hlsl,
// Input.hlsl) members the ABTF shaders use. See tests/unity-shader-standin/README.md.
#ifndef UNIVERSAL_LIGHTING_INCLUDED
#define UNIVERSAL_LIGHTING_INCLUDED

#define MAX_VISIBLE_LIGHTS 256

struct Light
{
    half3 direction;
    half3 color;
    float distanceAttenuation;
    half shadowAttenuation;
    uint layerMask;
};

struct InputData
{
    float3 positionWS;
    float4 positionCS;
    float3 normalWS;
    half3 viewDirectionWS;
    float4 shadowCoord;
    half fogCoord;
    half3 vertexLighting;
    half3 bakedGI;
    float2 normalizedScreenSpaceUV;
    half4 shadowMask;
    half3x3 tangentToWorld;
};

float4 _MainLightPosition;
half4 _MainLightColor;
float4 _AdditionalLightsCount;
float4 _AdditionalLightsPosition[MAX_VISIBLE_LIGHTS];
half4 _AdditionalLightsColor[MAX_VISIBLE_LIGHTS];

Light GetMainLight()
{
    Light l;
    l.direction = _MainLightPosition.xyz;
    l.color = _MainLightColor.rgb;
    l.distanceAttenuation = 1.0;
    l.shadowAttenuation = 1.0;
    l.layerMask = 0;
    return l;
}

int GetAdditionalLightsCount()
{
    return int(_AdditionalLightsCount.x);
}

Light GetAdditionalLight(uint i, float3 positionWS)
{
    Light l;
    float3 toLight = _AdditionalLightsPosition[i].xyz - positionWS * _AdditionalLightsPosition[i].w;
    float d2 = max(dot(toLight, toLight), 1e-4);
    l.direction = toLight * rsqrt(d2);
    l.color = _AdditionalLightsColor[i].rgb;
    l.distanceAttenuation = 1.0 / d2;
    l.shadowAttenuation = 1.0;
    l.layerMask = 0;
    return l;
}

#if defined(_FORWARD_PLUS)
    #define USE_FORWARD_PLUS 1
    uint URP_FP_DIRECTIONAL_LIGHTS_COUNT;
    struct ClusterIterator { uint tileOffset; uint zBinOffset; uint tileMask; uint entityIndexNextMax; };
    ClusterIterator ClusterInit(float2 normalizedScreenSpaceUV, float3 positionWS, int headerIndex)
    {
        ClusterIterator s = (ClusterIterator)0;
        s.tileOffset = (uint)(normalizedScreenSpaceUV.x * 16.0) + (uint)headerIndex + (uint)positionWS.x;
        return s;
    }
    bool ClusterNext(inout ClusterIterator it, out uint entityIndex)
    {
        entityIndex = it.tileOffset;
        it.tileOffset++;
        return it.tileOffset < it.entityIndexNextMax;
    }
    #define LIGHT_LOOP_BEGIN(lightCount) { \
        uint lightIndex; \
        ClusterIterator _urp_internal_clusterIterator = ClusterInit(inputData.normalizedScreenSpaceUV, inputData.positionWS, 0); \
        [loop] while (ClusterNext(_urp_internal_clusterIterator, lightIndex)) { \
            lightIndex += URP_FP_DIRECTIONAL_LIGHTS_COUNT;
    #define LIGHT_LOOP_END } }
#else
    #define LIGHT_LOOP_BEGIN(lightCount) \
        for (uint lightIndex = 0u; lightIndex < lightCount; ++lightIndex) {
    #define LIGHT_LOOP_END }
#endif

#endif
