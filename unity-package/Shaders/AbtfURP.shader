// ABTF material for the Universal Render Pipeline (URP 14, Unity 2022.3): the main light, plus URP's
// additional lights (point, spot, directional) when ABTF_ADDITIONAL_LIGHTS is on. SRP Batcher
// compatible: every material property is in UnityPerMaterial (ShaderLibrary/AbtfInput.hlsl). Forward
// and Forward+ paths; no shadows received, no lightmaps or ambient (measured lights only).
Shader "ABTF/URP Lit"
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
        Tags { "RenderType" = "Opaque" "RenderPipeline" = "UniversalPipeline" "Queue" = "Geometry" }

        HLSLINCLUDE
        #pragma target 3.5
        #pragma require 2darray
        #include "Packages/com.unity.render-pipelines.universal/ShaderLibrary/Core.hlsl"
        #include "Packages/com.abtf.unity/ShaderLibrary/AbtfInput.hlsl"
        ENDHLSL

        Pass
        {
            Name "ForwardLit"
            Tags { "LightMode" = "UniversalForward" }

            HLSLPROGRAM
            #pragma vertex vert
            #pragma fragment frag
            #pragma shader_feature_local ABTF_NEAREST
            #pragma shader_feature_local ABTF_ISOTROPIC
            #pragma shader_feature_local ABTF_OBSERVER_FALLOFF
            #pragma shader_feature_local ABTF_ADDITIONAL_LIGHTS
            #pragma shader_feature_local ABTF_ANGLE_TABLE
            #pragma shader_feature_local ABTF_SPLIT_ARRAYS
            // URP's own switches for the additional-light data it uploads (per pixel, Forward+).
            #pragma multi_compile _ _ADDITIONAL_LIGHTS
            #pragma multi_compile _ _FORWARD_PLUS

            #include "Packages/com.unity.render-pipelines.universal/ShaderLibrary/Lighting.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfLighting.hlsl"

            struct Attributes
            {
                float4 positionOS : POSITION;
                float3 normalOS : NORMAL;
                float4 tangentOS : TANGENT;
                float2 uv : TEXCOORD0;
            };

            struct Varyings
            {
                float4 positionCS : SV_POSITION;
                float2 uv : TEXCOORD0;
                float3 positionWS : TEXCOORD1;
                float3 normalWS : TEXCOORD2;
                float4 tangentWS : TEXCOORD3;
            };

            Varyings vert(Attributes v)
            {
                Varyings o;
                VertexPositionInputs pos = GetVertexPositionInputs(v.positionOS.xyz);
                VertexNormalInputs nrm = GetVertexNormalInputs(v.normalOS, v.tangentOS);
                o.positionCS = pos.positionCS;
                o.positionWS = pos.positionWS;
                o.normalWS = nrm.normalWS;
                // URP's bitangent already carries tangent.w × handedness: recover the sign from it.
                float sign = dot(cross(nrm.normalWS, nrm.tangentWS), nrm.bitangentWS) < 0.0 ? -1.0 : 1.0;
                o.tangentWS = float4(nrm.tangentWS, sign);
                o.uv = v.uv * _AbtfTiling.xy + _AbtfTiling.zw;
                return o;
            }

            float4 frag(Varyings i) : SV_Target
            {
                float3 viewWS = GetWorldSpaceViewDir(i.positionWS);
                AbtfPixel p = AbtfSetupPixel(i.uv, i.positionWS, i.normalWS, i.tangentWS, viewWS);
                Light mainLight = GetMainLight();
                float3 rgb = AbtfShadeLight(p, mainLight.direction, mainLight.color * mainLight.distanceAttenuation);
            #if defined(ABTF_ADDITIONAL_LIGHTS) && (defined(_ADDITIONAL_LIGHTS) || defined(_FORWARD_PLUS))
                uint count = GetAdditionalLightsCount();
                #if defined(_FORWARD_PLUS)
                // Forward+: directional lights beyond the main one come first, then the clustered ones.
                InputData inputData = (InputData)0;
                inputData.positionWS = i.positionWS;
                inputData.normalizedScreenSpaceUV = GetNormalizedScreenSpaceUV(i.positionCS);
                for (uint d = 0; d < min(URP_FP_DIRECTIONAL_LIGHTS_COUNT, MAX_VISIBLE_LIGHTS); d++)
                {
                    Light l = GetAdditionalLight(d, i.positionWS);
                    rgb += AbtfShadeLight(p, l.direction, l.color * l.distanceAttenuation);
                }
                #endif
                LIGHT_LOOP_BEGIN(count)
                    Light l = GetAdditionalLight(lightIndex, i.positionWS);
                    rgb += AbtfShadeLight(p, l.direction, l.color * l.distanceAttenuation);
                LIGHT_LOOP_END
            #endif
                return float4(rgb, 1.0);
            }
            ENDHLSL
        }

        Pass
        {
            Name "DepthOnly"
            Tags { "LightMode" = "DepthOnly" }
            ZWrite On
            ColorMask R

            HLSLPROGRAM
            #pragma vertex vert
            #pragma fragment frag

            float4 vert(float4 positionOS : POSITION) : SV_POSITION
            {
                return TransformObjectToHClip(positionOS.xyz);
            }

            float frag(float4 positionCS : SV_POSITION) : SV_Target
            {
                return positionCS.z;
            }
            ENDHLSL
        }
    }

    CustomEditor "Abtf.Editor.AbtfMaterialEditor"
}
