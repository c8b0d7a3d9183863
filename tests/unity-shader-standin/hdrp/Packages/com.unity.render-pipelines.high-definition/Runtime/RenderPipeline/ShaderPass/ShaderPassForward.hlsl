// Stand-in for HDRP's Runtime/RenderPipeline/ShaderPass/ShaderPassForward.hlsl (17.0.3, Frag at lines
// 96-270): the material's surface (GetSurfaceAndBuiltinData), its BSDFData and PreLightData, the light
// loop, then the exposure (lines 216-218: × GetCurrentExposureMultiplier()) and ApplyBlendMode. Opaque
// objects are not fogged here (EvaluateAtmosphericScattering only with _ENABLE_FOG_ON_TRANSPARENT).
#if SHADERPASS != SHADERPASS_FORWARD
#error SHADERPASS_FORWARD
#endif
#ifndef HAS_LIGHTLOOP
#error the forward pass includes the light loop
#endif
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/STANDIN_PassSurface.hlsl"
VaryingsMeshToPS Vert(AttributesMesh inputMesh)
{
    return VertMesh(inputMesh);
}
float4 Frag(VaryingsMeshToPS packedInput) : SV_Target0
{
    FragInputs input;
    PositionInputs posInput;
    float3 V;
    SurfaceData surfaceData;
    BuiltinData builtinData;
    STANDIN_PassSurface(packedInput, input, posInput, V, surfaceData, builtinData);
    BSDFData bsdfData = ConvertSurfaceDataToBSDFData(input.positionSS.xy, surfaceData);
    PreLightData preLightData = GetPreLightData(V, posInput, bsdfData);
    LightLoopOutput lightLoopOutput;
    LightLoop(V, posInput, preLightData, bsdfData, builtinData, LIGHT_FEATURE_MASK_FLAGS_OPAQUE, lightLoopOutput);
    float3 diffuseLighting = lightLoopOutput.diffuseLighting * GetCurrentExposureMultiplier();
    float3 specularLighting = lightLoopOutput.specularLighting * GetCurrentExposureMultiplier();
    return ApplyBlendMode(diffuseLighting, specularLighting, builtinData.opacity);
}
