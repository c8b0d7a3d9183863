// abtf.hlsl — the θ/φ lookup of ABTF materials, for shaders (Unity includes it; tests/gpu-shader runs it
// on a Vulkan driver against the CPU reference).
//
// Specification: native/src/lookup.rs (the one definition) and native/FORMAT.md § 7–8. This file mirrors
// them rule for rule; when the two disagree, lookup.rs is right and this file has a bug.
//
// Units and conventions
// - Tangent space: x along u (left → right), y along v (bottom → top, Unity's UV convention), z along
//   the surface normal. Directions may have any non-zero finite length.
// - θ: polar angle of the light from the normal, degrees, [0, 90]. φ: azimuth, degrees, [0, 360),
//   counter-clockwise seen from above, 0° along +u. Angle lists are in degrees, strictly increasing.
// - Layer t * phiCount + p holds the image for (θ[t], φ[p]); layer thetaCount * phiCount is the pole layer.
// - Texels are linear radiance ratios (cos θ included). sRGB data must be bound through an *_SRGB view
//   so the sampler decodes to linear before filtering. Results are linear RGB.
// - UV: (0, 0) samples the first row of a layer as stored in the file (its bottom row); no flip.
//
// The includer's contract (define before including this file)
// - ABTF_THETA(i): the i-th ring's polar angle θ, degrees, float, i < thetaCount.
// - ABTF_PHI(i):   the i-th azimuth φ, degrees, float, i < phiCount.
//   Any expression works: a StructuredBuffer<float>, a constant-buffer float4 array
//   (e.g. `_AbtfTheta[(i) >> 2][(i) & 3]`), or a literal table. There are no defaults: a grid is data.
// - An AbtfGrid with the counts (see below).
//
// Everything here is in float (32-bit). There is no half variant of the lookup on purpose: half has a
// step of 0.25° at φ ≈ 360° and 0.06° at θ ≈ 90°, which moves weights by ~1 % on a 12-azimuth grid and
// breaks the stated tie rules; the lookup is a few dozen ALU operations per light, not worth it. Callers
// that want half may convert the sampled sum (AbtfSampleTaps returns float3).
//
// No Unity includes and no [[vk::...]] attributes: this file compiles standalone with glslang
// (glslangValidator -D -V) and with FXC/DXC inside Unity.

#ifndef ABTF_LOOKUP_INCLUDED
#define ABTF_LOOKUP_INCLUDED

#if !defined(ABTF_THETA) || !defined(ABTF_PHI)
#error "abtf.hlsl: define ABTF_THETA(i) and ABTF_PHI(i) (angle lists, degrees) before including it"
#endif

// Interpolation modes; the values match the C ABI's AbtfInterpolation (native/include/abtf.h).
#define ABTF_MODE_NEAREST 0
#define ABTF_MODE_BILINEAR 1

// The binary searches run at most this many steps (enough for 2^31 angles): a bounded loop for
// compilers that dislike open-ended ones.
#define ABTF_SEARCH_STEPS 32

// The material's grid, as the shader needs it.
struct AbtfGrid
{
    uint thetaCount;     // rings (θ values), ≥ 1
    uint phiCount;       // azimuths (φ values), ≥ 1
    uint poleLayer;      // = thetaCount * phiCount (the layer after the grid)
    uint layersPerArray; // ≥ 1: global layer L lives in array L / layersPerArray, slice L % layersPerArray
};

// Up to four layers and weights. Slots at and after `count` have layer 0 and weight 0.
// Weights are ≥ 0 and never NaN; they sum to 1 except past the last ring (the grazing fade) and below
// the horizon (count 0).
struct AbtfTaps
{
    uint count;
    uint layer[4];
    float weight[4];
};

AbtfTaps AbtfNoTaps()
{
    AbtfTaps t;
    t.count = 0;
    t.layer[0] = 0; t.layer[1] = 0; t.layer[2] = 0; t.layer[3] = 0;
    t.weight[0] = 0.0; t.weight[1] = 0.0; t.weight[2] = 0.0; t.weight[3] = 0.0;
    return t;
}

