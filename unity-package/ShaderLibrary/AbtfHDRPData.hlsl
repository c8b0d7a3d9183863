// AbtfHDRPData.hlsl — the mesh data the HDRP passes read and GetSurfaceAndBuiltinData, the function every
// HDRP ShaderPass*.hlsl calls to turn the interpolated FragInputs into the material's SurfaceData and
// HDRP's BuiltinData. After HDRP's Material/AxF/ShaderPass/AxFSharePass.hlsl (the ATTRIBUTES_NEED_* /
// VARYINGS_NEED_* switches, then RenderPipeline/ShaderPass/VaryingMesh.hlsl) and Material/AxF/AxFData.hlsl
// (GetSurfaceAndBuiltinData: LODDitheringTransition for LOD_FADE_CROSSFADE, InitBuiltinData with uv1 /
// uv2 for the lightmaps, PostInitBuiltinData), HDRP 17.0.3 and 14.
//
// Include after AbtfHDRPMaterial.hlsl; define SHADERPASS first.

#ifndef ABTF_HDRP_DATA_INCLUDED
#define ABTF_HDRP_DATA_INCLUDED

#ifndef SHADERPASS
#error Define SHADERPASS before including AbtfHDRPData.hlsl
#endif

// Every pass gets the normal, the tangent and uv0 (the lookup's frame and uv; the depth passes write
// the normal buffer), uv1 / uv2 for static / dynamic lightmaps.
#define ATTRIBUTES_NEED_NORMAL
#define ATTRIBUTES_NEED_TANGENT
#define ATTRIBUTES_NEED_TEXCOORD0
#define ATTRIBUTES_NEED_TEXCOORD1
#if defined(DYNAMICLIGHTMAP_ON) || defined(DEBUG_DISPLAY) || (SHADERPASS == SHADERPASS_LIGHT_TRANSPORT)
    #define ATTRIBUTES_NEED_TEXCOORD2
#endif
#if defined(DEBUG_DISPLAY) || defined(EDITOR_VISUALIZATION)
    #define ATTRIBUTES_NEED_TEXCOORD3
#endif

#define VARYINGS_NEED_POSITION_WS
#define VARYINGS_NEED_TANGENT_TO_WORLD
#define VARYINGS_NEED_TEXCOORD0
#define VARYINGS_NEED_TEXCOORD1
#ifdef ATTRIBUTES_NEED_TEXCOORD2
    #define VARYINGS_NEED_TEXCOORD2
#endif
#ifdef ATTRIBUTES_NEED_TEXCOORD3
    #define VARYINGS_NEED_TEXCOORD3
#endif

#include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/VaryingMesh.hlsl"
// InitBuiltinData / PostInitBuiltinData, LODDitheringTransition (AxFData.hlsl:33-34).
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/BuiltinUtilities.hlsl"
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/MaterialUtilities.hlsl"

// Whether this pass shades (and so sets up the lookup): the forward pass, and the light transport (META)
// pass, which reports the material's response to a uniform sky to the lightmapper.
#if (SHADERPASS == SHADERPASS_FORWARD) || (SHADERPASS == SHADERPASS_LIGHT_TRANSPORT)
    #define ABTF_HDRP_SHADES 1
#else
    #define ABTF_HDRP_SHADES 0
#endif

void GetSurfaceAndBuiltinData(FragInputs input, float3 V, inout PositionInputs posInput, out SurfaceData surfaceData, out BuiltinData builtinData RAY_TRACING_OPTIONAL_PARAMETERS)
{
#if !defined(SHADER_STAGE_RAY_TRACING) && defined(LOD_FADE_CROSSFADE)
    LODDitheringTransition(ComputeFadeMaskSeed(V, posInput.positionSS), unity_LODFade.x);
#endif
    ZERO_INITIALIZE(SurfaceData, surfaceData);
    // HDRP's TBN rows: tangent, bitangent (its sign applied), normal (FragInputs.hlsl).
    float3 normalWS = input.tangentToWorld[2];
    float3 tangentWS = input.tangentToWorld[0];
    float3 bitangentWS = input.tangentToWorld[1];
    // Seen from behind (a double-sided draw): the lookup's view factor is 0 there anyway.
    float3 n = SafeNormalize(normalWS);
    surfaceData.normalWS = n;
    surfaceData.geomNormalWS = n;
    surfaceData.ambientOcclusion = 1.0;
    surfaceData.specularOcclusion = 1.0;
    surfaceData.hasPixel = 0.0;
#if ABTF_HDRP_SHADES
    float sign = dot(cross(normalWS, tangentWS), bitangentWS) < 0.0 ? -1.0 : 1.0;
    float2 uv = input.texCoord0.xy * _AbtfTiling.xy + _AbtfTiling.zw;
    // Derivatives of the camera-relative position: the same as of the absolute one.
    surfaceData.pixel = AbtfSetupPixel(uv, input.positionRWS, normalWS, float4(tangentWS, sign), V);
    surfaceData.hasPixel = 1.0;
#endif

    InitBuiltinData(posInput, 1.0, surfaceData.normalWS, -surfaceData.normalWS, input.texCoord1, input.texCoord2, builtinData);
    PostInitBuiltinData(V, posInput, surfaceData, builtinData);
#if defined(SHADER_STAGE_RAY_TRACING)
    alphaTestResult = true;
#endif
}

#endif // ABTF_HDRP_DATA_INCLUDED
