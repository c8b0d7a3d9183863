//! Scene-driven loading (native/src/plan.rs, subset.rs): a plan holds every layer the lookup can read
//! for the scene's lights, a subset load shades bit for bit like the full load, the keywords follow the
//! scene, and the C ABI (`abtf_plan`, `abtf_lookup_wide`, mode 2 in `abtf_evaluate`) says the same.

#[path = "../../tests/common/mod.rs"]
mod common;

use abtf::ffi::*;
use abtf_core::plan::{region_contains, sample_region, Region};
use abtf_core::Interpolation::{self, Bilinear, CatmullRom, Nearest};
use abtf_core::{
    AngleGrid, Keywords, LayerPlan, LayerSubset, LinearImage, Material, Scene, SceneLight,
};
use abtf_core::{ObserverFalloff, TexelFormat};
use common::*;
use std::sync::Arc;

const MODES3: [Interpolation; 3] = [Nearest, Bilinear, CatmullRom];

/// The three scenes of issue 6 on the rig's grid.
fn scenes() -> Vec<(&'static str, Vec<SceneLight>)> {
    vec![
        (
            "key",
            vec![SceneLight::Key {
                theta_deg: 30.0,
                phi_deg: 45.0,
                cone_deg: 5.0,
            }],
        ),
        (
            "orbit",
            vec![SceneLight::Orbit {
                theta_deg: 40.0,
                cone_deg: 0.0,
            }],
        ),
        ("hemisphere", vec![SceneLight::Hemisphere]),
    ]
}

fn scene(lights: Vec<SceneLight>, mode: Interpolation) -> Scene {
    Scene {
        lights,
        interpolation: mode,
        ..Scene::default()
    }
}

/// Directions inside a region: its dense lattice, seeded random ones, and its boundary (the θ ends
/// and the φ arc's ends, exactly).
fn directions_in(region: &Region, rng: &mut Rng, random: usize) -> Vec<[f32; 3]> {
    let mut out: Vec<[f32; 3]> = sample_region(region)
        .into_iter()
        .map(|a| dir(a.theta_deg, a.phi_deg))
        .collect();
    let (t0, t1) = region.theta_deg;
    let (p0, len) = region.phi_arc.unwrap_or((0.0, 360.0));
    for _ in 0..random {
        out.push(dir(rng.range(t0, t1), p0 + rng.range(0.0, len)));
    }
    for k in 0..=64 {
        let f = k as f64 / 64.0;
        for t in [t0, t1] {
            out.push(dir(t, p0 + f * len));
        }
        for p in [p0, p0 + len] {
            out.push(dir(t0 + f * (t1 - t0), p));
        }
    }
    out
}

#[test]
fn on_the_rig_grid_a_fixed_key_light_needs_under_5_percent_and_the_hemisphere_everything() {
    let g = AngleGrid::uniform(20, 24).unwrap();
    let mut report = Vec::new();
    for (name, lights) in scenes() {
        for mode in MODES3 {
            let p = LayerPlan::compute(&g, &scene(lights.clone(), mode), 1000, true).unwrap();
            report.push(format!(
                "{name} {mode:?}: {} of {} layers ({:.1} %)",
                p.subset.len(),
                g.node_count(),
                100.0 * p.fraction()
            ));
            match name {
                "key" if mode != CatmullRom => assert!(p.fraction() <= 0.05, "{report:?}"),
                "key" => assert!(p.fraction() <= 0.10, "{report:?}"),
                "orbit" => assert!(p.fraction() <= 0.25, "{report:?}"),
                _ => assert_eq!(p.subset.len(), g.node_count() as usize),
            }
            assert_eq!(p.bytes, p.subset.len() as u64 * 1000);
            assert_eq!(p.full_bytes, 481 * 1000);
        }
    }
    eprintln!("{}", report.join("\n"));
}

