// The .abtf ScriptedImporter: reads the file through the native library and produces the texture
// array(s), the angle table (non-uniform grids), an info sub-asset and a Material using the ABTF shader.

using System;
using Abtf.Interop;
using UnityEditor;
using UnityEditor.AssetImporters;
using UnityEngine;
using Object = UnityEngine.Object;

namespace Abtf.Editor
{
    /// <summary>The texture format of the imported arrays.</summary>
    public enum AbtfImportFormat
    {
        /// <summary>The file's texels as they are (RGBA8 sRGB/linear, RGBA16F, or a BC7 / BC6H file's own
        /// blocks when mip 0 is a multiple of 4 texels).</summary>
        FileFormat = 0,
        /// <summary>RGBA32: 4 bytes a texel (RGBA16F files are sRGB-encoded and clipped to [0, 1]).</summary>
        Rgba8 = 1,
        /// <summary>RGBAHalf: 8 bytes a texel, linear, values above 1 kept.</summary>
        Rgba16F = 2,
        /// <summary>BC7 (sRGB or linear): 1 byte a texel; a BC7 file's blocks as they are, other files through
        /// Unity's texture compressor; LDR only.</summary>
        Bc7 = 3,
        /// <summary>BC6H (unsigned half float): 1 byte a texel, keeps HDR values; a BC6H file's blocks as
        /// they are, other files through Unity's compressor.</summary>
        Bc6h = 4,
    }

    // Version 2: PCA materials, scene subsets and the accuracy figures (new sub-assets: re-import).
    // Version 3: the tiling keywords (ABTF_TILING_WANG from the file, ABTF_TILING_HEX) and seed.
    // Version 4: the info's GPU memory in the format the arrays end in (Unity's BC7 / BC6H compression), and
    // whether Unity compressed them.
    // Version 5: the analytic fit beside the measured material (a Lit material, its maps and error).
    [ScriptedImporter(5, "abtf")]
    public sealed class AbtfImporter : ScriptedImporter
    {
        [Tooltip("Largest width/height of the textures; 0 = the file's. Needs a file with mips (abtf assemble --mips).")]
        public int maxResolution;

        [Tooltip("Blend of the measured images per light.")]
        public AbtfInterpolation interpolation = AbtfInterpolation.Bilinear;

        [Tooltip("Texel format of the texture arrays.")]
        public AbtfImportFormat textureFormat = AbtfImportFormat.FileFormat;

        [Tooltip("Replace the file's observer fall-off.")]
        public bool overrideFalloff;

        [Range(0f, 1f)] public float falloffStrength;

        [Min(0f)] public float falloffExponent = 1f;

        [Tooltip("Shade additional lights (URP additional lights; the Built-in ForwardAdd pass).")]
        public bool additionalLights = true;

        [Tooltip("Linear multiplier of the measured values.")]
        [Min(0f)] public float exposure = 1f;

        [Tooltip("Shader to use; empty = ABTF/URP Lit under URP, ABTF/HDRP Lit under HDRP, else ABTF/Built-in Lit.")]
        public Shader shader;

        [Tooltip("Environment light: project the material onto spherical harmonics at import (as long as " +
                 "reading it again) so the sky's ambient probe and light probes light it (ABTF_SH_AMBIENT; 7 " +
                 "half-float slices of GPU memory, 7 samples per pixel).")]
        public bool ambientLight = true;

        [Tooltip("Stochastic hex tiling of a repeating material (ABTF_TILING_HEX; three samples per light): no " +
                 "grid of repeats on a large surface. A Wang tile atlas (abtf tile --method wang) is laid out " +
                 "without repeats on its own (ABTF_TILING_WANG, set from the file) and ignores this.")]
        public bool stochasticTiling;

        [Tooltip("The seed of the Wang layout or of the hex offsets.")]
        [Min(0)] public int tilingSeed;

        [Tooltip("Import only the layers these lights can read (a key light, an orbit, the hemisphere): less " +
                 "GPU memory; a light outside them reads layers that are not there.")]
        public AbtfSceneSetup scene = AbtfSceneSetup.Default;

