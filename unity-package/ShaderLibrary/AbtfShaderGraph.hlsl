// AbtfShaderGraph.hlsl — Shader Graph Custom Function node (Type: File, this file) for URP and HDRP
// graphs. Functions (Name field without the suffix; the graph's precision picks _float or _half):
//
//   AbtfEvaluate(UnityTexture2DArray Layers, float2 UV, float LOD, float3 LightTS, float3 ViewTS,
//                float4 Grid, float4 Angles, float2 Falloff, float Nearest, out float3 Color)
//     Layers  the importer's texture array (one array: materials split over several arrays need the
//             hand-written shaders); its sampler state is used (linear, repeat)
//     LOD     mip level (0 for files without mips; e.g. from a Calculate Level Of Detail node)
//     LightTS, ViewTS  tangent-space light and view directions (Transform node World → Tangent)
//     Grid    θ count, φ count, pole layer, layers per array  (material property _AbtfGrid)
//     Angles  θ start, θ step, φ start, φ step, degrees       (material property _AbtfAngles)
//             — uniform spacing only: non-uniform files need the Built-in/URP shaders' angle table
//     Falloff observer fall-off strength, exponent             (material property _AbtfFalloff.xy)
//     Nearest 1 = nearest measured direction, 0 = bilinear (drive it from a Keyword node to let the
//             compiler fold it)
//     Color   linear RGB radiance ratio (cos θ included: multiply by the light colour, not by N·L)
//
//   AbtfLookupWeights(float3 LightTS, float4 Grid, float4 Angles, float Nearest,
//                     out float4 Layers, out float4 Weights)   the four taps (layer indices, weights), for custom sampling
//
//   AbtfEvaluateCatmullRom(UnityTexture2DArray Layers, float2 UV, float LOD, float3 LightTS, float3 ViewTS,
//                          float4 Grid, float4 Angles, float2 Falloff, out float3 Color)
//     the clamped 16-tap Catmull-Rom interpolation (abtf.hlsl's AbtfEvaluate16), same inputs without Nearest
//
//   AbtfEvaluatePca(UnityTexture2DArray Coefficients, UnityTexture2DArray Basis, UnityTexture2D Decode,
//                   float2 UV, float LOD, float3 LightTS, float3 ViewTS, float4 Grid, float4 Angles,
//                   float2 Falloff, float4 Pca, float Nearest, out float3 Color)
//     a PCA file (abtf_pca.hlsl): Coefficients = the importer's _AbtfLayers0 (k / 2 slices), Basis =
//     _AbtfPcaBasis (its sampler must clamp: set the texture's wrap mode), Decode = _AbtfPcaDecode (row 0
//     scale, row 1 offset, read with Load), Pca = _AbtfPca (k, basis rows, basis columns); up to 16
//     basis functions; Nearest or bilinear taps
//
//   AbtfEvaluateAmbientProbe(UnityTexture2DArray Sh, float2 UV, float LOD, float3 TangentWS, float3 BitangentWS,
//                            float3 NormalWS, float3 ViewTS, float2 Falloff, float4 SHAr, float4 SHAg,
//                            float4 SHAb, float4 SHBr, float4 SHBg, float4 SHBb, float4 SHC, out float3 Color)
//     environment light (abtf_sh.hlsl): Sh = the importer's _AbtfSh (7 slices), the pixel's tangent frame
//     in world space, and Unity's seven SH constants of the object (any pipeline that has them)
//   AbtfEvaluateAmbient(the same without the SH inputs)   URP graphs only: reads unity_SHAr … unity_SHC
//     (URP's UnityPerDraw). Add Color to the lights' sum.
//
//   AbtfWangUV(float2 UV, float Seed, out float2 AtlasUV)
//     a Wang tile atlas (abtf tile --method wang; _AbtfTiling's uv, continuous): the atlas uv of the surface
//     tile point UV × 4 for layout Seed (abtf_tiling.hlsl). Feed AtlasUV to the evaluate nodes' UV, and
//     take their LOD from UV (a Calculate Level Of Detail node on UV: the atlas uv jumps at tile borders)
//
//   AbtfEvaluateHex(UnityTexture2DArray Layers, float2 UV, float LOD, float3 LightTS, float3 ViewTS,
//                   float4 Grid, float4 Angles, float2 Falloff, float Nearest, float Seed, out float3 Color)
//     AbtfEvaluate with stochastic hex tiling of a repeating material (abtf_tiling.hlsl's AbtfHexTiling):
//     the lookup once, its taps at three offset uvs, blended
//
// The lookup runs in float in both variants (see shaders/README.md: half breaks the tie rules); the
// _half variants convert the result only.

