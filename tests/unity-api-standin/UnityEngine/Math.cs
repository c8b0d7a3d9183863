// Stand-in (declarations only) of Unity 6 LTS (6000.0) and 2022.3 LTS UnityEngine math structs the package uses. See ../README.md.
#pragma warning disable 1591, 0660, 0661
namespace UnityEngine
{
    public struct Vector2
    {
        public float x;
        public float y;
        public Vector2(float x, float y) { this.x = x; this.y = y; }
        public static Vector2 one { get { return default(Vector2); } }
        public static Vector2 operator /(Vector2 a, float d) { return a; }
        // Runtime/Export/Math/Vector2.cs lines 369 and 379 (6000.0.78f1 and 2022.3.76f1).
        public static bool operator ==(Vector2 lhs, Vector2 rhs) { return lhs.x == rhs.x && lhs.y == rhs.y; }
        public static bool operator !=(Vector2 lhs, Vector2 rhs) { return !(lhs == rhs); }
    }

    public struct Vector2Int
    {
        public Vector2Int(int x, int y) { }
        public int x { get { return 0; } set { } }
        public int y { get { return 0; } set { } }
    }

    public struct Vector3
    {
        public float x;
        public float y;
        public float z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
        public static Vector3 one { get { return default(Vector3); } }
        // Runtime/Export/Math/Vector3.cs line 425 (6000.0.78f1 and 2022.3.76f1).
        public static Vector3 zero { get { return default(Vector3); } }
        public static Vector3 operator +(Vector3 a, Vector3 b) { return a; }
        public static Vector3 operator -(Vector3 a) { return a; }
    }

    public struct Vector4
    {
        public float x;
        public float y;
        public float z;
        public float w;
        public Vector4(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
    }

    public struct Quaternion
    {
        public static Quaternion identity { get { return default(Quaternion); } }
        public static Quaternion Euler(float x, float y, float z) { return default(Quaternion); }
        public static Quaternion LookRotation(Vector3 forward) { return default(Quaternion); }
    }

    public struct Matrix4x4
    {
        public static Matrix4x4 identity { get { return default(Matrix4x4); } }
    }

    public struct Color
    {
        // Runtime/Export/Math/Color.cs line 42 (6000.0.78f1 and 2022.3.76f1).
        public Color(float r, float g, float b) { }
        public static Color white { get { return default(Color); } }
    }

    public struct Bounds
    {
        public Vector3 size { get { return default(Vector3); } set { } }
    }

    public struct Rect
    {
        public Rect(float x, float y, float width, float height) { }
        public float x { get { return 0f; } set { } }
        public float yMax { get { return 0f; } set { } }
        public float width { get { return 0f; } set { } }
        public bool Contains(Vector2 point) { return false; }
    }

    // Runtime/Export/Hashing/Hash128.bindings.cs line 69 (both versions): Compute(string).
    // Runtime/Export/Hashing/Hash128.bindings.cs, identical in 6000.0.78f1 and 2022.3.76f1: Compute line 69,
    // operator == and != lines 259 and 264 (with Equals and GetHashCode overridden).
    // The fields u64_0 and u64_1 are Unity's (lines 35-36); Compute here is two FNV-1a hashes of the
    // string's UTF-16 code units, not Unity's SpookyHash: equal strings, equal hashes, as Unity's.
    public struct Hash128
    {
        internal ulong u64_0;
        internal ulong u64_1;
        public static Hash128 Compute(string data)
        {
            ulong a = 14695981039346656037UL, b = 0x9e3779b97f4a7c15UL;
            foreach (char c in data)
            {
                a = (a ^ c) * 1099511628211UL;
                b = (b ^ c) * 1099511628211UL;
            }
            return new Hash128 { u64_0 = a, u64_1 = b };
        }
        public static bool operator ==(Hash128 hash1, Hash128 hash2) { return hash1.u64_0 == hash2.u64_0 && hash1.u64_1 == hash2.u64_1; }
        public static bool operator !=(Hash128 hash1, Hash128 hash2) { return !(hash1 == hash2); }
        public override bool Equals(object obj) { return obj is Hash128 && this == (Hash128)obj; }
        public override int GetHashCode() { return u64_0.GetHashCode() ^ u64_1.GetHashCode(); }
    }
}
