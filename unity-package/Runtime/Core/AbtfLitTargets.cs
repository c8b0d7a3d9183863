// Which Unity Lit shader draws the analytic fit (abtf_fit_begin) in each render pipeline, and which of its
// properties and keywords carry each fitted map: the fallback and LOD material the importer makes beside the
// measured one. Engine-free (the runtime-logic test reads it under mono); AbtfFitMaterial applies it.
//
// Every name below is Unity's, checked against Unity's own shader files by `cargo xtask unity-check` when
// copies are named (xtask/src/unity/lit_names.rs: ABTF_UNITY_URP_PACKAGES, ABTF_UNITY_HDRP_PACKAGES,
// ABTF_UNITY_BUILTIN_SHADERS): each property must be declared in the shader's Properties block and each
// keyword in one of its #pragma shader_feature / multi_compile lines. Read from:
// - URP 17.0.3 Shaders/Lit.shader (and URP 14's, the same names) and Editor/ShaderGUI/ShadingModels/LitGUI.cs
//   SetMaterialKeywords: the Specular workflow is _WorkflowMode 0 with _SPECULAR_SETUP; a _SpecGlossMap turns
//   on _METALLICSPECGLOSSMAP (the Meta pass reads _SPECGLOSSMAP); smoothness = the map's alpha × _Smoothness
//   (Shaders/LitInput.hlsl SampleMetallicSpecGloss); BaseShaderGUI turns on _NORMALMAP for a _BumpMap.
// - HDRP Runtime/Material/Lit/Lit.shader (13.0 and 16.0, the same names): _MaterialID 4 is Specular Color;
//   _SpecularColorMap is F0 itself; _EnergyConservingSpecularColor 1 scales the base colour by 1 − max F0
//   (LitDataIndividualLayer.hlsl), which the energy-conserving base map undoes; smoothness is the mask
//   map's alpha. HDRP sets the keywords itself from these properties (HDMaterial.ValidateMaterial, which
//   AbtfFitMaterial calls); the list here is what it turns on, for when that call is unavailable.
// - HDRP's Anisotropy type (_MaterialID 2) for an anisotropic fit: a metallic workflow (Lit.hlsl
//   ComputeDiffuseColor / ComputeFresnel0), the lobe in Imageworks' parametrisation (SRP core
//   CommonMaterial.hlsl ConvertValueAnisotropyToValueTB: α_T = α (1 + a), α_B = α (1 − a)) along _TangentMap
//   (read as a normal map, LitDataIndividualLayer.hlsl), a = _AnisotropyMap.r × _Anisotropy: the fit's lobe
//   maps onto it exactly and its colours by least squares (native/src/analytic_maps.rs).
// - Built-in builtin_shaders 6000.0.30f1 DefaultResourcesExtra/StandardSpecular.shader and
//   CGIncludes/UnityStandardInput.cginc: smoothness = _SpecGlossMap's alpha × _GlossMapScale under
//   _SPECGLOSSMAP; the albedo is scaled by 1 − max F0 (UnityStandardUtils.cginc,
//   EnergyConservationBetweenDiffuseAndSpecular).
// Unity's normal maps are tangent space with +Y along +v, as the fit's; a runtime RGBA normal map with A = 1
// reads correctly through UnpackNormalmapRGorAG (a × r = r) and UnpackNormalRGB alike. URP Lit and Standard
// have no anisotropic GGX, so a ggx-aniso fit draws isotropic there; HDRP draws it anisotropic.

using Abtf.Interop;

namespace Abtf
{
    /// <summary>A fitted map on one texture property of a Lit shader.</summary>
    public struct AbtfLitTexture
    {
        public string property;
        public AbtfFitMap map;

        public AbtfLitTexture(string property, AbtfFitMap map)
        {
            this.property = property;
            this.map = map;
        }
    }

    /// <summary>A float property of a Lit shader and the value the fit material gives it.</summary>
    public struct AbtfLitFloat
    {
        public string property;
        public float value;

        public AbtfLitFloat(string property, float value)
        {
            this.property = property;
            this.value = value;
        }
    }

    /// <summary>One pipeline's Lit shader and how the fitted maps go on it.</summary>
    public sealed class AbtfLitTarget
    {
        /// <summary>The shader's name (Shader.Find).</summary>
        public readonly string shader;
        public readonly AbtfLitTexture[] textures;
        public readonly AbtfLitFloat[] floats;
        /// <summary>Colour properties set to white (tints that would scale the maps).</summary>
        public readonly string[] whiteColors;
        public readonly string[] keywords;

        public AbtfLitTarget(string shader, AbtfLitTexture[] textures, AbtfLitFloat[] floats, string[] whiteColors,
                             string[] keywords)
        {
            this.shader = shader;
            this.textures = textures;
            this.floats = floats;
            this.whiteColors = whiteColors;
            this.keywords = keywords;
        }
    }

