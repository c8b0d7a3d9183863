// The managed face of an open .abtf file: every call checks its status and throws AbtfException with
// the library's message. No UnityEngine: the importer, the runtime loader and the mono test share it.

using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Abtf.Interop
{
    /// <summary>An open material file. Thread-safe like the C ABI: every member except <see cref="Dispose"/>
    /// may be called from several threads at once.</summary>
    public sealed partial class AbtfFile : IDisposable
    {
        private readonly AbtfMaterialHandle _handle;
        private readonly string _path;

        private AbtfFile(AbtfMaterialHandle handle, string path)
        {
            _handle = handle;
            _path = path;
        }

        /// <summary>Opens and validates the file with the default limits. Throws AbtfException (IO for a
        /// missing file, FORMAT/CHECKSUM for a broken one) with the native message.</summary>
        public static AbtfFile Open(string path)
        {
            CheckAbi();
            AbtfMaterialHandle h;
            AbtfStatus st = AbtfNative.abtf_open(AbtfNative.Utf8Z(path), out h);
            if (st != AbtfStatus.Ok)
            {
                string message = AbtfNative.LastErrorMessage();
                h.Dispose();
                throw new AbtfException(st, message);
            }
            return new AbtfFile(h, path);
        }

        /// <summary>Opens with explicit limits (start from <see cref="DefaultLimits"/>).</summary>
        public static AbtfFile Open(string path, AbtfLimits limits)
        {
            CheckAbi();
            AbtfMaterialHandle h;
            AbtfStatus st = AbtfNative.abtf_open_with_limits(AbtfNative.Utf8Z(path), ref limits, out h);
            if (st != AbtfStatus.Ok)
            {
                string message = AbtfNative.LastErrorMessage();
                h.Dispose();
                throw new AbtfException(st, message);
            }
            return new AbtfFile(h, path);
        }

        /// <summary>The library's default limits.</summary>
        public static AbtfLimits DefaultLimits()
        {
            AbtfLimits l;
            AbtfNative.Check(AbtfNative.abtf_default_limits(out l));
            return l;
        }

        /// <summary>Fails when the loaded library speaks another C ABI version than these bindings.</summary>
        public static void CheckAbi()
        {
            uint v = AbtfNative.abtf_abi_version();
            if (v != AbtfNative.AbiVersion)
                throw new AbtfException(AbtfStatus.Unsupported,
                    "libabtf speaks C ABI version " + v + "; these bindings need version " + AbtfNative.AbiVersion);
        }

        /// <summary>The path given to Open.</summary>
        public string Path
        {
            get { return _path; }
        }

        /// <summary>True after Dispose.</summary>
        public bool IsClosed
        {
            get { return _handle.IsClosed; }
        }

        /// <summary>The handle to pass to the library: a NULL one once closed, so a call on a disposed file
        /// gets the library's own NULL_ARGUMENT answer instead of a marshaller crash.</summary>
        internal AbtfMaterialHandle Handle
        {
            get { return _handle.IsClosed ? AbtfMaterialHandle.Null : _handle; }
        }

        /// <summary>What the file holds.</summary>
        public AbtfInfo Info()
        {
            AbtfInfo info;
            AbtfNative.Check(AbtfNative.abtf_get_info(Handle, out info));
            return info;
        }

        /// <summary>How the material covers a larger surface: a Wang tile atlas (laid out by the shaders'
        /// ABTF_TILING_WANG) or a material that repeats (abtf_get_tiling).</summary>
        public AbtfTilingInfo TilingInfo()
        {
            AbtfTilingInfo info;
            AbtfNative.Check(AbtfNative.abtf_get_tiling(Handle, out info));
            return info;
        }

        /// <summary>Bounds the decode cache that Evaluate keeps for this file to <paramref name="bytes"/>
        /// (default 1 GiB; 0 keeps nothing); returns the previous budget.</summary>
        public ulong SetDecodeCacheBudget(ulong bytes)
        {
            ulong previous;
            AbtfNative.Check(AbtfNative.abtf_set_decode_cache_budget(Handle, bytes, out previous));
            return previous;
        }

        /// <summary>The measured polar angles θ of the rings, degrees, increasing.</summary>
        public float[] ThetaDegrees()
        {
            float[] theta, phi;
            Angles(out theta, out phi);
            return theta;
        }

        /// <summary>The measured azimuths φ, degrees, increasing, in [0, 360).</summary>
        public float[] PhiDegrees()
        {
            float[] theta, phi;
            Angles(out theta, out phi);
            return phi;
        }

        /// <summary>Both angle lists, degrees.</summary>
        public void Angles(out float[] thetaDeg, out float[] phiDeg)
        {
            AbtfInfo info = Info();
            thetaDeg = new float[info.thetaCount];
            phiDeg = new float[info.phiCount];
            AbtfNative.Check(AbtfNative.abtf_get_angles(Handle, thetaDeg, info.thetaCount, phiDeg, info.phiCount));
        }

        /// <summary>Bytes of one layer at <paramref name="mip"/> as ReadLayer gives it (texels of
        /// AbtfInfo.layerTexelFormat; a BC file's blocks decoded).</summary>
        public long LayerSize(int mip)
        {
            UIntPtr n;
            AbtfNative.Check(AbtfNative.abtf_layer_size(Handle, ToUInt(mip, "mip"), out n));
            return (long)n.ToUInt64();
        }

        /// <summary>Reads a layer's mip into <paramref name="dst"/> (from its start) as GPU-ready texels
        /// (rows bottom first, the file's texel format). A short buffer is the library's INVALID_ARGUMENT.</summary>
        public void ReadLayer(int layer, int mip, byte[] dst)
        {
            if (dst == null)
            {
                ReadLayer(layer, mip, IntPtr.Zero, 0);
                return;
            }
            GCHandle pin = GCHandle.Alloc(dst, GCHandleType.Pinned);
            try
            {
                ReadLayer(layer, mip, pin.AddrOfPinnedObject(), dst.LongLength);
            }
            finally
            {
                pin.Free();
            }
        }

        /// <summary>Reads a layer's mip into native memory of <paramref name="dstLength"/> bytes (e.g. a
        /// NativeArray from Texture2DArray.GetPixelData).</summary>
        public void ReadLayer(int layer, int mip, IntPtr dst, long dstLength)
        {
            if (dstLength < 0)
                throw new ArgumentOutOfRangeException("dstLength");
            AbtfNative.Check(AbtfNative.abtf_read_layer(Handle, ToUInt(layer, "layer"), ToUInt(mip, "mip"), dst,
                new UIntPtr((ulong)dstLength)));
        }

        /// <summary>Bytes of one layer at <paramref name="mip"/> as stored: a BC7 / BC6H file's blocks
        /// (ceil(w/4) × ceil(h/4) × 16), otherwise LayerSize.</summary>
        public long StoredLayerSize(int mip)
        {
            UIntPtr n;
            AbtfNative.Check(AbtfNative.abtf_stored_layer_size(Handle, ToUInt(mip, "mip"), out n));
            return (long)n.ToUInt64();
        }

        /// <summary>Reads a layer's mip as stored into native memory of <paramref name="dstLength"/> bytes: a
        /// BC7 / BC6H file's blocks as they are (what GetPixelData of a BC7 / BC6H Texture2DArray holds),
        /// otherwise what ReadLayer gives.</summary>
        public void ReadStoredLayer(int layer, int mip, IntPtr dst, long dstLength)
        {
            if (dstLength < 0)
                throw new ArgumentOutOfRangeException("dstLength");
            AbtfNative.Check(AbtfNative.abtf_read_stored_layer(Handle, ToUInt(layer, "layer"), ToUInt(mip, "mip"),
                dst, new UIntPtr((ulong)dstLength)));
        }

        /// <summary>Convenience: a new array holding the layer's mip as stored.</summary>
        public byte[] ReadStoredLayer(int layer, int mip)
        {
            var dst = new byte[StoredLayerSize(mip)];
            GCHandle pin = GCHandle.Alloc(dst, GCHandleType.Pinned);
            try
            {
                ReadStoredLayer(layer, mip, pin.AddrOfPinnedObject(), dst.LongLength);
            }
            finally
            {
                pin.Free();
            }
            return dst;
        }

        /// <summary>Convenience: a new array holding the layer's mip.</summary>
        public byte[] ReadLayer(int layer, int mip)
        {
            var dst = new byte[LayerSize(mip)];
            ReadLayer(layer, mip, dst);
            return dst;
        }

        /// <summary>The metadata as JSON (name, size_mm, capture_date, rig, camera, ...).</summary>
        public string MetadataJson()
        {
            UIntPtr len;
            AbtfStatus st = AbtfNative.abtf_get_metadata_json(Handle, null, UIntPtr.Zero, out len);
            // Asking the size answers INVALID_ARGUMENT with the length set: only a zero length with a
            // failure is a real error.
            if (st != AbtfStatus.Ok && len == UIntPtr.Zero)
                AbtfNative.Check(st);
            var buf = new byte[len.ToUInt64() + 1];
            AbtfNative.Check(AbtfNative.abtf_get_metadata_json(Handle, buf, new UIntPtr((ulong)buf.Length), out len));
            return Encoding.UTF8.GetString(buf, 0, (int)len.ToUInt64());
        }

        /// <summary>The layers and weights for a tangent-space light (x along u, y along v, z the normal;
        /// any non-zero finite length).</summary>
        public AbtfLookup Lookup(float lx, float ly, float lz, AbtfInterpolation mode)
        {
            AbtfLookup l;
            AbtfNative.Check(AbtfNative.abtf_lookup(Handle, new[] { lx, ly, lz }, mode, out l));
            return l;
        }

        /// <summary>The Catmull-Rom taps (up to 4 × 4 nodes, weights per row and column, a final scale) for a
        /// tangent-space light; see <see cref="AbtfLookupWide"/> for the blend, which is not a plain weighted
        /// sum.</summary>
        public AbtfLookupWide LookupWide(float lx, float ly, float lz)
        {
            return LookupWide(lx, ly, lz, AbtfInterpolation.CatmullRom);
        }

        /// <summary>abtf_lookup_wide with an explicit mode (only CatmullRom is accepted: the library answers
        /// INVALID_ARGUMENT for the others, whose taps come from <see cref="Lookup"/>).</summary>
        public AbtfLookupWide LookupWide(float lx, float ly, float lz, AbtfInterpolation mode)
        {
            AbtfLookupWide l;
            AbtfNative.Check(AbtfNative.abtf_lookup_wide(Handle, new[] { lx, ly, lz }, mode, out l));
            return l;
        }

        /// <summary>Lookup for a material split at <paramref name="maxLayersPerArray"/> layers per array.</summary>
        public AbtfSplitLookup LookupSplit(float lx, float ly, float lz, AbtfInterpolation mode, int maxLayersPerArray)
        {
            AbtfSplitLookup l;
            AbtfNative.Check(AbtfNative.abtf_lookup_split(Handle, new[] { lx, ly, lz }, mode,
                ToUInt(maxLayersPerArray, "maxLayersPerArray"), out l));
            return l;
        }

        /// <summary>The CPU reference: linear RGB at (u, v) for a light and view (tangent space), with the
        /// file's observer fall-off. Returns a new float[3].</summary>
        public float[] Evaluate(float u, float v, float[] lightTs, float[] viewTs, AbtfInterpolation mode)
        {
            var rgb = new float[3];
            AbtfNative.Check(AbtfNative.abtf_evaluate(Handle, u, v, Vec3(lightTs, "lightTs"), Vec3(viewTs, "viewTs"),
                mode, rgb));
            return rgb;
        }

        /// <summary>Evaluate with an explicit observer fall-off (overrides the file's).</summary>
        public float[] Evaluate(float u, float v, float[] lightTs, float[] viewTs, AbtfInterpolation mode,
                                AbtfFalloff falloff)
        {
            var rgb = new float[3];
            AbtfNative.Check(AbtfNative.abtf_evaluate_with_falloff(Handle, u, v, Vec3(lightTs, "lightTs"),
                Vec3(viewTs, "viewTs"), mode, ref falloff, rgb));
            return rgb;
        }

        /// <summary>How the layers spread over texture arrays of at most <paramref name="maxLayersPerArray"/>
        /// slices (0 = one array).</summary>
        public AbtfArraySplit ArraySplit(int maxLayersPerArray)
        {
            AbtfArraySplit s;
            AbtfNative.Check(AbtfNative.abtf_array_split(Handle, ToUInt(maxLayersPerArray, "maxLayersPerArray"), out s));
            return s;
        }

        /// <summary>Where a layer lives when split at <paramref name="maxLayersPerArray"/>.</summary>
        public void LayerLocation(int layer, int maxLayersPerArray, out int array, out int slice)
        {
            uint a, s;
            AbtfNative.Check(AbtfNative.abtf_layer_location(Handle, ToUInt(layer, "layer"),
                ToUInt(maxLayersPerArray, "maxLayersPerArray"), out a, out s));
            array = (int)a;
            slice = (int)s;
        }

        /// <summary>Starts a Vulkan upload into Unity's arrays (native texture pointers, in array order).
        /// ABTF_STATUS_UNSUPPORTED on the CPU path.</summary>
        public AbtfUploadJob BeginUpload(IntPtr[] nativeTextures, int layersPerArray)
        {
            return AbtfUploadJob.Begin(this, nativeTextures, layersPerArray);
        }

        /// <summary>Closes the file (abtf_close). Later calls answer ABTF_STATUS_NULL_ARGUMENT.</summary>
        public void Dispose()
        {
            _handle.Dispose();
        }

        private static uint ToUInt(int value, string name)
        {
            // Negative values reach the library as huge ones, which it refuses with its own message.
            return unchecked((uint)value);
        }

        private static float[] Vec3(float[] v, string name)
        {
            if (v != null && v.Length < 3)
                throw new ArgumentException(name + " needs 3 components, got " + v.Length, name);
            return v;
        }
    }

    /// <summary>A Vulkan upload job: issue the render event every frame until <see cref="Progress"/> leaves
    /// Running, then dispose.</summary>
    public sealed class AbtfUploadJob : IDisposable
    {
        private readonly AbtfUploadHandle _handle;

        private AbtfUploadJob(AbtfUploadHandle handle)
        {
            _handle = handle;
        }

        internal static AbtfUploadJob Begin(AbtfFile file, IntPtr[] nativeTextures, int layersPerArray)
        {
            return Begin(file, nativeTextures, layersPerArray, null);
        }

        /// <summary>abtf_upload_begin, or abtf_upload_begin_subset when <paramref name="layers"/> is not
        /// null (the library copies both lists).</summary>
        internal static AbtfUploadJob Begin(AbtfFile file, IntPtr[] nativeTextures, int layersPerArray, uint[] layers)
        {
            if (nativeTextures == null)
                nativeTextures = new IntPtr[0];
            GCHandle pin = GCHandle.Alloc(nativeTextures, GCHandleType.Pinned);
            try
            {
                var desc = new AbtfUploadDesc
                {
                    textures = nativeTextures.Length == 0 ? IntPtr.Zero : pin.AddrOfPinnedObject(),
                    textureCount = (uint)nativeTextures.Length,
                    layersPerArray = unchecked((uint)layersPerArray),
                };
                AbtfUploadHandle h;
                AbtfStatus st = layers == null
                    ? AbtfNative.abtf_upload_begin(file.Handle, ref desc, out h)
                    : AbtfNative.abtf_upload_begin_subset(file.Handle, ref desc, layers, (uint)layers.Length, out h);
                if (st != AbtfStatus.Ok)
                {
                    string message = AbtfNative.LastErrorMessage();
                    h.Dispose();
                    throw new AbtfException(st, message);
                }
                return new AbtfUploadJob(h);
            }
            finally
            {
                pin.Free();
            }
        }

        /// <summary>The job as the render event's data pointer.</summary>
        public IntPtr EventData
        {
            get { return _handle.IsClosed ? IntPtr.Zero : _handle.DangerousGetHandle(); }
        }

        /// <summary>Fraction of bytes copied, [0, 1], and the state; a failed job throws with its message.</summary>
        public AbtfUploadState Progress(out float fraction)
        {
            AbtfUploadState state;
            AbtfNative.Check(AbtfNative.abtf_upload_progress(_handle.IsClosed ? AbtfUploadHandle.Null : _handle,
                out fraction, out state));
            return state;
        }

        /// <summary>Stops new work; the state becomes Cancelled once copies in flight are done.</summary>
        public void Cancel()
        {
            AbtfNative.Check(AbtfNative.abtf_upload_cancel(_handle.IsClosed ? AbtfUploadHandle.Null : _handle));
        }

        public void Dispose()
        {
            _handle.Dispose();
        }

        /// <summary>The function for CommandBuffer.IssuePluginEventAndData.</summary>
        public static IntPtr RenderEventFunc
        {
            get { return AbtfNative.abtf_get_render_event_func(); }
        }

        /// <summary>The event id Unity reserved for the plugin (0 outside Unity).</summary>
        public static int RenderEventId
        {
            get { return AbtfNative.abtf_render_event_id(); }
        }
    }
}
