//! Scene-driven loading (native/src/plan.rs): which layers a scene can read, and its shader keywords.

use super::boundary::{boundary, non_null, status_boundary, AbtfStatus, Failure, FfiResult};
use super::lookup::interpolation;
use super::material::{material_ref, AbtfMaterial};
use std::ffi::c_char;

/// What an `AbtfSceneLight` describes.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfSceneLightKind {
    /// A light fixed in tangent space at (theta_deg, phi_deg), anywhere within cone_deg of it.
    Key = 0,
    /// A light at elevation theta_deg (within cone_deg) turning freely around the normal.
    Orbit = 1,
    /// A light anywhere above the surface.
    Hemisphere = 2,
    /// A world-space direction toward the light (`direction`), within cone_deg, taken into tangent
    /// space by `AbtfScene::surface_frame`.
    World = 3,
}

/// One light of a scene, or a family of positions it takes. Angles in degrees.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AbtfSceneLight {
    /// An `AbtfSceneLightKind` value (checked).
    pub kind: u32,
    /// KEY, ORBIT: polar angle from the normal, [0, 90].
    pub theta_deg: f32,
    /// KEY: azimuth, counter-clockwise from +u.
    pub phi_deg: f32,
    /// KEY, ORBIT, WORLD: half-angle of the cone of positions around the direction, [0, 180].
    pub cone_deg: f32,
    /// WORLD: the direction toward the light in world space (any non-zero length).
    pub direction: [f32; 3],
}

/// What a scene calls for (`abtf_plan`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AbtfScene {
    /// `light_count` lights (the array is read during the call only).
    pub lights: *const AbtfSceneLight,
    /// Number of lights, ≥ 1.
    pub light_count: u32,
    /// The interpolation the material will be drawn with (an `AbtfInterpolation` value).
    pub interpolation: u32,
    /// 1 when the scene needs the material's φ dependence; 0 looks every light up at φ[0]
    /// (keyword ABTF_ISOTROPIC) and loads that azimuth only.
    pub anisotropy: u32,
    /// 1 when views leave the normal and the observer fall-off is wanted.
    pub observer_falloff: u32,
    /// How far the surfaces' orientations stray from the nominal frame, degrees, [0, 180]: widens
    /// every cone.
    pub normal_cone_deg: f32,
    /// The nominal surface frame for WORLD lights: rows tangent (u), bitangent (v), normal, in world
    /// space (row-major 3 × 3). All zeros means the identity (world = tangent space).
    pub surface_frame: [f32; 9],
}

/// The plan's shader keywords, as bits of `AbtfPlanInfo::keywords` (the `plan_bit`s of the one keyword
/// list, abtf_core::keyword::ALL, which also says how each is declared in the shaders: a
/// `multi_compile_local_fragment` variant or a `dynamic_branch_local_fragment` switch);
/// `abtf_keyword_name` gives each one's name as the shader spells it. A test holds each value to its
/// `plan_bit` there.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AbtfKeyword {
    /// "ABTF_NEAREST": the interpolation is NEAREST.
    Nearest = 1,
    /// "ABTF_BILINEAR".
    Bilinear = 2,
    /// "ABTF_CATMULL_ROM" (also enables the 16-tap functions of shaders/abtf.hlsl).
    CatmullRom = 4,
    /// "ABTF_ISOTROPIC": one φ in the file, or anisotropy not needed: lights are looked up at φ[0].
    Isotropic = 8,
    /// "ABTF_OBSERVER_FALLOFF": the view-dependent fall-off is applied.
    ObserverFalloff = 16,
    /// "ABTF_ADDITIONAL_LIGHTS": the scene has more than one light.
    AdditionalLights = 32,
    /// "ABTF_LAYER_REMAP": the plan loads a subset; bind its remap table (`ABTF_REMAP` in abtf.hlsl).
    LayerRemap = 64,
}

/// What `abtf_plan` decided.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AbtfPlanInfo {
    /// Stored slices the plan loads (slices of the compacted array). For a PCA file: every coefficient
    /// slice, always (each texel's value at any node needs all of them).
    pub layer_count: u32,
    /// Stored slices of the whole material (entries of the remap table).
    pub material_layer_count: u32,
    /// `AbtfKeyword` bits.
    pub keywords: u32,
    /// Grid nodes the scene's lookups can name (ABI version 1: reserved, 0). For a raw file these are
    /// the loaded slices (node i is slice i), so it equals `layer_count`.
    pub node_count: u32,
    /// Decoded bytes the plan uploads (all mips; for a PCA file with the basis texture).
    pub bytes: u64,
    /// Decoded bytes of the whole material (all mips).
    pub full_bytes: u64,
}

