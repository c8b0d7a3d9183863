// Loading an .abtf file at runtime (StreamingAssets or any path): textures and a material, without
// blocking the main thread. GPU path on Vulkan (render-thread events through
// CommandBuffer.IssuePluginEventAndData), CPU path everywhere else (a worker thread decodes; the main
// thread copies into GetPixelData within a per-frame budget, then Apply).

using System;
using System.Collections.Generic;
using System.Diagnostics;
using System.IO;
using System.Runtime.CompilerServices;
using System.Threading;
using Abtf.Interop;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Rendering;
using Debug = UnityEngine.Debug;
using Object = UnityEngine.Object;

namespace Abtf
{
    /// <summary>How the loader builds the material.</summary>
    [Serializable]
    public struct AbtfLoadSettings
    {
        [Tooltip("Largest mip 0 width/height; 0 = the file's. Larger mips are skipped (the file needs mips).")]
        public int maxResolution;

        [Tooltip("Texel format of the arrays. One the Vulkan upload does not copy (a conversion, or a BC file " +
                 "decoded where the device samples BC) takes the CPU path.")]
        public AbtfTexelTarget texelFormat;

        [Tooltip("Let Vulkan upload on the render thread when available.")]
        public bool allowGpuPath;

        [Tooltip("Free the CPU copy of the textures after the upload (CPU path).")]
        public bool makeNoLongerReadable;

        [Tooltip("Milliseconds per frame the CPU path may spend copying decoded layers on the main thread.")]
        public float mainThreadBudgetMs;

        public AbtfShadingOptions shading;

        /// <summary>Shader to use; null = the active pipeline's ABTF shader, from
        /// <see cref="builtinShader"/> / <see cref="urpShader"/> / <see cref="hdrpShader"/>, else by name (a player build has the
        /// shader only if something references it or it is in Always Included Shaders).</summary>
        public Shader shader;

        [Tooltip("The Built-in pipeline's ABTF shader (a reference keeps it in player builds).")]
        public Shader builtinShader;

        [Tooltip("URP's ABTF shader (a reference keeps it in player builds).")]
        public Shader urpShader;

        [Tooltip("HDRP's ABTF shader (a reference keeps it in player builds).")]
        public Shader hdrpShader;

        [Tooltip("Load only the layers this scene's lights can read (off: every layer).")]
        public AbtfSceneSetup scene;

        /// <summary>Lights added to <see cref="scene"/>'s (e.g. the open scene's directional lights as World
        /// lights, AbtfSurface does that), or null.</summary>
        [NonSerialized] public AbtfSceneLight[] sceneLights;

        /// <summary>The surface frame for World lights (row-major 3 × 3: tangent, bitangent, normal in world
        /// space), or null for the identity.</summary>
        [NonSerialized] public float[] surfaceFrame;

        public static AbtfLoadSettings Default
        {
            get
            {
                return new AbtfLoadSettings
                {
                    allowGpuPath = true,
                    makeNoLongerReadable = true,
                    mainThreadBudgetMs = 2f,
                    shading = AbtfShadingOptions.Default,
                    scene = AbtfSceneSetup.Default,
                };
            }
        }
    }

    /// <summary>What a load made. The caller owns it: <see cref="Destroy"/> frees the GPU memory.</summary>
    public sealed class AbtfLoadResult
    {
        public Material material;
        public Texture2DArray[] arrays;
        /// <summary>The angle table (non-uniform grids), or null; also in <see cref="tables"/>.</summary>
        public Texture2D angleTable;
        /// <summary>Every table beside the arrays (angle table, PCA basis and decode, remap) and the plan.</summary>
        public AbtfTables tables;
        public AbtfMaterialInfo info;
        /// <summary>True when the layers were uploaded by the plugin on the render thread (Vulkan).</summary>
        public bool usedGpuPath;

        /// <summary>Destroys everything the load made, in Play Mode or in Edit Mode (AbtfObjects.Destroy).</summary>
        public void Destroy()
        {
            AbtfObjects.Destroy(material);
            if (arrays != null)
                foreach (Texture2DArray a in arrays)
                    AbtfObjects.Destroy(a);
            if (tables != null)
                tables.Destroy();
            else
                AbtfObjects.Destroy(angleTable);
            AbtfObjects.Destroy(info);
        }
    }

