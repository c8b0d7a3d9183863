// AbtfHDRPLights.hlsl — the parts of the HDRP material's light handling that are ours rather than
// HDRP's, with no Unity include, so tests/gpu-shader runs them on a real Vulkan driver against the Rust
// model (tests/gpu-shader/src/hdrp.rs):
//
// - the area-light approximation (rectangle and tube lights evaluated as a point at the emitter's
//   centre: AbtfAreaLightIntensity), and HDRP's range window for them (AbtfRangeWindow, the formula of
//   SRP core's CommonLighting.hlsl DistanceWindowing / SmoothDistanceWindowing, lines 82-97);
// - the per-light composition the HDRP passes perform around the lookup, for the model of one pixel's
//   light list: AbtfHdrpLightContribution (colour × attenuation × shadow × response) and the exposure
//   the forward pass applies last (ShaderPassForward.hlsl: diffuseLighting *= GetCurrentExposureMultiplier()).
//
// Units: HDRP light colours are physical (directional: lux; punctual: candela; area: nits, i.e.
// luminance — HDRP's LightUtils converts a rectangle's lumens to L = Φ / (A π) and a tube's to
// L = Φ / (4 π ℓ)); lengths in metres (Unity units).

#ifndef ABTF_HDRP_LIGHTS_INCLUDED
#define ABTF_HDRP_LIGHTS_INCLUDED

// HDRP's range window (CommonLighting.hlsl SmoothDistanceWindowing): saturate(bias − (d² · scale)²)²,
// with scale = 1 / range², bias = 1 when range attenuation is on.
float AbtfRangeWindow(float distSq, float rangeAttenuationScale, float rangeAttenuationBias)
{
    float x = distSq * rangeAttenuationScale;
    float f = saturate(rangeAttenuationBias - x * x);
    return f * f;
}

// The luminous intensity (candela per unit luminance) an area light sends toward a pixel that sees its
// centre in direction L (unit, pixel → light): a one-sided Lambertian rectangle of size w × h facing
// `forward` sends L·w·h·cos (0 behind it); a tube of length ℓ (HDRP: no width) sends L·ℓ in every
// direction (its power 4πℓL spread evenly). Multiply by the light's colour and divide by d².
float AbtfAreaLightIntensity(bool isRectangle, float2 size, float3 forward, float3 L)
{
    if (isRectangle)
        return max(size.x, 0.0) * max(size.y, 0.0) * max(dot(forward, -L), 0.0);
    return max(size.x, 0.0);
}

// One light's contribution at a pixel, as the HDRP material sums it: `response` is what the lookup
// returns for the light's direction (AbtfShadeLight with a unit colour: the table × the view factor),
// `color` the light's colour in its physical unit, `attenuation` HDRP's distance / angle / cookie
// factor (1 for a directional light) and `shadow` its shadow factor.
float3 AbtfHdrpLightContribution(float3 response, float3 color, float attenuation, float shadow)
{
    return response * color * (attenuation * shadow);
}

#endif // ABTF_HDRP_LIGHTS_INCLUDED
