// Setting an ABTF material's properties and keywords from a file: the one place that knows how the
// shaders read the grid (ShaderLibrary/AbtfInput.hlsl).

using Abtf.Interop;
using UnityEngine;
using UnityEngine.Rendering;

namespace Abtf
{
    /// <summary>Choices that are not in the file.</summary>
    [System.Serializable]
    public struct AbtfShadingOptions
    {
        [Tooltip("Bilinear blends up to 4 measured images per light; nearest takes 1 (cheaper, shows steps); " +
                 "Catmull-Rom blends up to 16 (smoother highlights between measured directions).")]
        public AbtfInterpolation interpolation;

        [Tooltip("Use the fall-off below instead of the file's.")]
        public bool overrideFalloff;

        [Range(0f, 1f)] public float falloffStrength;

        [Min(0f)] public float falloffExponent;

        [Tooltip("Shade every light, not only the main one (URP additional lights; Built-in ForwardAdd pass).")]
        public bool additionalLights;

        [Tooltip("Linear multiplier of the measured values.")]
        [Min(0f)] public float exposure;

        [Tooltip("Environment light: project the material onto spherical harmonics when it loads (as long as " +
                 "reading it again) and light it by the sky's ambient probe and light probes (7 samples per " +
                 "pixel, 7 half-float slices of GPU memory).")]
        public bool ambient;

        [Tooltip("Stochastic hex tiling (Mikkelsen 2022): every hex cell of the surface shows the material at " +
                 "its own offset, blended, so a repeating material shows no grid of repeats from afar (three " +
                 "samples per light). Not for Wang tile atlases (abtf tile --method wang), which are laid out " +
                 "without repeats on their own.")]
        public bool stochasticTiling;

        [Tooltip("The seed of the Wang layout or of the hex offsets: another seed, another arrangement.")]
        [Min(0)] public int tilingSeed;

        public static AbtfShadingOptions Default
        {
            get
            {
                return new AbtfShadingOptions
                {
                    interpolation = AbtfInterpolation.Bilinear,
                    falloffStrength = 0f,
                    falloffExponent = 1f,
                    exposure = 1f,
                    ambient = true,
                };
            }
        }
    }

    /// <summary>The render pipelines the ABTF shaders know.</summary>
    public enum AbtfPipeline
    {
        /// <summary>No render pipeline asset: the Built-in Render Pipeline (ABTF/Built-in Lit).</summary>
        BuiltIn = 0,
        /// <summary>URP (ABTF/URP Lit).</summary>
        Universal = 1,
        /// <summary>Another scriptable pipeline (a custom one): no ABTF shader draws there.</summary>
        Unsupported = 2,
        /// <summary>HDRP (ABTF/HDRP Lit).</summary>
        HighDefinition = 3,
    }

    /// <summary>The small textures beside a material's arrays, and the scene plan they came from.</summary>
    public sealed class AbtfTables
    {
        /// <summary>Non-uniform angle lists (RFloat, 2 rows), or null.</summary>
        public Texture2D angleTable;
        /// <summary>A PCA's basis (RGBA16F array of k / 4 slices, CLAMP), or null.</summary>
        public Texture2DArray pcaBasis;
        /// <summary>A PCA's decode tables (RGBA float, k / 2 × 2, point), or null.</summary>
        public Texture2D pcaDecode;
        /// <summary>A scene subset's remap (RFloat, one row), or null when every slice is loaded.</summary>
        public Texture2D remap;
        /// <summary>The SH projection (7 RGBAHalf slices, the arrays' size and mips), or null.</summary>
        public Texture2DArray sh;
        /// <summary>The scene plan the load followed, or null.</summary>
        public AbtfPlan plan;
        /// <summary>Whether that scene wants the observer fall-off.</summary>
        public bool sceneObserverFalloff;
        /// <summary>The file is a Wang tile atlas (abtf_get_tiling): the shaders lay it out (ABTF_TILING_WANG).</summary>
        public bool wangAtlas;

