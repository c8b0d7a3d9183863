// AbtfHDRPMaterial.hlsl — the ABTF material for HDRP's light loop: what HDRP's Lit.hlsl / AxF.hlsl
// supply to LightLoop.hlsl and the ShaderPass*.hlsl files (SurfaceData, BSDFData, PreLightData, the
// EvaluateBSDF_* functions, PostEvaluateBSDF, the debug and light transport hooks), written for a
// measured response instead of an analytic BRDF. HDRP does everything else, as for its own materials:
// the light lists (FPTL / clustered), light layers, cookies, physical light units, directional
// (cascades), punctual and area shadows, contact shadows and screen-space shadows
// (Lighting/SurfaceShading.hlsl: ShadeSurface_Directional / ShadeSurface_Punctual call EvaluateLight_*,
// EvaluateShadow_* and then our EvaluateBSDF), lightmaps / light probes / Adaptive Probe Volumes
// (builtinData.bakeDiffuseLighting, BuiltinGIUtilities.hlsl SampleBakedGI and LightLoop.hlsl's APV
// path), exposure (ShaderPassForward.hlsl multiplies the light loop's output by
// GetCurrentExposureMultiplier()) and fog (opaque objects are fogged by HDRP's atmospheric scattering
// pass after the opaque pass; ShaderPassForward.hlsl applies EvaluateAtmosphericScattering only to
// transparent materials).
//
// Everything cited is HDRP 17.0.3 (Unity 6000.0, Packages/com.unity.render-pipelines.high-definition,
// Runtime/...) unless it says otherwise; HDRP 14 (Unity 2022.3) has the same interface except where an
// `#if UNITY_VERSION` below says so. Structure after Runtime/Material/AxF/AxF.hlsl (the measured-material
// shader HDRP ships: EvaluateBSDF_Directional / _Punctual → ShadeSurface_*, lines 2155-2176;
// EvaluateBSDF_ScreenSpaceReflection, lines 2344-2355; PostEvaluateBSDF, lines 2651-2675).
//
// Include after HDRP's Material.hlsl and (for the lit pass) Lighting.hlsl + LightLoopDef.hlsl with
// HAS_LIGHTLOOP defined, and after AbtfInput.hlsl; AbtfHDRPData.hlsl supplies GetSurfaceAndBuiltinData.

#ifndef ABTF_HDRP_MATERIAL_INCLUDED
#define ABTF_HDRP_MATERIAL_INCLUDED

#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/NormalBuffer.hlsl"
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/BuiltinGIUtilities.hlsl"
#include "Packages/com.abtf.unity/ShaderLibrary/AbtfLighting.hlsl"
#include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPLights.hlsl"

// What the material knows at a pixel. HDRP's generated structs (Lit.cs.hlsl) are plain structs too;
// nothing outside the material reads their fields except normalWS (LightLoop.hlsl: UseScreenSpaceShadow,
// the APV and ambient probe paths, ApplyDebug) and the debug views.
struct SurfaceData
{
    float3 normalWS;      // the interpolated normal (no normal map: the capture holds the relief)
    float3 geomNormalWS;  // the same; shadow bias (GetNormalForShadowBias)
    float ambientOcclusion;
    float specularOcclusion;
    // Whether `pixel` was set up (the lit and light transport passes; depth-only passes skip the lookup).
    float hasPixel;
    AbtfPixel pixel;
};

struct BSDFData
{
    float3 normalWS;
    float3 geomNormalWS;
    float ambientOcclusion;
    float specularOcclusion;
    float perceptualRoughness; // 1: HDRP's screen-space reflections skip the material (NormalBuffer)
    // The material's response to a uniform sky of radiance 1 seen from the view direction (its SH
    // projection's band 0; 0 without ABTF_SH_AMBIENT): what multiplies HDRP's baked diffuse lighting
    // where HDRP supplies an irradiance rather than SH coefficients (lightmaps, APV).
    float3 ambientAlbedo;
    float hasPixel;
    AbtfPixel pixel;
};

struct PreLightData
{
    float unused;
};

// A uniform sky of radiance 1 in Unity's SH constant layout (SH(n) = 1 for every n; abtf_sh.hlsl).
AbtfShProbe AbtfUniformProbe()
{
    float4 one = float4(0.0, 0.0, 0.0, 1.0);
    float4 zero = float4(0.0, 0.0, 0.0, 0.0);
    return AbtfShProbeOf(one, one, one, zero, zero, zero, zero);
}

