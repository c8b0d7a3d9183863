//! The GPU side of the report: shader time for a full frame on lavapipe through the compute harness,
//! and static instruction counts of the frame entries' SPIR-V.

use abtf::{Interpolation, MaterialFile};
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::context::{use_float_filtering_on_lavapipe, Gpu};
use abtf_shader_tests::pca::{pca_entry, PcaGpuMaterial, PcaPipeline, MAX_BASIS_64};
use abtf_shader_tests::pipeline::{GpuMaterial, Item, LookupPipeline};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Dispatches timed per figure (the best is kept).
const RUNS: usize = 2;

/// The compiled frame entries.
pub struct Frames {
    pub gpu: Gpu,
    four: Vec<u32>,
    wide: Vec<u32>,
    pca: Vec<u32>,
    pca64: Vec<u32>,
}

fn wide_entry() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/gpu-shader/shaders/lookup16_cs.hlsl")
}

/// Static counts of one SPIR-V module: texture reads, and arithmetic / logic / conversion instructions.
#[derive(Clone, Copy, Debug, Default)]
pub struct SpirvCounts {
    pub samples: u32,
    pub alu: u32,
}

/// Counts instructions by opcode: OpImageSample*/OpImageFetch are texture reads; conversions,
/// arithmetic, relational/logical, bit operations, OpSelect and GLSL.std.450 calls are ALU.
pub fn count_spirv(words: &[u32]) -> SpirvCounts {
    let mut c = SpirvCounts::default();
    let mut i = 5;
    while i < words.len() {
        let (len, op) = ((words[i] >> 16) as usize, words[i] & 0xffff);
        match op {
            87..=95 => c.samples += 1,
            12 | 109..=202 => c.alu += 1,
            _ => {}
        }
        i += len.max(1);
    }
    c
}

impl Frames {
    /// lavapipe with float filtering, the three frame entries compiled; an error says why not.
    pub fn new() -> Result<Frames, String> {
        use_float_filtering_on_lavapipe();
        let gpu = Gpu::new()?;
        let d = ["ABTF_BENCH_FRAME"];
        Ok(Frames {
            four: compile_compute(&lookup_entry(), &d)?,
            wide: compile_compute(&wide_entry(), &d)?,
            pca: compile_compute(&pca_entry(), &d)?,
            pca64: compile_compute(&pca_entry(), &["ABTF_BENCH_FRAME", MAX_BASIS_64])?,
            gpu,
        })
    }

    /// Static SPIR-V counts of the frame entry a representation and mode use.
    pub fn counts(&self, pca: Option<u32>, mode: Interpolation) -> SpirvCounts {
        if let Some(k) = pca {
            count_spirv(if k > 16 { &self.pca64 } else { &self.pca })
        } else if mode as u32 > 1 {
            count_spirv(&self.wide)
        } else {
            count_spirv(&self.four)
        }
    }

    /// GPU time of one `width × height` frame of `file` (one light per pixel) in `mode`, or `None`
    /// when the harness has no entry for the combination (PCA with a wide order).
    pub fn frame_time(
        &self,
        file: &MaterialFile,
        mode: Interpolation,
        width: u32,
        height: u32,
    ) -> Result<Option<Duration>, String> {
        let items = frame_items(width, height, mode as u32);
        let mut best = Duration::MAX;
        if let Some(pca) = file.pca() {
            if mode as u32 > 1 {
                return Ok(None);
            }
            let m = PcaGpuMaterial::upload(&self.gpu, file)?;
            let spirv = if pca.basis_count() > 16 {
                &self.pca64
            } else {
                &self.pca
            };
            let p = PcaPipeline::new(&self.gpu, spirv)?;
            p.run(&m, &items[..items.len().min(4096)])?; // first dispatch: one-time costs, not timed
            for _ in 0..RUNS {
                best = best.min(p.run(&m, &items)?.1);
            }
        } else {
            let m = GpuMaterial::upload(&self.gpu, file)?;
            let wide = mode as u32 > 1;
            let p = LookupPipeline::new(&self.gpu, if wide { &self.wide } else { &self.four })?;
            let warm = &items[..items.len().min(4096)];
            for run in 0..=RUNS {
                let items = if run == 0 { warm } else { &items[..] };
                let t = if wide {
                    p.run_wide(&m, items, 0.0)?.1
                } else {
                    p.run(&m, items, 0.0)?.1
                };
                if run > 0 {
                    best = best.min(t);
                }
            }
        }
        // A timing the validation layer objected to is not a figure.
        self.gpu.check_validation("the frame timings")?;
        Ok(Some(best))
    }
}

/// A frame of a plane under a point light: pixel (x, y) shows uv = 2 · (x / w, y / h) (the material
/// tiles twice), the light sits above the plane at (0.3, 0.2, 0.6) in plane units, the view is along
/// the normal.
pub fn frame_items(width: u32, height: u32, mode: u32) -> Vec<Item> {
    let mut v = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let (px, py) = (x as f32 / width as f32, y as f32 / height as f32);
            let l = [0.3 - (px - 0.5), 0.2 - (py - 0.5), 0.6];
            v.push(Item {
                light: [l[0], l[1], l[2], 0.0],
                view: [0.0, 0.0, 1.0, 0.0],
                uv_falloff: [2.0 * px, 2.0 * py, 0.25, 1.0],
                mode: [mode, 0, 0, 0],
            });
        }
    }
    v
}