        /// <summary>The textures that exist (for sub-assets and clean-up).</summary>
        public Object[] Objects()
        {
            var list = new System.Collections.Generic.List<Object>();
            if (angleTable != null) list.Add(angleTable);
            if (pcaBasis != null) list.Add(pcaBasis);
            if (pcaDecode != null) list.Add(pcaDecode);
            if (remap != null) list.Add(remap);
            if (sh != null) list.Add(sh);
            return list.ToArray();
        }

        /// <summary>Destroys the textures (AbtfObjects.Destroy: DestroyImmediate outside Play Mode).</summary>
        public void Destroy()
        {
            foreach (Object o in Objects())
                AbtfObjects.Destroy(o);
        }

        /// <summary>Makes the tables a file and its array plan need: the angle table (non-uniform grid), a
        /// PCA's basis and decode tables (read from the file here: small), a subset's remap.</summary>
        public static AbtfTables Create(AbtfFile file, AbtfAngleGrid grid, AbtfArrayPlan arrays, AbtfPlan plan,
                                        bool sceneObserverFalloff, string name)
        {
            var t = new AbtfTables
            {
                plan = plan,
                sceneObserverFalloff = sceneObserverFalloff,
                wangAtlas = file.TilingInfo().IsWang,
            };
            try
            {
                t.angleTable = AbtfMaterialSetup.AngleTable(grid, name);
                if (arrays.IsPca)
                {
                    t.pcaBasis = AbtfMaterialSetup.PcaBasis(file, arrays.Pca, name);
                    float[] scale, offset;
                    file.PcaDecode(out scale, out offset);
                    t.pcaDecode = AbtfMaterialSetup.PcaDecode(
                        AbtfPcaTables.DecodeTexels(scale, offset, arrays.Pca.coefficientSlices),
                        (int)arrays.Pca.coefficientSlices, name);
                }
                if (arrays.SourceLayers != null)
                {
                    if (plan == null)
                        throw new System.ArgumentException("a subset's arrays need the plan for the remap", "plan");
                    t.remap = AbtfMaterialSetup.RemapTable(AbtfPcaTables.RemapTexels(plan.Remap), name);
                }
            }
            catch
            {
                t.Destroy();
                throw;
            }
            return t;
        }
    }

    public static class AbtfMaterialSetup
    {
        /// <summary>The SubShader tag URP selects (URP's UniversalRenderPipelineAsset.renderPipelineShaderTag).</summary>
        public const string UniversalPipelineTag = "UniversalPipeline";

        /// <summary>The SubShader tag HDRP selects (HDRenderPipelineAsset.renderPipelineShaderTag =
        /// HDRenderPipeline.k_ShaderTagName, Runtime/RenderPipeline/HDRenderPipeline.cs:70 in HDRP 17.0.3).</summary>
        public const string HighDefinitionPipelineTag = "HDRenderPipeline";

        /// <summary>The active pipeline, by the SubShader tag it selects
        /// (RenderPipelineAsset.renderPipelineShaderTag, UnityCsReference
        /// Runtime/Export/RenderPipeline/RenderPipelineAsset.cs in 6000.0.78f1 and 2022.3.76f1): a pipeline
        /// asset alone does not mean URP — HDRP has one too. <paramref name="tag"/> is "" for Built-in.</summary>
        public static AbtfPipeline ActivePipeline(out string tag)
        {
            RenderPipelineAsset rp = GraphicsSettings.currentRenderPipeline;
            tag = rp != null ? (rp.renderPipelineShaderTag ?? "") : "";
            if (rp == null)
                return AbtfPipeline.BuiltIn;
            if (tag == UniversalPipelineTag)
                return AbtfPipeline.Universal;
            return tag == HighDefinitionPipelineTag ? AbtfPipeline.HighDefinition : AbtfPipeline.Unsupported;
        }

        /// <summary>The shader for the active render pipeline, from <paramref name="builtin"/> /
        /// <paramref name="urp"/> / <paramref name="hdrp"/> when given (serialized references: a player
        /// build includes only shaders something references, so <c>Shader.Find</c> alone finds nothing
        /// there unless the shader is in Always Included Shaders), else by name. Null on a pipeline no ABTF
        /// shader supports (a custom one): <see cref="PipelineProblem"/> says why.</summary>
        public static Shader DefaultShader(Shader builtin, Shader urp, Shader hdrp)
        {
            string tag;
            switch (ActivePipeline(out tag))
            {
                case AbtfPipeline.BuiltIn:
                    return builtin != null ? builtin : Shader.Find(AbtfShaderIds.BuiltinShader);
                case AbtfPipeline.Universal:
                    return urp != null ? urp : Shader.Find(AbtfShaderIds.UrpShader);
                case AbtfPipeline.HighDefinition:
                    return hdrp != null ? hdrp : Shader.Find(AbtfShaderIds.HdrpShader);
                default:
                    return null;
            }
        }

