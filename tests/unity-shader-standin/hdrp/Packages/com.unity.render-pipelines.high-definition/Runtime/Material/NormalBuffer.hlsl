// Stand-in for HDRP's Runtime/Material/NormalBuffer.hlsl (17.0.3: NormalData line 11, EncodeIntoNormalBuffer
// line 20: octahedral normal in xy, perceptual roughness in z).
#ifndef UNITY_NORMAL_BUFFER_INCLUDED
#define UNITY_NORMAL_BUFFER_INCLUDED
struct NormalData
{
    float3 normalWS;
    float perceptualRoughness;
};
void EncodeIntoNormalBuffer(NormalData normalData, out float4 outNormalBuffer0)
{
    float3 n = normalData.normalWS / (abs(normalData.normalWS.x) + abs(normalData.normalWS.y) + abs(normalData.normalWS.z));
    outNormalBuffer0 = float4(n.xy * 0.5 + 0.5, normalData.perceptualRoughness, 0.0);
}
#endif
