// ABTF material for the Built-in Render Pipeline (Unity 2022.3 and Unity 6): the main directional light
// in ForwardBase, every further pixel light in ForwardAdd (one additive draw each; the importer turns
// that pass off unless ABTF_ADDITIONAL_LIGHTS is on, so a scene without it pays nothing), shadows cast
// (ShadowCaster) and received in both lit passes (AutoLight.cginc: SHADOW_COORDS / TRANSFER_SHADOW /
// UNITY_LIGHT_ATTENUATION, the pattern of the manual's "Receiving shadows" example and of the built-in
// shaders' sources, builtin_shaders-2022.3: CGIncludes/AutoLight.cginc, UnityCG.cginc). Environment
// light (ABTF_SH_AMBIENT) in ForwardBase: the material's SH projection against unity_SH* (the ambient
// probe or the light probes). No lightmaps or reflection probes.
//
// Precision: AutoLight declares the attenuation `fixed` and UnityLightingCommon declares
// `fixed4 _LightColor0` (half, or lowp on some GLES targets: range ±2). Both are widened to float before
// they are multiplied, so an HDR light colour (intensity > 2) times a small attenuation is not computed
// at half precision (AbtfBuiltinRadiance).
Shader "ABTF/Built-in Lit"
{
    Properties
    {
        [NoScaleOffset] _AbtfLayers0 ("Layers (texture array)", 2DArray) = "" {}
        [HideInInspector][NoScaleOffset] _AbtfLayers1 ("Layers 1", 2DArray) = "" {}
        [HideInInspector][NoScaleOffset] _AbtfLayers2 ("Layers 2", 2DArray) = "" {}
        [HideInInspector][NoScaleOffset] _AbtfLayers3 ("Layers 3", 2DArray) = "" {}
        [NoScaleOffset] _AbtfAngleTable ("Angle table (non-uniform grids)", 2D) = "black" {}
        _AbtfTiling ("Tiling (xy), offset (zw)", Vector) = (1, 1, 0, 0)
        _AbtfGrid ("θ count, φ count, pole layer, layers per array", Vector) = (1, 1, 1, 1)
        _AbtfAngles ("θ start, θ step, φ start, φ step (degrees)", Vector) = (0, 0, 0, 0)
        _AbtfFalloff ("Observer fall-off strength, exponent", Vector) = (0, 1, 0, 0)
        _AbtfTexture ("Width, height, highest mip, exposure", Vector) = (1, 1, 0, 1)
        [HideInInspector] _AbtfPca ("PCA: basis count, rows, columns", Vector) = (0, 0, 0, 0)
        [HideInInspector][NoScaleOffset] _AbtfPcaBasis ("PCA basis (texture array)", 2DArray) = "" {}
        [HideInInspector][NoScaleOffset] _AbtfPcaDecode ("PCA decode tables", 2D) = "black" {}
        [HideInInspector][NoScaleOffset] _AbtfRemap ("Layer remap (scene subset)", 2D) = "black" {}
        [Toggle(ABTF_NEAREST)] _AbtfNearest ("Nearest (else bilinear)", Float) = 0
        [Toggle(ABTF_ISOTROPIC)] _AbtfIsotropic ("Isotropic (no φ blend)", Float) = 0
        [Toggle(ABTF_OBSERVER_FALLOFF)] _AbtfUseFalloff ("Observer fall-off", Float) = 1
        [Toggle(ABTF_ADDITIONAL_LIGHTS)] _AbtfAdditionalLights ("Additional lights", Float) = 0
        [Toggle(ABTF_ANGLE_TABLE)] _AbtfUseAngleTable ("Non-uniform angles (table)", Float) = 0
        [Toggle(ABTF_SPLIT_ARRAYS)] _AbtfSplitArrays ("Several texture arrays", Float) = 0
        [Toggle(ABTF_SH_AMBIENT)] _AbtfUseSh ("Ambient light (sky, light probes)", Float) = 0
        // Tiling (ShaderLibrary/abtf_tiling.hlsl): ABTF_TILING_WANG is set by the loader for a Wang tile
        // atlas; ABTF_TILING_HEX is the stochastic hex tiling of a repeating material (AbtfSurface).
        [Toggle(ABTF_TILING_HEX)] _AbtfHexTiling ("Stochastic tiling (hex)", Float) = 0
        _AbtfTilingSeed ("Tiling seed (Wang layout, hex offsets)", Float) = 0
        [HideInInspector][NoScaleOffset] _AbtfSh ("SH projection (texture array)", 2DArray) = "" {}
    }

    SubShader
    {
        Tags { "RenderType" = "Opaque" "Queue" = "Geometry" }

        HLSLINCLUDE
        #pragma target 3.5
        #pragma require 2darray

        #include "UnityCG.cginc"
        #include "UnityLightingCommon.cginc"
        #include "AutoLight.cginc"
        #include "Packages/com.abtf.unity/ShaderLibrary/AbtfInput.hlsl"

        // AutoLight's TRANSFER_SHADOW reads `v.vertex` and writes `a.pos`: the names are Unity's.
        struct AbtfAttributes
        {
            float4 vertex : POSITION;
            float3 normal : NORMAL;
            float4 tangent : TANGENT;
            float2 texcoord : TEXCOORD0;
        };

        struct AbtfVaryings
        {
            float4 pos : SV_POSITION;
            float2 uv : TEXCOORD0;
            float3 positionWS : TEXCOORD1;
            float3 normalWS : TEXCOORD2;
            float4 tangentWS : TEXCOORD3;
            SHADOW_COORDS(4) // _ShadowCoord when the pass's light has shadows (screen-space, spot or cube)
        };

        AbtfVaryings AbtfVert(AbtfAttributes v)
        {
            AbtfVaryings o;
            o.pos = UnityObjectToClipPos(v.vertex.xyz);
            o.positionWS = mul(unity_ObjectToWorld, float4(v.vertex.xyz, 1.0)).xyz;
            o.normalWS = UnityObjectToWorldNormal(v.normal);
            o.tangentWS = float4(UnityObjectToWorldDir(v.tangent.xyz), v.tangent.w * unity_WorldTransformParams.w);
            o.uv = v.texcoord * _AbtfTiling.xy + _AbtfTiling.zw;
            TRANSFER_SHADOW(o)
            return o;
        }

        // _WorldSpaceLightPos0: direction (w = 0) or position (w = 1) of the pass's light.
        float3 AbtfBuiltinLightDir(float3 positionWS)
        {
            return _WorldSpaceLightPos0.w > 0.5 ? _WorldSpaceLightPos0.xyz - positionWS : _WorldSpaceLightPos0.xyz;
        }

        // The pass's light colour × attenuation × shadow, multiplied in float (both inputs are `fixed`).
        float3 AbtfBuiltinRadiance(float atten)
        {
            return (float3)_LightColor0.rgb * atten;
        }
        ENDHLSL

        Pass
        {
            Name "ForwardBase"
            Tags { "LightMode" = "ForwardBase" }

            HLSLPROGRAM
            #pragma vertex vert
            #pragma fragment frag
            // The main directional light with its (screen-space) shadows; no lightmap or vertex-light variants.
            #pragma multi_compile_fwdbase nolightmap nodirlightmap nodynlightmap novertexlight
            // The loader's keywords (native/src/keyword.rs): multi_compile_local, so every combination is
            // in every player build whatever materials the build references (shader_feature_local would
            // strip the variants of runtime-loaded materials). _fragment: the vertex stage ignores them.
            #pragma multi_compile_local_fragment ABTF_BILINEAR ABTF_NEAREST ABTF_CATMULL_ROM
            #pragma multi_compile_local_fragment _ ABTF_ISOTROPIC
            #pragma multi_compile_local_fragment _ ABTF_OBSERVER_FALLOFF
            #pragma multi_compile_local_fragment _ ABTF_LAYER_REMAP
            #pragma multi_compile_local_fragment _ ABTF_ANGLE_TABLE
            #pragma multi_compile_local_fragment _ ABTF_SPLIT_ARRAYS
            #pragma multi_compile_local_fragment _ ABTF_SH_AMBIENT
            #pragma multi_compile_local_fragment _ ABTF_TILING_WANG ABTF_TILING_HEX
            // (ABTF_ADDITIONAL_LIGHTS is not a variant here: the importer enables or disables the
            // ForwardAdd pass with Material.SetShaderPassEnabled instead.)
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfLighting.hlsl"

            AbtfVaryings vert(AbtfAttributes v)
            {
                return AbtfVert(v);
            }

            float4 frag(AbtfVaryings i) : SV_Target
            {
                float3 viewWS = _WorldSpaceCameraPos.xyz - i.positionWS;
                AbtfPixel p = AbtfSetupPixel(i.uv, i.positionWS, i.normalWS, i.tangentWS, viewWS);
                UNITY_LIGHT_ATTENUATION(atten, i, i.positionWS);
                float3 rgb = AbtfShadeLight(p, AbtfBuiltinLightDir(i.positionWS), AbtfBuiltinRadiance((float)atten));
            #if defined(ABTF_SH_AMBIENT)
                // The environment once, in the base pass (unity_SH* hold the ambient probe or the light
                // probes for ForwardBase; ForwardAdd adds lights only).
                rgb += AbtfShadeAmbient(p);
            #endif
                return float4(rgb, 1.0);
            }
            ENDHLSL
        }

        Pass
        {
            Name "ForwardAdd"
            Tags { "LightMode" = "ForwardAdd" }
            Blend One One
            ZWrite Off

            HLSLPROGRAM
            #pragma vertex vert
            #pragma fragment frag
            // Point, spot and directional pixel lights, cookies, and their shadows.
            #pragma multi_compile_fwdadd_fullshadows
            // The loader's keywords (native/src/keyword.rs): multi_compile_local, so every combination is
            // in every player build whatever materials the build references (shader_feature_local would
            // strip the variants of runtime-loaded materials). _fragment: the vertex stage ignores them.
            #pragma multi_compile_local_fragment ABTF_BILINEAR ABTF_NEAREST ABTF_CATMULL_ROM
            #pragma multi_compile_local_fragment _ ABTF_ISOTROPIC
            #pragma multi_compile_local_fragment _ ABTF_OBSERVER_FALLOFF
            #pragma multi_compile_local_fragment _ ABTF_LAYER_REMAP
            #pragma multi_compile_local_fragment _ ABTF_ANGLE_TABLE
            #pragma multi_compile_local_fragment _ ABTF_SPLIT_ARRAYS
            #pragma multi_compile_local_fragment _ ABTF_SH_AMBIENT
            #pragma multi_compile_local_fragment _ ABTF_TILING_WANG ABTF_TILING_HEX
            // (ABTF_ADDITIONAL_LIGHTS is not a variant here: the importer enables or disables the
            // ForwardAdd pass with Material.SetShaderPassEnabled instead.)
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfLighting.hlsl"

            AbtfVaryings vert(AbtfAttributes v)
            {
                return AbtfVert(v);
            }

            float4 frag(AbtfVaryings i) : SV_Target
            {
                float3 viewWS = _WorldSpaceCameraPos.xyz - i.positionWS;
                AbtfPixel p = AbtfSetupPixel(i.uv, i.positionWS, i.normalWS, i.tangentWS, viewWS);
                UNITY_LIGHT_ATTENUATION(atten, i, i.positionWS);
                float3 rgb = AbtfShadeLight(p, AbtfBuiltinLightDir(i.positionWS), AbtfBuiltinRadiance((float)atten));
                return float4(rgb, 0.0);
            }
            ENDHLSL
        }

        Pass
        {
            // Shadow maps (directional and spot: depth; point: cube distance), with Unity's normal-offset bias.
            Name "ShadowCaster"
            Tags { "LightMode" = "ShadowCaster" }
            ZWrite On
            ZTest LEqual

            HLSLPROGRAM
            #pragma vertex vert
            #pragma fragment frag
            #pragma multi_compile_shadowcaster

            // TRANSFER_SHADOW_CASTER_NORMALOFFSET reads `v.vertex` and `v.normal`.
            struct ShadowAttributes
            {
                float4 vertex : POSITION;
                float3 normal : NORMAL;
            };

            struct ShadowVaryings
            {
                V2F_SHADOW_CASTER;
            };

            ShadowVaryings vert(ShadowAttributes v)
            {
                ShadowVaryings o;
                TRANSFER_SHADOW_CASTER_NORMALOFFSET(o)
                return o;
            }

            float4 frag(ShadowVaryings i) : SV_Target
            {
                SHADOW_CASTER_FRAGMENT(i)
            }
            ENDHLSL
        }
    }

    FallBack Off
    CustomEditor "Abtf.Editor.AbtfMaterialEditor"
}