#ifndef ABTF_SHADERGRAPH_INCLUDED
#define ABTF_SHADERGRAPH_INCLUDED

// The angle accessors read these, set from the node's Angles input at the start of each call.
static float4 g_AbtfSgAngles;
#define ABTF_THETA(i) (g_AbtfSgAngles.x + (float)(i) * g_AbtfSgAngles.y)
#define ABTF_PHI(i) (g_AbtfSgAngles.z + (float)(i) * g_AbtfSgAngles.w)
// The 16-tap functions are compiled in (a graph that does not call them pays nothing at run time).
#ifndef ABTF_CATMULL_ROM
#define ABTF_CATMULL_ROM 1
#endif
#include "abtf.hlsl"
#include "abtf_pca.hlsl"
#include "abtf_sh.hlsl"
#include "abtf_tiling.hlsl"

AbtfGrid AbtfSgGrid(float4 grid)
{
    AbtfGrid g;
    g.thetaCount = (uint)grid.x;
    g.phiCount = (uint)grid.y;
    g.poleLayer = (uint)grid.z;
    g.layersPerArray = max((uint)grid.w, 1u);
    return g;
}

void AbtfEvaluate_float(UnityTexture2DArray Layers, float2 UV, float LOD, float3 LightTS, float3 ViewTS,
                        float4 Grid, float4 Angles, float2 Falloff, float Nearest, out float3 Color)
{
    g_AbtfSgAngles = Angles;
    uint mode = Nearest > 0.5 ? ABTF_MODE_NEAREST : ABTF_MODE_BILINEAR;
    Color = AbtfEvaluate(Layers.tex, Layers.samplerstate, UV, LOD, LightTS, ViewTS, AbtfSgGrid(Grid), mode,
                         Falloff.x, Falloff.y);
}

void AbtfEvaluate_half(UnityTexture2DArray Layers, half2 UV, half LOD, half3 LightTS, half3 ViewTS,
                       float4 Grid, float4 Angles, half2 Falloff, half Nearest, out half3 Color)
{
    float3 c;
    AbtfEvaluate_float(Layers, (float2)UV, (float)LOD, (float3)LightTS, (float3)ViewTS, Grid, Angles,
                       (float2)Falloff, (float)Nearest, c);
    Color = (half3)c;
}

void AbtfWangUV_float(float2 UV, float Seed, out float2 AtlasUV)
{
    AtlasUV = AbtfWangUV(UV * ABTF_WANG_ATLAS_TILES, (uint)max(Seed, 0.0));
}

void AbtfWangUV_half(half2 UV, half Seed, out half2 AtlasUV)
{
    // The cell index needs float: a half uv of a large surface would pick the wrong tile.
    float2 a;
    AbtfWangUV_float((float2)UV, (float)Seed, a);
    AtlasUV = (half2)a;
}

void AbtfEvaluateHex_float(UnityTexture2DArray Layers, float2 UV, float LOD, float3 LightTS, float3 ViewTS,
                           float4 Grid, float4 Angles, float2 Falloff, float Nearest, float Seed, out float3 Color)
{
    g_AbtfSgAngles = Angles;
    uint mode = Nearest > 0.5 ? ABTF_MODE_NEAREST : ABTF_MODE_BILINEAR;
    float f = AbtfObserverFalloff(ViewTS, Falloff.x, Falloff.y);
    Color = float3(0.0, 0.0, 0.0);
    if (!(f > 0.0))
        return;
    AbtfTaps taps = AbtfLookup(LightTS, AbtfSgGrid(Grid), mode);
    AbtfHexTaps h = AbtfHexTiling(UV, (uint)max(Seed, 0.0));
    [unroll] for (uint k = 0; k < 3; ++k)
        Color += h.weight[k] * AbtfSampleTaps(Layers.tex, Layers.samplerstate, h.uv[k], LOD, taps);
    Color *= f;
}

