// The package's code that needs Unity's types but none of Unity's behaviour, run under mono against the
// assemblies `cargo xtask unity-check` compiles from the package and the declaration-only stand-in
// (tests/unity-api-standin; xtask/src/unity/csharp.rs): the array plans, which upload path can fill them,
// their GPU memory, the import inspector's text; and two Editor hooks whose Unity calls the stand-in makes
// observable (EditorApplication.delayCall drained as the Editor's next update does, AssetDatabase's
// RegisterCustomDependency / Refresh recorded, the default render pipeline settable, a destroyed object
// equal to null, components found on their GameObject). Other code that reaches a stand-in member does
// not belong here: the rest of the stand-in's bodies return defaults, so such a check would check nothing.
// Prints one line per failed check and "N passed, M failed" last; exits 1 if any check failed.

using System;
using System.Reflection;
using System.Runtime.CompilerServices;
using Abtf;
using Abtf.Editor;
using Abtf.Interop;
using UnityEditor;
using UnityEngine;
using UnityEngine.Rendering;

static class RuntimeLogicTest
{
    static int passed;
    static int failed;

    static void Check(bool ok, string what)
    {
        if (ok)
        {
            passed++;
        }
        else
        {
            failed++;
            Console.WriteLine("FAILED: " + what);
        }
    }

    static AbtfArrayPlan Plan(AbtfTexelFormat stored, uint size, AbtfTexelTarget target, int maxResolution = 0)
    {
        var info = new AbtfInfo { width = size, height = size, layerCount = 10, mipCount = 3, texelFormat = (uint)stored };
        return AbtfArrayPlan.For(info, maxResolution, 256, target);
    }

    static int Main()
    {
        try
        {
            CheckGpuPath();
            CheckMemory();
            CheckInspector();
            CheckSurfaceValidate();
            CheckPipelineDependency();
            CheckPipelineShaders();
            CheckFitFallback();
        }
        catch (Exception e)
        {
            Check(false, "unexpected exception: " + e);
        }
        Console.WriteLine(passed + " passed, " + failed + " failed");
        return failed == 0 ? 0 : 1;
    }

    /// <summary>The Vulkan upload copies a block file's blocks where the device samples BC and mip 0 is whole
    /// blocks, else decoded texels (native/ffi/src/vulkan/upload.rs, external_uploads_blocks): the loader takes
    /// the GPU path only for arrays that hold what it copies.</summary>
    static void CheckGpuPath()
    {
        AbtfArrayPlan p = Plan(AbtfTexelFormat.Bc7Srgb, 64, AbtfTexelTarget.Rgba8);
        Check(p.Format == TextureFormat.RGBA32 && !p.Blocks && !p.Converts, "BC7 as RGBA8: decoded into RGBA32, no conversion");
        Check(!p.GpuUploadFills(true), "BC7 as RGBA8 where the device samples BC: the plugin copies blocks, so the CPU path");
        Check(p.GpuUploadFills(false), "BC7 as RGBA8 where it does not: the plugin decodes into the RGBA32 arrays");
        p = Plan(AbtfTexelFormat.Bc6h, 64, AbtfTexelTarget.Rgba16F);
        Check(p.Format == TextureFormat.RGBAHalf && !p.Blocks && !p.Converts, "BC6H as RGBA16F: decoded into RGBAHalf");
        Check(!p.GpuUploadFills(true) && p.GpuUploadFills(false), "BC6H as RGBA16F: the GPU path only where the plugin decodes");
        p = Plan(AbtfTexelFormat.Bc7Linear, 64, AbtfTexelTarget.FileFormat);
        Check(p.Format == TextureFormat.BC7 && p.Blocks, "BC7 as the file's format: BC7 arrays");
        Check(p.GpuUploadFills(true) && !p.GpuUploadFills(false), "BC7 arrays: the GPU path only where the plugin copies blocks");
        p = Plan(AbtfTexelFormat.Bc7Srgb, 62, AbtfTexelTarget.FileFormat);
        Check(p.Format == TextureFormat.RGBA32 && !p.Blocks, "62 × 62 BC7: decoded (not whole blocks)");
        Check(p.GpuUploadFills(true) && p.GpuUploadFills(false), "62 × 62 BC7: the plugin decodes it too, on any device");
        Check(!Plan(AbtfTexelFormat.Bc6h, 64, AbtfTexelTarget.Rgba8).GpuUploadFills(false), "BC6H as RGBA8 converts: the CPU path");
        p = Plan(AbtfTexelFormat.Rgba8Srgb, 64, AbtfTexelTarget.FileFormat);
        Check(p.GpuUploadFills(true) && p.GpuUploadFills(false), "an RGBA8 file as it is: the GPU path");
        Check(Plan(AbtfTexelFormat.Rgba8Srgb, 64, AbtfTexelTarget.Rgba8).GpuUploadFills(true), "an RGBA8 file as RGBA8: the GPU path");
        Check(!Plan(AbtfTexelFormat.Rgba8Srgb, 64, AbtfTexelTarget.Rgba16F).GpuUploadFills(true), "an RGBA8 file as RGBA16F converts: the CPU path");
        Check(!Plan(AbtfTexelFormat.Rgba16Float, 64, AbtfTexelTarget.FileFormat, 32).GpuUploadFills(true),
              "a dropped mip (max resolution): the CPU path (the plugin copies from mip 0)");
    }

