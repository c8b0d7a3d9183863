// Blittable mirrors of the C structs (native/include/abtf.h, ABI version 2): same field order, same
// widths, LayoutKind.Sequential. Fixed-size C arrays are spelled out as fields (no `fixed` buffers, so
// no unsafe code is needed to read them); the accessors index them.

using System;
using System.Runtime.InteropServices;

namespace Abtf.Interop
{
    /// <summary>Mirror of <c>AbtfLimits</c>: upper bounds a reader enforces before allocating.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfLimits
    {
        /// <summary>Largest width or height of mip 0, texels.</summary>
        public uint maxDimension;
        /// <summary>Most stored slices (raw: one layer per node, the pole node included; PCA: coefficient slices).</summary>
        public uint maxLayers;
        /// <summary>Most decoded bytes of one layer's mip 0.</summary>
        public ulong maxLayerBytes;
        /// <summary>Most decoded bytes over all layers and mips.</summary>
        public ulong maxTotalBytes;
        /// <summary>Largest metadata (JSON) chunk, bytes.</summary>
        public ulong maxMetadataBytes;
        /// <summary>Most chunks in the file's chunk table.</summary>
        public uint maxChunks;
        /// <summary>Most grid nodes, θ count × φ count (the pole node not counted). ABI 2.</summary>
        public uint maxGridNodes;
    }

    /// <summary>Mirror of <c>AbtfInfo</c>: what a file holds.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfInfo
    {
        /// <summary>Width of mip 0, texels.</summary>
        public uint width;
        /// <summary>Height of mip 0, texels.</summary>
        public uint height;
        /// <summary>Number of measured polar angles θ (rings).</summary>
        public uint thetaCount;
        /// <summary>Number of measured azimuths φ.</summary>
        public uint phiCount;
        /// <summary>Stored slices (what ReadLayer reads): for a raw file one layer per node (thetaCount ×
        /// phiCount measured layers, then the pole layer); for a PCA the coefficient slices.</summary>
        public uint layerCount;
        /// <summary>Mip levels per layer (1 = mip 0 only).</summary>
        public uint mipCount;
        /// <summary>1 = RGBA8 sRGB, 2 = RGBA8 linear, 3 = RGBA16F linear, 4 = BC7 linear, 5 = BC7 sRGB,
        /// 6 = BC6H (see <see cref="AbtfTexelFormat"/>); 16 / 17 = a PCA's coefficient slices, not colours
        /// (see <c>AbtfTexelFormats.Colour</c>).</summary>
        public uint texelFormat;
        /// <summary>Bytes per texel of what ReadLayer gives (4 or 8; see <see cref="layerTexelFormat"/>).</summary>
        public uint bytesPerTexel;
        /// <summary>The pole node (θ = 0) = thetaCount × phiCount; for a raw file also its stored layer.</summary>
        public uint poleNode;
        /// <summary>1 when the stored values include cos θ of the light.</summary>
        public uint cosineIncluded;
        /// <summary>Bytes ReadLayer gives for one layer at mip 0 (texels; a BC file's decoded).</summary>
        public ulong layerBytes;
        /// <summary>The same over all its mips.</summary>
        public ulong layerBytesAllMips;
        /// <summary>Physical width of the whole image in millimetres.</summary>
        public float sizeMmWidth;
        /// <summary>Physical height of the whole image in millimetres.</summary>
        public float sizeMmHeight;
        /// <summary>The file's observer fall-off strength, [0, 1].</summary>
        public float falloffStrength;
        /// <summary>The file's observer fall-off exponent, ≥ 0.</summary>
        public float falloffExponent;
        /// <summary>Format version (major).</summary>
        public uint versionMajor;
        /// <summary>Format version (minor).</summary>
        public uint versionMinor;
        /// <summary>Grid nodes (what a lookup indexes): thetaCount × phiCount + the pole node.</summary>
        public uint nodeCount;
        /// <summary>The texel format ReadLayer gives (1–3): texelFormat for 1–3, what BC blocks decode to
        /// (4 → 2, 5 → 1, 6 → 3), a PCA's coefficient storage (16 → 3, 17 → 2). (Was reserved, 0, before
        /// format 1.2.)</summary>
        public uint layerTexelFormat;
    }