    /// <summary>A running load: poll <see cref="Progress"/>, subscribe to <see cref="Completed"/>, or
    /// <c>await</c> it (the continuation runs on the main thread, from the loader's Update).</summary>
    public sealed class AbtfLoadOperation
    {
        internal Action<AbtfLoadOperation> step;
        internal Action cleanup;
        /// <summary>Asked when the layers are in: true once everything else the load makes (the SH
        /// projection) is attached; may throw that work's error. Null: nothing else.</summary>
        internal Func<bool> extrasReady;
        private readonly List<Action> _continuations = new List<Action>();

        /// <summary>The file being loaded.</summary>
        public string Path { get; internal set; }

        /// <summary>0 → 1.</summary>
        public float Progress { get; internal set; }

        public bool IsDone { get; private set; }

        /// <summary>Why the load failed (an AbtfException carries the native message), or null.</summary>
        public Exception Error { get; private set; }

        /// <summary>Whether this load takes the Vulkan GPU path.</summary>
        public bool UsesGpuPath { get; internal set; }

        internal AbtfLoadResult result;

        /// <summary>The result; throws the load's error when it failed, InvalidOperationException before it is done.</summary>
        public AbtfLoadResult Result
        {
            get
            {
                if (!IsDone) throw new InvalidOperationException("the ABTF load of " + Path + " is still running");
                if (Error != null) throw Error;
                return result;
            }
        }

        /// <summary>Runs on the main thread once the load ends (at once when it already has).</summary>
        public event Action<AbtfLoadOperation> Completed
        {
            add
            {
                if (IsDone) value(this);
                else _continuations.Add(() => value(this));
            }
            remove { }
        }

        /// <summary>Stops the load; it completes with an OperationCanceledException.</summary>
        public void Cancel()
        {
            if (!IsDone) Fail(new OperationCanceledException("the ABTF load of " + Path + " was cancelled"));
        }

        /// <summary>The layers are in: completes now, or on a later step once <see cref="extrasReady"/> says so
        /// (the steps keep calling it).</summary>
        internal void Succeed(AbtfLoadResult r)
        {
            result = r;
            if (extrasReady != null && !extrasReady())
                return;
            Progress = 1f;
            Finish();
        }

        internal void Fail(Exception e)
        {
            Error = e;
            Finish();
        }

        private void Finish()
        {
            if (IsDone) return;
            IsDone = true;
            if (cleanup != null) cleanup();
            step = null;
            foreach (Action a in _continuations)
            {
                try { a(); }
                catch (Exception e) { Debug.LogException(e); }
            }
            _continuations.Clear();
        }

        public Awaiter GetAwaiter()
        {
            return new Awaiter(this);
        }

        /// <summary>The awaiter: <c>var r = await AbtfLoader.LoadAsync(path);</c></summary>
        public struct Awaiter : INotifyCompletion
        {
            private readonly AbtfLoadOperation _op;

            public Awaiter(AbtfLoadOperation op)
            {
                _op = op;
            }

            public bool IsCompleted
            {
                get { return _op.IsDone; }
            }

            public void OnCompleted(Action continuation)
            {
                _op.Completed += _ => continuation();
            }

            public AbtfLoadResult GetResult()
            {
                return _op.Result;
            }
        }
    }

    /// <summary>Loads .abtf files at runtime.</summary>
    public static class AbtfLoader
    {
        /// <summary>A path under Application.streamingAssetsPath. (On Android StreamingAssets live inside the
        /// APK and cannot be opened as files: copy them to Application.persistentDataPath first.)</summary>
        public static string StreamingAssetsPath(string relative)
        {
            return System.IO.Path.Combine(Application.streamingAssetsPath, relative);
        }

        /// <summary>Starts loading <paramref name="path"/> (absolute, or relative to StreamingAssets).</summary>
        public static AbtfLoadOperation LoadAsync(string path, AbtfLoadSettings settings)
        {
            var op = new AbtfLoadOperation();
            op.Path = System.IO.Path.IsPathRooted(path) ? path : StreamingAssetsPath(path);
            try
            {
                Begin(op, settings);
                AbtfLoaderPump.Add(op);
            }
            catch (Exception e)
            {
                op.Fail(e);
            }
            return op;
        }

