// The ABTF shaders' property names and keywords (Shaders/*.shader, ShaderLibrary/AbtfInput.hlsl).

using UnityEngine;

namespace Abtf
{
    /// <summary>Property ids and keyword names shared by the importer, the loader and the component.</summary>
    public static class AbtfShaderIds
    {
        /// <summary>Shader names: the Built-in RP, URP and HDRP variants.</summary>
        public const string BuiltinShader = "ABTF/Built-in Lit";
        public const string UrpShader = "ABTF/URP Lit";
        public const string HdrpShader = "ABTF/HDRP Lit";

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
        /// <summary>PCA files: (k, basis rows, basis columns, 0); k = 0 draws raw layers.</summary>
        public static readonly int Pca = Shader.PropertyToID("_AbtfPca");
        public static readonly int PcaBasis = Shader.PropertyToID("_AbtfPcaBasis");
        public static readonly int PcaDecode = Shader.PropertyToID("_AbtfPcaDecode");
        /// <summary>The SH projection (keyword ABTF_SH_AMBIENT): 7 RGBAHalf slices.</summary>
        public static readonly int Sh = Shader.PropertyToID("_AbtfSh");
        /// <summary>A scene subset's remap table (keyword ABTF_LAYER_REMAP).</summary>
        public static readonly int Remap = Shader.PropertyToID("_AbtfRemap");

        // Keywords (multi_compile_local_fragment: kept in player builds) and the Toggle floats the material inspector shows for them:
        // names from the one list (Core/AbtfKeywords.cs, generated from native/src/keyword.rs).
        public const string KeywordNearest = AbtfKeywords.Nearest;
        public const string KeywordIsotropic = AbtfKeywords.Isotropic;
        public const string KeywordFalloff = AbtfKeywords.ObserverFalloff;
        public const string KeywordAdditionalLights = AbtfKeywords.AdditionalLights;
        public const string KeywordAngleTable = AbtfKeywords.AngleTable;
        public const string KeywordSplitArrays = AbtfKeywords.SplitArrays;
        public const string KeywordLayerRemap = AbtfKeywords.LayerRemap;
        public const string KeywordShAmbient = AbtfKeywords.ShAmbient;
        public static readonly int ToggleShAmbient = Shader.PropertyToID(AbtfKeywords.ShAmbientToggle);
        public const string KeywordTilingWang = AbtfKeywords.TilingWang;
        public const string KeywordTilingHex = AbtfKeywords.TilingHex;
        public static readonly int ToggleTilingHex = Shader.PropertyToID(AbtfKeywords.TilingHexToggle);
        /// <summary>The tiling seed (a whole number below 2^24, stored as a float).</summary>
        public static readonly int TilingSeed = Shader.PropertyToID("_AbtfTilingSeed");

        public static readonly int ToggleNearest = Shader.PropertyToID(AbtfKeywords.NearestToggle);
        public static readonly int ToggleIsotropic = Shader.PropertyToID(AbtfKeywords.IsotropicToggle);
        public static readonly int ToggleFalloff = Shader.PropertyToID(AbtfKeywords.ObserverFalloffToggle);
        public static readonly int ToggleAdditionalLights = Shader.PropertyToID(AbtfKeywords.AdditionalLightsToggle);
        public static readonly int ToggleAngleTable = Shader.PropertyToID(AbtfKeywords.AngleTableToggle);
        public static readonly int ToggleSplitArrays = Shader.PropertyToID(AbtfKeywords.SplitArraysToggle);

        /// <summary>The Built-in shader's pass for every light after the first (Material.SetShaderPassEnabled).</summary>
        public const string ForwardAddPass = "ForwardAdd";

        /// <summary>The most texture arrays the shaders bind.</summary>
        public const int MaxArrays = 4;
    }
}
