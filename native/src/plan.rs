//! Scene-driven loading: from what a scene calls for — the light directions it uses, how they move,
//! how far its surfaces tilt, the interpolation, anisotropy, the view — to the layers it can ever
//! read (a [`LayerPlan`]: a [`LayerSubset`] to upload) and the shader keywords it needs ([`Keywords`]).
//!
//! # Why the plan is a superset
//! Every mode's taps at (θ, φ) are (θ nodes used at θ) × (azimuths used at φ), plus the pole layer when
//! the pole node is used. Each θ node n has a *support*: the θ where the mode uses it (bilinear: from
//! node n − 1 to node n + 1; Catmull-Rom: from n − 2 to n + 2; nearest: between the midpoints to its
//! neighbours; the last ring also up to 90°). Each azimuth j has a circular support the same way (the
//! seam wraps). A light region is reduced to its θ interval and its φ arc (both closed, conservative
//! and padded by [`ANGLE_PAD_DEG`] for f32 rounding of directions), and a node or azimuth is kept when
//! its support meets them. So the plan holds every layer the lookup can name for any direction of the
//! region — at any weight, zero included — and the result of a subset load equals the full load's bit
//! for bit ([`crate::CompactLayers`]). [`LayerPlan::compute`] also samples each region densely and
//! adds what the lookup names there (a check on the analysis, never expected to add anything).
//!
//! # Regions (tangent space: θ from the normal, φ counter-clockwise from +u, degrees)
//! - [`SceneLight::Key`]: within `cone_deg` of (θ, φ): θ ∈ [θ − cone, θ + cone]; φ within
//!   asin(sin cone / sin θ) of φ, or every φ when the cone holds the normal.
//! - [`SceneLight::Orbit`]: θ within `cone_deg` of θ, every φ (a light circling at fixed elevation).
//! - [`SceneLight::Hemisphere`]: every direction above the surface.
//! - [`SceneLight::World`]: a world-space direction taken into tangent space by the scene's nominal
//!   frame, then as Key.
//!
//! [`Scene::normal_cone_deg`] widens every cone: a surface turned by at most that angle from its
//! nominal frame (a rotation of its tangent frame by ≤ α) turns every tangent-space light by ≤ α.
//!
//! # Keywords
//! One interpolation keyword, then: `ABTF_ISOTROPIC` when the file has one φ or the scene does not
//! need anisotropy (the shader then looks up every light at φ = φ\[0\], and the plan loads that
//! azimuth only); `ABTF_OBSERVER_FALLOFF` when the scene wants the fall-off and the file's strength is
//! not 0; `ABTF_ADDITIONAL_LIGHTS` when the scene has more than one light; `ABTF_LAYER_REMAP` when the
//! plan loads fewer layers than the file (bind the remap table, `ABTF_REMAP` in shaders/abtf.hlsl).

use crate::error::{Error, Result};
use crate::grid::AngleGrid;
use crate::keyword;
use crate::lookup::{direction_angles, Angles, Interpolation};
use crate::material::Material;
use crate::subset::LayerSubset;

/// How far (degrees) every θ interval and φ arc is widened: far above the ≈ 1.2e-5° that rounding a
/// direction to f32 moves its angles (see native/tests/lookup_rules.rs), far below any grid spacing.
pub const ANGLE_PAD_DEG: f64 = 1e-3;

/// One light of a scene, or a family of positions it takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SceneLight {
    /// A light fixed in tangent space at (θ, φ) degrees, anywhere within `cone_deg` of it.
    Key {
        theta_deg: f64,
        phi_deg: f64,
        cone_deg: f64,
    },
    /// A light at elevation θ (within `cone_deg`) turning freely around the normal.
    Orbit { theta_deg: f64, cone_deg: f64 },
    /// A light anywhere above the surface.
    Hemisphere,
    /// A world-space direction toward the light (any non-zero length), within `cone_deg`; the scene's
    /// `surface_frame` takes it into tangent space.
    World { direction: [f64; 3], cone_deg: f64 },
}

