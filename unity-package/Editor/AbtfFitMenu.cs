// The analytic fit in a scene: as a far level of detail (GameObject > ABTF > Add Fit LOD), and in place of
// the measured material where the ABTF shader takes no part (Tools > ABTF > Use Fit Materials: HDRP path
// tracing, lightmap baking), and back (Use Measured Materials). The fit is the import's (Fit Fallback).

using UnityEditor;
using UnityEditor.SceneManagement;
using UnityEngine;

namespace Abtf.Editor
{
    public static class AbtfFitMenu
    {
        /// <summary>The import info of the ABTF material a renderer draws: its AbtfSurface's, else the info
        /// sub-asset beside the renderer's material. Null for other materials.</summary>
        public static AbtfMaterialInfo InfoOf(Renderer r)
        {
            var surface = r.GetComponent<AbtfSurface>();
            if (surface != null && surface.info != null)
                return surface.info;
            return InfoBeside(r.sharedMaterial);
        }

        private static AbtfMaterialInfo InfoBeside(Material m)
        {
            if (m == null)
                return null;
            string path = AssetDatabase.GetAssetPath(m);
            if (string.IsNullOrEmpty(path))
                return null;
            foreach (Object o in AssetDatabase.LoadAllAssetsAtPath(path))
            {
                var info = o as AbtfMaterialInfo;
                if (info != null)
                    return info;
            }
            return null;
        }

        /// <summary>The measured material of the import a fit material belongs to.</summary>
        private static Material MeasuredBeside(AbtfMaterialInfo info)
        {
            foreach (Object o in AssetDatabase.LoadAllAssetsAtPath(AssetDatabase.GetAssetPath(info)))
            {
                var m = o as Material;
                if (m != null && m != info.fitMaterial)
                    return m;
            }
            return null;
        }

        [MenuItem("GameObject/ABTF/Add Fit LOD")]
        private static void AddFitLod()
        {
            int done = 0;
            foreach (GameObject go in Selection.gameObjects)
            {
                var r = go.GetComponent<Renderer>();
                AbtfMaterialInfo info = r != null ? InfoOf(r) : null;
                if (info == null || info.fitMaterial == null)
                {
                    Debug.LogWarning("ABTF: " + go.name + " draws no imported ABTF material with a fit (import it " +
                                     "with Fit Fallback on)", go);
                    continue;
                }
                var surface = go.GetComponent<AbtfSurface>();
                Vector2 tiling = surface != null ? surface.Tiling() : Vector2.one;
                try
                {
                    AbtfFitLod.Build(r, info.fitMaterial, tiling, AbtfFitLod.DefaultFitBelow, AbtfFitLod.DefaultCullBelow);
                    EditorUtility.SetDirty(go);
                    done++;
                }
                catch (System.ArgumentException e)
                {
                    Debug.LogWarning("ABTF: " + e.Message, go);
                }
            }
            if (done > 0)
                EditorSceneManager.MarkAllScenesDirty();
        }

        [MenuItem("Tools/ABTF/Use Fit Materials")]
        private static void UseFit()
        {
            Swap(true);
        }

        [MenuItem("Tools/ABTF/Use Measured Materials")]
        private static void UseMeasured()
        {
            Swap(false);
        }

        /// <summary>Every AbtfSurface of the open scenes draws the fit (or the measured material), and every
        /// other renderer's imported ABTF materials are swapped for their fits (or back).</summary>
        public static int Swap(bool fit)
        {
            int swapped = 0;
            foreach (AbtfSurface s in Object.FindObjectsByType<AbtfSurface>(FindObjectsSortMode.InstanceID))
            {
                if (s.useFit == fit)
                    continue;
                s.useFit = fit;
                s.Apply();
                EditorUtility.SetDirty(s);
                swapped++;
            }
            foreach (Renderer r in Object.FindObjectsByType<Renderer>(FindObjectsSortMode.InstanceID))
            {
                if (r.GetComponent<AbtfSurface>() != null)
                    continue;
                Material[] materials = r.sharedMaterials;
                bool changed = false;
                for (int i = 0; i < materials.Length; i++)
                {
                    AbtfMaterialInfo info = InfoBeside(materials[i]);
                    if (info == null || info.fitMaterial == null)
                        continue;
                    bool isFit = materials[i] == info.fitMaterial;
                    Material other = fit ? (isFit ? null : info.fitMaterial) : (isFit ? MeasuredBeside(info) : null);
                    if (other == null)
                        continue;
                    materials[i] = other;
                    changed = true;
                }
                if (!changed)
                    continue;
                r.sharedMaterials = materials;
                EditorUtility.SetDirty(r);
                swapped++;
            }
            if (swapped > 0)
                EditorSceneManager.MarkAllScenesDirty();
            Debug.Log("ABTF: " + swapped + " renderer(s) now draw the " + (fit ? "fit" : "measured") + " materials");
            return swapped;
        }
    }
}
