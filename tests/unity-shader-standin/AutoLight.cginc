// Stand-in (declarations only) of Unity 2022.3 Built-in AutoLight.cginc: UNITY_LIGHT_ATTENUATION
// declares `destName` (the light's attenuation × shadow at worldPos for the pass's light keyword).
// The placeholder samples the point-light falloff texture the way Unity's POINT variant does.
#ifndef AUTOLIGHT_INCLUDED
#define AUTOLIGHT_INCLUDED
float4x4 unity_WorldToLight;
Texture2D _LightTexture0;
SamplerState sampler_LightTexture0;
#define UNITY_LIGHT_ATTENUATION(destName, input, worldPos) \
    float3 destName##Coord = mul(unity_WorldToLight, float4(worldPos, 1.0)).xyz; \
    float destName = _LightTexture0.Sample(sampler_LightTexture0, dot(destName##Coord, destName##Coord).rr).r;
#endif