/// What a scene calls for.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub lights: Vec<SceneLight>,
    /// How far (degrees) the surfaces' orientations stray from their nominal frame; widens every cone.
    pub normal_cone_deg: f64,
    pub interpolation: Interpolation,
    /// Whether the scene needs the material's φ dependence (false: every light is looked up at φ\[0\]).
    pub anisotropy: bool,
    /// Whether views leave the normal and the observer fall-off is wanted.
    pub observer_falloff: bool,
    /// The nominal surface frame in world space: rows tangent (u), bitangent (v), normal.
    pub surface_frame: [[f64; 3]; 3],
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            lights: Vec::new(),
            normal_cone_deg: 0.0,
            interpolation: Interpolation::Bilinear,
            anisotropy: true,
            observer_falloff: true,
            surface_frame: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        }
    }
}

/// Shader keywords (`shader_feature_local` in Unity), as bits; names and bits come from
/// [`crate::keyword`]. Values match `AbtfKeyword` in the C ABI.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Keywords(pub u32);

impl Keywords {
    pub const NEAREST: u32 = keyword::NEAREST.plan_bit;
    pub const BILINEAR: u32 = keyword::BILINEAR.plan_bit;
    pub const CATMULL_ROM: u32 = keyword::CATMULL_ROM.plan_bit;
    pub const ISOTROPIC: u32 = keyword::ISOTROPIC.plan_bit;
    pub const OBSERVER_FALLOFF: u32 = keyword::OBSERVER_FALLOFF.plan_bit;
    pub const ADDITIONAL_LIGHTS: u32 = keyword::ADDITIONAL_LIGHTS.plan_bit;
    pub const LAYER_REMAP: u32 = keyword::LAYER_REMAP.plan_bit;

    /// Every plan keyword: (bit, name as the shader spells it), from [`crate::keyword::ALL`].
    pub const ALL: [(u32, &'static str); 7] = {
        let mut out = [(0, ""); 7];
        let mut i = 0;
        while i < 7 {
            out[i] = (keyword::ALL[i].plan_bit, keyword::ALL[i].name);
            i += 1;
        }
        out
    };

    pub fn contains(self, bit: u32) -> bool {
        self.0 & bit == bit
    }

    /// The names of the set keywords, in bit order.
    pub fn names(self) -> Vec<&'static str> {
        Self::ALL
            .iter()
            .filter(|(b, _)| self.contains(*b))
            .map(|&(_, n)| n)
            .collect()
    }

    /// The keyword of an interpolation mode.
    pub fn of_interpolation(mode: Interpolation) -> u32 {
        match mode {
            Interpolation::Nearest => Self::NEAREST,
            Interpolation::Bilinear => Self::BILINEAR,
            Interpolation::CatmullRom => Self::CATMULL_ROM,
        }
    }
}

/// A light region as angles: a closed θ interval and a closed φ arc (`None`: every φ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    pub theta_deg: (f64, f64),
    /// (start, length) in degrees, counter-clockwise; `None` when every φ is reached.
    pub phi_arc: Option<(f64, f64)>,
}

/// What a scene loads from one material.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerPlan {
    /// The grid nodes the scene's lookups can name (at any weight), ascending.
    pub nodes: Vec<u32>,
    /// The stored slices to load and their remap. Raw: the nodes' own layers (slice i of the file is
    /// node i). PCA: every coefficient slice, always — each texel's value at any node is reconstructed
    /// from all of them — so no remap is needed.
    pub subset: LayerSubset,
    /// Bytes of the PCA basis texture that must be loaded with the slices (0 for a raw file).
    pub basis_bytes: u64,
    pub keywords: Keywords,
    /// The regions the lights cover (before padding), one per light that reaches above the horizon.
    pub regions: Vec<Region>,
    /// Decoded bytes the plan uploads (all mips) and the whole material's.
    pub bytes: u64,
    pub full_bytes: u64,
}

