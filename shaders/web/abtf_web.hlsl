// abtf_web.hlsl — the fragment shader of `abtf view`'s page: the material on a plane seen from above,
// lit by one directional light, through shaders/abtf.hlsl (the one HLSL lookup, included unchanged).
//
// `cargo xtask web-shader` compiles this file with glslang (HLSL → SPIR-V) and SPIRV-Cross (SPIR-V →
// GLSL ES 3.00) into capture/cli/src/view/abtf_web.frag.glsl, which the page (WebGL2) uses as it is;
// xtask/src/web_shader.rs says which fix-ups the WebGL2 text gets. Do not edit the .glsl by hand.
//
// Interface (what the page binds; the names survive into the GLSL):
// - `AbtfWeb`, a uniform block (std140): the angle lists as float4 arrays, four angles per element
//   (degrees, ABTF_WEB_MAX_ANGLES each at most), the grid counts, the light and view in the sample's
//   tangent frame (any non-zero length), the interpolation mode, the observer fall-off and the exposure.
// - `Layers`: every node of the material as one texture array (layer n = node n, the pole last), linear
//   RGBA (RGBA16F, or SRGB8_ALPHA8 / RGBA8 for 8-bit files: the sampler decodes sRGB before filtering),
//   linear filtering, REPEAT, sampled at an explicit LOD.
// - The varying `uv` (TEXCOORD0): material coordinates, u right, v up (uv (0, 0) is the first stored row).
// - The output: linear RGB × exposure, encoded to sRGB here (abtf::texel::linear_to_srgb: clamped to
//   [0, 1], the piecewise curve), A = 1 — a WebGL2 canvas shows the values it is given as sRGB.

#define ABTF_WEB_MAX_ANGLES 256

cbuffer AbtfWeb
{
    float4 _AbtfTheta[ABTF_WEB_MAX_ANGLES / 4]; // θ of ring i in _AbtfTheta[i >> 2][i & 3], degrees
    float4 _AbtfPhi[ABTF_WEB_MAX_ANGLES / 4];   // φ of azimuth i in _AbtfPhi[i >> 2][i & 3], degrees
    uint4 _AbtfCounts;                          // θ count, φ count, pole layer, interpolation mode
    float4 _AbtfLight;                          // xyz: the light direction, tangent frame
    float4 _AbtfView;                           // xyz: the view direction, tangent frame
    float4 _AbtfShading;                        // fall-off strength, fall-off exponent, exposure, LOD
};

#define ABTF_THETA(i) _AbtfTheta[(i) >> 2][(i) & 3]
#define ABTF_PHI(i) _AbtfPhi[(i) >> 2][(i) & 3]
#include "abtf.hlsl"

// abtf::texel::linear_to_srgb per channel: clamped to [0, 1] (NaN → 0), then the sRGB curve.
float3 AbtfWebLinearToSrgb(float3 l)
{
    float3 c = float3(AbtfIsFinite(l.x) ? l.x : 0.0, AbtfIsFinite(l.y) ? l.y : 0.0,
                      AbtfIsFinite(l.z) ? l.z : 0.0);
    c = saturate(c);
    float3 hi = 1.055 * pow(max(c, 0.0031308), 1.0 / 2.4) - 0.055;
    return float3(c.x <= 0.0031308 ? c.x * 12.92 : hi.x, c.y <= 0.0031308 ? c.y * 12.92 : hi.y,
                  c.z <= 0.0031308 ? c.z * 12.92 : hi.z);
}

Texture2DArray Layers;
SamplerState LayersSampler;

float4 main(float2 uv : TEXCOORD0) : SV_Target
{
    AbtfGrid grid;
    grid.thetaCount = _AbtfCounts.x;
    grid.phiCount = _AbtfCounts.y;
    grid.poleLayer = _AbtfCounts.z;
    grid.layersPerArray = _AbtfCounts.z + 1;
    float3 rgb = AbtfEvaluate(Layers, LayersSampler, uv, _AbtfShading.w, _AbtfLight.xyz, _AbtfView.xyz,
                              grid, _AbtfCounts.w, _AbtfShading.x, _AbtfShading.y);
    return float4(AbtfWebLinearToSrgb(rgb * _AbtfShading.z), 1.0);
}
