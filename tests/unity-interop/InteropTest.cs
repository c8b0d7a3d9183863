// The package's C# interop (unity-package/Runtime/Interop, Runtime/Core) against the real libabtf.so,
// under mono. Built and run by `cargo xtask unity-check` (xtask/src/unity/csharp.rs):
//   mono abtf_interop_test.exe FIXTURE_DIR
// FIXTURE_DIR holds the C ABI test's fixtures (valid, lz4-mips, corrupt-layer, corrupt-header,
// truncated .abtf), gradient.abtf, pca.abtf and pca-u8.abtf (PCAs with 8 basis functions, RGBA16F and RGBA8
// coefficients) and expected.txt: the values
// the Rust library gives on them through its Rust API (xtask/src/unity/fixtures.rs) — lookups,
// Catmull-Rom taps, evaluations, layer bytes, the PCA's tables, scene plans — which every C# answer here
// is compared with; and c_layout.txt, every struct of abtf.h as the C compiler lays it out
// (xtask/src/unity/bindings.rs), which every C# mirror's marshalled layout is compared with.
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
    static double maxWideError;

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

    /// <summary>A double as Rust's {:?} prints it ("inf" for +∞).</summary>
    static double D(string s)
    {
        if (s == "inf") return double.PositiveInfinity;
        if (s == "-inf") return double.NegativeInfinity;
        return double.Parse(s, NumberStyles.Float, CultureInfo.InvariantCulture);
    }

    /// <summary>Two PSNR figures agree: both +∞, or within 1e-6 dB (the same sums in the same order; only
    /// libm's last bits in sin/cos could differ).</summary>
    static bool SameDb(double a, double b)
    {
        return double.IsPositiveInfinity(a) ? double.IsPositiveInfinity(b) : Math.Abs(a - b) <= 1e-6;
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
        { "bc7", "bc7.abtf" },
        { "pca", "pca.abtf" },
        { "pca-u8", "pca-u8.abtf" },
        { "wang", "wang.abtf" },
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
            CheckLayout();
            CheckAgainstRust();
            CheckErrors();
            CheckThreads();
            CheckHandles();
            CheckGpuPathOutsideUnity();
            CheckCore();
            CheckPackageCore();
        }
        catch (Exception e)
        {
            Check(false, "unexpected exception: " + e);
        }
        Console.WriteLine("max |lookup weight − Rust| = " + maxLookupError.ToString("R", CultureInfo.InvariantCulture)
                          + ", max |evaluate − Rust| = " + maxEvaluateError.ToString("R", CultureInfo.InvariantCulture)
                          + ", max |wide weight − Rust| = " + maxWideError.ToString("R", CultureInfo.InvariantCulture));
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

    /// <summary>Every struct of abtf.h (c_layout.txt, from the C compiler) has a C# mirror of the same
    /// name whose marshalled size equals sizeof, with one field per scalar element of the C struct (an
    /// array field counts once per element) at the same offset and of the same size.</summary>
    static void CheckLayout()
    {
        System.Reflection.Assembly asm = typeof(AbtfInfo).Assembly;
        Type t = null;
        System.Reflection.FieldInfo[] fields = null;
        int structs = 0, elements = 0;
        foreach (string line in File.ReadAllLines(P("c_layout.txt")))
        {
            string[] w = line.Split(' ');
            if (w[0] == "struct")
            {
                structs++;
                t = asm.GetType("Abtf.Interop." + w[1]);
                Check(t != null && t.IsValueType, "C struct " + w[1] + " has a C# mirror");
                if (t == null)
                    continue;
                Check(t.IsLayoutSequential, w[1] + ": LayoutKind.Sequential");
                Check(Marshal.SizeOf(t) == int.Parse(w[2]),
                      w[1] + ": Marshal.SizeOf " + Marshal.SizeOf(t) + " == sizeof " + w[2]);
                fields = t.GetFields(System.Reflection.BindingFlags.Instance | System.Reflection.BindingFlags.Public
                                     | System.Reflection.BindingFlags.NonPublic);
                Array.Sort(fields, (a, b) => Marshal.OffsetOf(t, a.Name).ToInt64().CompareTo(Marshal.OffsetOf(t, b.Name).ToInt64()));
                Check(fields.Length == int.Parse(w[3]),
                      w[1] + ": " + fields.Length + " C# fields for " + w[3] + " C scalar elements");
            }
            else if (w[0] == "field" && t != null)
            {
                int i = int.Parse(w[2]);
                if (i >= fields.Length)
                    continue; // counted above
                long offset = Marshal.OffsetOf(t, fields[i].Name).ToInt64();
                int size = Marshal.SizeOf(fields[i].FieldType.IsEnum ? Enum.GetUnderlyingType(fields[i].FieldType) : fields[i].FieldType);
                Check(offset == long.Parse(w[3]) && size == int.Parse(w[4]),
                      w[1] + "." + fields[i].Name + ": offset " + offset + " size " + size + ", C element " + i
                      + " at " + w[3] + " size " + w[4]);
                elements++;
            }
        }
        Check(structs >= 13 && elements >= 100, "c_layout.txt covered " + structs + " structs, " + elements + " elements");
    }

    static void CheckAgainstRust()
    {
        var files = new Dictionary<string, AbtfFile>();
        foreach (var kv in FileOf)
            files[kv.Key] = AbtfFile.Open(P(kv.Value));
        int lookups = 0, evaluations = 0, layers = 0, wides = 0, plans = 0, basisValues = 0, keywords = 0, accuracies = 0, shs = 0, fits = 0, fitMaps = 0;
        int tilings = 0, wangUvs = 0;
        files["pca-source"] = AbtfFile.Open(P("pca-source.abtf"));
        var layerHash = new Dictionary<string, ulong>();
        var basisOf = new Dictionary<string, byte[]>();
        foreach (string line in File.ReadAllLines(P("expected.txt")))
        {
            string[] w = line.Split(' ');
            AbtfFile f;
            files.TryGetValue(w[1], out f);
            string at = line.Length > 60 ? line.Substring(0, 60) + "..." : line;
            switch (w[0])
            {
                case "tiling":
                {
                    AbtfTilingInfo t = f.TilingInfo();
                    Check(t.method == uint.Parse(w[2]) && t.atlasTiles == uint.Parse(w[3])
                          && t.tileWidth == uint.Parse(w[4]) && t.tileHeight == uint.Parse(w[5]),
                          at + ": TilingInfo " + t.method + " " + t.atlasTiles + " " + t.tileWidth + " " + t.tileHeight);
                    Check(t.IsWang == (w[1] == "wang"), at + ": IsWang");
                    tilings++;
                    break;
                }
                case "wanguv":
                {
                    var uv = new float[2];
                    AbtfStatus st = AbtfNative.abtf_wang_atlas_uv(new[] { F(w[2]), F(w[3]) }, uint.Parse(w[4]), uv);
                    Check(st == AbtfStatus.Ok && uv[0] == F(w[5]) && uv[1] == F(w[6]),
                          at + ": abtf_wang_atlas_uv " + st + " " + uv[0].ToString("R") + " " + uv[1].ToString("R"));
                    wangUvs++;
                    break;
                }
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
                    layerHash[w[1] + " " + layer + " " + mip] = want;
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
                case "stored":
                {
                    // A block file's blocks as stored (abtf_read_stored_layer), and the format
                    // abtf_read_layer decodes them to (AbtfInfo.layerTexelFormat).
                    int layer = int.Parse(w[2]), mip = int.Parse(w[3]), len = int.Parse(w[4]);
                    ulong want = ulong.Parse(w[5], NumberStyles.HexNumber, CultureInfo.InvariantCulture);
                    Check(f.StoredLayerSize(mip) == len, at + ": StoredLayerSize");
                    byte[] got = f.ReadStoredLayer(layer, mip);
                    Check(got.Length == len && Fnv1a64(got, len) == want,
                          at + ": read_stored_layer bytes equal Rust's (FNV-1a)");
                    Check(f.Info().layerTexelFormat == uint.Parse(w[6]), at + ": layerTexelFormat");
                    // BC7 at mip 0 (16 × 8, whole blocks): one byte a texel, a quarter of the decoded RGBA8.
                    if (AbtfTexelFormats.IsBlock((AbtfTexelFormat)f.Info().texelFormat) && mip == 0)
                        Check(4L * len == f.LayerSize(0), at + ": 16 bytes per 4 × 4 block");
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
                        ok &= l.Node(s) == uint.Parse(w[7 + s]);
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
                case "wide":
                {
                    AbtfLookupWide l = f.LookupWide(F(w[2]), F(w[3]), F(w[4]));
                    bool ok = l.rows == uint.Parse(w[5]) && l.cols == uint.Parse(w[6]) && l.poleRowMask == uint.Parse(w[7]);
                    for (int k = 0; k < 16; k++)
                        ok &= l.Node(k) == uint.Parse(w[8 + k]);
                    ok &= l.Node(3, 2) == uint.Parse(w[8 + 14]);
                    for (int k = 0; k < 4; k++)
                    {
                        double er = Math.Abs(l.RowWeight(k) - F(w[24 + k]));
                        double ec = Math.Abs(l.ColWeight(k) - F(w[28 + k]));
                        maxWideError = Math.Max(maxWideError, Math.Max(er, ec));
                        ok &= er <= 1e-7 && ec <= 1e-7;
                    }
                    ok &= Math.Abs(l.scale - F(w[32])) <= 1e-7;
                    Check(ok, at + ": Catmull-Rom taps equal Rust's");
                    wides++;
                    break;
                }
                case "pcainfo":
                {
                    AbtfPcaInfo p = f.PcaInfo();
                    Check(f.IsPca, at + ": IsPca");
                    Check(p.basisCount == uint.Parse(w[2]) && p.coefficientSlices == uint.Parse(w[3])
                          && p.coefficientFormat == uint.Parse(w[4]) && p.basisSlices == uint.Parse(w[5]),
                          at + ": basis count, slices, format");
                    Check(p.basisWidth == uint.Parse(w[6]) && p.basisHeight == uint.Parse(w[7])
                          && p.basisBytes == ulong.Parse(w[8]), at + ": basis texture size");
                    Check(p.basisBytes == (ulong)p.basisSlices * p.basisWidth * p.basisHeight * 8, at + ": basis bytes = slices × w × h × 8");
                    AbtfInfo i = f.Info();
                    Check(i.layerCount == p.coefficientSlices && (i.texelFormat == AbtfTexelFormats.PcaHalf
                          || i.texelFormat == AbtfTexelFormats.PcaUnorm8), at + ": the layers are the coefficient slices");
                    break;
                }
                case "pcadecode":
                {
                    int n = int.Parse(w[2]);
                    float[] scale, offset;
                    f.PcaDecode(out scale, out offset);
                    bool ok = scale.Length == n && offset.Length == n;
                    for (int k = 0; ok && k < n; k++)
                        ok &= scale[k] == F(w[3 + k]) && offset[k] == F(w[3 + n + k]);
                    Check(ok, at + ": decode tables equal Rust's");
                    break;
                }
                case "pcabasis":
                {
                    int len = int.Parse(w[2]);
                    ulong want = ulong.Parse(w[3], NumberStyles.HexNumber, CultureInfo.InvariantCulture);
                    byte[] basis = f.ReadPcaBasis();
                    Check(basis.Length == len && Fnv1a64(basis, len) == want, at + ": basis texture equals Rust's (FNV-1a)");
                    IntPtr mem = Marshal.AllocHGlobal(len);
                    try
                    {
                        f.ReadPcaBasis(mem, len);
                        var copy = new byte[len];
                        Marshal.Copy(mem, copy, 0, len);
                        Check(Fnv1a64(copy, len) == want, at + ": basis into native memory");
                    }
                    finally
                    {
                        Marshal.FreeHGlobal(mem);
                    }
                    basisOf[w[1]] = basis;
                    break;
                }
                case "pcavalue":
                {
                    int j = int.Parse(w[2]), row = int.Parse(w[3]), col = int.Parse(w[4]), index = int.Parse(w[5]);
                    AbtfPcaInfo p = f.PcaInfo();
                    int mine = ((j / 4 * (int)p.basisHeight + row) * (int)p.basisWidth + col) * 4 + j % 4;
                    byte[] basis = basisOf[w[1]];
                    float got = AbtfTexels.HalfToFloat((ushort)(basis[2 * index] | basis[2 * index + 1] << 8));
                    Check(mine == index && got == F(w[6]),
                          at + ": basis function " + j + " at (" + row + ", " + col + ") is " + got + " at index " + mine);
                    basisValues++;
                    break;
                }
                case "keyword":
                {
                    uint bit = uint.Parse(w[2]);
                    Check(AbtfNative.KeywordName(bit) == w[3], at + ": abtf_keyword_name");
                    Check(Enum.IsDefined(typeof(AbtfKeyword), bit), at + ": AbtfKeyword defines the bit");
                    keywords++;
                    break;
                }
                case "plan":
                {
                    var scene = new AbtfSceneDescription
                    {
                        interpolation = (AbtfInterpolation)uint.Parse(w[2]),
                        anisotropy = w[3] == "1",
                        observerFalloff = w[4] == "1",
                        normalConeDeg = F(w[5]),
                        surfaceFrame = new float[9],
                    };
                    for (int k = 0; k < 9; k++)
                        scene.surfaceFrame[k] = F(w[6 + k]);
                    int n = int.Parse(w[15]), o = 16;
                    scene.lights = new AbtfSceneLight[n];
                    for (int k = 0; k < n; k++, o += 7)
                    {
                        var kind = (AbtfSceneLightKind)uint.Parse(w[o]);
                        float t = F(w[o + 1]), ph = F(w[o + 2]), c = F(w[o + 3]);
                        scene.lights[k] = kind == AbtfSceneLightKind.Key ? AbtfSceneLight.Key(t, ph, c)
                            : kind == AbtfSceneLightKind.Orbit ? AbtfSceneLight.Orbit(t, c)
                            : kind == AbtfSceneLightKind.Hemisphere ? AbtfSceneLight.Hemisphere()
                            : AbtfSceneLight.World(F(w[o + 4]), F(w[o + 5]), F(w[o + 6]), c);
                    }
                    AbtfPlan plan = f.Plan(scene);
                    AbtfPlanInfo pi = plan.Info;
                    uint lc = uint.Parse(w[o]), mlc = uint.Parse(w[o + 1]);
                    Check(pi.layerCount == lc && pi.materialLayerCount == mlc && pi.keywords == uint.Parse(w[o + 2])
                          && pi.nodeCount == uint.Parse(w[o + 3]), at + ": plan counts and keywords equal Rust's");
                    Check(pi.bytes == ulong.Parse(w[o + 4]) && pi.fullBytes == ulong.Parse(w[o + 5]), at + ": plan bytes");
                    o += 6;
                    bool same = plan.Layers.Length == lc && plan.Remap.Length == mlc;
                    for (int k = 0; same && k < lc; k++)
                        same = plan.Layers[k] == uint.Parse(w[o + k]);
                    for (int k = 0; same && k < mlc; k++)
                        same = plan.Remap[k] == int.Parse(w[o + (int)lc + k]);
                    Check(same && o + lc + mlc == w.Length, at + ": slices to load and remap equal Rust's");
                    bool inverse = true;
                    for (int k = 0; k < plan.Layers.Length; k++)
                        inverse &= plan.Remap[plan.Layers[k]] == k;
                    Check(inverse, at + ": remap[layers[i]] == i");
                    string[] names = plan.KeywordNames();
                    int bits = 0;
                    for (uint b = pi.keywords; b != 0; b &= b - 1)
                        bits++;
                    Check(names.Length == bits && (bits == 0 || names[0].StartsWith("ABTF_", StringComparison.Ordinal)),
                          at + ": keyword names (" + string.Join(" ", names) + ")");
                    Check(((plan.Keywords & AbtfKeyword.LayerRemap) != 0) == (lc < mlc), at + ": ABTF_LAYER_REMAP iff a subset");
                    // The subset itself, read through the C# API, is Rust's bytes.
                    bool bytes = true;
                    foreach (uint l in plan.Layers)
                    {
                        ulong want;
                        byte[] got = f.ReadLayer((int)l, 0);
                        bytes &= layerHash.TryGetValue(w[1] + " " + l + " 0", out want) && Fnv1a64(got, got.Length) == want;
                    }
                    Check(bytes, at + ": the plan's slices read back as Rust's bytes");
                    plans++;
                    break;
                }
                case "sh":
                {
                    // AbtfFile.ShProject (abtf_sh_project) against the Rust projection's bytes.
                    int mip = int.Parse(w[2]);
                    long len = long.Parse(w[3]);
                    ulong want = ulong.Parse(w[4], NumberStyles.HexNumber, CultureInfo.InvariantCulture);
                    byte[] got = f.ShProject(mip);
                    Check(got.LongLength == len && f.ShBytes(mip) == len && Fnv1a64(got, got.Length) == want,
                          at + ": SH projection equals Rust's (" + got.Length + " bytes)");
                    shs++;
                    break;
                }
                case "fit":
                {
                    // AbtfFitJob (abtf_fit_begin … abtf_fit_read_map) against Rust's fit_file and map encodings.
                    var model = (AbtfFitModel)uint.Parse(w[2]);
                    using (AbtfFitJob job = AbtfFitJob.Begin(f, model, int.Parse(w[3]), int.Parse(w[4])))
                    {
                        job.Wait();
                        AbtfFitProgress p = job.Progress();
                        AbtfFitInfo info = job.Info();
                        Check(p.finished == 1 && p.nodesRead == p.nodeCount && p.texelsFitted == p.texelCount
                              && p.texelCount == (ulong)info.width * info.height && p.Fraction == 1f,
                              at + ": the finished job counted every node and texel");
                        Check(info.width == uint.Parse(w[5]) && info.height == uint.Parse(w[6])
                              && (uint)info.model == uint.Parse(w[7]) && info.modelChanged == (w[2] == w[7] ? 0u : 1u)
                              && SameDb(info.psnrDb, D(w[8])),
                              at + ": " + info.width + " × " + info.height + " " + info.model + ", PSNR " + info.psnrDb
                              + " equal Rust's");
                        for (int map = 0; map < 13; map++)
                        {
                            byte[] got = job.ReadMap((AbtfFitMap)map);
                            ulong want = ulong.Parse(w[9 + map], NumberStyles.HexNumber, CultureInfo.InvariantCulture);
                            Check(got.Length == info.width * info.height * 4 && Fnv1a64(got, got.Length) == want,
                                  at + ": map " + (AbtfFitMap)map + " equals Rust's");
                        }
                    }
                    fits++;
                    break;
                }
                case "fitmap":
                {
                    // The Lit targets' sRGB flags (Runtime/Core/AbtfLitTargets.cs) as analytic_maps declares them.
                    var map = (AbtfFitMap)uint.Parse(w[2]);
                    Check(AbtfLitTargets.IsSrgb(map) == (w[3] == "1"), at + ": " + map + " sRGB as in Rust");
                    fitMaps++;
                    break;
                }
                case "accuracy":
                {
                    // AbtfAccuracy.Compare (Runtime/Core) against the same measure computed in Rust.
                    AbtfFile reference = files[w[3]];
                    var grid = new AbtfAngleGrid(reference.ThetaDegrees(), reference.PhiDegrees());
                    float[][] dirs = w[5] == "nodes" ? AbtfAccuracy.NodeDirections(grid) : AbtfAccuracy.MidDirections(grid);
                    int calls = 0;
                    AbtfAccuracyResult r = AbtfAccuracy.Compare(f, (AbtfInterpolation)uint.Parse(w[2]), reference,
                        (AbtfInterpolation)uint.Parse(w[4]), dirs, x => calls++);
                    double want = D(w[6]), worst = D(w[7]);
                    Check(dirs.Length == int.Parse(w[9]) && r.directions == dirs.Length && calls == dirs.Length,
                          at + ": " + dirs.Length + " directions, progress per direction");
                    Check(SameDb(r.psnrDb, want) && SameDb(r.worstPsnrDb, worst) && r.worstDirection == int.Parse(w[8]),
                          at + ": PSNR " + r.psnrDb + " (worst " + r.worstPsnrDb + " at " + r.worstDirection + ") equals Rust's");
                    accuracies++;
                    break;
                }
                default:
                    Check(false, "unknown expected.txt line: " + at);
                    break;
            }
        }
        Check(lookups >= 100 && evaluations >= 200 && layers >= 30 && wides >= 100 && plans >= 20 && basisValues >= 20
              && keywords == 7 && accuracies == 6 && shs >= 5 && tilings == 5 && wangUvs == 18 && fits == 3 && fitMaps == 13,
              "expected.txt covered " + lookups + " lookups, " + wides + " Catmull-Rom lookups, " + evaluations
              + " evaluations, " + layers + " layer reads, " + plans + " plans, " + basisValues + " basis values, "
              + keywords + " keywords, " + accuracies + " accuracy figures, " + shs + " SH projections, " + tilings
              + " tilings, " + wangUvs + " Wang uvs, " + fits + " fits");
        Console.WriteLine("expected.txt: " + lookups + " lookups, " + wides + " Catmull-Rom lookups, " + evaluations
                          + " evaluations, " + layers + " layer reads, " + plans + " plans, " + basisValues
                          + " basis values, " + keywords + " keywords compared with Rust");
        // A raw file has no PCA: zeros, not an error.
        AbtfPcaInfo none = files["gradient"].PcaInfo();
        Check(none.basisCount == 0 && none.basisBytes == 0 && !files["gradient"].IsPca, "a raw file's PCA info is all zeros");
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
        CheckNewApiErrors();
        // The same NULL-handle and closed-handle answers through the raw bindings.
        AbtfInfo info;
        Check(AbtfNative.abtf_get_info(AbtfMaterialHandle.Null, out info) == AbtfStatus.NullArgument,
              "raw NULL material is NULL_ARGUMENT");
        Check(AbtfNative.LastErrorMessage().Contains("material is NULL"), "raw NULL material: the message says so");
        Check(info.width == 0 && info.layerCount == 0, "raw NULL material: info zeroed");
    }

    /// <summary>The failures of the Catmull-Rom, PCA and plan functions: each the library's status and
    /// message, through the wrappers and the raw bindings.</summary>
    static void CheckNewApiErrors()
    {
        using (AbtfFile f = AbtfFile.Open(P("gradient.abtf")))
        {
            ExpectError("wide lookup with BILINEAR", AbtfStatus.InvalidArgument, "abtf_lookup_wide", "CATMULL_ROM",
                        () => f.LookupWide(0f, 0f, 1f, AbtfInterpolation.Bilinear));
            ExpectError("four-tap lookup with CATMULL_ROM", AbtfStatus.InvalidArgument, "abtf_lookup", "abtf_lookup_wide",
                        () => f.Lookup(0f, 0f, 1f, AbtfInterpolation.CatmullRom));
            ExpectError("wide lookup, zero light", AbtfStatus.InvalidArgument, "abtf_lookup_wide", null,
                        () => f.LookupWide(0f, 0f, 0f));
            AbtfLookupWide below = f.LookupWide(0.2f, 0.1f, -1f);
            Check(below.rows == 0 && below.cols == 0 && below.scale == 0f, "a light below the horizon has no wide taps");
            float[] black = f.Evaluate(0.5f, 0.5f, new[] { 0.2f, 0.1f, -1f }, new[] { 0f, 0f, 1f }, AbtfInterpolation.CatmullRom);
            Check(black[0] == 0f && black[1] == 0f && black[2] == 0f, "Catmull-Rom below the horizon is black");
            ExpectError("PCA decode of a raw file", AbtfStatus.InvalidArgument, "abtf_get_pca_decode", "raw layers",
                        () => { float[] a, b; f.PcaDecode(out a, out b); });
            ExpectError("PCA basis of a raw file", AbtfStatus.InvalidArgument, "abtf_read_pca_basis", "raw layers",
                        () => f.ReadPcaBasis());
            ExpectError("PCA basis into NULL", AbtfStatus.NullArgument, "abtf_read_pca_basis", "dst",
                        () => f.ReadPcaBasis((byte[])null));
            var one = new AbtfSceneDescription { lights = new[] { AbtfSceneLight.Key(30f, 45f, 5f) } };
            ExpectError("plan without lights", AbtfStatus.InvalidArgument, "abtf_plan", "light_count is 0",
                        () => f.Plan(new AbtfSceneDescription()));
            var badKind = AbtfSceneLight.Hemisphere();
            badKind.kind = 9;
            ExpectError("plan with an unknown light kind", AbtfStatus.InvalidArgument, "abtf_plan", "kind 9",
                        () => f.Plan(new AbtfSceneDescription { lights = new[] { badKind } }));
            ExpectError("plan with an unknown mode", AbtfStatus.InvalidArgument, "abtf_plan", null,
                        () => f.Plan(new AbtfSceneDescription { lights = one.lights, interpolation = (AbtfInterpolation)7 }));
            try
            {
                f.Plan(new AbtfSceneDescription { lights = one.lights, surfaceFrame = new float[4] });
                Check(false, "a 4-value surface frame is refused");
            }
            catch (ArgumentException)
            {
                Check(true, "a 4-value surface frame is refused");
            }
            // The raw binding with a short layer table: INVALID_ARGUMENT, the info still written.
            AbtfPlan full = f.Plan(one);
            GCHandle pin = GCHandle.Alloc(one.lights, GCHandleType.Pinned);
            try
            {
                var scene = new AbtfScene { lights = pin.AddrOfPinnedObject(), lightCount = 1, interpolation = 1, anisotropy = 1, observerFalloff = 1 };
                AbtfPlanInfo info;
                var small = new uint[Math.Max(0, (int)full.Info.layerCount - 1)];
                AbtfStatus st = AbtfNative.abtf_plan(f.Handle, ref scene, small, (uint)small.Length, null, 0, out info);
                Check(st == AbtfStatus.InvalidArgument && info.layerCount == full.Info.layerCount,
                      "short plan table: INVALID_ARGUMENT with the info written");
                Check(AbtfNative.LastErrorMessage().StartsWith("abtf_plan: layers_capacity", StringComparison.Ordinal),
                      "short plan table: native message names the capacity");
                st = AbtfNative.abtf_plan(f.Handle, ref scene, null, 5, null, 0, out info);
                Check(st == AbtfStatus.NullArgument, "NULL plan table with a capacity: NULL_ARGUMENT");
            }
            finally
            {
                pin.Free();
            }
            ExpectError("subset upload, unsorted list", AbtfStatus.InvalidArgument, "abtf_upload_begin_subset", "strictly increasing",
                        () => f.BeginUploadSubset(new[] { new IntPtr(0x1000) }, 0, new uint[] { 3, 1 }));
            ExpectError("subset upload, empty list", AbtfStatus.InvalidArgument, "abtf_upload_begin_subset", "layer_count is 0",
                        () => f.BeginUploadSubset(new[] { new IntPtr(0x1000) }, 0, new uint[0]));
            ExpectError("subset upload on the CPU path", AbtfStatus.Unsupported, "abtf_upload_begin_subset", null,
                        () => f.BeginUploadSubset(new[] { new IntPtr(0x1000) }, 0, full.Layers));
        }
        using (AbtfFile pca = AbtfFile.Open(P("pca.abtf")))
        {
            ExpectError("split lookup of a PCA", AbtfStatus.InvalidArgument, "abtf_lookup_split", null,
                        () => pca.LookupSplit(0f, 0f, 1f, AbtfInterpolation.Bilinear, 4));
            AbtfPcaInfo p = pca.PcaInfo();
            var scale = new float[4 * p.coefficientSlices - 1];
            var offset = new float[scale.Length];
            Check(AbtfNative.abtf_get_pca_decode(pca.Handle, scale, offset, (uint)scale.Length) == AbtfStatus.InvalidArgument,
                  "short PCA decode capacity: INVALID_ARGUMENT");
            Check(AbtfNative.LastErrorMessage().StartsWith("abtf_get_pca_decode: capacity", StringComparison.Ordinal),
                  "short PCA decode capacity: native message");
            ExpectError("short PCA basis buffer", AbtfStatus.InvalidArgument, "abtf_read_pca_basis", "dst_len",
                        () => pca.ReadPcaBasis(new byte[p.basisBytes - 1]));
            Check(AbtfTexelFormats.PcaHalf == pca.Info().texelFormat, "pca.abtf stores RGBA16F coefficients (format 16)");
        }
        Check(AbtfNative.KeywordName(0) == null && AbtfNative.KeywordName(3) == null && AbtfNative.KeywordName(128) == null
              && AbtfNative.KeywordName(0x80000000u) == null, "abtf_keyword_name of no single known bit is NULL");
        Check(AbtfNative.KeywordName((uint)AbtfKeyword.LayerRemap) == AbtfKeywords.LayerRemap,
              "abtf_keyword_name matches the generated AbtfKeywords");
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
        ExpectError("wide lookup on a closed file", AbtfStatus.NullArgument, "abtf_lookup_wide", "material is NULL",
                    () => f.LookupWide(0f, 0f, 1f));
        ExpectError("PCA info on a closed file", AbtfStatus.NullArgument, "abtf_get_pca_info", "material is NULL",
                    () => f.PcaInfo());
        ExpectError("plan on a closed file", AbtfStatus.NullArgument, "abtf_plan", "material is NULL",
                    () => f.Plan(new AbtfSceneDescription { lights = new[] { AbtfSceneLight.Hemisphere() } }));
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

    /// <summary>The package's Runtime/Core pieces that turn the library's answers into what the shaders bind
    /// (AbtfPcaTables, AbtfSceneSetup) and the importer's accuracy figures (AbtfAccuracy).</summary>
    static void CheckPackageCore()
    {
        // The SH projection's errors: a short buffer, a mip out of range, no buffer.
        using (AbtfFile f = AbtfFile.Open(P("valid.abtf")))
        {
            ExpectError("SH into a short buffer", AbtfStatus.InvalidArgument, "abtf_sh_project", "need 1792",
                        () => f.ShProject(0, new byte[1791]));
            ExpectError("SH of mip 3", AbtfStatus.InvalidArgument, "abtf_sh_project", "mip 3 is out of range",
                        () => { var b = new byte[4096]; f.ShProject(3, b); });
            ExpectError("SH into NULL", AbtfStatus.NullArgument, "abtf_sh_project", "dst", () => f.ShProject(0, null));
            bool threw = false;
            try { f.ShBytes(1); } catch (ArgumentOutOfRangeException) { threw = true; }
            Check(threw, "ShBytes refuses a mip the file lacks");
            ExpectError("fit of an unknown model", AbtfStatus.InvalidArgument, "abtf_fit_begin", "not an AbtfFitModel",
                        () => AbtfFitJob.Begin(f, (AbtfFitModel)7, 0, 0).Dispose());
            ExpectError("fit of mip 3", AbtfStatus.InvalidArgument, "abtf_fit_begin", "mip 3 is out of range",
                        () => AbtfFitJob.Begin(f, AbtfFitModel.Ggx, 3, 0).Dispose());
            using (AbtfFitJob job = AbtfFitJob.Begin(f, AbtfFitModel.GgxAniso, 0, 0))
            {
                job.Wait();
                ExpectError("a fit's unknown map", AbtfStatus.InvalidArgument, "abtf_fit_read_map", "not an AbtfFitMap",
                            () => job.ReadMap((AbtfFitMap)13));
            }
        }
        foreach (string name in new[] { "pca.abtf", "pca-u8.abtf" })
        {
            using (AbtfFile f = AbtfFile.Open(P(name)))
            {
                AbtfPcaInfo p = f.PcaInfo();
                AbtfPcaTables.CheckDrawable(p);
                float[] v = AbtfPcaTables.Params(p);
                Check(v.Length == 4 && v[0] == p.basisCount && v[1] == p.basisHeight && v[2] == p.basisWidth && v[3] == 0f,
                      name + ": _AbtfPca = (k, basis rows, basis columns, 0)");
                float[] scale, offset;
                f.PcaDecode(out scale, out offset);
                float[] t = AbtfPcaTables.DecodeTexels(scale, offset, p.coefficientSlices);
                int w = (int)p.coefficientSlices;
                bool rows = t.Length == 2 * 4 * w;
                for (int s = 0; rows && s < w; s++)
                    for (int c = 0; c < 4; c++)
                        rows &= t[4 * s + c] == scale[4 * s + c] && t[4 * w + 4 * s + c] == offset[4 * s + c];
                Check(rows, name + ": decode texture row 0 = scales, row 1 = offsets, texel s = slice s (AbtfInput.hlsl)");
                bool refused = false;
                try { AbtfPcaTables.DecodeTexels(new float[4], new float[4], p.coefficientSlices); }
                catch (ArgumentException e) { refused = e.Message.Contains("need " + 4 * w + " floats"); }
                Check(refused, name + ": decode tables too short for the slices are refused, naming the count");
                // A scene plan of a PCA loads every coefficient slice: no remap.
                var setup = AbtfSceneSetup.Default;
                setup.enabled = true;
                setup.lights = new[] { new AbtfSceneLightSetup { kind = AbtfSceneLightKind.Key, thetaDeg = 30f, phiDeg = 45f, coneDeg = 5f } };
                AbtfPlan plan = f.Plan(setup.ToDescription(AbtfInterpolation.Bilinear, null, null));
                Check(plan.Layers.Length == w && (plan.Keywords & AbtfKeyword.LayerRemap) == 0,
                      name + ": a PCA's plan loads every coefficient slice, no remap");
            }
        }
        var big = new AbtfPcaInfo { basisCount = 20, coefficientSlices = 10, basisSlices = 5 };
        ExpectError("k = 20", AbtfStatus.Unsupported,
                    "the file's PCA has 20 basis functions; the ABTF shaders reconstruct at most 16", "pca16-f16", () => AbtfPcaTables.CheckDrawable(big));
        var odd = new AbtfPcaInfo { basisCount = 8, coefficientSlices = 3, basisSlices = 2 };
        ExpectError("k = 8 with 3 slices", AbtfStatus.Unsupported, "the file's PCA tables disagree", "3 coefficient slices",
                    () => AbtfPcaTables.CheckDrawable(odd));

        using (AbtfFile f = AbtfFile.Open(P("valid.abtf")))
        {
            // A set-up with a key light and an extra World light plans like the same scene built by hand.
            var setup = AbtfSceneSetup.Default;
            setup.enabled = true;
            setup.normalConeDeg = 2f;
            setup.lights = new[]
            {
                new AbtfSceneLightSetup { kind = AbtfSceneLightKind.Key, thetaDeg = 30f, phiDeg = 45f, coneDeg = 5f },
                new AbtfSceneLightSetup { kind = AbtfSceneLightKind.Orbit, thetaDeg = 60f, coneDeg = 3f },
            };
            float[] frame = AbtfSceneSetup.SurfaceFrame(1f, 0f, 0f, 0f, 0f, 1f, 1f);
            var extra = new[] { AbtfSceneLight.World(0.2f, 0.3f, 0.9f, 4f) };
            AbtfPlan a = f.Plan(setup.ToDescription(AbtfInterpolation.Bilinear, extra, frame));
            AbtfPlan b = f.Plan(new AbtfSceneDescription
            {
                lights = new[] { AbtfSceneLight.Key(30f, 45f, 5f), AbtfSceneLight.Orbit(60f, 3f), extra[0] },
                interpolation = AbtfInterpolation.Bilinear,
                normalConeDeg = 2f,
            });
            bool same = a.Layers.Length == b.Layers.Length && a.Info.keywords == b.Info.keywords;
            for (int i = 0; same && i < a.Layers.Length; i++)
                same = a.Layers[i] == b.Layers[i];
            Check(same, "AbtfSceneSetup.ToDescription plans as the hand-built scene (identity frame)");
            var key = AbtfSceneSetup.Default;
            key.enabled = true;
            key.lights = new[] { setup.lights[0] };
            AbtfPlan k = f.Plan(key.ToDescription(AbtfInterpolation.Nearest, null, null));
            float[] remap = AbtfPcaTables.RemapTexels(k.Remap);
            bool r = remap.Length == k.Remap.Length && k.Layers.Length < remap.Length;
            for (int i = 0; r && i < remap.Length; i++)
                r = remap[i] == k.Remap[i] && (remap[i] < 0f || k.Layers[(int)remap[i]] == i);
            Check(r, "one key light, nearest: a strict subset; the remap texels send each loaded layer to its slice, the rest to −1");
            var iso = AbtfSceneSetup.Default;
            iso.enabled = true;
            iso.anisotropy = false;
            iso.lights = new[] { setup.lights[1] };
            Check((f.Plan(iso.ToDescription(AbtfInterpolation.Bilinear, null, null)).Keywords & AbtfKeyword.Isotropic) != 0,
                  "anisotropy off: the plan says ABTF_ISOTROPIC");
        }

        // Surface frames: orthonormal, right- or left-handed by the sign, null when degenerate.
        float[] fr = AbtfSceneSetup.SurfaceFrame(2f, 0.5f, 0f, 0f, 3f, 0f, -1f);
        bool ortho = fr != null;
        for (int i = 0; ortho && i < 3; i++)
            for (int j = 0; j < 3; j++)
            {
                double d = fr[3 * i] * fr[3 * j] + fr[3 * i + 1] * fr[3 * j + 1] + fr[3 * i + 2] * fr[3 * j + 2];
                ortho &= Math.Abs(d - (i == j ? 1.0 : 0.0)) < 1e-6;
            }
        Check(ortho && fr[6] == 0f && fr[7] == 1f && fr[8] == 0f && fr[0] == 1f, "frame: the normal kept, the tangent made orthogonal");
        // Unity's Plane: normal +Y, tangent +X, tangent.w −1 → bitangent = −(n × t) = +Z.
        Check(fr[3] == 0f && fr[4] == 0f && fr[5] == 1f, "frame: bitangent = sign × (normal × tangent)");
        Check(AbtfSceneSetup.SurfaceFrame(1f, 0f, 0f, 2f, 0f, 0f, 1f) == null
              && AbtfSceneSetup.SurfaceFrame(1f, 0f, 0f, 0f, 0f, 0f, 1f) == null
              && AbtfSceneSetup.SurfaceFrame(float.NaN, 0f, 0f, 0f, 0f, 1f, 1f) == null,
              "frame: parallel, zero or NaN vectors give null (the identity)");

        // The accuracy measure's direction sets.
        var g = new AbtfAngleGrid(new[] { 10f, 35f, 70f }, new[] { 0f, 90f, 180f, 300f });
        float[][] nodes = AbtfAccuracy.NodeDirections(g), mid = AbtfAccuracy.MidDirections(g);
        Check(nodes.Length == 13 && nodes[12][2] == 1f && mid.Length == 12, "13 node directions (pole last), 12 mid directions");
        float[] seam = mid[3]; // θ 5°, φ half-way between 300° and 360°
        Check(Close(Math.Atan2(seam[1], seam[0]) * 180.0 / Math.PI, -30.0, 1e-4) && Close(Math.Acos(seam[2]) * 180.0 / Math.PI, 5.0, 1e-4),
              "the last mid direction of a ring crosses the φ seam (330°), the first ring sits half-way to the pole");
        Check(double.IsPositiveInfinity(AbtfAccuracy.Psnr(0.0)) && Close(AbtfAccuracy.Psnr(0.01), 20.0, 1e-12), "PSNR of 0 and 0.01");
    }
}
