// Stand-in for HDRP's Runtime/Lighting/LightLoop/LightLoop.hlsl (17.0.3, LightLoop at line 184): the calls
// the real loop makes on the material, in its order — the directional lights (EvaluateBSDF_Directional),
// the punctual and area lights of the pixel's list (EvaluateBSDF_Punctual / _Area, each gated by
// IsMatchingLightLayer), screen-space reflection and refraction, the reflection probes and sky
// (EvaluateBSDF_Env with its influence shape and GPU image-based lighting type), the APV / ambient-probe
// replacement of the baked lighting through ModifyBakedDiffuseLighting (lines 455-520), and
// PostEvaluateBSDF.
#ifndef UNITY_LIGHTLOOP_INCLUDED
#define UNITY_LIGHTLOOP_INCLUDED
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/BuiltinUtilities.hlsl"
#define LIGHT_FEATURE_MASK_FLAGS_OPAQUE 0xFFFFFF
void LightLoop(float3 V, PositionInputs posInput, PreLightData preLightData, BSDFData bsdfData, BuiltinData builtinData, uint featureFlags,
               out LightLoopOutput lightLoopOutput)
{
    ZERO_INITIALIZE(LightLoopOutput, lightLoopOutput);
    LightLoopContext context;
    ZERO_INITIALIZE(LightLoopContext, context);
    AggregateLighting aggregateLighting;
    ZERO_INITIALIZE(AggregateLighting, aggregateLighting);
    for (uint i = 0; i < _DirectionalLightCount; ++i)
    {
        DirectionalLightData light = _DirectionalLightDatas[i];
        if (IsMatchingLightLayer(light.lightLayers, builtinData.renderingLayers))
            AccumulateDirectLighting(EvaluateBSDF_Directional(context, V, posInput, preLightData, light, bsdfData, builtinData), aggregateLighting);
    }
    for (uint p = 0; p < _PunctualLightCount + _AreaLightCount; ++p)
    {
        LightData light = _LightDatas[p];
        if (!IsMatchingLightLayer(light.lightLayers, builtinData.renderingLayers))
            continue;
        if (p < _PunctualLightCount)
            AccumulateDirectLighting(EvaluateBSDF_Punctual(context, V, posInput, preLightData, light, bsdfData, builtinData), aggregateLighting);
        else
            AccumulateDirectLighting(EvaluateBSDF_Area(context, V, posInput, preLightData, light, bsdfData, builtinData), aggregateLighting);
    }
    float reflectionHierarchyWeight = 0.0;
    float refractionHierarchyWeight = 0.0;
    AccumulateIndirectLighting(EvaluateBSDF_ScreenSpaceReflection(posInput, preLightData, bsdfData, reflectionHierarchyWeight), aggregateLighting);
    for (uint e = 0; e < _EnvLightCount; ++e)
    {
        EnvLightData envLightData = _EnvLightDatas[e];
        if (e == 0)
            AccumulateIndirectLighting(EvaluateBSDF_ScreenspaceRefraction(context, V, posInput, preLightData, bsdfData, envLightData, refractionHierarchyWeight), aggregateLighting);
        AccumulateIndirectLighting(EvaluateBSDF_Env(context, V, posInput, preLightData, envLightData, bsdfData, 0, 0, reflectionHierarchyWeight), aggregateLighting);
    }
#if defined(PROBE_VOLUMES_L1) || defined(PROBE_VOLUMES_L2)
    if (!builtinData.isLightmap)
    {
        BuiltinData tempBuiltinData;
        ZERO_INITIALIZE(BuiltinData, tempBuiltinData);
        tempBuiltinData.bakeDiffuseLighting = EvaluateLightProbe(bsdfData.normalWS);
        ModifyBakedDiffuseLighting(V, posInput, preLightData, bsdfData, tempBuiltinData);
        builtinData.bakeDiffuseLighting = tempBuiltinData.bakeDiffuseLighting;
    }
#endif
    PostEvaluateBSDF(context, V, posInput, preLightData, bsdfData, builtinData, aggregateLighting, lightLoopOutput);
}
#endif