    /// <summary>The on-disk texel formats (<see cref="AbtfInfo.texelFormat"/>).</summary>
    public enum AbtfTexelFormat : uint
    {
        /// <summary>8-bit RGBA, RGB sRGB-encoded, A linear.</summary>
        Rgba8Srgb = 1,
        /// <summary>8-bit RGBA, linear.</summary>
        Rgba8Linear = 2,
        /// <summary>16-bit float RGBA (little-endian binary16), linear.</summary>
        Rgba16Float = 3,
        /// <summary>BC7 blocks, linear (format 1.2; decode to 8-bit RGBA).</summary>
        Bc7Linear = 4,
        /// <summary>BC7 blocks, RGB sRGB-encoded (format 1.2).</summary>
        Bc7Srgb = 5,
        /// <summary>BC6H blocks, unsigned half floats (format 1.2; A reads 1).</summary>
        Bc6h = 6,
    }

    /// <summary>Which texel-format codes are colours the loader may upload as they are.</summary>
    public static class AbtfTexelFormats
    {
        /// <summary>Texel-format code of a PCA file whose coefficient slices are RGBA16F.</summary>
        public const uint PcaHalf = 16;
        /// <summary>Texel-format code of a PCA file whose coefficient slices are RGBA8.</summary>
        public const uint PcaUnorm8 = 17;

        /// <summary>The colour format of a file's texel-format code. A PCA file (16 / 17) stores
        /// coefficient slices, not colours: uploading them as a colour texture would show garbage, and this
        /// loader does not reconstruct PCA materials yet, so it is refused with UNSUPPORTED and a message
        /// saying what to do; so is an unknown code.</summary>
        public static AbtfTexelFormat Colour(uint code)
        {
            switch (code)
            {
                case (uint)AbtfTexelFormat.Rgba8Srgb:
                case (uint)AbtfTexelFormat.Rgba8Linear:
                case (uint)AbtfTexelFormat.Rgba16Float:
                case (uint)AbtfTexelFormat.Bc7Linear:
                case (uint)AbtfTexelFormat.Bc7Srgb:
                case (uint)AbtfTexelFormat.Bc6h:
                    return (AbtfTexelFormat)code;
                case PcaHalf:
                case PcaUnorm8:
                    throw new AbtfException(AbtfStatus.Unsupported,
                        "the file stores a PCA (texel format " + code + ": coefficient slices, not colours); " +
                        "the Unity loader does not reconstruct PCA materials yet. Convert it to raw layers: " +
                        "abtf convert in.abtf out.abtf --representation rgba16f");
                default:
                    throw new AbtfException(AbtfStatus.Unsupported,
                        "unknown texel format code " + code + " (1, 2, 3: colours; 4, 5, 6: BC7 / BC6H; 16, 17: PCA)");
            }
        }

        /// <summary>Whether a format stores 4 × 4 blocks (BC7, BC6H).</summary>
        public static bool IsBlock(AbtfTexelFormat f)
        {
            return f == AbtfTexelFormat.Bc7Linear || f == AbtfTexelFormat.Bc7Srgb || f == AbtfTexelFormat.Bc6h;
        }

        /// <summary>The texel format a block format decodes to (what ReadLayer gives); others unchanged.</summary>
        public static AbtfTexelFormat Decoded(AbtfTexelFormat f)
        {
            switch (f)
            {
                case AbtfTexelFormat.Bc7Linear: return AbtfTexelFormat.Rgba8Linear;
                case AbtfTexelFormat.Bc7Srgb: return AbtfTexelFormat.Rgba8Srgb;
                case AbtfTexelFormat.Bc6h: return AbtfTexelFormat.Rgba16Float;
                default: return f;
            }
        }
    }

