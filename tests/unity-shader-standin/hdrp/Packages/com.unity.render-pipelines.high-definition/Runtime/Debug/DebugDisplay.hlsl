// Stand-in for HDRP's Runtime/Debug/DebugDisplay.hlsl (DEBUG_DISPLAY variants): the material debug
// views call the material's GetSurfaceDataDebug / GetBSDFDataDebug (Debug/DebugDisplayMaterial.hlsl:9).
#ifndef UNITY_DEBUG_DISPLAY_INCLUDED
#define UNITY_DEBUG_DISPLAY_INCLUDED
#endif
