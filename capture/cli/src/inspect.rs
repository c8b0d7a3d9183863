//! `abtf inspect`: what a file holds, as text for people or one JSON object (stable keys) for scripts.

use abtf::{Compression, MaterialFile, Metadata, Representation};
use abtf_capture::error::{Context, Result};
use serde::Serialize;
use std::path::Path;

/// Everything `inspect` reports. Field order is the JSON key order.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub path: String,
    /// "major.minor".
    pub version: String,
    pub width: u32,
    pub height: u32,
    /// How the stored slices' texels are encoded: "rgba8-srgb", "rgba8" or "rgba16f" (for a PCA file
    /// the storage of its coefficient slices).
    pub texel_format: String,
    /// What the file stores: the raw texel format ("rgba8-srgb", "rgba8", "rgba16f"), or
    /// "pca K, f16 coefficients" / "pca K, u8 coefficients".
    pub representation: String,
    pub mip_count: u32,
    pub theta_deg: Vec<f32>,
    pub phi_deg: Vec<f32>,
    pub theta_count: u32,
    pub phi_count: u32,
    /// A sentence on the spacing of the θ and φ axes.
    pub grid_spacing: String,
    pub theta_uniform: bool,
    pub phi_uniform: bool,
    /// Measured grid nodes: θ count × φ count.
    pub measured_node_count: u32,
    /// Every grid node, the pole node included: what a lookup returns.
    pub node_count: u32,
    pub pole_node: u32,
    /// Stored slices: one raw layer per node, or the PCA's coefficient slices.
    pub slice_count: u32,
    /// The PCA's basis functions (0 for a raw file).
    pub basis_count: u32,
    pub file_bytes: u64,
    pub compression: CompressionSummary,
    /// How the material covers a larger surface (FORMAT.md § 14).
    pub tiling: TilingSummary,
    pub metadata: Metadata,
}

/// `tiling` of the inspect report.
#[derive(Clone, Debug, Serialize)]
pub struct TilingSummary {
    /// `repeat` (an ordinary material), `wrap` (made to wrap seamlessly) or `wang` (a 4 × 4 atlas of
    /// Wang tiles).
    pub method: String,
    /// Distinct tiles (1, or 16 for wang).
    pub tiles: u32,
    /// One surface tile, texels and mm.
    pub tile_texels: [u32; 2],
    pub tile_mm: [f64; 2],
}

fn tiling_summary(f: &abtf::MaterialFile) -> TilingSummary {
    let m = f.metadata();
    match f.tiling() {
        abtf::Tiling::Wang { tile } => {
            let n = abtf::tiling::WANG_ATLAS_TILES;
            TilingSummary {
                method: "wang".into(),
                tiles: n * n,
                tile_texels: *tile,
                tile_mm: m.size_mm.map(|s| s / n as f64),
            }
        }
        abtf::Tiling::Repeat => TilingSummary {
            method: if m.extra.contains_key("tiling") {
                "wrap"
            } else {
                "repeat"
            }
            .into(),
            tiles: 1,
            tile_texels: [f.width(), f.height()],
            tile_mm: m.size_mm,
        },
    }
}

/// How the (layer, mip) blobs are stored.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CompressionSummary {
    /// Number of blobs: slice count × mip count.
    pub blobs: u64,
    pub none: u64,
    pub lz4: u64,
    pub zstd: u64,
    pub stored_bytes: u64,
    pub decoded_bytes: u64,
    /// decoded / stored (1 when nothing is compressed).
    pub ratio: f64,
}

/// Whether the steps between consecutive values are equal (to 0.001°); `wrap` adds the step from the
/// last value around to the first + 360°.
fn uniform(v: &[f32], wrap: bool) -> Option<f64> {
    let mut steps: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
    if wrap {
        steps.push(v[0] as f64 + 360.0 - v[v.len() - 1] as f64);
    }
    let first = *steps.first()?;
    steps
        .iter()
        .all(|s| (s - first).abs() < 1e-3)
        .then_some(first)
}

fn spacing(theta: &[f32], phi: &[f32]) -> (String, bool, bool) {
    let t = match (uniform(theta, false), theta.len()) {
        (_, 1) => format!("one θ ring at {}°", theta[0]),
        (Some(step), _) if ((theta[0] as f64) - step / 2.0).abs() < 1e-3 => {
            format!("θ uniform, {step:.4}° steps from half a step (equiangular rings, like the rig's arc)")
        }
        (Some(step), _) => format!("θ uniform, {step:.4}° steps"),
        (None, _) => "θ non-uniform".into(),
    };
    let p = match (uniform(phi, true), phi.len()) {
        (_, 1) => format!("one φ at {}°", phi[0]),
        (Some(step), _) => format!("φ uniform, {step:.4}° steps around the full circle"),
        (None, _) if uniform(phi, false).is_some() => {
            "φ evenly spaced but not around the full circle".into()
        }
        (None, _) => "φ non-uniform".into(),
    };
    let tu = theta.len() == 1 || uniform(theta, false).is_some();
    let pu = phi.len() == 1 || uniform(phi, true).is_some();
    (format!("{t}; {p}"), tu, pu)
}