// Finite test on the bit pattern: survives fast-math compilers that fold isnan/isinf away.
bool AbtfIsFinite(float x)
{
    return (asuint(x) & 0x7f800000u) != 0x7f800000u;
}

// A unit vector in the direction of v, scaling by the largest |component| first so tiny and huge inputs
// neither underflow nor overflow. Returns false (and n = 0) for a zero, NaN or infinite vector.
// (A GPU that flushes denormals treats an all-denormal vector as zero.)
bool AbtfNormalize(float3 v, out float3 n)
{
    n = float3(0.0, 0.0, 0.0);
    if (!(AbtfIsFinite(v.x) && AbtfIsFinite(v.y) && AbtfIsFinite(v.z)))
        return false;
    float3 a = abs(v);
    float m = max(a.x, max(a.y, a.z));
    if (!(m > 0.0))
        return false;
    float3 s = v / m;
    n = s / sqrt(dot(s, s));
    return true;
}

// atan(r) in degrees for r in [0, 1], to about 2e-7 relative. Our own polynomial (the Cephes atanf
// one: reduce to |x| ≤ tan(π/8), then an odd degree-9 minimax polynomial) because the intrinsic's
// precision is unspecified — Vulkan allows 4096 ULP, and lavapipe's is ~1e-5 relative, enough to move
// a weight by 1.5e-5 in the grazing fade.
float AbtfAtanDeg01(float r)
{
    bool reduce = r > 0.41421356; // tan(π/8)
    float x = reduce ? (r - 1.0) / (r + 1.0) : r;
    float z = x * x;
    float p = (((0.0805374449538 * z - 0.138776856032) * z + 0.199777106478) * z - 0.333329491539) * z;
    float a = (p * x + x) * 57.295779513082321; // radians → degrees
    return reduce ? 45.0 + a : a;
}

// atan2(y, x) in degrees, in [−180, 180]. Reduced to atan on [0, 1] and rebuilt by octant, so axes and
// diagonals (|x| = |y|) give exact multiples of 45°, like the f64 reference does; atan2(0, 0) = 0.
float AbtfAtan2Deg(float y, float x)
{
    float ax = abs(x);
    float ay = abs(y);
    float hi = max(ax, ay);
    float lo = min(ax, ay);
    float r = hi > 0.0 ? lo / hi : 0.0;
    float d = r >= 1.0 ? 45.0 : AbtfAtanDeg01(r);
    if (ay > ax)
        d = 90.0 - d;
    if (x < 0.0)
        d = 180.0 - d;
    return y < 0.0 ? -d : d;
}

// (θ, φ) in degrees of a tangent-space direction: θ = atan2(|xy|, z) (not acos(z), which loses
// precision near the normal), φ = atan2(y, x) in [0, 360). Returns false when the vector is zero, NaN or
// infinite, or at or below the horizon (z ≤ 0); θ and φ are then 0.
bool AbtfDirectionAngles(float3 dirTS, out float thetaDeg, out float phiDeg)
{
    thetaDeg = 0.0;
    phiDeg = 0.0;
    float3 n;
    if (!AbtfNormalize(dirTS, n) || !(n.z > 0.0))
        return false;
    thetaDeg = AbtfAtan2Deg(length(n.xy), n.z);
    float phi = AbtfAtan2Deg(n.y, n.x);
    if (phi < 0.0)
        phi += 360.0;
    if (phi >= 360.0)
        phi = 0.0;
    phiDeg = phi;
    return true;
}

// Index of the first θ[k] > t for k in [first, count) (count when none): the CPU's partition_point.
uint AbtfThetaUpperBound(uint first, uint count, float t)
{
    uint lo = first;
    uint n = count - first;
    [loop] for (uint step = 0; step < ABTF_SEARCH_STEPS && n > 0; ++step)
    {
        uint h = n >> 1;
        if (ABTF_THETA(lo + h) <= t)
        {
            lo += h + 1;
            n -= h + 1;
        }
        else
        {
            n = h;
        }
    }
    return lo;
}

