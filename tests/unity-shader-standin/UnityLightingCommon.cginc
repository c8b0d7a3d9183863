// Stand-in (declarations only) of Unity 2022.3 Built-in UnityLightingCommon.cginc. See README.md.
#ifndef UNITY_LIGHTING_COMMON_INCLUDED
#define UNITY_LIGHTING_COMMON_INCLUDED
float4 _LightColor0;
#endif
