// Editor hooks: the custom import dependency on the active render pipeline, and the loader's pump in
// Edit Mode.

using UnityEditor;
using UnityEngine;
using UnityEngine.Rendering;

namespace Abtf.Editor
{
    /// <summary>The custom dependency "abtf/render-pipeline": the SubShader tag of the active pipeline.
    /// An .abtf import picks its shader by pipeline, so it declares this dependency
    /// (AssetImportContext.DependsOnCustomDependency) and is re-imported when the value changes
    /// (AssetDatabase.RegisterCustomDependency, UnityCsReference
    /// Modules/AssetDatabase/Editor/ScriptBindings/AssetDatabase.bindings.cs, 6000.0.78f1 and 2022.3.76f1).</summary>
    [InitializeOnLoad]
    internal static class AbtfPipelineDependency
    {
        public const string Name = "abtf/render-pipeline";

        static AbtfPipelineDependency()
        {
            Register();
            RenderPipelineManager.activeRenderPipelineTypeChanged += Register;
        }

        private static void Register()
        {
            string tag;
            AbtfPipeline p = AbtfMaterialSetup.ActivePipeline(out tag);
            AssetDatabase.RegisterCustomDependency(Name, Hash128.Compute(p + ":" + tag));
        }
    }

    /// <summary>Drives runtime loads (AbtfLoader.LoadAsync) in Edit Mode, where MonoBehaviour.Update runs
    /// only when something in the scene changes: EditorApplication.update runs every Editor tick.</summary>
    [InitializeOnLoad]
    internal static class AbtfEditorPump
    {
        static AbtfEditorPump()
        {
            EditorApplication.update += Tick;
        }

        private static void Tick()
        {
            if (Application.isPlaying)
                return; // the loader's own object pumps in Play Mode
            if (AbtfLoader.PumpRunning())
                EditorApplication.QueuePlayerLoopUpdate(); // repaint views while a load progresses
        }
    }
}
