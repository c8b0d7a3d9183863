//! An open material through the C ABI: opening with limits, closing, what the file holds, its angles,
//! its metadata, and reading its stored layers.

use super::boundary::{
    boundary, non_null, path_arg, status_boundary, AbtfStatus, Failure, FfiResult,
};
use abtf_core::limits::Limits;
use abtf_core::material::Material;
use abtf_core::reader::MaterialFile;
use std::ffi::{c_char, c_void};

/// An open material file.
///
/// Created by `abtf_open` / `abtf_open_with_limits`, owned by the caller, freed with `abtf_close`.
/// Every other function only reads it and may be called on the same material from several threads at
/// once; `abtf_close` must not race with any other call on that material.
pub struct AbtfMaterial {
    // Shared: an upload job keeps the material it decodes alive after `abtf_close`.
    pub(crate) inner: std::sync::Arc<Material>,
}

// The header promises that one material may be read from several threads at once: keep that true.
const _: fn() = || {
    fn shareable<T: Send + Sync>() {}
    shareable::<AbtfMaterial>();
};

/// What a file holds, as `abtf_get_info` reports it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfInfo {
    /// Width of mip 0, texels.
    pub width: u32,
    /// Height of mip 0, texels.
    pub height: u32,
    /// Number of measured light polar angles θ (rings).
    pub theta_count: u32,
    /// Number of measured light azimuths φ.
    pub phi_count: u32,
    /// Stored slices, the range of `abtf_read_layer`'s `layer`: for a raw file one layer per node
    /// (= node_count: theta_count × phi_count measured layers, then the pole layer); for a PCA the
    /// coefficient slices (`abtf_get_pca_info`), which are not nodes.
    pub layer_count: u32,
    /// Mip levels per layer (1 = mip 0 only).
    pub mip_count: u32,
    /// On-disk texel format code: 1 = RGBA8 sRGB (RGB sRGB-encoded, A linear), 2 = RGBA8 linear,
    /// 3 = RGBA16F linear (little-endian IEEE 754 binary16); 4 = BC7 linear, 5 = BC7 sRGB, 6 = BC6H
    /// unsigned float (format 1.2: 4 × 4 blocks of 16 bytes, `abtf_read_stored_layer`); 16 / 17 = a PCA
    /// whose layers are coefficient slices stored as RGBA16F / RGBA8 (format 1.1; see
    /// `abtf_get_pca_info`).
    pub texel_format: u32,
    /// Bytes per texel of what `abtf_read_layer` writes (4 or 8; see `layer_texel_format`).
    pub bytes_per_texel: u32,
    /// The pole node (the value at θ = 0; the mean of ring 0's values) = theta_count × phi_count =
    /// node_count − 1. For a raw file it is also the stored layer holding that image; for a PCA it is
    /// only a node (reconstructed from the coefficient slices).
    pub pole_node: u32,
    /// 1 when stored values include the cosine of the light's θ (captured data), else 0.
    pub cosine_included: u32,
    /// Bytes `abtf_read_layer` writes for one layer at mip 0 (texels; a block format's decoded).
    pub layer_bytes: u64,
    /// The same over all its mips.
    pub layer_bytes_all_mips: u64,
    /// Physical size of the whole image (mip 0) in millimetres: [width, height].
    pub size_mm: [f32; 2],
    /// The file's observer fall-off strength, in [0, 1] (see `AbtfFalloff`).
    pub falloff_strength: f32,
    /// The file's observer fall-off exponent, ≥ 0 (see `AbtfFalloff`).
    pub falloff_exponent: f32,
    /// Format version the file declares (major).
    pub version_major: u32,
    /// Format version the file declares (minor).
    pub version_minor: u32,
    /// Grid nodes, what `abtf_lookup` indexes: theta_count × phi_count measured nodes + the pole node.
    pub node_count: u32,
    /// The texel format `abtf_read_layer` writes (1–3): `texel_format` itself for 1–3, what a block
    /// format decodes to for 4–6 (BC7 linear → 2, BC7 sRGB → 1, BC6H → 3, A = 1), the coefficients'
    /// storage for a PCA (16 → 3, 17 → 2). (Was `reserved`, always 0, before format 1.2.)
    pub layer_texel_format: u32,
}

