// Stand-in for HDRP's Runtime/ShaderLibrary/ShaderVariables.hlsl (17.0.3), with the parts of SRP core's
// UnityInstancing.hlsl / SpaceTransforms.hlsl and HDRP's ShaderVariablesFunctions.hlsl it includes.
#ifndef UNITY_SHADER_VARIABLES_INCLUDED
#define UNITY_SHADER_VARIABLES_INCLUDED

// ShaderVariables.hlsl:46-50: the extra parameters of ray tracing passes (none in raster passes).
#define RAY_TRACING_OPTIONAL_PARAMETERS

// ShaderVariables.hlsl:60-90 (UnityPerDraw).
CBUFFER_START(UnityPerDraw)
    float4x4 unity_ObjectToWorld;
    float4x4 unity_WorldToObject;
    float4 unity_LODFade;
    float4 unity_WorldTransformParams;
    float4 unity_RenderingLayer;
    float4 unity_LightmapST;
    float4 unity_DynamicLightmapST;
    float4 unity_SHAr;
    float4 unity_SHAg;
    float4 unity_SHAb;
    float4 unity_SHBr;
    float4 unity_SHBg;
    float4 unity_SHBb;
    float4 unity_SHC;
    float4 unity_ProbeVolumeParams;
    float4x4 unity_MatrixPreviousM;
CBUFFER_END

// ShaderVariablesGlobal.cs.hlsl (_ViewMatrix … _ProbeExposureScale) as HDRP's frame constants.
CBUFFER_START(ShaderVariablesGlobal)
    float4x4 _ViewProjMatrix;
    float4x4 _PrevViewProjMatrix;
    float3 _WorldSpaceCameraPos_Internal;
    float4 _ScreenSize;
    float _ExposureFactor;
CBUFFER_END
Texture2D<float2> _ExposureTexture;

// UnityInstancing.hlsl (the non-instanced forms).
#define UNITY_VERTEX_INPUT_INSTANCE_ID
#define UNITY_VERTEX_OUTPUT_STEREO
#define UNITY_SETUP_INSTANCE_ID(input)
#define UNITY_TRANSFER_INSTANCE_ID(input, output)
#define UNITY_SETUP_STEREO_EYE_INDEX_POST_VERTEX(input)

// SpaceTransforms.hlsl:79, 115, 199 (camera-relative: HDRP's model matrix has the camera translation
// removed, ShaderVariables.hlsl:383-390).
float3 TransformObjectToWorld(float3 positionOS)
{
    return mul(unity_ObjectToWorld, float4(positionOS, 1.0)).xyz;
}
float4 TransformWorldToHClip(float3 positionWS)
{
    return mul(_ViewProjMatrix, float4(positionWS, 1.0));
}
float3 TransformObjectToWorldNormal(float3 normalOS, bool doNormalize = true)
{
    float3 n = mul(normalOS, (float3x3)unity_WorldToObject);
    return doNormalize ? SafeNormalize(n) : n;
}
float3 TransformObjectToWorldDir(float3 dirOS, bool doNormalize = true)
{
    float3 d = mul((float3x3)unity_ObjectToWorld, dirOS);
    return doNormalize ? SafeNormalize(d) : d;
}

// ShaderVariablesFunctions.hlsl:89: camera-relative, the camera is at the origin.
float3 GetWorldSpaceNormalizeViewDir(float3 positionRWS)
{
    return SafeNormalize(-positionRWS);
}

// The renderer's rendering layers: ShaderVariablesFunctions.hlsl GetMeshRenderingLayerMask (HDRP 17.0.3
// line 8), GetMeshRenderingLightLayer in HDRP 14 (line 11); only this stand-in's InitBuiltinData calls it.
uint STANDIN_MeshRenderingLayers()
{
    return asuint(unity_RenderingLayer.x);
}

// ShaderVariablesFunctions.hlsl:219.
uint2 ComputeFadeMaskSeed(float3 V, uint2 positionSS)
{
    return positionSS;
}

// ShaderVariables.hlsl:429: the exposure of the current frame (pre-exposure).
float GetCurrentExposureMultiplier()
{
    return _ExposureTexture.Load(int3(0, 0, 0)).x * _ExposureFactor;
}

#endif
