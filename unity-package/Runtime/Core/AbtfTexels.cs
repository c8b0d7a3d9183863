// Texel conversions the importer needs when the requested texture format differs from the file's:
// binary16 ↔ float and the sRGB curve. No UnityEngine: tested under mono.

using System;

namespace Abtf
{
    /// <summary>Conversions between the file's texel formats (linear values, sRGB-encoded RGBA8).</summary>
    public static class AbtfTexels
    {
        /// <summary>IEEE 754 binary16 bits to float (subnormals, infinities and NaN included).</summary>
        public static float HalfToFloat(ushort h)
        {
            int sign = (h >> 15) & 1;
            int exp = (h >> 10) & 0x1f;
            int man = h & 0x3ff;
            float v;
            if (exp == 0)
                v = man * (1f / 16777216f); // 2^-24
            else if (exp == 31)
                v = man != 0 ? float.NaN : float.PositiveInfinity;
            else
                v = (float)((man | 0x400) * Math.Pow(2, exp - 25));
            return sign != 0 ? -v : v;
        }

        /// <summary>float to binary16 bits, rounding to nearest even; out of range → ±infinity.</summary>
        public static ushort FloatToHalf(float f)
        {
            uint x = BitConverter.ToUInt32(BitConverter.GetBytes(f), 0);
            uint sign = (x >> 16) & 0x8000u;
            int exp = (int)((x >> 23) & 0xff);
            uint man = x & 0x7fffffu;
            if (exp == 255)
                return (ushort)(sign | 0x7c00u | (man != 0 ? 0x200u : 0u));
            int e = exp - 127 + 15;
            if (e >= 31)
                return (ushort)(sign | 0x7c00u);
            if (e <= 0)
            {
                if (e < -10)
                    return (ushort)sign;
                man |= 0x800000u;
                int shift = 14 - e;
                uint half = man >> shift;
                uint rem = man & ((1u << shift) - 1);
                uint mid = 1u << (shift - 1);
                if (rem > mid || (rem == mid && (half & 1) != 0))
                    half++;
                return (ushort)(sign | half);
            }
            uint h = sign | ((uint)e << 10) | (man >> 13);
            uint r = man & 0x1fffu;
            if (r > 0x1000u || (r == 0x1000u && (h & 1) != 0))
                h++;
            return (ushort)h;
        }

        /// <summary>The sRGB transfer function: encoded [0, 1] → linear.</summary>
        public static float SrgbToLinear(float c)
        {
            return c <= 0.04045f ? c / 12.92f : (float)Math.Pow((c + 0.055) / 1.055, 2.4);
        }

        /// <summary>Linear → sRGB-encoded, clamped to [0, 1].</summary>
        public static float LinearToSrgb(float c)
        {
            if (!(c > 0f))
                return 0f;
            if (c >= 1f)
                return 1f;
            return c <= 0.0031308f ? c * 12.92f : (float)(1.055 * Math.Pow(c, 1.0 / 2.4) - 0.055);
        }

        /// <summary>One layer of RGBA16F texels (little-endian) → RGBA8 with RGB sRGB-encoded, A linear.</summary>
        public static void HalfToRgba8Srgb(byte[] src, byte[] dst)
        {
            if (src.Length % 8 != 0 || dst.Length < src.Length / 2)
                throw new ArgumentException("RGBA16F → RGBA8 needs 8 source bytes per texel and half as many destination bytes");
            for (int t = 0, o = 0; t < src.Length; t += 8, o += 4)
            {
                for (int c = 0; c < 4; c++)
                {
                    float v = HalfToFloat((ushort)(src[t + 2 * c] | (src[t + 2 * c + 1] << 8)));
                    float e = c < 3 ? LinearToSrgb(v) : Math.Max(0f, Math.Min(1f, v));
                    dst[o + c] = (byte)Math.Round(e * 255f);
                }
            }
        }

        /// <summary>One layer of RGBA8 texels (RGB sRGB-encoded when <paramref name="srgb"/>) → RGBA16F linear.</summary>
        public static void Rgba8ToHalf(byte[] src, bool srgb, byte[] dst)
        {
            if (src.Length % 4 != 0 || dst.Length < src.Length * 2)
                throw new ArgumentException("RGBA8 → RGBA16F needs twice as many destination bytes");
            for (int t = 0, o = 0; t < src.Length; t += 4, o += 8)
            {
                for (int c = 0; c < 4; c++)
                {
                    float v = src[t + c] / 255f;
                    if (srgb && c < 3)
                        v = SrgbToLinear(v);
                    ushort h = FloatToHalf(v);
                    dst[o + 2 * c] = (byte)(h & 0xff);
                    dst[o + 2 * c + 1] = (byte)(h >> 8);
                }
            }
        }
    }
}
