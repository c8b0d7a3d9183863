// Stand-in for HDRP's Runtime/RenderPipeline/ShaderPass/ShaderPassDepthOnly.hlsl (17.0.3): Vert (VertMesh)
// and Frag (lines 60-140): the material's surface from GetSurfaceAndBuiltinData, the normal buffer
// (WRITE_NORMAL_BUFFER: EncodeIntoNormalBuffer(ConvertSurfaceDataToNormalData(surfaceData))), the
// Editor's selection / picking outputs (_ObjectId, _PassValue, _SelectionID, lines 110-115).
#if SHADERPASS != SHADERPASS_DEPTH_ONLY && SHADERPASS != SHADERPASS_SHADOWS
#error SHADERPASS_DEPTH_ONLY or SHADERPASS_SHADOWS
#endif
#include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/STANDIN_PassSurface.hlsl"
VaryingsMeshToPS Vert(AttributesMesh inputMesh)
{
    return VertMesh(inputMesh);
}
// The outputs as one struct (the real Frag declares them as out parameters under the same switches).
struct DepthOnlyOutput
{
#if defined(WRITE_NORMAL_BUFFER) || defined(SCENESELECTIONPASS) || defined(SCENEPICKINGPASS)
    float4 target0 : SV_Target0;
#else
    float unused : TEXCOORD0;
#endif
};
DepthOnlyOutput Frag(VaryingsMeshToPS packedInput)
{
    FragInputs input;
    PositionInputs posInput;
    float3 V;
    SurfaceData surfaceData;
    BuiltinData builtinData;
    STANDIN_PassSurface(packedInput, input, posInput, V, surfaceData, builtinData);
    DepthOnlyOutput o;
    ZERO_INITIALIZE(DepthOnlyOutput, o);
#if defined(WRITE_NORMAL_BUFFER)
    EncodeIntoNormalBuffer(ConvertSurfaceDataToNormalData(surfaceData), o.target0);
#elif defined(SCENESELECTIONPASS)
    o.target0 = float4(_ObjectId, _PassValue, 1.0, 1.0);
#elif defined(SCENEPICKINGPASS)
    o.target0 = _SelectionID;
#endif
    return o;
}
