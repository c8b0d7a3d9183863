// What a choice of representation and interpolation costs on one material, measured with the library's
// own CPU reference (abtf_evaluate): the importer's inspector shows it so that a user trades quality for
// memory knowingly. No UnityEngine: tested under mono against the Rust library's figures
// (tests/unity-interop, xtask/src/unity/fixtures.rs computes the same measure in Rust).
//
// The measure: linear RGB of the material under test and of a reference, both evaluated at the texel
// centres of a SampleSide × SampleSide grid over (u, v), for a set of light directions, viewed along the
// normal; PSNR = −10 log10(mean squared difference) with peak 1 (as `abtf diff`), over all directions, and
// the worst single direction's.

using System;
using Abtf.Interop;

namespace Abtf
{
    /// <summary>One comparison's figures.</summary>
    public struct AbtfAccuracyResult
    {
        /// <summary>PSNR over every direction and sample, dB (+∞ when identical).</summary>
        public double psnrDb;
        /// <summary>The worst single direction's PSNR, dB.</summary>
        public double worstPsnrDb;
        /// <summary>Index of that direction in the list compared.</summary>
        public int worstDirection;
        /// <summary>Light directions compared.</summary>
        public int directions;
    }

    public static class AbtfAccuracy
    {
        /// <summary>Samples per side of the (u, v) grid: 256 texels per direction.</summary>
        public const int SampleSide = 16;

        /// <summary>A tangent-space direction (x along u, y along v, z the normal) at polar angle θ and
        /// azimuth φ, degrees; computed in double, rounded once (xtask's Rust side does the same).</summary>
        public static float[] Direction(double thetaDeg, double phiDeg)
        {
            double t = thetaDeg * Math.PI / 180.0, p = phiDeg * Math.PI / 180.0;
            return new[] { (float)(Math.Sin(t) * Math.Cos(p)), (float)(Math.Sin(t) * Math.Sin(p)), (float)Math.Cos(t) };
        }

        /// <summary>Every measured direction: each ring at each azimuth, ring by ring, then the pole. At
        /// these any interpolation returns the measured image itself, so a comparison there against the
        /// raw layers isolates the representation's error (a PCA's fit, a texel format's rounding).</summary>
        public static float[][] NodeDirections(AbtfAngleGrid grid)
        {
            var d = new float[grid.ThetaCount * grid.PhiCount + 1][];
            int n = 0;
            foreach (float t in grid.ThetaDeg)
                foreach (float p in grid.PhiDeg)
                    d[n++] = Direction(t, p);
            d[n] = new[] { 0f, 0f, 1f };
            return d;
        }

        /// <summary>The directions half-way between measured ones: θ midway between neighbouring rings
        /// (and between the pole and the first ring when it is above 0°), φ midway between neighbouring
        /// azimuths, the last pair across the 360° seam (one azimuth: at it). Where interpolation orders
        /// disagree most.</summary>
        public static float[][] MidDirections(AbtfAngleGrid grid)
        {
            float[] th = grid.ThetaDeg, ph = grid.PhiDeg;
            int rings = th.Length - 1 + (th[0] > 0f ? 1 : 0);
            var d = new float[rings * ph.Length][];
            int n = 0;
            for (int i = th[0] > 0f ? -1 : 0; i + 1 < th.Length; i++)
            {
                double t = ((i < 0 ? 0.0 : th[i]) + th[i + 1]) / 2.0;
                for (int j = 0; j < ph.Length; j++)
                {
                    double p = ph.Length == 1 ? ph[0]
                        : j + 1 < ph.Length ? (ph[j] + (double)ph[j + 1]) / 2.0
                        : (ph[j] + (ph[0] + 360.0)) / 2.0;
                    d[n++] = Direction(t, p);
                }
            }
            return d;
        }

        /// <summary>Compares <paramref name="test"/> (interpolated with <paramref name="testMode"/>) with
        /// <paramref name="reference"/> (with <paramref name="referenceMode"/>) at <paramref name="lights"/>.
        /// <paramref name="progress"/>, when given, gets the fraction done after each direction.</summary>
        public static AbtfAccuracyResult Compare(AbtfFile test, AbtfInterpolation testMode, AbtfFile reference,
                                                 AbtfInterpolation referenceMode, float[][] lights,
                                                 Action<float> progress)
        {
            if (test == null || reference == null)
                throw new ArgumentNullException(test == null ? "test" : "reference");
            if (lights == null || lights.Length == 0)
                throw new ArgumentException("at least one light direction", "lights");
            float[] view = { 0f, 0f, 1f };
            double total = 0.0;
            var r = new AbtfAccuracyResult { worstPsnrDb = double.PositiveInfinity, directions = lights.Length };
            // Direction outermost: each direction's slices are decoded once (the library's decode cache).
            for (int l = 0; l < lights.Length; l++)
            {
                double sum = 0.0;
                for (int y = 0; y < SampleSide; y++)
                {
                    float v = (y + 0.5f) / SampleSide;
                    for (int x = 0; x < SampleSide; x++)
                    {
                        float u = (x + 0.5f) / SampleSide;
                        float[] a = test.Evaluate(u, v, lights[l], view, testMode);
                        float[] b = reference.Evaluate(u, v, lights[l], view, referenceMode);
                        for (int c = 0; c < 3; c++)
                        {
                            double e = (double)a[c] - b[c];
                            sum += e * e;
                        }
                    }
                }
                double p = Psnr(sum / (3 * SampleSide * SampleSide));
                if (p < r.worstPsnrDb || l == 0)
                {
                    r.worstPsnrDb = p;
                    r.worstDirection = l;
                }
                total += sum;
                if (progress != null)
                    progress((l + 1f) / lights.Length);
            }
            r.psnrDb = Psnr(total / (3.0 * SampleSide * SampleSide * lights.Length));
            return r;
        }

        /// <summary>−10 log10(mse), +∞ for 0 (peak 1).</summary>
        public static double Psnr(double mse)
        {
            return mse <= 0.0 ? double.PositiveInfinity : -10.0 * Math.Log10(mse);
        }
    }
}