//-----------------------------------------------------------------------------
// Conversions (AxF.hlsl: ConvertSurfaceDataToNormalData 1146, ConvertSurfaceDataToBSDFData 1264)
//-----------------------------------------------------------------------------

NormalData ConvertSurfaceDataToNormalData(SurfaceData surfaceData)
{
    NormalData normalData;
    normalData.normalWS = surfaceData.normalWS;
    // A measured, diffuse-dominated response: no screen-space reflection rays (SSR reads this).
    normalData.perceptualRoughness = 1.0;
    return normalData;
}

BSDFData ConvertSurfaceDataToBSDFData(uint2 positionSS, SurfaceData surfaceData)
{
    BSDFData bsdfData;
    ZERO_INITIALIZE(BSDFData, bsdfData);
    bsdfData.normalWS = surfaceData.normalWS;
    bsdfData.geomNormalWS = surfaceData.geomNormalWS;
    bsdfData.ambientOcclusion = surfaceData.ambientOcclusion;
    bsdfData.specularOcclusion = surfaceData.specularOcclusion;
    bsdfData.perceptualRoughness = 1.0;
    bsdfData.hasPixel = surfaceData.hasPixel;
    bsdfData.pixel = surfaceData.pixel;
    bsdfData.ambientAlbedo = float3(0.0, 0.0, 0.0);
    UNITY_BRANCH if (ABTF_ON_SH_AMBIENT && surfaceData.hasPixel > 0.5)
        bsdfData.ambientAlbedo = AbtfShadeAmbientFrom(surfaceData.pixel, AbtfUniformProbe());
    return bsdfData;
}

PreLightData GetPreLightData(float3 V, PositionInputs posInput, inout BSDFData bsdfData)
{
    PreLightData preLightData;
    ZERO_INITIALIZE(PreLightData, preLightData);
    return preLightData;
}

//-----------------------------------------------------------------------------
// Hooks HDRP calls on every material (AxF.hlsl 1002-1024, 1376)
//-----------------------------------------------------------------------------

// The debug views' base colour (Debug/DebugDisplay, LightLoop.hlsl's matcap view).
float4 GetDiffuseOrDefaultColor(BSDFData bsdfData, float replace)
{
    return float4(bsdfData.ambientAlbedo, 0.0);
}

float3 GetNormalForShadowBias(BSDFData bsdfData)
{
    return bsdfData.geomNormalWS;
}

float GetAmbientOcclusionForMicroShadowing(BSDFData bsdfData)
{
    return 1.0; // the measured response already holds the sample's own shadowing
}

void ClampRoughness(inout PreLightData preLightData, inout BSDFData bsdfData, float minRoughness)
{
}

// Split lighting is for subsurface scattering (ShaderPassForward.hlsl: OUTPUT_SPLIT_LIGHTING).
bool ShouldOutputSplitLighting(BSDFData bsdfData)
{
    return false;
}

// The debug view hooks (Debug/DebugDisplayMaterial.hlsl GetMaterialDebugColor). HDRP's generated
// GetGenerated*Debug cover a material's .cs struct; this material has none, so a view shows nothing
// material-specific, and the PBR validator reports nothing (a measured response has no albedo range).
void GetSurfaceDataDebug(uint paramId, SurfaceData surfaceData, inout float3 result, inout bool needLinearToSRGB)
{
}

void GetBSDFDataDebug(uint paramId, BSDFData bsdfData, inout float3 result, inout bool needLinearToSRGB)
{
}

void GetPBRValidatorDebug(SurfaceData surfaceData, inout float3 result)
{
    result = float3(0.0, 0.0, 0.0);
}

//-----------------------------------------------------------------------------
// Baked and probe lighting (AxF.hlsl 1773-1789; BuiltinUtilities.hlsl PostInitBuiltinData and
// LightLoop.hlsl 455-520 call it)
//-----------------------------------------------------------------------------

#define MODIFY_BAKED_DIFFUSE_LIGHTING