        public static AbtfLoadOperation LoadAsync(string path)
        {
            return LoadAsync(path, AbtfLoadSettings.Default);
        }

        /// <summary>Advances every running load by one frame's step; true while any is still running. The
        /// loader calls it itself (Play Mode: a hidden object's Update; Edit Mode: the Editor's update
        /// hook); call it only to drive loads from your own loop.</summary>
        public static bool PumpRunning()
        {
            return AbtfLoaderPump.Step();
        }

        /// <summary>Which path a load would take on this device, and why (for logs and the troubleshooting guide).</summary>
        public static bool GpuPathAvailable(out string why)
        {
            if (SystemInfo.graphicsDeviceType != GraphicsDeviceType.Vulkan)
            {
                why = "the graphics API is " + SystemInfo.graphicsDeviceType + ", not Vulkan";
                return false;
            }
            if (AbtfNative.abtf_render_path() != AbtfRenderPath.Vulkan)
            {
                why = "the plugin holds no Vulkan device (built without the vulkan feature, or loaded after device creation failed)";
                return false;
            }
            why = "Vulkan";
            return true;
        }

        /// <summary>Whether the plugin's Vulkan device samples BC7 / BC6H (textureCompressionBC), so BC arrays
        /// can take the file's blocks on the GPU path.</summary>
        public static bool GpuSamplesBlocks()
        {
            AbtfGpuCaps caps;
            return AbtfNative.abtf_gpu_caps(out caps) == AbtfStatus.Ok && caps.textureCompressionBc != 0;
        }

        private static void Begin(AbtfLoadOperation op, AbtfLoadSettings settings)
        {
            AbtfFile file = AbtfFile.Open(op.Path);
            try
            {
                AbtfInfo info = file.Info();
                float[] theta, phi;
                file.Angles(out theta, out phi);
                var grid = new AbtfAngleGrid(theta, phi);
                AbtfPlan scenePlan;
                AbtfArrayPlan plan = PlanArrays(file, info, settings.scene, settings.shading.interpolation,
                                                settings.sceneLights, settings.surfaceFrame, settings.maxResolution,
                                                SystemInfo.maxTextureArraySlices, settings.texelFormat, out scenePlan);
                string name = System.IO.Path.GetFileNameWithoutExtension(op.Path);
                string why;
                // The plugin decides alone whether a block file's blocks or its decoded texels go into the
                // arrays (blocks where its device samples BC, abtf_gpu_caps): the GPU path only where the
                // arrays hold what it copies (AbtfArrayPlan.GpuUploadFills), the CPU path otherwise.
                bool gpu = settings.allowGpuPath && GpuPathAvailable(out why) && plan.GpuUploadFills(GpuSamplesBlocks());
                op.UsesGpuPath = gpu;
                var result = new AbtfLoadResult { usedGpuPath = gpu };
                try
                {
                    result.arrays = AbtfTextureArrays.Create(plan, name);
                    result.tables = AbtfTables.Create(file, grid, plan, scenePlan, settings.scene.observerFalloff, name);
                    result.angleTable = result.tables.angleTable;
                    result.info = MakeInfo(file, info, grid, plan);
                    result.info.planKeywords = scenePlan != null ? scenePlan.KeywordNames() : new string[0];
                }
                catch
                {
                    DestroyPartial(result);
                    throw;
                }
                Texture2DArray[] arrays = result.arrays;
                Shader shader = settings.shader != null ? settings.shader
                    : AbtfMaterialSetup.DefaultShader(settings.builtinShader, settings.urpShader, settings.hdrpShader);
                if (shader == null)
                {
                    DestroyPartial(result);
                    throw new InvalidOperationException(AbtfMaterialSetup.PipelineProblem() ??
                        "no ABTF shader in this build: reference ABTF/Built-in Lit, ABTF/URP Lit and ABTF/HDRP Lit from the " +
                        "settings (AbtfSurface does) or add them to Always Included Shaders");
                }
                string colour = AbtfMaterialSetup.ColourSpaceProblem();
                if (colour != null)
                    Debug.LogWarning("ABTF: " + name + ": " + colour);
                result.material = new Material(shader) { name = name };
                AbtfMaterialSetup.Configure(result.material, info, grid, plan, arrays, result.tables, settings.shading);
                // Environment light: the SH projection reads the whole material again, on its own thread and
                // file handle, while the layers load; the material gets it (and ABTF_SH_AMBIENT) when both
                // are done.
                if (settings.shading.ambient)
                {
                    AbtfShJob sh = AbtfShJob.Start(op.Path, plan.FirstFileMip);
                    AbtfShadingOptions shading = settings.shading;
                    op.extrasReady = () =>
                    {
                        if (!sh.IsDone)
                            return false;
                        if (sh.Error != null)
                            throw sh.Error;
                        if (result.tables.sh == null)
                        {
                            result.tables.sh = AbtfMaterialSetup.ShTexture(sh.Bytes, plan, name);
                            AbtfMaterialSetup.BindSh(result.material, result.tables.sh, shading);
                        }
                        return true;
                    };
                }
                if (gpu)
                    BeginGpu(op, file, plan, result);
                else
                    BeginCpu(op, file, plan, result, settings);
            }
            catch
            {
                file.Dispose();
                throw;
            }
        }

