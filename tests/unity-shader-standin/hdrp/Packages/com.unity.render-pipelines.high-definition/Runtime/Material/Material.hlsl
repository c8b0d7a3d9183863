// Stand-in for HDRP's Runtime/Material/Material.hlsl (17.0.3): SRP core's BSDF.hlsl CBSDF (line 20), the
// decal switch (line 22), HDRP's BuiltinData (Material/Builtin/BuiltinData.cs.hlsl:29-57, included at
// line 187) and ApplyBlendMode (opaque: line 38-58).
#ifndef UNITY_MATERIAL_INCLUDED
#define UNITY_MATERIAL_INCLUDED

struct CBSDF
{
    float3 diffR;
    float3 specR;
    float3 diffT;
    float3 specT;
};

#define HAVE_DECALS ((defined(DECALS_3RT) || defined(DECALS_4RT)) && !defined(_DISABLE_DECALS))

struct BuiltinData
{
    real opacity;
    real alphaClipTreshold;
    real3 bakeDiffuseLighting;
    real3 backBakeDiffuseLighting;
    real shadowMask0;
    real shadowMask1;
    real shadowMask2;
    real shadowMask3;
    real3 emissiveColor;
    real2 motionVector;
    real2 distortion;
    real distortionBlur;
    uint isLightmap;
    uint renderingLayers;
    float depthOffset;
};

struct LightTransportData
{
    real3 diffuseColor;
    real3 emissiveColor;
};

float4 ApplyBlendMode(float3 diffuseLighting, float3 specularLighting, float opacity)
{
    return float4(diffuseLighting + specularLighting, 1.0);
}

#endif