#[test]
fn the_key_light_plan_is_the_bracketing_rings_times_the_bracketing_azimuths() {
    // 20 rings at 2.25 + 4.5 k, 24 azimuths every 15°. θ 25..35 → rings 24.75 .. 38.25 (k 5..8) for
    // bilinear; φ 45 ± asin(sin 5° / sin 30°) = 45 ± 10.04° → azimuths 30, 45, 60 (and 15, 75 for the
    // cubic's reach, rings 20.25 and 42.75 too).
    let g = AngleGrid::uniform(20, 24).unwrap();
    let lights = scenes()[0].1.clone();
    let p = LayerPlan::compute(&g, &scene(lights.clone(), Bilinear), 1, false).unwrap();
    let want: Vec<u32> = (5..=8)
        .flat_map(|t| [2, 3, 4].map(|j| g.node(t, j)))
        .collect();
    assert_eq!(p.subset.layers(), &want[..]);
    let p = LayerPlan::compute(&g, &scene(lights.clone(), CatmullRom), 1, false).unwrap();
    let want: Vec<u32> = (4..=9)
        .flat_map(|t| [1, 2, 3, 4, 5].map(|j| g.node(t, j)))
        .collect();
    assert_eq!(p.subset.layers(), &want[..]);
    let p = LayerPlan::compute(&g, &scene(lights, Nearest), 1, false).unwrap();
    // Nearest: rings whose midpoint cells meet [25, 35] (k 5..7; ring 38.25's cell starts at 36) and
    // azimuths whose cells meet [34.96, 55.04] (30, 45, 60).
    let want: Vec<u32> = (5..=7)
        .flat_map(|t| [2, 3, 4].map(|j| g.node(t, j)))
        .collect();
    assert_eq!(p.subset.layers(), &want[..]);
}

#[test]
fn every_layer_the_lookup_reads_inside_the_plan_is_in_the_plan() {
    let grids = [
        AngleGrid::uniform(20, 24).unwrap(),
        AngleGrid::new(
            vec![0.0, 7.5, 20.0, 41.0, 63.25, 80.0],
            vec![15.0, 40.0, 100.0, 200.0, 290.5],
        )
        .unwrap(),
        AngleGrid::new(vec![10.0, 35.0, 70.0], vec![42.0]).unwrap(),
        AngleGrid::new(vec![50.0], vec![0.0, 45.0, 120.0, 240.0]).unwrap(),
        AngleGrid::new(vec![0.0], vec![0.0, 120.0, 240.0]).unwrap(),
        AngleGrid::new(
            vec![15.0, 45.0, 90.0],
            vec![0.0, 60.0, 120.0, 180.0, 240.0, 300.0],
        )
        .unwrap(),
    ];
    let mut extra = scenes();
    extra.push((
        "pole key",
        vec![SceneLight::Key {
            theta_deg: 2.0,
            phi_deg: 300.0,
            cone_deg: 4.0,
        }],
    ));
    extra.push((
        "seam key + grazing orbit",
        vec![
            SceneLight::Key {
                theta_deg: 55.0,
                phi_deg: 359.0,
                cone_deg: 7.0,
            },
            SceneLight::Orbit {
                theta_deg: 86.0,
                cone_deg: 3.0,
            },
        ],
    ));
    extra.push((
        "world light, tilted surfaces",
        vec![SceneLight::World {
            direction: [0.5, -0.2, 0.8],
            cone_deg: 1.0,
        }],
    ));
    let mut rng = Rng::new(2026);
    for g in &grids {
        for (name, lights) in &extra {
            for mode in MODES3 {
                let mut s = scene(lights.clone(), mode);
                if name.starts_with("world") {
                    s.normal_cone_deg = 6.0;
                }
                let plan = LayerPlan::compute(g, &s, 1, false).unwrap();
                for region in &plan.regions {
                    for d in directions_in(region, &mut rng, 3000) {
                        let taps = g.lookup_any(d, mode).unwrap();
                        for l in taps.nodes_read() {
                            assert!(
                                plan.subset.slice_of(l).is_some(),
                                "{name} {mode:?} on θ {:?} φ {:?}: {d:?} reads layer {l}, not in {:?}",
                                g.theta_deg(),
                                g.phi_deg(),
                                plan.subset.layers()
                            );
                        }
                    }
                }
            }
        }
    }
}