        /// <summary><see cref="DefaultShader(Shader, Shader, Shader)"/> without an HDRP reference (HDRP's
        /// shader then by name).</summary>
        public static Shader DefaultShader(Shader builtin, Shader urp)
        {
            return DefaultShader(builtin, urp, null);
        }

        /// <summary><see cref="DefaultShader(Shader, Shader)"/> by name (the Editor, or a player whose
        /// build includes the shaders).</summary>
        public static Shader DefaultShader()
        {
            return DefaultShader(null, null, null);
        }

        /// <summary>Why no ABTF shader draws under the active pipeline, or null when one does.</summary>
        public static string PipelineProblem()
        {
            string tag;
            if (ActivePipeline(out tag) != AbtfPipeline.Unsupported)
                return null;
            return "the active render pipeline selects SubShaders tagged \"" + tag + "\" (a custom " +
                   "pipeline); ABTF materials draw in the Built-in Render Pipeline, URP and HDRP only";
        }

        /// <summary>Why colours would be wrong in this project's colour space, or null in Linear: the shaders
        /// blend and light linear radiance, and in Gamma space Unity neither linearises sRGB textures nor
        /// writes sRGB, so every measured colour would be off (QualitySettings.activeColorSpace).</summary>
        public static string ColourSpaceProblem()
        {
            if (QualitySettings.activeColorSpace != ColorSpace.Gamma)
                return null;
            return "the project uses the Gamma colour space; ABTF materials are measured linear radiance and " +
                   "show wrong colours there: set Project Settings > Player > Other Settings > Color Space to Linear";
        }

        /// <summary>The angle table for a non-uniform grid (RFloat, row 0 θ, row 1 φ, point-sampled), or
        /// null for a uniform one.</summary>
        public static Texture2D AngleTable(AbtfAngleGrid grid, string name)
        {
            if (grid.IsUniform)
                return null;
            return PointTable(grid.TableWidth, 2, TextureFormat.RFloat, grid.TableTexels(), name + " angles");
        }

        /// <summary>A small float texture the shaders read with Load: point filtering, Clamp, no mips, linear,
        /// its CPU copy freed.</summary>
        private static Texture2D PointTable(int width, int height, TextureFormat format, float[] texels, string name)
        {
            var t = new Texture2D(width, height, format, false, true);
            t.name = name;
            t.filterMode = FilterMode.Point;
            t.wrapMode = TextureWrapMode.Clamp;
            t.SetPixelData(texels, 0);
            t.Apply(false, true);
            return t;
        }

        /// <summary>The widest 1-row table texture made (Vulkan's required maxImageDimension2D is 4096; every
        /// desktop GPU Unity supports takes 16384).</summary>
        public const int MaxTableWidth = 16384;

        /// <summary>A PCA's basis texture: basisSlices slices of basisWidth × basisHeight RGBA16F texels,
        /// linear filtering and CLAMP (φ wraps through the file's duplicated first column), no mips.</summary>
        public static Texture2DArray PcaBasis(AbtfFile file, AbtfPcaInfo p, string name)
        {
            byte[] basis = file.ReadPcaBasis();
            int w = (int)p.basisWidth, h = (int)p.basisHeight, slices = (int)p.basisSlices;
            var t = new Texture2DArray(w, h, slices, TextureFormat.RGBAHalf, 1, true, true);
            t.name = name + " PCA basis";
            t.wrapMode = TextureWrapMode.Clamp;
            t.filterMode = FilterMode.Bilinear;
            t.anisoLevel = 0;
            int sliceBytes = w * h * 8;
            for (int s = 0; s < slices; s++)
                t.SetPixelData(basis, 0, s, s * sliceBytes);
            t.Apply(false, true);
            return t;
        }

