// Stand-in for HDRP's Runtime/Material/BuiltinGIUtilities.hlsl (17.0.3): SampleBakedGI (line 128) as the
// legacy light probe path of EvaluateLightProbeBuiltin (line 110: unity_SH* at the normal, irradiance / π).
#ifndef UNITY_BUILTIN_GI_UTILITIES_INCLUDED
#define UNITY_BUILTIN_GI_UTILITIES_INCLUDED
float3 EvaluateLightProbe(float3 normalWS)
{
    float4 n = float4(normalWS, 1.0);
    float3 l01 = float3(dot(unity_SHAr, n), dot(unity_SHAg, n), dot(unity_SHAb, n));
    float4 q = normalWS.xyzz * normalWS.yzzx;
    float3 l2 = float3(dot(unity_SHBr, q), dot(unity_SHBg, q), dot(unity_SHBb, q));
    return l01 + l2 + unity_SHC.rgb * (normalWS.x * normalWS.x - normalWS.y * normalWS.y);
}
void SampleBakedGI(PositionInputs posInputs, float3 normalWS, float3 backNormalWS, uint renderingLayers,
                   float2 uvStaticLightmap, float2 uvDynamicLightmap,
                   out float3 bakeDiffuseLighting, out float3 backBakeDiffuseLighting)
{
    bakeDiffuseLighting = EvaluateLightProbe(normalWS);
    backBakeDiffuseLighting = EvaluateLightProbe(backNormalWS);
}
#endif
