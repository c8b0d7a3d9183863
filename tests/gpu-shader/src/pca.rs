//! The PCA compute pipeline (`shaders/pca_cs.hlsl` over `shaders/abtf_pca.hlsl`): a PCA file's
//! coefficient slices and basis texture on the GPU, one dispatch over a batch of [`Item`]s, and the
//! comparison with the CPU reference (`abtf_evaluate_with_falloff`, which reconstructs from the basis).

use crate::cases::{self, Case, Rng};
use crate::compare::NEAR_TIE_DEG;
use crate::compute::{rgb_records, ComputeObjects};
use crate::context::Gpu;
use crate::pipeline::{AbtfGrid, Item};
use crate::reference::{nearest_tie_distance, CpuMaterial};
use crate::resources::{image_info, sampler_info, vk_format, HostBuffer, LayerImage, LayerSampler};
use crate::Result;
use abtf::MaterialFile;
use abtf_ffi::ffi::AbtfStatus;
use ash::vk;
use std::path::Path;
use std::time::Duration;

/// `AbtfPcaParams` in abtf_pca.hlsl (std140: 16 + 2 × 32 × 16 bytes, whatever ABTF_PCA_MAX_BASIS).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
struct PcaParams {
    basis_count: u32,
    basis_rows: u32,
    basis_cols: u32,
    pad: u32,
    scale: [[f32; 4]; 32],
    offset: [[f32; 4]; 32],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
struct Params {
    grid: AbtfGrid,
    pca: PcaParams,
    item_count: u32,
    lod: f32,
    pad: [u32; 2],
}

const _: () = assert!(std::mem::size_of::<Params>() == 1072);

/// One answer: `Result` in pca_cs.hlsl.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PcaResult {
    /// Linear RGB with the hardware-bilinear basis sample.
    pub rgb: [f32; 3],
    /// The same with per-tap point loads of the basis.
    pub rgb_load: [f32; 3],
}

/// A PCA material on the GPU.
pub struct PcaGpuMaterial<'g> {
    coefficients: LayerImage<'g>,
    basis: LayerImage<'g>,
    repeat: LayerSampler<'g>,
    clamp: LayerSampler<'g>,
    theta: HostBuffer<'g>,
    phi: HostBuffer<'g>,
    grid: AbtfGrid,
    params: PcaParams,
}

impl<'g> PcaGpuMaterial<'g> {
    pub fn upload(gpu: &'g Gpu, file: &MaterialFile) -> Result<Self> {
        let p = file.pca().ok_or("not a PCA file")?;
        if p.basis_count() > 64 {
            return Err(format!(
                "{} basis functions; abtf_pca.hlsl takes up to 64",
                p.basis_count()
            ));
        }
        let g = file.grid();
        let floats = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let mut params = PcaParams {
            basis_count: p.basis_count(),
            basis_rows: p.rows(),
            basis_cols: p.cols(),
            ..PcaParams::default()
        };
        for s in 0..p.slice_count() as usize {
            for c in 0..4 {
                params.scale[s][c] = p.decode_scale()[4 * s + c];
                params.offset[s][c] = p.decode_offset()[4 * s + c];
            }
        }
        let n = file.slice_count();
        Ok(PcaGpuMaterial {
            coefficients: LayerImage::upload(gpu, file, n)?,
            basis: LayerImage::upload_bytes(
                gpu,
                p.cols(),
                p.rows(),
                p.basis_slices(),
                vk::Format::R16G16B16A16_SFLOAT,
                p.texture(),
                p.basis_slices(),
            )?,
            repeat: LayerSampler::new(gpu)?,
            clamp: LayerSampler::with_address(gpu, vk::SamplerAddressMode::CLAMP_TO_EDGE)?,
            theta: HostBuffer::with_bytes(gpu, &floats(g.theta_deg()), usage)?,
            phi: HostBuffer::with_bytes(gpu, &floats(g.phi_deg()), usage)?,
            grid: AbtfGrid {
                theta_count: g.theta_count(),
                phi_count: g.phi_count(),
                pole_layer: g.pole_node(),
                layers_per_array: g.node_count(),
            },
            params,
        })
    }

    /// The Vulkan format of the coefficient slices.
    pub fn coefficient_format(file: &MaterialFile) -> vk::Format {
        vk_format(file.texel_format())
    }
}

const BINDINGS: [(u32, vk::DescriptorType); 9] = [
    (0, vk::DescriptorType::UNIFORM_BUFFER),
    (1, vk::DescriptorType::STORAGE_BUFFER),
    (2, vk::DescriptorType::STORAGE_BUFFER),
    (3, vk::DescriptorType::STORAGE_BUFFER),
    (4, vk::DescriptorType::STORAGE_BUFFER),
    (5, vk::DescriptorType::SAMPLED_IMAGE),
    (6, vk::DescriptorType::SAMPLER),
    (7, vk::DescriptorType::SAMPLED_IMAGE),
    (8, vk::DescriptorType::SAMPLER),
];

/// The compiled pca_cs.hlsl pipeline.
pub struct PcaPipeline<'g> {
    c: ComputeObjects<'g>,
}

impl<'g> PcaPipeline<'g> {
    pub fn new(gpu: &'g Gpu, spirv: &[u32]) -> Result<Self> {
        Ok(PcaPipeline {
            c: ComputeObjects::new(gpu, spirv, &BINDINGS)?,
        })
    }

