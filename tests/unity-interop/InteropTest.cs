// The package's C# interop (unity-package/Runtime/Interop, Runtime/Core) against the real libabtf.so,
// under mono. Built and run by `cargo xtask unity-check` (xtask/src/unity/csharp.rs):
//   mono abtf_interop_test.exe FIXTURE_DIR
// FIXTURE_DIR holds the C ABI test's fixtures (valid, lz4-mips, corrupt-layer, corrupt-header,
// truncated .abtf), gradient.abtf and expected.txt: the values the Rust library gives on them through
// its Rust API (xtask/src/unity/fixtures.rs), which every C# answer here is compared with.
// Prints one line per failed check and "N passed, M failed" last; exits 1 if any check failed.

using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using System.Runtime.InteropServices;
using System.Threading;
using Abtf;
using Abtf.Interop;

static class InteropTest
{
    static int passed;
    static int failed;
    static string dir;
    static double maxLookupError;
    static double maxEvaluateError;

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

    /// <summary>`action` throws AbtfException with `status` and a native message that starts with
    /// `function` and contains `needle`.</summary>
    static void ExpectError(string what, AbtfStatus status, string function, string needle, Action action)
    {
        try
        {
            action();
            Check(false, what + ": no exception");
        }
        catch (AbtfException e)
        {
            Check(e.Status == status, what + ": status " + e.StatusName + ", expected " + AbtfNative.StatusName(status));
            Check(e.Message.StartsWith(function + ":", StringComparison.Ordinal),
                  what + ": message names " + function + " (got \"" + e.Message + "\")");
            Check(needle == null || e.Message.Contains(needle),
                  what + ": message contains \"" + needle + "\" (got \"" + e.Message + "\")");
        }
        catch (Exception e)
        {
            Check(false, what + ": wrong exception " + e.GetType().Name + ": " + e.Message);
        }
    }

    static string P(string name)
    {
        return Path.Combine(dir, name);
    }

    static float F(string s)
    {
        return float.Parse(s, NumberStyles.Float, CultureInfo.InvariantCulture);
    }

    static bool Close(double a, double b, double tol)
    {
        return Math.Abs(a - b) <= tol;
    }

    static readonly Dictionary<string, string> FileOf = new Dictionary<string, string>
    {
        { "valid", "valid.abtf" },
        { "lz4-mips", "lz4-mips.abtf" },
        { "gradient", "gradient.abtf" },
    };

    static ulong Fnv1a64(byte[] bytes, int count)
    {
        ulong h = 0xcbf29ce484222325UL;
        for (int i = 0; i < count; i++)
        {
            h ^= bytes[i];
            h *= 0x100000001b3UL;
        }
        return h;
    }

    static int Main(string[] args)
    {
        if (args.Length != 1)
        {
            Console.Error.WriteLine("usage: abtf_interop_test.exe FIXTURE_DIR");
            return 2;
        }
        dir = args[0];
        try
        {
            CheckBasics();
            CheckAgainstRust();
            CheckErrors();
            CheckThreads();
            CheckHandles();
            CheckGpuPathOutsideUnity();
            CheckCore();
        }
        catch (Exception e)
        {
            Check(false, "unexpected exception: " + e);
        }
        Console.WriteLine("max |lookup weight − Rust| = " + maxLookupError.ToString("R", CultureInfo.InvariantCulture)
                          + ", max |evaluate − Rust| = " + maxEvaluateError.ToString("R", CultureInfo.InvariantCulture));
        Console.WriteLine(passed + " passed, " + failed + " failed");
        return failed == 0 ? 0 : 1;
    }

