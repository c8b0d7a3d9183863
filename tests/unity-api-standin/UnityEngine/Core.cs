// Stand-in (declarations only) of Unity 6 LTS (6000.0) and 2022.3 LTS UnityEngine core types the package uses. See ../README.md.
#pragma warning disable 1591
using System;
using System.Collections.Generic;

namespace UnityEngine
{
    public class Object
    {
        // Stand-in state (not Unity's): set by DestroyImmediate, read by operator == as Unity reads whether
        // the native object is alive (UnityEngineObject.bindings.cs, CompareBaseObjects: 2022.3.76f1
        // line 131, 6000.0.78f1 line 135), so that a destroyed object compares equal to null.
        internal bool standinDestroyed;

        public string name { get { return null; } set { } }
        public HideFlags hideFlags { get { return 0; } set { } }
        public static void Destroy(Object obj) { }
        // The same file: 2022.3.76f1 line 441, 6000.0.78f1 line 454 (the object is gone at once).
        public static void DestroyImmediate(Object obj) { if (obj != null) obj.standinDestroyed = true; }
        public static void DontDestroyOnLoad(Object target) { }
        // Runtime/Export/Scripting/UnityEngineObject.bindings.cs: FindObjectOfType is obsolete in 6000.0.78f1
        // (line 568, a warning: declared so here, so that the package's warnings-as-errors build catches it);
        // FindFirstObjectByType (6000.0.78f1 line 580, 2022.3.76f1 line 539) and FindObjectsByType (line 549 / 511).
        [Obsolete("Object.FindObjectOfType has been deprecated. Use Object.FindFirstObjectByType instead or if finding any instance is acceptable the faster Object.FindAnyObjectByType", false)]
        public static T FindObjectOfType<T>() where T : Object { return null; }
        public static T FindFirstObjectByType<T>() where T : Object { return null; }
        public static T[] FindObjectsByType<T>(FindObjectsSortMode sortMode) where T : Object { return null; }
        // The same file: GetHashCode and Equals 2022.3.76f1 lines 106 and 114 (6000.0.78f1: 110, 118),
        // operator bool line 126 (130), operator == and != lines 623 and 625 (666, 668).
        public override int GetHashCode() { return base.GetHashCode(); }
        public override bool Equals(object other) { return CompareBaseObjects(this, other as Object) && (other == null || other is Object); }
        public static implicit operator bool(Object exists) { return !CompareBaseObjects(exists, null); }
        public static bool operator ==(Object x, Object y) { return CompareBaseObjects(x, y); }
        public static bool operator !=(Object x, Object y) { return !CompareBaseObjects(x, y); }
        static bool CompareBaseObjects(Object lhs, Object rhs)
        {
            bool lhsNull = ReferenceEquals(lhs, null) || lhs.standinDestroyed;
            bool rhsNull = ReferenceEquals(rhs, null) || rhs.standinDestroyed;
            if (lhsNull || rhsNull)
                return lhsNull && rhsNull;
            return ReferenceEquals(lhs, rhs);
        }
    }

    // Runtime/Export/Scripting/UnityEngineObject.bindings.cs line 55 (6000.0.78f1) / 53 (2022.3.76f1).
    public enum FindObjectsSortMode { None = 0, InstanceID = 1 }

    [Flags]
    public enum HideFlags { None = 0, HideInHierarchy = 1, HideInInspector = 2, DontSaveInEditor = 4, NotEditable = 8, DontSaveInBuild = 16, DontUnloadUnusedAsset = 32, DontSave = 52, HideAndDontSave = 61 }

    public class ScriptableObject : Object
    {
        public static T CreateInstance<T>() where T : ScriptableObject { return null; }
    }

    // Runtime/Export/Scripting/Component.bindings.cs: gameObject line 26, GetComponent<T> line 42 (both
    // versions): the component of that type on the same GameObject (GameObject.AddComponent attaches one).
    public class Component : Object
    {
        internal GameObject standinGameObject;

        public Transform transform { get { return null; } }
        public GameObject gameObject { get { return standinGameObject; } }
        public T GetComponent<T>() { return standinGameObject != null ? standinGameObject.GetComponent<T>() : default(T); }
    }

    public class Behaviour : Component
    {
        public bool enabled { get { return false; } set { } }
        // Runtime/Export/Scripting/Behaviour.bindings.cs line 21 (both versions).
        public bool isActiveAndEnabled { get { return false; } }
    }

