// Environment light through the C ABI (abtf_sh_project): a mip's L2 spherical-harmonics projection, what
// the shaders' ABTF_SH_AMBIENT reads (ShaderLibrary/abtf_sh.hlsl). No UnityEngine.

using System;
using System.Runtime.InteropServices;

namespace Abtf.Interop
{
    public sealed partial class AbtfFile
    {
        /// <summary>Bytes of <see cref="ShProject(int)"/>'s answer for <paramref name="mip"/>: 7 slices of
        /// the mip's width × height RGBA16F texels.</summary>
        public long ShBytes(int mip)
        {
            AbtfInfo info = Info();
            if (mip < 0 || mip >= info.mipCount)
                throw new ArgumentOutOfRangeException("mip", "mip " + mip + " of a file with " + info.mipCount + " mips");
            long w = Math.Max(1u, info.width >> mip), h = Math.Max(1u, info.height >> mip);
            return AbtfNative.ShSlices * w * h * 8;
        }

        /// <summary>The material's response at <paramref name="mip"/> projected onto L2 spherical harmonics
        /// (abtf_sh_project): RGBA16F little-endian, 7 slices of the mip's texels (rows bottom first), value
        /// k = 3j + c (coefficient j, channel c) in slice k / 4, component k % 4 — what a 7-slice RGBAHalf
        /// Texture2DArray takes. Reads every node of the material once: call it off the main thread.</summary>
        public byte[] ShProject(int mip)
        {
            var dst = new byte[ShBytes(mip)];
            ShProject(mip, dst);
            return dst;
        }

        /// <summary>The projection into <paramref name="dst"/> (from its start; at least <see cref="ShBytes"/>).</summary>
        public void ShProject(int mip, byte[] dst)
        {
            if (mip < 0)
                throw new ArgumentOutOfRangeException("mip");
            if (dst == null)
            {
                AbtfNative.Check(AbtfNative.abtf_sh_project(Handle, (uint)mip, IntPtr.Zero, UIntPtr.Zero));
                return;
            }
            GCHandle pin = GCHandle.Alloc(dst, GCHandleType.Pinned);
            try
            {
                AbtfNative.Check(AbtfNative.abtf_sh_project(Handle, (uint)mip, pin.AddrOfPinnedObject(),
                                                            new UIntPtr((ulong)dst.LongLength)));
            }
            finally
            {
                pin.Free();
            }
        }
    }
}