    static void CheckBasics()
    {
        Check(AbtfNative.abtf_abi_version() == AbtfNative.AbiVersion && AbtfNative.AbiVersion == 2, "abi version 2");
        Check(Marshal.SizeOf(typeof(AbtfInfo)) == 88, "sizeof(AbtfInfo) == 88 (C layout), got " + Marshal.SizeOf(typeof(AbtfInfo)));
        Check(Marshal.SizeOf(typeof(AbtfLookup)) == 36, "sizeof(AbtfLookup) == 36");
        Check(Marshal.SizeOf(typeof(AbtfSplitLookup)) == 52, "sizeof(AbtfSplitLookup) == 52");
        Check(Marshal.SizeOf(typeof(AbtfLimits)) == 40, "sizeof(AbtfLimits) == 40");
        Check(Marshal.SizeOf(typeof(AbtfUploadDesc)) == 32, "sizeof(AbtfUploadDesc) == 32");
        string[] names = { "ABTF_STATUS_OK", "ABTF_STATUS_NULL_ARGUMENT", "ABTF_STATUS_INVALID_ARGUMENT",
                           "ABTF_STATUS_IO", "ABTF_STATUS_FORMAT", "ABTF_STATUS_CHECKSUM", "ABTF_STATUS_UNSUPPORTED",
                           "ABTF_STATUS_LIMIT", "ABTF_STATUS_OUT_OF_MEMORY", "ABTF_STATUS_PANIC", "ABTF_STATUS_GPU" };
        for (uint i = 0; i < names.Length; i++)
            Check(AbtfNative.StatusName((AbtfStatus)i) == names[i], "status name " + i + " = " + names[i]);
        Check(AbtfNative.StatusName((AbtfStatus)77) == "ABTF_STATUS_UNKNOWN", "unknown status name");
        AbtfLimits l = AbtfFile.DefaultLimits();
        Check(l.maxDimension > 0 && l.maxLayers > 0 && l.maxTotalBytes > 0, "default limits are set");
        Check(l.maxGridNodes == 65536, "default grid-node bound (65536) crosses the ABI, got " + l.maxGridNodes);
    }

