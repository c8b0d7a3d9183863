//! `abtf plan`: what a scene loads from a file — the grid nodes its lights can ever read (a provable
//! superset, native/src/plan.rs), the stored slices those nodes need (raw: the nodes' own layers; PCA:
//! every coefficient slice and the basis, always), the remap table a compacted upload needs, the
//! fraction of the bytes, and the shader keywords — as text for people or one JSON object for scripts.

use abtf::plan::Region;
use abtf::{Interpolation, LayerPlan, Material, Scene};
use abtf_capture::error::{CliError, Context, Result};
use serde::Serialize;
use std::path::Path;

/// What to plan for.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// The lights: `key:theta=30,phi=45,cone=5`, `orbit:theta=40`, `hemisphere`,
    /// `world:x=..,y=..,z=..[,cone=..]`, several separated by `;`.
    pub scene: String,
    pub interpolation: Interpolation,
    /// Degrees the surfaces' orientation may stray from the nominal frame.
    pub normal_cone_deg: f64,
    /// The scene does not need the material's φ dependence.
    pub isotropic: bool,
    /// Views stay along the normal (no observer fall-off).
    pub no_falloff: bool,
}

/// The report; field order is the JSON key order.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub path: String,
    pub scene: String,
    /// "nearest", "bilinear" or "catmull-rom".
    pub interpolation: String,
    /// What the file stores, as `abtf inspect` names it.
    pub representation: String,
    /// Grid nodes the scene's lookups can name, and the grid's.
    pub node_count: u32,
    pub grid_node_count: u32,
    /// The nodes, ascending.
    pub nodes: Vec<u32>,
    /// Stored slices the plan loads, and the file's.
    pub slice_count: u32,
    pub material_slice_count: u32,
    /// True for a PCA file: every coefficient slice and the basis load whatever the nodes.
    pub loads_every_slice: bool,
    /// Bytes of the PCA basis texture loaded with the slices (0 for a raw file).
    pub basis_bytes: u64,
    /// slice_count / material_slice_count (= the fraction of the bytes).
    pub fraction: f64,
    /// Decoded bytes uploaded (all mips), and the whole file's.
    pub bytes: u64,
    pub full_bytes: u64,
    pub keywords: Vec<String>,
    pub keyword_bits: u32,
    /// The loaded slices, ascending: place i of the compacted array holds slice slices\[i\].
    pub slices: Vec<u32>,
    /// For every slice of the file: its place, or −1.
    pub remap: Vec<i32>,
    /// Each light's region: θ interval and φ arc (null: every φ), degrees.
    pub regions: Vec<RegionReport>,
}

#[derive(Clone, Debug, Serialize)]
pub struct RegionReport {
    pub theta_deg: [f64; 2],
    /// [start, length], counter-clockwise; null when every φ is reached.
    pub phi_arc_deg: Option<[f64; 2]>,
}

impl From<&Region> for RegionReport {
    fn from(r: &Region) -> Self {
        RegionReport {
            theta_deg: [r.theta_deg.0, r.theta_deg.1],
            phi_arc_deg: r.phi_arc.map(|(s, l)| [s, l]),
        }
    }
}

/// The name of a mode as the CLI spells it.
pub fn mode_name(m: Interpolation) -> &'static str {
    match m {
        Interpolation::Nearest => "nearest",
        Interpolation::Bilinear => "bilinear",
        Interpolation::CatmullRom => "catmull-rom",
    }
}

/// Opens `path` and plans `opts`' scene.
pub fn plan(path: &Path, opts: &PlanOptions) -> Result<Report> {
    let m = Material::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let lights = Scene::parse_lights(&opts.scene).map_err(|e| {
        CliError::msg(format!(
            "--scene {:?}: {e} (e.g. key:theta=30,phi=45,cone=5; orbit:theta=40; hemisphere)",
            opts.scene
        ))
    })?;
    let scene = Scene {
        lights,
        normal_cone_deg: opts.normal_cone_deg,
        interpolation: opts.interpolation,
        anisotropy: !opts.isotropic,
        observer_falloff: !opts.no_falloff,
        ..Scene::default()
    };
    let p = LayerPlan::for_material(&m, &scene).context("cannot plan the scene")?;
    Ok(Report {
        path: path.display().to_string(),
        scene: opts.scene.clone(),
        interpolation: mode_name(opts.interpolation).into(),
        representation: crate::inspect::representation(m.file()),
        node_count: p.nodes.len() as u32,
        grid_node_count: m.grid().node_count(),
        nodes: p.nodes.clone(),
        slice_count: p.subset.len() as u32,
        material_slice_count: p.subset.slice_count(),
        loads_every_slice: m.pca().is_some(),
        basis_bytes: p.basis_bytes,
        fraction: p.fraction(),
        bytes: p.bytes,
        full_bytes: p.full_bytes,
        keywords: p.keywords.names().into_iter().map(String::from).collect(),
        keyword_bits: p.keywords.0,
        slices: p.subset.layers().to_vec(),
        remap: p.subset.remap().to_vec(),
        regions: p.regions.iter().map(RegionReport::from).collect(),
    })
}

impl Report {
    /// A few lines for people.
    pub fn to_text(&self) -> String {
        let loads = if self.loads_every_slice {
            format!(
                "a PCA ({}) always loads all {} coefficient slices and the basis ({} bytes), whatever \
                 the nodes",
                self.representation, self.material_slice_count, self.basis_bytes
            )
        } else {
            format!(
                "loads {} of {} stored layers ({:.1} %), one per node",
                self.slice_count,
                self.material_slice_count,
                100.0 * self.fraction
            )
        };
        let mut s = format!(
            "{}: scene {:?}, {}\n  reads {} of {} nodes\n  {loads}; {} of {} bytes\n  keywords: {}\n",
            self.path,
            self.scene,
            self.interpolation,
            self.node_count,
            self.grid_node_count,
            self.bytes,
            self.full_bytes,
            if self.keywords.is_empty() {
                "(none)".to_string()
            } else {
                self.keywords.join(" ")
            }
        );
        for r in &self.regions {
            let phi = match r.phi_arc_deg {
                None => "every φ".to_string(),
                Some([a, l]) => format!("φ {a:.2}° + {l:.2}°"),
            };
            s += &format!(
                "  region: θ {:.2}°..{:.2}°, {phi}\n",
                r.theta_deg[0], r.theta_deg[1]
            );
        }
        s += &format!("  nodes: {:?}\n", self.nodes);
        if !self.loads_every_slice {
            s += &format!("  slices: {:?}\n", self.slices);
        }
        s
    }
}