    /// <summary>Mirror of <c>AbtfLookup</c>: the grid nodes (indices into 0..nodeCount of <see cref="AbtfInfo"/>;
    /// for a raw file node i is stored layer i, for a PCA file nodes are not slices) and weights for a light
    /// direction.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfLookup
    {
        /// <summary>Used slots, 0..4 (0 at or below the horizon).</summary>
        public uint count;
        /// <summary>Node indices of slots 0..3 (C: <c>nodes[4]</c>).</summary>
        public uint node0, node1, node2, node3;
        public float weight0, weight1, weight2, weight3;

        /// <summary>Node index of slot i (0..3).</summary>
        public uint Node(int i)
        {
            switch (i)
            {
                case 0: return node0;
                case 1: return node1;
                case 2: return node2;
                case 3: return node3;
                default: throw new ArgumentOutOfRangeException("i");
            }
        }

        /// <summary>Weight of slot i (0..3).</summary>
        public float Weight(int i)
        {
            switch (i)
            {
                case 0: return weight0;
                case 1: return weight1;
                case 2: return weight2;
                case 3: return weight3;
                default: throw new ArgumentOutOfRangeException("i");
            }
        }

        // The names before "node" meant one thing everywhere (issue 24): a lookup returns grid nodes.
        // Kept so code written against them still compiles, with a warning saying what to use.
        [Obsolete("A lookup returns grid nodes: use Node(i)")]
        public uint Layer(int i) { return Node(i); }
        [Obsolete("Use node0")] public uint layer0 { get { return node0; } }
        [Obsolete("Use node1")] public uint layer1 { get { return node1; } }
        [Obsolete("Use node2")] public uint layer2 { get { return node2; } }
        [Obsolete("Use node3")] public uint layer3 { get { return node3; } }
    }

    /// <summary>Mirror of <c>AbtfLookupWide</c>: the Catmull-Rom taps (abtf_lookup_wide), up to 4 rows (θ nodes)
    /// × 4 columns (azimuths). Not a plain weighted sum; per RGB channel: each row r &lt; rows is the pole
    /// node's sample when bit r of poleRowMask is set (or when cols is 1), else Σ_c colWeight(c) ·
    /// sample(Node(r, c)) clamped to [min, max] of columns 1 and 2; with 4 rows V = Σ_r rowWeight(r) · R_r
    /// clamped to [min, max] of rows 1 and 2 (1 row: V = R_0); the colour is scale · V.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfLookupWide
    {
        /// <summary>Rows used: 0 (at or below the horizon), 1 (grazing, or only a θ = 0 ring) or 4.</summary>
        public uint rows;
        /// <summary>Columns used: 0 (no rows), 1 (a file with one φ) or 4.</summary>
        public uint cols;
        /// <summary>Bit r set: row r is the pole node.</summary>
        public uint poleRowMask;
        /// <summary>Node indices (into 0..nodeCount of <see cref="AbtfInfo"/>), node[r * 4 + c].</summary>
        public uint node0, node1, node2, node3, node4, node5, node6, node7,
                    node8, node9, node10, node11, node12, node13, node14, node15;
        /// <summary>Catmull-Rom weights of the rows (may be negative; sum to 1).</summary>
        public float rowWeight0, rowWeight1, rowWeight2, rowWeight3;
        /// <summary>Catmull-Rom weights of the columns (the same for every ring row).</summary>
        public float colWeight0, colWeight1, colWeight2, colWeight3;
        /// <summary>Applied last: the grazing fade past the last ring (1 inside, 0 with no rows).</summary>
        public float scale;

        /// <summary>Node of entry i = r * 4 + c (0..15).</summary>
        public uint Node(int i)
        {
            switch (i)
            {
                case 0: return node0;
                case 1: return node1;
                case 2: return node2;
                case 3: return node3;
                case 4: return node4;
                case 5: return node5;
                case 6: return node6;
                case 7: return node7;
                case 8: return node8;
                case 9: return node9;
                case 10: return node10;
                case 11: return node11;
                case 12: return node12;
                case 13: return node13;
                case 14: return node14;
                case 15: return node15;
                default: throw new ArgumentOutOfRangeException("i");
            }
        }

        /// <summary>Node at row r, column c (0..3 each).</summary>
        public uint Node(int r, int c)
        {
            if (c < 0 || c > 3)
                throw new ArgumentOutOfRangeException("c");
            return Node(r * 4 + c);
        }

        /// <summary>Weight of row r (0..3).</summary>
        public float RowWeight(int r)
        {
            switch (r)
            {
                case 0: return rowWeight0;
                case 1: return rowWeight1;
                case 2: return rowWeight2;
                case 3: return rowWeight3;
                default: throw new ArgumentOutOfRangeException("r");
            }
        }

        /// <summary>Weight of column c (0..3).</summary>
        public float ColWeight(int c)
        {
            switch (c)
            {
                case 0: return colWeight0;
                case 1: return colWeight1;
                case 2: return colWeight2;
                case 3: return colWeight3;
                default: throw new ArgumentOutOfRangeException("c");
            }
        }

        /// <summary>Whether row r is the pole node.</summary>
        public bool IsPoleRow(int r)
        {
            return r >= 0 && r < 32 && (poleRowMask & (1u << r)) != 0;
        }
    }

