// How a file's angle lists reach the shader: uniform spacing as two scalars per axis, anything else as
// a small lookup texture (keyword ABTF_ANGLE_TABLE). No UnityEngine: tested under mono.

using System;

namespace Abtf
{
    /// <summary>The measured angle lists of a material and their shader encoding.</summary>
    public sealed class AbtfAngleGrid
    {
        /// <summary>Largest deviation, degrees, of a stored angle from start + i · step that still counts
        /// as uniform spacing (the shader rebuilds uniform angles in float; ties may move by this much).</summary>
        public const float UniformTolerance = 1e-4f;

        /// <summary>Polar angles θ of the rings, degrees, increasing.</summary>
        public readonly float[] ThetaDeg;

        /// <summary>Azimuths φ, degrees, increasing, in [0, 360).</summary>
        public readonly float[] PhiDeg;

        public AbtfAngleGrid(float[] thetaDeg, float[] phiDeg)
        {
            if (thetaDeg == null || thetaDeg.Length == 0)
                throw new ArgumentException("at least one θ is needed", "thetaDeg");
            if (phiDeg == null || phiDeg.Length == 0)
                throw new ArgumentException("at least one φ is needed", "phiDeg");
            ThetaDeg = (float[])thetaDeg.Clone();
            PhiDeg = (float[])phiDeg.Clone();
        }

        public int ThetaCount
        {
            get { return ThetaDeg.Length; }
        }

        public int PhiCount
        {
            get { return PhiDeg.Length; }
        }

        /// <summary>Index of the pole layer (after the θ × φ grid).</summary>
        public int PoleLayer
        {
            get { return ThetaDeg.Length * PhiDeg.Length; }
        }

        /// <summary>More than one azimuth: the shader blends in φ (else keyword ABTF_ISOTROPIC).</summary>
        public bool IsAnisotropic
        {
            get { return PhiDeg.Length > 1; }
        }

        /// <summary>Both lists are start + i · step within <see cref="UniformTolerance"/>.</summary>
        public bool IsUniform
        {
            get
            {
                float s, d;
                return Uniform(ThetaDeg, out s, out d) && Uniform(PhiDeg, out s, out d);
            }
        }

        /// <summary>(start, step) of θ for the shader's scalar accessors (step 0 for one ring).</summary>
        public void ThetaStartStep(out float start, out float step)
        {
            Uniform(ThetaDeg, out start, out step);
        }

        /// <summary>(start, step) of φ for the shader's scalar accessors (step 0 for one azimuth).</summary>
        public void PhiStartStep(out float start, out float step)
        {
            Uniform(PhiDeg, out start, out step);
        }

        /// <summary>Width of the angle table texture: row 0 holds θ, row 1 φ, unused texels 0.</summary>
        public int TableWidth
        {
            get { return Math.Max(ThetaDeg.Length, PhiDeg.Length); }
        }

        /// <summary>The angle table's texels, row-major (2 × TableWidth floats), for an RFloat texture.</summary>
        public float[] TableTexels()
        {
            int w = TableWidth;
            var t = new float[2 * w];
            Array.Copy(ThetaDeg, 0, t, 0, ThetaDeg.Length);
            Array.Copy(PhiDeg, 0, t, w, PhiDeg.Length);
            return t;
        }

        private static bool Uniform(float[] a, out float start, out float step)
        {
            start = a[0];
            step = a.Length > 1 ? (a[a.Length - 1] - a[0]) / (a.Length - 1) : 0f;
            for (int i = 0; i < a.Length; i++)
            {
                float rebuilt = start + i * step;
                if (Math.Abs(rebuilt - a[i]) > UniformTolerance)
                    return false;
            }
            return true;
        }
    }
}
