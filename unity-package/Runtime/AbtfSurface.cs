// Puts an ABTF material on a renderer at its true physical scale: the texture repeats every
// size_mm millimetres of surface, whatever the mesh's uv layout or the object's scale.

using Abtf.Interop;
using UnityEngine;

namespace Abtf
{
    /// <summary>Which local axis a flat ABTF surface faces (its normal); u runs along local +X.</summary>
    public enum AbtfSurfaceFacing
    {
        /// <summary>Local +Y (Unity's Plane primitive).</summary>
        PlusY = 0,
        /// <summary>Local −Z (Unity's Quad primitive).</summary>
        MinusZ = 1,
    }

    /// <summary>Applies an ABTF material (imported, or loaded at runtime from <see cref="runtimePath"/>) to
    /// this object's renderer, tiled in world space from the file's physical size in millimetres.</summary>
    [ExecuteAlways]
    [DisallowMultipleComponent]
    [RequireComponent(typeof(Renderer))]
    [AddComponentMenu("Rendering/ABTF Surface")]
    public sealed class AbtfSurface : MonoBehaviour
    {
        [Tooltip("An imported ABTF material (the main object of an .abtf asset).")]
        public Material material;

        [Tooltip("The import's info sub-asset: gives the sample's size in millimetres.")]
        public AbtfMaterialInfo info;

        [Tooltip("Optional: an .abtf file loaded when playing (absolute, or relative to StreamingAssets).")]
        public string runtimePath = "";

        [Tooltip("Tile by physical size; off: the mesh's uv 0..1 shows the sample once.")]
        public bool worldSpaceTiling = true;

        [Tooltip("Tiling of this object (else the material's, as imported): a Wang tile atlas is always laid " +
                 "out without repeats; a repeating material may be tiled stochastically (hex tiling).")]
        public bool overrideTiling;

        [Tooltip("With the override: stochastic hex tiling of a repeating material (three samples per light).")]
        public bool stochasticTiling;

        [Tooltip("With the override: the seed of the Wang layout or of the hex offsets (objects side by side " +
                 "with different seeds do not look alike).")]
        [Min(0)] public int tilingSeed;

        [Tooltip("Draw the analytic fit instead (the import's Fit Fallback: the pipeline's Lit material, tiled " +
                 "alike): for HDRP path tracing and lightmap baking, which the ABTF shader takes no part in. " +
                 "Tools > ABTF > Use Fit Materials sets it on every surface.")]
        public bool useFit;

        [Tooltip("Size of the surface in metres along u and v; (0, 0) = from the mesh bounds × scale " +
                 "(the two largest extents, assuming uv 0..1 spans them).")]
        public Vector2 surfaceSizeMetres;

        [Tooltip("Scene units per metre.")]
        [Min(1e-6f)] public float unitsPerMetre = 1f;

        [Tooltip("The ABTF shaders for a runtime load: referenced here so that a player build includes them " +
                 "(Shader.Find finds only shaders something references or Always Included Shaders lists).")]
        public Shader builtinShader;
        public Shader urpShader;
        public Shader hdrpShader;

        [Tooltip("Runtime load: only the layers these lights can read (a key light, an orbit, the hemisphere).")]
        public AbtfSceneSetup scene = AbtfSceneSetup.Default;

        [Tooltip("Runtime load with a scene set-up: add every active directional light of the open scenes " +
                 "as a World light (its direction, within the cone below) in this object's surface frame.")]
        public bool includeSceneLights = true;

        [Tooltip("Half-angle of the cone each scene light may move in, degrees.")]
        [Range(0f, 180f)] public float sceneLightConeDeg = 5f;

        [Tooltip("The surface's normal and u direction in the object's local space (Unity's Plane: +Y and +X; " +
                 "a Quad: −Z and +X). A curved mesh needs its spread of normals in the set-up's normal cone.")]
        public AbtfSurfaceFacing facing = AbtfSurfaceFacing.PlusY;

        [Tooltip("The mesh's tangent.w (the shaders' bitangent = tangent.w × normal × tangent): −1 on Unity's " +
                 "primitives, whose v runs along normal × tangent reversed.")]
        public float bitangentSign = -1f;

        private Material _instance;
        private AbtfLoadResult _loaded;
        private AbtfLoadOperation _loading;
#if UNITY_EDITOR
        private bool _applyQueued;
#endif

        /// <summary>Progress of a runtime load, 1 when there is none.</summary>
        public float LoadProgress
        {
            get { return _loading != null && !_loading.IsDone ? _loading.Progress : 1f; }
        }

        private void OnEnable()
        {
            Apply();
        }

        private void Start()
        {
            if (!Application.isPlaying || string.IsNullOrEmpty(runtimePath))
                return;
            AbtfLoadSettings settings = AbtfLoadSettings.Default;
            settings.builtinShader = builtinShader;
            settings.urpShader = urpShader;
            settings.hdrpShader = hdrpShader;
            settings.scene = scene;
            if (scene.enabled && includeSceneLights)
            {
                settings.sceneLights = SceneLights();
                settings.surfaceFrame = SurfaceFrame();
            }
            _loading = AbtfLoader.LoadAsync(runtimePath, settings);
            _loading.Completed += op =>
            {
                if (op.Error != null)
                {
                    Debug.LogError("ABTF: " + op.Error.Message, this);
                    return;
                }
                _loaded = op.Result;
                material = _loaded.material;
                info = _loaded.info;
                Apply();
            };
        }

