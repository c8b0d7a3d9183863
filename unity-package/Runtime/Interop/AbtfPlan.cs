// Scene-driven loading through the C ABI (abtf_plan, abtf_keyword_name, abtf_upload_begin_subset): which
// stored slices a scene can ever read, their remap table and the shader keywords. Blittable mirrors of
// AbtfSceneLight / AbtfScene / AbtfPlanInfo (same field order and widths as native/include/abtf.h, ABI
// version 2) and the managed face, AbtfFile.Plan. No UnityEngine.

using System;
using System.Collections.Generic;
using System.Runtime.InteropServices;

namespace Abtf.Interop
{
    /// <summary>Mirror of <c>AbtfSceneLightKind</c>: what an <see cref="AbtfSceneLight"/> describes.</summary>
    public enum AbtfSceneLightKind : uint
    {
        /// <summary>Fixed in tangent space at (thetaDeg, phiDeg), anywhere within coneDeg of it.</summary>
        Key = 0,
        /// <summary>At elevation thetaDeg (within coneDeg), turning freely around the normal.</summary>
        Orbit = 1,
        /// <summary>Anywhere above the surface.</summary>
        Hemisphere = 2,
        /// <summary>A world-space direction toward the light, within coneDeg, taken into tangent space by
        /// the scene's surface frame.</summary>
        World = 3,
    }

    /// <summary>Mirror of <c>AbtfKeyword</c>: the bits of <see cref="AbtfPlanInfo.keywords"/>; each one's
    /// shader name is <see cref="AbtfNative.KeywordName"/>.</summary>
    [Flags]
    public enum AbtfKeyword : uint
    {
        None = 0,
        /// <summary>ABTF_NEAREST.</summary>
        Nearest = 1,
        /// <summary>ABTF_BILINEAR.</summary>
        Bilinear = 2,
        /// <summary>ABTF_CATMULL_ROM.</summary>
        CatmullRom = 4,
        /// <summary>ABTF_ISOTROPIC: lights are looked up at φ[0].</summary>
        Isotropic = 8,
        /// <summary>ABTF_OBSERVER_FALLOFF.</summary>
        ObserverFalloff = 16,
        /// <summary>ABTF_ADDITIONAL_LIGHTS: more than one light.</summary>
        AdditionalLights = 32,
        /// <summary>ABTF_LAYER_REMAP: the plan loads a subset; bind its remap table.</summary>
        LayerRemap = 64,
    }

    /// <summary>Mirror of <c>AbtfSceneLight</c>: one light of a scene, or a family of positions it takes.
    /// Angles in degrees. Build one with <see cref="Key"/>, <see cref="Orbit"/>, <see cref="Hemisphere"/>
    /// or <see cref="World"/>.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfSceneLight
    {
        /// <summary>An <see cref="AbtfSceneLightKind"/> value (the library checks it).</summary>
        public uint kind;
        /// <summary>KEY, ORBIT: polar angle from the normal, [0, 90].</summary>
        public float thetaDeg;
        /// <summary>KEY: azimuth, counter-clockwise from +u.</summary>
        public float phiDeg;
        /// <summary>KEY, ORBIT, WORLD: half-angle of the cone of positions, [0, 180].</summary>
        public float coneDeg;
        /// <summary>WORLD: the direction toward the light in world space (any non-zero length).</summary>
        public float directionX, directionY, directionZ;

        public static AbtfSceneLight Key(float thetaDeg, float phiDeg, float coneDeg)
        {
            return new AbtfSceneLight { kind = (uint)AbtfSceneLightKind.Key, thetaDeg = thetaDeg, phiDeg = phiDeg, coneDeg = coneDeg };
        }

        public static AbtfSceneLight Orbit(float thetaDeg, float coneDeg)
        {
            return new AbtfSceneLight { kind = (uint)AbtfSceneLightKind.Orbit, thetaDeg = thetaDeg, coneDeg = coneDeg };
        }

        public static AbtfSceneLight Hemisphere()
        {
            return new AbtfSceneLight { kind = (uint)AbtfSceneLightKind.Hemisphere };
        }

        public static AbtfSceneLight World(float x, float y, float z, float coneDeg)
        {
            return new AbtfSceneLight
            {
                kind = (uint)AbtfSceneLightKind.World, directionX = x, directionY = y, directionZ = z, coneDeg = coneDeg,
            };
        }
    }

    /// <summary>Mirror of <c>AbtfScene</c>. <see cref="lights"/> is a pointer the caller must keep pinned
    /// for the call; prefer <see cref="AbtfSceneDescription"/> with <see cref="AbtfFile.Plan"/>.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfScene
    {
        /// <summary>lightCount AbtfSceneLight structs (read during the call only).</summary>
        public IntPtr lights;
        /// <summary>Number of lights, ≥ 1.</summary>
        public uint lightCount;
        /// <summary>An <see cref="AbtfInterpolation"/> value.</summary>
        public uint interpolation;
        /// <summary>1 when the scene needs the material's φ dependence; 0 looks every light up at φ[0].</summary>
        public uint anisotropy;
        /// <summary>1 when views leave the normal and the observer fall-off is wanted.</summary>
        public uint observerFalloff;
        /// <summary>How far the surfaces' orientations stray from the nominal frame, degrees, [0, 180].</summary>
        public float normalConeDeg;
        /// <summary>The nominal surface frame for WORLD lights: rows tangent, bitangent, normal (row-major
        /// 3 × 3, world space). All zeros means the identity.</summary>
        public float frame00, frame01, frame02, frame10, frame11, frame12, frame20, frame21, frame22;
    }