        /// <summary>The SH projection texture from AbtfFile.ShProject's bytes for the arrays' first mip:
        /// 7 RGBAHalf slices of plan.Width × plan.Height with the arrays' mip count (the smaller mips
        /// box-filtered by Unity: the projection is linear in the texels), linear, repeat.</summary>
        public static Texture2DArray ShTexture(byte[] bytes, AbtfArrayPlan plan, string name)
        {
            int slices = (int)AbtfNative.ShSlices;
            int sliceBytes = plan.Width * plan.Height * 8;
            if (bytes == null || bytes.Length < slices * sliceBytes)
                throw new System.ArgumentException(string.Format(
                    "an SH projection of {0} × {1} texels needs {2} bytes", plan.Width, plan.Height, slices * sliceBytes));
            var t = new Texture2DArray(plan.Width, plan.Height, slices, TextureFormat.RGBAHalf, plan.MipCount, true, true);
            t.name = name + " SH ambient";
            t.wrapMode = TextureWrapMode.Repeat;
            t.filterMode = plan.MipCount > 1 ? FilterMode.Trilinear : FilterMode.Bilinear;
            t.anisoLevel = 0;
            for (int s = 0; s < slices; s++)
                t.SetPixelData(bytes, 0, s, s * sliceBytes);
            t.Apply(plan.MipCount > 1, true);
            return t;
        }

        /// <summary>Binds an SH projection made after Configure (the runtime loader's) and turns the
        /// keyword on when the options want environment light.</summary>
        public static void BindSh(Material m, Texture2DArray sh, AbtfShadingOptions options)
        {
            m.SetTexture(AbtfShaderIds.Sh, sh);
            SetKeyword(m, AbtfShaderIds.KeywordShAmbient, AbtfShaderIds.ToggleShAmbient, sh != null && options.ambient);
        }

        /// <summary>A PCA's decode tables (AbtfPcaTables.DecodeTexels): RGBA float, width × 2, read with Load.</summary>
        public static Texture2D PcaDecode(float[] texels, int width, string name)
        {
            return PointTable(width, 2, TextureFormat.RGBAFloat, texels, name + " PCA decode");
        }

        /// <summary>A scene subset's remap table (AbtfPcaTables.RemapTexels): RFloat, one row, read with Load.</summary>
        public static Texture2D RemapTable(float[] texels, string name)
        {
            if (texels.Length > MaxTableWidth)
                throw new AbtfException(AbtfStatus.Limit, string.Format(
                    "a remap table of {0} slices is wider than the {1} texels a texture may be", texels.Length, MaxTableWidth));
            return PointTable(texels.Length, 1, TextureFormat.RFloat, texels, name + " remap");
        }

