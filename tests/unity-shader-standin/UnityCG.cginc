// Stand-in (declarations only) of Unity 2022.3 Built-in UnityCG.cginc / UnityShaderVariables.cginc /
// HLSLSupport.cginc members the ABTF shaders use. See README.md.
#ifndef UNITY_CG_INCLUDED
#define UNITY_CG_INCLUDED

#define CBUFFER_START(name) cbuffer name {
#define CBUFFER_END };

float4x4 unity_ObjectToWorld;
float4x4 unity_WorldToObject;
float4x4 unity_MatrixVP;
float4 unity_WorldTransformParams; // w: -1 for negatively scaled objects
float3 _WorldSpaceCameraPos;
float4 _WorldSpaceLightPos0;       // directional: direction (w 0); point/spot: position (w 1)

float4 UnityObjectToClipPos(float3 pos)
{
    return mul(unity_MatrixVP, mul(unity_ObjectToWorld, float4(pos, 1.0)));
}

float3 UnityObjectToWorldNormal(float3 norm)
{
    return normalize(mul(norm, (float3x3)unity_WorldToObject));
}

float3 UnityObjectToWorldDir(float3 dir)
{
    return normalize(mul((float3x3)unity_ObjectToWorld, dir));
}

#endif
