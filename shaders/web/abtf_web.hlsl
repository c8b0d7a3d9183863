// abtf_web.hlsl — the fragment shaders of `abtf view`'s page: the material on a mesh (a plane, a sphere,
// a draped cloth) under one directional light, seen by an orthographic camera, through shaders/abtf.hlsl
// and shaders/abtf_pca.hlsl (the one HLSL lookup and PCA reconstruction, included unchanged).
//
// Two entry points, each compiled on its own by `cargo xtask web-shader` (glslang HLSL → SPIR-V,
// SPIRV-Cross → GLSL ES 3.00) into capture/cli/src/view/: `main` → abtf_web.frag.glsl (raw and BC
// layers: nearest, bilinear and Catmull-Rom) and `mainPca` → abtf_web_pca.frag.glsl (PCA files,
// reconstructed per pixel: nearest and bilinear, as Unity's AbtfLighting.hlsl draws them). The page
// (WebGL2) uses them as they are; xtask/src/web_shader.rs says which fix-ups the WebGL2 text gets. Do
// not edit the .glsl by hand.
//
// Interface (what the page binds; the names survive into the GLSL):
// - `AbtfWeb`, a uniform block (std140): the angle lists as float4 arrays, four angles per element
//   (degrees, ABTF_WEB_MAX_ANGLES each at most), the grid counts and interpolation mode, the light and
//   the direction toward the camera in the page's world frame (any non-zero length), the observer
//   fall-off, the exposure and the texture's size for the mip choice.
// - `AbtfWebPca` (mainPca only): k, the basis texture's size and the coefficient decode tables
//   (abtf::pca::PcaBasis: decode_scale / decode_offset, 4 per slice).
// - main: `Layers`, every node as one texture array (layer n = node n, the pole last), linear RGBA
//   (RGBA16F, SRGB8_ALPHA8 / RGBA8, or BC7 / BC6H blocks: the sampler decodes before filtering),
//   linear filtering, REPEAT. mainPca: `Coeffs`, the k / 2 coefficient slices as stored (RGBA16F or
//   RGBA8), linear, REPEAT; `Basis`, the k / 4 basis slices (RGBA16F, (φ count + 1) × rows), linear,
//   CLAMP_TO_EDGE.
// - The varyings: `uv` — the surface point in tile units (native/src/tiling.rs): with
//   _AbtfTiling.x = 0 the material coordinates themselves (u right, v up; (0, 0) is the first stored
//   row; the sampler repeats), 1 a Wang atlas laid out without repeats (AbtfWangUV), 2 stochastic hex
//   tiling of a repeating material (AbtfHexTiling, three taps blended), each with seed _AbtfTiling.y —
//   shaders/abtf_tiling.hlsl, as `abtf render --tiles N [--stochastic] --seed S` lays it out; and the
//   surface frame in the world: `normalWS` and `tangentWS` (∂p/∂u; need not be unit or orthogonal).
//   The tangent frame is (T, N × T, N) with T the tangent made orthogonal to N — `abtf render`'s
//   sphere (capture/cli/src/render.rs: DMat3::from_rows(tangent, normal.cross(tangent), normal)).
// - The output: linear RGB × exposure, encoded to sRGB here (abtf::texel::linear_to_srgb: clamped to
//   [0, 1], the piecewise curve), A = 1 — a WebGL2 canvas shows the values it is given as sRGB. With
//   _AbtfSurface.w = 1 the output is linear RGB × exposure instead, unclamped, for a float render
//   target (the page's difference view and its read-back).

#define ABTF_WEB_MAX_ANGLES 256
#define ABTF_CATMULL_ROM

