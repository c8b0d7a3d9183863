// Tools ▸ ABTF ▸ Build Demo Scene: two scenes' worth of objects in one new scene, from the .abtf files
// found under the sample's folder (or anywhere in Assets):
//   - figure 1: a curved panel and a sphere with two ABTF materials under a light that orbits;
//   - figure 2: a 2 × 2 grid — plain 2D texturing (the file's pole image on the pipeline's lit shader)
//     against the ABTF material, each under two light directions (one point light per row);
//   - a design-review corner: car paint on a body panel and fabric on a cushion, on a floor receiving
//     their shadows, under the sun and the sky (when abtf-car-paint / abtf-fabric are imported).
// Make the files with `cargo xtask unity-sample` (abtf synthesize + abtf assemble) and copy them here.

using System.Collections.Generic;
using System.Linq;
using Abtf.Interop;
using UnityEditor;
using UnityEditor.SceneManagement;
using UnityEngine;
using UnityEngine.Rendering;

namespace Abtf.Samples.Editor
{
    public static class AbtfDemoScene
    {
        [MenuItem("Tools/ABTF/Build Demo Scene")]
        public static void Build()
        {
            List<string> files = AssetDatabase.FindAssets("", new[] { "Assets" })
                .Select(AssetDatabase.GUIDToAssetPath)
                .Where(p => p.EndsWith(".abtf"))
                .Distinct()
                .OrderBy(p => p)
                .ToList();
            if (files.Count == 0)
            {
                EditorUtility.DisplayDialog("ABTF demo",
                    "No .abtf files under Assets/. Run `cargo xtask unity-sample` in the ABTF repository and copy " +
                    "target/unity-sample/*.abtf into this project.", "OK");
                return;
            }
            string panelFile = files.FirstOrDefault(p => p.Contains("panel")) ?? files[0];
            string sphereFile = files.FirstOrDefault(p => p.Contains("sphere")) ?? files[files.Count - 1];
            var panelMaterial = AssetDatabase.LoadAssetAtPath<Material>(panelFile);
            var sphereMaterial = AssetDatabase.LoadAssetAtPath<Material>(sphereFile);
            if (panelMaterial == null || sphereMaterial == null)
            {
                EditorUtility.DisplayDialog("ABTF demo", "The .abtf import failed: see the Console.", "OK");
                return;
            }

            EditorSceneManager.NewScene(NewSceneSetup.DefaultGameObjects, NewSceneMode.Single);
            Light sun = Object.FindFirstObjectByType<Light>();
            sun.gameObject.AddComponent<AbtfOrbitLight>();
            Camera cam = Camera.main;
            cam.transform.position = new Vector3(0f, 1.2f, -4.5f);
            cam.transform.LookAt(new Vector3(0f, 0.6f, 0f));

            // Figure 1: curved panel + sphere.
            var panel = new GameObject("ABTF curved panel", typeof(MeshFilter), typeof(MeshRenderer));
            panel.GetComponent<MeshFilter>().sharedMesh = CurvedPanel(1.6f, 1.0f, 1.8f, 48);
            panel.transform.position = new Vector3(-0.9f, 0.6f, 0f);
            AddSurface(panel, panelFile, panelMaterial);
            GameObject sphere = GameObject.CreatePrimitive(PrimitiveType.Sphere);
            sphere.name = "ABTF sphere";
            sphere.transform.position = new Vector3(0.9f, 0.6f, 0f);
            AddSurface(sphere, sphereFile, sphereMaterial);

            // Figure 2: plain texture vs ABTF, under two light directions (rows), off to the right.
            Texture2D plain = PoleImage(panelFile);
            Material plainMaterial = PlainLit(plain);
            var origin = new Vector3(6f, 0f, 0f);
            for (int row = 0; row < 2; row++)
            {
                Vector3 rowCentre = origin + new Vector3(0f, 2.2f * row, 0f);
                for (int col = 0; col < 2; col++)
                {
                    GameObject quad = GameObject.CreatePrimitive(PrimitiveType.Quad);
                    quad.name = (col == 0 ? "plain 2D texture" : "ABTF") + ", light " + (row + 1);
                    quad.transform.position = rowCentre + new Vector3(col == 0 ? -1.1f : 1.1f, 1f, 0f);
                    quad.transform.localScale = new Vector3(2f, 2f, 1f);
                    if (col == 0)
                        quad.GetComponent<Renderer>().sharedMaterial = plainMaterial;
                    else
                        AddSurface(quad, panelFile, panelMaterial);
                }
                // Grazing light from the left on row 0, from the upper right on row 1.
                var lamp = new GameObject("light " + (row + 1)).AddComponent<Light>();
                lamp.type = LightType.Point;
                lamp.range = 3.5f;
                lamp.intensity = 2.5f;
                lamp.transform.position = rowCentre + (row == 0 ? new Vector3(-3f, 1f, -0.6f) : new Vector3(2.2f, 2.2f, -1.2f));
            }
            // Figure 3, a design-review corner at x = −6: car paint on a body-like curved panel and fabric on
            // a cushion, on a floor that receives their shadows, under the scene's sun (a new scene's
            // directional light casts soft shadows) and its procedural sky.
            string paintFile = files.FirstOrDefault(p => p.Contains("car-paint"));
            string fabricFile = files.FirstOrDefault(p => p.Contains("fabric"));
            var paintMaterial = paintFile != null ? AssetDatabase.LoadAssetAtPath<Material>(paintFile) : null;
            var fabricMaterial = fabricFile != null ? AssetDatabase.LoadAssetAtPath<Material>(fabricFile) : null;
            if (paintMaterial != null && fabricMaterial != null)
            {
                var corner = new Vector3(-6f, 0f, 0f);
                GameObject floor = GameObject.CreatePrimitive(PrimitiveType.Plane);
                floor.name = "floor (receives the ABTF objects' shadows)";
                floor.transform.position = corner;
                floor.transform.localScale = new Vector3(0.5f, 1f, 0.5f);
                floor.GetComponent<Renderer>().sharedMaterial = PlainLit(null);
                var body = new GameObject("ABTF car paint (body panel)", typeof(MeshFilter), typeof(MeshRenderer));
                body.GetComponent<MeshFilter>().sharedMesh = CurvedPanel(1.8f, 0.9f, 1.2f, 64);
                body.transform.position = corner + new Vector3(-0.8f, 0.6f, 0.3f);
                AddSurface(body, paintFile, paintMaterial);
                GameObject cushion = GameObject.CreatePrimitive(PrimitiveType.Sphere);
                cushion.name = "ABTF fabric (cushion)";
                cushion.transform.position = corner + new Vector3(0.9f, 0.25f, -0.2f);
                cushion.transform.localScale = new Vector3(1.2f, 0.4f, 1.0f);
                AddSurface(cushion, fabricFile, fabricMaterial);
            }
            Selection.activeObject = panel;
            Debug.Log("ABTF demo scene built from " + panelFile + " and " + sphereFile +
                      ". Enter Play mode to orbit the light. The 2 × 2 comparison is at x = 6" +
                      (paintMaterial != null && fabricMaterial != null
                          ? "; car paint and fabric under the sun and sky at x = −6 (the sky reaches them through " +
                            "their environment light: turn Ambient light off in the import settings to compare)."
                          : "; add abtf-car-paint.abtf and abtf-fabric.abtf (cargo xtask unity-sample) for the " +
                            "car paint and fabric corner."));
        }

