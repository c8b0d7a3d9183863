// Not an HDRP file: what the stand-in ShaderPassDepthOnly / MotionVectors / Forward files do first, as
// HDRP's own do (ShaderPassForward.hlsl Frag, lines 96-170): the fragment inputs from the varyings, the
// position inputs, the view vector, then the material's surface (GetSurfaceAndBuiltinData).
#ifndef STANDIN_PASS_SURFACE_INCLUDED
#define STANDIN_PASS_SURFACE_INCLUDED
void STANDIN_PassSurface(VaryingsMeshToPS packedInput, out FragInputs input, out PositionInputs posInput, out float3 V,
                         out SurfaceData surfaceData, out BuiltinData builtinData)
{
    input = UnpackVaryingsToFragInputs(packedInput);
    ZERO_INITIALIZE(PositionInputs, posInput);
    posInput.positionWS = input.positionRWS;
    posInput.positionSS = (uint2)input.positionSS.xy;
    V = GetWorldSpaceNormalizeViewDir(input.positionRWS);
    GetSurfaceAndBuiltinData(input, V, posInput, surfaceData, builtinData);
}
#endif