// HDRP hands the material an irradiance / π at the normal (SampleBakedGI: lightmaps, legacy light
// probes, APV, or the ambient probe in LightLoop.hlsl's APV fallback). Where that came from the
// object's SH constants (no lightmap, no APV: EvaluateLightProbeBuiltin evaluates unity_SH*), the
// material is shaded against the full SH probe, as in URP and Built-in; elsewhere the irradiance is
// multiplied by the material's response to a uniform sky (exact for a uniform environment; a
// directional ambient loses its direction there, which the manual says).
void ModifyBakedDiffuseLighting(float3 V, PositionInputs posInput, PreLightData preLightData, BSDFData bsdfData, inout BuiltinData builtinData)
{
    if (!ABTF_ON_SH_AMBIENT || bsdfData.hasPixel < 0.5)
    {
        builtinData.bakeDiffuseLighting = float3(0.0, 0.0, 0.0);
        return;
    }
#if !defined(LIGHTMAP_ON) && !defined(DYNAMICLIGHTMAP_ON) && !defined(PROBE_VOLUMES_L1) && !defined(PROBE_VOLUMES_L2)
    // Not a Light Probe Proxy Volume either (BuiltinGIUtilities.hlsl EvaluateLightProbeBuiltin).
    if (unity_ProbeVolumeParams.x == 0.0)
    {
        builtinData.bakeDiffuseLighting = AbtfShadeAmbient(bsdfData.pixel);
        return;
    }
#endif
    builtinData.bakeDiffuseLighting *= bsdfData.ambientAlbedo;
}

LightTransportData GetLightTransportData(SurfaceData surfaceData, BuiltinData builtinData, BSDFData bsdfData)
{
    // What the lightmapper bounces: the response to a uniform sky (the closest a measured table has to
    // an albedo). Nothing emitted.
    LightTransportData lightTransportData;
    lightTransportData.diffuseColor = bsdfData.ambientAlbedo;
    lightTransportData.emissiveColor = float3(0.0, 0.0, 0.0);
    return lightTransportData;
}

//-----------------------------------------------------------------------------
// The light loop's material functions (HAS_LIGHTLOOP: the ForwardOnly pass)
//-----------------------------------------------------------------------------

#ifdef HAS_LIGHTLOOP

bool IsNonZeroBSDF(float3 V, float3 L, PreLightData preLightData, BSDFData bsdfData)
{
    // Light above the geometric surface, a pixel whose lookup was set up and seen from above.
    return dot(bsdfData.normalWS, L) > 0.0 && bsdfData.hasPixel > 0.5 && bsdfData.pixel.viewFactor > 0.0;
}

// The response to one light of unit colour (ShadeSurface_Infinitesimal multiplies by the light's
// colour, attenuation, cookie and shadow): the measured table at L, with cos θ already in it, times the
// view factor. All diffuse: the table does not separate lobes.
CBSDF EvaluateBSDF(float3 V, float3 L, PreLightData preLightData, BSDFData bsdfData)
{
    CBSDF cbsdf;
    ZERO_INITIALIZE(CBSDF, cbsdf);
    cbsdf.diffR = AbtfShadeLight(bsdfData.pixel, L, float3(1.0, 1.0, 1.0));
    return cbsdf;
}

#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Lighting/LightEvaluation.hlsl"
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/MaterialEvaluation.hlsl"
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/Lighting/SurfaceShading.hlsl"

DirectLighting EvaluateBSDF_Directional(LightLoopContext lightLoopContext,
                                        float3 V, PositionInputs posInput,
                                        PreLightData preLightData, DirectionalLightData lightData,
                                        BSDFData bsdfData, BuiltinData builtinData)
{
    return ShadeSurface_Directional(lightLoopContext, posInput, builtinData, preLightData, lightData, bsdfData, V);
}

DirectLighting EvaluateBSDF_Punctual(LightLoopContext lightLoopContext,
                                     float3 V, PositionInputs posInput,
                                     PreLightData preLightData, LightData lightData,
                                     BSDFData bsdfData, BuiltinData builtinData)
{
    return ShadeSurface_Punctual(lightLoopContext, posInput, builtinData, preLightData, lightData, bsdfData, V);
}

