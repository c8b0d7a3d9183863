// A scene set-up as the importer and AbtfSurface serialize it: which light directions a scene will ever
// use, so that only the layers those can read are loaded (abtf_plan, native/src/plan.rs). No UnityEngine
// (System.Serializable is what Unity serializes): tested under mono.

using System;
using Abtf.Interop;

namespace Abtf
{
    /// <summary>One light of a scene set-up (angles in degrees, tangent space: θ from the normal, φ
    /// counter-clockwise from +u).</summary>
    [Serializable]
    public struct AbtfSceneLightSetup
    {
        /// <summary>Key: fixed at (θ, φ) within the cone. Orbit: at θ within the cone, any φ. Hemisphere:
        /// anywhere above the surface. World: the direction toward the light in world space, taken into
        /// tangent space by the surface frame.</summary>
        public AbtfSceneLightKind kind;
        public float thetaDeg;
        public float phiDeg;
        /// <summary>Half-angle of the cone of positions the light takes, [0, 180].</summary>
        public float coneDeg;
        /// <summary>World: the direction toward the light (any non-zero length).</summary>
        public float directionX, directionY, directionZ;

        public AbtfSceneLight ToNative()
        {
            switch (kind)
            {
                case AbtfSceneLightKind.Key: return AbtfSceneLight.Key(thetaDeg, phiDeg, coneDeg);
                case AbtfSceneLightKind.Orbit: return AbtfSceneLight.Orbit(thetaDeg, coneDeg);
                case AbtfSceneLightKind.Hemisphere: return AbtfSceneLight.Hemisphere();
                case AbtfSceneLightKind.World: return AbtfSceneLight.World(directionX, directionY, directionZ, coneDeg);
                default:
                    // Passed through: the library names the bad kind.
                    return new AbtfSceneLight { kind = (uint)kind, thetaDeg = thetaDeg, phiDeg = phiDeg, coneDeg = coneDeg };
            }
        }
    }

    /// <summary>Load only what a scene needs: off (the default) loads every layer.</summary>
    [Serializable]
    public struct AbtfSceneSetup
    {
        /// <summary>Plan the load from the lights below (else every layer is loaded).</summary>
        public bool enabled;
        public AbtfSceneLightSetup[] lights;
        /// <summary>The scene needs the material's φ dependence (off: every light is looked up at the first
        /// azimuth — ABTF_ISOTROPIC — and only that azimuth is loaded).</summary>
        public bool anisotropy;
        /// <summary>Views leave the normal and the observer fall-off is wanted.</summary>
        public bool observerFalloff;
        /// <summary>How far the surfaces' normals stray from the nominal frame, degrees [0, 180]: a curved
        /// object needs its whole spread here (90 for a hemisphere of normals, 180 for a sphere).</summary>
        public float normalConeDeg;

        /// <summary>Off, with the defaults a scene plan starts from.</summary>
        public static AbtfSceneSetup Default
        {
            get
            {
                return new AbtfSceneSetup
                {
                    lights = new AbtfSceneLightSetup[0],
                    anisotropy = true,
                    observerFalloff = true,
                };
            }
        }

        /// <summary>The surface frame abtf_plan takes for World lights (row-major 3 × 3: tangent, bitangent,
        /// normal in world space) from a world tangent, normal and the mesh's bitangent sign (its
        /// tangent.w): the normal normalised, the tangent made orthogonal to it (Gram-Schmidt) and
        /// normalised, the bitangent sign × (normal × tangent) — the frame the shaders build per pixel
        /// (AbtfTangentFrame in ShaderLibrary/AbtfLighting.hlsl), so v runs along the bitangent. Null when
        /// either vector is zero or not finite, or they are parallel.</summary>
        public static float[] SurfaceFrame(float tx, float ty, float tz, float nx, float ny, float nz, float sign)
        {
            double nl = Math.Sqrt((double)nx * nx + (double)ny * ny + (double)nz * nz);
            if (!(nl > 0.0) || double.IsInfinity(nl))
                return null;
            double n0 = nx / nl, n1 = ny / nl, n2 = nz / nl;
            double d = tx * n0 + ty * n1 + tz * n2;
            double t0 = tx - d * n0, t1 = ty - d * n1, t2 = tz - d * n2;
            double tl = Math.Sqrt(t0 * t0 + t1 * t1 + t2 * t2);
            if (!(tl > 1e-6 * Math.Sqrt((double)tx * tx + (double)ty * ty + (double)tz * tz)) || double.IsInfinity(tl))
                return null;
            t0 /= tl; t1 /= tl; t2 /= tl;
            double sg = sign < 0f ? -1.0 : 1.0;
            double b0 = sg * (n1 * t2 - n2 * t1), b1 = sg * (n2 * t0 - n0 * t2), b2 = sg * (n0 * t1 - n1 * t0);
            return new[]
            {
                (float)t0, (float)t1, (float)t2,
                (float)b0, (float)b1, (float)b2,
                (float)n0, (float)n1, (float)n2,
            };
        }

        /// <summary>The scene for abtf_plan with the material's interpolation and optional extra lights
        /// (e.g. the directional lights of the open scene as World lights) and surface frame (row-major
        /// 3 × 3: tangent, bitangent, normal in world space; null = identity).</summary>
        public AbtfSceneDescription ToDescription(AbtfInterpolation interpolation, AbtfSceneLight[] extra,
                                                  float[] surfaceFrame)
        {
            int own = lights != null ? lights.Length : 0, more = extra != null ? extra.Length : 0;
            var all = new AbtfSceneLight[own + more];
            for (int i = 0; i < own; i++)
                all[i] = lights[i].ToNative();
            for (int i = 0; i < more; i++)
                all[own + i] = extra[i];
            return new AbtfSceneDescription
            {
                lights = all,
                interpolation = interpolation,
                anisotropy = anisotropy,
                observerFalloff = observerFalloff,
                normalConeDeg = normalConeDeg,
                surfaceFrame = surfaceFrame,
            };
        }
    }
}