/// A material on `grid` with 6 × 4 texels per layer, every texel different.
fn material(grid: &AngleGrid, format: TexelFormat) -> (tempfile::TempDir, Arc<Material>) {
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| {
            let mut img = LinearImage::filled(6, 4, [0.0; 4]);
            for (i, t) in img.texels.iter_mut().enumerate() {
                let f = |k: u32| ((l * 7 + i as u32 * 13 + k * 29) % 101) as f32 / 100.0;
                *t = [f(0), f(1), f(2), 1.0];
            }
            img
        })
        .collect();
    let falloff = ObserverFalloff {
        strength: 0.3,
        exponent: 1.5,
    };
    let (dir, m) = write_and_open(grid, &layers, format, falloff);
    (dir, Arc::new(m))
}

#[test]
fn a_subset_load_shades_bit_for_bit_like_the_full_load_for_every_direction_of_the_plan() {
    let g = AngleGrid::uniform(20, 24).unwrap();
    let mut rng = Rng::new(7);
    for format in [TexelFormat::Rgba8Srgb, TexelFormat::Rgba16Float] {
        let (_dir, m) = material(&g, format);
        for (name, lights) in scenes() {
            for mode in MODES3 {
                let plan = LayerPlan::for_material(&m, &scene(lights.clone(), mode)).unwrap();
                let compact = abtf_core::CompactLayers::load(&m, &plan.subset).unwrap();
                assert_eq!(compact.subset().len(), plan.subset.len());
                let mut compared = 0;
                for region in &plan.regions {
                    // The hemisphere's lattice alone is 9409 directions; fewer random ones suffice.
                    for d in directions_in(region, &mut rng, 1500) {
                        let (u, v) = (rng.range(-1.0, 2.0) as f32, rng.range(-1.0, 2.0) as f32);
                        let view = [rng.range(-0.5, 0.5) as f32, 0.1, 1.0];
                        let full = m.evaluate(u, v, d, view, mode).unwrap();
                        let sub = compact.evaluate(u, v, d, view, mode).unwrap();
                        assert_eq!(
                            full.map(f32::to_bits),
                            sub.map(f32::to_bits),
                            "{format:?} {name} {mode:?} {d:?} uv ({u}, {v}): {full:?} vs {sub:?}"
                        );
                        compared += 1;
                    }
                }
                assert!(compared > 9000, "{compared}");
            }
        }
    }
}

#[test]
fn a_compacted_read_puts_layer_i_of_the_list_at_slice_i_for_every_mip() {
    let g = AngleGrid::uniform(4, 6).unwrap();
    let layers: Vec<_> = (0..g.measured_node_count())
        .map(|l| LinearImage::filled(8, 4, [l as f32 / 30.0, 0.5, 0.25, 1.0]))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mips.abtf");
    let opts = abtf_core::WriteOptions {
        mips: true,
        compression: abtf_core::Compression::Zstd,
        ..abtf_core::WriteOptions::default()
    };
    abtf_core::write_material(&path, g.clone(), &layers, opts).unwrap();
    let m = Material::open(&path).unwrap();
    let subset = LayerSubset::new(m.slice_count(), [24, 3, 17]).unwrap();
    assert_eq!(subset.layers(), &[3, 17, 24]);
    for mip in 0..m.mip_count() {
        let got = subset.read_compacted(&m, mip).unwrap();
        let per = m.layer_len(mip).unwrap();
        assert_eq!(got.len(), 3 * per);
        for (i, &l) in subset.layers().iter().enumerate() {
            assert_eq!(
                &got[i * per..(i + 1) * per],
                &m.read_layer_vec(l, mip).unwrap()[..]
            );
        }
    }
    assert!(LayerSubset::new(9, [1])
        .unwrap()
        .read_compacted(&m, 0)
        .is_err());
}

