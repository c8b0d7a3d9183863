// Stand-in (declarations only) of Unity 6 LTS (6000.0) and 2022.3 LTS textures, materials, meshes, lights and
// UnityEngine.Rendering members the package uses. See ../README.md.
#pragma warning disable 1591
using System;
using System.Collections.Generic;
using Unity.Collections;

// The runtime-logic test plays the engine's part (RenderPipelineManager.OnActiveRenderPipelineTypeChanged).
[assembly: System.Runtime.CompilerServices.InternalsVisibleTo("abtf_runtime_logic_test")]

namespace UnityEngine
{
    // Runtime/Export/Graphics/GraphicsEnums.cs (TextureFormat): 6000.0.78f1 lines 359-381, 2022.3.76f1 lines 355-377.
    public enum TextureFormat { RGBA32 = 4, RGBAHalf = 17, RFloat = 18, RGBAFloat = 20, BC6H = 24, BC7 = 25 }
    public enum TextureWrapMode { Repeat = 0, Clamp = 1 }
    public enum FilterMode { Point = 0, Bilinear = 1, Trilinear = 2 }

    public class Texture : Object
    {
        // Runtime/Export/Graphics/Texture.bindings.cs: 6000.0.78f1 line 51, 2022.3.76f1 line 46.
        public virtual int width { get { return 0; } set { } }
        public TextureWrapMode wrapMode { get { return 0; } set { } }
        public FilterMode filterMode { get { return 0; } set { } }
        public int anisoLevel { get { return 0; } set { } }
        public IntPtr GetNativeTexturePtr() { return IntPtr.Zero; }
    }

    public sealed class Texture2D : Texture
    {
        public Texture2D(int width, int height, TextureFormat textureFormat, bool mipChain, bool linear) { }
        public void SetPixelData<T>(T[] data, int mipLevel, int sourceDataStartIndex = 0) { }
        public void SetPixelData<T>(NativeArray<T> data, int mipLevel, int sourceDataStartIndex = 0) where T : struct { }
        public NativeArray<T> GetPixelData<T>(int mipLevel) where T : struct { return default(NativeArray<T>); }
        public void Apply(bool updateMipmaps, bool makeNoLongerReadable) { }
    }

    // Texture2D and Texture2DArray are sealed in both supported versions: `public sealed partial class
    // Texture2D : Texture` (UnityCsReference Runtime/Export/Graphics/Texture.bindings.cs, 6000.0.78f1
    // line 210, 2022.3.76f1 line 192).
    public sealed class Texture2DArray : Texture
    {
        public Texture2DArray(int width, int height, int depth, TextureFormat textureFormat, int mipCount, bool linear) { }
        // Runtime/Export/Graphics/Texture.cs: 6000.0.78f1 line 1693, 2022.3.76f1 line 1511.
        public Texture2DArray(int width, int height, int depth, TextureFormat textureFormat, int mipCount, bool linear, bool createUninitialized) { }
        public NativeArray<T> GetPixelData<T>(int mipLevel, int element) where T : struct { return default(NativeArray<T>); }
        // Texture.bindings.cs, class Texture2DArray: 6000.0.78f1 line 606, 2022.3.76f1 line 554.
        public int depth { get { return 0; } }
        public void SetPixelData<T>(NativeArray<T> data, int mipLevel, int element, int sourceDataStartIndex = 0) where T : struct { }
        // Runtime/Export/Graphics/Texture.cs: 6000.0.78f1 line 1728, 2022.3.76f1 line 1556.
        public void SetPixelData<T>(T[] data, int mipLevel, int element, int sourceDataStartIndex = 0) { }
        public void Apply(bool updateMipmaps, bool makeNoLongerReadable) { }
    }

    public sealed class Shader : Object
    {
        public static Shader Find(string name) { return null; }
        public static int PropertyToID(string name) { return 0; }
    }

    public class Material : Object
    {
        public Material(Shader shader) { }
        public Material(Material source) { }
        public Shader shader { get { return null; } set { } }
        public void SetTexture(int nameID, Texture value) { }
        public void SetTexture(string name, Texture value) { }
        public Texture GetTexture(string name) { return null; }
        // Runtime/Export/Shaders/Material.cs line 172 (6000.0.78f1 and 2022.3.76f1).
        public Vector4 GetVector(string name) { return default(Vector4); }
        public void SetVector(int nameID, Vector4 value) { }
        public void SetFloat(int nameID, float value) { }
        public void SetFloat(string name, float value) { }
        // Runtime/Export/Shaders/Material.cs line 124 (6000.0.78f1 and 2022.3.76f1).
        public void SetColor(string name, Color value) { }
        // Runtime/Export/Shaders/Material.bindings.cs: mainTextureScale 6000.0.78f1 line 101, 2022.3.76f1 line 98.
        public Vector2 mainTextureScale { get { return default(Vector2); } set { } }
        public void EnableKeyword(string keyword) { }
        public void DisableKeyword(string keyword) { }
        public bool IsKeywordEnabled(string keyword) { return false; }
        public void SetShaderPassEnabled(string passName, bool enabled) { }
        public void CopyPropertiesFromMaterial(Material mat) { }
    }

