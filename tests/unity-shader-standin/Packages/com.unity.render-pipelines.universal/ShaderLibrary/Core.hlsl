// Stand-in (declarations only) of URP 14 (Unity 2022.3) ShaderLibrary/Core.hlsl members the ABTF
// shaders use. See tests/unity-shader-standin/README.md.
#ifndef UNIVERSAL_PIPELINE_CORE_INCLUDED
#define UNIVERSAL_PIPELINE_CORE_INCLUDED

#define CBUFFER_START(name) cbuffer name {
#define CBUFFER_END };
#define real float
#define real3 float3

float4x4 unity_ObjectToWorld;
float4x4 unity_WorldToObject;
float4x4 unity_MatrixVP;
float4 unity_WorldTransformParams;
float3 _WorldSpaceCameraPos;
float4 _ScreenParams;

struct VertexPositionInputs
{
    float3 positionWS;
    float3 positionVS;
    float4 positionCS;
    float4 positionNDC;
};

struct VertexNormalInputs
{
    real3 tangentWS;
    real3 bitangentWS;
    float3 normalWS;
};

float3 TransformObjectToWorld(float3 positionOS)
{
    return mul(unity_ObjectToWorld, float4(positionOS, 1.0)).xyz;
}

float4 TransformObjectToHClip(float3 positionOS)
{
    return mul(unity_MatrixVP, float4(TransformObjectToWorld(positionOS), 1.0));
}

VertexPositionInputs GetVertexPositionInputs(float3 positionOS)
{
    VertexPositionInputs o;
    o.positionWS = TransformObjectToWorld(positionOS);
    o.positionVS = o.positionWS;
    o.positionCS = mul(unity_MatrixVP, float4(o.positionWS, 1.0));
    o.positionNDC = o.positionCS;
    return o;
}

VertexNormalInputs GetVertexNormalInputs(float3 normalOS, float4 tangentOS)
{
    VertexNormalInputs o;
    o.normalWS = normalize(mul(normalOS, (float3x3)unity_WorldToObject));
    o.tangentWS = normalize(mul((float3x3)unity_ObjectToWorld, tangentOS.xyz));
    o.bitangentWS = cross(o.normalWS, o.tangentWS) * (tangentOS.w * unity_WorldTransformParams.w);
    return o;
}

float3 GetWorldSpaceViewDir(float3 positionWS)
{
    return _WorldSpaceCameraPos - positionWS;
}

float2 GetNormalizedScreenSpaceUV(float4 positionCS)
{
    return positionCS.xy / _ScreenParams.xy;
}

#endif
