// What a PCA material binds beside its coefficient slices (ShaderLibrary/AbtfInput.hlsl, abtf_pca.hlsl):
// the _AbtfPca vector, the decode-table texels, and the check that the shaders can draw it. Also the
// scene-subset remap texels. No UnityEngine: tested under mono (tests/unity-interop).

using System;
using Abtf.Interop;

namespace Abtf
{
    /// <summary>The PCA shader tables, in the layout AbtfInput.hlsl declares.</summary>
    public static class AbtfPcaTables
    {
        /// <summary>The most basis functions the shipped shaders reconstruct (ABTF_PCA_MAX_BASIS in
        /// ShaderLibrary/abtf_pca.hlsl: the loops unroll to it).</summary>
        public const int ShaderMaxBasis = 16;

        /// <summary>Throws UNSUPPORTED, naming what to do, for a PCA the shipped shaders cannot draw:
        /// more than <see cref="ShaderMaxBasis"/> functions, or tables whose sizes disagree with k.</summary>
        public static void CheckDrawable(AbtfPcaInfo p)
        {
            uint k = p.basisCount;
            if (k == 0)
                throw new AbtfException(AbtfStatus.InvalidArgument, "the file is not a PCA (basis count 0)");
            if (k > ShaderMaxBasis)
                throw new AbtfException(AbtfStatus.Unsupported, string.Format(
                    "the file's PCA has {0} basis functions; the ABTF shaders reconstruct at most {1}: convert it " +
                    "with `abtf convert in.abtf out.abtf --representation pca{1}-f16` (or fewer functions)",
                    k, ShaderMaxBasis));
            if (k % 4 != 0 || p.coefficientSlices != k / 2 || p.basisSlices != k / 4)
                throw new AbtfException(AbtfStatus.Unsupported, string.Format(
                    "the file's PCA tables disagree: {0} functions, {1} coefficient slices, {2} basis slices " +
                    "(the shaders need k a multiple of 4, k / 2 and k / 4)", k, p.coefficientSlices, p.basisSlices));
        }

        /// <summary>_AbtfPca: (k, basis rows, basis columns, 0).</summary>
        public static float[] Params(AbtfPcaInfo p)
        {
            return new float[] { p.basisCount, p.basisHeight, p.basisWidth, 0f };
        }

        /// <summary>_AbtfPcaDecode's texels: an RGBA float texture <paramref name="slices"/> wide and 2
        /// rows high, row 0 the scales, row 1 the offsets, 4 floats per texel, row-major (what
        /// Texture2D.SetPixelData takes for TextureFormat.RGBAFloat). <paramref name="scale"/> and
        /// <paramref name="offset"/> are <see cref="AbtfFile.PcaDecode"/>'s tables.</summary>
        public static float[] DecodeTexels(float[] scale, float[] offset, uint slices)
        {
            if (scale == null || offset == null)
                throw new ArgumentNullException(scale == null ? "scale" : "offset");
            int n = 4 * (int)slices;
            if (slices == 0 || scale.Length < n || offset.Length < n)
                throw new ArgumentException(string.Format(
                    "decode tables for {0} slices need {1} floats each (got {2} and {3})",
                    slices, n, scale.Length, offset.Length));
            var t = new float[2 * n];
            Array.Copy(scale, 0, t, 0, n);
            Array.Copy(offset, 0, t, n, n);
            return t;
        }

        /// <summary>_AbtfRemap's texels (RFloat, one row, one texel per stored slice of the material): the
        /// compacted slice holding it, or −1 when the plan did not load it (AbtfPlan.Remap).</summary>
        public static float[] RemapTexels(int[] remap)
        {
            if (remap == null || remap.Length == 0)
                throw new ArgumentException("a remap table has one entry per stored slice", "remap");
            var t = new float[remap.Length];
            for (int i = 0; i < remap.Length; i++)
                t[i] = remap[i]; // exact: |slice| < 2^24 (the library caps layers far below)
            return t;
        }
    }
}
