// Stand-in for HDRP's Runtime/Material/MaterialUtilities.hlsl (nothing the ABTF passes call directly;
// AxFData.hlsl:34 includes it for the double-sided helpers).
#ifndef UNITY_MATERIAL_UTILITIES_INCLUDED
#define UNITY_MATERIAL_UTILITIES_INCLUDED
#endif
