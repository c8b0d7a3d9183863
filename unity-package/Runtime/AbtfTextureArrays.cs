// Texture2DArrays for an .abtf file: the plan (size, mips, format, split over arrays) and the CPU path
// (decode straight into GetPixelData, then Apply), shared by the importer and the runtime loader.

using System;
using Abtf.Interop;
using Unity.Collections;
using Unity.Collections.LowLevel.Unsafe;
using UnityEngine;

namespace Abtf
{
    /// <summary>The texel format the arrays are created with.</summary>
    public enum AbtfTexelTarget
    {
        /// <summary>The file's own format: no conversion, so the Vulkan GPU path can take it
        /// (AbtfArrayPlan.GpuUploadFills). A BC7 / BC6H file's blocks as they are (BC7 / BC6H arrays) when
        /// mip 0 is a multiple of 4 texels, else its decoded texels (RGBA32 / RGBAHalf).</summary>
        FileFormat = 0,
        /// <summary>RGBA32 (sRGB for colour): 4 bytes a texel; RGBA16F files are clipped to [0, 1].</summary>
        Rgba8 = 1,
        /// <summary>RGBAHalf, linear: 8 bytes a texel, keeps values above 1.</summary>
        Rgba16F = 2,
    }

    /// <summary>How a file's layers become texture arrays.</summary>
    public sealed class AbtfArrayPlan
    {
        /// <summary>The file mip that becomes mip 0 (dropping larger mips for a max resolution).</summary>
        public int FirstFileMip;
        /// <summary>Mip 0 size of the arrays.</summary>
        public int Width, Height;
        /// <summary>Mips in each array.</summary>
        public int MipCount;
        public int LayerCount;
        public int LayersPerArray;
        public int ArrayCount;
        public TextureFormat Format;
        /// <summary>False for sRGB-encoded RGBA8 (the sampler decodes to linear).</summary>
        public bool Linear;
        /// <summary>The file's texel format.</summary>
        public AbtfTexelFormat FileFormat;
        /// <summary>Whether texels are converted on the way (disables the GPU path).</summary>
        public bool Converts;
        /// <summary>The arrays hold the file's BC7 / BC6H blocks as they are (Format BC7 / BC6H; FillLayer
        /// reads them with ReadStoredLayer).</summary>
        public bool Blocks;
        /// <summary>The file's texel format as stored: BC7 / BC6H for a block file whatever the arrays hold
        /// (FileFormat is then what it decodes to unless Blocks); a PCA's coefficient format.</summary>
        public AbtfTexelFormat StoredFormat;
        /// <summary>Stored slices of the whole material (the file's layers).</summary>
        public int MaterialLayerCount;
        /// <summary>A scene plan's subset: position i of the arrays holds stored slice SourceLayers[i]
        /// (ascending); null when every slice is loaded in order.</summary>
        public uint[] SourceLayers;
        /// <summary>The file's PCA (basisCount 0 for raw layers): the arrays hold its coefficient slices.</summary>
        public AbtfPcaInfo Pca;

        /// <summary>The arrays hold a PCA's coefficient slices (bind the basis and decode tables too).</summary>
        public bool IsPca
        {
            get { return Pca.basisCount != 0; }
        }

        /// <summary>The stored slice at position i of the arrays.</summary>
        public int SourceLayer(int i)
        {
            return SourceLayers != null ? (int)SourceLayers[i] : i;
        }

        /// <summary>Plans arrays for a file. maxResolution ≤ 0: the file's size; maxSlices: the platform's
        /// SystemInfo.maxTextureArraySlices (or less).</summary>
        public static AbtfArrayPlan For(AbtfInfo info, int maxResolution, int maxSlices, AbtfTexelTarget target)
        {
            return For(info, new AbtfPcaInfo(), null, maxResolution, maxSlices, target);
        }

