// Stand-in for HDRP's Runtime/Material/BuiltinUtilities.hlsl (17.0.3): InitBuiltinData (line 47),
// the ModifyBakedDiffuseLighting overload on SurfaceData (lines 105-114: the material's BSDFData and
// PreLightData, then its own ModifyBakedDiffuseLighting) and PostInitBuiltinData (line 117).
#ifndef UNITY_BUILTIN_UTILITIES_INCLUDED
#define UNITY_BUILTIN_UTILITIES_INCLUDED
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/BuiltinGIUtilities.hlsl"

void InitBuiltinData(PositionInputs posInput, float alpha, float3 normalWS, float3 backNormalWS, float4 texCoord1, float4 texCoord2,
                     out BuiltinData builtinData)
{
    ZERO_INITIALIZE(BuiltinData, builtinData);
    builtinData.opacity = alpha;
    builtinData.renderingLayers = STANDIN_MeshRenderingLayers();
    SampleBakedGI(posInput, normalWS, backNormalWS, builtinData.renderingLayers, texCoord1.xy, texCoord2.xy,
                  builtinData.bakeDiffuseLighting, builtinData.backBakeDiffuseLighting);
#if defined(LIGHTMAP_ON) || defined(DYNAMICLIGHTMAP_ON)
    builtinData.isLightmap = 1;
#endif
}

#ifdef MODIFY_BAKED_DIFFUSE_LIGHTING
void ModifyBakedDiffuseLighting(float3 V, PositionInputs posInput, SurfaceData surfaceData, inout BuiltinData builtinData)
{
    BSDFData bsdfData = ConvertSurfaceDataToBSDFData(posInput.positionSS, surfaceData);
    PreLightData preLightData = GetPreLightData(V, posInput, bsdfData);
    ModifyBakedDiffuseLighting(V, posInput, preLightData, bsdfData, builtinData);
}
#endif

void PostInitBuiltinData(float3 V, PositionInputs posInput, SurfaceData surfaceData, inout BuiltinData builtinData)
{
#ifdef MODIFY_BAKED_DIFFUSE_LIGHTING
    ModifyBakedDiffuseLighting(V, posInput, surfaceData, builtinData);
#endif
}
#endif
