// Stand-in for HDRP's Runtime/Material/MaterialEvaluation.hlsl (17.0.3): DirectLighting, IndirectLighting,
// AggregateLighting (lines 9-25), AccumulateDirectLighting (27), the SSAO factor (44-128:
// GetScreenSpaceAmbientOcclusionMultibounce, ApplyAmbientOcclusionFactor) and the debug display hook
// (130).
#ifndef UNITY_MATERIAL_EVALUATION_INCLUDED
#define UNITY_MATERIAL_EVALUATION_INCLUDED
struct DirectLighting
{
    real3 diffuse;
    real3 specular;
};
struct IndirectLighting
{
    real3 specularReflected;
    real3 specularTransmitted;
};
struct AggregateLighting
{
    DirectLighting direct;
    IndirectLighting indirect;
};
void AccumulateDirectLighting(DirectLighting src, inout AggregateLighting dst)
{
    dst.direct.diffuse += src.diffuse;
    dst.direct.specular += src.specular;
}
void AccumulateIndirectLighting(IndirectLighting src, inout AggregateLighting dst)
{
    dst.indirect.specularReflected += src.specularReflected;
    dst.indirect.specularTransmitted += src.specularTransmitted;
}
struct AmbientOcclusionFactor
{
    real3 indirectAmbientOcclusion;
    real3 directAmbientOcclusion;
    real3 indirectSpecularOcclusion;
    real3 directSpecularOcclusion;
};
Texture2D<float> _AmbientOcclusionTexture;
void GetScreenSpaceAmbientOcclusionMultibounce(float2 positionSS, float NdotV, float perceptualRoughness, float ambientOcclusionFromData, float specularOcclusionFromData, float3 diffuseColor, float3 fresnel0, out AmbientOcclusionFactor aoFactor)
{
    float ao = min(ambientOcclusionFromData, _AmbientOcclusionTexture.Load(int3(positionSS, 0)));
    aoFactor.indirectAmbientOcclusion = ao.xxx;
    aoFactor.directAmbientOcclusion = ao.xxx;
    aoFactor.indirectSpecularOcclusion = specularOcclusionFromData.xxx;
    aoFactor.directSpecularOcclusion = float3(1.0, 1.0, 1.0);
}
void ApplyAmbientOcclusionFactor(AmbientOcclusionFactor aoFactor, inout BuiltinData builtinData, inout AggregateLighting lighting)
{
    builtinData.bakeDiffuseLighting *= aoFactor.indirectAmbientOcclusion;
    lighting.indirect.specularReflected *= aoFactor.indirectSpecularOcclusion;
    lighting.direct.diffuse *= aoFactor.directAmbientOcclusion;
}
#ifdef DEBUG_DISPLAY
void PostEvaluateBSDFDebugDisplay(AmbientOcclusionFactor aoFactor, BuiltinData builtinData, AggregateLighting lighting, float3 mipmapColor,
                                  inout LightLoopOutput lightLoopOutput)
{
}
#endif
#endif