        /// <summary>Plans arrays for a file that may be a PCA (<paramref name="pca"/> from
        /// AbtfFile.PcaInfo: its coefficient slices are kept in their stored format, whatever
        /// <paramref name="target"/>, since they are not colours) and may load a scene plan's subset
        /// (<paramref name="layers"/>: AbtfPlan.Layers, ascending; null = every stored slice).</summary>
        public static AbtfArrayPlan For(AbtfInfo info, AbtfPcaInfo pca, uint[] layers, int maxResolution, int maxSlices,
                                        AbtfTexelTarget target)
        {
            if (maxSlices < 1)
                throw new ArgumentOutOfRangeException("maxSlices", "at least one slice per texture array");
            var p = new AbtfArrayPlan();
            p.Pca = pca;
            if (pca.basisCount != 0)
            {
                AbtfPcaTables.CheckDrawable(pca);
                if (pca.coefficientFormat != (uint)AbtfTexelFormat.Rgba16Float
                    && pca.coefficientFormat != (uint)AbtfTexelFormat.Rgba8Linear)
                    throw new AbtfException(AbtfStatus.Unsupported,
                        "unknown PCA coefficient format " + pca.coefficientFormat + " (3: RGBA16F, 2: RGBA8 linear)");
                p.FileFormat = (AbtfTexelFormat)pca.coefficientFormat;
                target = AbtfTexelTarget.FileFormat;
            }
            else
            {
                // Refuses an unknown code with a message, before anything is sized.
                p.FileFormat = AbtfTexelFormats.Colour(info.texelFormat);
            }
            p.StoredFormat = p.FileFormat;
            p.MaterialLayerCount = (int)info.layerCount;
            if (layers != null)
            {
                if (layers.Length == 0)
                    throw new ArgumentException("a subset loads at least one slice", "layers");
                for (int i = 0; i < layers.Length; i++)
                    if (layers[i] >= info.layerCount || (i > 0 && layers[i] <= layers[i - 1]))
                        throw new ArgumentException(string.Format(
                            "a subset's slices ascend below the material's {0}: slice {1} is {2}",
                            info.layerCount, i, layers[i]), "layers");
                p.SourceLayers = (uint[])layers.Clone();
            }
            int first = 0;
            if (maxResolution > 0)
            {
                while (first + 1 < info.mipCount
                       && Math.Max(info.width >> first, info.height >> first) > maxResolution)
                    first++;
            }
            p.FirstFileMip = first;
            p.Width = Math.Max(1, (int)info.width >> first);
            p.Height = Math.Max(1, (int)info.height >> first);
            p.MipCount = (int)info.mipCount - first;
            p.LayerCount = layers != null ? layers.Length : (int)info.layerCount;
            p.LayersPerArray = Math.Min(p.LayerCount, maxSlices);
            p.ArrayCount = (p.LayerCount + p.LayersPerArray - 1) / p.LayersPerArray;
            if (p.IsPca && p.ArrayCount > 1)
                throw new AbtfException(AbtfStatus.Limit, string.Format(
                    "the PCA's {0} coefficient slices need {1} texture arrays of {2}; the shaders read them from one",
                    p.LayerCount, p.ArrayCount, p.LayersPerArray));
            if (p.ArrayCount > AbtfShaderIds.MaxArrays)
                throw new AbtfException(AbtfStatus.Limit, string.Format(
                    "{0} layers need {1} texture arrays of {2} slices; the shaders bind at most {3}",
                    p.LayerCount, p.ArrayCount, p.LayersPerArray, AbtfShaderIds.MaxArrays));
            if (AbtfTexelFormats.IsBlock(p.FileFormat))
            {
                // Unity creates BC arrays only when mip 0 is a multiple of 4 texels (UnityCsReference
                // Runtime/Export/Graphics/Texture.cs, Texture2DArray: "compressed formats" need block-sized
                // dimensions); otherwise the blocks are read decoded into an uncompressed array.
                if (target == AbtfTexelTarget.FileFormat && p.Width % 4 == 0 && p.Height % 4 == 0)
                {
                    p.Blocks = true;
                    p.Format = p.FileFormat == AbtfTexelFormat.Bc6h ? TextureFormat.BC6H : TextureFormat.BC7;
                    p.Linear = p.FileFormat != AbtfTexelFormat.Bc7Srgb;
                    p.Converts = false;
                    return p;
                }
                p.FileFormat = AbtfTexelFormats.Decoded(p.FileFormat);
            }
            bool fileIs8 = p.FileFormat != AbtfTexelFormat.Rgba16Float;
            bool want8 = target == AbtfTexelTarget.FileFormat ? fileIs8 : target == AbtfTexelTarget.Rgba8;
            p.Format = want8 ? TextureFormat.RGBA32 : TextureFormat.RGBAHalf;
            p.Linear = want8 ? p.FileFormat == AbtfTexelFormat.Rgba8Linear : true;
            p.Converts = want8 != fileIs8;
            if (want8 && !fileIs8)
                p.Linear = false; // RGBA16F → RGBA8 is encoded with the sRGB curve
            return p;
        }

