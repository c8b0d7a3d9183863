// Stand-in for HDRP's Runtime/RenderPipeline/ShaderPass/ShaderPassLightTransport.hlsl (17.0.3): the META
// pass draws the mesh in lightmap space and returns the material's GetLightTransportData diffuse colour
// (the material's BSDFData from ConvertSurfaceDataToBSDFData).
#if SHADERPASS != SHADERPASS_LIGHT_TRANSPORT
#error SHADERPASS_LIGHT_TRANSPORT
#endif
VaryingsMeshToPS Vert(AttributesMesh inputMesh)
{
    VaryingsMeshToPS output = VertMesh(inputMesh);
    output.positionCS = float4(inputMesh.uv1.xy * unity_LightmapST.xy + unity_LightmapST.zw, 0.0, 1.0);
    return output;
}
float4 Frag(VaryingsMeshToPS packedInput) : SV_Target
{
    FragInputs input = UnpackVaryingsToFragInputs(packedInput);
    PositionInputs posInput;
    ZERO_INITIALIZE(PositionInputs, posInput);
    posInput.positionWS = input.positionRWS;
    posInput.positionSS = (uint2)input.positionSS.xy;
    float3 V = float3(0.0, 0.0, 1.0);
    SurfaceData surfaceData;
    BuiltinData builtinData;
    GetSurfaceAndBuiltinData(input, V, posInput, surfaceData, builtinData);
    BSDFData bsdfData = ConvertSurfaceDataToBSDFData(posInput.positionSS, surfaceData);
    LightTransportData lightTransportData = GetLightTransportData(surfaceData, builtinData, bsdfData);
    return float4(lightTransportData.diffuseColor, 1.0);
}