impl LayerPlan {
    /// The plan of `scene` for `material`.
    pub fn for_material(material: &Material, scene: &Scene) -> Result<Self> {
        let mut per_slice = 0u64;
        for mip in 0..material.mip_count() {
            per_slice += material.entry(0, mip)?.decoded_len;
        }
        let falloff = material.metadata().observer_falloff.strength > 0.0;
        let plan = LayerPlan::compute(material.grid(), scene, per_slice, falloff)?;
        match material.pca() {
            None => Ok(plan),
            Some(p) => plan.for_pca(p.slice_count(), per_slice, p.texture().len() as u64),
        }
    }

    /// This node plan for a PCA file of `slice_count` coefficient slices of `slice_bytes` each (all
    /// mips) and a basis of `basis_bytes`: every slice and the basis load, whatever the nodes.
    fn for_pca(self, slice_count: u32, slice_bytes: u64, basis_bytes: u64) -> Result<Self> {
        let all = slice_count as u64 * slice_bytes + basis_bytes;
        Ok(LayerPlan {
            subset: LayerSubset::all(slice_count)?,
            keywords: Keywords(self.keywords.0 & !Keywords::LAYER_REMAP),
            basis_bytes,
            bytes: all,
            full_bytes: all,
            ..self
        })
    }

    /// The plan of `scene` for a grid whose layers are `layer_bytes` each (all mips); `file_falloff`
    /// says whether the file's fall-off strength is non-zero.
    pub fn compute(
        grid: &AngleGrid,
        scene: &Scene,
        layer_bytes: u64,
        file_falloff: bool,
    ) -> Result<Self> {
        scene.validate()?;
        let isotropic = !scene.anisotropy || grid.phi_count() == 1;
        let mut keep = vec![false; grid.node_count() as usize];
        let mut regions = Vec::new();
        for light in &scene.lights {
            let Some(region) = scene.region(light)? else {
                continue;
            };
            regions.push(region);
            let region = if isotropic {
                Region {
                    phi_arc: Some((grid.phi_deg()[0] as f64, 0.0)),
                    ..region
                }
            } else {
                region
            };
            for l in analytic_layers(grid, &region, scene.interpolation) {
                keep[l as usize] = true;
            }
            for a in sample_region(&region) {
                for l in grid.lookup_any_angles(a, scene.interpolation).nodes_read() {
                    keep[l as usize] = true;
                }
            }
        }
        let subset = LayerSubset::new(
            grid.node_count(),
            (0..grid.node_count()).filter(|&l| keep[l as usize]),
        )?;
        let mut k = Keywords::of_interpolation(scene.interpolation);
        if isotropic {
            k |= Keywords::ISOTROPIC;
        }
        if scene.observer_falloff && file_falloff {
            k |= Keywords::OBSERVER_FALLOFF;
        }
        if scene.lights.len() > 1 {
            k |= Keywords::ADDITIONAL_LIGHTS;
        }
        if subset.len() < grid.node_count() as usize {
            k |= Keywords::LAYER_REMAP;
        }
        Ok(LayerPlan {
            nodes: subset.layers().to_vec(),
            basis_bytes: 0,
            bytes: subset.len() as u64 * layer_bytes,
            full_bytes: grid.node_count() as u64 * layer_bytes,
            subset,
            keywords: Keywords(k),
            regions,
        })
    }

    /// Fraction of the layers (= of the bytes) the plan uploads.
    pub fn fraction(&self) -> f64 {
        self.subset.len() as f64 / self.subset.slice_count().max(1) as f64
    }
}

