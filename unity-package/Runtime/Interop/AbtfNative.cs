// P/Invoke declarations: one [DllImport] per C function of native/include/abtf.h (ABI version 2).
// Mirrors KlakNDI's and Alembic's pattern: one DllName, SafeHandles straight from the import, blittable
// structs. Pointers to caller buffers are IntPtr or arrays (pinned by the marshaller for the call only:
// the library keeps no pointer after a call returns, except the native texture handles an upload job
// keeps until it ends).

using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Abtf.Interop
{
    /// <summary>The raw C functions. Prefer <see cref="AbtfFile"/>, which turns statuses into exceptions.</summary>
    public static class AbtfNative
    {
        /// <summary>The plugin's name: Unity resolves it to Runtime/Plugins/x86_64/abtf.dll or libabtf.so;
        /// mono on Linux to libabtf.so through LD_LIBRARY_PATH. Only those two are built, so Abtf.Runtime's
        /// asmdef compiles the package for the Editor and the Windows and Linux x86_64 players alone (on iOS
        /// or WebGL this name would find nothing).</summary>
        public const string DllName = "abtf";

        /// <summary>The C ABI version these bindings were written against.</summary>
        public const uint AbiVersion = 2;

        [DllImport(DllName, EntryPoint = "abtf_abi_version")]
        public static extern uint abtf_abi_version();

        [DllImport(DllName, EntryPoint = "abtf_default_limits")]
        public static extern AbtfStatus abtf_default_limits(out AbtfLimits outLimits);

        [DllImport(DllName, EntryPoint = "abtf_open")]
        public static extern AbtfStatus abtf_open(byte[] pathUtf8, out AbtfMaterialHandle outMaterial);

        [DllImport(DllName, EntryPoint = "abtf_open_with_limits")]
        public static extern AbtfStatus abtf_open_with_limits(byte[] pathUtf8, ref AbtfLimits limits,
                                                              out AbtfMaterialHandle outMaterial);

        [DllImport(DllName, EntryPoint = "abtf_close")]
        public static extern void abtf_close(IntPtr material);

        [DllImport(DllName, EntryPoint = "abtf_get_info")]
        public static extern AbtfStatus abtf_get_info(AbtfMaterialHandle material, out AbtfInfo outInfo);

        [DllImport(DllName, EntryPoint = "abtf_get_angles")]
        public static extern AbtfStatus abtf_get_angles(AbtfMaterialHandle material, [Out] float[] thetaDeg,
                                                        uint thetaCapacity, [Out] float[] phiDeg,
                                                        uint phiCapacity);

        [DllImport(DllName, EntryPoint = "abtf_layer_size")]
        public static extern AbtfStatus abtf_layer_size(AbtfMaterialHandle material, uint mip, out UIntPtr outBytes);

        [DllImport(DllName, EntryPoint = "abtf_read_layer")]
        public static extern AbtfStatus abtf_read_layer(AbtfMaterialHandle material, uint layer, uint mip,
                                                        IntPtr dst, UIntPtr dstLen);

        [DllImport(DllName, EntryPoint = "abtf_stored_layer_size")]
        public static extern AbtfStatus abtf_stored_layer_size(AbtfMaterialHandle material, uint mip,
                                                               out UIntPtr outBytes);

        [DllImport(DllName, EntryPoint = "abtf_read_stored_layer")]
        public static extern AbtfStatus abtf_read_stored_layer(AbtfMaterialHandle material, uint layer, uint mip,
                                                               IntPtr dst, UIntPtr dstLen);

        [DllImport(DllName, EntryPoint = "abtf_set_decode_cache_budget")]
        public static extern AbtfStatus abtf_set_decode_cache_budget(AbtfMaterialHandle material, ulong bytes,
                                                                     out ulong outPrevious);

        [DllImport(DllName, EntryPoint = "abtf_get_metadata_json")]
        public static extern AbtfStatus abtf_get_metadata_json(AbtfMaterialHandle material, byte[] buf,
                                                               UIntPtr bufLen, out UIntPtr outLen);

        [DllImport(DllName, EntryPoint = "abtf_lookup")]
        public static extern AbtfStatus abtf_lookup(AbtfMaterialHandle material, float[] lightTs,
                                                    AbtfInterpolation mode, out AbtfLookup outLookup);

        [DllImport(DllName, EntryPoint = "abtf_lookup_wide")]
        public static extern AbtfStatus abtf_lookup_wide(AbtfMaterialHandle material, float[] lightTs,
                                                         AbtfInterpolation mode, out AbtfLookupWide outLookup);

        [DllImport(DllName, EntryPoint = "abtf_lookup_split")]
        public static extern AbtfStatus abtf_lookup_split(AbtfMaterialHandle material, float[] lightTs,
                                                          AbtfInterpolation mode, uint maxLayersPerArray,
                                                          out AbtfSplitLookup outLookup);

        [DllImport(DllName, EntryPoint = "abtf_evaluate")]
        public static extern AbtfStatus abtf_evaluate(AbtfMaterialHandle material, float u, float v,
                                                      float[] lightTs, float[] viewTs, AbtfInterpolation mode,
                                                      [Out] float[] outRgb);

        [DllImport(DllName, EntryPoint = "abtf_evaluate_with_falloff")]
        public static extern AbtfStatus abtf_evaluate_with_falloff(AbtfMaterialHandle material, float u, float v,
                                                                   float[] lightTs, float[] viewTs,
                                                                   AbtfInterpolation mode, ref AbtfFalloff falloff,
                                                                   [Out] float[] outRgb);

        [DllImport(DllName, EntryPoint = "abtf_last_error_message")]
        public static extern UIntPtr abtf_last_error_message(byte[] buf, UIntPtr bufLen);

        [DllImport(DllName, EntryPoint = "abtf_status_name")]
        public static extern IntPtr abtf_status_name(AbtfStatus status);

        [DllImport(DllName, EntryPoint = "abtf_render_path")]
        public static extern AbtfRenderPath abtf_render_path();

        [DllImport(DllName, EntryPoint = "abtf_gpu_caps")]
        public static extern AbtfStatus abtf_gpu_caps(out AbtfGpuCaps outCaps);

        [DllImport(DllName, EntryPoint = "abtf_array_split")]
        public static extern AbtfStatus abtf_array_split(AbtfMaterialHandle material, uint maxLayersPerArray,
                                                         out AbtfArraySplit outSplit);

        [DllImport(DllName, EntryPoint = "abtf_layer_location")]
        public static extern AbtfStatus abtf_layer_location(AbtfMaterialHandle material, uint layer,
                                                            uint maxLayersPerArray, out uint outArray,
                                                            out uint outSlice);

        [DllImport(DllName, EntryPoint = "abtf_upload_begin")]
        public static extern AbtfStatus abtf_upload_begin(AbtfMaterialHandle material, ref AbtfUploadDesc desc,
                                                          out AbtfUploadHandle outJob);

        [DllImport(DllName, EntryPoint = "abtf_upload_begin_subset")]
        public static extern AbtfStatus abtf_upload_begin_subset(AbtfMaterialHandle material, ref AbtfUploadDesc desc,
                                                                 uint[] layers, uint layerCount,
                                                                 out AbtfUploadHandle outJob);

        [DllImport(DllName, EntryPoint = "abtf_upload_progress")]
        public static extern AbtfStatus abtf_upload_progress(AbtfUploadHandle job, out float outFraction,
                                                             out AbtfUploadState outState);

        [DllImport(DllName, EntryPoint = "abtf_upload_cancel")]
        public static extern AbtfStatus abtf_upload_cancel(AbtfUploadHandle job);

        [DllImport(DllName, EntryPoint = "abtf_upload_free")]
        public static extern void abtf_upload_free(IntPtr job);

        [DllImport(DllName, EntryPoint = "abtf_get_render_event_func")]
        public static extern IntPtr abtf_get_render_event_func();

        [DllImport(DllName, EntryPoint = "abtf_render_event_id")]
        public static extern int abtf_render_event_id();

        [DllImport(DllName, EntryPoint = "abtf_get_tiling")]
        public static extern AbtfStatus abtf_get_tiling(AbtfMaterialHandle material, out AbtfTilingInfo outInfo);

        [DllImport(DllName, EntryPoint = "abtf_wang_atlas_uv")]
        public static extern AbtfStatus abtf_wang_atlas_uv(float[] p, uint seed, [Out] float[] outUv);

        [DllImport(DllName, EntryPoint = "abtf_get_pca_info")]
        public static extern AbtfStatus abtf_get_pca_info(AbtfMaterialHandle material, out AbtfPcaInfo outInfo);

        [DllImport(DllName, EntryPoint = "abtf_read_pca_basis")]
        public static extern AbtfStatus abtf_read_pca_basis(AbtfMaterialHandle material, IntPtr dst, UIntPtr dstLen);

        /// <summary>ABTF_SH_SLICES: RGBA slices abtf_sh_project writes (9 SH coefficients × RGB).</summary>
        public const uint ShSlices = 7;

        [DllImport(DllName, EntryPoint = "abtf_sh_project")]
        public static extern AbtfStatus abtf_sh_project(AbtfMaterialHandle material, uint mip, IntPtr dst, UIntPtr dstLen);

        [DllImport(DllName, EntryPoint = "abtf_fit_begin")]
        public static extern AbtfStatus abtf_fit_begin(AbtfMaterialHandle material, ref AbtfFitOptions options,
                                                       out AbtfFitHandle outJob);

        [DllImport(DllName, EntryPoint = "abtf_fit_progress")]
        public static extern AbtfStatus abtf_fit_progress(AbtfFitHandle job, out AbtfFitProgress outProgress);

        [DllImport(DllName, EntryPoint = "abtf_fit_wait")]
        public static extern AbtfStatus abtf_fit_wait(AbtfFitHandle job);

        [DllImport(DllName, EntryPoint = "abtf_fit_cancel")]
        public static extern AbtfStatus abtf_fit_cancel(AbtfFitHandle job);

        [DllImport(DllName, EntryPoint = "abtf_fit_get_info")]
        public static extern AbtfStatus abtf_fit_get_info(AbtfFitHandle job, out AbtfFitInfo outInfo);

        [DllImport(DllName, EntryPoint = "abtf_fit_read_map")]
        public static extern AbtfStatus abtf_fit_read_map(AbtfFitHandle job, AbtfFitMap map, IntPtr dst, UIntPtr dstLen);

        /// <summary>Frees a fit job (cancels and waits for a running one). Called by AbtfFitHandle only.</summary>
        [DllImport(DllName, EntryPoint = "abtf_fit_free")]
        public static extern void abtf_fit_free(IntPtr job);

        [DllImport(DllName, EntryPoint = "abtf_get_pca_decode")]
        public static extern AbtfStatus abtf_get_pca_decode(AbtfMaterialHandle material, [Out] float[] scale,
                                                            [Out] float[] offset, uint capacity);

        /// <summary>abtf_plan; <paramref name="scene"/>.lights must point at pinned AbtfSceneLight
        /// structs for the call (<see cref="AbtfFile.Plan"/> does that).</summary>
        [DllImport(DllName, EntryPoint = "abtf_plan")]
        public static extern AbtfStatus abtf_plan(AbtfMaterialHandle material, ref AbtfScene scene, [Out] uint[] layers,
                                                  uint layersCapacity, [Out] int[] remap, uint remapCapacity,
                                                  out AbtfPlanInfo outInfo);

        /// <summary>A static string owned by the library (never freed), or NULL for a value that is not
        /// exactly one known AbtfKeyword bit.</summary>
        [DllImport(DllName, EntryPoint = "abtf_keyword_name")]
        public static extern IntPtr abtf_keyword_name(uint keyword);

        /// <summary>This thread's last native error message ("" when there is none).</summary>
        public static string LastErrorMessage()
        {
            // Ask the length first, then read the whole message: it is never truncated.
            ulong len = abtf_last_error_message(null, UIntPtr.Zero).ToUInt64();
            if (len == 0)
                return string.Empty;
            var buf = new byte[len + 1];
            abtf_last_error_message(buf, new UIntPtr((ulong)buf.Length));
            return Encoding.UTF8.GetString(buf, 0, (int)len);
        }

        /// <summary>The C name of a status ("ABTF_STATUS_OK", ..., "ABTF_STATUS_UNKNOWN").</summary>
        public static string StatusName(AbtfStatus status)
        {
            IntPtr p = abtf_status_name(status);
            return p == IntPtr.Zero ? "ABTF_STATUS_UNKNOWN" : Marshal.PtrToStringAnsi(p);
        }

        /// <summary>The shader keyword of one AbtfKeyword bit ("ABTF_CATMULL_ROM", ...), or null when the
        /// value is not exactly one known bit.</summary>
        public static string KeywordName(uint keyword)
        {
            IntPtr p = abtf_keyword_name(keyword);
            return p == IntPtr.Zero ? null : Marshal.PtrToStringAnsi(p);
        }

        /// <summary>Throws an <see cref="AbtfException"/> with the native message unless status is OK.
        /// Must run on the thread that made the call (the message is thread-local).</summary>
        public static void Check(AbtfStatus status)
        {
            if (status != AbtfStatus.Ok)
                throw new AbtfException(status, LastErrorMessage());
        }

        /// <summary>A NUL-terminated UTF-8 copy of a path for abtf_open.</summary>
        public static byte[] Utf8Z(string s)
        {
            if (s == null)
                return null;
            int n = Encoding.UTF8.GetByteCount(s);
            var bytes = new byte[n + 1];
            Encoding.UTF8.GetBytes(s, 0, s.Length, bytes, 0);
            return bytes;
        }
    }
}
