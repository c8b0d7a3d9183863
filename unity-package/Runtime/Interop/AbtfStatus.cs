// The C ABI's status codes and the exception that carries a failing call's native message.
// No UnityEngine here: this layer compiles with plain mcs and runs under mono in the test command.

using System;

namespace Abtf.Interop
{
    /// <summary>Mirror of the C enum <c>AbtfStatus</c> (native/include/abtf.h, ABI version 2).
    /// Codes are never renumbered; treat an unknown code as a failure.</summary>
    public enum AbtfStatus : uint
    {
        Ok = 0,
        NullArgument = 1,
        InvalidArgument = 2,
        Io = 3,
        Format = 4,
        Checksum = 5,
        Unsupported = 6,
        Limit = 7,
        OutOfMemory = 8,
        Panic = 9,
        Gpu = 10,
    }

    /// <summary>Mirror of <c>AbtfInterpolation</c>: how the measured images are blended.</summary>
    public enum AbtfInterpolation : uint
    {
        /// <summary>One image: the nearest measured light direction.</summary>
        Nearest = 0,
        /// <summary>Up to four images: linear in θ between rings, linear in φ within a ring.</summary>
        Bilinear = 1,
        /// <summary>Up to sixteen images: Catmull-Rom in θ and φ, each stage clamped to its two bracketing
        /// values. Its taps come from <see cref="AbtfFile.LookupWide"/> (Lookup refuses it); Evaluate and
        /// Plan take it.</summary>
        CatmullRom = 2,
    }

    /// <summary>Mirror of <c>AbtfRenderPath</c>.</summary>
    public enum AbtfRenderPath : uint
    {
        /// <summary>Decode with read_layer into Texture2DArray.GetPixelData, then Apply.</summary>
        Cpu = 0,
        /// <summary>Unity runs on Vulkan and the plugin holds its device: uploads run on the render thread.</summary>
        Vulkan = 1,
    }

    /// <summary>Mirror of <c>AbtfUploadState</c>.</summary>
    public enum AbtfUploadState : uint
    {
        Running = 0,
        Done = 1,
        Cancelled = 2,
        Failed = 3,
    }

    /// <summary>A libabtf call failed. <see cref="Exception.Message"/> is the library's own message
    /// (it starts with the C function's name, e.g. "abtf_open: ..."), <see cref="Status"/> its code.</summary>
    public class AbtfException : Exception
    {
        /// <summary>The status the native call returned.</summary>
        public AbtfStatus Status { get; private set; }

        public AbtfException(AbtfStatus status, string message)
            : base(message)
        {
            Status = status;
        }

        /// <summary>The C name of the status, e.g. "ABTF_STATUS_IO".</summary>
        public string StatusName
        {
            get { return AbtfNative.StatusName(Status); }
        }

        public override string ToString()
        {
            return StatusName + ": " + Message;
        }
    }
}