    /// <summary>Mirror of <c>AbtfTilingInfo</c>: how the material covers a larger surface (abtf_get_tiling).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfTilingInfo
    {
        /// <summary>0: it repeats (ABTF_TILING_REPEAT); 1: a 4 × 4 atlas of Wang tiles (ABTF_TILING_WANG).</summary>
        public uint method;
        /// <summary>Tiles per atlas row and column: 4 for a Wang atlas, 1 otherwise.</summary>
        public uint atlasTiles;
        /// <summary>One surface tile, texels.</summary>
        public uint tileWidth;
        public uint tileHeight;

        /// <summary>True for a Wang tile atlas (the shaders' ABTF_TILING_WANG keyword).</summary>
        public bool IsWang
        {
            get { return method == 1; }
        }
    }

    /// <summary>Mirror of <c>AbtfPcaInfo</c>: what a PCA file holds (abtf_get_pca_info); all 0 for raw layers.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfPcaInfo
    {
        /// <summary>k, the number of basis functions (luminance uses all k, chroma Co and Cg the first k / 2).</summary>
        public uint basisCount;
        /// <summary>Coefficient slices, k / 2: the file's layers (ReadLayer).</summary>
        public uint coefficientSlices;
        /// <summary>How the slices are stored: 3 = RGBA16F, 2 = RGBA8 linear; decoded = offset + scale × stored.</summary>
        public uint coefficientFormat;
        /// <summary>Basis texture slices (RGBA16F), k / 4.</summary>
        public uint basisSlices;
        /// <summary>Basis texture width: the azimuths plus a copy of the first.</summary>
        public uint basisWidth;
        /// <summary>Basis texture height: the pole row plus one row per ring with θ &gt; 0.</summary>
        public uint basisHeight;
        /// <summary>Bytes of the whole basis texture: basisSlices × basisWidth × basisHeight × 8.</summary>
        public ulong basisBytes;
    }

    /// <summary>Mirror of <c>AbtfSplitLookup</c>: each tap as (array, slice) and weight.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfSplitLookup
    {
        public uint count;
        public uint array0, array1, array2, array3;
        public uint slice0, slice1, slice2, slice3;
        public float weight0, weight1, weight2, weight3;

        public uint Array(int i)
        {
            return i == 0 ? array0 : i == 1 ? array1 : i == 2 ? array2 : array3;
        }

        public uint Slice(int i)
        {
            return i == 0 ? slice0 : i == 1 ? slice1 : i == 2 ? slice2 : slice3;
        }

        public float Weight(int i)
        {
            return i == 0 ? weight0 : i == 1 ? weight1 : i == 2 ? weight2 : weight3;
        }
    }

    /// <summary>Mirror of <c>AbtfFalloff</c>: f = 1 − strength · (1 − cos(θv)^exponent).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfFalloff
    {
        /// <summary>In [0, 1]; 0 turns the fall-off off.</summary>
        public float strength;
        /// <summary>Finite, ≥ 0.</summary>
        public float exponent;

        public AbtfFalloff(float strength, float exponent)
        {
            this.strength = strength;
            this.exponent = exponent;
        }
    }

    /// <summary>Mirror of <c>AbtfGpuCaps</c>.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfGpuCaps
    {
        public uint maxArrayLayers;
        public uint maxImageDimension2d;
        public uint textureCompressionBc;
    }

    /// <summary>Mirror of <c>AbtfArraySplit</c>: layer l is in array l / layersPerArray, slice l % layersPerArray.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfArraySplit
    {
        public uint layersPerArray;
        public uint arrayCount;
        public uint lastArrayLayers;
    }

    /// <summary>Mirror of <c>AbtfUploadDesc</c>. Zero a field for its default.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfUploadDesc
    {
        /// <summary>Pointer to textureCount native texture pointers (GetNativeTexturePtr()); copied by the call.</summary>
        public IntPtr textures;
        public uint textureCount;
        public uint layersPerArray;
        public ulong stagingBytes;
        public uint stagingSlots;
        public uint workerThreads;
    }
}