cbuffer AbtfWeb
{
    float4 _AbtfTheta[ABTF_WEB_MAX_ANGLES / 4]; // θ of ring i in _AbtfTheta[i >> 2][i & 3], degrees
    float4 _AbtfPhi[ABTF_WEB_MAX_ANGLES / 4];   // φ of azimuth i in _AbtfPhi[i >> 2][i & 3], degrees
    uint4 _AbtfCounts;                          // θ count, φ count, pole layer, interpolation mode
    float4 _AbtfLight;                          // xyz: the light direction, world
    float4 _AbtfView;                           // xyz: toward the (orthographic) camera, world
    float4 _AbtfShading;                        // fall-off strength, fall-off exponent, exposure, -
    float4 _AbtfSurface;                        // xy: texels of the texture's level 0, z: its last
                                                // level, w: 1 = linear output (else sRGB)
    uint4 _AbtfTiling;                          // x: 0 as stored, 1 Wang layout, 2 hex; y: seed
};

#define ABTF_THETA(i) _AbtfTheta[(i) >> 2][(i) & 3]
#define ABTF_PHI(i) _AbtfPhi[(i) >> 2][(i) & 3]
#include "abtf_pca.hlsl"
#include "abtf_tiling.hlsl"

cbuffer AbtfWebPca
{
    uint4 _AbtfPcaSize;                          // k, basis rows, basis columns, -
    float4 _AbtfPcaScale[ABTF_PCA_TABLE];        // per coefficient slice: decoded = offset + scale × stored
    float4 _AbtfPcaOffset[ABTF_PCA_TABLE];
};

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

float4 AbtfWebOutput(float3 rgb)
{
    float3 c = rgb * _AbtfShading.z;
    return _AbtfSurface.w > 0.5 ? float4(c, 1.0) : float4(AbtfWebLinearToSrgb(c), 1.0);
}

AbtfGrid AbtfWebGrid()
{
    AbtfGrid grid;
    grid.thetaCount = _AbtfCounts.x;
    grid.phiCount = _AbtfCounts.y;
    grid.poleLayer = _AbtfCounts.z;
    grid.layersPerArray = _AbtfCounts.z + 1;
    return grid;
}

// The light and view in the tangent frame (module notes): world vectors onto (T, N × T, N).
void AbtfWebTangentFrame(float3 normalWS, float3 tangentWS, out float3 lightTS, out float3 viewTS)
{
    float3 n = normalize(normalWS);
    float3 t = tangentWS - dot(tangentWS, n) * n;
    t = dot(t, t) > 0.0 ? normalize(t) : (abs(n.x) < 0.9 ? normalize(cross(float3(0, 1, 0), n))
                                                          : normalize(cross(float3(0, 0, 1), n)));
    float3 b = cross(n, t);
    lightTS = float3(dot(_AbtfLight.xyz, t), dot(_AbtfLight.xyz, b), dot(_AbtfLight.xyz, n));
    viewTS = float3(dot(_AbtfView.xyz, t), dot(_AbtfView.xyz, b), dot(_AbtfView.xyz, n));
}

// The level of detail of the texture at surface point p: log2 of the texels a pixel spans along its
// longer screen axis (isotropic, as a GPU's own choice), from the surface point's derivatives
// (AbtfTiledUvDerivatives: a Wang uv jumps at cell borders), clamped to the texture's levels. In
// uniform control flow (the derivatives are taken before any branch of the lookup).
float AbtfWebLod(float2 p)
{
    bool wang = _AbtfTiling.x == 1u;
    float2 dx = AbtfTiledUvDerivatives(ddx(p), wang) * _AbtfSurface.xy;
    float2 dy = AbtfTiledUvDerivatives(ddy(p), wang) * _AbtfSurface.xy;
    float rho2 = max(dot(dx, dx), dot(dy, dy));
    return clamp(0.5 * log2(max(rho2, 1e-20)), 0.0, _AbtfSurface.z);
}

// The material uvs and weights of surface point p (the module notes): one tap, or hex tiling's three.
AbtfHexTaps AbtfWebTaps(float2 p)
{
    if (_AbtfTiling.x == 2u)
        return AbtfHexTiling(p, _AbtfTiling.y);
    AbtfHexTaps t;
    t.uv[0] = _AbtfTiling.x == 1u ? AbtfWangUV(p, _AbtfTiling.y) : p;
    t.uv[1] = t.uv[0];
    t.uv[2] = t.uv[0];
    t.weight[0] = 1.0;
    t.weight[1] = 0.0;
    t.weight[2] = 0.0;
    return t;
}