        /// <summary>Destroys what a failed start made (the arrays and tables, the info), at once.</summary>
        private static void DestroyPartial(AbtfLoadResult r)
        {
            if (r.arrays != null)
                foreach (Texture2DArray a in r.arrays)
                    if (a != null) Object.DestroyImmediate(a);
            if (r.tables != null) r.tables.Destroy();
            if (r.info != null) Object.DestroyImmediate(r.info);
        }

        /// <summary>The array plan of a file under a scene set-up (used by the importer too): with
        /// <paramref name="scene"/> enabled, abtf_plan chooses the stored slices its lights can read
        /// (<paramref name="scenePlan"/>; the arrays hold only those when it is a strict subset), else every
        /// slice loads and <paramref name="scenePlan"/> is null. A PCA loads every coefficient slice.</summary>
        public static AbtfArrayPlan PlanArrays(AbtfFile file, AbtfInfo info, AbtfSceneSetup scene,
                                               AbtfInterpolation interpolation, AbtfSceneLight[] extraLights,
                                               float[] surfaceFrame, int maxResolution, int maxSlices,
                                               AbtfTexelTarget target, out AbtfPlan scenePlan)
        {
            scenePlan = null;
            if (scene.enabled)
                scenePlan = file.Plan(scene.ToDescription(interpolation, extraLights, surfaceFrame));
            uint[] layers = scenePlan != null && scenePlan.Layers.Length < info.layerCount ? scenePlan.Layers : null;
            return AbtfArrayPlan.For(info, file.PcaInfo(), layers, maxResolution, maxSlices, target);
        }

        /// <summary>The info object for a file (used by the importer too).</summary>
        public static AbtfMaterialInfo MakeInfo(AbtfFile file, AbtfInfo info, AbtfAngleGrid grid, AbtfArrayPlan plan)
        {
            var mi = ScriptableObject.CreateInstance<AbtfMaterialInfo>();
            mi.name = System.IO.Path.GetFileNameWithoutExtension(file.Path) + " info";
            mi.sizeMm = new Vector2(info.sizeMmWidth, info.sizeMmHeight);
            mi.thetaDeg = grid.ThetaDeg;
            mi.phiDeg = grid.PhiDeg;
            mi.fileSize = new Vector2Int((int)info.width, (int)info.height);
            mi.textureSize = new Vector2Int(plan.Width, plan.Height);
            mi.layerCount = plan.LayerCount;
            mi.materialLayerCount = plan.MaterialLayerCount;
            mi.arrayCount = plan.ArrayCount;
            mi.pcaBasisCount = (int)plan.Pca.basisCount;
            mi.arrayBytes = plan.Bytes();
            mi.arrayFormat = plan.Format.ToString();
            mi.tableBytes = plan.TableBytes();
            mi.fileTexelFormat = (int)info.texelFormat;
            mi.metadataJson = file.MetadataJson();
            mi.wangAtlas = file.TilingInfo().IsWang;
            return mi;
        }

