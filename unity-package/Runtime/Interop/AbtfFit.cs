// The analytic fit through the C ABI (abtf_fit_begin … abtf_fit_free; native/src/fitted.rs): the
// material as glTF-style PBR maps, what the importer's fallback material and LOD are made of. The maps'
// encodings are native/src/analytic_maps.rs's table (one definition, shared with `abtf fit`). No UnityEngine.

using System;
using System.Runtime.InteropServices;

namespace Abtf.Interop
{
    /// <summary>Mirror of <c>AbtfFitModel</c>: the analytic model of a fit.</summary>
    public enum AbtfFitModel : uint
    {
        /// <summary>Diffuse only, with the shading normal.</summary>
        Lambert = 0,
        /// <summary>Diffuse + isotropic GGX (F0 colour, roughness).</summary>
        Ggx = 1,
        /// <summary>Diffuse + anisotropic GGX (KHR_materials_anisotropy's strength and direction).</summary>
        GgxAniso = 2,
    }

    /// <summary>Mirror of <c>AbtfFitMap</c>: one RGBA8 map of a fit, rows bottom first.</summary>
    public enum AbtfFitMap : uint
    {
        /// <summary>Diffuse albedo, sRGB (HDRP Lit _BaseColorMap).</summary>
        BaseColor = 0,
        /// <summary>Tangent-space normal × ½ + ½, +Y = +v (Unity's convention), linear; A = 1.</summary>
        Normal = 1,
        /// <summary>G perceptual roughness, B metallic 0, linear (glTF).</summary>
        MetallicRoughness = 2,
        /// <summary>F0 / (0.04 · specularColorFactor), sRGB (KHR_materials_specular).</summary>
        SpecularColor = 3,
        /// <summary>RG direction × ½ + ½, B strength, linear (KHR_materials_anisotropy).</summary>
        Anisotropy = 4,
        /// <summary>Per-texel RMS error / residualScale, linear grey.</summary>
        Residual = 5,
        /// <summary>RGB F0 (sRGB), A smoothness (URP Lit / Built-in Standard _SpecGlossMap; HDRP _SpecularColorMap).</summary>
        SpecularSmoothness = 6,
        /// <summary>R metallic 0, G occlusion 1, B detail mask 1, A smoothness (HDRP Lit _MaskMap).</summary>
        HdrpMask = 7,
        /// <summary>Diffuse / (1 − max F0), sRGB: URP Lit _BaseMap, Built-in _MainTex, HDRP Specular Color
        /// _BaseColorMap (they scale the albedo by 1 − max F0 again).</summary>
        EnergyConservingBaseColor = 8,
        /// <summary>HDRP Lit Anisotropy (a metallic workflow): the base colour, sRGB.</summary>
        HdrpAnisoBaseColor = 9,
        /// <summary>HDRP Lit Anisotropy's _MaskMap: R metallic, G occlusion 1, B detail 1, A smoothness.</summary>
        HdrpAnisoMask = 10,
        /// <summary>HDRP Lit's _TangentMap: the anisotropy direction (cos, sin, 0) × ½ + ½, linear.</summary>
        HdrpTangent = 11,
        /// <summary>HDRP Lit's _AnisotropyMap: its anisotropy a (α_T = α (1 + a), α_B = α (1 − a)).</summary>
        HdrpAnisotropy = 12,
    }

    /// <summary>Mirror of <c>AbtfFitOptions</c>.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfFitOptions
    {
        public AbtfFitModel model;
        /// <summary>The mip whose nodes are fitted.</summary>
        public uint mip;
        /// <summary>The maps' longer side at most, texels (box-filtered); 0 = the mip's size.</summary>
        public uint maxSide;
    }

    /// <summary>Mirror of <c>AbtfFitProgress</c>.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfFitProgress
    {
        public uint finished;
        public uint nodesRead;
        public uint nodeCount;
        public ulong texelsFitted;
        public ulong texelCount;

        /// <summary>[0, 1]: reading the nodes counts for a tenth, fitting the texels for the rest.</summary>
        public float Fraction
        {
            get
            {
                double read = nodeCount == 0 ? 1.0 : (double)nodesRead / nodeCount;
                double fitted = texelCount == 0 ? 1.0 : (double)texelsFitted / texelCount;
                return (float)(0.1 * read + 0.9 * fitted);
            }
        }
    }