/// The safe scene from C's description.
///
/// # Safety
/// `scene.lights` is NULL or points at `scene.light_count` readable lights.
unsafe fn scene_from_c(scene: &AbtfScene) -> FfiResult<abtf_core::plan::Scene> {
    use abtf_core::plan::{Scene, SceneLight};
    if scene.light_count == 0 {
        return Err(Failure::invalid(
            "scene->light_count is 0: a scene needs a light",
        ));
    }
    let lights = non_null(scene.lights, "scene->lights")?;
    // SAFETY: light_count readable lights by contract.
    let lights = unsafe { std::slice::from_raw_parts(lights, scene.light_count as usize) };
    let mut out = Vec::with_capacity(lights.len());
    for (i, l) in lights.iter().enumerate() {
        let (t, p, c) = (l.theta_deg as f64, l.phi_deg as f64, l.cone_deg as f64);
        out.push(match l.kind {
            0 => SceneLight::Key {
                theta_deg: t,
                phi_deg: p,
                cone_deg: c,
            },
            1 => SceneLight::Orbit {
                theta_deg: t,
                cone_deg: c,
            },
            2 => SceneLight::Hemisphere,
            3 => SceneLight::World {
                direction: l.direction.map(f64::from),
                cone_deg: c,
            },
            k => {
                return Err(Failure::invalid(format!(
                    "lights[{i}].kind {k} is not an AbtfSceneLightKind (0 KEY, 1 ORBIT, 2 HEMISPHERE, 3 WORLD)"
                )))
            }
        });
    }
    let f = scene.surface_frame.map(f64::from);
    let frame = if f.iter().all(|&x| x == 0.0) {
        Scene::default().surface_frame
    } else {
        [[f[0], f[1], f[2]], [f[3], f[4], f[5]], [f[6], f[7], f[8]]]
    };
    Ok(Scene {
        lights: out,
        normal_cone_deg: scene.normal_cone_deg as f64,
        interpolation: interpolation(scene.interpolation)?,
        anisotropy: scene.anisotropy != 0,
        observer_falloff: scene.observer_falloff != 0,
        surface_frame: frame,
    })
}

/// Plans a scene's load: which grid nodes it can ever read — every node the lookup can name, at any
/// weight, for any direction its lights take (a provable superset, native/src/plan.rs) — the stored
/// slices those nodes need, and the shader keywords. For a raw file the slices are the nodes' layers;
/// for a PCA file every coefficient slice loads, always (plus the basis: `abtf_read_pca_basis`), and
/// the remap is the identity.
///
/// `*out_info` gets the counts, bytes and keyword bits (zeroed on failure). `layers` gets the stored
/// slices to load, ascending (slice i of the compacted array holds stored slice `layers[i]`); `remap`
/// gets, for every stored slice of the material, its place or −1. Either may be NULL with capacity 0 to ask the counts first;
/// a capacity below `out_info->layer_count` / `material_layer_count` is ABTF_STATUS_INVALID_ARGUMENT
/// (with `*out_info` still written). Read the subset with `abtf_read_layer` for each listed layer.
///
/// # Safety
/// Pointers follow the alignment rule (aligned for their C type; byte buffers need none).
/// `material` is NULL or live; `scene` is NULL or readable (its `lights` as documented there); `layers`
/// / `remap` are NULL or point at `layers_capacity` / `remap_capacity` writable entries; `out_info` is
/// NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn abtf_plan(
    material: *const AbtfMaterial,
    scene: *const AbtfScene,
    layers: *mut u32,
    layers_capacity: u32,
    remap: *mut i32,
    remap_capacity: u32,
    out_info: *mut AbtfPlanInfo,
) -> AbtfStatus {
    status_boundary("abtf_plan", || {
        let out = non_null(out_info, "out_info")?;
        // SAFETY: writable by contract.
        unsafe { out.write(AbtfPlanInfo::default()) };
        // SAFETY: live or NULL by contract.
        let m = unsafe { material_ref(material)? };
        // SAFETY: readable by contract.
        let scene = unsafe { non_null(scene, "scene")?.read_unaligned() };
        // SAFETY: forwarded contract.
        let scene = unsafe { scene_from_c(&scene)? };
        let plan = abtf_core::plan::LayerPlan::for_material(m, &scene)?;
        let info = AbtfPlanInfo {
            layer_count: plan.subset.len() as u32,
            material_layer_count: plan.subset.slice_count(),
            keywords: plan.keywords.0,
            node_count: plan.nodes.len() as u32,
            bytes: plan.bytes,
            full_bytes: plan.full_bytes,
        };
        // SAFETY: as above.
        unsafe { out.write(info) };
        for (name, ptr_null, cap, need) in [
            (
                "layers",
                layers.is_null(),
                layers_capacity,
                info.layer_count,
            ),
            (
                "remap",
                remap.is_null(),
                remap_capacity,
                info.material_layer_count,
            ),
        ] {
            if ptr_null && cap == 0 {
                continue;
            }
            if ptr_null {
                return Err(Failure::new(
                    AbtfStatus::NullArgument,
                    format!("{name} is NULL with capacity {cap}"),
                ));
            }
            if cap < need {
                return Err(Failure::invalid(format!(
                    "{name}_capacity is {cap}; the plan needs {need}"
                )));
            }
        }
        // SAFETY: non-NULL pointers hold at least `need` writable entries (checked above).
        unsafe {
            if !layers.is_null() {
                let l = plan.subset.layers();
                std::ptr::copy_nonoverlapping(l.as_ptr(), layers, l.len());
            }
            if !remap.is_null() {
                let r = plan.subset.remap();
                std::ptr::copy_nonoverlapping(r.as_ptr(), remap, r.len());
            }
        }
        Ok(())
    })
}

/// The shader keyword of one `AbtfKeyword` bit ("ABTF_CATMULL_ROM", ...) as a static NUL-terminated
/// string, or NULL when `keyword` is not exactly one known bit. Do not free it.
#[no_mangle]
pub extern "C" fn abtf_keyword_name(keyword: u32) -> *const c_char {
    boundary("abtf_keyword_name", std::ptr::null(), || {
        // The names come from the one keyword list (abtf_core::keyword), not spelled again here.
        if keyword.count_ones() != 1 {
            return std::ptr::null();
        }
        abtf_core::keyword::of_plan_bit(keyword).map_or(std::ptr::null(), |k| k.c_name.as_ptr())
    })
}
