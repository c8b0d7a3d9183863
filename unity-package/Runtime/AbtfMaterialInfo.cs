// What an imported or loaded .abtf file is, kept next to its textures: the component tiles by its size.

using UnityEngine;

namespace Abtf
{
    /// <summary>Facts about an .abtf material (a sub-asset of the import, or made by the runtime loader).</summary>
    public sealed class AbtfMaterialInfo : ScriptableObject
    {
        [Tooltip("Physical size of the whole image in millimetres (width, height).")]
        public Vector2 sizeMm = new Vector2(100f, 100f);

        [Tooltip("Measured polar angles θ, degrees.")]
        public float[] thetaDeg = new float[0];

        [Tooltip("Measured azimuths φ, degrees.")]
        public float[] phiDeg = new float[0];

        [Tooltip("Texels of mip 0 as stored in the file.")]
        public Vector2Int fileSize;

        [Tooltip("Texels of mip 0 of the texture arrays (after the import's max resolution).")]
        public Vector2Int textureSize;

        [Tooltip("Layers (θ × φ + the pole layer).")]
        public int layerCount;

        [Tooltip("Texture arrays the layers were split over (SystemInfo.maxTextureArraySlices).")]
        public int arrayCount = 1;

        [Tooltip("1 = RGBA8 sRGB, 2 = RGBA8 linear, 3 = RGBA16F.")]
        public int fileTexelFormat;

        [Tooltip("The file's metadata JSON.")]
        [TextArea(3, 12)]
        public string metadataJson = "";
    }
}
