// What an imported or loaded .abtf file is, kept next to its textures: the component tiles by its size.

using UnityEngine;

namespace Abtf
{
    /// <summary>Facts about an .abtf material (a sub-asset of the import, or made by the runtime loader).</summary>
    public sealed class AbtfMaterialInfo : ScriptableObject
    {
        [Tooltip("Physical size of the whole image in millimetres (width, height).")]
        public Vector2 sizeMm = new Vector2(100f, 100f);

        [Tooltip("The file is a 4 × 4 Wang tile atlas (abtf tile --method wang): the shaders lay its tiles out " +
                 "without repeats; one surface tile is a quarter of sizeMm per axis.")]
        public bool wangAtlas;

        [Tooltip("Measured polar angles θ, degrees.")]
        public float[] thetaDeg = new float[0];

        [Tooltip("Measured azimuths φ, degrees.")]
        public float[] phiDeg = new float[0];

        [Tooltip("Texels of mip 0 as stored in the file.")]
        public Vector2Int fileSize;

        [Tooltip("Texels of mip 0 of the texture arrays (after the import's max resolution).")]
        public Vector2Int textureSize;

        [Tooltip("Slices loaded into the texture arrays: every layer (θ × φ + the pole), a scene plan's " +
                 "subset, or a PCA's coefficient slices.")]
        public int layerCount;

        [Tooltip("Stored slices of the whole material (layers, or a PCA's coefficient slices).")]
        public int materialLayerCount;

        [Tooltip("PCA basis functions k (0: raw layers).")]
        public int pcaBasisCount;

        [Tooltip("GPU memory of the texture arrays, bytes (all mips, in arrayFormat).")]
        public long arrayBytes;

        [Tooltip("The texture format of the arrays (RGBA32, RGBAHalf, BC7, BC6H).")]
        public string arrayFormat = "";

        [Tooltip("The import compressed the arrays with Unity's texture compressor (to arrayFormat): the " +
                 "accuracy figures, measured through the library on the file's texels, do not include its error.")]
        public bool compressedByUnity;

        [Tooltip("GPU memory of the tables beside them (PCA basis and decode, remap), bytes.")]
        public long tableBytes;

        [Tooltip("Keywords of the scene plan the import followed (empty: every layer loaded).")]
        public string[] planKeywords = new string[0];

        [Tooltip("Measured at import (AbtfAccuracy): what the representation costs against a reference raw " +
                 "file at every measured direction, dB (NaN: not measured).")]
        public float representationPsnrDb = float.NaN;

        [Tooltip("The worst single direction of that comparison, dB.")]
        public float representationWorstPsnrDb = float.NaN;

        [Tooltip("Measured at import: the chosen interpolation against Catmull-Rom on this file, half-way " +
                 "between measured directions, dB (+∞: Catmull-Rom itself; NaN: not measured).")]
        public float interpolationPsnrDb = float.NaN;

        [Tooltip("What the figures above compared, in words.")]
        public string accuracyNote = "";

        [Tooltip("The analytic fit's material (the importer's Fit Fallback): the pipeline's Lit shader with the " +
                 "fitted maps; null when not fitted.")]
        public Material fitMaterial;

        [Tooltip("The fitted model (Lambert, Ggx, GgxAniso).")]
        public string fitModel = "";

        [Tooltip("Texels of the fit's maps.")]
        public Vector2Int fitSize;

        [Tooltip("The fit against the measured values at every measured direction: 10 log10(1 / MSE) over texels, " +
                 "directions and channels, dB (NaN: not fitted).")]
        public float fitPsnrDb = float.NaN;

        [Tooltip("The 95th percentile of the per-texel RMS error (the file's units: π · BRDF · cos θ).")]
        public float fitRmsP95 = float.NaN;

        [Tooltip("The share of samples the fit's robust rounds down-weighted (shadows, inter-reflection, lobes " +
                 "the model lacks).")]
        public float fitOutlierFraction = float.NaN;

        [Tooltip("What was fitted, and how it is drawn, in words.")]
        public string fitNote = "";

        [Tooltip("Texture arrays the layers were split over (SystemInfo.maxTextureArraySlices).")]
        public int arrayCount = 1;

        [Tooltip("1 = RGBA8 sRGB, 2 = RGBA8 linear, 3 = RGBA16F.")]
        public int fileTexelFormat;

        [Tooltip("The file's metadata JSON.")]
        [TextArea(3, 12)]
        public string metadataJson = "";
    }
}
