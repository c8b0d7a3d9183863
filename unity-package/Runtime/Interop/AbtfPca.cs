// A PCA file's extra tables through the C ABI (abtf_get_pca_info, abtf_read_pca_basis,
// abtf_get_pca_decode): what a shader that reconstructs a PCA material binds next to the coefficient
// slices (which ReadLayer reads like any layer). No UnityEngine.

using System;
using System.Runtime.InteropServices;

namespace Abtf.Interop
{
    public sealed partial class AbtfFile
    {
        /// <summary>What the PCA holds; every field 0 for a file of raw layers (not an error).</summary>
        public AbtfPcaInfo PcaInfo()
        {
            AbtfPcaInfo info;
            AbtfNative.Check(AbtfNative.abtf_get_pca_info(Handle, out info));
            return info;
        }

        /// <summary>True when the file stores a PCA (texel format 16 / 17): its layers are coefficient
        /// slices, and its colours need the basis.</summary>
        public bool IsPca
        {
            get { return PcaInfo().basisCount != 0; }
        }

        /// <summary>The basis texture (RGBA16F little-endian; slice-major, each slice basisHeight rows of
        /// basisWidth texels, row 0 the pole row): what a Texture2DArray of basisSlices slices takes. A
        /// raw-layer file is the library's INVALID_ARGUMENT.</summary>
        public byte[] ReadPcaBasis()
        {
            AbtfPcaInfo info = PcaInfo();
            // At least one byte, so a raw-layer file gets the library's own answer, not a NULL buffer's.
            var dst = new byte[Math.Max(info.basisBytes, 1UL)];
            ReadPcaBasis(dst);
            return dst;
        }

        /// <summary>The basis texture into <paramref name="dst"/> (from its start; at least basisBytes).</summary>
        public void ReadPcaBasis(byte[] dst)
        {
            if (dst == null)
            {
                ReadPcaBasis(IntPtr.Zero, 0);
                return;
            }
            GCHandle pin = GCHandle.Alloc(dst, GCHandleType.Pinned);
            try
            {
                ReadPcaBasis(pin.AddrOfPinnedObject(), dst.LongLength);
            }
            finally
            {
                pin.Free();
            }
        }

        /// <summary>The basis texture into native memory of <paramref name="dstLength"/> bytes.</summary>
        public void ReadPcaBasis(IntPtr dst, long dstLength)
        {
            if (dstLength < 0)
                throw new ArgumentOutOfRangeException("dstLength");
            AbtfNative.Check(AbtfNative.abtf_read_pca_basis(Handle, dst, new UIntPtr((ulong)dstLength)));
        }

        /// <summary>The coefficient decode tables, 4 floats per coefficient slice each: slice s's decoded
        /// coefficients are offset[4s + c] + scale[4s + c] × the sampled (linear) texel component c.</summary>
        public void PcaDecode(out float[] scale, out float[] offset)
        {
            AbtfPcaInfo info = PcaInfo();
            uint n = 4 * info.coefficientSlices;
            // Never empty, so a raw-layer file gets the library's own answer, not a NULL buffer's.
            scale = new float[Math.Max(n, 4u)];
            offset = new float[scale.Length];
            AbtfNative.Check(AbtfNative.abtf_get_pca_decode(Handle, scale, offset, (uint)scale.Length));
        }
    }
}