// Rectangle and tube lights, approximated as a point at the light's centre with the intensity the
// whole emitter sends toward the pixel (AbtfHDRPLights.hlsl: AbtfAreaLightIntensity), HDRP's range
// attenuation, and for rectangles HDRP's area shadow as Lit.hlsl:1621 (EvaluateBSDF_Rect) takes it:
// EvaluateShadow_RectArea (LightEvaluation.hlsl:568; HDRP 14: line 514) with the direction and distance
// to the light's centre — shadow maps, screen-space area shadows, the shadowmask and the dimmer — tinted
// by ComputeShadowColor. Exact in the far field; near a large emitter it overstates grazing parts. Area
// cookies are not applied.
DirectLighting EvaluateBSDF_Area(LightLoopContext lightLoopContext,
                                 float3 V, PositionInputs posInput,
                                 PreLightData preLightData, LightData lightData,
                                 BSDFData bsdfData, BuiltinData builtinData)
{
    DirectLighting lighting;
    ZERO_INITIALIZE(DirectLighting, lighting);
    float3 unL = lightData.positionRWS - posInput.positionWS;
    float distSq = dot(unL, unL);
    if (!(distSq > 1e-12) || !(lightData.lightDimmer > 0.0))
        return lighting;
    float3 L = unL * rsqrt(distSq);
    if (!IsNonZeroBSDF(V, L, preLightData, bsdfData))
        return lighting;
    bool isRect = lightData.lightType == GPULIGHTTYPE_RECTANGLE;
    float intensity = AbtfAreaLightIntensity(isRect, lightData.size.xy, lightData.forward, L);
    float window = AbtfRangeWindow(distSq, lightData.rangeAttenuationScale, lightData.rangeAttenuationBias);
    float3 lightColor = lightData.color * (intensity * window / distSq);
    if (isRect)
    {
        SHADOW_TYPE shadow = EvaluateShadow_RectArea(lightLoopContext, posInput, lightData, builtinData,
                                                     GetNormalForShadowBias(bsdfData), L, sqrt(distSq));
        lightColor *= ComputeShadowColor(shadow, lightData.shadowTint, lightData.penumbraTint);
    }
    CBSDF cbsdf = EvaluateBSDF(V, L, preLightData, bsdfData);
    lighting.diffuse = cbsdf.diffR * lightColor * lightData.diffuseDimmer;
    return lighting;
}

// No screen-space reflection, refraction, reflection probes or sky reflection: the measured table is
// the whole response to direct light (a specular lobe included, for the directions the rig lit), and
// the environment reaches the material through the SH ambient above. A probe would add a second
// specular term the table already holds.
IndirectLighting EvaluateBSDF_ScreenSpaceReflection(PositionInputs posInput,
                                                    inout PreLightData preLightData,
                                                    BSDFData bsdfData,
                                                    inout float reflectionHierarchyWeight)
{
    IndirectLighting lighting;
    ZERO_INITIALIZE(IndirectLighting, lighting);
    return lighting;
}

IndirectLighting EvaluateBSDF_ScreenspaceRefraction(LightLoopContext lightLoopContext,
                                                    float3 V, PositionInputs posInput,
                                                    PreLightData preLightData, BSDFData bsdfData,
                                                    EnvLightData envLightData,
                                                    inout float hierarchyWeight)
{
    IndirectLighting lighting;
    ZERO_INITIALIZE(IndirectLighting, lighting);
    return lighting;
}

IndirectLighting EvaluateBSDF_Env(LightLoopContext lightLoopContext,
                                  float3 V, PositionInputs posInput,
                                  PreLightData preLightData, EnvLightData lightData, BSDFData bsdfData,
                                  int influenceShapeType, int GPUImageBasedLightingType,
                                  inout float hierarchyWeight)
{
    IndirectLighting lighting;
    ZERO_INITIALIZE(IndirectLighting, lighting);
    return lighting;
}

// The sum (AxF.hlsl 2651-2675): direct lights plus the baked / probe ambient, with HDRP's screen-space
// ambient occlusion on the ambient part (MaterialEvaluation.hlsl GetScreenSpaceAmbientOcclusionMultibounce
// and ApplyAmbientOcclusionFactor, as AxF does).
void PostEvaluateBSDF(LightLoopContext lightLoopContext,
                      float3 V, PositionInputs posInput,
                      PreLightData preLightData, BSDFData bsdfData, BuiltinData builtinData, AggregateLighting lighting,
                      out LightLoopOutput lightLoopOutput)
{
    AmbientOcclusionFactor aoFactor;
    GetScreenSpaceAmbientOcclusionMultibounce(posInput.positionSS, saturate(dot(bsdfData.normalWS, V)),
                                              bsdfData.perceptualRoughness,
                                              bsdfData.ambientOcclusion, bsdfData.specularOcclusion,
                                              bsdfData.ambientAlbedo, float3(0.0, 0.0, 0.0), aoFactor);
    ApplyAmbientOcclusionFactor(aoFactor, builtinData, lighting);
    lightLoopOutput.diffuseLighting = lighting.direct.diffuse + builtinData.bakeDiffuseLighting;
    lightLoopOutput.specularLighting = lighting.direct.specular + lighting.indirect.specularReflected;
#ifdef DEBUG_DISPLAY
    PostEvaluateBSDFDebugDisplay(aoFactor, builtinData, lighting, bsdfData.ambientAlbedo, lightLoopOutput);
#endif
}

#endif // HAS_LIGHTLOOP

#endif // ABTF_HDRP_MATERIAL_INCLUDED
