// Stand-in (declarations only) of com.unity.render-pipelines.core ShaderLibrary/Packing.hlsl (core 14 and
// 17, same signatures): PackNormalOctQuadEncode, PackFloat2To888. Placeholder bodies. See
// tests/unity-shader-standin/README.md.
#ifndef UNITY_PACKING_INCLUDED
#define UNITY_PACKING_INCLUDED

float2 PackNormalOctQuadEncode(float3 n)
{
    n *= rcp(max(dot(abs(n), 1.0), 1e-6));
    float t = saturate(-n.z);
    return n.xy + float2(n.x >= 0.0 ? t : -t, n.y >= 0.0 ? t : -t);
}

float3 PackFloat2To888(float2 f)
{
    uint2 i = (uint2)(f * 4095.5);
    uint2 hi = i >> 8;
    uint2 lo = i & 255;
    return float3(lo, hi.x | (hi.y << 4)) / 255.0;
}

#endif