    static void CheckAgainstRust()
    {
        var files = new Dictionary<string, AbtfFile>();
        foreach (var kv in FileOf)
            files[kv.Key] = AbtfFile.Open(P(kv.Value));
        int lookups = 0, evaluations = 0, layers = 0;
        foreach (string line in File.ReadAllLines(P("expected.txt")))
        {
            string[] w = line.Split(' ');
            AbtfFile f = files[w[1]];
            string at = line.Length > 60 ? line.Substring(0, 60) + "..." : line;
            switch (w[0])
            {
                case "info":
                {
                    AbtfInfo i = f.Info();
                    uint[] want = new uint[12];
                    for (int k = 0; k < 12; k++)
                        want[k] = uint.Parse(w[2 + k], CultureInfo.InvariantCulture);
                    Check(i.width == want[0] && i.height == want[1], at + ": width/height");
                    Check(i.thetaCount == want[2] && i.phiCount == want[3], at + ": theta/phi counts");
                    Check(i.layerCount == want[4] && i.mipCount == want[5], at + ": layers/mips");
                    Check(i.texelFormat == want[6] && i.bytesPerTexel == want[7], at + ": texel format");
                    Check(i.poleNode == want[8] && i.cosineIncluded == want[9], at + ": pole, cosine flag");
                    Check(i.nodeCount == i.thetaCount * i.phiCount + 1 && i.poleNode == i.nodeCount - 1,
                          at + ": node count, pole node");
                    Check(i.layerBytes == want[10] && i.layerBytesAllMips == want[11], at + ": layer bytes");
                    Check(i.sizeMmWidth == F(w[14]) && i.sizeMmHeight == F(w[15]), at + ": size_mm");
                    Check(i.falloffStrength == F(w[16]) && i.falloffExponent == F(w[17]), at + ": fall-off");
                    Check(i.versionMajor == 1, at + ": version 1");
                    Check(f.LayerSize(0) == (long)i.layerBytes, at + ": LayerSize(0)");
                    break;
                }
                case "theta":
                case "phi":
                {
                    float[] got = w[0] == "theta" ? f.ThetaDegrees() : f.PhiDegrees();
                    bool same = got.Length == w.Length - 2;
                    for (int k = 0; same && k < got.Length; k++)
                        same = got[k] == F(w[2 + k]);
                    Check(same, at + ": angles");
                    break;
                }
                case "name":
                {
                    string json = f.MetadataJson();
                    Check(json.StartsWith("{", StringComparison.Ordinal) && json.Contains("\"" + w[2] + "\""),
                          at + ": metadata JSON names the sample");
                    break;
                }
                case "layer":
                {
                    int layer = int.Parse(w[2]), mip = int.Parse(w[3]), len = int.Parse(w[4]);
                    ulong want = ulong.Parse(w[5], NumberStyles.HexNumber, CultureInfo.InvariantCulture);
                    // A managed buffer larger than needed: only the layer's bytes are written.
                    var buf = new byte[len + 16];
                    for (int k = 0; k < buf.Length; k++)
                        buf[k] = 0xA5;
                    f.ReadLayer(layer, mip, buf);
                    bool tail = true;
                    for (int k = len; k < buf.Length; k++)
                        tail &= buf[k] == 0xA5;
                    Check(f.LayerSize(mip) == len, at + ": LayerSize");
                    Check(Fnv1a64(buf, len) == want, at + ": read_layer bytes equal Rust's (FNV-1a)");
                    Check(tail, at + ": nothing written past the layer");
                    // The same into native memory (what Unity's GetPixelData hands over).
                    IntPtr mem = Marshal.AllocHGlobal(len);
                    try
                    {
                        f.ReadLayer(layer, mip, mem, len);
                        var copy = new byte[len];
                        Marshal.Copy(mem, copy, 0, len);
                        Check(Fnv1a64(copy, len) == want, at + ": read_layer into native memory");
                    }
                    finally
                    {
                        Marshal.FreeHGlobal(mem);
                    }
                    layers++;
                    break;
                }
                case "arraysplit":
                {
                    AbtfArraySplit s = f.ArraySplit(int.Parse(w[2]));
                    Check(s.layersPerArray == uint.Parse(w[3]) && s.arrayCount == uint.Parse(w[4])
                          && s.lastArrayLayers == uint.Parse(w[5]), at + ": array split");
                    AbtfArraySplit one = f.ArraySplit(0);
                    Check(one.arrayCount == 1 && one.lastArrayLayers == f.Info().layerCount, at + ": one array");
                    int per = int.Parse(w[2]);
                    for (int layer = 0; layer < f.Info().layerCount; layer++)
                    {
                        int a, sl;
                        f.LayerLocation(layer, per, out a, out sl);
                        Check(a == layer / per && sl == layer % per, at + ": layer location " + layer);
                    }
                    break;
                }
                case "lookup":
                {
                    var mode = (AbtfInterpolation)uint.Parse(w[2]);
                    AbtfLookup l = f.Lookup(F(w[3]), F(w[4]), F(w[5]), mode);
                    bool ok = l.count == uint.Parse(w[6]);
                    for (int s = 0; s < 4; s++)
                    {
                        ok &= l.Layer(s) == uint.Parse(w[7 + s]);
                        double e = Math.Abs(l.Weight(s) - F(w[11 + s]));
                        maxLookupError = Math.Max(maxLookupError, e);
                        ok &= e <= 1e-7;
                    }
                    Check(ok, at + ": lookup equals Rust's");
                    lookups++;
                    break;
                }
                case "split":
                {
                    var mode = (AbtfInterpolation)uint.Parse(w[2]);
                    AbtfSplitLookup l = f.LookupSplit(F(w[4]), F(w[5]), F(w[6]), mode, int.Parse(w[3]));
                    bool ok = l.count == uint.Parse(w[7]);
                    for (int s = 0; s < 4; s++)
                    {
                        ok &= l.Array(s) == uint.Parse(w[8 + s]) && l.Slice(s) == uint.Parse(w[12 + s]);
                        ok &= Math.Abs(l.Weight(s) - F(w[16 + s])) <= 1e-7;
                    }
                    Check(ok, at + ": split lookup equals Rust's");
                    break;
                }
                case "evaluate":
                case "evaluatef":
                {
                    var mode = (AbtfInterpolation)uint.Parse(w[2]);
                    float u = F(w[3]), v = F(w[4]);
                    float[] light = { F(w[5]), F(w[6]), F(w[7]) };
                    float[] view = { F(w[8]), F(w[9]), F(w[10]) };
                    float[] rgb;
                    int o = 11;
                    if (w[0] == "evaluatef")
                    {
                        rgb = f.Evaluate(u, v, light, view, mode, new AbtfFalloff(F(w[11]), F(w[12])));
                        o = 13;
                    }
                    else
                    {
                        rgb = f.Evaluate(u, v, light, view, mode);
                    }
                    bool ok = true;
                    for (int c = 0; c < 3; c++)
                    {
                        double e = Math.Abs(rgb[c] - F(w[o + c]));
                        maxEvaluateError = Math.Max(maxEvaluateError, e);
                        ok &= e <= 1e-6;
                    }
                    Check(ok, at + ": evaluate equals Rust's (" + rgb[0] + ", " + rgb[1] + ", " + rgb[2] + ")");
                    evaluations++;
                    break;
                }
                default:
                    Check(false, "unknown expected.txt line: " + at);
                    break;
            }
        }
        Check(lookups >= 100 && evaluations >= 200 && layers >= 30,
              "expected.txt covered " + lookups + " lookups, " + evaluations + " evaluations, " + layers + " layer reads");
        // Below the horizon: no taps and exactly black, not an error.
        AbtfFile g = files["gradient"];
        AbtfLookup below = g.Lookup(0.2f, 0.1f, -1f, AbtfInterpolation.Bilinear);
        Check(below.count == 0 && below.Weight(0) == 0f, "a light below the horizon has no taps");
        float[] black = g.Evaluate(0.5f, 0.5f, new[] { 0.2f, 0.1f, -1f }, new[] { 0f, 0f, 1f }, AbtfInterpolation.Bilinear);
        Check(black[0] == 0f && black[1] == 0f && black[2] == 0f, "a light below the horizon is black");
        // The decode cache is bounded per file; with no cache at all evaluation gives the same values.
        float[] lit = { 0.3f, 0.2f, 0.9f }, up = { 0f, 0f, 1f };
        float[] cached = g.Evaluate(0.4f, 0.6f, lit, up, AbtfInterpolation.Bilinear);
        Check(g.SetDecodeCacheBudget(0) == 1UL << 30, "the default decode-cache budget is 1 GiB");
        float[] uncached = g.Evaluate(0.4f, 0.6f, lit, up, AbtfInterpolation.Bilinear);
        Check(uncached[0] == cached[0] && uncached[1] == cached[1] && uncached[2] == cached[2],
              "evaluation without a cache gives the same values");
        Check(g.SetDecodeCacheBudget(1UL << 20) == 0, "the budget reads back");
        foreach (AbtfFile f in files.Values)
            f.Dispose();
    }