#[test]
fn a_light_outside_the_subset_is_an_error_never_a_wrong_colour() {
    let g = AngleGrid::uniform(20, 24).unwrap();
    let (_dir, m) = material(&g, TexelFormat::Rgba8Unorm);
    let plan = LayerPlan::for_material(&m, &scene(scenes()[0].1.clone(), Bilinear)).unwrap();
    let compact = abtf_core::CompactLayers::load(&m, &plan.subset).unwrap();
    let e = compact
        .evaluate(0.5, 0.5, dir(70.0, 200.0), [0.0, 0.0, 1.0], Bilinear)
        .unwrap_err();
    assert!(e.to_string().contains("not loaded"), "{e}");
    // The remap table: −1 outside, slices in order inside.
    let r = plan.subset.remap();
    assert_eq!(r.len(), 481);
    assert_eq!(r.iter().filter(|&&s| s >= 0).count(), plan.subset.len());
    for (i, &l) in plan.subset.layers().iter().enumerate() {
        assert_eq!(r[l as usize], i as i32);
    }
    // A subset of another material is refused.
    let other = LayerSubset::new(10, [1, 2]).unwrap();
    assert!(abtf_core::CompactLayers::load(&m, &other).is_err());
    assert!(LayerSubset::new(10, [10]).is_err());
}

#[test]
fn keywords_follow_the_scene_and_the_file() {
    let g = AngleGrid::uniform(20, 24).unwrap();
    let one_phi = AngleGrid::new(vec![10.0, 40.0, 70.0], vec![0.0]).unwrap();
    let key = scenes()[0].1.clone();
    let k = |g: &AngleGrid, s: &Scene, falloff: bool| {
        LayerPlan::compute(g, s, 1, falloff).unwrap().keywords
    };
    let s = scene(key.clone(), Bilinear);
    assert_eq!(
        k(&g, &s, true).names(),
        ["ABTF_BILINEAR", "ABTF_OBSERVER_FALLOFF", "ABTF_LAYER_REMAP"]
    );
    assert_eq!(
        k(&g, &s, false).names(),
        ["ABTF_BILINEAR", "ABTF_LAYER_REMAP"]
    );
    let s = scene(vec![SceneLight::Hemisphere], CatmullRom);
    assert_eq!(
        k(&one_phi, &s, false).names(),
        ["ABTF_CATMULL_ROM", "ABTF_ISOTROPIC"]
    );
    let mut s = scene(
        vec![
            key[0],
            SceneLight::Orbit {
                theta_deg: 60.0,
                cone_deg: 0.0,
            },
        ],
        Nearest,
    );
    s.anisotropy = false;
    s.observer_falloff = false;
    let plan = LayerPlan::compute(&g, &s, 1, true).unwrap();
    assert_eq!(
        plan.keywords.names(),
        [
            "ABTF_NEAREST",
            "ABTF_ISOTROPIC",
            "ABTF_ADDITIONAL_LIGHTS",
            "ABTF_LAYER_REMAP"
        ]
    );
    // Isotropic: only azimuth 0 is read (lights are looked up at φ[0]).
    assert!(plan
        .subset
        .layers()
        .iter()
        .all(|&l| l == 480 || l % 24 == 0));
    assert!(plan.keywords.contains(Keywords::ISOTROPIC));
}

#[test]
fn cones_that_hold_the_normal_reach_every_azimuth_and_lights_below_the_horizon_nothing() {
    let s = Scene::default();
    let r = s
        .region(&SceneLight::Key {
            theta_deg: 3.0,
            phi_deg: 10.0,
            cone_deg: 5.0,
        })
        .unwrap()
        .unwrap();
    assert_eq!(r.phi_arc, None);
    assert_eq!(r.theta_deg, (0.0, 8.0));
    let r = s
        .region(&SceneLight::Key {
            theta_deg: 30.0,
            phi_deg: 355.0,
            cone_deg: 5.0,
        })
        .unwrap()
        .unwrap();
    let (start, len) = r.phi_arc.unwrap();
    let half = (5f64.to_radians().sin() / 30f64.to_radians().sin())
        .asin()
        .to_degrees();
    assert!((start - (355.0 - half)).abs() < 1e-9 && (len - 2.0 * half).abs() < 1e-9);
    assert!(region_contains(&r, dir(30.0, 2.0)));
    assert!(!region_contains(&r, dir(30.0, 10.0)));
    // A world light from below the surface, with a cone that never rises above it.
    let world = SceneLight::World {
        direction: [0.0, 0.3, -1.0],
        cone_deg: 2.0,
    };
    assert_eq!(s.region(&world).unwrap(), None);
    let g = AngleGrid::uniform(4, 4).unwrap();
    let p = LayerPlan::compute(&g, &scene(vec![world], Bilinear), 1, false).unwrap();
    assert!(p.subset.is_empty());
}