impl Scene {
    /// Checks angles and cones: finite, θ in [0, 90], cones in [0, 180], a non-zero world direction.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(Error::invalid(what));
        if !(self.normal_cone_deg.is_finite() && (0.0..=180.0).contains(&self.normal_cone_deg)) {
            return bad(format!(
                "the normal cone {}° must be in [0, 180]",
                self.normal_cone_deg
            ));
        }
        if self.surface_frame.iter().flatten().any(|c| !c.is_finite()) {
            return bad("the surface frame has a NaN or infinite entry".into());
        }
        for (i, l) in self.lights.iter().enumerate() {
            let (theta, cone) = match *l {
                SceneLight::Key {
                    theta_deg,
                    phi_deg,
                    cone_deg,
                } => {
                    if !phi_deg.is_finite() {
                        return bad(format!("light {i}: φ {phi_deg}° is not finite"));
                    }
                    (theta_deg, cone_deg)
                }
                SceneLight::Orbit {
                    theta_deg,
                    cone_deg,
                } => (theta_deg, cone_deg),
                SceneLight::Hemisphere => (0.0, 0.0),
                SceneLight::World {
                    direction,
                    cone_deg,
                } => {
                    let ok = direction.iter().all(|c| c.is_finite())
                        && direction.iter().any(|&c| c != 0.0);
                    if !ok {
                        return bad(format!(
                            "light {i}: the world direction {direction:?} must be finite and non-zero"
                        ));
                    }
                    (0.0, cone_deg)
                }
            };
            if !(theta.is_finite() && (0.0..=90.0).contains(&theta)) {
                return bad(format!("light {i}: θ {theta}° must be in [0, 90]"));
            }
            if !(cone.is_finite() && (0.0..=180.0).contains(&cone)) {
                return bad(format!("light {i}: the cone {cone}° must be in [0, 180]"));
            }
        }
        Ok(())
    }

    /// The angles one light can take (tangent space), or `None` when it never rises above the
    /// horizon.
    pub fn region(&self, light: &SceneLight) -> Result<Option<Region>> {
        let n = self.normal_cone_deg;
        let (theta_c, phi_c, cone) = match *light {
            SceneLight::Hemisphere => {
                return Ok(Some(Region {
                    theta_deg: (0.0, 90.0),
                    phi_arc: None,
                }))
            }
            SceneLight::Orbit {
                theta_deg,
                cone_deg,
            } => {
                let c = cone_deg + n;
                let lo = theta_deg - c;
                return Ok((lo <= 90.0).then_some(Region {
                    theta_deg: (lo.max(0.0), (theta_deg + c).min(90.0)),
                    phi_arc: None,
                }));
            }
            SceneLight::Key {
                theta_deg,
                phi_deg,
                cone_deg,
            } => (theta_deg, phi_deg, cone_deg + n),
            SceneLight::World {
                direction,
                cone_deg,
            } => {
                let f = &self.surface_frame;
                let d =
                    |row: &[f64; 3]| row.iter().zip(&direction).map(|(a, b)| a * b).sum::<f64>();
                let ts = [d(&f[0]), d(&f[1]), d(&f[2])];
                let m = ts.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                if m == 0.0 {
                    return Err(Error::invalid(
                        "a world light is perpendicular to every axis of the surface frame",
                    ));
                }
                let s = ts.map(|c| c / m);
                let theta = s[0].hypot(s[1]).atan2(s[2]).to_degrees();
                let phi = s[1].atan2(s[0]).to_degrees().rem_euclid(360.0);
                (theta, phi, cone_deg + n)
            }
        };
        Ok(cone_region(theta_c, phi_c, cone))
    }

    /// Parses a scene spec: lights separated by `;`, each `key:theta=30,phi=45[,cone=5]`,
    /// `orbit:theta=40[,cone=2]`, `hemisphere`, or `world:x=0.3,y=0,z=1[,cone=5]` (angles in degrees).
    /// The other fields keep their defaults.
    pub fn parse_lights(spec: &str) -> Result<Vec<SceneLight>> {
        let mut lights = Vec::new();
        for part in spec.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let (kind, args) = part.split_once(':').unwrap_or((part, ""));
            let mut vals = std::collections::BTreeMap::new();
            for kv in args.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                let (k, v) = kv.split_once('=').ok_or_else(|| {
                    Error::invalid(format!("`{kv}` in `{part}` is not key=value"))
                })?;
                let v: f64 = v
                    .trim()
                    .parse()
                    .map_err(|_| Error::invalid(format!("`{v}` in `{part}` is not a number")))?;
                vals.insert(k.trim().to_owned(), v);
            }
            let known: &[&str] = match kind.trim() {
                "key" => &["theta", "phi", "cone"],
                "orbit" => &["theta", "cone"],
                "hemisphere" => &[],
                "world" => &["x", "y", "z", "cone"],
                other => {
                    return Err(Error::invalid(format!(
                        "unknown light `{other}`: use key:theta=..,phi=..[,cone=..], \
                         orbit:theta=..[,cone=..], hemisphere or world:x=..,y=..,z=..[,cone=..]"
                    )))
                }
            };
            if let Some(k) = vals.keys().find(|k| !known.contains(&k.as_str())) {
                return Err(Error::invalid(format!(
                    "`{k}` is not a parameter of `{kind}` (it takes {known:?})"
                )));
            }
            let need = |k: &str| {
                vals.get(k)
                    .copied()
                    .ok_or_else(|| Error::invalid(format!("`{part}` needs {k}=")))
            };
            let cone = vals.get("cone").copied().unwrap_or(0.0);
            lights.push(match kind.trim() {
                "key" => SceneLight::Key {
                    theta_deg: need("theta")?,
                    phi_deg: need("phi")?,
                    cone_deg: cone,
                },
                "orbit" => SceneLight::Orbit {
                    theta_deg: need("theta")?,
                    cone_deg: cone,
                },
                "hemisphere" => SceneLight::Hemisphere,
                _ => SceneLight::World {
                    direction: [need("x")?, need("y")?, need("z")?],
                    cone_deg: cone,
                },
            });
        }
        if lights.is_empty() {
            return Err(Error::invalid("the scene has no lights"));
        }
        Ok(lights)
    }
}