    /// <summary>GPU memory in the format the arrays end in: the importer compresses RGBA32 to BC7 (4 × less)
    /// and RGBAHalf to BC6H (8 × less).</summary>
    static void CheckMemory()
    {
        AbtfArrayPlan p = Plan(AbtfTexelFormat.Rgba8Srgb, 64, AbtfTexelTarget.FileFormat);
        long texels = (64 * 64 + 32 * 32 + 16 * 16) * 10;
        Check(p.Bytes() == texels * 4 && p.Bytes(TextureFormat.RGBA32) == p.Bytes(), "RGBA32: 4 bytes a texel, every mip and layer");
        Check(p.Bytes(TextureFormat.BC7) == texels, "BC7: 16 bytes a 4 × 4 block, a quarter of RGBA32, got " + p.Bytes(TextureFormat.BC7));
        p = Plan(AbtfTexelFormat.Rgba16Float, 64, AbtfTexelTarget.FileFormat);
        Check(p.Bytes() == texels * 8 && p.Bytes(TextureFormat.BC6H) == texels, "BC6H: an eighth of RGBAHalf");
        Check(Plan(AbtfTexelFormat.Bc7Srgb, 64, AbtfTexelTarget.FileFormat).Bytes() == texels, "BC7 arrays from the file's blocks");
        var tiny = new AbtfInfo { width = 4, height = 4, layerCount = 1, mipCount = 3, texelFormat = (uint)AbtfTexelFormat.Rgba8Srgb };
        Check(AbtfArrayPlan.For(tiny, 0, 256, AbtfTexelTarget.FileFormat).Bytes(TextureFormat.BC7) == 3 * 16,
              "a 2 × 2 and a 1 × 1 mip take a whole block each");
        bool refused = false;
        try { p.Bytes(TextureFormat.RFloat); }
        catch (ArgumentException) { refused = true; }
        Check(refused, "no texture array is RFloat: refused");
    }

    /// <summary>The import inspector's cost text says which format the memory is of, and that a figure
    /// measured on the file's texels leaves out Unity's compression.</summary>
    static void CheckInspector()
    {
        var info = new AbtfMaterialInfo
        {
            arrayBytes = 3 << 20,
            arrayFormat = "BC7",
            compressedByUnity = true,
            layerCount = 10,
            materialLayerCount = 10,
            interpolationPsnrDb = 41f,
        };
        string text = AbtfImporterEditor.Costs(info);
        Check(text.Contains("3.0 MiB arrays in BC7"), "the memory names the arrays' format: " + text);
        Check(text.Contains("do not include its compression error"), "Unity's compression is said to be left out: " + text);
        info.compressedByUnity = false;
        info.arrayFormat = "RGBA32";
        text = AbtfImporterEditor.Costs(info);
        Check(!text.Contains("compression"), "no compression, no caveat: " + text);
    }