        private static void BeginGpu(AbtfLoadOperation op, AbtfFile file, AbtfArrayPlan plan, AbtfLoadResult result)
        {
            // The arrays must exist on the GPU before the plugin can copy into them.
            AbtfTextureArrays.Apply(result.arrays, true);
            var natives = new IntPtr[result.arrays.Length];
            for (int a = 0; a < natives.Length; a++)
                natives[a] = result.arrays[a].GetNativeTexturePtr();
            // A subset: position i of the arrays gets stored slice SourceLayers[i] (abtf_upload_begin_subset).
            AbtfUploadJob job = plan.SourceLayers != null
                ? file.BeginUploadSubset(natives, plan.LayersPerArray, plan.SourceLayers)
                : file.BeginUpload(natives, plan.LayersPerArray);
            file.Dispose(); // the job keeps its own reference to the material
            var cmd = new CommandBuffer { name = "ABTF upload " + result.material.name };
            op.cleanup = () =>
            {
                job.Dispose();
                cmd.Release();
                if (op.Error != null) result.Destroy();
            };
            op.step = o =>
            {
                float fraction;
                AbtfUploadState state = job.Progress(out fraction);
                o.Progress = fraction;
                if (state == AbtfUploadState.Done)
                {
                    o.Succeed(result);
                    return;
                }
                if (state == AbtfUploadState.Cancelled)
                {
                    o.Fail(new OperationCanceledException("the ABTF upload of " + o.Path + " was cancelled"));
                    return;
                }
                // Executed at once from Update, outside every camera and pipeline pass (Graphics.ExecuteCommandBuffer,
                // UnityCsReference Runtime/Export/Graphics/Graphics.bindings.cs in 6000.0.78f1 and 2022.3.76f1):
                // URP's Render Graph (on by default in Unity 6) never sees this buffer, so no render-graph pass
                // is needed; the event runs on the render thread outside a render pass (ConfigureEvent).
                cmd.Clear();
                cmd.IssuePluginEventAndData(AbtfUploadJob.RenderEventFunc, AbtfUploadJob.RenderEventId, job.EventData);
                Graphics.ExecuteCommandBuffer(cmd);
            };
        }

        /// <summary>One decoded (layer, mip), ready to copy.</summary>
        private struct Decoded
        {
            public int layer;
            public int mip;
            public byte[] bytes;
        }

        private static void BeginCpu(AbtfLoadOperation op, AbtfFile file, AbtfArrayPlan plan, AbtfLoadResult result,
                                     AbtfLoadSettings settings)
        {
            var ready = new Queue<Decoded>();
            var gate = new object();
            // At most this many decoded pieces wait for the main thread (bounded memory).
            var slots = new SemaphoreSlim(8);
            var cancel = new CancellationTokenSource();
            Exception workerError = null;
            int total = plan.LayerCount * plan.MipCount;
            int copied = 0;
            // Pieces still to copy per array: an array is applied (uploaded) when its last piece lands,
            // not everything in one long Apply at the end.
            var remaining = new int[plan.ArrayCount];
            for (int a = 0; a < remaining.Length; a++)
                remaining[a] = plan.SlicesOf(a) * plan.MipCount;
            var worker = new Thread(() =>
            {
                try
                {
                    byte[] raw = null;
                    for (int layer = 0; layer < plan.LayerCount; layer++)
                    {
                        for (int mip = 0; mip < plan.MipCount; mip++)
                        {
                            slots.Wait(cancel.Token);
                            int fileMip = plan.FirstFileMip + mip;
                            // BC7 / BC6H arrays take the file's blocks as they are; others its texels.
                            byte[] bytes = plan.Blocks
                                ? file.ReadStoredLayer(plan.SourceLayer(layer), fileMip)
                                : file.ReadLayer(plan.SourceLayer(layer), fileMip);
                            if (plan.Converts)
                            {
                                raw = bytes;
                                int texels = Math.Max(1, plan.Width >> mip) * Math.Max(1, plan.Height >> mip);
                                bytes = new byte[texels * (plan.Format == TextureFormat.RGBAHalf ? 8 : 4)];
                                if (plan.Format == TextureFormat.RGBA32)
                                    AbtfTexels.HalfToRgba8Srgb(raw, bytes);
                                else
                                    AbtfTexels.Rgba8ToHalf(raw, plan.FileFormat == AbtfTexelFormat.Rgba8Srgb, bytes);
                            }
                            lock (gate) ready.Enqueue(new Decoded { layer = layer, mip = mip, bytes = bytes });
                        }
                    }
                }
                catch (OperationCanceledException)
                {
                }
                catch (Exception e)
                {
                    lock (gate) workerError = e;
                }
            });
            worker.IsBackground = true;
            worker.Name = "ABTF decode";
            op.cleanup = () =>
            {
                cancel.Cancel();
                worker.Join();
                file.Dispose();
                cancel.Dispose();
                if (op.Error != null) result.Destroy();
            };
            op.step = o =>
            {
                var clock = Stopwatch.StartNew();
                double budget = settings.mainThreadBudgetMs > 0f ? settings.mainThreadBudgetMs : 2.0;
                while (clock.Elapsed.TotalMilliseconds < budget)
                {
                    Decoded d;
                    lock (gate)
                    {
                        if (workerError != null)
                        {
                            o.Fail(workerError);
                            return;
                        }
                        if (ready.Count == 0) break;
                        d = ready.Dequeue();
                    }
                    slots.Release();
                    int a, slice;
                    plan.Locate(d.layer, out a, out slice);
                    NativeArray<byte> dst = result.arrays[a].GetPixelData<byte>(d.mip, slice);
                    NativeArray<byte>.Copy(d.bytes, dst, dst.Length);
                    copied++;
                    if (--remaining[a] == 0)
                        result.arrays[a].Apply(false, settings.makeNoLongerReadable);
                }
                o.Progress = (float)copied / total;
                if (copied == total)
                    o.Succeed(result);
            };
            worker.Start();
        }
    }