        [Tooltip("Measure at import what the representation and the interpolation cost on this material " +
                 "(shown in the inspector; 512 evaluations per direction through the library).")]
        public bool measureAccuracy = true;

        [Tooltip("Optional: the raw .abtf this file was converted from (e.g. the source of a PCA), as a project " +
                 "path (Assets/…) or an absolute path: the representation's error is measured against it.")]
        public string referenceRawPath = "";

        [Tooltip("Fit an analytic material beside the measured one (abtf fit's model, through the library): a " +
                 "URP Lit / HDRP Lit / Standard (Specular setup) material for a far level of detail (GameObject > " +
                 "ABTF > Add Fit LOD) and for what the ABTF shader cannot draw (HDRP path tracing, lightmap " +
                 "baking: Tools > ABTF > Use Fit Materials). Takes about 2.8 µs of CPU per texel and direction.")]
        public bool fitFallback = true;

        [Tooltip("The analytic model: Lambert, GGX, or anisotropic GGX (the glTF keeps the anisotropy; Unity's " +
                 "Lit shaders draw it isotropic). A one-rotation file is fitted isotropic.")]
        public AbtfFitModel fitModel = AbtfFitModel.GgxAniso;

        [Tooltip("The fit's maps at most this many texels on their longer side (the arrays' first mip, box-" +
                 "filtered); 0 = that mip's size.")]
        [Min(0)] public int fitResolution = 256;

        public override void OnImportAsset(AssetImportContext ctx)
        {
            AbtfFile file;
            // The import's result depends on the active pipeline (which shader) when no shader is chosen:
            // re-import when it changes (AbtfPipelineDependency registers the value).
            ctx.DependsOnCustomDependency(AbtfPipelineDependency.Name);
            string problem = AbtfMaterialSetup.ColourSpaceProblem();
            if (problem != null)
                ctx.LogImportWarning(problem);
            try
            {
                // The full path: an asset inside a package ("Packages/com.x/…") lives outside the project
                // folder; Unity resolves package paths in Path.GetFullPath (Unity Manual, "Accessing
                // package assets").
                file = AbtfFile.Open(System.IO.Path.GetFullPath(ctx.assetPath));
            }
            catch (AbtfException e)
            {
                ctx.LogImportError(e.Message);
                return;
            }
            catch (DllNotFoundException e)
            {
                ctx.LogImportError("the ABTF native plugin is not available on this Editor platform: " + e.Message);
                return;
            }
            using (file)
            {
                try
                {
                    Import(ctx, file);
                }
                catch (AbtfException e)
                {
                    ctx.LogImportError(e.Message);
                }
            }
        }