    /// <summary>Issue 25 item 5: AbtfSurface.OnValidate must not Apply (which may DestroyImmediate the
    /// per-object material; Unity refuses that during OnValidate): it queues one Apply on
    /// EditorApplication.delayCall however many OnValidate calls come first, and the queued Apply skips a
    /// component destroyed by then.</summary>
    static void CheckSurfaceValidate()
    {
        EditorApplication.delayCall = null;
        var go = new GameObject("surface");
        var renderer = go.AddComponent<MeshRenderer>();
        var surface = go.AddComponent<AbtfSurface>();
        surface.material = new Material((Shader)null);
        MethodInfo onValidate = typeof(AbtfSurface).GetMethod("OnValidate", BindingFlags.NonPublic | BindingFlags.Instance);
        Check(onValidate != null, "AbtfSurface has OnValidate");
        if (onValidate == null)
            return;
        for (int i = 0; i < 3; i++)
            onValidate.Invoke(surface, null);
        Check(renderer.sharedMaterial == null, "OnValidate applies nothing itself");
        EditorApplication.CallbackFunction queued = EditorApplication.delayCall;
        Check(queued != null && queued.GetInvocationList().Length == 1,
              "three OnValidate calls queue one call for the Editor's next update, got " +
              (queued == null ? 0 : queued.GetInvocationList().Length));
        EditorApplication.Internal_CallDelayFunctions();
        Material applied = renderer.sharedMaterial;
        Check(applied != null && applied != surface.material, "the next update applies: a per-object copy on the renderer");
        Check(EditorApplication.delayCall == null, "the update leaves nothing queued");
        onValidate.Invoke(surface, null);
        queued = EditorApplication.delayCall;
        Check(queued != null && queued.GetInvocationList().Length == 1, "a change after that update queues again");
        renderer.sharedMaterial = null;
        EditorApplication.Internal_CallDelayFunctions();
        Check(renderer.sharedMaterial == applied, "and the update after applies again (the same copy: the same shader)");
        onValidate.Invoke(surface, null);
        renderer.sharedMaterial = null;
        UnityEngine.Object.DestroyImmediate(surface);
        EditorApplication.Internal_CallDelayFunctions();
        Check(renderer.sharedMaterial == null, "a component destroyed before the update: the queued Apply does nothing");
    }

    sealed class UrpAsset : RenderPipelineAsset
    {
        public override string renderPipelineShaderTag { get { return AbtfMaterialSetup.UniversalPipelineTag; } }
    }

    sealed class HdrpAsset : RenderPipelineAsset
    {
        // HDRP 17.0.3 HDRenderPipelineAsset.renderPipelineShaderTag => HDRenderPipeline.k_ShaderTagName.
        public override string renderPipelineShaderTag { get { return "HDRenderPipeline"; } }
    }

    sealed class CustomAsset : RenderPipelineAsset
    {
        public override string renderPipelineShaderTag { get { return "MyPipeline"; } }
    }

    /// <summary>Issue 26: each pipeline gets its ABTF shader (HDRP: ABTF/HDRP Lit); only a custom pipeline is
    /// refused, with its tag named.</summary>
    static void CheckPipelineShaders()
    {
        var builtin = new Shader();
        var urp = new Shader();
        var hdrp = new Shader();
        string tag;
        GraphicsSettings.defaultRenderPipeline = null;
        Check(AbtfMaterialSetup.ActivePipeline(out tag) == AbtfPipeline.BuiltIn, "no pipeline asset: Built-in");
        Check(ReferenceEquals(AbtfMaterialSetup.DefaultShader(builtin, urp, hdrp), builtin), "Built-in: the Built-in shader");
        GraphicsSettings.defaultRenderPipeline = new UrpAsset();
        Check(ReferenceEquals(AbtfMaterialSetup.DefaultShader(builtin, urp, hdrp), urp), "URP: the URP shader");
        GraphicsSettings.defaultRenderPipeline = new HdrpAsset();
        Check(AbtfMaterialSetup.ActivePipeline(out tag) == AbtfPipeline.HighDefinition && tag == "HDRenderPipeline",
              "HDRP's asset: HighDefinition, tag " + tag);
        Check(ReferenceEquals(AbtfMaterialSetup.DefaultShader(builtin, urp, hdrp), hdrp), "HDRP: the HDRP shader");
        Check(AbtfMaterialSetup.PipelineProblem() == null, "HDRP: no pipeline problem");
        Check(AbtfMaterialSetup.DefaultShader(builtin, urp) == null,
              "HDRP without a reference: by name (none in the stand-in)");
        GraphicsSettings.defaultRenderPipeline = new CustomAsset();
        Check(AbtfMaterialSetup.DefaultShader(builtin, urp, hdrp) == null, "a custom pipeline: no ABTF shader");
        string why = AbtfMaterialSetup.PipelineProblem();
        Check(why != null && why.Contains("\"MyPipeline\"") && why.Contains("HDRP"), "a custom pipeline: the problem names its tag: " + why);
        GraphicsSettings.defaultRenderPipeline = null;
    }

