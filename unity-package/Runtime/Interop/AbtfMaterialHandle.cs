// SafeHandles for the C ABI's owned objects: the runtime closes them exactly once, also when an
// exception or a finaliser is what releases them.

using System;
using System.Runtime.InteropServices;

namespace Abtf.Interop
{
    /// <summary>An <c>AbtfMaterial*</c> from abtf_open, freed with abtf_close. Returned straight from the
    /// [DllImport]; a failed open gives an invalid (NULL) handle.</summary>
    public sealed class AbtfMaterialHandle : SafeHandle
    {
        /// <summary>Called by the marshaller.</summary>
        public AbtfMaterialHandle()
            : base(IntPtr.Zero, true)
        {
        }

        private AbtfMaterialHandle(bool ownsHandle)
            : base(IntPtr.Zero, ownsHandle)
        {
        }

        /// <summary>A handle that passes NULL to the library (never owns anything). Used for closed materials,
        /// so the library itself answers with ABTF_STATUS_NULL_ARGUMENT and its message.</summary>
        public static AbtfMaterialHandle Null
        {
            get { return new AbtfMaterialHandle(false); }
        }

        public override bool IsInvalid
        {
            get { return handle == IntPtr.Zero; }
        }

        protected override bool ReleaseHandle()
        {
            AbtfNative.abtf_close(handle);
            return true;
        }
    }

    /// <summary>An <c>AbtfUpload*</c> from abtf_upload_begin, freed with abtf_upload_free (which cancels a
    /// running job; staging memory still used by frames in flight is released by a later render event).</summary>
    public sealed class AbtfUploadHandle : SafeHandle
    {
        public AbtfUploadHandle()
            : base(IntPtr.Zero, true)
        {
        }

        private AbtfUploadHandle(bool ownsHandle)
            : base(IntPtr.Zero, ownsHandle)
        {
        }

        /// <summary>A handle that passes NULL (owns nothing).</summary>
        public static AbtfUploadHandle Null
        {
            get { return new AbtfUploadHandle(false); }
        }

        public override bool IsInvalid
        {
            get { return handle == IntPtr.Zero; }
        }

        protected override bool ReleaseHandle()
        {
            AbtfNative.abtf_upload_free(handle);
            return true;
        }
    }

    /// <summary>An <c>AbtfFit*</c> from abtf_fit_begin, freed with abtf_fit_free (which cancels a running
    /// fit and waits for its thread).</summary>
    public sealed class AbtfFitHandle : SafeHandle
    {
        public AbtfFitHandle()
            : base(IntPtr.Zero, true)
        {
        }

        public override bool IsInvalid
        {
            get { return handle == IntPtr.Zero; }
        }

        protected override bool ReleaseHandle()
        {
            AbtfNative.abtf_fit_free(handle);
            return true;
        }
    }
}