void AbtfEvaluateHex_half(UnityTexture2DArray Layers, half2 UV, half LOD, half3 LightTS, half3 ViewTS,
                          float4 Grid, float4 Angles, half2 Falloff, half Nearest, half Seed, out half3 Color)
{
    float3 c;
    AbtfEvaluateHex_float(Layers, (float2)UV, (float)LOD, (float3)LightTS, (float3)ViewTS, Grid, Angles,
                          (float2)Falloff, (float)Nearest, (float)Seed, c);
    Color = (half3)c;
}

void AbtfLookupWeights_float(float3 LightTS, float4 Grid, float4 Angles, float Nearest, out float4 Layers,
                             out float4 Weights)
{
    g_AbtfSgAngles = Angles;
    uint mode = Nearest > 0.5 ? ABTF_MODE_NEAREST : ABTF_MODE_BILINEAR;
    AbtfTaps t = AbtfLookup(LightTS, AbtfSgGrid(Grid), mode);
    Layers = float4(t.layer[0], t.layer[1], t.layer[2], t.layer[3]);
    Weights = float4(t.weight[0], t.weight[1], t.weight[2], t.weight[3]);
}

void AbtfLookupWeights_half(half3 LightTS, float4 Grid, float4 Angles, half Nearest, out half4 Layers,
                            out half4 Weights)
{
    // Layer indices are whole numbers below 2048 in practice: exact in half.
    float4 l, w;
    AbtfLookupWeights_float((float3)LightTS, Grid, Angles, (float)Nearest, l, w);
    Layers = (half4)l;
    Weights = (half4)w;
}

void AbtfEvaluateCatmullRom_float(UnityTexture2DArray Layers, float2 UV, float LOD, float3 LightTS, float3 ViewTS,
                                  float4 Grid, float4 Angles, float2 Falloff, out float3 Color)
{
    g_AbtfSgAngles = Angles;
    Color = AbtfEvaluate16(Layers.tex, Layers.samplerstate, UV, LOD, LightTS, ViewTS, AbtfSgGrid(Grid), Falloff.x,
                           Falloff.y);
}

void AbtfEvaluateCatmullRom_half(UnityTexture2DArray Layers, half2 UV, half LOD, half3 LightTS, half3 ViewTS,
                                 float4 Grid, float4 Angles, half2 Falloff, out half3 Color)
{
    float3 c;
    AbtfEvaluateCatmullRom_float(Layers, (float2)UV, (float)LOD, (float3)LightTS, (float3)ViewTS, Grid, Angles,
                                 (float2)Falloff, c);
    Color = (half3)c;
}

void AbtfEvaluatePca_float(UnityTexture2DArray Coefficients, UnityTexture2DArray Basis, UnityTexture2D Decode,
                           float2 UV, float LOD, float3 LightTS, float3 ViewTS, float4 Grid, float4 Angles,
                           float2 Falloff, float4 Pca, float Nearest, out float3 Color)
{
    g_AbtfSgAngles = Angles;
    AbtfPcaParams p = (AbtfPcaParams)0;
    p.basisCount = min((uint)Pca.x, (uint)ABTF_PCA_MAX_BASIS);
    p.basisRows = max((uint)Pca.y, 1u);
    p.basisCols = max((uint)Pca.z, 1u);
    [unroll] for (uint s = 0; s < ABTF_PCA_MAX_BASIS / 2; ++s)
    {
        p.decodeScale[s] = Decode.tex.Load(int3((int)s, 0, 0));
        p.decodeOffset[s] = Decode.tex.Load(int3((int)s, 1, 0));
    }
    uint mode = Nearest > 0.5 ? ABTF_MODE_NEAREST : ABTF_MODE_BILINEAR;
    Color = AbtfPcaEvaluate(Coefficients.tex, Coefficients.samplerstate, Basis.tex, Basis.samplerstate, UV, LOD,
                            LightTS, ViewTS, AbtfSgGrid(Grid), mode, p, Falloff.x, Falloff.y);
}