        private void Import(AssetImportContext ctx, AbtfFile file)
        {
            AbtfInfo info = file.Info();
            float[] theta, phi;
            file.Angles(out theta, out phi);
            var grid = new AbtfAngleGrid(theta, phi);
            string name = System.IO.Path.GetFileNameWithoutExtension(ctx.assetPath);

            AbtfTexelTarget target = AbtfTexelTarget.FileFormat;
            TextureFormat compressed = TextureFormat.RGBA32;
            switch (textureFormat)
            {
                case AbtfImportFormat.Rgba8: target = AbtfTexelTarget.Rgba8; break;
                case AbtfImportFormat.Rgba16F: target = AbtfTexelTarget.Rgba16F; break;
                case AbtfImportFormat.Bc7: target = AbtfTexelTarget.Rgba8; compressed = TextureFormat.BC7; break;
                case AbtfImportFormat.Bc6h: target = AbtfTexelTarget.Rgba16F; compressed = TextureFormat.BC6H; break;
            }
            // A file that already holds the asked blocks (abtf convert --representation bc7|bc7-srgb|bc6h)
            // is imported as it is: the file's blocks go straight into the arrays, no recompression.
            var stored = (AbtfTexelFormat)info.texelFormat;
            bool fileBc7 = stored == AbtfTexelFormat.Bc7Linear || stored == AbtfTexelFormat.Bc7Srgb;
            if ((textureFormat == AbtfImportFormat.Bc7 && fileBc7)
                || (textureFormat == AbtfImportFormat.Bc6h && stored == AbtfTexelFormat.Bc6h))
            {
                target = AbtfTexelTarget.FileFormat;
                compressed = TextureFormat.RGBA32;
            }
            // A fixed slice cap, not this Editor's GPU limit: the import must give the same asset on every
            // machine and draw on every device a player runs on.
            AbtfPlan scenePlan;
            AbtfArrayPlan plan = AbtfLoader.PlanArrays(file, info, scene, interpolation, null, null, maxResolution,
                                                       AbtfTextureArrays.PortableSliceCap, target, out scenePlan);
            if (plan.IsPca && textureFormat != AbtfImportFormat.FileFormat)
                ctx.LogImportWarning(name + ": a PCA's coefficient slices keep their stored format (" +
                                     plan.FileFormat + "); the texture format setting applies to raw layers only");
            if (plan.IsPca && interpolation == AbtfInterpolation.CatmullRom)
                ctx.LogImportWarning(name + ": PCA materials are drawn bilinear (abtf_pca.hlsl has no 16-tap basis path)");
            if (maxResolution > 0 && Math.Max(plan.Width, plan.Height) > maxResolution)
                ctx.LogImportWarning(string.Format(
                    "{0}: max resolution {1} needs mips, and the file has {2} (re-assemble with `abtf assemble --mips`)",
                    name, maxResolution, info.mipCount));
            if (AbtfTexelFormats.IsBlock(stored) && !plan.Blocks && target == AbtfTexelTarget.FileFormat)
                ctx.LogImportWarning(string.Format(
                    "{0}: {1} × {2} is not a multiple of 4 texels; the file's {3} blocks are imported decoded ({4})",
                    name, plan.Width, plan.Height, stored, plan.Format));
            bool compress = compressed != TextureFormat.RGBA32 && !plan.IsPca;
            if (compress && (plan.Width % 4 != 0 || plan.Height % 4 != 0))
            {
                ctx.LogImportWarning(string.Format("{0}: {1} × {2} is not a multiple of 4 texels; BC compression skipped",
                                                   name, plan.Width, plan.Height));
                compress = false;
            }

            Texture2DArray[] arrays = AbtfTextureArrays.Create(plan, name);
            byte[] scratch = null, converted = null;
            try
            {
                for (int layer = 0; layer < plan.LayerCount; layer++)
                {
                    if (layer % 16 == 0)
                        EditorUtility.DisplayProgressBar("Importing " + name, "layer " + layer + " of " + plan.LayerCount,
                                                         (float)layer / plan.LayerCount);
                    AbtfTextureArrays.FillLayer(file, plan, arrays, layer, ref scratch, ref converted);
                    int a, slice;
                    plan.Locate(layer, out a, out slice);
                    // An array is uploaded as soon as its last slice is filled (its CPU copy freed), not all
                    // at once at the end; BC compression reads the CPU copies, so it applies afterwards.
                    if (!compress && slice == plan.SlicesOf(a) - 1)
                        arrays[a].Apply(false, true);
                }
                if (compress)
                {
                    arrays = Compress(arrays, plan, compressed);
                    AbtfTextureArrays.Apply(arrays, true);
                }
            }
            catch
            {
                foreach (Texture2DArray t in arrays)
                    if (t != null) Object.DestroyImmediate(t);
                throw;
            }
            finally
            {
                // Every path clears the bar: an exception must not leave the Editor behind a progress bar.
                EditorUtility.ClearProgressBar();
            }

            AbtfTables tables = null;
            try
            {
                tables = AbtfTables.Create(file, grid, plan, scenePlan, scene.observerFalloff, name);
                if (ambientLight)
                {
                    try
                    {
                        EditorUtility.DisplayProgressBar("Importing " + name, "environment light (SH projection)", 1f);
                        tables.sh = AbtfMaterialSetup.ShTexture(file.ShProject(plan.FirstFileMip), plan, name);
                    }
                    finally
                    {
                        EditorUtility.ClearProgressBar();
                    }
                }
            }
            catch
            {
                foreach (Texture2DArray t in arrays)
                    Object.DestroyImmediate(t);
                if (tables != null)
                    tables.Destroy();
                throw;
            }
            var options = new AbtfShadingOptions
            {
                interpolation = interpolation,
                overrideFalloff = overrideFalloff,
                falloffStrength = falloffStrength,
                falloffExponent = falloffExponent,
                additionalLights = additionalLights,
                exposure = exposure,
                ambient = ambientLight,
                stochasticTiling = stochasticTiling,
                tilingSeed = tilingSeed,
            };
            Shader s = shader != null ? shader : AbtfMaterialSetup.DefaultShader();
            if (s == null)
            {
                string why = AbtfMaterialSetup.PipelineProblem();
                ctx.LogImportError(why != null ? why
                                   : "no ABTF shader found (ABTF/Built-in Lit, ABTF/URP Lit, ABTF/HDRP Lit): is the package complete?");
                foreach (Texture2DArray t in arrays)
                    Object.DestroyImmediate(t);
                tables.Destroy();
                return;
            }
            var material = new Material(s) { name = name };
            AbtfMaterialSetup.Configure(material, info, grid, plan, arrays, tables, options);
            AbtfMaterialInfo mi = AbtfLoader.MakeInfo(file, info, grid, plan);
            mi.planKeywords = scenePlan != null ? scenePlan.KeywordNames() : new string[0];
            if (compress)
            {
                // The arrays are Unity's BC7 / BC6H now, not the plan's RGBA32 / RGBAHalf (4 and 8 times larger).
                mi.arrayBytes = plan.Bytes(compressed);
                mi.arrayFormat = compressed.ToString();
                mi.compressedByUnity = true;
            }
            if (measureAccuracy)
            {
                Measure(ctx, file, grid, plan, mi, name);
                if (compress)
                    mi.accuracyNote += " Not included: the error of Unity's " + compressed + " compression at import.";
            }

            AbtfFitResult fit = fitFallback ? Fit(ctx, file, plan, mi, name) : null;

            for (int a = 0; a < arrays.Length; a++)
                ctx.AddObjectToAsset("layers" + a, arrays[a]);
            if (tables.angleTable != null)
                ctx.AddObjectToAsset("angles", tables.angleTable);
            if (tables.pcaBasis != null)
                ctx.AddObjectToAsset("pca basis", tables.pcaBasis);
            if (tables.pcaDecode != null)
                ctx.AddObjectToAsset("pca decode", tables.pcaDecode);
            if (tables.remap != null)
                ctx.AddObjectToAsset("remap", tables.remap);
            if (tables.sh != null)
                ctx.AddObjectToAsset("sh ambient", tables.sh);
            if (fit != null)
            {
                for (int i = 0; i < fit.textures.Length; i++)
                    ctx.AddObjectToAsset("fit " + fit.maps[i], fit.textures[i]);
                ctx.AddObjectToAsset("fit material", fit.material);
            }
            ctx.AddObjectToAsset("info", mi);
            ctx.AddObjectToAsset("material", material);
            ctx.SetMainObject(material);
        }