    /// <summary>Issue 27 item 5: the fit's Lit target follows the active pipeline; the LOD's transition heights
    /// fall from the measured level to the fit's and refuse an order Unity's LODGroup cannot draw; the inspector's
    /// fit row puts the fit's error beside the measured material's.</summary>
    static void CheckFitFallback()
    {
        AbtfFitModel iso = AbtfFitModel.Ggx, aniso = AbtfFitModel.GgxAniso;
        Check(AbtfFitMaterial.TargetFor(AbtfPipeline.BuiltIn, aniso) == AbtfLitTargets.BuiltIn
              && AbtfFitMaterial.TargetFor(AbtfPipeline.Universal, aniso) == AbtfLitTargets.Universal
              && AbtfFitMaterial.TargetFor(AbtfPipeline.HighDefinition, iso) == AbtfLitTargets.HighDefinition
              && AbtfFitMaterial.TargetFor(AbtfPipeline.HighDefinition, aniso) == AbtfLitTargets.HighDefinitionAnisotropic
              && AbtfFitMaterial.TargetFor(AbtfPipeline.Unsupported, iso) == null,
              "each pipeline's Lit target (HDRP's Anisotropy type for an anisotropic fit); none for a custom pipeline");
        foreach (AbtfLitTarget t in new[] { AbtfLitTargets.BuiltIn, AbtfLitTargets.Universal, AbtfLitTargets.HighDefinition,
                                            AbtfLitTargets.HighDefinitionAnisotropic })
        {
            AbtfFitMap[] maps = AbtfLitTargets.MapsOf(t);
            bool metallic = t == AbtfLitTargets.HighDefinitionAnisotropic;
            Check(Array.IndexOf(maps, AbtfFitMap.Normal) >= 0
                  && Array.IndexOf(maps, metallic ? AbtfFitMap.HdrpAnisoMask : AbtfFitMap.SpecularSmoothness) >= 0
                  && Array.IndexOf(maps, metallic ? AbtfFitMap.HdrpAnisoBaseColor : AbtfFitMap.EnergyConservingBaseColor) >= 0,
                  t.shader + ": the normal, the specular and smoothness and the matching base colour are on it");
        }
        Check(Array.IndexOf(AbtfLitTargets.MapsOf(AbtfLitTargets.HighDefinitionAnisotropic), AbtfFitMap.HdrpTangent) >= 0
              && Array.IndexOf(AbtfLitTargets.MapsOf(AbtfLitTargets.HighDefinitionAnisotropic), AbtfFitMap.HdrpAnisotropy) >= 0,
              "HDRP's anisotropic fit carries its tangent and anisotropy maps");
        float[] h = AbtfFitLod.TransitionHeights(0.25f, 0.005f);
        Check(h.Length == 2 && h[0] == 0.25f && h[1] == 0.005f, "the LOD heights: measured above 25 %, the fit above 0.5 %");
        foreach (float[] bad in new[] { new[] { 0f, 0f }, new[] { 1f, 0.1f }, new[] { 0.2f, 0.2f }, new[] { 0.2f, -0.1f },
                                        new[] { float.NaN, 0f } })
        {
            bool threw = false;
            try { AbtfFitLod.TransitionHeights(bad[0], bad[1]); }
            catch (ArgumentOutOfRangeException) { threw = true; }
            Check(threw, "LOD heights " + bad[0] + ", " + bad[1] + " are refused");
        }
        var info = new AbtfMaterialInfo();
        Check(AbtfImporterEditor.FitSummary(info) == null, "no fit tried: no fit row");
        info.fitNote = "not fitted: the file has no measured directions";
        Check(AbtfImporterEditor.FitSummary(info) == "Fit fallback: not fitted: the file has no measured directions",
              "a failed fit: the row says why");
        info.fitMaterial = new Material((Shader)null);
        info.fitModel = "GgxAniso";
        info.fitSize = new Vector2Int(256, 128);
        info.fitPsnrDb = 36.44f;
        info.fitRmsP95 = 0.0123f;
        info.fitOutlierFraction = 0.031f;
        info.representationPsnrDb = 48.2f;
        info.fitNote = "drawn isotropic.";
        string text = AbtfImporterEditor.FitSummary(info);
        Check(text.Contains("36.4 dB PSNR against the measured values") && text.Contains("p95 0.0123")
              && text.Contains("3.1 % of samples") && text.Contains("48.2 dB against its reference raw file")
              && text.EndsWith("drawn isotropic."), "the fit's error beside the measured material's: " + text);
    }