void AbtfEvaluatePca_half(UnityTexture2DArray Coefficients, UnityTexture2DArray Basis, UnityTexture2D Decode,
                          half2 UV, half LOD, half3 LightTS, half3 ViewTS, float4 Grid, float4 Angles,
                          half2 Falloff, float4 Pca, half Nearest, out half3 Color)
{
    float3 c;
    AbtfEvaluatePca_float(Coefficients, Basis, Decode, (float2)UV, (float)LOD, (float3)LightTS, (float3)ViewTS,
                          Grid, Angles, (float2)Falloff, Pca, (float)Nearest, c);
    Color = (half3)c;
}

void AbtfEvaluateAmbientProbe_float(UnityTexture2DArray Sh, float2 UV, float LOD, float3 TangentWS,
                                    float3 BitangentWS, float3 NormalWS, float3 ViewTS, float2 Falloff,
                                    float4 SHAr, float4 SHAg, float4 SHAb, float4 SHBr, float4 SHBg,
                                    float4 SHBb, float4 SHC, out float3 Color)
{
    AbtfShProbe probe = AbtfShProbeOf(SHAr, SHAg, SHAb, SHBr, SHBg, SHBb, SHC);
    float f = AbtfObserverFalloff(ViewTS, Falloff.x, Falloff.y);
    Color = float3(0.0, 0.0, 0.0);
    if (f > 0.0)
        Color = f * AbtfShAmbient(AbtfShSample(Sh.tex, Sh.samplerstate, UV, LOD), probe, TangentWS, BitangentWS,
                                  NormalWS);
}

void AbtfEvaluateAmbientProbe_half(UnityTexture2DArray Sh, half2 UV, half LOD, half3 TangentWS,
                                   half3 BitangentWS, half3 NormalWS, half3 ViewTS, half2 Falloff,
                                   float4 SHAr, float4 SHAg, float4 SHAb, float4 SHBr, float4 SHBg,
                                   float4 SHBb, float4 SHC, out half3 Color)
{
    float3 c;
    AbtfEvaluateAmbientProbe_float(Sh, (float2)UV, (float)LOD, (float3)TangentWS, (float3)BitangentWS,
                                   (float3)NormalWS, (float3)ViewTS, (float2)Falloff, SHAr, SHAg, SHAb, SHBr,
                                   SHBg, SHBb, SHC, c);
    Color = (half3)c;
}

#if defined(UNIVERSAL_PIPELINE_CORE_INCLUDED)
// URP: the object's SH constants from UnityPerDraw (UnityInput.hlsl).
void AbtfEvaluateAmbient_float(UnityTexture2DArray Sh, float2 UV, float LOD, float3 TangentWS, float3 BitangentWS,
                               float3 NormalWS, float3 ViewTS, float2 Falloff, out float3 Color)
{
    AbtfEvaluateAmbientProbe_float(Sh, UV, LOD, TangentWS, BitangentWS, NormalWS, ViewTS, Falloff, unity_SHAr,
                                   unity_SHAg, unity_SHAb, unity_SHBr, unity_SHBg, unity_SHBb, unity_SHC, Color);
}

void AbtfEvaluateAmbient_half(UnityTexture2DArray Sh, half2 UV, half LOD, half3 TangentWS, half3 BitangentWS,
                              half3 NormalWS, half3 ViewTS, half2 Falloff, out half3 Color)
{
    float3 c;
    AbtfEvaluateAmbient_float(Sh, (float2)UV, (float)LOD, (float3)TangentWS, (float3)BitangentWS, (float3)NormalWS,
                              (float3)ViewTS, (float2)Falloff, c);
    Color = (half3)c;
}
#endif

#endif // ABTF_SHADERGRAPH_INCLUDED