    /// <summary>Mirror of <c>AbtfPlanInfo</c>: what abtf_plan decided.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct AbtfPlanInfo
    {
        /// <summary>Stored slices the plan loads (a PCA file: every coefficient slice).</summary>
        public uint layerCount;
        /// <summary>Stored slices of the whole material (entries of the remap table).</summary>
        public uint materialLayerCount;
        /// <summary><see cref="AbtfKeyword"/> bits.</summary>
        public uint keywords;
        /// <summary>Grid nodes the scene's lookups can name (raw file: = layerCount).</summary>
        public uint nodeCount;
        /// <summary>Decoded bytes the plan uploads (all mips; a PCA file: with the basis texture).</summary>
        public ulong bytes;
        /// <summary>Decoded bytes of the whole material (all mips).</summary>
        public ulong fullBytes;
    }

    /// <summary>A scene to plan for (the managed form of <c>AbtfScene</c>).</summary>
    public sealed class AbtfSceneDescription
    {
        /// <summary>At least one light.</summary>
        public AbtfSceneLight[] lights = new AbtfSceneLight[0];
        public AbtfInterpolation interpolation = AbtfInterpolation.Bilinear;
        /// <summary>False looks every light up at φ[0] (ABTF_ISOTROPIC) and loads that azimuth only.</summary>
        public bool anisotropy = true;
        /// <summary>True when views leave the normal and the observer fall-off is wanted.</summary>
        public bool observerFalloff = true;
        /// <summary>Degrees, [0, 180]: widens every cone.</summary>
        public float normalConeDeg;
        /// <summary>Row-major 3 × 3 (tangent, bitangent, normal in world space), or null for the identity.</summary>
        public float[] surfaceFrame;
    }

    /// <summary>A scene's plan for one material: the stored slices to load, in order (slice i of the
    /// compacted array holds stored slice <see cref="Layers"/>[i]), the remap table (every stored slice's
    /// place or −1: what the shader's ABTF_REMAP reads) and the keywords.</summary>
    public sealed class AbtfPlan
    {
        public AbtfPlanInfo Info { get; private set; }
        public uint[] Layers { get; private set; }
        public int[] Remap { get; private set; }

        internal AbtfPlan(AbtfPlanInfo info, uint[] layers, int[] remap)
        {
            Info = info;
            Layers = layers;
            Remap = remap;
        }

        /// <summary>The keyword bits.</summary>
        public AbtfKeyword Keywords
        {
            get { return (AbtfKeyword)Info.keywords; }
        }

        /// <summary>The set keywords' shader names, in bit order (from abtf_keyword_name).</summary>
        public string[] KeywordNames()
        {
            var names = new List<string>();
            for (int bit = 0; bit < 32; bit++)
            {
                uint b = 1u << bit;
                if ((Info.keywords & b) == 0)
                    continue;
                string n = AbtfNative.KeywordName(b);
                if (n != null)
                    names.Add(n);
            }
            return names.ToArray();
        }
    }

    public sealed partial class AbtfFile
    {
        /// <summary>Plans the scene's load (abtf_plan): every grid node its lookups can name for any
        /// direction its lights take, the stored slices those need, and the keywords. Read the subset with
        /// ReadLayer for each of <see cref="AbtfPlan.Layers"/>, or upload it with
        /// <see cref="BeginUploadSubset"/>.</summary>
        public AbtfPlan Plan(AbtfSceneDescription scene)
        {
            if (scene == null)
                throw new ArgumentNullException("scene");
            if (scene.surfaceFrame != null && scene.surfaceFrame.Length != 9)
                throw new ArgumentException("surfaceFrame needs 9 values (row-major 3 × 3), got " +
                                            scene.surfaceFrame.Length, "scene");
            AbtfSceneLight[] lights = scene.lights ?? new AbtfSceneLight[0];
            // An empty array still gets a valid pointer; the library answers a zero count itself.
            AbtfSceneLight[] pinned = lights.Length == 0 ? new AbtfSceneLight[1] : lights;
            GCHandle pin = GCHandle.Alloc(pinned, GCHandleType.Pinned);
            try
            {
                float[] f = scene.surfaceFrame ?? new float[9];
                var c = new AbtfScene
                {
                    lights = pin.AddrOfPinnedObject(),
                    lightCount = (uint)lights.Length,
                    interpolation = (uint)scene.interpolation,
                    anisotropy = scene.anisotropy ? 1u : 0u,
                    observerFalloff = scene.observerFalloff ? 1u : 0u,
                    normalConeDeg = scene.normalConeDeg,
                    frame00 = f[0], frame01 = f[1], frame02 = f[2],
                    frame10 = f[3], frame11 = f[4], frame12 = f[5],
                    frame20 = f[6], frame21 = f[7], frame22 = f[8],
                };
                // Ask the counts, then fill both tables.
                AbtfPlanInfo info;
                AbtfNative.Check(AbtfNative.abtf_plan(Handle, ref c, null, 0, null, 0, out info));
                var layers = new uint[info.layerCount];
                var remap = new int[info.materialLayerCount];
                AbtfNative.Check(AbtfNative.abtf_plan(Handle, ref c, layers, (uint)layers.Length, remap,
                                                      (uint)remap.Length, out info));
                return new AbtfPlan(info, layers, remap);
            }
            finally
            {
                pin.Free();
            }
        }

        /// <summary>Starts a Vulkan upload of a plan's subset: stored slice layers[i] goes to position i of
        /// the arrays (array i / layersPerArray, slice i % layersPerArray), which are sized for
        /// layers.Length slices. ABTF_STATUS_UNSUPPORTED on the CPU path.</summary>
        public AbtfUploadJob BeginUploadSubset(IntPtr[] nativeTextures, int layersPerArray, uint[] layers)
        {
            return AbtfUploadJob.Begin(this, nativeTextures, layersPerArray, layers);
        }
    }
}
