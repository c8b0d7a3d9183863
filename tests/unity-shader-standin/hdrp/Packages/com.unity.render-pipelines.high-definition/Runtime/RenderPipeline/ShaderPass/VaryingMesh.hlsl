// Stand-in for HDRP's Runtime/RenderPipeline/ShaderPass/VaryingMesh.hlsl (17.0.3) and the VertMesh.hlsl the
// ShaderPass files include: the mesh attributes the ATTRIBUTES_NEED_* switches ask for, the interpolators
// of VARYINGS_NEED_*, and VertMesh / UnpackVaryingsToFragInputs (the TBN rows: tangent, bitangent ×
// sign, normal).
#ifndef UNITY_VARYING_MESH_INCLUDED
#define UNITY_VARYING_MESH_INCLUDED
#if !defined(ATTRIBUTES_NEED_NORMAL) || !defined(ATTRIBUTES_NEED_TANGENT) || !defined(VARYINGS_NEED_TANGENT_TO_WORLD)
#error the ABTF passes need the normal, the tangent and the tangent frame interpolated
#endif
struct AttributesMesh
{
    float3 positionOS : POSITION;
    float3 normalOS : NORMAL;
    float4 tangentOS : TANGENT;
    float4 uv0 : TEXCOORD0;
    float4 uv1 : TEXCOORD1;
#ifdef ATTRIBUTES_NEED_TEXCOORD2
    float4 uv2 : TEXCOORD2;
#endif
};
struct VaryingsMeshToPS
{
    float4 positionCS : SV_POSITION;
    float3 positionRWS : TEXCOORD0;
    float3 normalWS : TEXCOORD1;
    float4 tangentWS : TEXCOORD2;
    float4 texCoord0 : TEXCOORD3;
    float4 texCoord1 : TEXCOORD4;
#ifdef VARYINGS_NEED_TEXCOORD2
    float4 texCoord2 : TEXCOORD5;
#endif
};
VaryingsMeshToPS VertMesh(AttributesMesh input)
{
    VaryingsMeshToPS output;
    ZERO_INITIALIZE(VaryingsMeshToPS, output);
    output.positionRWS = TransformObjectToWorld(input.positionOS);
    output.positionCS = TransformWorldToHClip(output.positionRWS);
    output.normalWS = TransformObjectToWorldNormal(input.normalOS);
    output.tangentWS = float4(TransformObjectToWorldDir(input.tangentOS.xyz), input.tangentOS.w);
    output.texCoord0 = input.uv0;
    output.texCoord1 = input.uv1;
#ifdef VARYINGS_NEED_TEXCOORD2
    output.texCoord2 = input.uv2;
#endif
    return output;
}
FragInputs UnpackVaryingsToFragInputs(VaryingsMeshToPS input)
{
    FragInputs output;
    ZERO_INITIALIZE(FragInputs, output);
    output.positionSS = input.positionCS;
    output.positionRWS = input.positionRWS;
    output.texCoord0 = input.texCoord0;
    output.texCoord1 = input.texCoord1;
#ifdef VARYINGS_NEED_TEXCOORD2
    output.texCoord2 = input.texCoord2;
#endif
    float3 b = cross(input.normalWS, input.tangentWS.xyz) * (input.tangentWS.w > 0.0 ? 1.0 : -1.0);
    output.tangentToWorld = float3x3(input.tangentWS.xyz, b, input.normalWS);
    output.isFrontFace = true;
    return output;
}
#endif