    static void CheckErrors()
    {
        // The loader refuses a PCA's coefficient slices as colours, with a message saying what to do.
        Check(AbtfTexelFormats.Colour(3) == AbtfTexelFormat.Rgba16Float, "texel format 3 is a colour");
        foreach (uint pca in new uint[] { AbtfTexelFormats.PcaHalf, AbtfTexelFormats.PcaUnorm8, 99u })
        {
            try
            {
                AbtfTexelFormats.Colour(pca);
                Check(false, "texel format " + pca + " is refused");
            }
            catch (AbtfException e)
            {
                Check(e.Status == AbtfStatus.Unsupported, "texel format " + pca + ": UNSUPPORTED");
                Check(pca == 99u ? e.Message.Contains("unknown") : e.Message.Contains("PCA") && e.Message.Contains("abtf convert"),
                      "texel format " + pca + ": the message says why (got \"" + e.Message + "\")");
            }
        }
        string valid = P("valid.abtf");
        ExpectError("missing file", AbtfStatus.Io, "abtf_open", "does-not-exist",
                    () => AbtfFile.Open(valid + ".does-not-exist"));
        ExpectError("NULL path", AbtfStatus.NullArgument, "abtf_open", "NULL", () => AbtfFile.Open(null));
        ExpectError("truncated file", AbtfStatus.Format, "abtf_open", null, () => AbtfFile.Open(P("truncated.abtf")));
        try
        {
            AbtfFile.Open(P("corrupt-header.abtf"));
            Check(false, "corrupt header: no exception");
        }
        catch (AbtfException e)
        {
            Check(e.Status == AbtfStatus.Checksum || e.Status == AbtfStatus.Format,
                  "corrupt header is CHECKSUM or FORMAT (got " + e.StatusName + ")");
            Check(e.Message.StartsWith("abtf_open:", StringComparison.Ordinal), "corrupt header: native message");
        }
        AbtfLimits limits = AbtfFile.DefaultLimits();
        limits.maxDimension = 4;
        ExpectError("limits", AbtfStatus.Limit, "abtf_open_with_limits", "width 8", () => AbtfFile.Open(valid, limits));

        using (AbtfFile corrupt = AbtfFile.Open(P("corrupt-layer.abtf")))
        {
            var buf = new byte[corrupt.LayerSize(0)];
            for (int i = 0; i < buf.Length; i++)
                buf[i] = 0x5A;
            ExpectError("corrupt layer", AbtfStatus.Checksum, "abtf_read_layer", "layer 4 mip 0",
                        () => corrupt.ReadLayer(4, 0, buf));
            bool zero = true;
            foreach (byte b in buf)
                zero &= b == 0;
            Check(zero, "a layer that fails its checksum leaves the managed buffer zeroed");
            corrupt.ReadLayer(3, 0, buf);
            Check(true, "the other layers of a corrupt file still read");
        }

        using (AbtfFile f = AbtfFile.Open(valid))
        {
            long size = f.LayerSize(0);
            ExpectError("short buffer", AbtfStatus.InvalidArgument, "abtf_read_layer", null,
                        () => f.ReadLayer(0, 0, new byte[size - 1]));
            ExpectError("NULL buffer", AbtfStatus.NullArgument, "abtf_read_layer", null,
                        () => f.ReadLayer(0, 0, (byte[])null));
            ExpectError("layer out of range", AbtfStatus.InvalidArgument, "abtf_read_layer", null,
                        () => f.ReadLayer(10, 0, new byte[size]));
            ExpectError("negative layer", AbtfStatus.InvalidArgument, "abtf_read_layer", null,
                        () => f.ReadLayer(-1, 0, new byte[size]));
            ExpectError("mip out of range", AbtfStatus.InvalidArgument, "abtf_layer_size", "mip 5",
                        () => f.LayerSize(5));
            ExpectError("zero light", AbtfStatus.InvalidArgument, "abtf_lookup", null,
                        () => f.Lookup(0f, 0f, 0f, AbtfInterpolation.Bilinear));
            ExpectError("NaN light", AbtfStatus.InvalidArgument, "abtf_lookup", null,
                        () => f.Lookup(float.NaN, 0f, 1f, AbtfInterpolation.Nearest));
            ExpectError("unknown mode", AbtfStatus.InvalidArgument, "abtf_lookup", null,
                        () => f.Lookup(0f, 0f, 1f, (AbtfInterpolation)7));
            float[] up = { 0f, 0f, 1f };
            ExpectError("infinite u", AbtfStatus.InvalidArgument, "abtf_evaluate", null,
                        () => f.Evaluate(float.PositiveInfinity, 0f, up, up, AbtfInterpolation.Bilinear));
            ExpectError("zero view", AbtfStatus.InvalidArgument, "abtf_evaluate", null,
                        () => f.Evaluate(0f, 0f, up, new[] { 0f, 0f, 0f }, AbtfInterpolation.Bilinear));
            ExpectError("NULL light", AbtfStatus.NullArgument, "abtf_evaluate", null,
                        () => f.Evaluate(0f, 0f, null, up, AbtfInterpolation.Bilinear));
            ExpectError("fall-off out of range", AbtfStatus.InvalidArgument, "abtf_evaluate_with_falloff", null,
                        () => f.Evaluate(0f, 0f, up, up, AbtfInterpolation.Bilinear, new AbtfFalloff(1.5f, 1f)));
            ExpectError("layer location out of range", AbtfStatus.InvalidArgument, "abtf_layer_location", null,
                        () => { int a, s; f.LayerLocation(10, 4, out a, out s); });
            // The raw binding with a short angle capacity: an error with the message, outputs zeroed.
            var theta = new float[] { 9f, 9f };
            var phi = new float[3];
            AbtfStatus st = AbtfNative.abtf_get_angles(f.Handle, theta, 2, phi, 3);
            Check(st == AbtfStatus.InvalidArgument, "short angle capacity is INVALID_ARGUMENT");
            Check(AbtfNative.LastErrorMessage().StartsWith("abtf_get_angles:", StringComparison.Ordinal),
                  "short angle capacity: native message");
            Check(theta[0] == 0f && theta[1] == 0f, "short angle capacity: outputs zeroed");
            // A metadata buffer too small for the JSON.
            UIntPtr len;
            var small = new byte[4];
            st = AbtfNative.abtf_get_metadata_json(f.Handle, small, new UIntPtr(4), out len);
            Check(st == AbtfStatus.InvalidArgument && len.ToUInt64() > 4 && small[0] == 0,
                  "short metadata buffer: INVALID_ARGUMENT, full length, empty string");
        }
        // The same NULL-handle and closed-handle answers through the raw bindings.
        AbtfInfo info;
        Check(AbtfNative.abtf_get_info(AbtfMaterialHandle.Null, out info) == AbtfStatus.NullArgument,
              "raw NULL material is NULL_ARGUMENT");
        Check(AbtfNative.LastErrorMessage().Contains("material is NULL"), "raw NULL material: the message says so");
        Check(info.width == 0 && info.layerCount == 0, "raw NULL material: info zeroed");
    }

