// Stand-in (declarations only) of Unity 2022.3 Built-in UnityLightingCommon.cginc: `fixed4 _LightColor0`
// (fixed is half: see UnityCG.cginc here). See README.md.
#ifndef UNITY_LIGHTING_COMMON_INCLUDED
#define UNITY_LIGHTING_COMMON_INCLUDED
fixed4 _LightColor0;
#endif