        /// <summary>Whether the plugin's Vulkan upload (AbtfFile.BeginUpload, on the render thread) fills these
        /// arrays. It copies every mip from the file's mip 0, texels as stored, and decides alone what a block
        /// file gives: its blocks where the device samples BC and mip 0 is a whole number of blocks, else its
        /// decoded texels (native/ffi/src/vulkan/upload.rs, external_uploads_blocks; the job fails on arrays of
        /// another format). So the arrays must hold exactly that: no conversion, no dropped mip, and blocks
        /// exactly when the plugin copies blocks — a BC7 file asked for as RGBA8 on a device that samples BC
        /// would get blocks in RGBA32 arrays: it loads on the CPU path. <paramref name="deviceSamplesBc"/>:
        /// AbtfLoader.GpuSamplesBlocks().</summary>
        public bool GpuUploadFills(bool deviceSamplesBc)
        {
            if (Converts || FirstFileMip != 0)
                return false;
            bool pluginCopiesBlocks = AbtfTexelFormats.IsBlock(StoredFormat) && deviceSamplesBc
                                      && Width % 4 == 0 && Height % 4 == 0;
            return Blocks == pluginCopiesBlocks;
        }

        /// <summary>The array holding a layer and the slice in it.</summary>
        public void Locate(int layer, out int array, out int slice)
        {
            array = layer / LayersPerArray;
            slice = layer - array * LayersPerArray;
        }

        /// <summary>Slices of array a.</summary>
        public int SlicesOf(int a)
        {
            return a < ArrayCount - 1 ? LayersPerArray : LayerCount - (ArrayCount - 1) * LayersPerArray;
        }

        /// <summary>GPU memory of all arrays in their <see cref="Format"/>, bytes.</summary>
        public long Bytes()
        {
            return Bytes(Format);
        }

        /// <summary>GPU memory of all arrays in <paramref name="format"/>, bytes: the plan's own Format, or the
        /// BC7 / BC6H the importer compresses RGBA32 / RGBAHalf arrays to. Texels × 4 (RGBA32) or 8
        /// (RGBAHalf); BC7 / BC6H 16 bytes per 4 × 4 block of every mip (a partial block counts whole).</summary>
        public long Bytes(TextureFormat format)
        {
            bool blocks = format == TextureFormat.BC7 || format == TextureFormat.BC6H;
            if (!blocks && format != TextureFormat.RGBA32 && format != TextureFormat.RGBAHalf)
                throw new ArgumentException("texture arrays are RGBA32, RGBAHalf, BC7 or BC6H, not " + format, "format");
            long total = 0;
            for (int m = 0; m < MipCount; m++)
            {
                long w = Math.Max(1, Width >> m), h = Math.Max(1, Height >> m);
                if (blocks)
                    total += ((w + 3) / 4) * ((h + 3) / 4) * 16;
                else
                    total += w * h * (format == TextureFormat.RGBAHalf ? 8 : 4);
            }
            return total * LayerCount;
        }

        /// <summary>GPU memory of the tables beside the arrays, bytes: a PCA's basis (RGBA16F) and decode
        /// table (RGBA float, 2 rows), a subset's remap table (RFloat).</summary>
        public long TableBytes()
        {
            long b = 0;
            if (IsPca)
                b += (long)Pca.basisBytes + 2L * 16 * Pca.coefficientSlices;
            if (SourceLayers != null)
                b += 4L * MaterialLayerCount;
            return b;
        }
    }