    static void CheckHandles()
    {
        AbtfFile f = AbtfFile.Open(P("valid.abtf"));
        f.Dispose();
        Check(f.IsClosed, "Dispose closes");
        ExpectError("info on a closed file", AbtfStatus.NullArgument, "abtf_get_info", "material is NULL", () => f.Info());
        ExpectError("read on a closed file", AbtfStatus.NullArgument, "abtf_read_layer", "material is NULL",
                    () => f.ReadLayer(0, 0, new byte[256]));
        ExpectError("lookup on a closed file", AbtfStatus.NullArgument, "abtf_lookup", "material is NULL",
                    () => f.Lookup(0f, 0f, 1f, AbtfInterpolation.Bilinear));
        ExpectError("evaluate on a closed file", AbtfStatus.NullArgument, "abtf_evaluate", "material is NULL",
                    () => f.Evaluate(0f, 0f, new[] { 0f, 0f, 1f }, new[] { 0f, 0f, 1f }, AbtfInterpolation.Bilinear));
        f.Dispose(); // twice: a no-op, not a double free
        Check(true, "a second Dispose is harmless");
        // Handles left to the finaliser are closed by it (ASan-free here, but it must not crash).
        for (int i = 0; i < 50; i++)
            AbtfFile.Open(P("lz4-mips.abtf")).Info();
        GC.Collect();
        GC.WaitForPendingFinalizers();
        Check(true, "finalised handles close without a crash");
    }

