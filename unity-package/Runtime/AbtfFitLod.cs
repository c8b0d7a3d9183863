// The analytic fit as a level of detail: the measured material up close, the fit (a Lit material, a few
// texture reads) once the object covers less of the screen, nothing below a last threshold. Unity's
// LODGroup (UnityCsReference Runtime/Export/Graphics/LOD.bindings.cs, identical in 6000.0.78f1 and
// 2022.3.76f1: LOD(float screenRelativeTransitionHeight, Renderer[] renderers) line 23, SetLODs line 81,
// RecalculateBounds line 73): each LOD is drawn while the object's screen-relative height is above its
// transition height, so the heights must fall from LOD 0 to the last.

using System;
using UnityEngine;

namespace Abtf
{
    public static class AbtfFitLod
    {
        /// <summary>Below this screen-relative height the fit draws instead of the measured material.</summary>
        public const float DefaultFitBelow = 0.25f;

        /// <summary>Below this the object is culled.</summary>
        public const float DefaultCullBelow = 0.005f;

        /// <summary>The name of the child that draws the fit.</summary>
        public const string ChildName = "ABTF fit LOD";

        /// <summary>The LODGroup's transition heights, LOD 0 (measured) then LOD 1 (the fit). Engine-free.
        /// Throws unless 0 ≤ cullBelow &lt; fitBelow &lt; 1.</summary>
        public static float[] TransitionHeights(float fitBelow, float cullBelow)
        {
            if (!(fitBelow > 0f && fitBelow < 1f))
                throw new ArgumentOutOfRangeException("fitBelow", fitBelow,
                    "the fit's screen height must lie between 0 and 1 (exclusive)");
            if (!(cullBelow >= 0f && cullBelow < fitBelow))
                throw new ArgumentOutOfRangeException("cullBelow", cullBelow,
                    "the cull height must be at least 0 and below the fit's screen height " + fitBelow);
            return new[] { fitBelow, cullBelow };
        }

        /// <summary>Gives <paramref name="measured"/>'s object a LODGroup: LOD 0 the measured renderer, LOD 1 a
        /// child (<see cref="ChildName"/>) drawing the same mesh with <paramref name="fit"/>, its texture scale
        /// <paramref name="tiling"/> (AbtfSurface.Tiling(), so both levels repeat alike). Run again, it reuses
        /// the group and its fit child. Throws when the renderer has no MeshFilter with a mesh.</summary>
        public static LODGroup Build(Renderer measured, Material fit, Vector2 tiling, float fitBelow, float cullBelow)
        {
            if (measured == null)
                throw new ArgumentNullException("measured");
            if (fit == null)
                throw new ArgumentNullException("fit", "the material has no fit (import it with Fit Fallback on)");
            float[] heights = TransitionHeights(fitBelow, cullBelow);
            var filter = measured.GetComponent<MeshFilter>();
            if (filter == null || filter.sharedMesh == null)
                throw new ArgumentException(measured.name + " has no MeshFilter with a mesh: a fit LOD draws the same mesh",
                                            "measured");
            LODGroup group = measured.GetComponent<LODGroup>();
            if (group == null)
                group = measured.gameObject.AddComponent<LODGroup>();
            MeshRenderer child = ExistingChild(group, measured);
            if (child == null)
            {
                var go = new GameObject(ChildName);
                go.transform.SetParent(measured.transform, false);
                go.AddComponent<MeshFilter>();
                child = go.AddComponent<MeshRenderer>();
            }
            child.transform.localPosition = Vector3.zero;
            child.transform.localRotation = Quaternion.identity;
            child.transform.localScale = Vector3.one;
            child.GetComponent<MeshFilter>().sharedMesh = filter.sharedMesh;
            Material m = fit;
            if (tiling != Vector2.one)
            {
                m = new Material(fit) { name = fit.name + " (tiled)" };
                // The Lit shaders' [MainTexture] scale applies to all of their maps.
                m.mainTextureScale = tiling;
            }
            child.sharedMaterial = m;
            child.shadowCastingMode = measured.shadowCastingMode;
            group.SetLODs(new[]
            {
                new LOD(heights[0], new[] { measured }),
                new LOD(heights[1], new Renderer[] { child }),
            });
            group.RecalculateBounds();
            return group;
        }

        /// <summary>The fit child of an earlier Build: the renderer of LOD 1 when the group is one this made.</summary>
        private static MeshRenderer ExistingChild(LODGroup group, Renderer measured)
        {
            LOD[] lods = group.GetLODs();
            if (lods == null || lods.Length != 2 || lods[1].renderers == null || lods[1].renderers.Length != 1)
                return null;
            var r = lods[1].renderers[0] as MeshRenderer;
            return r != null && r != measured && r.name == ChildName ? r : null;
        }
    }
}
