// Stand-in (declarations only) of the NUnit 3.5 members the package's tests use (Unity Test Framework
// ships NUnit 3.5). See ../README.md.
#pragma warning disable 1591
using System;

namespace NUnit.Framework
{
    public delegate void TestDelegate();

    [AttributeUsage(AttributeTargets.Method, AllowMultiple = false, Inherited = true)]
    public class TestAttribute : Attribute { }

    public class Assert
    {
        public static void AreEqual(object expected, object actual) { }
        public static void AreEqual(int expected, int actual) { }
        public static void IsTrue(bool condition) { }
        public static void IsFalse(bool condition) { }
        public static void IsNull(object anObject) { }
        public static void IsNotNull(object anObject) { }
        public static void IsNotNull(object anObject, string message, params object[] args) { }
        public static void Greater(int arg1, int arg2) { }
        // NUnit 3.5 Assert (Assert.Comparisons.cs / Assert.Equality.cs / Assert.Conditions.cs): the
        // overloads with a message and by argument type.
        public static void AreEqual(int expected, int actual, string message, params object[] args) { }
        public static void IsFalse(bool condition, string message, params object[] args) { }
        public static void IsTrue(bool condition, string message, params object[] args) { }
        public static void Greater(long arg1, long arg2) { }
        public static void Greater(float arg1, float arg2, string message, params object[] args) { }
        public static void Less(int arg1, int arg2, string message, params object[] args) { }
        public static void Ignore(string message) { }
        public static TActual Throws<TActual>(TestDelegate code) where TActual : Exception { return null; }
    }

    public class StringAssert
    {
        public static void StartsWith(string expected, string actual) { }
    }
}