        /// <summary>The analytic fit (AbtfFitJob, on the library's thread; the bar shows it and can cancel it)
        /// as the pipeline's Lit material, its figures in the info. A fit that cannot be made is a warning: the
        /// measured material imports all the same.</summary>
        private AbtfFitResult Fit(AssetImportContext ctx, AbtfFile file, AbtfArrayPlan plan, AbtfMaterialInfo mi,
                                  string name)
        {
            string tag;
            AbtfPipeline pipeline = AbtfMaterialSetup.ActivePipeline(out tag);
            AbtfLitTarget target = AbtfFitMaterial.TargetFor(pipeline, fitModel);
            if (target == null)
            {
                ctx.LogImportWarning(name + ": no fit material: the active render pipeline has no Lit shader this " +
                                     "package knows (Built-in, URP and HDRP only)");
                return null;
            }
            Shader lit = Shader.Find(target.shader);
            if (lit == null)
            {
                ctx.LogImportWarning(name + ": no fit material: the shader \"" + target.shader + "\" is not there");
                return null;
            }
            try
            {
                using (AbtfFitJob job = AbtfFitJob.Begin(file, fitModel, plan.FirstFileMip, fitResolution))
                {
                    try
                    {
                        // Polled for the bar only: the result is the job's, however long the wait.
                        AbtfFitProgress p;
                        while ((p = job.Progress()).finished == 0)
                        {
                            if (EditorUtility.DisplayCancelableProgressBar("Fitting " + name,
                                    string.Format("{0} of {1} texels", p.texelsFitted, p.texelCount), p.Fraction))
                                job.Cancel();
                            System.Threading.Thread.Sleep(50);
                        }
                        job.Wait();
                    }
                    finally
                    {
                        EditorUtility.ClearProgressBar();
                    }
                    AbtfFitResult fit = AbtfFitMaterial.Create(job, pipeline, lit, name);
                    AbtfFitInfo info = fit.info;
                    mi.fitMaterial = fit.material;
                    mi.fitModel = info.model.ToString();
                    mi.fitSize = new Vector2Int((int)info.width, (int)info.height);
                    mi.fitPsnrDb = (float)info.psnrDb;
                    mi.fitRmsP95 = (float)info.rmsP95;
                    mi.fitOutlierFraction = (float)info.outlierFraction;
                    bool anisotropicThere = fit.target == AbtfLitTargets.HighDefinitionAnisotropic;
                    mi.fitNote = string.Format("{0} fitted at {1} × {2} texels over {3} measured directions, drawn " +
                                               "with {4}{5}.", info.model, info.width, info.height, info.directions,
                                               fit.target.shader, info.model == AbtfFitModel.GgxAniso
                                                   ? (anisotropicThere
                                                      ? " (its Anisotropy type: a metallic workflow, the lobe exact)"
                                                      : " (isotropic there: it has no anisotropic lobe)")
                                                   : "");
                    if (info.modelChanged != 0)
                        mi.fitNote += " The file's azimuths cannot show anisotropy (one rotation, or rotations a half turn " +
                                      "apart), so the fit is isotropic.";
                    return fit;
                }
            }
            catch (AbtfException e)
            {
                ctx.LogImportWarning(name + ": no fit material: " + e.Message);
                mi.fitNote = "not fitted: " + e.Message;
                return null;
            }
        }