// Index of the first φ[k] > phi (phiCount when none).
uint AbtfPhiUpperBound(uint count, float phi)
{
    uint lo = 0;
    uint n = count;
    [loop] for (uint step = 0; step < ABTF_SEARCH_STEPS && n > 0; ++step)
    {
        uint h = n >> 1;
        if (ABTF_PHI(lo + h) <= phi)
        {
            lo += h + 1;
            n -= h + 1;
        }
        else
        {
            n = h;
        }
    }
    return lo;
}

// The two azimuth indices bracketing φ and the weight of the second, wrapping across 360°/0°.
struct AbtfPhiBracket
{
    uint p0;
    uint p1;
    float w;
};

AbtfPhiBracket AbtfBracketPhi(float phi, AbtfGrid grid)
{
    AbtfPhiBracket b;
    b.p0 = 0;
    b.p1 = 0;
    b.w = 0.0;
    uint n = grid.phiCount;
    if (n <= 1)
        return b;
    float first = ABTF_PHI(0);
    float last = ABTF_PHI(n - 1);
    if (phi < first || phi >= last)
    {
        // The wrapped gap from the last azimuth to the first + 360°.
        float span = first + 360.0 - last;
        float off = phi >= last ? phi - last : phi + 360.0 - last;
        b.p0 = n - 1;
        b.p1 = 0;
        b.w = saturate(off / span);
        return b;
    }
    uint j = AbtfPhiUpperBound(n, phi) - 1;
    float a = ABTF_PHI(j);
    float c = ABTF_PHI(j + 1);
    b.p0 = j;
    b.p1 = j + 1;
    b.w = saturate((phi - a) / (c - a));
    return b;
}

// The grazing fade: 1 at `from` degrees, falling linearly to 0 at θ = 90°; 1 when `from` is 90°.
float AbtfFade(float thetaDeg, float fromDeg)
{
    if (fromDeg >= 90.0 || thetaDeg <= fromDeg)
        return 1.0;
    return saturate((90.0 - thetaDeg) / (90.0 - fromDeg));
}

