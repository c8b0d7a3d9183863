// The .abtf import inspector: the settings, what the file holds, and a preview sphere with the
// imported material under a light the user drags around.

using Abtf.Interop;
using UnityEditor;
using UnityEditor.AssetImporters;
using UnityEngine;

namespace Abtf.Editor
{
    [CustomEditor(typeof(AbtfImporter))]
    public sealed class AbtfImporterEditor : ScriptedImporterEditor
    {
        private PreviewRenderUtility _preview;
        private Mesh _sphere;
        // The preview light: polar angle from the view axis and azimuth, degrees.
        private Vector2 _light = new Vector2(45f, 30f);

        // AssetImporterEditor draws the main asset's own preview unless this is false ("If you want to use
        // the Importer DrawPreview, then override useAssetDrawPreview to false": UnityCsReference
        // Modules/AssetPipelineEditor/ImportSettings/AssetImporterEditor.cs line 333, 6000.0.78f1 and
        // 2022.3.76f1); without it the light-drag preview below is never shown.
        protected override bool useAssetDrawPreview { get { return false; } }

        public override void OnInspectorGUI()
        {
            serializedObject.Update();
            EditorGUILayout.PropertyField(serializedObject.FindProperty("maxResolution"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("interpolation"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("textureFormat"));
            SerializedProperty over = serializedObject.FindProperty("overrideFalloff");
            EditorGUILayout.PropertyField(over);
            if (over.boolValue)
            {
                EditorGUILayout.PropertyField(serializedObject.FindProperty("falloffStrength"));
                EditorGUILayout.PropertyField(serializedObject.FindProperty("falloffExponent"));
            }
            EditorGUILayout.PropertyField(serializedObject.FindProperty("additionalLights"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("exposure"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("ambientLight"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("stochasticTiling"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("tilingSeed"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("shader"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("scene"), true);
            EditorGUILayout.PropertyField(serializedObject.FindProperty("measureAccuracy"));
            EditorGUILayout.PropertyField(serializedObject.FindProperty("referenceRawPath"));
            SerializedProperty fit = serializedObject.FindProperty("fitFallback");
            EditorGUILayout.PropertyField(fit);
            if (fit.boolValue)
            {
                EditorGUILayout.PropertyField(serializedObject.FindProperty("fitModel"));
                EditorGUILayout.PropertyField(serializedObject.FindProperty("fitResolution"));
            }
            serializedObject.ApplyModifiedProperties();
            ApplyRevertGUI();

            var material = assetTarget as Material;
            var importer = (AbtfImporter)target;
            AbtfMaterialInfo info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(importer.assetPath);
            if (info != null)
            {
                EditorGUILayout.HelpBox(string.Format(
                    "{0} × {1} texels ({2} × {3} in the file), {4} θ × {5} φ + pole = {6} layers in {7} array(s), " +
                    "{8:0.#} × {9:0.#} mm",
                    info.textureSize.x, info.textureSize.y, info.fileSize.x, info.fileSize.y, info.thetaDeg.Length,
                    info.phiDeg.Length, info.materialLayerCount, info.arrayCount, info.sizeMm.x, info.sizeMm.y), MessageType.Info);
                EditorGUILayout.HelpBox(Costs(info), MessageType.None);
                string fitText = FitSummary(info);
                if (fitText != null)
                    EditorGUILayout.HelpBox(fitText, info.fitMaterial != null ? MessageType.None : MessageType.Warning);
            }
            else if (material == null)
            {
                EditorGUILayout.HelpBox("The import failed: see the Console for the library's message.", MessageType.Error);
            }
        }

        /// <summary>The analytic fit's error next to the measured material's (the inspector's fit row), or null
        /// when the import did not try to fit. The fit's PSNR is against the measured values themselves, at every
        /// measured direction: what the measurement holds that the best single lobe does not.</summary>
        public static string FitSummary(AbtfMaterialInfo info)
        {
            if (info == null || (info.fitMaterial == null && string.IsNullOrEmpty(info.fitNote)))
                return null;
            if (info.fitMaterial == null || float.IsNaN(info.fitPsnrDb))
                return "Fit fallback: " + info.fitNote;
            var sb = new System.Text.StringBuilder();
            sb.AppendFormat("Fit fallback ({0}, {1} × {2}): {3:0.0} dB PSNR against the measured values at every " +
                            "measured direction; per-texel RMS error p95 {4:0.0000}; {5:0.0} % of samples down-weighted. ",
                            info.fitModel, info.fitSize.x, info.fitSize.y, info.fitPsnrDb, info.fitRmsP95,
                            100.0 * info.fitOutlierFraction);
            // The measured material at the same directions: its own texels (raw), or its representation's error.
            if (!float.IsNaN(info.representationPsnrDb))
                sb.AppendFormat("The measured material at the same directions: {0:0.0} dB against its reference raw " +
                                "file. ", info.representationPsnrDb);
            else if (info.pcaBasisCount > 0)
                sb.Append("The measured material is a PCA: set a reference raw file to measure it at the same directions. ");
            else
                sb.Append("The measured material holds the measured values themselves at those directions. ");
            sb.Append(info.fitNote);
            return sb.ToString().TrimEnd();
        }

        /// <summary>What the chosen representation, order and scene plan cost: GPU memory, slices loaded and
        /// the error measured at import (AbtfAccuracy).</summary>
        public static string Costs(AbtfMaterialInfo info)
        {
            var sb = new System.Text.StringBuilder();
            long total = info.arrayBytes + info.tableBytes;
            sb.AppendFormat("GPU memory {0:0.0} MiB ({1:0.0} MiB arrays{3} + {2:0.00} MiB tables). ", total / 1048576.0,
                            info.arrayBytes / 1048576.0, info.tableBytes / 1048576.0,
                            string.IsNullOrEmpty(info.arrayFormat) ? "" : " in " + info.arrayFormat);
            if (info.pcaBasisCount > 0)
                sb.AppendFormat("PCA with {0} basis functions: {1} coefficient slices. ", info.pcaBasisCount, info.layerCount);
            else if (info.layerCount < info.materialLayerCount)
                sb.AppendFormat("Scene plan: {0} of {1} layers loaded ({2:0}% of the memory; keywords {3}). ",
                                info.layerCount, info.materialLayerCount,
                                100.0 * info.layerCount / System.Math.Max(1, info.materialLayerCount),
                                string.Join(" ", info.planKeywords));
            else
                sb.AppendFormat("All {0} layers loaded. ", info.layerCount);
            if (!float.IsNaN(info.interpolationPsnrDb))
                sb.Append(float.IsPositiveInfinity(info.interpolationPsnrDb)
                    ? "Interpolation: Catmull-Rom (the reference order). "
                    : string.Format("Interpolation vs Catmull-Rom between measured directions: {0:0.0} dB PSNR. ",
                                    info.interpolationPsnrDb));
            if (!float.IsNaN(info.representationPsnrDb))
                sb.AppendFormat("Representation vs the reference raw file at the measured directions: {0:0.0} dB PSNR " +
                                "(worst direction {1:0.0} dB). ", info.representationPsnrDb, info.representationWorstPsnrDb);
            else if (info.pcaBasisCount > 0)
                sb.Append("Set a reference raw file to measure the PCA's error. ");
            if (info.compressedByUnity)
                sb.AppendFormat("Unity's {0} compressor made the arrays at import: the accuracy figures, measured on " +
                                "the file's texels, do not include its compression error.", info.arrayFormat);
            return sb.ToString().TrimEnd();
        }

        public override bool HasPreviewGUI()
        {
            return assetTarget is Material;
        }

        public override void OnInteractivePreviewGUI(Rect r, GUIStyle background)
        {
            var material = assetTarget as Material;
            if (material == null)
                return;
            Event e = Event.current;
            if (e.type == EventType.MouseDrag && r.Contains(e.mousePosition))
            {
                // Drag up/down tilts the light (θ), left/right turns it (φ).
                _light.x = Mathf.Clamp(_light.x + e.delta.y * 0.5f, 0f, 89f);
                _light.y = Mathf.Repeat(_light.y - e.delta.x * 0.5f, 360f);
                e.Use();
                Repaint();
            }
            if (e.type != EventType.Repaint)
                return;
            if (_preview == null)
            {
                _preview = new PreviewRenderUtility();
                _preview.camera.fieldOfView = 30f;
                _preview.camera.nearClipPlane = 0.1f;
                _preview.camera.farClipPlane = 20f;
                _preview.camera.transform.position = new Vector3(0f, 0f, -4f);
                _preview.camera.transform.rotation = Quaternion.identity;
                _sphere = Resources.GetBuiltinResource<Mesh>("New-Sphere.fbx");
            }
            // The light comes from (θ, φ) around the view axis: rotate the light so it shines towards −dir.
            float t = _light.x * Mathf.Deg2Rad, p = _light.y * Mathf.Deg2Rad;
            var toLight = new Vector3(Mathf.Sin(t) * Mathf.Cos(p), Mathf.Sin(t) * Mathf.Sin(p), -Mathf.Cos(t));
            Light light = _preview.lights[0];
            light.type = LightType.Directional;
            light.intensity = 1f;
            light.color = Color.white;
            light.transform.rotation = Quaternion.LookRotation(-toLight);
            _preview.BeginPreview(r, background);
            _preview.DrawMesh(_sphere, Matrix4x4.identity, material, 0);
            _preview.Render(true, true);
            _preview.EndAndDrawPreview(r);
            GUI.Label(new Rect(r.x + 4f, r.yMax - 18f, r.width, 18f),
                      string.Format("light θ {0:0}° φ {1:0}° (drag to move)", _light.x, _light.y));
        }

        public override void OnDisable()
        {
            if (_preview != null)
            {
                _preview.Cleanup();
                _preview = null;
            }
            base.OnDisable();
        }
    }

    /// <summary>The ABTF shaders' material inspector: the properties, what each keyword costs, and the
    /// Built-in ForwardAdd pass kept in step with the additional-lights toggle.</summary>
    public sealed class AbtfMaterialEditor : ShaderGUI
    {
        public override void OnGUI(MaterialEditor materialEditor, MaterialProperty[] properties)
        {
            EditorGUI.BeginChangeCheck();
            materialEditor.PropertiesDefaultGUI(properties);
            if (EditorGUI.EndChangeCheck())
            {
                foreach (Object o in materialEditor.targets)
                {
                    var m = o as Material;
                    if (m != null)
                        m.SetShaderPassEnabled(AbtfShaderIds.ForwardAddPass,
                                               m.IsKeywordEnabled(AbtfShaderIds.KeywordAdditionalLights));
                }
            }
            EditorGUILayout.HelpBox(
                "Per pixel and light: bilinear 4 array taps (nearest 1), ~60 ALU for the lookup (two atan2, two " +
                "binary searches; the angle table turns their compares into texture loads). Anisotropic off (one φ): " +
                "2 taps, one atan2. Observer fall-off: one pow per pixel. Additional lights: the same again per light. " +
                "Set by the importer from the file: anisotropy, angle table and split arrays.", MessageType.None);
        }
    }
}