    public class MonoBehaviour : Behaviour
    {
    }

    // Runtime/Export/Scripting/GameObject.bindings.cs: GetComponent<T> line 30 (both versions),
    // AddComponent<T> 2022.3.76f1 line 237 / 6000.0.78f1 line 243: the stand-in keeps the components
    // added (no RequireComponent, no messages such as Awake or OnEnable).
    public sealed class GameObject : Object
    {
        private readonly List<Component> standinComponents = new List<Component>();

        public GameObject(string name) { }
        public GameObject(string name, params Type[] components) { }
        public Transform transform { get { return null; } }
        public T AddComponent<T>() where T : Component
        {
            var c = (T)Activator.CreateInstance(typeof(T), true);
            c.standinGameObject = this;
            standinComponents.Add(c);
            return c;
        }
        public T GetComponent<T>()
        {
            foreach (Component c in standinComponents)
                if (c is T && c != null)
                    return (T)(object)c;
            return default(T);
        }
        public static GameObject CreatePrimitive(PrimitiveType type) { return null; }
        // Runtime/Export/Scripting/GameObject.bindings.cs: GetComponent(Type) line 39 (both versions),
        // AddComponent(Type) 6000.0.78f1 line 238 / 2022.3.76f1 line 232, layer line 275 / 268.
        public Component GetComponent(Type type) { return null; }
        public Component AddComponent(Type componentType) { return null; }
        public int layer { get { return 0; } set { } }
    }

    // Runtime/Export/Scripting/LayerMask.bindings.cs: struct line 16, LayerToName line 44 (both versions).
    public struct LayerMask
    {
        public static string LayerToName(int layer) { return null; }
    }

    public enum PrimitiveType { Sphere = 0, Capsule = 1, Cylinder = 2, Cube = 3, Plane = 4, Quad = 5 }

    public class Transform : Component
    {
        public Vector3 position { get { return default(Vector3); } set { } }
        public Quaternion rotation { get { return default(Quaternion); } set { } }
        public Vector3 localScale { get { return default(Vector3); } set { } }
        // Runtime/Transform/ScriptBindings/Transform.bindings.cs (both versions): localPosition line 29,
        // localRotation line 60, SetParent(Transform, bool) line 106.
        public Vector3 localPosition { get { return default(Vector3); } set { } }
        public Quaternion localRotation { get { return default(Quaternion); } set { } }
        public void SetParent(Transform parent, bool worldPositionStays) { }
        public Vector3 lossyScale { get { return default(Vector3); } }
        // Runtime/Transform/ScriptBindings/Transform.bindings.cs lines 48-54 (both versions).
        public Vector3 right { get { return default(Vector3); } set { } }
        public Vector3 up { get { return default(Vector3); } set { } }
        public Vector3 forward { get { return default(Vector3); } set { } }
        public void LookAt(Vector3 worldPosition) { }
    }

    public static class Application
    {
        public static string streamingAssetsPath { get { return null; } }
        public static bool isPlaying { get { return false; } }
    }

    public static class Debug
    {
        public static void Log(object message) { }
        public static void LogError(object message, Object context) { }
        public static void LogWarning(object message) { }
        // Runtime/Export/Debug/Debug.bindings.cs: 6000.0.78f1 line 216, 2022.3.76f1 line 195.
        public static void LogWarning(object message, Object context) { }
        public static void LogException(Exception exception) { }
    }

    public static class Time
    {
        public static float deltaTime { get { return 0f; } }
    }

    public static class Mathf
    {
        public const float Deg2Rad = 0.0174532924f;
        public static float Sin(float f) { return 0f; }
        public static float Cos(float f) { return 0f; }
        public static float Abs(float f) { return 0f; }
        public static int Min(int a, int b) { return 0; }
        public static float Clamp(float value, float min, float max) { return 0f; }
        public static float Repeat(float t, float length) { return 0f; }
    }

    public static class SystemInfo
    {
        public static int maxTextureArraySlices { get { return 0; } }
        public static Rendering.GraphicsDeviceType graphicsDeviceType { get { return 0; } }
    }

    public static class Resources
    {
        public static T GetBuiltinResource<T>(string path) where T : Object { return null; }
    }

    public enum LogType { Error = 0, Assert = 1, Warning = 2, Log = 3, Exception = 4 }
}

namespace UnityEngine.SceneManagement
{
    public struct Scene
    {
    }
}
