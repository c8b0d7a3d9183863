// Stand-in for SRP core's ShaderLibrary/Common.hlsl (17.0.3; 14.0.12 the same for these), with the parts
// of API/Vulkan.hlsl and Macros.hlsl it includes: only what the ABTF HDRP passes and this stand-in's
// HDRP files use. Cited by file:line of the 17.0.3 package; `cargo xtask unity-shaders` with
// ABTF_UNITY_HDRP_PACKAGES compares every declaration here with Unity's (name and parameter count).
#ifndef UNITY_COMMON_INCLUDED
#define UNITY_COMMON_INCLUDED

// API/Vulkan.hlsl:32, 18-19, 63-64 (desktop: real is float, Common.hlsl:258-280).
#define ZERO_INITIALIZE(type, name) name = (type)0;
#define UNITY_BRANCH [branch]
#define UNITY_FLATTEN [flatten]
#define UNITY_UNROLL [unroll]
#define CBUFFER_START(name) cbuffer name {
#define CBUFFER_END };
#define real float
#define real2 float2
#define real3 float3
#define real4 float4

// Macros.hlsl:23, 70.
#define PI 3.14159265358979323846
#define FLT_EPS 5.960464478e-8

// Common.hlsl:1364-1372.
struct PositionInputs
{
    float3 positionWS;
    float2 positionNDC;
    uint2 positionSS;
    uint2 tileCoord;
    float deviceDepth;
    float linearDepth;
};

// Common.hlsl:1509.
float3 SafeNormalize(float3 inVec)
{
    float dp3 = max(1.175494351e-38, dot(inVec, inVec));
    return inVec * rsqrt(dp3);
}

// Common.hlsl:1623: clip() by the cross-fade dither pattern.
void LODDitheringTransition(uint2 fadeMaskSeed, float ditherFactor)
{
    float p = frac(dot(float2(fadeMaskSeed), float2(0.0671, 0.00583)) * 52.9829);
    clip(ditherFactor > 0.0 ? ditherFactor - p : -ditherFactor + p - 1.0);
}

#endif