#[test]
fn scene_specs_parse_and_bad_ones_say_what_is_wrong() {
    let l = Scene::parse_lights("key:theta=30,phi=45,cone=5; orbit:theta=40 ;hemisphere").unwrap();
    assert_eq!(
        l,
        vec![
            SceneLight::Key {
                theta_deg: 30.0,
                phi_deg: 45.0,
                cone_deg: 5.0
            },
            SceneLight::Orbit {
                theta_deg: 40.0,
                cone_deg: 0.0
            },
            SceneLight::Hemisphere
        ]
    );
    for (bad, says) in [
        ("spot:theta=3", "unknown light"),
        ("key:theta=30", "needs phi="),
        ("key:theta=30,phi=x", "not a number"),
        ("orbit:theta=40,phi=3", "not a parameter"),
        ("orbit:theta", "not key=value"),
        ("", "no lights"),
    ] {
        let e = Scene::parse_lights(bad).unwrap_err().to_string();
        assert!(e.contains(says), "{bad}: {e}");
    }
    let g = AngleGrid::uniform(4, 4).unwrap();
    let s = scene(Scene::parse_lights("key:theta=95,phi=0").unwrap(), Bilinear);
    let e = LayerPlan::compute(&g, &s, 1, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("[0, 90]"), "{e}");
}

// ---------------------------------------------------------------------------------------------------
// The C ABI

fn open_c(path: &std::path::Path) -> *mut AbtfMaterial {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let mut m = std::ptr::null_mut();
    assert_eq!(unsafe { abtf_open(c.as_ptr(), &mut m) }, AbtfStatus::Ok);
    m
}

#[test]
fn abtf_plan_reports_counts_fills_caller_buffers_and_checks_them() {
    let g = AngleGrid::uniform(20, 24).unwrap();
    let (dir, m) = material(&g, TexelFormat::Rgba8Srgb);
    let path = dir.path().join("m.abtf");
    let cm = open_c(&path);
    let lights = [AbtfSceneLight {
        kind: AbtfSceneLightKind::Key as u32,
        theta_deg: 30.0,
        phi_deg: 45.0,
        cone_deg: 5.0,
        direction: [0.0; 3],
    }];
    let sc = AbtfScene {
        lights: lights.as_ptr(),
        light_count: 1,
        interpolation: AbtfInterpolation::Bilinear as u32,
        anisotropy: 1,
        observer_falloff: 1,
        normal_cone_deg: 0.0,
        surface_frame: [0.0; 9],
    };
    let rust = LayerPlan::for_material(&m, &scene(scenes()[0].1.clone(), Bilinear)).unwrap();
    unsafe {
        let mut info = AbtfPlanInfo::default();
        let st = abtf_plan(
            cm,
            &sc,
            std::ptr::null_mut(),
            0,
            std::ptr::null_mut(),
            0,
            &mut info,
        );
        assert_eq!(st, AbtfStatus::Ok);
        assert_eq!(info.layer_count as usize, rust.subset.len());
        assert_eq!(info.material_layer_count, 481);
        assert_eq!(info.keywords, rust.keywords.0);
        assert_eq!((info.bytes, info.full_bytes), (rust.bytes, rust.full_bytes));
        let mut layers = vec![0u32; info.layer_count as usize];
        let mut remap = vec![0i32; 481];
        let st = abtf_plan(
            cm,
            &sc,
            layers.as_mut_ptr(),
            layers.len() as u32,
            remap.as_mut_ptr(),
            481,
            &mut info,
        );
        assert_eq!(st, AbtfStatus::Ok);
        assert_eq!(layers, rust.subset.layers());
        assert_eq!(remap, rust.subset.remap());
        // Too small a buffer: INVALID_ARGUMENT, info still written.
        let st = abtf_plan(
            cm,
            &sc,
            layers.as_mut_ptr(),
            1,
            std::ptr::null_mut(),
            0,
            &mut info,
        );
        assert_eq!(st, AbtfStatus::InvalidArgument);
        assert_eq!(info.layer_count as usize, rust.subset.len());
        // NULL arguments and bad kinds.
        assert_eq!(
            abtf_plan(
                cm,
                std::ptr::null(),
                std::ptr::null_mut(),
                0,
                std::ptr::null_mut(),
                0,
                &mut info
            ),
            AbtfStatus::NullArgument
        );
        assert_eq!(info, AbtfPlanInfo::default());
        let bad_lights = [AbtfSceneLight {
            kind: 9,
            ..lights[0]
        }];
        let bad = AbtfScene {
            lights: bad_lights.as_ptr(),
            ..sc
        };
        let st = abtf_plan(
            cm,
            &bad,
            std::ptr::null_mut(),
            0,
            std::ptr::null_mut(),
            0,
            &mut info,
        );
        assert_eq!(st, AbtfStatus::InvalidArgument);
        let none = AbtfScene {
            light_count: 0,
            ..sc
        };
        let st = abtf_plan(
            cm,
            &none,
            std::ptr::null_mut(),
            0,
            std::ptr::null_mut(),
            0,
            &mut info,
        );
        assert_eq!(st, AbtfStatus::InvalidArgument);
        // Keyword names.
        let name = |k: AbtfKeyword| {
            std::ffi::CStr::from_ptr(abtf_keyword_name(k as u32))
                .to_str()
                .unwrap()
        };
        assert_eq!(name(AbtfKeyword::CatmullRom), "ABTF_CATMULL_ROM");
        assert_eq!(name(AbtfKeyword::LayerRemap), "ABTF_LAYER_REMAP");
        for (bit, n) in Keywords::ALL {
            assert_eq!(
                std::ffi::CStr::from_ptr(abtf_keyword_name(bit))
                    .to_str()
                    .unwrap(),
                n
            );
        }
        assert!(abtf_keyword_name(3).is_null());
        assert!(abtf_keyword_name(1 << 20).is_null());
        abtf_close(cm);
    }
}

