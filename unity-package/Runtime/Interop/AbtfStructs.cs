// Blittable mirrors of the C structs (native/include/abtf.h, ABI version 1): same field order, same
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
        /// <summary>1 = RGBA8 sRGB, 2 = RGBA8 linear, 3 = RGBA16F linear (see <see cref="AbtfTexelFormat"/>);
        /// 16 / 17 = a PCA's coefficient slices, not colours (see <c>AbtfTexelFormats.Colour</c>).</summary>
        public uint texelFormat;
        /// <summary>Bytes per texel (4 or 8).</summary>
        public uint bytesPerTexel;
        /// <summary>The pole node (θ = 0) = thetaCount × phiCount; for a raw file also its stored layer.</summary>
        public uint poleNode;
        /// <summary>1 when the stored values include cos θ of the light.</summary>
        public uint cosineIncluded;
        /// <summary>Decoded bytes of one layer at mip 0.</summary>
        public ulong layerBytes;
        /// <summary>Decoded bytes of one layer over all its mips.</summary>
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
        /// <summary>0.</summary>
        public uint reserved;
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
                    return (AbtfTexelFormat)code;
                case PcaHalf:
                case PcaUnorm8:
                    throw new AbtfException(AbtfStatus.Unsupported,
                        "the file stores a PCA (texel format " + code + ": coefficient slices, not colours); " +
                        "the Unity loader does not reconstruct PCA materials yet. Convert it to raw layers: " +
                        "abtf convert in.abtf out.abtf --representation rgba16f");
                default:
                    throw new AbtfException(AbtfStatus.Unsupported,
                        "unknown texel format code " + code + " (1, 2, 3: colours; 16, 17: PCA)");
            }
        }
    }

    /// <summary>Mirror of <c>AbtfLookup</c>: grid nodes (layer0..3 are node indices: for a raw file node i is stored layer i) and weights for a light direction.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfLookup
    {
        /// <summary>Used slots, 0..4 (0 at or below the horizon).</summary>
        public uint count;
        public uint layer0, layer1, layer2, layer3;
        public float weight0, weight1, weight2, weight3;

        /// <summary>Layer index of slot i (0..3).</summary>
        public uint Layer(int i)
        {
            switch (i)
            {
                case 0: return layer0;
                case 1: return layer1;
                case 2: return layer2;
                case 3: return layer3;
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
