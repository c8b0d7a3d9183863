// Stand-in (declarations only) of Unity 6 LTS (6000.0) and 2022.3 LTS Unity.Collections members the package uses. See ../README.md.
#pragma warning disable 1591
using System;

namespace Unity.Collections
{
    public struct NativeArray<T> : IDisposable where T : struct
    {
        public int Length { get { return 0; } }
        public static void Copy(T[] src, NativeArray<T> dst, int length) { }
        public void Dispose() { }
    }
}

namespace Unity.Collections.LowLevel.Unsafe
{
    public static class NativeArrayUnsafeUtility
    {
        public static unsafe void* GetUnsafePtr<T>(this NativeArray<T> nativeArray) where T : struct { return null; }
    }
}