    public sealed class Mesh : Object
    {
        public Bounds bounds { get { return default(Bounds); } set { } }
        public void SetVertices(List<Vector3> inVertices) { }
        public void SetUVs(int channel, List<Vector2> uvs) { }
        public void SetTriangles(List<int> triangles, int submesh) { }
        public void RecalculateNormals() { }
        public void RecalculateTangents() { }
        public void RecalculateBounds() { }
    }

    public sealed class MeshFilter : Component
    {
        public Mesh sharedMesh { get { return null; } set { } }
    }

    public class Renderer : Component
    {
        private Material standinSharedMaterial;
        // Runtime/Export/Graphics/GraphicsRenderers.bindings.cs: 2022.3.76f1 line 166, 6000.0.78f1 line 176.
        public Material sharedMaterial { get { return standinSharedMaterial; } set { standinSharedMaterial = value; } }
        // The same file: sharedMaterials 6000.0.78f1 line 177, 2022.3.76f1 line 167.
        public Material[] sharedMaterials { get { return new[] { standinSharedMaterial }; } set { } }
        // Runtime/Export/Graphics/GraphicsRenderers.bindings.cs: 6000.0.78f1 line 98, 2022.3.76f1 line 92 (UInt32).
        public uint renderingLayerMask { get { return 0; } set { } }
        // The same file: shadowCastingMode 6000.0.78f1 line 83, 2022.3.76f1 line 79.
        public Rendering.ShadowCastingMode shadowCastingMode { get { return 0; } set { } }
    }

    // Runtime/Export/Graphics/LOD.bindings.cs, identical in 6000.0.78f1 and 2022.3.76f1: LODFadeMode line 12,
    // struct LOD line 20 (its constructor line 23), class LODGroup : Component line 43, RecalculateBounds
    // line 73, GetLODs line 74, SetLODs line 81.
    public enum LODFadeMode { None = 0, CrossFade = 1, SpeedTree = 2 }

    public struct LOD
    {
        public LOD(float screenRelativeTransitionHeight, Renderer[] renderers)
        {
            this.screenRelativeTransitionHeight = screenRelativeTransitionHeight;
            this.fadeTransitionWidth = 0;
            this.renderers = renderers;
        }
        public float screenRelativeTransitionHeight;
        public float fadeTransitionWidth;
        public Renderer[] renderers;
    }

    public class LODGroup : Component
    {
        public LODFadeMode fadeMode { get { return 0; } set { } }
        public void RecalculateBounds() { }
        public LOD[] GetLODs() { return null; }
        public void SetLODs(LOD[] lods) { }
    }

    public class MeshRenderer : Renderer
    {
    }

    public enum LightType { Spot = 0, Directional = 1, Point = 2 }

    public sealed class Light : Behaviour
    {
        public LightType type { get { return 0; } set { } }
        public float intensity { get { return 0f; } set { } }
        public float range { get { return 0f; } set { } }
        public Color color { get { return default(Color); } set { } }
        // Runtime/Export/Graphics/GraphicsComponents.bindings.cs: spotAngle 6000.0.78f1 line 85 / 2022.3.76f1
        // line 84, cullingMask line 113 / 107, renderingLayerMask line 114 / 108 (int, unlike Renderer's).
        public float spotAngle { get { return 0f; } set { } }
        public int cullingMask { get { return 0; } set { } }
        public int renderingLayerMask { get { return 0; } set { } }
        // Runtime/Export/Graphics/Light.bindings.cs: shadows 6000.0.78f1 line 23 / 2022.3.76f1 line 22, cookie
        // line 74 / 73, renderMode line 77 / 76, lightmapBakeType line 93 / 92 (Editor only).
        public LightShadows shadows { get { return 0; } set { } }
        public Texture cookie { get { return null; } set { } }
        public LightRenderMode renderMode { get { return 0; } set { } }
        public LightmapBakeType lightmapBakeType { get { return 0; } set { } }
    }

    // Runtime/Export/Graphics/GraphicsEnums.cs, 6000.0.78f1 / 2022.3.76f1 lines: LightRenderMode 91 / 87,
    // LightShadows 98 / 94, FogMode 105 / 101, LightmapBakeType 113 / 109, MixedLightingMode 121 / 117,
    // ShadowmaskMode 184 / 180.
    public enum LightRenderMode { Auto = 0, ForcePixel = 1, ForceVertex = 2 }
    public enum LightShadows { None = 0, Hard = 1, Soft = 2 }
    public enum FogMode { Linear = 1, Exponential = 2, ExponentialSquared = 3 }
    [Flags]
    public enum LightmapBakeType { Realtime = 4, Baked = 2, Mixed = 1 }
    public enum MixedLightingMode { IndirectOnly = 0, Shadowmask = 2, Subtractive = 1 }
    public enum ShadowmaskMode { Shadowmask = 0, DistanceShadowmask = 1 }