    /// <summary>Mirror of <c>AbtfFitInfo</c>: a finished fit's size, model and error (the file's units).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfFitInfo
    {
        public uint width;
        public uint height;
        public AbtfFitModel model;
        /// <summary>1 when the model differs from the one asked for (a one-rotation file: no anisotropy).</summary>
        public uint modelChanged;
        public uint directions;
        public uint reserved;
        /// <summary>Over every texel, direction and channel: 10 log10(1 / MSE).</summary>
        public double psnrDb;
        public double rmsMean;
        public double rmsP95;
        public double rmsMax;
        public double outlierFraction;
        public double specularColorFactor;
        public double residualScale;
    }

    /// <summary>A fit running on a thread of the library's own: poll <see cref="Progress"/> (or
    /// <see cref="Wait"/>), then read <see cref="Info"/> and the maps; dispose to free it (a running fit
    /// is cancelled).</summary>
    public sealed class AbtfFitJob : IDisposable
    {
        private readonly AbtfFitHandle _handle;

        private AbtfFitJob(AbtfFitHandle handle)
        {
            _handle = handle;
        }

        /// <summary>Starts fitting <paramref name="file"/> at <paramref name="mip"/>, the maps at most
        /// <paramref name="maxSide"/> texels on their longer side (0 = the mip's size).</summary>
        public static AbtfFitJob Begin(AbtfFile file, AbtfFitModel model, int mip, int maxSide)
        {
            if (file == null)
                throw new ArgumentNullException("file");
            if (mip < 0)
                throw new ArgumentOutOfRangeException("mip");
            if (maxSide < 0)
                throw new ArgumentOutOfRangeException("maxSide");
            var options = new AbtfFitOptions { model = model, mip = (uint)mip, maxSide = (uint)maxSide };
            AbtfFitHandle h;
            AbtfStatus st = AbtfNative.abtf_fit_begin(file.Handle, ref options, out h);
            if (st != AbtfStatus.Ok)
            {
                string message = AbtfNative.LastErrorMessage();
                h.Dispose();
                throw new AbtfException(st, message);
            }
            return new AbtfFitJob(h);
        }

        /// <summary>How far it is; never blocks.</summary>
        public AbtfFitProgress Progress()
        {
            AbtfFitProgress p;
            AbtfNative.Check(AbtfNative.abtf_fit_progress(_handle, out p));
            return p;
        }

        /// <summary>Blocks until the fit ends; a failed or cancelled fit throws with its message.</summary>
        public void Wait()
        {
            AbtfNative.Check(AbtfNative.abtf_fit_wait(_handle));
        }

        /// <summary>Asks the fit to stop; <see cref="Wait"/> then throws "the fit was cancelled".</summary>
        public void Cancel()
        {
            AbtfNative.Check(AbtfNative.abtf_fit_cancel(_handle));
        }

        /// <summary>The finished fit's size, model and error statistics.</summary>
        public AbtfFitInfo Info()
        {
            AbtfFitInfo info;
            AbtfNative.Check(AbtfNative.abtf_fit_get_info(_handle, out info));
            return info;
        }

        /// <summary>One map of the finished fit: width × height RGBA8 texels, rows bottom first (what
        /// Texture2D.SetPixelData takes for RGBA32).</summary>
        public byte[] ReadMap(AbtfFitMap map)
        {
            AbtfFitInfo info = Info();
            var dst = new byte[(long)info.width * info.height * 4];
            GCHandle pin = GCHandle.Alloc(dst, GCHandleType.Pinned);
            try
            {
                AbtfNative.Check(AbtfNative.abtf_fit_read_map(_handle, map, pin.AddrOfPinnedObject(),
                                                              new UIntPtr((ulong)dst.LongLength)));
            }
            finally
            {
                pin.Free();
            }
            return dst;
        }

        public void Dispose()
        {
            _handle.Dispose();
        }
    }
}