    /// <summary>The Lit shader of each pipeline (file header: where every name comes from).</summary>
    public static class AbtfLitTargets
    {
        // lit-target URP: Universal Render Pipeline/Lit
        public static readonly AbtfLitTarget Universal = new AbtfLitTarget(
            "Universal Render Pipeline/Lit",
            new[]
            {
                new AbtfLitTexture("_BaseMap", AbtfFitMap.EnergyConservingBaseColor),
                new AbtfLitTexture("_SpecGlossMap", AbtfFitMap.SpecularSmoothness),
                new AbtfLitTexture("_BumpMap", AbtfFitMap.Normal),
            },
            new[]
            {
                new AbtfLitFloat("_WorkflowMode", 0f),
                new AbtfLitFloat("_Smoothness", 1f),
                new AbtfLitFloat("_SmoothnessTextureChannel", 0f),
                new AbtfLitFloat("_BumpScale", 1f),
            },
            new[] { "_BaseColor", "_SpecColor" },
            new[] { "_SPECULAR_SETUP", "_METALLICSPECGLOSSMAP", "_SPECGLOSSMAP", "_NORMALMAP" });
        // end lit-target

        // lit-target HDRP: HDRP/Lit
        public static readonly AbtfLitTarget HighDefinition = new AbtfLitTarget(
            "HDRP/Lit",
            new[]
            {
                new AbtfLitTexture("_BaseColorMap", AbtfFitMap.EnergyConservingBaseColor),
                new AbtfLitTexture("_SpecularColorMap", AbtfFitMap.SpecularSmoothness),
                new AbtfLitTexture("_MaskMap", AbtfFitMap.HdrpMask),
                new AbtfLitTexture("_NormalMap", AbtfFitMap.Normal),
            },
            new[]
            {
                new AbtfLitFloat("_MaterialID", 4f),
                new AbtfLitFloat("_EnergyConservingSpecularColor", 1f),
                new AbtfLitFloat("_SmoothnessRemapMin", 0f),
                new AbtfLitFloat("_SmoothnessRemapMax", 1f),
                new AbtfLitFloat("_NormalScale", 1f),
            },
            new[] { "_BaseColor", "_SpecularColor" },
            new[] { "_MATERIAL_FEATURE_SPECULAR_COLOR", "_SPECULARCOLORMAP", "_MASKMAP", "_NORMALMAP",
                    "_NORMALMAP_TANGENT_SPACE" });
        // end lit-target

        // lit-target HDRP anisotropic: HDRP/Lit
        public static readonly AbtfLitTarget HighDefinitionAnisotropic = new AbtfLitTarget(
            "HDRP/Lit",
            new[]
            {
                new AbtfLitTexture("_BaseColorMap", AbtfFitMap.HdrpAnisoBaseColor),
                new AbtfLitTexture("_MaskMap", AbtfFitMap.HdrpAnisoMask),
                new AbtfLitTexture("_NormalMap", AbtfFitMap.Normal),
                new AbtfLitTexture("_TangentMap", AbtfFitMap.HdrpTangent),
                new AbtfLitTexture("_AnisotropyMap", AbtfFitMap.HdrpAnisotropy),
            },
            new[]
            {
                new AbtfLitFloat("_MaterialID", 2f),
                new AbtfLitFloat("_Anisotropy", 1f),
                new AbtfLitFloat("_MetallicRemapMin", 0f),
                new AbtfLitFloat("_MetallicRemapMax", 1f),
                new AbtfLitFloat("_SmoothnessRemapMin", 0f),
                new AbtfLitFloat("_SmoothnessRemapMax", 1f),
                new AbtfLitFloat("_NormalScale", 1f),
            },
            new[] { "_BaseColor" },
            new[] { "_MATERIAL_FEATURE_ANISOTROPY", "_TANGENTMAP", "_ANISOTROPYMAP", "_MASKMAP", "_NORMALMAP",
                    "_NORMALMAP_TANGENT_SPACE" });
        // end lit-target

        // lit-target Built-in: Standard (Specular setup)
        public static readonly AbtfLitTarget BuiltIn = new AbtfLitTarget(
            "Standard (Specular setup)",
            new[]
            {
                new AbtfLitTexture("_MainTex", AbtfFitMap.EnergyConservingBaseColor),
                new AbtfLitTexture("_SpecGlossMap", AbtfFitMap.SpecularSmoothness),
                new AbtfLitTexture("_BumpMap", AbtfFitMap.Normal),
            },
            new[]
            {
                new AbtfLitFloat("_GlossMapScale", 1f),
                new AbtfLitFloat("_Glossiness", 1f),
                new AbtfLitFloat("_SmoothnessTextureChannel", 0f),
                new AbtfLitFloat("_BumpScale", 1f),
            },
            new[] { "_Color", "_SpecColor" },
            new[] { "_SPECGLOSSMAP", "_NORMALMAP" });
        // end lit-target

        /// <summary>Every map some target reads, once each (what the importer keeps as textures).</summary>
        public static AbtfFitMap[] MapsOf(AbtfLitTarget target)
        {
            var maps = new System.Collections.Generic.List<AbtfFitMap>();
            foreach (AbtfLitTexture t in target.textures)
                if (!maps.Contains(t.map))
                    maps.Add(t.map);
            return maps.ToArray();
        }

        /// <summary>Whether a map's RGB is sRGB-encoded (the texture is made sRGB; alpha stays linear), as
        /// native/src/analytic_maps.rs declares.</summary>
        public static bool IsSrgb(AbtfFitMap map)
        {
            return map == AbtfFitMap.BaseColor || map == AbtfFitMap.SpecularColor
                   || map == AbtfFitMap.SpecularSmoothness || map == AbtfFitMap.EnergyConservingBaseColor
                   || map == AbtfFitMap.HdrpAnisoBaseColor;
        }
    }
}