        /// <summary>The inspector's accuracy figures (AbtfAccuracy, through the library's CPU reference): the
        /// chosen interpolation against Catmull-Rom half-way between measured directions, and, with a
        /// reference raw file, this file against it at every measured direction. Errors are warnings: a
        /// figure that cannot be measured does not fail the import.</summary>
        private void Measure(AssetImportContext ctx, AbtfFile file, AbtfAngleGrid grid, AbtfArrayPlan plan,
                             AbtfMaterialInfo mi, string name)
        {
            // What the shaders draw: a PCA with Catmull-Rom is drawn bilinear.
            AbtfInterpolation drawn = plan.IsPca && interpolation == AbtfInterpolation.CatmullRom
                ? AbtfInterpolation.Bilinear : interpolation;
            var note = new System.Text.StringBuilder();
            try
            {
                EditorUtility.DisplayProgressBar("Measuring " + name, "interpolation", 0f);
                float[][] mid = AbtfAccuracy.MidDirections(grid);
                if (drawn == AbtfInterpolation.CatmullRom)
                {
                    mi.interpolationPsnrDb = float.PositiveInfinity;
                }
                else
                {
                    AbtfAccuracyResult r = AbtfAccuracy.Compare(file, drawn, file, AbtfInterpolation.CatmullRom, mid,
                        f => EditorUtility.DisplayProgressBar("Measuring " + name, "interpolation", f * 0.5f));
                    mi.interpolationPsnrDb = (float)r.psnrDb;
                }
                note.AppendFormat("interpolation: {0} against Catmull-Rom at {1} directions half-way between the " +
                                  "measured ones. ", drawn, mid.Length);
                if (!string.IsNullOrEmpty(referenceRawPath))
                {
                    string path = referenceRawPath;
                    if (path.StartsWith("Assets/", StringComparison.Ordinal)
                        || path.StartsWith("Packages/", StringComparison.Ordinal))
                        ctx.DependsOnSourceAsset(path);
                    using (AbtfFile reference = AbtfFile.Open(System.IO.Path.GetFullPath(path)))
                    {
                        if (reference.IsPca)
                            throw new AbtfException(AbtfStatus.InvalidArgument,
                                "the reference " + path + " is a PCA; the reference must be raw layers");
                        float[] rt, rp;
                        reference.Angles(out rt, out rp);
                        if (!SameAngles(rt, grid.ThetaDeg) || !SameAngles(rp, grid.PhiDeg))
                            throw new AbtfException(AbtfStatus.InvalidArgument,
                                "the reference " + path + " was measured on another angle grid");
                        float[][] nodes = AbtfAccuracy.NodeDirections(grid);
                        AbtfAccuracyResult r = AbtfAccuracy.Compare(file, drawn, reference, drawn, nodes,
                            f => EditorUtility.DisplayProgressBar("Measuring " + name, "against " + path, 0.5f + f * 0.5f));
                        mi.representationPsnrDb = (float)r.psnrDb;
                        mi.representationWorstPsnrDb = (float)r.worstPsnrDb;
                        note.AppendFormat("representation: against {0} at all {1} measured directions.", path, nodes.Length);
                    }
                }
            }
            catch (AbtfException e)
            {
                ctx.LogImportWarning(name + ": accuracy not measured: " + e.Message);
                note.Append("not measured: " + e.Message);
            }
            finally
            {
                EditorUtility.ClearProgressBar();
            }
            mi.accuracyNote = note.ToString();
        }