#[test]
fn the_c_abi_gives_catmull_rom_through_lookup_wide_and_evaluate_and_refuses_it_in_lookup() {
    let g = AngleGrid::new(vec![10.0, 30.0, 50.0, 70.0], vec![0.0, 90.0, 180.0, 270.0]).unwrap();
    let (dir, m) = material(&g, TexelFormat::Rgba16Float);
    let cm = open_c(&dir.path().join("m.abtf"));
    let light = common::dir(40.0, 100.0);
    let view = [0.1f32, 0.2, 1.0];
    unsafe {
        let mut w = AbtfLookupWide::default();
        let st = abtf_lookup_wide(cm, light.as_ptr(), 2, &mut w);
        assert_eq!(st, AbtfStatus::Ok);
        assert_eq!(
            w,
            AbtfLookupWide::from(m.grid().lookup_wide(light).unwrap())
        );
        assert_eq!((w.rows, w.cols), (4, 4));
        assert_eq!(
            abtf_lookup_wide(cm, light.as_ptr(), 1, &mut w),
            AbtfStatus::InvalidArgument
        );
        assert_eq!(w, AbtfLookupWide::default());
        let zero = [0.0f32; 3];
        assert_eq!(
            abtf_lookup_wide(cm, zero.as_ptr(), 2, &mut w),
            AbtfStatus::InvalidArgument
        );
        assert_eq!(
            abtf_lookup_wide(cm, light.as_ptr(), 2, std::ptr::null_mut()),
            AbtfStatus::NullArgument
        );
        let mut l4 = AbtfLookup::default();
        assert_eq!(
            abtf_lookup(cm, light.as_ptr(), 2, &mut l4),
            AbtfStatus::InvalidArgument
        );
        let mut rgb = [0.0f32; 3];
        let st = abtf_evaluate(
            cm,
            0.3,
            0.6,
            light.as_ptr(),
            view.as_ptr(),
            2,
            rgb.as_mut_ptr(),
        );
        assert_eq!(st, AbtfStatus::Ok);
        assert_eq!(rgb, m.evaluate(0.3, 0.6, light, view, CatmullRom).unwrap());
        abtf_close(cm);
    }
}