    /// <summary>An SH projection (AbtfFile.ShProject) on a background thread with its own file handle. Not
    /// cancellable mid-projection: a cancelled load lets it finish and drops its bytes.</summary>
    internal sealed class AbtfShJob
    {
        private volatile bool _done;
        public byte[] Bytes { get; private set; }
        public Exception Error { get; private set; }

        public bool IsDone
        {
            get { return _done; }
        }

        public static AbtfShJob Start(string path, int mip)
        {
            var job = new AbtfShJob();
            var t = new Thread(() =>
            {
                try
                {
                    using (AbtfFile f = AbtfFile.Open(path))
                        job.Bytes = f.ShProject(mip);
                }
                catch (Exception e)
                {
                    job.Error = e;
                }
                job._done = true;
            });
            t.IsBackground = true;
            t.Name = "ABTF SH projection";
            t.Start();
            return job;
        }
    }

    /// <summary>Drives running loads from the main thread once a frame: in Play Mode from a hidden object
    /// (created on demand), in Edit Mode from the Editor's EditorApplication.update (Editor/AbtfPipelineDependency.cs:
    /// AbtfEditorPump), since MonoBehaviour.Update runs in Edit Mode only when the scene changes.</summary>
    [AddComponentMenu("")]
    internal sealed class AbtfLoaderPump : MonoBehaviour
    {
        private static AbtfLoaderPump _instance;
        private static readonly List<AbtfLoadOperation> _running = new List<AbtfLoadOperation>();

        internal static void Add(AbtfLoadOperation op)
        {
            if (_instance == null && Application.isPlaying)
            {
                var go = new GameObject("ABTF loader");
                go.hideFlags = HideFlags.HideAndDontSave;
                DontDestroyOnLoad(go);
                _instance = go.AddComponent<AbtfLoaderPump>();
            }
            _running.Add(op);
        }

        private void Update()
        {
            Step();
        }

        /// <summary>One step of every running load; true while any is still running.</summary>
        internal static bool Step()
        {
            for (int i = _running.Count - 1; i >= 0; i--)
            {
                AbtfLoadOperation op = _running[i];
                try
                {
                    if (!op.IsDone && op.step != null) op.step(op);
                }
                catch (Exception e)
                {
                    op.Fail(e);
                }
                if (op.IsDone) _running.RemoveAt(i);
            }
            return _running.Count > 0;
        }

        private void OnDestroy()
        {
            // Leaving Play Mode (or the hidden object destroyed): the loads it drove end.
            foreach (AbtfLoadOperation op in _running) op.Cancel();
            _running.Clear();
            _instance = null;
        }
    }
}