    // Runtime/Export/Graphics/GraphicsManagers.bindings.cs, identical in 6000.0.78f1 and 2022.3.76f1: class line
    // 36, fog line 40, fogStartDistance 41, fogEndDistance 42, fogMode 43, fogColor 44.
    public sealed partial class RenderSettings : Object
    {
        private RenderSettings() { }
        public static bool fog { get { return false; } set { } }
        public static float fogStartDistance { get { return 0f; } set { } }
        public static float fogEndDistance { get { return 0f; } set { } }
        public static FogMode fogMode { get { return 0; } set { } }
        public static Color fogColor { get { return default(Color); } set { } }
    }

    // Runtime/Export/GI/LightingSettings.bindings.cs, identical in 6000.0.78f1 and 2022.3.76f1: class line 14,
    // constructor line 19, bakedGI line 27, realtimeGI line 30, mixedBakeMode line 115.
    public sealed partial class LightingSettings : Object
    {
        public LightingSettings() { }
        public bool bakedGI { get { return false; } set { } }
        public bool realtimeGI { get { return false; } set { } }
        public MixedLightingMode mixedBakeMode { get { return 0; } set { } }
    }

    public sealed class Camera : Behaviour
    {
        public static Camera main { get { return null; } }
        public float fieldOfView { get { return 0f; } set { } }
        public float nearClipPlane { get { return 0f; } set { } }
        public float farClipPlane { get { return 0f; } set { } }
    }

    // Runtime/Export/Graphics/GraphicsManagers.bindings.cs (6000.0.78f1 line 386, 2022.3.76f1 line 363).
    public sealed partial class QualitySettings : Object
    {
        public static ColorSpace activeColorSpace { get { return 0; } }
        // The same file: 6000.0.78f1 line 172, 2022.3.76f1 line 170 (the current quality level's).
        public static ShadowmaskMode shadowmaskMode { get { return 0; } set { } }
    }

    public enum ColorSpace { Uninitialized = -1, Gamma = 0, Linear = 1 }

    public static class Graphics
    {
        public static void ExecuteCommandBuffer(Rendering.CommandBuffer buffer) { }
    }

    public sealed class GUIStyle
    {
    }

    public static class GUI
    {
        public static void Label(Rect position, string text) { }
    }

    public sealed class Event
    {
        public static Event current { get { return null; } }
        public EventType type { get { return 0; } }
        public Vector2 mousePosition { get { return default(Vector2); } }
        public Vector2 delta { get { return default(Vector2); } }
        public void Use() { }
    }

    public enum EventType { MouseDown = 0, MouseUp = 1, MouseDrag = 3, Repaint = 7 }
}

namespace UnityEngine.Rendering
{
    // Runtime/Export/Graphics/GraphicsEnums.cs (namespace UnityEngine.Rendering): 6000.0.78f1 line 1381,
    // 2022.3.76f1 line 1348.
    public enum ShadowCastingMode { Off = 0, On = 1, TwoSided = 2, ShadowsOnly = 3 }

    public enum GraphicsDeviceType { Direct3D11 = 2, Metal = 16, Direct3D12 = 18, Vulkan = 21 }

    // Runtime/Export/RenderPipeline/RenderPipelineAsset.cs (6000.0.78f1 line 76, 2022.3.76f1 line 68):
    // the SubShader "RenderPipeline" tag value the pipeline selects ("UniversalPipeline" for URP).
    public abstract class RenderPipelineAsset : ScriptableObject
    {
        public virtual string renderPipelineShaderTag { get { return null; } }
    }

    // Runtime/Export/Graphics/GraphicsSettings.bindings.cs: currentRenderPipeline 2022.3.76f1 line 44 /
    // 6000.0.78f1 line 75, defaultRenderPipeline line 58 / 92. Unity's current pipeline is the quality
    // level's (QualitySettings.renderPipeline) else the default; the stand-in has no quality levels.
    public sealed class GraphicsSettings : Object
    {
        private static RenderPipelineAsset standinDefault;
        public static RenderPipelineAsset currentRenderPipeline { get { return standinDefault; } }
        public static RenderPipelineAsset defaultRenderPipeline { get { return standinDefault; } set { standinDefault = value; } }
    }

    // Runtime/Export/RenderPipeline/RenderPipelineManager.cs (6000.0.78f1 line 39, 2022.3.76f1 line 40);
    // OnActiveRenderPipelineTypeChanged (line 73 / 70) is what the engine calls when the type changes.
    public static class RenderPipelineManager
    {
        public static event Action activeRenderPipelineTypeChanged;
        internal static void OnActiveRenderPipelineTypeChanged()
        {
            if (activeRenderPipelineTypeChanged != null) activeRenderPipelineTypeChanged();
        }
    }

    public class CommandBuffer : IDisposable
    {
        public CommandBuffer() { }
        public string name { get { return null; } set { } }
        public void Clear() { }
        public void IssuePluginEventAndData(IntPtr callback, int eventID, IntPtr data) { }
        public void Release() { }
        public void Dispose() { }
    }
}
