// Stand-in (declarations only) of Unity 6 LTS (6000.0) and 2022.3 LTS UnityEditor members the package uses. See ../README.md.
#pragma warning disable 1591
using System;
using System.Collections.Generic;
using UnityEngine;
using Object = UnityEngine.Object;

// The runtime-logic test (tests/unity-runtime-logic) reads what the stand-in records, and plays the
// Editor's part (its next update); the package's assemblies see none of it.
[assembly: System.Runtime.CompilerServices.InternalsVisibleTo("abtf_runtime_logic_test")]

namespace UnityEditor
{
    public class Editor : ScriptableObject
    {
        public Object target { get { return null; } set { } }
        public Object[] targets { get { return null; } }
        public SerializedObject serializedObject { get { return null; } }
        public virtual void OnInspectorGUI() { }
        public virtual bool HasPreviewGUI() { return false; }
        public virtual void OnInteractivePreviewGUI(Rect r, GUIStyle background) { }
        public void Repaint() { }
    }

    [AttributeUsage(AttributeTargets.Class, AllowMultiple = true, Inherited = false)]
    public sealed class CustomEditor : Attribute { public CustomEditor(Type inspectedType) { } }

    [AttributeUsage(AttributeTargets.Method, AllowMultiple = true)]
    public sealed class MenuItem : Attribute { public MenuItem(string itemName) { } }

    public sealed class SerializedObject : IDisposable
    {
        public void Update() { }
        public bool ApplyModifiedProperties() { return false; }
        public SerializedProperty FindProperty(string propertyPath) { return null; }
        public void Dispose() { }
    }

    public sealed class SerializedProperty
    {
        public bool boolValue { get { return false; } set { } }
    }

    public enum MessageType { None = 0, Info = 1, Warning = 2, Error = 3 }

    public sealed class EditorGUILayout
    {
        public static bool PropertyField(SerializedProperty property, params GUILayoutOption[] options) { return false; }
        // Editor/Mono/EditorGUILayout.cs: 6000.0.78f1 line 2075, 2022.3.76f1 line 2068.
        public static bool PropertyField(SerializedProperty property, bool includeChildren, params GUILayoutOption[] options) { return false; }
        public static void HelpBox(string message, MessageType type) { }
    }

    public sealed class GUILayoutOption { }

    public class EditorGUI
    {
        public static void BeginChangeCheck() { }
        public static bool EndChangeCheck() { return false; }
    }

    public sealed class EditorUtility
    {
        public static void DisplayProgressBar(string title, string info, float progress) { }
        public static void ClearProgressBar() { }
        // Editor/Mono/EditorUtility.bindings.cs: 6000.0.78f1 line 188, 2022.3.76f1 line 186.
        public static bool DisplayCancelableProgressBar(string title, string info, float progress) { return false; }
        public static bool DisplayDialog(string title, string message, string ok) { return false; }
        public static void CompressTexture(Texture2D texture, TextureFormat format, TextureCompressionQuality quality) { }
        // Editor/Mono/EditorUtility.bindings.cs: 6000.0.78f1 line 123, 2022.3.76f1 line 122.
        public static void SetDirty(Object target) { }
    }

    public enum TextureCompressionQuality { Fast = 0, Normal = 50, Best = 100 }

    public sealed class AssetDatabase
    {
        // Modules/AssetDatabase/Editor/ScriptBindings/AssetDatabase.bindings.cs (6000.0.78f1 line 999,
        // 2022.3.76f1 line 905).
        public static void RegisterCustomDependency(string dependency, Hash128 hashOfValue) { standinRegistered.Add(new KeyValuePair<string, Hash128>(dependency, hashOfValue)); }
        // The same file: 6000.0.78f1 line 397, 2022.3.76f1 line 316.
        public static void Refresh() { standinRefreshes++; }
        // Stand-in records (not Unity's): every RegisterCustomDependency call in order, and how many
        // Refresh calls came.
        internal static readonly List<KeyValuePair<string, Hash128>> standinRegistered = new List<KeyValuePair<string, Hash128>>();
        internal static int standinRefreshes;
        public static string[] FindAssets(string filter, string[] searchInFolders) { return null; }
        public static string GUIDToAssetPath(string guid) { return null; }
        public static T LoadAssetAtPath<T>(string assetPath) where T : Object { return null; }
        // Modules/AssetDatabase/Editor/ScriptBindings/AssetDatabase.bindings.cs: GetAssetPath 6000.0.78f1
        // line 315 / 2022.3.76f1 line 239, LoadAllAssetsAtPath line 394 / 307.
        public static string GetAssetPath(Object assetObject) { return null; }
        public static Object[] LoadAllAssetsAtPath(string assetPath) { return null; }
        public static void ImportAsset(string path, ImportAssetOptions options) { }
        public static bool DeleteAsset(string path) { return false; }
        // The same file: 6000.0.78f1 line 301, 2022.3.76f1 line 226.
        public static void CreateAsset(Object asset, string path) { }
    }

    [Flags]
    public enum ImportAssetOptions { Default = 0, ForceUpdate = 1, ForceSynchronousImport = 8 }

    public class AssetImporter : Object
    {
        public string assetPath { get { return null; } }
        public static AssetImporter GetAtPath(string path) { return null; }
        // Editor/Mono/AssetPipeline/AssetImporter.bindings.cs: 6000.0.78f1 line 116, 2022.3.76f1 line 113.
        public void SaveAndReimport() { }
    }