/// Upper bounds a reader enforces on a file before allocating anything sized by it.
/// Start from `abtf_default_limits` and raise what you need.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AbtfLimits {
    /// Largest width or height of mip 0, texels.
    pub max_dimension: u32,
    /// Most stored slices (raw: one layer per node, the pole node included; PCA: coefficient
    /// slices).
    pub max_layers: u32,
    /// Most decoded bytes of one layer's mip 0.
    pub max_layer_bytes: u64,
    /// Most decoded bytes over all layers and mips.
    pub max_total_bytes: u64,
    /// Largest metadata (JSON) chunk, bytes.
    pub max_metadata_bytes: u64,
    /// Most chunks in the file's chunk table.
    pub max_chunks: u32,
    /// Most grid nodes, θ count × φ count (the pole node not counted): bounds the angle table, a
    /// PCA basis and every per-node table. ABI 2; it fills what was tail padding, so the struct is
    /// still 40 bytes.
    pub max_grid_nodes: u32,
}

impl From<Limits> for AbtfLimits {
    fn from(l: Limits) -> Self {
        AbtfLimits {
            max_dimension: l.max_dimension,
            max_layers: l.max_layers,
            max_layer_bytes: l.max_layer_bytes,
            max_total_bytes: l.max_total_bytes,
            max_metadata_bytes: l.max_metadata_bytes,
            max_chunks: l.max_chunks,
            max_grid_nodes: l.max_grid_nodes,
        }
    }
}

impl From<AbtfLimits> for Limits {
    fn from(l: AbtfLimits) -> Self {
        Limits {
            max_dimension: l.max_dimension,
            max_layers: l.max_layers,
            max_layer_bytes: l.max_layer_bytes,
            max_total_bytes: l.max_total_bytes,
            max_metadata_bytes: l.max_metadata_bytes,
            max_chunks: l.max_chunks,
            max_grid_nodes: l.max_grid_nodes,
        }
    }
}

/// The material behind a non-NULL handle.
///
/// # Safety
/// `m` is NULL or a live pointer from `abtf_open*` not yet passed to `abtf_close`.
pub(crate) unsafe fn material_ref<'a>(m: *const AbtfMaterial) -> FfiResult<&'a Material> {
    let m = non_null(m, "material")?;
    // SAFETY: non-NULL, and by the contract above a live Box<AbtfMaterial>.
    Ok(unsafe { &*(*m).inner })
}

/// Writes the default limits (they accept any real capture and refuse hostile sizes) to `*out_limits`.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `out_limits` is NULL or points at a writable `AbtfLimits`.
#[no_mangle]
pub unsafe extern "C" fn abtf_default_limits(out_limits: *mut AbtfLimits) -> AbtfStatus {
    status_boundary("abtf_default_limits", || {
        let out = non_null(out_limits, "out_limits")?;
        // SAFETY: non-NULL and writable by contract.
        unsafe { out.write(Limits::default().into()) };
        Ok(())
    })
}

/// Opens and validates the file at `path_utf8` (a NUL-terminated UTF-8 path) with the default limits.
///
/// On success `*out_material` is a new material the caller owns and must free with `abtf_close`; on
/// failure it is set to NULL. Opening checks the header, tables and metadata; layer checksums are
/// checked when a layer is read.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `path_utf8` is NULL or a NUL-terminated string; `out_material` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_open(
    path_utf8: *const c_char,
    out_material: *mut *mut AbtfMaterial,
) -> AbtfStatus {
    status_boundary("abtf_open", || {
        // SAFETY: forwarded contract.
        unsafe { open(path_utf8, None, out_material) }
    })
}

/// `abtf_open` with explicit limits (`*limits` is copied; the pointer is not kept).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// As `abtf_open`; `limits` is NULL or points at a readable `AbtfLimits`.
#[no_mangle]
pub unsafe extern "C" fn abtf_open_with_limits(
    path_utf8: *const c_char,
    limits: *const AbtfLimits,
    out_material: *mut *mut AbtfMaterial,
) -> AbtfStatus {
    status_boundary("abtf_open_with_limits", || {
        // SAFETY: forwarded contract.
        unsafe { open(path_utf8, Some(limits), out_material) }
    })
}

