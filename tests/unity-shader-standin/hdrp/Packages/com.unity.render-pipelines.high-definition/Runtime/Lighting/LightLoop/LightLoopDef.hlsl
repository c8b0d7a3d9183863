// Stand-in for HDRP's Runtime/Lighting/LightLoop/LightLoopDef.hlsl (17.0.3): LightLoopContext (line 28),
// LightLoopOutput (line 44), the light lists (_DirectionalLightDatas / _LightDatas with their counts;
// the real loop walks FPTL or clustered lists: USE_FPTL_LIGHTLIST / USE_CLUSTERED_LIGHTLIST) and
// IsMatchingLightLayer.
#ifndef UNITY_LIGHTLOOP_DEF_INCLUDED
#define UNITY_LIGHTLOOP_DEF_INCLUDED
#if defined(SHADER_STAGE_FRAGMENT) && !defined(USE_FPTL_LIGHTLIST) && !defined(USE_CLUSTERED_LIGHTLIST)
#error the forward pass fragment stage is compiled with USE_FPTL_LIGHTLIST or USE_CLUSTERED_LIGHTLIST
#endif
struct LightLoopContext
{
    int sampleReflection;
    HDShadowContext shadowContext;
    uint contactShadow;
    float shadowValue;
};
struct LightLoopOutput
{
    float3 diffuseLighting;
    float3 specularLighting;
};
StructuredBuffer<DirectionalLightData> _DirectionalLightDatas;
StructuredBuffer<LightData> _LightDatas;
StructuredBuffer<EnvLightData> _EnvLightDatas;
CBUFFER_START(ShaderVariablesLightLoop)
    uint _DirectionalLightCount;
    uint _PunctualLightCount;
    uint _AreaLightCount;
    uint _EnvLightCount;
CBUFFER_END
bool IsMatchingLightLayer(uint lightLayers, uint renderingLayers)
{
    return (lightLayers & renderingLayers) != 0;
}
#endif