    /// Runs every item and returns one result per item and the dispatch's GPU time.
    pub fn run(
        &self,
        m: &PcaGpuMaterial<'_>,
        items: &[Item],
    ) -> Result<(Vec<PcaResult>, Duration)> {
        let params = Params {
            grid: m.grid,
            pca: m.params,
            item_count: items.len() as u32,
            lod: 0.0,
            pad: [0; 2],
        };
        let images = [
            image_info(m.coefficients.whole),
            sampler_info(m.repeat.sampler),
            image_info(m.basis.whole),
            sampler_info(m.clamp.sampler),
        ];
        let (raw, t) =
            self.c
                .run_batch(&BINDINGS, &params, &[&m.theta, &m.phi], items, 32, &images)?;
        let results = rgb_records(&raw, 32)
            .into_iter()
            .zip(raw.chunks_exact(32).map(|c| rgb_records(&c[16..], 16)[0]))
            .map(|(rgb, rgb_load)| PcaResult { rgb, rgb_load })
            .collect();
        Ok((results, t))
    }
}

/// The `-D` define of the shader variant for materials with more than 16 basis functions.
pub const MAX_BASIS_64: &str = "ABTF_PCA_MAX_BASIS=64";

/// The compute entry of the PCA harness.
pub fn pca_entry() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/pca_cs.hlsl")
}

/// What one PCA material's run found.
#[derive(Clone, Debug, Default)]
pub struct PcaStats {
    pub compared: usize,
    pub max_rgb_err: f32,
    pub max_load_err: f32,
    pub near_tie_skipped: usize,
    pub failures: Vec<String>,
}

/// Asks the GPU about every hard case, the denormal cases, `random` seeded lights and the view cases in
/// both modes for the PCA file at `path`, and holds each answer (filtered basis and point loads) to the
/// C ABI's `abtf_evaluate_with_falloff` within `tol`.
pub fn run_pca_material(
    gpu: &Gpu,
    pipeline: &PcaPipeline<'_>,
    path: &Path,
    random: usize,
    tol: f32,
) -> Result<PcaStats> {
    let file = MaterialFile::open(path).map_err(|e| e.to_string())?;
    let cpu = CpuMaterial::open(path)?;
    let m = PcaGpuMaterial::upload(gpu, &file)?;
    let mut rng = Rng::new(0x9CA0_2026 ^ file.slice_count() as u64);
    let mut stats = PcaStats::default();
    for mode in [0u32, 1] {
        let mut lights: Vec<Case> = cases::hard_cases(file.grid());
        let denormal_start = lights.len();
        lights.extend(cases::denormal_cases());
        for i in 0..random {
            lights.push(Case {
                what: format!("random #{i}"),
                light: cases::random_direction(&mut rng, 0.9),
            });
        }
        let mut items = cases::items(&lights, mode, &mut rng);
        items.extend(cases::view_cases(mode));
        let (results, _) = pipeline.run(&m, &items)?;
        for (i, (it, r)) in items.iter().zip(&results).enumerate() {
            let light = [it.light[0], it.light[1], it.light[2]];
            let view = [it.view[0], it.view[1], it.view[2]];
            let (st, want) = cpu.evaluate(
                [it.uv_falloff[0], it.uv_falloff[1]],
                light,
                view,
                mode,
                [it.uv_falloff[2], it.uv_falloff[3]],
            );
            let what = lights.get(i).map_or("view case", |c| c.what.as_str());
            let bad_out = r
                .rgb
                .iter()
                .chain(&r.rgb_load)
                .any(|x| !x.is_finite() || *x < 0.0);
            if bad_out {
                stats.failures.push(format!(
                    "mode {mode} [{what}]: negative or non-finite {r:?}"
                ));
                continue;
            }
            let denormal = (denormal_start..denormal_start + 3).contains(&i);
            if mode == 0 {
                // Nearest may pick the other node this close to a tie (f32 on the GPU, f64 here).
                if let Some(dist) = nearest_tie_distance(file.grid(), light) {
                    if dist > 0.0 && dist <= NEAR_TIE_DEG {
                        stats.near_tie_skipped += 1;
                        continue;
                    }
                }
            }
            let want = if st == AbtfStatus::Ok { want } else { [0.0; 3] };
            if denormal && r.rgb == [0.0; 3] {
                continue; // a GPU that flushes denormals sees the zero vector
            }
            let e = (0..3)
                .map(|c| (r.rgb[c] - want[c]).abs())
                .fold(0.0, f32::max);
            let el = (0..3)
                .map(|c| (r.rgb_load[c] - want[c]).abs())
                .fold(0.0, f32::max);
            stats.compared += 1;
            stats.max_rgb_err = stats.max_rgb_err.max(e);
            stats.max_load_err = stats.max_load_err.max(el);
            if e > tol || el > tol {
                stats.failures.push(format!(
                    "mode {mode} [{what}] light {light:?} view {view:?} uv/falloff {:?}: CPU {want:?} \
                     GPU {:?} (point loads {:?})",
                    it.uv_falloff, r.rgb, r.rgb_load
                ));
            }
        }
    }
    Ok(stats)
}
