// ABTF material for the Built-in Render Pipeline: the main directional light in ForwardBase, every
// further pixel light in ForwardAdd (one additive draw each; the importer turns that pass off unless
// ABTF_ADDITIONAL_LIGHTS is on, so a scene without it pays nothing). No shadows received, no
// lightmaps or ambient: a measured material only knows the lights it was measured under.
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
        [Toggle(ABTF_NEAREST)] _AbtfNearest ("Nearest (else bilinear)", Float) = 0
        [Toggle(ABTF_ISOTROPIC)] _AbtfIsotropic ("Isotropic (no φ blend)", Float) = 0
        [Toggle(ABTF_OBSERVER_FALLOFF)] _AbtfUseFalloff ("Observer fall-off", Float) = 1
        [Toggle(ABTF_ADDITIONAL_LIGHTS)] _AbtfAdditionalLights ("Additional lights", Float) = 0
        [Toggle(ABTF_ANGLE_TABLE)] _AbtfUseAngleTable ("Non-uniform angles (table)", Float) = 0
        [Toggle(ABTF_SPLIT_ARRAYS)] _AbtfSplitArrays ("Several texture arrays", Float) = 0
    }

    SubShader
    {
        Tags { "RenderType" = "Opaque" "Queue" = "Geometry" }

        HLSLINCLUDE
        #pragma target 3.5
        #pragma require 2darray
        #pragma shader_feature_local ABTF_NEAREST
        #pragma shader_feature_local ABTF_ISOTROPIC
        #pragma shader_feature_local ABTF_OBSERVER_FALLOFF
        #pragma shader_feature_local ABTF_ANGLE_TABLE
        #pragma shader_feature_local ABTF_SPLIT_ARRAYS

        #include "UnityCG.cginc"
        #include "UnityLightingCommon.cginc"
        #include "Packages/com.abtf.unity/ShaderLibrary/AbtfInput.hlsl"
        #include "Packages/com.abtf.unity/ShaderLibrary/AbtfLighting.hlsl"

        struct AbtfAttributes
        {
            float4 positionOS : POSITION;
            float3 normalOS : NORMAL;
            float4 tangentOS : TANGENT;
            float2 uv : TEXCOORD0;
        };

        struct AbtfVaryings
        {
            float4 positionCS : SV_POSITION;
            float2 uv : TEXCOORD0;
            float3 positionWS : TEXCOORD1;
            float3 normalWS : TEXCOORD2;
            float4 tangentWS : TEXCOORD3;
        };

        AbtfVaryings AbtfVert(AbtfAttributes v)
        {
            AbtfVaryings o;
            o.positionCS = UnityObjectToClipPos(v.positionOS.xyz);
            o.positionWS = mul(unity_ObjectToWorld, float4(v.positionOS.xyz, 1.0)).xyz;
            o.normalWS = UnityObjectToWorldNormal(v.normalOS);
            o.tangentWS = float4(UnityObjectToWorldDir(v.tangentOS.xyz), v.tangentOS.w * unity_WorldTransformParams.w);
            o.uv = v.uv * _AbtfTiling.xy + _AbtfTiling.zw;
            return o;
        }

        // _WorldSpaceLightPos0: direction (w = 0) or position (w = 1) of the pass's light.
        float3 AbtfBuiltinLightDir(float3 positionWS)
        {
            return _WorldSpaceLightPos0.w > 0.5 ? _WorldSpaceLightPos0.xyz - positionWS : _WorldSpaceLightPos0.xyz;
        }
        ENDHLSL

        Pass
        {
            Name "ForwardBase"
            Tags { "LightMode" = "ForwardBase" }

            HLSLPROGRAM
            #pragma vertex vert
            #pragma fragment frag

            AbtfVaryings vert(AbtfAttributes v)
            {
                return AbtfVert(v);
            }

            float4 frag(AbtfVaryings i) : SV_Target
            {
                float3 viewWS = _WorldSpaceCameraPos.xyz - i.positionWS;
                AbtfPixel p = AbtfSetupPixel(i.uv, i.positionWS, i.normalWS, i.tangentWS, viewWS);
                float3 rgb = AbtfShadeLight(p, AbtfBuiltinLightDir(i.positionWS), _LightColor0.rgb);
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
            #pragma multi_compile_fwdadd
            #include "AutoLight.cginc"

            AbtfVaryings vert(AbtfAttributes v)
            {
                return AbtfVert(v);
            }

            float4 frag(AbtfVaryings i) : SV_Target
            {
                float3 viewWS = _WorldSpaceCameraPos.xyz - i.positionWS;
                AbtfPixel p = AbtfSetupPixel(i.uv, i.positionWS, i.normalWS, i.tangentWS, viewWS);
                UNITY_LIGHT_ATTENUATION(atten, i, i.positionWS);
                float3 rgb = AbtfShadeLight(p, AbtfBuiltinLightDir(i.positionWS), _LightColor0.rgb * atten);
                return float4(rgb, 0.0);
            }
            ENDHLSL
        }
    }

    // The legacy VertexLit shader's ShadowCaster pass, so ABTF objects cast shadows.
    FallBack "Legacy Shaders/VertexLit"
    CustomEditor "Abtf.Editor.AbtfMaterialEditor"
}