/// # Safety
/// As `abtf_open`.
/// `limits` is `None` for the defaults, else a pointer that must not be NULL.
unsafe fn open(
    path: *const c_char,
    limits: Option<*const AbtfLimits>,
    out_material: *mut *mut AbtfMaterial,
) -> FfiResult {
    let out = non_null(out_material, "out_material")?;
    // SAFETY: non-NULL and writable by contract. NULL first, so every failure below leaves it NULL.
    unsafe { out.write(std::ptr::null_mut()) };
    let limits = match limits {
        None => Limits::default(),
        // SAFETY: non-NULL and readable by contract.
        Some(p) => unsafe { non_null(p, "limits")?.read_unaligned() }.into(),
    };
    // SAFETY: forwarded contract.
    let path = unsafe { path_arg(path, "path_utf8")? };
    let file = MaterialFile::open_with_limits(path, limits)?;
    let boxed = Box::new(AbtfMaterial {
        inner: std::sync::Arc::new(Material::from(file)),
    });
    // SAFETY: as above.
    unsafe { out.write(Box::into_raw(boxed)) };
    Ok(())
}

/// Frees a material from `abtf_open*`. NULL is a no-op. The material must not be used afterwards, and
/// no other call on it may be running on another thread.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or a live pointer from `abtf_open*`, not yet closed.
#[no_mangle]
pub unsafe extern "C" fn abtf_close(material: *mut AbtfMaterial) {
    boundary("abtf_close", (), || {
        if !material.is_null() {
            // SAFETY: a live Box from abtf_open* by contract, freed exactly once.
            drop(unsafe { Box::from_raw(material) });
        }
    })
}

/// Writes what the file holds to `*out_info` (zeroed on failure).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_info` is NULL or points at a writable `AbtfInfo`.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_info(
    material: *const AbtfMaterial,
    out_info: *mut AbtfInfo,
) -> AbtfStatus {
    status_boundary("abtf_get_info", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let info = info(m)?;
        // SAFETY: as above.
        unsafe { out.write(info) };
        Ok(())
    })
}

fn info(m: &Material) -> FfiResult<AbtfInfo> {
    let grid = m.grid();
    let meta = m.metadata();
    let mut all_mips = 0u64;
    for mip in 0..m.mip_count() {
        all_mips += m.layer_len(mip)? as u64;
    }
    let (major, minor) = m.version();
    Ok(AbtfInfo {
        width: m.width(),
        height: m.height(),
        theta_count: grid.theta_count(),
        phi_count: grid.phi_count(),
        layer_count: m.slice_count(),
        mip_count: m.mip_count(),
        texel_format: m.texel_format_code(),
        bytes_per_texel: m.texel_format().bytes_per_texel() as u32,
        pole_node: grid.pole_node(),
        cosine_included: meta.cosine_included as u32,
        layer_bytes: m.layer_len(0)? as u64,
        layer_bytes_all_mips: all_mips,
        size_mm: meta.size_mm.map(|s| s as f32),
        falloff_strength: meta.observer_falloff.strength,
        falloff_exponent: meta.observer_falloff.exponent,
        version_major: major as u32,
        version_minor: minor as u32,
        node_count: grid.node_count(),
        layer_texel_format: m.texel_format().code(),
    })
}

/// Copies the measured angles, degrees: θ (polar angle from the normal, increasing, in [0, 90]) into
/// `theta_deg[0..theta_count]` and φ (azimuth, counter-clockwise from +u, increasing, in [0, 360)) into
/// `phi_deg[0..phi_count]` (counts from `abtf_get_info`). A capacity below the count is
/// ABTF_STATUS_INVALID_ARGUMENT. Entries past the counts are left alone; on failure the first
/// `capacity` entries of each array are zeroed.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `theta_deg` / `phi_deg` are NULL or point at `theta_capacity` /
/// `phi_capacity` writable floats.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_angles(
    material: *const AbtfMaterial,
    theta_deg: *mut f32,
    theta_capacity: u32,
    phi_deg: *mut f32,
    phi_capacity: u32,
) -> AbtfStatus {
    status_boundary("abtf_get_angles", || {
        let theta_out = non_null(theta_deg, "theta_deg")?;
        let phi_out = non_null(phi_deg, "phi_deg")?;
        // SAFETY: live or NULL by contract.
        let res = unsafe { material_ref(material) }.and_then(|m| {
            let (theta, phi) = (m.grid().theta_deg(), m.grid().phi_deg());
            for (name, have, need) in [
                ("theta_capacity", theta_capacity, theta.len()),
                ("phi_capacity", phi_capacity, phi.len()),
            ] {
                if (have as usize) < need {
                    return Err(Failure::invalid(format!(
                        "{name} is {have}; the file has {need} angles"
                    )));
                }
            }
            Ok((theta, phi))
        });
        // SAFETY: both arrays hold `capacity` writable floats by contract, and on success the counts
        // fit the capacities (checked above). Raw copies: the caller's arrays may be uninitialised.
        unsafe {
            match res {
                Ok((theta, phi)) => {
                    std::ptr::copy_nonoverlapping(theta.as_ptr(), theta_out, theta.len());
                    std::ptr::copy_nonoverlapping(phi.as_ptr(), phi_out, phi.len());
                    Ok(())
                }
                Err(f) => {
                    theta_out.write_bytes(0, theta_capacity as usize);
                    phi_out.write_bytes(0, phi_capacity as usize);
                    Err(f)
                }
            }
        }
    })
}

