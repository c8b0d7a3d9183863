//! Small test materials: every grid shape the lookup has a rule for, in each texel format, with
//! smooth but non-constant layers (each layer different, so a wrong layer or weight shows in RGB).

use crate::Result;
use abtf::{write_material, AngleGrid, BlockFormat, LinearImage, TexelFormat, WriteOptions};
use std::path::{Path, PathBuf};

/// Layer size of the test materials, texels.
pub const WIDTH: u32 = 16;
pub const HEIGHT: u32 = 8;

/// A named grid and format.
#[derive(Clone, Debug)]
pub struct Spec {
    pub name: &'static str,
    pub theta_deg: Vec<f32>,
    pub phi_deg: Vec<f32>,
    /// The texel format the CPU reference reads (for a block format, what its blocks decode to).
    pub format: TexelFormat,
    /// BC7 / BC6H blocks stored instead of texels (the GPU samples them as its own block format).
    pub block: Option<BlockFormat>,
}

impl Spec {
    /// The stored format's name ("rgba8-srgb", …, "bc7-srgb").
    pub fn format_name(&self) -> &'static str {
        self.block.map_or(self.format.name(), |b| b.name())
    }
}

/// The materials the tests run: the rig-like uniform 8 × 12 grid in all three formats, a θ = 0 ring,
/// non-uniform lists not starting at 0, one φ, one θ, a last ring at 90°, and a file with only a θ = 0
/// ring. The θ = 0 and 90° grids put ties at exactly representable angles (45°, multiples of 45° in φ).
/// Then the block formats (format 1.2): BC7 sRGB and BC6H on the rig grid, BC7 linear on one φ — the
/// GPU decodes the blocks, the CPU reference decodes them with bcdec, and the two must agree as for
/// texels.
pub fn specs() -> Vec<Spec> {
    let rig = AngleGrid::uniform(8, 12).expect("a valid grid");
    let spec = |name, theta: &[f32], phi: &[f32], format| Spec {
        name,
        theta_deg: theta.to_vec(),
        phi_deg: phi.to_vec(),
        format,
        block: None,
    };
    let block = |name, theta: &[f32], phi: &[f32], b: BlockFormat| Spec {
        block: Some(b),
        ..spec(name, theta, phi, b.decoded())
    };
    vec![
        spec(
            "rig-8x12-srgb",
            rig.theta_deg(),
            rig.phi_deg(),
            TexelFormat::Rgba8Srgb,
        ),
        spec(
            "rig-8x12-unorm",
            rig.theta_deg(),
            rig.phi_deg(),
            TexelFormat::Rgba8Unorm,
        ),
        spec(
            "rig-8x12-f16",
            rig.theta_deg(),
            rig.phi_deg(),
            TexelFormat::Rgba16Float,
        ),
        spec(
            "theta0-ring",
            &[0.0, 30.0, 60.0],
            &[0.0, 90.0, 180.0, 270.0],
            TexelFormat::Rgba8Unorm,
        ),
        spec(
            "nonuniform",
            &[7.5, 20.0, 41.0, 63.25, 80.0],
            &[15.0, 40.0, 100.0, 200.0, 290.5],
            TexelFormat::Rgba16Float,
        ),
        spec(
            "one-phi",
            &[10.0, 35.0, 70.0],
            &[42.0],
            TexelFormat::Rgba8Srgb,
        ),
        spec(
            "one-theta",
            &[50.0],
            &[0.0, 45.0, 120.0, 240.0],
            TexelFormat::Rgba16Float,
        ),
        spec(
            "last-ring-90",
            &[15.0, 45.0, 90.0],
            &[0.0, 60.0, 120.0, 180.0, 240.0, 300.0],
            TexelFormat::Rgba8Unorm,
        ),
        spec(
            "pole-and-90",
            &[0.0, 90.0],
            &[0.0, 90.0, 180.0, 270.0],
            TexelFormat::Rgba8Srgb,
        ),
        spec(
            "pole-only",
            &[0.0],
            &[0.0, 120.0, 240.0],
            TexelFormat::Rgba16Float,
        ),
        block(
            "rig-8x12-bc7-srgb",
            rig.theta_deg(),
            rig.phi_deg(),
            BlockFormat::Bc7Srgb,
        ),
        block(
            "rig-8x12-bc6h",
            rig.theta_deg(),
            rig.phi_deg(),
            BlockFormat::Bc6hUfloat,
        ),
        block(
            "one-phi-bc7",
            &[10.0, 35.0, 70.0],
            &[42.0],
            BlockFormat::Bc7Unorm,
        ),
    ]
}

/// Layer `layer`'s linear RGBA: smooth periodic patterns (they tile, so REPEAT has no seam), a phase
/// and colour per layer. Neighbouring texels differ by < 0.2 so the GPU's 8-bit filter weights stay
/// well inside the tolerance; RGBA16F layers go above 1.
pub fn layer_image(layer: u32, format: TexelFormat) -> LinearImage {
    let tau = std::f32::consts::TAU;
    let k = layer as f32;
    let gain = if format == TexelFormat::Rgba16Float {
        1.6
    } else {
        1.0
    };
    let mut img = LinearImage::filled(WIDTH, HEIGHT, [0.0; 4]);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let u = x as f32 / WIDTH as f32;
            let v = y as f32 / HEIGHT as f32;
            let r = 0.5 + 0.3 * (tau * (u + 0.137 * k)).sin() + 0.1 * (tau * v).cos();
            let g = 0.45 + 0.2 * (tau * (2.0 * u - v + 0.071 * k)).cos();
            let b = 0.2 + 0.6 * ((k * 0.37).sin() * 0.5 + 0.5) * (0.75 + 0.25 * (tau * v).sin());
            img.texels[(y * WIDTH + x) as usize] = [r * gain, g * gain, b * gain, 1.0];
        }
    }
    img
}

/// Writes `spec` to `dir/<name>.abtf` and returns the path.
pub fn write(spec: &Spec, dir: &Path) -> Result<PathBuf> {
    let grid = AngleGrid::new(spec.theta_deg.clone(), spec.phi_deg.clone())
        .map_err(|e| format!("{}: {e}", spec.name))?;
    let layers: Vec<_> = (0..grid.measured_node_count())
        .map(|l| layer_image(l, spec.format))
        .collect();
    let path = dir.join(format!("{}.abtf", spec.name));
    let opts = WriteOptions {
        texel_format: spec.format,
        block: spec.block,
        ..WriteOptions::default()
    };
    write_material(&path, grid, &layers, opts).map_err(|e| format!("{}: {e}", spec.name))?;
    Ok(path)
}
