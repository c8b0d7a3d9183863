// Tools ▸ ABTF ▸ Build Demo Scene: two scenes' worth of objects in one new scene, from the .abtf files
// found under the sample's folder (or anywhere in Assets):
//   - figure 1: a curved panel and a sphere with two ABTF materials under a light that orbits;
//   - figure 2: a 2 × 2 grid — plain 2D texturing (the file's pole image on the pipeline's lit shader)
//     against the ABTF material, each under two light directions (one point light per row);
//   - a design-review corner: car paint on a body panel and fabric on a cushion, on a floor receiving
//     their shadows, under the sun and the sky (when abtf-car-paint / abtf-fabric are imported);
//   - a scene-features corner: the ABTF material under fog, a spot light's cookie, a light on another
//     layer, and shadowmask mixed lighting (Generate Lighting to bake it).
// Make the files with `cargo xtask unity-sample` (abtf synthesize + abtf assemble) and copy them here.

using System.Collections.Generic;
using System.Linq;
using System.Reflection;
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
            // Figure 4, at x = −12 and running away from the camera along +z: fog, a cookie, light layers and
            // shadowmask mixed lighting.
            string featuresLog = SceneFeaturesCorner(new Vector3(-12f, 0f, 0f), sun, panelFile, panelMaterial,
                                                     sphereFile, sphereMaterial);
            Selection.activeObject = panel;
            Debug.Log("ABTF demo scene built from " + panelFile + " and " + sphereFile +
                      ". Enter Play mode to orbit the light. The 2 × 2 comparison is at x = 6" +
                      (paintMaterial != null && fabricMaterial != null
                          ? "; car paint and fabric under the sun and sky at x = −6 (the sky reaches them through " +
                            "their environment light: turn Ambient light off in the import settings to compare)."
                          : "; add abtf-car-paint.abtf and abtf-fabric.abtf (cargo xtask unity-sample) for the " +
                            "car paint and fabric corner."));
            Debug.Log(featuresLog);
            string pipelineTag;
            if (AbtfMaterialSetup.ActivePipeline(out pipelineTag) == AbtfPipeline.HighDefinition)
                Debug.Log("ABTF demo under HDRP: the lamps keep the Built-in / URP intensities set here (2.5 – 5), " +
                          "which HDRP reads in its physical units, so they are dim next to the sun under HDRP's " +
                          "exposure: raise them in the Light inspector (e.g. 400 lm) or add a Volume with a fixed " +
                          "exposure. ABTF/HDRP Lit shades each light in its HDRP unit (Documentation~, HDRP).");
        }

        /// <summary>Figure 4: the scene features the ABTF shaders take in both pipelines, one station each along
        /// +z from <paramref name="corner"/>. Returns what to do and look for, for the Console.</summary>
        private static string SceneFeaturesCorner(Vector3 corner, Light sun, string panelFile, Material panelMaterial,
                                                  string sphereFile, Material sphereMaterial)
        {
            string tag;
            bool urp = AbtfMaterialSetup.ActivePipeline(out tag) == AbtfPipeline.Universal;

            // Fog, scene-wide and linear from 8 m: every earlier figure is nearer than that to the Main Camera
            // and stays clear, while this row of spheres, 8 m apart, fades into it.
            RenderSettings.fog = true;
            RenderSettings.fogMode = FogMode.Linear;
            RenderSettings.fogStartDistance = 8f;
            RenderSettings.fogEndDistance = 30f;
            RenderSettings.fogColor = new Color(0.62f, 0.68f, 0.76f);
            for (int i = 0; i < 4; i++)
            {
                GameObject s = GameObject.CreatePrimitive(PrimitiveType.Sphere);
                s.name = "ABTF sphere in the fog " + (i + 1);
                s.transform.position = corner + new Vector3(-4f, 0.75f, 8f * i); // beyond the lamps' reach
                s.transform.localScale = new Vector3(1.5f, 1.5f, 1.5f);
                AddSurface(s, sphereFile, sphereMaterial);
            }

            // A light on another layer: a warm point light midway in front of two ABTF spheres lights the left
            // one only. ForcePixel here and below: a Built-in pixel light whatever the quality level's pixel
            // light count (cookies and the shadowmask need one); URP ignores it.
            GameObject lit = GameObject.CreatePrimitive(PrimitiveType.Sphere);
            lit.name = "ABTF sphere on the point light's layer";
            lit.transform.position = corner + new Vector3(-0.7f, 0.6f, 0f);
            AddSurface(lit, sphereFile, sphereMaterial);
            GameObject unlit = GameObject.CreatePrimitive(PrimitiveType.Sphere);
            unlit.name = "ABTF sphere on another layer (not lit by the point light)";
            unlit.transform.position = corner + new Vector3(0.7f, 0.6f, 0f);
            AddSurface(unlit, sphereFile, sphereMaterial);
            var layerLamp = new GameObject("point light (one layer only)").AddComponent<Light>();
            layerLamp.type = LightType.Point;
            layerLamp.range = 3f;
            layerLamp.intensity = 2.5f;
            layerLamp.color = new Color(1f, 0.55f, 0.25f);
            layerLamp.renderMode = LightRenderMode.ForcePixel;
            layerLamp.transform.position = corner + new Vector3(0f, 1.4f, -1f);
            string layerNote;
            if (urp)
            {
                // URP: rendering layers. The lamp is on layer 1 alone; the left sphere on Default and 1, the
                // right on Default only (the sun, on Default, still lights both).
                const uint layer1 = 1u << 1;
                lit.GetComponent<Renderer>().renderingLayerMask = 1u | layer1;
                unlit.GetComponent<Renderer>().renderingLayerMask = 1u;
                layerLamp.renderingLayerMask = (int)layer1;
                // URP drops a light's layers that have no name, and a new project names only Default.
                layerNote = (SetUrpLightLayers(layerLamp, layer1)
                                ? "through rendering layers"
                                : "through rendering layers (this URP's light data was not found: set the lamp's " +
                                  "Rendering Layers to layer 1 alone)") +
                            ", which need the URP asset's Light Layers / Use Rendering Layers on (Lighting; off, " +
                            "the lamp lights both) and rendering layer 1 named (Unity 6: Tags and Layers ▸ " +
                            "Rendering Layers; 2022.3: Graphics ▸ URP Global Settings ▸ Rendering Layers; unnamed, " +
                            "the lamp lights neither)";
            }
            else
            {
                // Built-in has no light layers: the same through a GameObject layer the lamp's culling mask
                // leaves out.
                int layer = FreeUserLayer();
                unlit.layer = layer;
                layerLamp.cullingMask = ~(1 << layer);
                layerNote = "through its culling mask, which leaves out the right sphere's layer " + layer +
                            " (Built-in has no light layers; in URP this is the asset's Light Layers / Use " +
                            "Rendering Layers)";
            }

            // A cookie: a spot light projects a generated grid onto an ABTF quad, 5 m down.
            GameObject screen = GameObject.CreatePrimitive(PrimitiveType.Quad);
            screen.name = "ABTF quad under the cookie";
            screen.transform.position = corner + new Vector3(0f, 1f, 5f);
            screen.transform.localScale = new Vector3(2f, 2f, 1f);
            AddSurface(screen, panelFile, panelMaterial);
            var cookieLamp = new GameObject("spot light with a grid cookie").AddComponent<Light>();
            cookieLamp.type = LightType.Spot;
            cookieLamp.spotAngle = 50f;
            cookieLamp.range = 6f;
            cookieLamp.intensity = 4f;
            cookieLamp.cookie = GridCookie(64, 8);
            cookieLamp.renderMode = LightRenderMode.ForcePixel;
            cookieLamp.transform.position = corner + new Vector3(0f, 1f, 2.6f); // faces +z, at the quad

            // Shadowmask mixed lighting, 10 m down: a Mixed spot light over static (Contribute GI) ABTF objects on
            // a static floor, and one dynamic ABTF sphere whose shadow stays realtime.
            Vector3 bay = corner + new Vector3(0f, 0f, 10f);
            GameObject floor = GameObject.CreatePrimitive(PrimitiveType.Plane);
            floor.name = "static floor (shadowmask)";
            floor.transform.position = bay;
            floor.transform.localScale = new Vector3(0.4f, 1f, 0.4f);
            floor.GetComponent<Renderer>().sharedMaterial = PlainLit(null);
            GameObject ball = GameObject.CreatePrimitive(PrimitiveType.Sphere);
            ball.name = "static ABTF sphere (shadowmask)";
            ball.transform.position = bay + new Vector3(-1f, 0.5f, 0.3f);
            AddSurface(ball, sphereFile, sphereMaterial);
            GameObject block = GameObject.CreatePrimitive(PrimitiveType.Cube);
            block.name = "static ABTF cube (shadowmask)";
            block.transform.position = bay + new Vector3(0.2f, 0.4f, 0.6f);
            block.transform.localScale = new Vector3(0.8f, 0.8f, 0.8f);
            AddSurface(block, panelFile, panelMaterial);
            foreach (GameObject go in new[] { floor, ball, block })
                GameObjectUtility.SetStaticEditorFlags(go, StaticEditorFlags.ContributeGI);
            GameObject mover = GameObject.CreatePrimitive(PrimitiveType.Sphere);
            mover.name = "dynamic ABTF sphere (realtime shadow only)";
            mover.transform.position = bay + new Vector3(1.2f, 0.35f, -0.2f);
            mover.transform.localScale = new Vector3(0.7f, 0.7f, 0.7f);
            AddSurface(mover, sphereFile, sphereMaterial);
            var mixedLamp = new GameObject("Mixed spot light (shadowmask)").AddComponent<Light>();
            mixedLamp.type = LightType.Spot;
            mixedLamp.spotAngle = 90f;
            mixedLamp.range = 7f;
            mixedLamp.intensity = 5f;
            mixedLamp.shadows = LightShadows.Soft;
            mixedLamp.lightmapBakeType = LightmapBakeType.Mixed;
            mixedLamp.renderMode = LightRenderMode.ForcePixel;
            mixedLamp.transform.position = bay + new Vector3(0f, 2.6f, -1.4f);
            mixedLamp.transform.rotation = Quaternion.Euler(60f, 0f, 0f);
            // The orbiting sun stays realtime: baked into the shadowmask, its shadows would stay where the bake
            // left them.
            sun.lightmapBakeType = LightmapBakeType.Realtime;
            string lightingPath = ShadowmaskLighting(panelFile);
            QualitySettings.shadowmaskMode = ShadowmaskMode.Shadowmask;

            return "ABTF demo, figure 4 at x = −12, running away along +z: linear fog from 8 m to 30 m (the " +
                   "spheres at x = −16 fade into it; the figures in front of the Main Camera are nearer and stay " +
                   "clear); at z = 0 a warm point light lights the left ABTF sphere and not the right one, " +
                   layerNote + "; at z = 5 a spot light's grid cookie on an ABTF quad; at z = 10 shadowmask mixed " +
                   "lighting: a Mixed spot light over static ABTF objects and floor, with " + lightingPath +
                   " (Shadowmask) as the scene's lighting settings and this quality level's Shadowmask Mode set " +
                   "to Shadowmask (a project setting). Generate Lighting (Window ▸ Rendering ▸ Lighting) to bake " +
                   "the shadowmask: the static objects' shadows on the floor then come from it (move the static " +
                   "cube and its shadow stays where it was baked) and remain beyond the Shadow Distance, where the " +
                   "dynamic sphere's realtime shadow ends.";
        }

        /// <summary>URP reads a light's rendering layers from its UniversalAdditionalLightData, not from
        /// Light.renderingLayerMask; the sample has no reference to URP's assembly (a Built-in project has
        /// none), so they are set by reflection. False where that component or its uint renderingLayers
        /// (URP 14 and 17) is not there.</summary>
        private static bool SetUrpLightLayers(Light light, uint layers)
        {
            System.Type type = System.Type.GetType(
                "UnityEngine.Rendering.Universal.UniversalAdditionalLightData, Unity.RenderPipelines.Universal.Runtime");
            PropertyInfo property = type != null ? type.GetProperty("renderingLayers") : null;
            if (property == null || property.PropertyType != typeof(uint) || !property.CanWrite)
                return false;
            // Unity's == (GetComponent gives the Editor a "missing" object, not null).
            Component data = light.gameObject.GetComponent(type);
            if (data == null)
                data = light.gameObject.AddComponent(type);
            property.SetValue(data, layers, null);
            return true;
        }

        /// <summary>The first user layer without a name (8–30; 31 was the Editor's preview layer), else
        /// Ignore Raycast, which cameras draw like any other.</summary>
        private static int FreeUserLayer()
        {
            for (int layer = 8; layer < 31; layer++)
                if (string.IsNullOrEmpty(LayerMask.LayerToName(layer)))
                    return layer;
            return 2;
        }

        /// <summary>Baked GI with Shadowmask mixed lighting as the scene's lighting settings: an asset beside
        /// <paramref name="besideFile"/> (a scene refers to its LightingSettings as an asset), reused when the
        /// scene is built again. Returns its path.</summary>
        private static string ShadowmaskLighting(string besideFile)
        {
            string folder = (System.IO.Path.GetDirectoryName(besideFile) ?? "Assets").Replace('\\', '/');
            string path = folder + "/ABTF demo lighting.lighting";
            var settings = AssetDatabase.LoadAssetAtPath<LightingSettings>(path);
            bool created = settings == null;
            if (created)
                settings = new LightingSettings { name = "ABTF demo lighting" };
            settings.bakedGI = true;
            settings.realtimeGI = false;
            settings.mixedBakeMode = MixedLightingMode.Shadowmask;
            if (created)
                AssetDatabase.CreateAsset(settings, path);
            else
                EditorUtility.SetDirty(settings);
            Lightmapping.lightingSettings = settings;
            return path;
        }

        /// <summary>A spot light cookie: a disc of light (black beyond it, as a clamped spot cookie's border
        /// must be) crossed by dark grid lines, <paramref name="cells"/> to a side. Grey in colour and alpha:
        /// Built-in reads a cookie's alpha, URP its colour.</summary>
        private static Texture2D GridCookie(int size, int cells)
        {
            var texels = new byte[size * size * 4];
            int cell = size / cells;
            for (int y = 0; y < size; y++)
            {
                for (int x = 0; x < size; x++)
                {
                    float dx = (x + 0.5f) / size - 0.5f, dy = (y + 0.5f) / size - 0.5f;
                    bool line = x % cell < 2 || y % cell < 2;
                    byte v = dx * dx + dy * dy < 0.45f * 0.45f && !line ? (byte)255 : (byte)0;
                    int i = 4 * (y * size + x);
                    texels[i] = texels[i + 1] = texels[i + 2] = texels[i + 3] = v;
                }
            }
            var t = new Texture2D(size, size, TextureFormat.RGBA32, false, true) { name = "ABTF demo grid cookie" };
            t.wrapMode = TextureWrapMode.Clamp;
            t.SetPixelData(texels, 0, 0);
            t.Apply(false, false);
            return t;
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

        /// <summary>The pipeline's own lit shader with a texture (or none: plain grey): Built-in's Standard,
        /// URP's Lit (_BaseMap, _Smoothness) or HDRP's Lit (_BaseColorMap, _Smoothness: HDRP 17.0.3
        /// Runtime/Material/Lit/Lit.shader Properties).</summary>
        private static Material PlainLit(Texture2D texture)
        {
            string tag;
            AbtfPipeline p = AbtfMaterialSetup.ActivePipeline(out tag);
            bool urp = p == AbtfPipeline.Universal;
            bool hdrp = p == AbtfPipeline.HighDefinition;
            Shader s = Shader.Find(hdrp ? "HDRP/Lit" : urp ? "Universal Render Pipeline/Lit" : "Standard");
            var m = new Material(s) { name = texture != null ? "plain 2D texture" : "plain grey" };
            if (texture != null)
                m.SetTexture(hdrp ? "_BaseColorMap" : urp ? "_BaseMap" : "_MainTex", texture);
            m.SetFloat(urp || hdrp ? "_Smoothness" : "_Glossiness", 0.2f);
            return m;
        }
    }
}