/// Writes the size in bytes of one layer at `mip` as `abtf_read_layer` gives it (texels of
/// `AbtfInfo::layer_texel_format`) to `*out_bytes` (0 on failure). A mip
/// beyond `mip_count` is ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_bytes` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_layer_size(
    material: *const AbtfMaterial,
    mip: u32,
    out_bytes: *mut usize,
) -> AbtfStatus {
    status_boundary("abtf_layer_size", || {
        let out = non_null(out_bytes, "out_bytes")?;
        // SAFETY: writable by contract.
        unsafe { out.write(0) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let n = m.layer_len(mip)?;
        // SAFETY: as above.
        unsafe { out.write(n) };
        Ok(())
    })
}

/// Reads `layer` at `mip` into `dst` as texels of `AbtfInfo::layer_texel_format`, rows bottom first,
/// tightly packed — what Unity's `Texture2DArray.GetPixelData` of an uncompressed format expects; a
/// block-compressed file's blocks are decoded (the CPU reference; `abtf_read_stored_layer` gives the
/// blocks). Checks the layer's checksum (ABTF_STATUS_CHECKSUM names the layer) and decompresses.
///
/// `dst_len` must be at least `abtf_layer_size(mip)` (only that many bytes are written); a shorter
/// buffer, or a layer or mip out of range, is ABTF_STATUS_INVALID_ARGUMENT. On failure the bytes this
/// call may have written are zeroed: `dst` never holds a partial or unverified layer.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_read_layer(
    material: *const AbtfMaterial,
    layer: u32,
    mip: u32,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_read_layer", || {
        // SAFETY: the caller's contract is this function's.
        unsafe { read_into(material, layer, mip, dst, dst_len, Read::Texels) }
    })
}