        /// <summary>Binds the arrays and the tables (angle table, PCA basis and decode table, a scene
        /// subset's remap) and sets every ABTF property and keyword of <paramref name="m"/>.</summary>
        public static void Configure(Material m, AbtfInfo info, AbtfAngleGrid grid, AbtfArrayPlan plan,
                                     Texture2DArray[] arrays, AbtfTables tables, AbtfShadingOptions options)
        {
            if (tables == null)
                tables = new AbtfTables();
            Texture2D angleTable = tables.angleTable;
            for (int a = 0; a < AbtfShaderIds.MaxArrays; a++)
                m.SetTexture(AbtfShaderIds.Layers[a], arrays[Mathf.Min(a, arrays.Length - 1)]);
            m.SetVector(AbtfShaderIds.Grid, new Vector4(grid.ThetaCount, grid.PhiCount, grid.PoleLayer, plan.LayersPerArray));
            float ts, td, ps, pd;
            grid.ThetaStartStep(out ts, out td);
            grid.PhiStartStep(out ps, out pd);
            m.SetVector(AbtfShaderIds.Angles, new Vector4(ts, td, ps, pd));
            bool table = angleTable != null;
            if (table)
                m.SetTexture(AbtfShaderIds.AngleTable, angleTable);
            // A PCA: k > 0 switches the shaders' uniform branch to the reconstruction (AbtfLighting.hlsl).
            float[] pca = plan.IsPca ? AbtfPcaTables.Params(plan.Pca) : new float[4];
            m.SetVector(AbtfShaderIds.Pca, new Vector4(pca[0], pca[1], pca[2], pca[3]));
            if (plan.IsPca)
            {
                m.SetTexture(AbtfShaderIds.PcaBasis, tables.pcaBasis);
                m.SetTexture(AbtfShaderIds.PcaDecode, tables.pcaDecode);
            }
            bool remap = tables.remap != null;
            if (remap)
                m.SetTexture(AbtfShaderIds.Remap, tables.remap);
            AbtfKeyword planned = tables.plan != null ? tables.plan.Keywords : AbtfKeyword.None;
            float strength = options.overrideFalloff ? options.falloffStrength : info.falloffStrength;
            // A scene plan without the observer fall-off loaded nothing for it: the keyword follows the scene.
            if (tables.plan != null && !tables.sceneObserverFalloff)
                strength = 0f;
            float exponent = options.overrideFalloff ? options.falloffExponent : info.falloffExponent;
            m.SetVector(AbtfShaderIds.Falloff, new Vector4(strength, exponent, 0f, 0f));
            float exposure = options.exposure > 0f ? options.exposure : 1f;
            m.SetVector(AbtfShaderIds.TextureParams, new Vector4(plan.Width, plan.Height, plan.MipCount - 1, exposure));

            // One of the three interpolation keywords (a multi_compile set: exactly one is on).
            SetKeyword(m, AbtfShaderIds.KeywordNearest, AbtfShaderIds.ToggleNearest,
                       options.interpolation == AbtfInterpolation.Nearest);
            SetKeyword(m, AbtfKeywords.Bilinear, options.interpolation == AbtfInterpolation.Bilinear);
            SetKeyword(m, AbtfKeywords.CatmullRom, options.interpolation == AbtfInterpolation.CatmullRom);
            // Isotropic when the file has one azimuth, or the scene plan loaded only the first.
            SetKeyword(m, AbtfShaderIds.KeywordIsotropic, AbtfShaderIds.ToggleIsotropic,
                       !grid.IsAnisotropic || (planned & AbtfKeyword.Isotropic) != 0);
            SetKeyword(m, AbtfShaderIds.KeywordFalloff, AbtfShaderIds.ToggleFalloff, strength > 0f);
            SetKeyword(m, AbtfShaderIds.KeywordAdditionalLights, AbtfShaderIds.ToggleAdditionalLights, options.additionalLights);
            SetKeyword(m, AbtfShaderIds.KeywordAngleTable, AbtfShaderIds.ToggleAngleTable, table);
            SetKeyword(m, AbtfShaderIds.KeywordSplitArrays, AbtfShaderIds.ToggleSplitArrays, arrays.Length > 1);
            SetKeyword(m, AbtfShaderIds.KeywordLayerRemap, remap);
            // Tiling (one multi_compile set): a Wang atlas is always laid out as one; hex tiling is the
            // options' choice for a repeating material.
            SetKeyword(m, AbtfShaderIds.KeywordTilingWang, tables.wangAtlas);
            SetKeyword(m, AbtfShaderIds.KeywordTilingHex, AbtfShaderIds.ToggleTilingHex,
                       !tables.wangAtlas && options.stochasticTiling);
            m.SetFloat(AbtfShaderIds.TilingSeed, Mathf.Clamp(options.tilingSeed, 0, 1 << 24));
            BindSh(m, tables.sh, options);
            // Built-in: without additional lights the ForwardAdd pass is not drawn at all.
            m.SetShaderPassEnabled(AbtfShaderIds.ForwardAddPass, options.additionalLights);
        }

        /// <summary>Turns a keyword without an inspector toggle on or off.</summary>
        public static void SetKeyword(Material m, string keyword, bool on)
        {
            if (on)
                m.EnableKeyword(keyword);
            else
                m.DisableKeyword(keyword);
        }

        /// <summary>Turns a keyword and its inspector toggle on or off together.</summary>
        public static void SetKeyword(Material m, string keyword, int toggle, bool on)
        {
            m.SetFloat(toggle, on ? 1f : 0f);
            if (on)
                m.EnableKeyword(keyword);
            else
                m.DisableKeyword(keyword);
        }
    }
}
