//! Ground-truth materials: analytic, spatially varying BRDFs that can be evaluated at *any* light
//! direction — the reference the accuracy report (`cargo xtask report`) and the tests measure every
//! representation, interpolation order and capture density against.
//!
//! Each is one patch of the synthetic sample (`abtf_model::sample`) over the whole image, seen from
//! straight above; values are π · BRDF · cos θ (reflectance factors, cosine included), linear
//! Rec. 709 RGB, exactly what a capture stores.

use abtf::{AngleGrid, LinearImage};
use abtf_model::{Patch, SampleModel};

/// The three materials of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GroundTruth {
    /// Plain-weave fabric: red warp, gold weft, diffuse with a faint Kajiya–Kay fibre sheen.
    MatteFabric,
    /// Brushed aluminium in four tiles brushed at 0°, 45°, 90° and 135° (anisotropic Ward).
    BrushedMetal,
    /// Deep-blue paint under a glossy clear coat, with metallic flakes that glint for specific lights.
    CoatedPaint,
}

impl GroundTruth {
    pub const ALL: [GroundTruth; 3] = [
        GroundTruth::MatteFabric,
        GroundTruth::BrushedMetal,
        GroundTruth::CoatedPaint,
    ];

    /// Short name for tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            GroundTruth::MatteFabric => "matte-fabric",
            GroundTruth::BrushedMetal => "brushed-metal",
            GroundTruth::CoatedPaint => "coated-paint",
        }
    }

    /// The material at `size × size` texels.
    pub fn model(self, size: u32) -> Material {
        let patch = match self {
            GroundTruth::MatteFabric => Patch::Woven,
            GroundTruth::BrushedMetal => Patch::Brushed,
            GroundTruth::CoatedPaint => Patch::Paint,
        };
        Material {
            model: SampleModel::single_patch(size, patch),
        }
    }
}

/// A ground-truth material at a fixed resolution.
pub struct Material {
    model: SampleModel,
}

impl Material {
    pub fn size(&self) -> u32 {
        self.model.size()
    }

    /// The exact value at texel (x, y) (row 0 at the bottom) for a unit tangent-space light, seen
    /// from straight above: linear RGB, cosine included, 0 below the horizon.
    pub fn value(&self, x: u32, y: u32, light: [f64; 3]) -> [f64; 3] {
        self.model.reflectance(x, y, light, [0.0, 0.0, 1.0])
    }

    /// The layers a perfect capture on `grid` records (layer order, without the pole layer), linear
    /// RGBA with A = 1.
    pub fn capture(&self, grid: &AngleGrid) -> Vec<LinearImage> {
        (0..grid.measured_node_count())
            .map(|layer| {
                let (t, p) = grid.node_angles(layer).expect("a grid layer");
                let light = direction(t as f64, p as f64);
                let frame = self.model.frame(light);
                LinearImage {
                    width: self.size(),
                    height: self.size(),
                    texels: frame
                        .iter()
                        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 1.0])
                        .collect(),
                }
            })
            .collect()
    }
}

/// The unit direction for (θ, φ) in degrees.
pub fn direction(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_truth_is_finite_non_negative_and_dark_below_the_horizon() {
        for g in GroundTruth::ALL {
            let m = g.model(32);
            for y in 0..32 {
                for x in 0..32 {
                    assert_eq!(m.value(x, y, [1.0, 0.0, -0.01]), [0.0; 3]);
                    for (t, p) in [(0.0, 0.0), (30.0, 45.0), (70.0, 300.0), (89.9, 10.0)] {
                        let v = m.value(x, y, direction(t, p));
                        assert!(v.iter().all(|c| c.is_finite() && *c >= 0.0), "{g:?} {v:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn brushed_metal_is_anisotropic_and_fabric_is_not_black() {
        let m = GroundTruth::BrushedMetal.model(64);
        // Tile 0 (brushed along u) covers the lower-left quarter of the image.
        let (x, y) = (16, 16);
        let along = m.value(x, y, direction(30.0, 0.0));
        let across = m.value(x, y, direction(30.0, 90.0));
        assert!(across[0] > 2.0 * along[0], "{across:?} vs {along:?}");
        let f = GroundTruth::MatteFabric.model(64);
        assert!(f.value(10, 10, direction(20.0, 0.0))[0] > 0.05);
    }
}
