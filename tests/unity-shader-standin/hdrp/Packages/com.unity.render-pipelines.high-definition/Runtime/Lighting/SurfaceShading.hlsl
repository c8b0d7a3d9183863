// Stand-in for HDRP's Runtime/Lighting/SurfaceShading.hlsl (17.0.3, lines 34-229): ShadeSurface_Directional
// and ShadeSurface_Punctual as the real ones run them — IsNonZeroBSDF, the light's colour and attenuation
// (EvaluateLight_*), its shadow (EvaluateShadow_*, GetNormalForShadowBias) tinted by ComputeShadowColor,
// ClampRoughness, then the material's EvaluateBSDF × colour × the light's dimmers
// (ShadeSurface_Infinitesimal).
#ifndef UNITY_SURFACE_SHADING_INCLUDED
#define UNITY_SURFACE_SHADING_INCLUDED
DirectLighting ShadeSurface_Infinitesimal(PreLightData preLightData, BSDFData bsdfData, float3 V, float3 L, float3 lightColor,
                                          float diffuseDimmer, float specularDimmer)
{
    DirectLighting lighting;
    ZERO_INITIALIZE(DirectLighting, lighting);
    if (max(max(lightColor.r, lightColor.g), lightColor.b) > 0) // Max3 (a TEMPLATE_3_REAL overload set in SRP core)
    {
        CBSDF cbsdf = EvaluateBSDF(V, L, preLightData, bsdfData);
        lighting.diffuse = cbsdf.diffR * lightColor * diffuseDimmer;
        lighting.specular = cbsdf.specR * lightColor * specularDimmer;
    }
    return lighting;
}
DirectLighting ShadeSurface_Directional(LightLoopContext lightLoopContext, PositionInputs posInput, BuiltinData builtinData,
                                        PreLightData preLightData, DirectionalLightData light, BSDFData bsdfData, float3 V)
{
    DirectLighting lighting;
    ZERO_INITIALIZE(DirectLighting, lighting);
    float3 L = -light.forward;
    if ((light.lightDimmer > 0) && IsNonZeroBSDF(V, L, preLightData, bsdfData))
    {
        float4 lightColor = EvaluateLight_Directional(lightLoopContext, posInput, light);
        lightColor.rgb *= lightColor.a;
        SHADOW_TYPE shadow = EvaluateShadow_Directional(lightLoopContext, posInput, light, builtinData, GetNormalForShadowBias(bsdfData));
        lightColor.rgb *= ComputeShadowColor(shadow, light.shadowTint, light.penumbraTint);
        ClampRoughness(preLightData, bsdfData, light.minRoughness);
        lighting = ShadeSurface_Infinitesimal(preLightData, bsdfData, V, L, lightColor.rgb, light.diffuseDimmer, light.specularDimmer);
    }
    return lighting;
}
DirectLighting ShadeSurface_Punctual(LightLoopContext lightLoopContext, PositionInputs posInput, BuiltinData builtinData,
                                     PreLightData preLightData, LightData light, BSDFData bsdfData, float3 V)
{
    DirectLighting lighting;
    ZERO_INITIALIZE(DirectLighting, lighting);
    float3 L;
    float4 distances;
    GetPunctualLightVectors(posInput.positionWS, light, L, distances);
    if ((light.lightDimmer > 0) && IsNonZeroBSDF(V, L, preLightData, bsdfData))
    {
        float4 lightColor = EvaluateLight_Punctual(lightLoopContext, posInput, light, L, distances);
        lightColor.rgb *= lightColor.a;
        SHADOW_TYPE shadow = EvaluateShadow_Punctual(lightLoopContext, posInput, light, builtinData, GetNormalForShadowBias(bsdfData), L, distances);
        lightColor.rgb *= ComputeShadowColor(shadow, light.shadowTint, light.penumbraTint);
        ClampRoughness(preLightData, bsdfData, light.minRoughness);
        lighting = ShadeSurface_Infinitesimal(preLightData, bsdfData, V, L, lightColor.rgb, light.diffuseDimmer, light.specularDimmer);
    }
    return lighting;
}
#endif
