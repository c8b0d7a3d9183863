// Stand-in for HDRP's Runtime/Lighting/LightEvaluation.hlsl (17.0.3): what SurfaceShading.hlsl calls —
// EvaluateLight_Directional (line 260: colour × cookie, alpha the attenuation), GetPunctualLightVectors
// and EvaluateLight_Punctual (line 467: the windowed inverse-square and the spot cone, CommonLighting.hlsl
// SmoothWindowedDistanceAttenuation / SmoothAngleAttenuation), EvaluateShadow_Directional (line 300) and
// EvaluateShadow_Punctual (line 503) from the shadow maps.
#ifndef UNITY_LIGHT_EVALUATION_INCLUDED
#define UNITY_LIGHT_EVALUATION_INCLUDED
Texture2D _ShadowmapCascadeAtlas;
Texture2D _ShadowmapAtlas;
float4 EvaluateLight_Directional(LightLoopContext lightLoopContext, PositionInputs posInput, DirectionalLightData light)
{
    return float4(light.color, 1.0);
}
void GetPunctualLightVectors(float3 positionWS, LightData light, out float3 L, out float4 distances)
{
    float3 lightToSample = positionWS - light.positionRWS;
    float distSq = max(dot(lightToSample, lightToSample), 1e-8);
    float distRcp = rsqrt(distSq);
    L = -lightToSample * distRcp;
    distances = float4(distSq * distRcp, distSq, distRcp, dot(lightToSample, light.forward));
}
float4 EvaluateLight_Punctual(LightLoopContext lightLoopContext, PositionInputs posInput, LightData light, float3 L, float4 distances)
{
    float x = distances.y * light.rangeAttenuationScale;
    float window = saturate(light.rangeAttenuationBias - x * x);
    float attenuation = window * window * distances.z * distances.z;
    if (light.lightType == GPULIGHTTYPE_SPOT)
    {
        float c = saturate(dot(-L, light.forward) * light.angleScale + light.angleOffset);
        attenuation *= c * c;
    }
    return float4(light.color, attenuation);
}
SHADOW_TYPE EvaluateShadow_Directional(LightLoopContext lightLoopContext, PositionInputs posInput, DirectionalLightData light, BuiltinData builtinData, float3 N)
{
    return _ShadowmapCascadeAtlas.Load(int3(posInput.positionSS, 0)).x;
}
// LightEvaluation.hlsl:568 (HDRP 14: 514): the rectangle's shadow map (GetRectAreaShadowAttenuation,
// HDShadow.hlsl:97), with the shadowmask and the light's shadow dimmer.
SHADOW_TYPE EvaluateShadow_RectArea(LightLoopContext lightLoopContext, PositionInputs posInput, LightData light, BuiltinData builtinData, float3 N, float3 L, float dist)
{
    if (light.shadowIndex < 0)
        return 1.0;
    float shadow = GetRectAreaShadowAttenuation(lightLoopContext.shadowContext, posInput.positionSS, posInput.positionWS, N, light.shadowIndex, L, dist);
    return lerp(1.0, shadow, light.shadowDimmer);
}
SHADOW_TYPE EvaluateShadow_Punctual(LightLoopContext lightLoopContext, PositionInputs posInput, LightData light, BuiltinData builtinData, float3 N, float3 L, float4 distances)
{
    return light.shadowIndex >= 0 ? _ShadowmapAtlas.Load(int3(posInput.positionSS, 0)).x : 1.0;
}
#endif
