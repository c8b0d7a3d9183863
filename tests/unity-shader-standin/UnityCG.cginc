// Stand-in (declarations only) of Unity's Built-in shader includes, as the ABTF shaders use them. Each
// member is named and typed as in the Unity 2022.3 built-in shader sources (builtin_shaders-2022.3):
//   HLSLSupport.cginc        fixed* = half* (non-GLSL targets), UNITY_BRANCH, UNITY_POSITION
//   UnityShaderVariables.cginc  unity_ObjectToWorld, unity_WorldToObject, unity_MatrixVP,
//                            unity_WorldTransformParams, _WorldSpaceCameraPos, _WorldSpaceLightPos0,
//                            _LightPositionRange, unity_LightShadowBias, unity_WorldToShadow,
//                            unity_SHAr … unity_SHC (half4, UnityLighting: the object's SH probe, ForwardBase)
//   UnityCG.cginc            UnityObjectToClipPos, UnityObjectToWorldNormal, UnityObjectToWorldDir,
//                            ComputeScreenPos, UnityEncodeCubeShadowDepth, UnityClipSpaceShadowCasterPos,
//                            UnityApplyLinearShadowBias, V2F_SHADOW_CASTER, TRANSFER_SHADOW_CASTER_NORMALOFFSET,
//                            SHADOW_CASTER_FRAGMENT (the SHADOWS_CUBE && !SHADOWS_CUBE_IN_DEPTH_TEX split
//                            is Unity's; the bodies are placeholders). See README.md.
#ifndef UNITY_CG_INCLUDED
#define UNITY_CG_INCLUDED

#define CBUFFER_START(name) cbuffer name {
#define CBUFFER_END };
#define UNITY_BRANCH [branch]
#define UNITY_POSITION(pos) float4 pos : SV_POSITION
#define fixed half
#define fixed2 half2
#define fixed3 half3
#define fixed4 half4
#define unityShadowCoord float
#define unityShadowCoord2 float2
#define unityShadowCoord3 float3
#define unityShadowCoord4 float4
#define unityShadowCoord4x4 float4x4

float4x4 unity_ObjectToWorld;
float4x4 unity_WorldToObject;
float4x4 unity_MatrixVP;
float4 unity_WorldTransformParams; // w: -1 for negatively scaled objects
float3 _WorldSpaceCameraPos;
float4 _WorldSpaceLightPos0;       // directional: direction (w 0); point/spot: position (w 1)
float4 _LightPositionRange;        // xyz: light position, w: 1 / range
float4 unity_LightShadowBias;
half4 unity_SHAr;
half4 unity_SHAg;
half4 unity_SHAb;
half4 unity_SHBr;
half4 unity_SHBg;
half4 unity_SHBb;
half4 unity_SHC;
float4x4 unity_WorldToShadow[4];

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

float4 ComputeScreenPos(float4 pos)
{
    float4 o = pos * 0.5f;
    o.xy = float2(o.x, o.y) + o.w;
    o.zw = pos.zw;
    return o;
}

float4 UnityEncodeCubeShadowDepth(float z)
{
    return float4(z, z, z, z);
}

float4 UnityClipSpaceShadowCasterPos(float4 vertex, float3 normal)
{
    float4 wPos = mul(unity_ObjectToWorld, vertex);
    float3 wNormal = UnityObjectToWorldNormal(normal);
    wPos.xyz -= wNormal * unity_LightShadowBias.z;
    return mul(unity_MatrixVP, wPos);
}

float4 UnityApplyLinearShadowBias(float4 clipPos)
{
    clipPos.z += saturate(unity_LightShadowBias.x / clipPos.w);
    return clipPos;
}

#if defined(SHADOWS_CUBE) && !defined(SHADOWS_CUBE_IN_DEPTH_TEX)
    #define V2F_SHADOW_CASTER_NOPOS float3 vec : TEXCOORD0;
    #define TRANSFER_SHADOW_CASTER_NOPOS(o, opos) \
        o.vec = mul(unity_ObjectToWorld, v.vertex).xyz - _LightPositionRange.xyz; opos = UnityObjectToClipPos(v.vertex.xyz);
    #define TRANSFER_SHADOW_CASTER_NORMALOFFSET(o) TRANSFER_SHADOW_CASTER_NOPOS(o, o.pos)
    #define SHADOW_CASTER_FRAGMENT(i) return UnityEncodeCubeShadowDepth((length(i.vec) + unity_LightShadowBias.x) * _LightPositionRange.w);
#else
    #define V2F_SHADOW_CASTER_NOPOS
    #define TRANSFER_SHADOW_CASTER_NOPOS(o, opos) \
        opos = UnityClipSpaceShadowCasterPos(v.vertex, v.normal); opos = UnityApplyLinearShadowBias(opos);
    #define TRANSFER_SHADOW_CASTER_NORMALOFFSET(o) TRANSFER_SHADOW_CASTER_NOPOS(o, o.pos)
    #define SHADOW_CASTER_FRAGMENT(i) return 0;
#endif
#define V2F_SHADOW_CASTER V2F_SHADOW_CASTER_NOPOS UNITY_POSITION(pos)

#endif
