// Stand-in for HDRP's Runtime/RenderPipeline/ShaderPass/FragInputs.hlsl (17.0.3: struct FragInputs,
// lines 9-12 and 23-72; every texCoord is present without FRAG_INPUTS_ENABLE_STRIPPING).
#ifndef FRAG_INPUTS_INCLUDED
#define FRAG_INPUTS_INCLUDED
struct FragInputs
{
    float4 positionSS;
    float3 positionRWS;
    float4 texCoord0;
    float4 texCoord1;
    float4 texCoord2;
    float4 texCoord3;
    float4 color;
    float3x3 tangentToWorld;
    bool isFrontFace;
};
#endif