/// The region of a cone of half-angle `cone` around (θc, φc): θ ∈ [θc − cone, θc + cone] ∩ [0, 90]
/// (angular distance bounds the θ difference); φ within asin(sin cone / sin θc) of φc when the cone
/// leaves the normal out (the widest azimuth a spherical cap spans), else every φ.
fn cone_region(theta_c: f64, phi_c: f64, cone: f64) -> Option<Region> {
    let lo = theta_c - cone;
    if lo > 90.0 {
        return None;
    }
    let theta = (lo.max(0.0), (theta_c + cone).min(90.0));
    let (sc, st) = (cone.to_radians().sin(), theta_c.to_radians().sin());
    let phi_arc = if lo <= 0.0 || cone >= 90.0 || sc >= st {
        None
    } else {
        let half = (sc / st).asin().to_degrees();
        Some(((phi_c - half).rem_euclid(360.0), 2.0 * half))
    };
    Some(Region {
        theta_deg: theta,
        phi_arc,
    })
}

/// The layers the analysis in the module docs keeps for `region`.
fn analytic_layers(grid: &AngleGrid, region: &Region, mode: Interpolation) -> Vec<u32> {
    let theta = grid.theta_deg();
    let first = if theta[0] == 0.0 { 1 } else { 0 };
    // Node 0 is the pole (θ 0); node n ≥ 1 is ring first + n − 1.
    let mut nodes = vec![0.0f64];
    nodes.extend(theta[first..].iter().map(|&t| t as f64));
    let (a, b) = (
        region.theta_deg.0 - ANGLE_PAD_DEG,
        region.theta_deg.1 + ANGLE_PAD_DEG,
    );
    let count = nodes.len();
    let at = |i: i64| nodes[i.clamp(0, count as i64 - 1) as usize];
    let reach = match mode {
        Interpolation::Nearest => 1,
        Interpolation::Bilinear => 1,
        Interpolation::CatmullRom => 2,
    };
    let mut kept_nodes = Vec::new();
    for n in 0..count {
        let i = n as i64;
        let (lo, mut hi) = if mode == Interpolation::Nearest {
            let lo = if n == 0 {
                0.0
            } else {
                0.5 * (at(i - 1) + at(i))
            };
            let hi = if n + 1 == count {
                90.0
            } else {
                0.5 * (at(i) + at(i + 1))
            };
            (lo, hi)
        } else {
            (at(i - reach), at(i + reach))
        };
        if n + 1 == count {
            hi = 90.0; // the last node also serves the grazing fade (or a pole-only file's fade)
        }
        if lo <= b && a <= hi {
            kept_nodes.push(n);
        }
    }
    let azimuths = kept_azimuths(grid, region.phi_arc, mode);
    let mut out = Vec::new();
    for n in kept_nodes {
        if n == 0 {
            out.push(grid.pole_node());
        } else {
            let ring = (first + n - 1) as u32;
            out.extend(azimuths.iter().map(|&j| grid.node(ring, j)));
        }
    }
    out
}