    /// <summary>Creating and filling the arrays on the CPU path.</summary>
    public static class AbtfTextureArrays
    {
        /// <summary>New, empty arrays for a plan: linear filtering, repeat, no anisotropy.</summary>
        public static Texture2DArray[] Create(AbtfArrayPlan plan, string name)
        {
            var arrays = new Texture2DArray[plan.ArrayCount];
            for (int a = 0; a < arrays.Length; a++)
            {
                // createUninitialized: every texel is written (decoded into GetPixelData, or copied by the
                // plugin on the GPU path) before the array is drawn, so Unity need not clear it first
                // (UnityCsReference Runtime/Export/Graphics/Texture.cs: the 7-argument constructor exists in
                // 6000.0.78f1 and 2022.3.76f1).
                var t = new Texture2DArray(plan.Width, plan.Height, plan.SlicesOf(a), plan.Format, plan.MipCount,
                                           plan.Linear, true);
                t.name = arrays.Length == 1 ? name : name + " " + a;
                t.wrapMode = TextureWrapMode.Repeat;
                t.filterMode = plan.MipCount > 1 ? FilterMode.Trilinear : FilterMode.Bilinear;
                t.anisoLevel = 0;
                arrays[a] = t;
            }
            return arrays;
        }

        /// <summary>Decodes every mip of position <paramref name="layer"/> of the arrays (stored slice
        /// plan.SourceLayer(layer)) into their CPU memory (no Apply).
        /// scratch is reused between calls when texels are converted.</summary>
        public static unsafe void FillLayer(AbtfFile file, AbtfArrayPlan plan, Texture2DArray[] arrays, int layer,
                                            ref byte[] scratch, ref byte[] converted)
        {
            int a, slice;
            plan.Locate(layer, out a, out slice);
            int stored = plan.SourceLayer(layer);
            for (int mip = 0; mip < plan.MipCount; mip++)
            {
                int fileMip = plan.FirstFileMip + mip;
                NativeArray<byte> dst = arrays[a].GetPixelData<byte>(mip, slice);
                if (plan.Blocks)
                {
                    file.ReadStoredLayer(stored, fileMip, (IntPtr)NativeArrayUnsafeUtility.GetUnsafePtr(dst),
                                         dst.Length);
                    continue;
                }
                if (!plan.Converts)
                {
                    file.ReadLayer(stored, fileMip, (IntPtr)NativeArrayUnsafeUtility.GetUnsafePtr(dst), dst.Length);
                    continue;
                }
                long n = file.LayerSize(fileMip);
                if (scratch == null || scratch.Length != n)
                    scratch = new byte[n];
                file.ReadLayer(stored, fileMip, scratch);
                if (converted == null || converted.Length != dst.Length)
                    converted = new byte[dst.Length];
                if (plan.Format == TextureFormat.RGBA32)
                    AbtfTexels.HalfToRgba8Srgb(scratch, converted);
                else
                    AbtfTexels.Rgba8ToHalf(scratch, plan.FileFormat == AbtfTexelFormat.Rgba8Srgb, converted);
                NativeArray<byte>.Copy(converted, dst, dst.Length);
            }
        }

        /// <summary>Uploads the CPU memory to the GPU (mips are the file's; none are generated).</summary>
        public static void Apply(Texture2DArray[] arrays, bool makeNoLongerReadable)
        {
            foreach (Texture2DArray t in arrays)
                t.Apply(false, makeNoLongerReadable);
        }

        /// <summary>The most slices an imported array holds, whatever the Editor's GPU: Vulkan's required
        /// minimum of maxImageArrayLayers (256, Vulkan 1.3 specification, Required Limits) and OpenGL ES
        /// 3.0's GL_MAX_ARRAY_TEXTURE_LAYERS (256). An import must not depend on the machine that runs
        /// it, and a player on any device must be able to draw what the Editor imported; the runtime
        /// loader uses the device's own SystemInfo.maxTextureArraySlices instead.</summary>
        public const int PortableSliceCap = 256;
    }
}
