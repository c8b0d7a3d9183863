// Stand-in (declarations only) of Unity 2022.3 Built-in AutoLight.cginc (builtin_shaders-2022.3,
// CGIncludes/AutoLight.cginc), the macros the ABTF shaders use, with Unity's keyword structure:
//   SHADOW_COORDS(idx)  `unityShadowCoord4 _ShadowCoord : TEXCOORDidx` for SHADOWS_SCREEN / SHADOWS_DEPTH + SPOT,
//                       `unityShadowCoord3` for SHADOWS_CUBE, nothing without shadows
//   TRANSFER_SHADOW(a)  ComputeScreenPos(a.pos) (screen-space), unity_WorldToShadow[0] × world(v.vertex)
//                       (spot, or UNITY_NO_SCREENSPACE_SHADOWS), world(v.vertex) − _LightPositionRange (cube)
//   UNITY_SHADOW_ATTENUATION(a, worldPos)  reads a._ShadowCoord for screen-space shadows, else the
//                       shadow at worldPos (UnityComputeForwardShadows)
//   UNITY_LIGHT_ATTENUATION(destName, input, worldPos)  declares `fixed destName` (attenuation × shadow)
//                       for the pass's light keyword (POINT, SPOT, DIRECTIONAL, POINT_COOKIE,
//                       DIRECTIONAL_COOKIE); like Unity's it also declares locals `lightCoord` / `shadow`,
//                       and is undefined when no light keyword is (multi_compile_fwdbase / _fwdadd always
//                       set one).
// Textures are Texture2D + SamplerState here (Unity: sampler2D / tex2D); the bodies are placeholders.
#ifndef AUTOLIGHT_INCLUDED
#define AUTOLIGHT_INCLUDED
float4x4 unity_WorldToLight;
Texture2D _LightTexture0;
SamplerState sampler_LightTexture0;
Texture2D _LightTextureB0;
SamplerState sampler_LightTextureB0;
Texture2D _ShadowMapTexture;
SamplerState sampler_ShadowMapTexture;

half UnityComputeForwardShadows(float2 lightmapUV, float3 worldPos, float4 screenPos)
{
#if defined(SHADOWS_SCREEN) || defined(SHADOWS_DEPTH) || defined(SHADOWS_CUBE)
    float4 c = mul(unity_WorldToShadow[0], float4(worldPos, 1.0)) + screenPos;
    return (half)_ShadowMapTexture.SampleLevel(sampler_ShadowMapTexture, c.xy / max(c.w, 1e-6), 0.0).r;
#else
    return 1.0;
#endif
}

#if defined(SHADOWS_SCREEN)
    #if defined(UNITY_NO_SCREENSPACE_SHADOWS)
        #define TRANSFER_SHADOW(a) a._ShadowCoord = mul(unity_WorldToShadow[0], mul(unity_ObjectToWorld, v.vertex));
    #else
        #define TRANSFER_SHADOW(a) a._ShadowCoord = ComputeScreenPos(a.pos);
    #endif
    #define SHADOW_COORDS(idx1) unityShadowCoord4 _ShadowCoord : TEXCOORD##idx1;
    #define UNITY_SHADOW_ATTENUATION(a, worldPos) UnityComputeForwardShadows(0, worldPos, a._ShadowCoord)
#elif defined(SHADOWS_DEPTH) && defined(SPOT)
    #define SHADOW_COORDS(idx1) unityShadowCoord4 _ShadowCoord : TEXCOORD##idx1;
    #define TRANSFER_SHADOW(a) a._ShadowCoord = mul(unity_WorldToShadow[0], mul(unity_ObjectToWorld, v.vertex));
    #define UNITY_SHADOW_ATTENUATION(a, worldPos) UnityComputeForwardShadows(0, worldPos, 0)
#elif defined(SHADOWS_CUBE)
    #define SHADOW_COORDS(idx1) unityShadowCoord3 _ShadowCoord : TEXCOORD##idx1;
    #define TRANSFER_SHADOW(a) a._ShadowCoord.xyz = mul(unity_ObjectToWorld, v.vertex).xyz - _LightPositionRange.xyz;
    #define UNITY_SHADOW_ATTENUATION(a, worldPos) UnityComputeForwardShadows(0, worldPos, 0)
#else
    #define SHADOW_COORDS(idx1)
    #define TRANSFER_SHADOW(a)
    #define UNITY_SHADOW_ATTENUATION(a, worldPos) UnityComputeForwardShadows(0, worldPos, 0)
#endif

#if defined(POINT)
    #define UNITY_LIGHT_ATTENUATION(destName, input, worldPos) \
        unityShadowCoord3 lightCoord = mul(unity_WorldToLight, unityShadowCoord4(worldPos, 1)).xyz; \
        fixed shadow = UNITY_SHADOW_ATTENUATION(input, worldPos); \
        fixed destName = (fixed)_LightTexture0.Sample(sampler_LightTexture0, dot(lightCoord, lightCoord).rr).r * shadow;
#endif
#if defined(SPOT)
    #define UNITY_LIGHT_ATTENUATION(destName, input, worldPos) \
        unityShadowCoord4 lightCoord = mul(unity_WorldToLight, unityShadowCoord4(worldPos, 1)); \
        fixed shadow = UNITY_SHADOW_ATTENUATION(input, worldPos); \
        fixed destName = (fixed)((lightCoord.z > 0) * _LightTexture0.Sample(sampler_LightTexture0, lightCoord.xy / lightCoord.w + 0.5).w \
            * _LightTextureB0.Sample(sampler_LightTextureB0, dot(lightCoord.xyz, lightCoord.xyz).xx).r) * shadow;
#endif
#if defined(DIRECTIONAL)
    #define UNITY_LIGHT_ATTENUATION(destName, input, worldPos) fixed destName = UNITY_SHADOW_ATTENUATION(input, worldPos);
#endif
#if defined(POINT_COOKIE)
    #define UNITY_LIGHT_ATTENUATION(destName, input, worldPos) \
        unityShadowCoord3 lightCoord = mul(unity_WorldToLight, unityShadowCoord4(worldPos, 1)).xyz; \
        fixed shadow = UNITY_SHADOW_ATTENUATION(input, worldPos); \
        fixed destName = (fixed)_LightTextureB0.Sample(sampler_LightTextureB0, dot(lightCoord, lightCoord).rr).r * shadow;
#endif
#if defined(DIRECTIONAL_COOKIE)
    #define UNITY_LIGHT_ATTENUATION(destName, input, worldPos) \
        unityShadowCoord2 lightCoord = mul(unity_WorldToLight, unityShadowCoord4(worldPos, 1)).xy; \
        fixed shadow = UNITY_SHADOW_ATTENUATION(input, worldPos); \
        fixed destName = (fixed)_LightTexture0.Sample(sampler_LightTexture0, lightCoord).w * shadow;
#endif
#endif