    /// <summary>Issue 25 item 8: AbtfPipelineDependency registers "abtf/render-pipeline" at load without a
    /// refresh; when the active pipeline changes it registers the new value at once and refreshes on the
    /// Editor's next update; an event that changes nothing does nothing.</summary>
    static void CheckPipelineDependency()
    {
        Type type = typeof(AbtfImporterEditor).Assembly.GetType("Abtf.Editor.AbtfPipelineDependency");
        Check(type != null, "Abtf.Editor has AbtfPipelineDependency");
        if (type == null)
            return;
        const string name = "abtf/render-pipeline";
        var registered = AssetDatabase.standinRegistered;
        GraphicsSettings.defaultRenderPipeline = null;
        EditorApplication.delayCall = null;
        registered.Clear();
        AssetDatabase.standinRefreshes = 0;
        RuntimeHelpers.RunClassConstructor(type.TypeHandle); // [InitializeOnLoad]: the Editor's load
        Check(registered.Count == 1 && registered[0].Key == name, "at load: the dependency registered once, got " + registered.Count);
        EditorApplication.Internal_CallDelayFunctions();
        Check(AssetDatabase.standinRefreshes == 0, "at load: no refresh, got " + AssetDatabase.standinRefreshes);
        if (registered.Count != 1)
            return;
        Hash128 builtin = registered[0].Value;

        RenderPipelineManager.OnActiveRenderPipelineTypeChanged();
        Check(registered.Count == 1 && EditorApplication.delayCall == null, "the event, the value unchanged: nothing registered or queued");
        EditorApplication.Internal_CallDelayFunctions();
        Check(AssetDatabase.standinRefreshes == 0, "the event, the value unchanged: no refresh");

        GraphicsSettings.defaultRenderPipeline = new UrpAsset();
        RenderPipelineManager.OnActiveRenderPipelineTypeChanged();
        Check(registered.Count == 2 && registered[1].Key == name && registered[1].Value != builtin,
              "URP: its value registered at once, got " + registered.Count + " registrations");
        Check(AssetDatabase.standinRefreshes == 0, "URP: no refresh inside the event");
        EditorApplication.Internal_CallDelayFunctions();
        Check(AssetDatabase.standinRefreshes == 1, "URP: one refresh on the next update, got " + AssetDatabase.standinRefreshes);

        RenderPipelineManager.OnActiveRenderPipelineTypeChanged();
        EditorApplication.Internal_CallDelayFunctions();
        Check(registered.Count == 2 && AssetDatabase.standinRefreshes == 1, "URP again: nothing");

        GraphicsSettings.defaultRenderPipeline = null;
        RenderPipelineManager.OnActiveRenderPipelineTypeChanged();
        EditorApplication.Internal_CallDelayFunctions();
        Check(registered.Count == 3 && registered[2].Value == builtin && AssetDatabase.standinRefreshes == 2,
              "back to Built-in: the load's value registered, one more refresh");
    }
}