/// The representation as `inspect` names it: the raw texel format, "bc7 blocks (4 × 4, decode to
/// rgba8)", or "pca K, f16|u8 coefficients".
pub fn representation(f: &MaterialFile) -> String {
    match f.representation() {
        Representation::Raw(t) => t.name().into(),
        Representation::Block(b) => {
            format!(
                "{} blocks (4 × 4, decode to {})",
                b.name(),
                b.decoded().name()
            )
        }
        Representation::Pca {
            basis,
            coefficients,
        } => format!("pca {basis}, {} coefficients", coefficients.name()),
    }
}

/// Opens a file and gathers the report.
pub fn inspect(path: &Path) -> Result<Report> {
    let f = MaterialFile::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let grid = f.grid();
    let mut c = CompressionSummary::default();
    for layer in 0..f.slice_count() {
        for mip in 0..f.mip_count() {
            let e = f.entry(layer, mip).context("the layer table")?;
            c.blobs += 1;
            match Compression::from_code(e.compression) {
                Some(Compression::Lz4) => c.lz4 += 1,
                Some(Compression::Zstd) => c.zstd += 1,
                _ => c.none += 1,
            }
            c.stored_bytes += e.stored_len;
            c.decoded_bytes += e.decoded_len;
        }
    }
    c.ratio = if c.stored_bytes == 0 {
        1.0
    } else {
        c.decoded_bytes as f64 / c.stored_bytes as f64
    };
    let (grid_spacing, theta_uniform, phi_uniform) = spacing(grid.theta_deg(), grid.phi_deg());
    let (major, minor) = f.version();
    Ok(Report {
        path: path.display().to_string(),
        version: format!("{major}.{minor}"),
        width: f.width(),
        height: f.height(),
        texel_format: match f.block_format() {
            Some(b) => b.name().into(),
            None => f.texel_format().name().into(),
        },
        representation: representation(&f),
        mip_count: f.mip_count(),
        theta_deg: grid.theta_deg().to_vec(),
        phi_deg: grid.phi_deg().to_vec(),
        theta_count: grid.theta_count(),
        phi_count: grid.phi_count(),
        grid_spacing,
        theta_uniform,
        phi_uniform,
        measured_node_count: grid.measured_node_count(),
        node_count: grid.node_count(),
        pole_node: grid.pole_node(),
        slice_count: f.slice_count(),
        basis_count: f.pca().map_or(0, |p| p.basis_count()),
        file_bytes: f.file_len(),
        compression: c,
        tiling: tiling_summary(&f),
        metadata: f.metadata().clone(),
    })
}