        /// <summary>Every active directional light of the loaded scenes as a World light (the direction
        /// toward it, −forward). Point and spot lights move over the surface with their position: describe
        /// them with Key / Orbit / Hemisphere lights in the set-up.</summary>
        public AbtfSceneLight[] SceneLights()
        {
            var lights = new System.Collections.Generic.List<AbtfSceneLight>();
            foreach (Light l in Object.FindObjectsByType<Light>(FindObjectsSortMode.InstanceID))
            {
                if (!l.isActiveAndEnabled || l.type != LightType.Directional)
                    continue;
                Vector3 f = l.transform.forward;
                lights.Add(AbtfSceneLight.World(-f.x, -f.y, -f.z, sceneLightConeDeg));
            }
            return lights.ToArray();
        }

        /// <summary>This object's surface frame in world space (AbtfSceneSetup.SurfaceFrame) from
        /// <see cref="facing"/>, or null (the identity) when the transform is degenerate.</summary>
        public float[] SurfaceFrame()
        {
            Vector3 t = transform.right;
            Vector3 n = facing == AbtfSurfaceFacing.PlusY ? transform.up : -transform.forward;
            return AbtfSceneSetup.SurfaceFrame(t.x, t.y, t.z, n.x, n.y, n.z, bitangentSign);
        }

        private void Reset()
        {
            FindShaders();
        }

        private void OnValidate()
        {
            FindShaders();
#if UNITY_EDITOR
            // Apply may destroy the per-object material (a new shader), and Unity refuses DestroyImmediate
            // during OnValidate: apply once the change is done, on the Editor's next update
            // (EditorApplication.delayCall: UnityCsReference Editor/Mono/EditorApplication.cs, 6000.0.78f1
            // line 208, 2022.3.76f1 line 199), once however many changes queue it. The component may be
            // gone by then (Unity's null).
            if (_applyQueued)
                return;
            _applyQueued = true;
            UnityEditor.EditorApplication.delayCall += () =>
            {
                _applyQueued = false;
                if (this != null)
                    Apply();
            };
#endif
        }

        /// <summary>In the Editor, fills the shader references (serialized with the scene, so the build keeps
        /// the shaders a runtime load needs).</summary>
        private void FindShaders()
        {
            if (Application.isPlaying)
                return;
            if (builtinShader == null) builtinShader = Shader.Find(AbtfShaderIds.BuiltinShader);
            if (urpShader == null) urpShader = Shader.Find(AbtfShaderIds.UrpShader);
            if (hdrpShader == null) hdrpShader = Shader.Find(AbtfShaderIds.HdrpShader);
        }

        /// <summary>The uv tiling that makes the texture repeat every info.sizeMm of surface (for a Wang tile
        /// atlas, sizeMm is the atlas of 4 × 4 surface tiles, each a quarter of it per axis).</summary>
        public Vector2 Tiling()
        {
            if (!worldSpaceTiling || info == null || info.sizeMm.x <= 0f || info.sizeMm.y <= 0f)
                return Vector2.one;
            Vector2 surface = surfaceSizeMetres;
            if (surface.x <= 0f || surface.y <= 0f)
            {
                var filter = GetComponent<MeshFilter>();
                Vector3 size = filter != null && filter.sharedMesh != null ? filter.sharedMesh.bounds.size : Vector3.one;
                Vector3 scale = transform.lossyScale;
                Vector3 s = new Vector3(Mathf.Abs(size.x * scale.x), Mathf.Abs(size.y * scale.y), Mathf.Abs(size.z * scale.z));
                // The two largest extents, in axis order (u before v).
                if (s.x <= s.y && s.x <= s.z) surface = new Vector2(s.y, s.z);
                else if (s.y <= s.x && s.y <= s.z) surface = new Vector2(s.x, s.z);
                else surface = new Vector2(s.x, s.y);
                surface /= unitsPerMetre;
            }
            return new Vector2(surface.x * 1000f / info.sizeMm.x, surface.y * 1000f / info.sizeMm.y);
        }

        /// <summary>Puts a per-object copy of the material, with the tiling set, on the renderer (of the fit's
        /// material with <see cref="useFit"/>, when the import made one).</summary>
        public void Apply()
        {
            var r = GetComponent<Renderer>();
            if (r == null || material == null)
                return;
            bool fit = useFit && info != null && info.fitMaterial != null;
            Material source = fit ? info.fitMaterial : material;
            if (_instance == null || _instance.shader != source.shader)
            {
                DestroyInstance();
                _instance = new Material(source);
                _instance.name = source.name + " (ABTF surface)";
                _instance.hideFlags = HideFlags.DontSave;
            }
            else
            {
                _instance.CopyPropertiesFromMaterial(source);
            }
            Vector2 t = Tiling();
            if (fit)
            {
                // The Lit shaders' [MainTexture] scale applies to all of their maps.
                _instance.mainTextureScale = t;
                r.sharedMaterial = _instance;
                return;
            }
            _instance.SetVector(AbtfShaderIds.Tiling, new Vector4(t.x, t.y, 0f, 0f));
            if (overrideTiling)
            {
                bool wang = _instance.IsKeywordEnabled(AbtfShaderIds.KeywordTilingWang);
                AbtfMaterialSetup.SetKeyword(_instance, AbtfShaderIds.KeywordTilingHex, AbtfShaderIds.ToggleTilingHex,
                                             !wang && stochasticTiling);
                _instance.SetFloat(AbtfShaderIds.TilingSeed, Mathf.Clamp(tilingSeed, 0, 1 << 24));
            }
            r.sharedMaterial = _instance;
        }

        private void DestroyInstance()
        {
            AbtfObjects.Destroy(_instance);
            _instance = null;
        }

        private void OnDestroy()
        {
            DestroyInstance();
            if (_loading != null) _loading.Cancel();
            if (_loaded != null) _loaded.Destroy();
        }
    }
}