/// The azimuths whose support meets `arc` (padded).
fn kept_azimuths(grid: &AngleGrid, arc: Option<(f64, f64)>, mode: Interpolation) -> Vec<u32> {
    let p = grid.phi_deg();
    let n = p.len() as i64;
    let all: Vec<u32> = (0..n as u32).collect();
    let Some((start, len)) = arc else {
        return all;
    };
    let reach = if mode == Interpolation::CatmullRom {
        2
    } else {
        1
    };
    if n == 1 || len + 2.0 * ANGLE_PAD_DEG >= 360.0 || n <= 2 * reach {
        return all;
    }
    let at = |k: i64| p[k.rem_euclid(n) as usize] as f64 + 360.0 * k.div_euclid(n) as f64;
    let arc = (
        (start - ANGLE_PAD_DEG).rem_euclid(360.0),
        len + 2.0 * ANGLE_PAD_DEG,
    );
    all.into_iter()
        .filter(|&j| {
            let k = j as i64;
            let (lo, hi) = if mode == Interpolation::Nearest {
                (0.5 * (at(k - 1) + at(k)), 0.5 * (at(k) + at(k + 1)))
            } else {
                (at(k - reach), at(k + reach))
            };
            arcs_meet((lo.rem_euclid(360.0), hi - lo), arc)
        })
        .collect()
}

/// Whether two closed arcs (start, length) on the circle of 360° meet.
fn arcs_meet(a: (f64, f64), b: (f64, f64)) -> bool {
    let inside = |x: f64, arc: (f64, f64)| (x - arc.0).rem_euclid(360.0) <= arc.1;
    inside(a.0, b) || inside(b.0, a)
}

/// A dense set of angles in `region`: a 97 × 97 lattice over θ and the φ arc (its boundary
/// included).
pub fn sample_region(region: &Region) -> Vec<Angles> {
    const N: usize = 97;
    let (t0, t1) = region.theta_deg;
    let (p0, plen) = region.phi_arc.unwrap_or((0.0, 360.0));
    let mut out = Vec::with_capacity(N * N);
    for i in 0..N {
        let t = t0 + (t1 - t0) * i as f64 / (N - 1) as f64;
        for j in 0..N {
            let p = (p0 + plen * j as f64 / (N - 1) as f64).rem_euclid(360.0);
            out.push(Angles {
                theta_deg: t,
                phi_deg: p,
            });
        }
    }
    out
}

/// Whether a tangent-space direction lies inside `region` (tests and the plan's boundary sampling use
/// this to keep only directions the plan promises to serve).
pub fn region_contains(region: &Region, light: [f32; 3]) -> bool {
    match direction_angles(light, "light") {
        Ok(Some(a)) => {
            let (t0, t1) = region.theta_deg;
            let in_phi = match region.phi_arc {
                None => true,
                Some((s, len)) => (a.phi_deg - s).rem_euclid(360.0) <= len,
            };
            a.theta_deg >= t0 && a.theta_deg <= t1 && in_phi
        }
        _ => false,
    }
}