fn list(v: &[f32]) -> String {
    v.iter()
        .map(|a| format!("{a}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn bytes(n: u64) -> String {
    match n {
        n if n >= 1 << 30 => format!("{:.2} GiB", n as f64 / (1u64 << 30) as f64),
        n if n >= 1 << 20 => format!("{:.2} MiB", n as f64 / (1u64 << 20) as f64),
        n if n >= 1 << 10 => format!("{:.1} KiB", n as f64 / 1024.0),
        n => format!("{n} B"),
    }
}

impl Report {
    /// The text form.
    pub fn to_text(&self) -> String {
        let c = &self.compression;
        let m = &self.metadata;
        let mut s = String::new();
        let mut line = |k: &str, v: String| s.push_str(&format!("{k:<14} {v}\n"));
        line(
            "file",
            format!("{} ({})", self.path, bytes(self.file_bytes)),
        );
        line("version", self.version.clone());
        line("size", format!("{} × {} texels", self.width, self.height));
        line("representation", self.representation.clone());
        line("texel format", self.texel_format.clone());
        line("mips", self.mip_count.to_string());
        line(
            "θ (deg)",
            format!("{} rings: {}", self.theta_count, list(&self.theta_deg)),
        );
        line(
            "φ (deg)",
            format!("{} azimuths: {}", self.phi_count, list(&self.phi_deg)),
        );
        line("spacing", self.grid_spacing.clone());
        line(
            "nodes",
            format!(
                "{} = {} θ × {} φ + 1 pole node (node {})",
                self.node_count, self.theta_count, self.phi_count, self.pole_node
            ),
        );
        line(
            "slices",
            if self.basis_count == 0 {
                format!("{} stored layers, one per node", self.slice_count)
            } else {
                format!(
                    "{} coefficient slices + a basis of {} functions; every node is reconstructed",
                    self.slice_count, self.basis_count
                )
            },
        );
        line(
            "blobs",
            format!(
                "{} ({} none, {} lz4, {} zstd); {} stored for {} decoded, ratio {:.2}:1",
                c.blobs,
                c.none,
                c.lz4,
                c.zstd,
                bytes(c.stored_bytes),
                bytes(c.decoded_bytes),
                c.ratio
            ),
        );
        line("name", m.name.clone());
        line("size (mm)", size_line(m));
        let t = &self.tiling;
        line(
            "tiling",
            match t.method.as_str() {
                "wang" => format!(
                    "wang: 16 tiles of {} × {} texels ({:.2} × {:.2} mm) in a 4 × 4 atlas, laid out \
                     without repeats by the renderer",
                    t.tile_texels[0], t.tile_texels[1], t.tile_mm[0], t.tile_mm[1]
                ),
                "wrap" => "wrap: its borders join seamlessly; it repeats".into(),
                _ => "repeat".into(),
            },
        );
        line(
            "captured",
            m.capture_date.clone().unwrap_or_else(|| "unknown".into()),
        );
        if let Some(r) = &m.rig {
            line("rig", r.clone());
        }
        if let Some(cam) = &m.camera {
            line("camera", cam.clone());
        }
        line("color space", m.color_space.clone());
        line(
            "cos θ",
            if m.cosine_included {
                "included"
            } else {
                "not included"
            }
            .into(),
        );
        line(
            "observer",
            format!(
                "fall-off strength {}, exponent {}",
                m.observer_falloff.strength, m.observer_falloff.exponent
            ),
        );
        line("software", m.software.clone());
        if !m.notes.is_empty() {
            line("notes", m.notes.clone());
        }
        if let Some(c) = m.extra.get("colour_calibration") {
            line("colour", colour_line(c));
        } else if m.extra.contains_key("capture") {
            line(
                "colour",
                "not calibrated: the camera's RGB, stored as if it were Rec. 709 (abtf calibrate a \
                 colour target, then abtf process --calibration)"
                    .into(),
            );
        }
        for (k, v) in &m.extra {
            if k == "colour_calibration" {
                continue;
            }
            // Long values (a registration report) are cut to a line; `--json` prints them whole.
            let text = v.to_string();
            let cut = match text.char_indices().nth(EXTRA_CHARS) {
                Some((i, _)) => format!(
                    "{}… ({} characters; --json for all)",
                    &text[..i],
                    text.len()
                ),
                None => text,
            };
            line(k, cut);
        }
        s
    }
}

/// The physical size, to a micrometre, and where `abtf process` took it from (`capture.size`).
fn size_line(m: &abtf::Metadata) -> String {
    let um = |v: f64| (v * 1000.0).round() / 1000.0;
    let size = format!("{} × {}", um(m.size_mm[0]), um(m.size_mm[1]));
    let from = m.extra.get("capture").and_then(|c| c.get("size"));
    match from.and_then(|s| s.get("source")).and_then(|s| s.as_str()) {
        Some("calibration") => {
            let f = |k: &str| from.and_then(|s| s.get(k)).and_then(|v| v.as_f64());
            format!(
                "{size} (the calibration's pixel scale, {} mm/px; width ± {} mm)",
                f("mm_per_px").map_or("?".into(), |v| format!("{v:.5}")),
                f("width_uncertainty_mm").map_or("?".into(), |v| format!("{v:.3}"))
            )
        }
        // `plan`: files processed before the scan's plan was called its schedule (issue 24).
        Some("schedule" | "plan") => format!("{size} (the scan's --size-mm)"),
        Some("default") => format!("{size} (not measured: 100 mm wide by default)"),
        _ => size,
    }
}

/// One line for a file's colour correction (`colour_calibration` in the metadata, FORMAT.md).
fn colour_line(c: &serde_json::Value) -> String {
    let s = |k: &str| c.get(k).and_then(|v| v.as_str()).unwrap_or("?").to_string();
    let leds = c
        .get("white_balance")
        .and_then(|w| w.as_array())
        .map_or(0, |w| w.len());
    let matrix = c
        .get("matrix")
        .and_then(|m| m.as_array())
        .map(|rows| {
            rows.iter()
                .map(|r| {
                    r.as_array()
                        .map(|r| {
                            r.iter()
                                .map(|v| format!("{:.4}", v.as_f64().unwrap_or(f64::NAN)))
                                .collect::<Vec<_>>()
                                .join(" ")
                        })
                        .unwrap_or_default()
                })
                .collect::<Vec<_>>()
                .join("; ")
        })
        .unwrap_or_default();
    let wp = c
        .get("white_point_xy")
        .and_then(|w| w.as_array())
        .map(|w| {
            w.iter()
                .map(|v| format!("{:.4}", v.as_f64().unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default();
    format!(
        "{} to {}, illuminant {} (white point x, y {wp}); white balance for {leds} LED(s); matrix [{matrix}]",
        s("model"),
        s("primaries"),
        s("illuminant"),
    )
}

/// How much of an extra metadata value the text view shows.
const EXTRA_CHARS: usize = 160;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacing_recognises_the_rig_grid() {
        let g = abtf::AngleGrid::uniform(8, 12).unwrap();
        let (text, tu, pu) = spacing(g.theta_deg(), g.phi_deg());
        assert!(tu && pu, "{text}");
        assert!(text.contains("equiangular"), "{text}");
        let (text, tu, pu) = spacing(&[10.0, 20.0, 45.0], &[0.0, 90.0, 180.0]);
        assert!(!tu && !pu, "{text}");
        assert!(text.contains("not around the full circle"), "{text}");
    }
}