    static void CheckThreads()
    {
        using (AbtfFile f = AbtfFile.Open(P("gradient.abtf")))
        {
            float[] light = { 0.3f, 0.4f, 0.8f };
            float[] view = { 0f, 0.2f, 1f };
            float[] expected = f.Evaluate(0.3f, 0.6f, light, view, AbtfInterpolation.Bilinear);
            const int N = 4;
            var ok = new bool[N];
            var threads = new Thread[N];
            for (int t = 0; t < N; t++)
            {
                int index = t;
                threads[t] = new Thread(() =>
                {
                    bool good = true;
                    for (int i = 0; i < 200; i++)
                    {
                        float[] rgb = f.Evaluate(0.3f, 0.6f, light, view, AbtfInterpolation.Bilinear);
                        good &= rgb[0] == expected[0] && rgb[1] == expected[1] && rgb[2] == expected[2];
                    }
                    // Each thread's failure carries its own message.
                    try
                    {
                        f.LayerSize(100 + index);
                        good = false;
                    }
                    catch (AbtfException e)
                    {
                        good &= e.Message.Contains("mip " + (100 + index));
                    }
                    ok[index] = good;
                });
                threads[t].Start();
            }
            for (int t = 0; t < N; t++)
            {
                threads[t].Join();
                Check(ok[t], "thread " + t + ": same results, its own error message");
            }
        }
    }