// The taps for a direction already in angles (degrees): θ < 0 counts as 0, θ > 90 or a NaN/infinite
// angle gives no taps, φ is wrapped into [0, 360). An unknown mode gives no taps.
AbtfTaps AbtfLookupAngles(float thetaDeg, float phiDeg, AbtfGrid grid, uint mode)
{
    AbtfTaps taps = AbtfNoTaps();
    if (!(AbtfIsFinite(thetaDeg) && AbtfIsFinite(phiDeg)) || thetaDeg > 90.0 ||
        (mode != ABTF_MODE_NEAREST && mode != ABTF_MODE_BILINEAR) || grid.thetaCount == 0 ||
        grid.phiCount == 0)
        return taps;
    float phi = phiDeg - 360.0 * floor(phiDeg / 360.0);
    if (phi >= 360.0 || phi < 0.0)
        phi = 0.0;
    float t = max(thetaDeg, 0.0);

    // Ring nodes are the rings with θ > 0; a θ = 0 ring is the pole node.
    uint first = ABTF_THETA(0) == 0.0 ? 1u : 0u;
    uint last = grid.thetaCount - 1;
    if (first > last)
    {
        // Only a θ = 0 ring: the pole node fading to the horizon.
        taps.count = 1;
        taps.layer[0] = grid.poleLayer;
        taps.weight[0] = AbtfFade(t, 0.0);
        return taps;
    }
    float tFirst = ABTF_THETA(first);
    float tLast = ABTF_THETA(last);
    AbtfPhiBracket b = AbtfBracketPhi(phi, grid);
    uint P = grid.phiCount;
    bool onePhi = P == 1;

    if (mode == ABTF_MODE_BILINEAR)
    {
        if (t < tFirst)
        {
            float w = t / tFirst;
            taps.layer[0] = grid.poleLayer;
            taps.weight[0] = 1.0 - w;
            taps.layer[1] = first * P + b.p0;
            taps.weight[1] = w * (1.0 - b.w);
            taps.layer[2] = onePhi ? 0u : first * P + b.p1;
            taps.weight[2] = onePhi ? 0.0 : w * b.w;
            if (onePhi)
                taps.weight[1] = w;
            taps.count = onePhi ? 2u : 3u;
        }
        else if (t >= tLast)
        {
            float f = AbtfFade(t, tLast);
            taps.layer[0] = last * P + b.p0;
            taps.weight[0] = onePhi ? f : f * (1.0 - b.w);
            taps.layer[1] = onePhi ? 0u : last * P + b.p1;
            taps.weight[1] = onePhi ? 0.0 : f * b.w;
            taps.count = onePhi ? 1u : 2u;
        }
        else
        {
            // θ[i] <= t < θ[i + 1], first <= i < last.
            uint i = AbtfThetaUpperBound(first, grid.thetaCount, t) - 1;
            float t0 = ABTF_THETA(i);
            float t1 = ABTF_THETA(i + 1);
            float w = (t - t0) / (t1 - t0);
            if (onePhi)
            {
                taps.layer[0] = i * P;
                taps.weight[0] = 1.0 - w;
                taps.layer[1] = (i + 1) * P;
                taps.weight[1] = w;
                taps.count = 2;
            }
            else
            {
                taps.layer[0] = i * P + b.p0;
                taps.weight[0] = (1.0 - w) * (1.0 - b.w);
                taps.layer[1] = i * P + b.p1;
                taps.weight[1] = (1.0 - w) * b.w;
                taps.layer[2] = (i + 1) * P + b.p0;
                taps.weight[2] = w * (1.0 - b.w);
                taps.layer[3] = (i + 1) * P + b.p1;
                taps.weight[3] = w * b.w;
                taps.count = 4;
            }
        }
        return taps;
    }

    // Nearest: the node nearest in θ (ties to the lower θ), then the azimuth nearest in circular φ
    // distance (ties to the lower index; p1 < p0 only across the seam).
    bool pole = false;
    uint ring = 0;
    if (t < tFirst)
    {
        pole = t <= tFirst - t;
        ring = first;
    }
    else if (t >= tLast)
    {
        ring = last;
    }
    else
    {
        uint i = AbtfThetaUpperBound(first, grid.thetaCount, t) - 1;
        float t0 = ABTF_THETA(i);
        float t1 = ABTF_THETA(i + 1);
        ring = (t1 - t < t - t0) ? i + 1 : i;
    }
    taps.count = 1;
    if (pole)
    {
        taps.layer[0] = grid.poleLayer;
        taps.weight[0] = 1.0;
    }
    else
    {
        uint p = (b.w > 0.5 || (b.w == 0.5 && b.p1 < b.p0)) ? b.p1 : b.p0;
        taps.layer[0] = ring * P + p;
        taps.weight[0] = ring == last ? AbtfFade(t, tLast) : 1.0;
    }
    return taps;
}

// The taps for a tangent-space light direction (any non-zero finite length). A zero, NaN or infinite
// vector, a light at or below the horizon (z ≤ 0) or an unknown mode gives count 0 and zero weights.
AbtfTaps AbtfLookup(float3 lightTS, AbtfGrid grid, uint mode)
{
    float thetaDeg;
    float phiDeg;
    if (!AbtfDirectionAngles(lightTS, thetaDeg, phiDeg))
        return AbtfNoTaps();
    return AbtfLookupAngles(thetaDeg, phiDeg, grid, mode);
}

