// Stand-in for HDRP's Runtime/ShaderLibrary/PickingSpaceTransforms.hlsl: the real file redefines the
// matrices for the Editor's picking camera (nothing this stand-in's transforms need).
#ifndef UNITY_PICKING_SPACE_TRANSFORMS_INCLUDED
#define UNITY_PICKING_SPACE_TRANSFORMS_INCLUDED
#endif