    static void CheckGpuPathOutsideUnity()
    {
        Check(AbtfNative.abtf_render_path() == AbtfRenderPath.Cpu, "outside Unity the render path is CPU");
        Check(AbtfUploadJob.RenderEventFunc != IntPtr.Zero, "the render event function is never NULL");
        Check(AbtfUploadJob.RenderEventId == 0, "no event id before UnityPluginLoad");
        AbtfGpuCaps caps;
        AbtfStatus st = AbtfNative.abtf_gpu_caps(out caps);
        Check(st == AbtfStatus.Unsupported && caps.maxArrayLayers == 0, "gpu caps on the CPU path: UNSUPPORTED, zeroed");
        Check(AbtfNative.LastErrorMessage().StartsWith("abtf_gpu_caps:", StringComparison.Ordinal), "gpu caps: native message");
        using (AbtfFile f = AbtfFile.Open(P("valid.abtf")))
        {
            ExpectError("upload on the CPU path", AbtfStatus.Unsupported, "abtf_upload_begin", null,
                        () => f.BeginUpload(new[] { new IntPtr(0x1000) }, 0));
        }
        float fraction;
        AbtfUploadState state;
        Check(AbtfNative.abtf_upload_progress(AbtfUploadHandle.Null, out fraction, out state) == AbtfStatus.NullArgument,
              "progress of a NULL job is NULL_ARGUMENT");
    }

    static void CheckCore()
    {
        // Angle grids: the fixtures' shader encodings.
        using (AbtfFile f = AbtfFile.Open(P("valid.abtf")))
        {
            var grid = new AbtfAngleGrid(f.ThetaDegrees(), f.PhiDegrees());
            float start, step;
            grid.ThetaStartStep(out start, out step);
            Check(grid.IsUniform && start == 0f && step == 30f, "valid.abtf: uniform θ 0 + 30 i");
            grid.PhiStartStep(out start, out step);
            Check(start == 0f && step == 120f && grid.IsAnisotropic && grid.PoleLayer == 9, "valid.abtf: φ 0 + 120 i, pole 9");
        }
        using (AbtfFile f = AbtfFile.Open(P("gradient.abtf")))
        {
            var grid = new AbtfAngleGrid(f.ThetaDegrees(), f.PhiDegrees());
            Check(!grid.IsUniform, "gradient.abtf: non-uniform → angle table");
            float[] t = grid.TableTexels();
            Check(grid.TableWidth == 4 && t.Length == 8 && t[0] == 10f && t[2] == 70f && t[3] == 0f && t[4] == 0f && t[7] == 300f,
                  "angle table rows: θ then φ, zero-padded");
        }
        var iso = new AbtfAngleGrid(new[] { 15f, 45f, 75f }, new[] { 0f });
        Check(!iso.IsAnisotropic && iso.IsUniform && iso.PoleLayer == 3, "one φ: isotropic");
        // binary16 and sRGB conversions.
        Check(AbtfTexels.HalfToFloat(0x3c00) == 1f && AbtfTexels.HalfToFloat(0xc000) == -2f, "half 1 and −2");
        Check(AbtfTexels.HalfToFloat(0x0001) == 5.9604645e-8f && AbtfTexels.HalfToFloat(0x7bff) == 65504f, "half extremes");
        Check(float.IsPositiveInfinity(AbtfTexels.HalfToFloat(0x7c00)) && float.IsNaN(AbtfTexels.HalfToFloat(0x7e00)), "half inf/NaN");
        bool roundTrip = true;
        for (int h = 0; h < 0x7c00; h++)
            roundTrip &= AbtfTexels.FloatToHalf(AbtfTexels.HalfToFloat((ushort)h)) == h;
        Check(roundTrip, "every finite positive half survives float and back");
        Check(AbtfTexels.FloatToHalf(1e6f) == 0x7c00 && AbtfTexels.FloatToHalf(1.00048828125f) == 0x3c00, "half overflow, ties to even");
        bool srgb = true;
        for (int i = 0; i < 256; i++)
        {
            float e = i / 255f;
            srgb &= Math.Abs(AbtfTexels.LinearToSrgb(AbtfTexels.SrgbToLinear(e)) - e) < 1e-5;
        }
        Check(srgb, "sRGB curve round trip");
        var half = new byte[8];
        var rgba8 = new byte[4] { 188, 0, 255, 128 };
        AbtfTexels.Rgba8ToHalf(rgba8, true, half);
        var back = new byte[4];
        AbtfTexels.HalfToRgba8Srgb(half, back);
        Check(back[0] == 188 && back[1] == 0 && back[2] == 255 && back[3] == 128, "RGBA8 sRGB → RGBA16F → RGBA8 sRGB");
    }
}
