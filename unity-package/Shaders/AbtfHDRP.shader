// ABTF material for the High Definition Render Pipeline: HDRP 17 (Unity 6 LTS) first, HDRP 14 (Unity
// 2022.3) kept. A forward-only lit material that includes HDRP's own light loop and supplies the BSDF
// (ShaderLibrary/AbtfHDRPMaterial.hlsl): every HDRP light type (directional, point, spot with cone, box
// and pyramid shapes; rectangle and tube lights approximated, see the manual), physical light units and
// exposure, light layers, cookies on punctual and directional lights, shadows received from
// cascades, punctual and area shadow maps, contact shadows and screen-space shadows (HDRP's
// SurfaceShading.hlsl), ambient from lightmaps, light probes, the sky's ambient probe and APV, HDRP fog
// (applied to opaque objects by HDRP's atmospheric scattering pass), SSAO. Shadows cast (ShadowCaster),
// depth prepass with normals (DepthForwardOnly: SSAO, contact shadows), object motion vectors, META for
// the lightmapper, and the Editor's picking / selection passes. No decals, no reflection probes or SSR,
// no ray tracing or path tracing passes (Documentation~/index.md, "HDRP"). SRP Batcher compatible:
// every material property is in UnityPerMaterial (ShaderLibrary/AbtfInput.hlsl).
//
// Passes, tags, pragmas, render states and includes follow HDRP's AxF shader (github.com/Unity-Technologies/
// Graphics, Packages/com.unity.render-pipelines.high-definition/Runtime/Material/AxF/AxF.shader at HDRP
// 17.0.3: HLSLINCLUDE with Common.hlsl, ShaderVariables.hlsl, FragInputs.hlsl, ShaderPass.cs.hlsl; the
// ScenePickingPass, SceneSelectionPass, META, ShadowCaster, DepthForwardOnly, MotionVectors and
// ForwardOnly passes with their SHADERPASS values and ShaderPass*.hlsl files; the forward pass's keyword
// sets). The stencil values are those HDRP's material UI computes for a lit, forward-only, non-SSR
// opaque material (Runtime/Material/Lit/BaseLitAPI.cs ComputeStencilProperties, lines 173-240, with
// Runtime/RenderPipeline/HDStencilUsage.cs): forward Ref 0 WriteMask 6 (clears RequiresDeferredLighting
// and SubsurfaceScattering, so the deferred lighting pass leaves these pixels alone), depth Ref 0
// WriteMask 8, motion vectors Ref 32 WriteMask 42.
Shader "ABTF/HDRP Lit"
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
        [Toggle(ABTF_TILING_HEX)] _AbtfHexTiling ("Stochastic tiling (hex)", Float) = 0
        _AbtfTilingSeed ("Tiling seed (Wang layout, hex offsets)", Float) = 0
        [HideInInspector][NoScaleOffset] _AbtfSh ("SH projection (texture array)", 2DArray) = "" {}
    }

    HLSLINCLUDE
    #pragma target 4.5
    #pragma only_renderers d3d11 playstation xboxone xboxseries vulkan metal switch
    #include "Packages/com.unity.render-pipelines.core/ShaderLibrary/Common.hlsl"
    #include "Packages/com.unity.render-pipelines.high-definition/Runtime/ShaderLibrary/ShaderVariables.hlsl"
    #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/FragInputs.hlsl"
    #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPass.cs.hlsl"
    #include "Packages/com.abtf.unity/ShaderLibrary/AbtfInput.hlsl"
    // Set by the Editor for its scene selection and picking passes (ShaderPassDepthOnly.hlsl reads
    // them), outside UnityPerMaterial so the SRP Batcher keeps the material (AxFProperties.hlsl:174-178).
    int _ObjectId;
    int _PassValue;
    float4 _SelectionID;
    ENDHLSL

    SubShader
    {
        // Projects without HDRP skip this SubShader instead of failing to compile its includes.
        PackageRequirements { "com.unity.render-pipelines.high-definition" }
        Tags { "RenderPipeline" = "HDRenderPipeline" "RenderType" = "HDLitShader" "Queue" = "Geometry" }

        Pass
        {
            Name "ScenePickingPass"
            Tags { "LightMode" = "Picking" }
            Cull Back

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            #pragma editor_sync_compilation
            #define SHADERPASS SHADERPASS_DEPTH_ONLY
            #define SCENEPICKINGPASS
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/ShaderLibrary/PickingSpaceTransforms.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassDepthOnly.hlsl"
            ENDHLSL
        }

        Pass
        {
            Name "SceneSelectionPass"
            Tags { "LightMode" = "SceneSelectionPass" }
            Cull Off

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            #pragma editor_sync_compilation
            #pragma multi_compile_instancing
            #pragma instancing_options renderinglayer
            #pragma multi_compile _ LOD_FADE_CROSSFADE
            #define SHADERPASS SHADERPASS_DEPTH_ONLY
            #define SCENESELECTIONPASS
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/ShaderLibrary/PickingSpaceTransforms.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassDepthOnly.hlsl"
            ENDHLSL
        }

        Pass
        {
            // The lightmapper's pass: the material's response to a uniform sky as the bounced colour
            // (AbtfHDRPMaterial.hlsl GetLightTransportData).
            Name "META"
            Tags { "LightMode" = "META" }
            Cull Off

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            #pragma multi_compile_instancing
            #pragma instancing_options renderinglayer
            #pragma shader_feature EDITOR_VISUALIZATION
            // The switches the lookup's setup reads (the same uniform bools as the forward pass).
            #pragma multi_compile_local_fragment _ ABTF_TILING_WANG ABTF_TILING_HEX
            #pragma dynamic_branch_local_fragment _ ABTF_ISOTROPIC
            #pragma dynamic_branch_local_fragment _ ABTF_OBSERVER_FALLOFF
            #pragma dynamic_branch_local_fragment _ ABTF_LAYER_REMAP
            #pragma dynamic_branch_local_fragment _ ABTF_ANGLE_TABLE
            #pragma dynamic_branch_local_fragment _ ABTF_SPLIT_ARRAYS
            #pragma dynamic_branch_local_fragment _ ABTF_SH_AMBIENT
            #define ABTF_DYNAMIC_BRANCHES 1
            #define SHADERPASS SHADERPASS_LIGHT_TRANSPORT
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassLightTransport.hlsl"
            ENDHLSL
        }

        Pass
        {
            Name "ShadowCaster"
            Tags { "LightMode" = "ShadowCaster" }
            Cull Back
            ZClip [_ZClip]
            ZWrite On
            ZTest LEqual
            ColorMask 0

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            #pragma multi_compile_instancing
            #pragma instancing_options renderinglayer
            #pragma multi_compile _ DOTS_INSTANCING_ON
            #pragma multi_compile _ LOD_FADE_CROSSFADE
            #define SHADERPASS SHADERPASS_SHADOWS
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassDepthOnly.hlsl"
            ENDHLSL
        }

        Pass
        {
            // Depth prepass with the normal buffer (SSAO, contact shadows, screen-space shadows read it).
            Name "DepthForwardOnly"
            Tags { "LightMode" = "DepthForwardOnly" }
            Cull Back
            ZWrite On
            Stencil
            {
                WriteMask 8
                Ref 0
                Comp Always
                Pass Replace
            }

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            #pragma multi_compile_instancing
            #pragma instancing_options renderinglayer
            #pragma multi_compile _ DOTS_INSTANCING_ON
            #pragma multi_compile _ LOD_FADE_CROSSFADE
            #define WRITE_NORMAL_BUFFER
            #pragma multi_compile_fragment _ WRITE_MSAA_DEPTH
            #define SHADERPASS SHADERPASS_DEPTH_ONLY
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassDepthOnly.hlsl"
            ENDHLSL
        }

        Pass
        {
            // Object motion vectors (TAA, motion blur); HDRP uses it as the depth prepass of moving objects.
            Name "MotionVectors"
            Tags { "LightMode" = "MotionVectors" }
            Cull Back
            ZWrite On
            Stencil
            {
                WriteMask 42
                Ref 32
                Comp Always
                Pass Replace
            }

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            #pragma multi_compile_instancing
            #pragma instancing_options renderinglayer
            #pragma multi_compile _ DOTS_INSTANCING_ON
            #pragma multi_compile _ LOD_FADE_CROSSFADE
            #define WRITE_NORMAL_BUFFER
            #pragma multi_compile_fragment _ WRITE_MSAA_DEPTH
            #define SHADERPASS SHADERPASS_MOTION_VECTORS
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassMotionVectors.hlsl"
            ENDHLSL
        }

        Pass
        {
            // Forward-only: drawn in Forward and in Deferred (after the G-buffer lighting; the stencil
            // write keeps the deferred pass off these pixels).
            Name "ForwardOnly"
            Tags { "LightMode" = "ForwardOnly" }
            Cull Back
            ZWrite On
            ZTest LEqual
            Stencil
            {
                WriteMask 6
                Ref 0
                Comp Always
                Pass Replace
            }

            HLSLPROGRAM
            #pragma vertex Vert
            #pragma fragment Frag
            // The loader's keywords (native/src/keyword.rs), as in the URP and Built-in lit passes: the
            // interpolation order and the tiling are variants (multi_compile_local, 9 material
            // variants), the on/off switches dynamic branches (ShaderLibrary/abtf_switches.hlsl).
            #pragma multi_compile_local_fragment ABTF_BILINEAR ABTF_NEAREST ABTF_CATMULL_ROM
            #pragma multi_compile_local_fragment _ ABTF_TILING_WANG ABTF_TILING_HEX
            #pragma dynamic_branch_local_fragment _ ABTF_ISOTROPIC
            #pragma dynamic_branch_local_fragment _ ABTF_OBSERVER_FALLOFF
            #pragma dynamic_branch_local_fragment _ ABTF_LAYER_REMAP
            #pragma dynamic_branch_local_fragment _ ABTF_ANGLE_TABLE
            #pragma dynamic_branch_local_fragment _ ABTF_SPLIT_ARRAYS
            #pragma dynamic_branch_local_fragment _ ABTF_SH_AMBIENT
            #define ABTF_DYNAMIC_BRANCHES 1

            // HDRP's forward keyword sets (AxF.shader ForwardOnly: HDRP 17.0.3, and HDRP 14.0.12 where
            // UNITY_VERSION < 6000 — no USE_LEGACY_LIGHTMAPS, an explicit PROBE_VOLUMES_OFF, and one
            // SHADOW_LOW / MEDIUM / HIGH set for punctual and directional lights in place of the
            // per-light-type ones).
            #pragma multi_compile_instancing
            #pragma instancing_options renderinglayer
            #pragma multi_compile _ DOTS_INSTANCING_ON
            #pragma multi_compile _ LOD_FADE_CROSSFADE
            #pragma multi_compile _ DEBUG_DISPLAY
            #pragma multi_compile _ LIGHTMAP_ON
            #pragma multi_compile _ DIRLIGHTMAP_COMBINED
            #pragma multi_compile _ DYNAMICLIGHTMAP_ON
            #pragma multi_compile_fragment _ SHADOWS_SHADOWMASK
            #pragma multi_compile_fragment SCREEN_SPACE_SHADOWS_OFF SCREEN_SPACE_SHADOWS_ON
            #pragma multi_compile_fragment AREA_SHADOW_MEDIUM AREA_SHADOW_HIGH
            #if UNITY_VERSION >= 60000000
            #pragma multi_compile _ USE_LEGACY_LIGHTMAPS
            #pragma multi_compile_fragment _ PROBE_VOLUMES_L1 PROBE_VOLUMES_L2
            #pragma multi_compile_fragment PUNCTUAL_SHADOW_LOW PUNCTUAL_SHADOW_MEDIUM PUNCTUAL_SHADOW_HIGH
            #pragma multi_compile_fragment DIRECTIONAL_SHADOW_LOW DIRECTIONAL_SHADOW_MEDIUM DIRECTIONAL_SHADOW_HIGH
            #else
            #pragma multi_compile_fragment PROBE_VOLUMES_OFF PROBE_VOLUMES_L1 PROBE_VOLUMES_L2
            #pragma multi_compile_fragment SHADOW_LOW SHADOW_MEDIUM SHADOW_HIGH
            #endif
            #pragma multi_compile_fragment USE_FPTL_LIGHTLIST USE_CLUSTERED_LIGHTLIST

            #define SHADERPASS SHADERPASS_FORWARD
            #define SHADERPASS_FORWARD_BYPASS_ALPHA_TEST
            // Decals are not applied (Documentation~/index.md): HAVE_DECALS stays 0 without DECALS_3RT / 4RT.
            #define _DISABLE_DECALS
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Lighting/Lighting.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Material/Material.hlsl"
            #ifdef DEBUG_DISPLAY
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Debug/DebugDisplay.hlsl"
            #endif
            #define HAS_LIGHTLOOP
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Lighting/LightLoop/LightLoopDef.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPMaterial.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/Lighting/LightLoop/LightLoop.hlsl"
            #include "Packages/com.abtf.unity/ShaderLibrary/AbtfHDRPData.hlsl"
            #include "Packages/com.unity.render-pipelines.high-definition/Runtime/RenderPipeline/ShaderPass/ShaderPassForward.hlsl"
            ENDHLSL
        }
    }
    FallBack "Hidden/HDRP/FallbackError"
}