        private static bool SameAngles(float[] a, float[] b)
        {
            if (a.Length != b.Length)
                return false;
            for (int i = 0; i < a.Length; i++)
                if (Math.Abs(a[i] - b[i]) > AbtfAngleGrid.UniformTolerance)
                    return false;
            return true;
        }

        /// <summary>BC7/BC6H arrays through Unity's compressor, one (slice, mip) at a time via a Texture2D.</summary>
        private static Texture2DArray[] Compress(Texture2DArray[] arrays, AbtfArrayPlan plan, TextureFormat format)
        {
            var output = new Texture2DArray[arrays.Length];
            for (int a = 0; a < arrays.Length; a++)
            {
                int slices = plan.SlicesOf(a);
                var c = new Texture2DArray(plan.Width, plan.Height, slices, format, plan.MipCount, plan.Linear);
                c.name = arrays[a].name;
                c.wrapMode = arrays[a].wrapMode;
                c.filterMode = arrays[a].filterMode;
                for (int slice = 0; slice < slices; slice++)
                {
                    // Cleared by Import's finally.
                    EditorUtility.DisplayProgressBar("Compressing " + c.name, format + " slice " + slice,
                                                     (float)slice / slices);
                    for (int mip = 0; mip < plan.MipCount; mip++)
                    {
                        int w = Math.Max(1, plan.Width >> mip), h = Math.Max(1, plan.Height >> mip);
                        var t = new Texture2D(w, h, plan.Format, false, plan.Linear);
                        t.SetPixelData(arrays[a].GetPixelData<byte>(mip, slice), 0);
                        EditorUtility.CompressTexture(t, format, TextureCompressionQuality.Normal);
                        c.SetPixelData(t.GetPixelData<byte>(0), mip, slice);
                        Object.DestroyImmediate(t);
                    }
                }
                Object.DestroyImmediate(arrays[a]);
                output[a] = c;
            }
            return output;
        }
    }
}