/// Writes the size in bytes of one layer at `mip` as stored, once decompressed, to `*out_bytes` (0 on
/// failure): for a block-compressed file (texel formats 4–6) its ceil(w / 4) × ceil(h / 4) blocks of 16
/// bytes, otherwise the same as `abtf_layer_size`. A mip beyond `mip_count` is
/// ABTF_STATUS_INVALID_ARGUMENT.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_bytes` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_stored_layer_size(
    material: *const AbtfMaterial,
    mip: u32,
    out_bytes: *mut usize,
) -> AbtfStatus {
    status_boundary("abtf_stored_layer_size", || {
        let out = non_null(out_bytes, "out_bytes")?;
        // SAFETY: writable by contract.
        unsafe { out.write(0) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let n = m.stored_layer_len(mip)?;
        // SAFETY: as above.
        unsafe { out.write(n) };
        Ok(())
    })
}

/// Reads `layer` at `mip` into `dst` as stored, once decompressed: for a block-compressed file its BC7
/// / BC6H blocks, rows of blocks bottom first — what `GetPixelData` of a Unity `BC7` / `BC6H`
/// Texture2DArray and a Vulkan `BC7_*_BLOCK` / `BC6H_UFLOAT_BLOCK` image take; for any other file the
/// same as `abtf_read_layer`. Checks the layer's checksum and decompresses.
///
/// `dst_len` must be at least `abtf_stored_layer_size(mip)`; otherwise as `abtf_read_layer` (a failed
/// call leaves the written bytes zeroed).
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `dst` is NULL or points at `dst_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn abtf_read_stored_layer(
    material: *const AbtfMaterial,
    layer: u32,
    mip: u32,
    dst: *mut c_void,
    dst_len: usize,
) -> AbtfStatus {
    status_boundary("abtf_read_stored_layer", || {
        // SAFETY: the caller's contract is this function's.
        unsafe { read_into(material, layer, mip, dst, dst_len, Read::Stored) }
    })
}

/// Which form `read_into` reads a layer in.
#[derive(Clone, Copy)]
enum Read {
    Texels,
    Stored,
}

/// The body of `abtf_read_layer` / `abtf_read_stored_layer`.
///
/// # Safety
/// As those functions.
unsafe fn read_into(
    material: *const AbtfMaterial,
    layer: u32,
    mip: u32,
    dst: *mut c_void,
    dst_len: usize,
    form: Read,
) -> FfiResult<()> {
    let dst = non_null(dst, "dst")?.cast::<u8>();
    // SAFETY: live or NULL by contract.
    let m = unsafe { material_ref(material)? };
    m.entry(layer, mip)?;
    let need = match form {
        Read::Texels => m.layer_len(mip)?,
        Read::Stored => m.stored_layer_len(mip)?,
    };
    if dst_len < need {
        return Err(Failure::invalid(format!(
            "dst_len is {dst_len} bytes; layer {layer} mip {mip} needs {need} bytes"
        )));
    }
    // SAFETY: `need` <= dst_len writable bytes by contract. The caller's buffer may be uninitialised
    // (malloc); zeroing it first makes it a valid &mut [u8].
    let out = unsafe {
        dst.write_bytes(0, need);
        std::slice::from_raw_parts_mut(dst, need)
    };
    let res = match form {
        Read::Texels => m.read_layer(layer, mip, out),
        Read::Stored => m.read_stored(layer, mip, out),
    };
    if res.is_err() {
        out.fill(0);
    }
    Ok(res?)
}

/// Copies the file's metadata as UTF-8 JSON (an object: name, size_mm, capture_date, rig, camera,
/// color_space, cosine_included, observer_falloff, software, notes and any extra members) into `buf`,
/// NUL-terminated.
///
/// `*out_len` is always set to the full JSON length in bytes without the NUL (0 on other failures).
/// When `buf_len` ≤ that length the call returns ABTF_STATUS_INVALID_ARGUMENT and `buf` holds an empty
/// string; call with `buf = NULL, buf_len = 0` to ask the size, then with `buf_len = *out_len + 1`.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `buf` is NULL (only with `buf_len` 0) or points at `buf_len` writable
/// bytes; `out_len` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_get_metadata_json(
    material: *const AbtfMaterial,
    buf: *mut c_char,
    buf_len: usize,
    out_len: *mut usize,
) -> AbtfStatus {
    status_boundary("abtf_get_metadata_json", || {
        let out_len = non_null(out_len, "out_len")?;
        // SAFETY: writable by contract.
        unsafe { out_len.write(0) };
        if buf_len > 0 {
            let buf = non_null(buf, "buf")?;
            // SAFETY: at least one writable byte.
            unsafe { buf.write(0) };
        }
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let json = m.metadata().to_json();
        // SAFETY: as above.
        unsafe { out_len.write(json.len()) };
        if buf_len <= json.len() {
            return Err(Failure::invalid(format!(
                "buf_len is {buf_len} bytes; the metadata needs {} (JSON + NUL)",
                json.len() + 1
            )));
        }
        // SAFETY: json.len() + 1 <= buf_len writable bytes. serde_json escapes control characters, so
        // the JSON has no interior NUL.
        unsafe {
            std::ptr::copy_nonoverlapping(json.as_ptr(), buf.cast::<u8>(), json.len());
            *buf.add(json.len()) = 0;
        }
        Ok(())
    })
}

/// Bounds the material's decode cache: at most `bytes` bytes of decoded mip-0 slices are kept between
/// `abtf_evaluate*` calls (the default is 1 GiB); the oldest slices beyond it are dropped at once. 0
/// keeps nothing (every evaluation decodes again). `*out_previous` gets the budget before this call
/// (0 on failure); it may be NULL. May be called while other threads evaluate the same material.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `out_previous` is NULL or points at a writable `uint64_t`.
#[no_mangle]
pub unsafe extern "C" fn abtf_set_decode_cache_budget(
    material: *const AbtfMaterial,
    bytes: u64,
    out_previous: *mut u64,
) -> AbtfStatus {
    status_boundary("abtf_set_decode_cache_budget", || {
        if !out_previous.is_null() {
            // SAFETY: writable by contract.
            unsafe { out_previous.write(0) };
        }
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        let previous = m.cache_budget();
        m.set_cache_budget(bytes);
        if !out_previous.is_null() {
            // SAFETY: as above.
            unsafe { out_previous.write(previous) };
        }
        Ok(())
    })
}
