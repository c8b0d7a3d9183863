// Stand-in for HDRP's Runtime/RenderPipeline/ShaderPass/ShaderPassMotionVectors.hlsl (17.0.3): the
// previous frame's clip position from unity_MatrixPreviousM, the surface from GetSurfaceAndBuiltinData,
// the motion vector (SV_Target0) and the normal buffer (WRITE_NORMAL_BUFFER, SV_Target1).
#if SHADERPASS != SHADERPASS_MOTION_VECTORS
#error SHADERPASS_MOTION_VECTORS
#endif
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/STANDIN_PassSurface.hlsl"
struct VaryingsMV
{
    VaryingsMeshToPS mesh;
    float4 previousPositionCS : TEXCOORD7;
};
VaryingsMV Vert(AttributesMesh inputMesh)
{
    VaryingsMV output;
    output.mesh = VertMesh(inputMesh);
    output.previousPositionCS = mul(_PrevViewProjMatrix, mul(unity_MatrixPreviousM, float4(inputMesh.positionOS, 1.0)));
    return output;
}
struct MotionVectorsOutput
{
    float4 motionVector : SV_Target0;
#ifdef WRITE_NORMAL_BUFFER
    float4 normalBuffer : SV_Target1;
#endif
};
MotionVectorsOutput Frag(VaryingsMV packedInput)
{
    FragInputs input;
    PositionInputs posInput;
    float3 V;
    SurfaceData surfaceData;
    BuiltinData builtinData;
    STANDIN_PassSurface(packedInput.mesh, input, posInput, V, surfaceData, builtinData);
    MotionVectorsOutput o;
    float2 previous = packedInput.previousPositionCS.xy / packedInput.previousPositionCS.w;
    o.motionVector = float4(input.positionSS.xy * _ScreenSize.zw * 2.0 - 1.0 - previous, 0.0, 0.0);
#ifdef WRITE_NORMAL_BUFFER
    EncodeIntoNormalBuffer(ConvertSurfaceDataToNormalData(surfaceData), o.normalBuffer);
#endif
    return o;
}