    // Editor/Mono/EditorApplication.cs (update: 6000.0.78f1 line 189, 2022.3.76f1 line 180; delayCall: line
    // 208 / 199) and EditorApplication.bindings.cs line 303 (both).
    public sealed partial class EditorApplication
    {
        public delegate void CallbackFunction();
        public static CallbackFunction update;
        public static CallbackFunction delayCall;
        public static void QueuePlayerLoopUpdate() { }
        // EditorApplication.cs line 398 / 394: what the Editor's next update calls; delayCall is emptied
        // before the calls run, so a call queued by one of them waits for the update after.
        internal static void Internal_CallDelayFunctions()
        {
            CallbackFunction delay = delayCall;
            delayCall = null;
            if (delay != null) delay();
        }
    }

    // Editor/Mono/EditorAssemblies.cs line 30 (both versions).
    [AttributeUsage(AttributeTargets.Class)]
    public class InitializeOnLoadAttribute : Attribute { }

    // Editor/Mono/StaticEditorFlags.cs line 11 (both versions; ContributeGI, which LightmapStatic became).
    [Flags]
    public enum StaticEditorFlags { ContributeGI = 1 }

    // Editor/Mono/GameObjectUtility.bindings.cs line 18 (both versions).
    public sealed partial class GameObjectUtility
    {
        public static void SetStaticEditorFlags(GameObject go, StaticEditorFlags flags) { }
    }

    // Editor/Mono/GI/Lightmapping.bindings.cs: class 6000.0.78f1 line 80 / 2022.3.76f1 line 115, lightingSettings
    // line 470 / 512 (the active scene's; its getter throws where none is assigned).
    public static partial class Lightmapping
    {
        public static LightingSettings lightingSettings { get { return null; } set { } }
    }

    public sealed class Selection
    {
        public static Object activeObject { get { return null; } set { } }
        // Editor/Mono/Selection/Selection.bindings.cs (2022.3.76f1: Editor/Mono/Selection.bindings.cs):
        // gameObjects line 60, activeGameObject line 67.
        public static GameObject[] gameObjects { get { return null; } }
        public static GameObject activeGameObject { get { return null; } set { } }
    }

    public class PreviewRenderUtility
    {
        public PreviewRenderUtility() { }
        public Camera camera { get { return null; } }
        public Light[] lights { get { return null; } }
        public void BeginPreview(Rect r, GUIStyle previewBackground) { }
        public void DrawMesh(Mesh mesh, Matrix4x4 matrix, Material mat, int subMeshIndex) { }
        public void Render(bool allowScriptableRenderPipeline = false, bool updatefov = true) { }
        public void EndAndDrawPreview(Rect r) { }
        public void Cleanup() { }
    }

    public abstract class ShaderGUI
    {
        public virtual void OnGUI(MaterialEditor materialEditor, MaterialProperty[] properties) { }
    }

    public class MaterialEditor : Editor
    {
        public void PropertiesDefaultGUI(MaterialProperty[] props) { }
    }

    public sealed class MaterialProperty { }
}

namespace UnityEditor.AssetImporters
{
    public abstract class ScriptedImporter : AssetImporter
    {
        public abstract void OnImportAsset(AssetImportContext ctx);
    }

    [AttributeUsage(AttributeTargets.Class, Inherited = false)]
    public class ScriptedImporterAttribute : Attribute
    {
        public ScriptedImporterAttribute(int version, string ext) { }
    }

    public class AssetImportContext
    {
        public string assetPath { get { return null; } }
        public void AddObjectToAsset(string identifier, Object obj) { }
        public void SetMainObject(Object obj) { }
        public void LogImportError(string msg, Object obj = null) { }
        public void LogImportWarning(string msg, Object obj = null) { }
        // Editor/Mono/AssetPipeline/AssetImportContext.bindings.cs (6000.0.78f1 line 160,
        // 2022.3.76f1 line 158).
        public void DependsOnCustomDependency(string dependency) { }
        // Editor/Mono/AssetPipeline/AssetImportContext.bindings.cs line 60 (6000.0.78f1 and 2022.3.76f1).
        public void DependsOnSourceAsset(string path) { }
    }

    // Modules/AssetPipelineEditor/ImportSettings/AssetImporterEditor.cs, identical in 6000.0.78f1 and
    // 2022.3.76f1: assetTarget line 123 (protected internal), useAssetDrawPreview line 334 (protected
    // virtual, true), ApplyRevertGUI line 620 (protected void).
    public abstract class AssetImporterEditor : Editor
    {
        protected internal Object assetTarget { get { return null; } }
        protected virtual bool useAssetDrawPreview { get { return true; } }
        public virtual void OnDisable() { }
        protected void ApplyRevertGUI() { }
    }

    public abstract class ScriptedImporterEditor : AssetImporterEditor
    {
    }
}

namespace UnityEditor.SceneManagement
{
    public enum NewSceneSetup { EmptyScene = 0, DefaultGameObjects = 1 }
    public enum NewSceneMode { Single = 0, Additive = 1 }

    public sealed class EditorSceneManager
    {
        public static UnityEngine.SceneManagement.Scene NewScene(NewSceneSetup setup, NewSceneMode mode) { return default(UnityEngine.SceneManagement.Scene); }
        // Editor/Mono/EditorSceneManager.bindings.cs line 233 (6000.0.78f1 and 2022.3.76f1).
        public static void MarkAllScenesDirty() { }
    }
}