        private static void AddSurface(GameObject go, string file, Material material)
        {
            var s = go.AddComponent<AbtfSurface>();
            s.material = material;
            s.info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(file);
            s.Apply();
        }

        /// <summary>A cylinder section (width along the arc, height, radius), uv 0..1, with normals and tangents.</summary>
        private static Mesh CurvedPanel(float width, float height, float radius, int segments)
        {
            var vertices = new List<Vector3>();
            var uvs = new List<Vector2>();
            var triangles = new List<int>();
            float arc = width / radius;
            for (int i = 0; i <= segments; i++)
            {
                float u = (float)i / segments;
                float a = (u - 0.5f) * arc;
                var p = new Vector3(Mathf.Sin(a) * radius, 0f, radius - Mathf.Cos(a) * radius);
                vertices.Add(p + new Vector3(0f, -height / 2f, 0f));
                vertices.Add(p + new Vector3(0f, height / 2f, 0f));
                uvs.Add(new Vector2(u, 0f));
                uvs.Add(new Vector2(u, 1f));
                if (i < segments)
                {
                    int b = 2 * i;
                    triangles.AddRange(new[] { b, b + 1, b + 2, b + 1, b + 3, b + 2 });
                }
            }
            var mesh = new Mesh { name = "ABTF curved panel" };
            mesh.SetVertices(vertices);
            mesh.SetUVs(0, uvs);
            mesh.SetTriangles(triangles, 0);
            mesh.RecalculateNormals();
            mesh.RecalculateTangents();
            mesh.RecalculateBounds();
            return mesh;
        }

        /// <summary>The file's pole image (light along the normal) as an ordinary 2D texture.</summary>
        private static Texture2D PoleImage(string file)
        {
            using (AbtfFile f = AbtfFile.Open(file))
            {
                AbtfInfo info = f.Info();
                AbtfArrayPlan plan = AbtfArrayPlan.For(info, 0, int.MaxValue, AbtfTexelTarget.Rgba8);
                byte[] raw = f.ReadLayer((int)info.poleNode, 0);
                byte[] rgba8 = raw;
                if (plan.Converts)
                {
                    rgba8 = new byte[raw.Length / 2];
                    AbtfTexels.HalfToRgba8Srgb(raw, rgba8);
                }
                var t = new Texture2D(plan.Width, plan.Height, TextureFormat.RGBA32, false, plan.Linear);
                t.name = System.IO.Path.GetFileNameWithoutExtension(file) + " pole image";
                t.SetPixelData(rgba8, 0, 0);
                t.Apply(false, false);
                return t;
            }
        }

        /// <summary>The pipeline's own lit shader with a texture (or none: plain grey).</summary>
        private static Material PlainLit(Texture2D texture)
        {
            string tag;
            bool urp = AbtfMaterialSetup.ActivePipeline(out tag) == AbtfPipeline.Universal;
            Shader s = Shader.Find(urp ? "Universal Render Pipeline/Lit" : "Standard");
            var m = new Material(s) { name = texture != null ? "plain 2D texture" : "plain grey" };
            if (texture != null)
                m.SetTexture(urp ? "_BaseMap" : "_MainTex", texture);
            m.SetFloat(urp ? "_Smoothness" : "_Glossiness", 0.2f);
            return m;
        }
    }
}
