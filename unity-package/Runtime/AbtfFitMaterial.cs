// The analytic fit (AbtfFitJob) as a material of the pipeline's own Lit shader: URP Lit, HDRP Lit or the
// Built-in Standard (Specular setup) — what draws where the ABTF shader cannot (HDRP path tracing, a
// baking or mobile path, a far LOD level). Which maps go on which properties is AbtfLitTargets's table.

using System;
using Abtf.Interop;
using UnityEngine;

namespace Abtf
{
    /// <summary>The fit's textures and its Lit material.</summary>
    public sealed class AbtfFitResult
    {
        /// <summary>One texture per map the target reads, in AbtfLitTargets.MapsOf order.</summary>
        public Texture2D[] textures = new Texture2D[0];
        public AbtfFitMap[] maps = new AbtfFitMap[0];
        public Material material;
        public AbtfFitInfo info;
        /// <summary>The Lit target the material follows.</summary>
        public AbtfLitTarget target;

        /// <summary>Destroys what the fit made (an import that fails after it).</summary>
        public void Destroy()
        {
            foreach (Texture2D t in textures)
                AbtfObjects.Destroy(t);
            AbtfObjects.Destroy(material);
            textures = new Texture2D[0];
            material = null;
        }
    }

    public static class AbtfFitMaterial
    {
        /// <summary>The Lit target of a pipeline for a fit of <paramref name="model"/>, or null where there is
        /// none (a custom pipeline). HDRP draws an anisotropic fit with its Anisotropy material type; URP Lit
        /// and Standard have no anisotropic lobe.</summary>
        public static AbtfLitTarget TargetFor(AbtfPipeline pipeline, AbtfFitModel model)
        {
            switch (pipeline)
            {
                case AbtfPipeline.BuiltIn: return AbtfLitTargets.BuiltIn;
                case AbtfPipeline.Universal: return AbtfLitTargets.Universal;
                case AbtfPipeline.HighDefinition:
                    return model == AbtfFitModel.GgxAniso ? AbtfLitTargets.HighDefinitionAnisotropic
                                                          : AbtfLitTargets.HighDefinition;
                default: return null;
            }
        }

        /// <summary>A map of a finished fit as a Texture2D: RGBA32, sRGB where the map's RGB is sRGB, with
        /// mips (a far LOD is minified), repeating like the measured arrays, trilinear.</summary>
        public static Texture2D MapTexture(AbtfFitJob job, AbtfFitInfo info, AbtfFitMap map, string name)
        {
            byte[] rgba = job.ReadMap(map);
            var t = new Texture2D((int)info.width, (int)info.height, TextureFormat.RGBA32, true,
                                  !AbtfLitTargets.IsSrgb(map));
            t.name = name + " fit " + map;
            t.wrapMode = TextureWrapMode.Repeat;
            t.filterMode = FilterMode.Trilinear;
            t.anisoLevel = 4;
            t.SetPixelData(rgba, 0);
            // Mips from mip 0. The CPU copy is kept (makeNoLongerReadable false): a few hundred KiB at the
            // default 256², and what the import serialises the sub-asset from.
            t.Apply(true, false);
            return t;
        }

        /// <summary>The fit's textures and a material of <paramref name="shader"/> (the pipeline's Lit shader,
        /// <see cref="TargetFor"/>'s for the fitted model) carrying them. Throws AbtfException when the fit
        /// failed.</summary>
        public static AbtfFitResult Create(AbtfFitJob job, AbtfPipeline pipeline, Shader shader, string name)
        {
            AbtfFitInfo info = job.Info();
            AbtfLitTarget target = TargetFor(pipeline, info.model);
            if (target == null)
                throw new ArgumentException("the pipeline " + pipeline + " has no Lit target", "pipeline");
            if (shader == null)
                throw new ArgumentNullException("shader", "no shader named \"" + target.shader + "\" is available");
            var result = new AbtfFitResult { info = info, target = target, maps = AbtfLitTargets.MapsOf(target) };
            try
            {
                result.textures = new Texture2D[result.maps.Length];
                for (int i = 0; i < result.maps.Length; i++)
                    result.textures[i] = MapTexture(job, result.info, result.maps[i], name);
                var m = new Material(shader) { name = name + " (fit)" };
                Apply(m, target, result.maps, result.textures);
                result.material = m;
                return result;
            }
            catch
            {
                result.Destroy();
                throw;
            }
        }

        /// <summary>Puts the textures on the target's properties, sets its floats, whites its tints and turns
        /// on its keywords; under HDRP, HDRP then sets its own keywords and passes from those properties.</summary>
        public static void Apply(Material m, AbtfLitTarget target, AbtfFitMap[] maps, Texture2D[] textures)
        {
            foreach (AbtfLitTexture t in target.textures)
            {
                int i = Array.IndexOf(maps, t.map);
                if (i >= 0)
                    m.SetTexture(t.property, textures[i]);
            }
            foreach (AbtfLitFloat f in target.floats)
                m.SetFloat(f.property, f.value);
            foreach (string c in target.whiteColors)
                m.SetColor(c, Color.white);
            foreach (string k in target.keywords)
                m.EnableKeyword(k);
            if (target.shader == AbtfLitTargets.HighDefinition.shader)
                ValidateHdrp(m);
        }

        /// <summary>HDMaterial.ValidateMaterial (HDRP Runtime/Material/HDMaterial.cs: "Setup properties, keywords
        /// and passes on a material to ensure it is in a valid state for rendering with HDRP"), called by
        /// reflection: this package does not reference HDRP's assembly. False where it is not there.</summary>
        public static bool ValidateHdrp(Material m)
        {
            Type t = Type.GetType("UnityEngine.Rendering.HighDefinition.HDMaterial, Unity.RenderPipelines.HighDefinition.Runtime");
            if (t == null)
                return false;
            System.Reflection.MethodInfo validate = t.GetMethod("ValidateMaterial", new[] { typeof(Material) });
            if (validate == null)
                return false;
            return (bool)validate.Invoke(null, new object[] { m });
        }
    }
}
