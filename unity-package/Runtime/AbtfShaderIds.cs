// The ABTF shaders' property names and keywords (Shaders/*.shader, ShaderLibrary/AbtfInput.hlsl).

using UnityEngine;

namespace Abtf
{
    /// <summary>Property ids and keyword names shared by the importer, the loader and the component.</summary>
    public static class AbtfShaderIds
    {
        /// <summary>Shader names: the Built-in RP and URP variants.</summary>
        public const string BuiltinShader = "ABTF/Built-in Lit";
        public const string UrpShader = "ABTF/URP Lit";

        public static readonly int[] Layers =
        {
            Shader.PropertyToID("_AbtfLayers0"), Shader.PropertyToID("_AbtfLayers1"),
            Shader.PropertyToID("_AbtfLayers2"), Shader.PropertyToID("_AbtfLayers3"),
        };

        public static readonly int AngleTable = Shader.PropertyToID("_AbtfAngleTable");
        public static readonly int Tiling = Shader.PropertyToID("_AbtfTiling");
        public static readonly int Grid = Shader.PropertyToID("_AbtfGrid");
        public static readonly int Angles = Shader.PropertyToID("_AbtfAngles");
        public static readonly int Falloff = Shader.PropertyToID("_AbtfFalloff");
        public static readonly int TextureParams = Shader.PropertyToID("_AbtfTexture");

        // Keywords (shader_feature_local) and the Toggle floats the material inspector shows for them.
        public const string KeywordNearest = "_ABTF_NEAREST";
        public const string KeywordAnisotropic = "_ABTF_ANISOTROPIC";
        public const string KeywordFalloff = "_ABTF_FALLOFF";
        public const string KeywordAdditionalLights = "_ABTF_ADDITIONAL_LIGHTS";
        public const string KeywordAngleTable = "_ABTF_ANGLE_TABLE";
        public const string KeywordSplitArrays = "_ABTF_SPLIT_ARRAYS";

        public static readonly int ToggleNearest = Shader.PropertyToID("_AbtfNearest");
        public static readonly int ToggleAnisotropic = Shader.PropertyToID("_AbtfAnisotropic");
        public static readonly int ToggleFalloff = Shader.PropertyToID("_AbtfUseFalloff");
        public static readonly int ToggleAdditionalLights = Shader.PropertyToID("_AbtfAdditionalLights");
        public static readonly int ToggleAngleTable = Shader.PropertyToID("_AbtfUseAngleTable");
        public static readonly int ToggleSplitArrays = Shader.PropertyToID("_AbtfSplitArrays");

        /// <summary>The Built-in shader's pass for every light after the first (Material.SetShaderPassEnabled).</summary>
        public const string ForwardAddPass = "ForwardAdd";

        /// <summary>The most texture arrays the shaders bind.</summary>
        public const int MaxArrays = 4;
    }
}