// The observer fall-off (FORMAT.md § 8): 1 − strength · (1 − z^exponent) for the normalised view's
// z > 0; exactly 1 along the normal; 0 for z ≤ 0 or a zero/NaN/infinite vector. strength ∈ [0, 1],
// exponent ≥ 0.
float AbtfObserverFalloff(float3 viewTS, float strength, float exponent)
{
    float3 n;
    if (!AbtfNormalize(viewTS, n) || !(n.z > 0.0))
        return 0.0;
    float c = min(n.z, 1.0);
    if (c >= 1.0)
        return 1.0;
    return 1.0 - strength * (1.0 - pow(c, exponent));
}

// The array holding global layer `layer`, and the slice within it.
uint AbtfArrayOf(uint layer, AbtfGrid grid)
{
    return layer / max(grid.layersPerArray, 1u);
}

uint AbtfSliceOf(uint layer, AbtfGrid grid)
{
    return layer - AbtfArrayOf(layer, grid) * max(grid.layersPerArray, 1u);
}

// Σ weight × texel over the taps, from one texture array holding every layer (layersPerArray ≥ layer
// count), linear RGB. Hardware bilinear filtering within a layer (the sampler: linear min/mag, REPEAT,
// mip LOD 0 unless `lod` says otherwise); SampleLevel, because an explicit LOD is valid in the
// divergent control flow a per-light loop has (compute LOD once with CalculateLevelOfDetail in uniform
// flow if the material has mips; the harness passes 0).
float3 AbtfSampleTaps(Texture2DArray layers, SamplerState samp, float2 uv, float lod, AbtfTaps taps)
{
    float3 rgb = float3(0.0, 0.0, 0.0);
    [unroll] for (uint i = 0; i < 4; ++i)
    {
        if (i < taps.count)
            rgb += taps.weight[i] * layers.SampleLevel(samp, float3(uv, (float)taps.layer[i]), lod).rgb;
    }
    return rgb;
}

// One texel of global layer `layer` from whichever of up to four arrays holds it.
float4 AbtfSampleLayer4(Texture2DArray a0, Texture2DArray a1, Texture2DArray a2, Texture2DArray a3,
                        SamplerState samp, float2 uv, float lod, uint layer, AbtfGrid grid)
{
    uint arr = AbtfArrayOf(layer, grid);
    float3 c = float3(uv, (float)AbtfSliceOf(layer, grid));
    [branch] if (arr == 0)
        return a0.SampleLevel(samp, c, lod);
    else if (arr == 1)
        return a1.SampleLevel(samp, c, lod);
    else if (arr == 2)
        return a2.SampleLevel(samp, c, lod);
    return a3.SampleLevel(samp, c, lod);
}

// AbtfSampleTaps for a material split over up to four arrays of grid.layersPerArray slices each
// (because of maxImageArrayLayers). Unused arrays may be bound to any valid array: they are not read.
float3 AbtfSampleTaps4(Texture2DArray a0, Texture2DArray a1, Texture2DArray a2, Texture2DArray a3,
                       SamplerState samp, float2 uv, float lod, AbtfTaps taps, AbtfGrid grid)
{
    float3 rgb = float3(0.0, 0.0, 0.0);
    [unroll] for (uint i = 0; i < 4; ++i)
    {
        if (i < taps.count)
            rgb += taps.weight[i] * AbtfSampleLayer4(a0, a1, a2, a3, samp, uv, lod, taps.layer[i], grid).rgb;
    }
    return rgb;
}

// The whole evaluation (the CPU's Material::evaluate_with) from one array: linear RGB for (u, v), a
// light and a view (tangent space, any length), a mode and the observer fall-off.
float3 AbtfEvaluate(Texture2DArray layers, SamplerState samp, float2 uv, float lod, float3 lightTS,
                    float3 viewTS, AbtfGrid grid, uint mode, float strength, float exponent)
{
    float f = AbtfObserverFalloff(viewTS, strength, exponent);
    if (!(f > 0.0))
        return float3(0.0, 0.0, 0.0);
    return f * AbtfSampleTaps(layers, samp, uv, lod, AbtfLookup(lightTS, grid, mode));
}

#endif // ABTF_LOOKUP_INCLUDED