// What both entry points take from the varyings: the mip, the light and view in the tangent frame,
// and the material uvs of the surface point.
struct AbtfWebPixel
{
    float lod;
    float3 lightTS;
    float3 viewTS;
    AbtfHexTaps taps;
};

AbtfWebPixel AbtfWebPixelAt(float2 uv, float3 normalWS, float3 tangentWS)
{
    AbtfWebPixel px;
    px.lod = AbtfWebLod(uv);
    AbtfWebTangentFrame(normalWS, tangentWS, px.lightTS, px.viewTS);
    px.taps = AbtfWebTaps(uv);
    return px;
}

Texture2DArray Layers;
SamplerState LayersSampler;

float4 main(float2 uv : TEXCOORD0, float3 normalWS : TEXCOORD1, float3 tangentWS : TEXCOORD2) : SV_Target
{
    AbtfWebPixel px = AbtfWebPixelAt(uv, normalWS, tangentWS);
    AbtfGrid grid = AbtfWebGrid();
    float3 rgb = float3(0.0, 0.0, 0.0);
    [unroll] for (uint i = 0; i < 3; ++i)
    {
        if (px.taps.weight[i] == 0.0)
            continue;
        if (_AbtfCounts.w == ABTF_MODE_CATMULL_ROM)
            rgb += px.taps.weight[i] * AbtfEvaluate16(Layers, LayersSampler, px.taps.uv[i], px.lod, px.lightTS,
                                                      px.viewTS, grid, _AbtfShading.x, _AbtfShading.y);
        else
            rgb += px.taps.weight[i] * AbtfEvaluate(Layers, LayersSampler, px.taps.uv[i], px.lod, px.lightTS,
                                                    px.viewTS, grid, _AbtfCounts.w, _AbtfShading.x,
                                                    _AbtfShading.y);
    }
    return AbtfWebOutput(rgb);
}

Texture2DArray Coeffs;
SamplerState CoeffsSampler;
Texture2DArray Basis;
SamplerState BasisSampler;

float4 mainPca(float2 uv : TEXCOORD0, float3 normalWS : TEXCOORD1, float3 tangentWS : TEXCOORD2) : SV_Target
{
    AbtfWebPixel px = AbtfWebPixelAt(uv, normalWS, tangentWS);
    AbtfPcaParams p;
    p.basisCount = min(_AbtfPcaSize.x, (uint)ABTF_PCA_MAX_BASIS);
    p.basisRows = _AbtfPcaSize.y;
    p.basisCols = _AbtfPcaSize.z;
    p.pad = 0u;
    [unroll] for (uint s = 0; s < ABTF_PCA_TABLE; ++s)
    {
        p.decodeScale[s] = _AbtfPcaScale[s];
        p.decodeOffset[s] = _AbtfPcaOffset[s];
    }
    // Catmull-Rom is drawn bilinear (abtf_pca.hlsl has no 16-tap basis path; Unity does the same).
    uint mode = _AbtfCounts.w == ABTF_MODE_NEAREST ? ABTF_MODE_NEAREST : ABTF_MODE_BILINEAR;
    float3 rgb = float3(0.0, 0.0, 0.0);
    [unroll] for (uint i = 0; i < 3; ++i)
    {
        if (px.taps.weight[i] == 0.0)
            continue;
        rgb += px.taps.weight[i] * AbtfPcaEvaluate(Coeffs, CoeffsSampler, Basis, BasisSampler, px.taps.uv[i],
                                                   px.lod, px.lightTS, px.viewTS, AbtfWebGrid(), mode, p,
                                                   _AbtfShading.x, _AbtfShading.y);
    }
    return AbtfWebOutput(rgb);
}
