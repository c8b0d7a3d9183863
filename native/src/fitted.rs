//! A whole material fitted with the analytic model: every texel's light stack ([`analytic_fit`]),
//! read from the file one node at a time. `abtf fit` and the Unity importer (C ABI `abtf_fit_begin`)
//! both fit through [`fit_file`], so they give the same maps for the same file and options.
//!
//! Memory does not grow with the number of directions times the texels: the nodes are read one at a
//! time (through the decoder for a PCA or BC file, [`NodeSource`]) and their rows are written, band by
//! band, into a scratch file; each band of rows (every direction of its texels) is then read back and
//! fitted on every core. A texel's fit depends only on its own samples, so the maps do not depend on
//! the thread count or the band size.
//!
//! [`FitFileOptions::max_side`] fits a smaller copy: each node box-filtered by the integer factor
//! that brings its longer side to at most that many texels (what a mip does, for files without mips).

use crate::analytic::{light_direction, AnalyticModel, AnalyticTexel};
use crate::analytic_fit::{fit_texel, FitSample, FitScratch, FitSettings};
use crate::error::{Error, Result};
use crate::pca::Representation;
use crate::{LinearImage, MaterialFile, NodeSource};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::PathBuf;
use std::sync::Mutex;

/// Scratch bytes per band of rows (every direction of the band's texels, f32 RGB).
const BAND_BYTES: u64 = 64 << 20;

/// Texels a worker takes at a time.
const CHUNK: usize = 256;

/// What [`fit_file`] fits.
#[derive(Clone, Debug)]
pub struct FitFileOptions {
    /// The mip whose nodes are fitted.
    pub mip: u32,
    /// The fitted maps' longer side at most (texels); 0 = the mip's size.
    pub max_side: u32,
    /// Where the scratch file goes (the operating system's temporary folder when `None`).
    pub scratch_dir: Option<PathBuf>,
    /// Measured nodes left out of every texel's fit (a held-out test: the fit is then judged at them).
    pub exclude_nodes: Vec<u32>,
}

/// Told how far a fit is, from any thread; asked whether to stop.
pub trait FitObserver: Sync {
    /// `n` more nodes were read (of the grid's measured nodes).
    fn nodes_read(&self, _n: u64) {}
    /// `n` more texels were fitted.
    fn texels_fitted(&self, _n: u64) {}
    /// When true, [`fit_file`] stops at the next node or chunk of texels and fails ("the fit was
    /// cancelled").
    fn cancelled(&self) -> bool {
        false
    }
}

/// An observer that watches nothing.
pub struct Unobserved;
impl FitObserver for Unobserved {}

/// The fitted maps in memory, rows bottom first (as [`LinearImage`]).
#[derive(Clone, Debug)]
pub struct FittedMaps {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<AnalyticTexel>,
    /// Each texel's RMS error over its directions and channels (the file's units).
    pub rms: Vec<f32>,
    /// Each texel's samples the robust rounds gave less than half weight.
    pub outliers: Vec<u32>,
}

impl FittedMaps {
    /// The texel at material coordinates (u, v): every map bilinearly filtered between texel centres
    /// ((i + ½) / width), repeating, as a GPU's linear sampler does; the normal renormalised, the
    /// anisotropy direction filtered as its (cos, sin) vector.
    pub fn sample(&self, u: f32, v: f32) -> AnalyticTexel {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = u * self.width as f32 - 0.5;
        let y = v * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |i: i64, j: i64| &self.texels[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize];
        let (x0, y0) = (x0 as i64, y0 as i64);
        let taps = [
            (at(x0, y0), (1.0 - fx) * (1.0 - fy)),
            (at(x0 + 1, y0), fx * (1.0 - fy)),
            (at(x0, y0 + 1), (1.0 - fx) * fy),
            (at(x0 + 1, y0 + 1), fx * fy),
        ];
        let mut t = AnalyticTexel {
            diffuse: [0.0; 3],
            f0: [0.0; 3],
            specular: 0.0,
            roughness: 0.0,
            anisotropy: 0.0,
            anisotropy_angle: 0.0,
            normal: [0.0; 3],
        };
        let mut dir = [0.0f32; 2];
        for (s, wgt) in taps {
            for c in 0..3 {
                t.diffuse[c] += wgt * s.diffuse[c];
                t.f0[c] += wgt * s.f0[c];
                t.normal[c] += wgt * s.normal[c];
            }
            t.specular += wgt * s.specular;
            t.roughness += wgt * s.roughness;
            t.anisotropy += wgt * s.anisotropy;
            let (sn, cs) = s.anisotropy_angle.sin_cos();
            dir[0] += wgt * cs;
            dir[1] += wgt * sn;
        }
        let len =
            (t.normal[0] * t.normal[0] + t.normal[1] * t.normal[1] + t.normal[2] * t.normal[2])
                .sqrt()
                .max(1e-6);
        t.normal = t.normal.map(|c| c / len);
        t.anisotropy_angle = dir[1].atan2(dir[0]);
        t
    }
}

/// The per-texel error statistics: the exact model's RMS error over every measured direction and
/// channel, in the file's units (π · BRDF · cos θ).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    pub mean: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
    /// Over every texel, direction and channel: 10 log10(peak² / MSE), peak 1 (a white diffuser).
    pub psnr_db: f64,
    /// The share of (texel, direction) samples the robust rounds gave less than half weight.
    pub outlier_fraction: f64,
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// The statistics of `maps`, fitted over `directions` directions per texel.
pub fn error_stats(maps: &FittedMaps, directions: u32) -> ErrorStats {
    let mut sorted: Vec<f64> = maps.rms.iter().map(|&r| f64::from(r)).collect();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len().max(1) as f64;
    let mse = sorted.iter().map(|r| r * r).sum::<f64>() / n;
    let outliers: u64 = maps.outliers.iter().map(|&o| u64::from(o)).sum();
    ErrorStats {
        mean: sorted.iter().sum::<f64>() / n,
        p50: percentile(&sorted, 0.5),
        p95: percentile(&sorted, 0.95),
        p99: percentile(&sorted, 0.99),
        max: sorted.last().copied().unwrap_or(0.0),
        psnr_db: if mse > 0.0 {
            -10.0 * mse.log10()
        } else {
            f64::INFINITY
        },
        outlier_fraction: outliers as f64 / (n * f64::from(directions.max(1))),
    }
}

/// The distinct azimuths of the measured nodes not in `exclude`, modulo a half turn (degrees, 0.01°
/// apart): the anisotropic lobe is symmetric under a half turn, so φ and φ + 180° tell it nothing new.
fn distinct_half_turn_azimuths(file: &MaterialFile, exclude: &[u32]) -> usize {
    let grid = file.grid();
    let mut seen: Vec<f32> = Vec::new();
    for n in 0..grid.measured_node_count() {
        if exclude.contains(&n) {
            continue;
        }
        let (t, p) = grid.node_angles(n).expect("a measured node");
        if t <= 0.0 {
            continue; // at the pole every azimuth is the same direction
        }
        let a = p.rem_euclid(180.0);
        if !seen
            .iter()
            .any(|&s| (s - a).abs() < 0.01 || (s - a).abs() > 179.99)
        {
            seen.push(a);
        }
    }
    seen.len()
}

/// The model fitted for `requested` on `file` (its nodes but `exclude`), and what the user should
/// know: anisotropy needs two azimuths that are not a half turn apart (a one-rotation file, or one
/// whose rotations are 180° apart, cannot show it: `ggx-aniso` becomes `ggx`); a PCA or BC file is
/// fitted through its decoder, so the fit includes the representation's error.
pub fn fitted_model(
    file: &MaterialFile,
    requested: AnalyticModel,
    exclude: &[u32],
) -> (AnalyticModel, Vec<String>) {
    let mut notes = Vec::new();
    let mut model = requested;
    if model == AnalyticModel::GgxAniso && distinct_half_turn_azimuths(file, exclude) < 2 {
        notes.push(if file.grid().phi_count() == 1 {
            "the file has one rotation (one azimuth per ring): anisotropy cannot be measured, so the \
             fit is isotropic (ggx)"
                .to_string()
        } else {
            "the azimuths fitted are all a half turn apart (the anisotropic lobe looks the same from \
             φ and φ + 180°): anisotropy cannot be measured, so the fit is isotropic (ggx)"
                .to_string()
        });
        model = AnalyticModel::Ggx;
    }
    if !matches!(file.representation(), Representation::Raw(_)) {
        notes.push(format!(
            "{} file: fitted through its decoder (the reconstructed nodes), so the fit includes the \
             representation's own error",
            file.representation().name()
        ));
    }
    (model, notes)
}

/// The measured directions of the file's grid (every measured node; the pole node is their mean, not
/// a measurement), in node order.
pub fn directions(file: &MaterialFile) -> Vec<[f64; 3]> {
    let grid = file.grid();
    (0..grid.measured_node_count())
        .map(|n| {
            let (t, p) = grid.node_angles(n).expect("a measured node");
            light_direction(t, p)
        })
        .collect()
}

/// The box filter's factor and the fitted size for a `w` × `h` mip and `max_side` (0 = no limit).
pub fn fitted_size(w: u32, h: u32, max_side: u32) -> (u32, u32, u32) {
    let longest = w.max(h).max(1);
    let f = if max_side == 0 {
        1
    } else {
        longest.div_ceil(max_side).max(1)
    };
    (f, w.div_ceil(f).max(1), h.div_ceil(f).max(1))
}

/// `img` box-filtered by `f` into `w` × `h` (each output texel the mean of the input texels of its
/// f × f block that exist), RGB only.
fn reduce(img: &LinearImage, f: u32, w: u32, h: u32) -> Vec<[f32; 3]> {
    let (iw, ih) = (img.width, img.height);
    let mut out = vec![[0.0f32; 3]; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f64; 3];
            let mut n = 0u32;
            for yy in y * f..((y + 1) * f).min(ih) {
                for xx in x * f..((x + 1) * f).min(iw) {
                    let t = img.texels[(yy * iw + xx) as usize];
                    for c in 0..3 {
                        acc[c] += f64::from(t[c]);
                    }
                    n += 1;
                }
            }
            let n = f64::from(n.max(1));
            out[(y * w + x) as usize] = acc.map(|a| (a / n) as f32);
        }
    }
    out
}

fn cancelled() -> Error {
    Error::invalid("the fit was cancelled")
}

/// Fits every texel of `file` (module docs) with `model`, which the caller chose with
/// [`fitted_model`]. Bad input (a mip out of range, a scratch folder that cannot be written) is an
/// error naming it; a NaN or infinite stored value is no measurement (left out of its texel's fit).
pub fn fit_file(
    file: &MaterialFile,
    model: AnalyticModel,
    opts: &FitFileOptions,
    observer: &dyn FitObserver,
) -> Result<FittedMaps> {
    let source = NodeSource::at_mip(file, opts.mip)?;
    let (mw, mh) = source.size();
    let (factor, w, h) = fitted_size(mw, mh, opts.max_side);
    // The nodes fitted, in node order, and their directions.
    let used: Vec<u32> = (0..file.grid().measured_node_count())
        .filter(|n| !opts.exclude_nodes.contains(n))
        .collect();
    if used.is_empty() {
        return Err(Error::invalid(
            "every measured node is excluded: nothing is left to fit",
        ));
    }
    let all = directions(file);
    let dirs: Vec<[f64; 3]> = used.iter().map(|&n| all[n as usize]).collect();
    let nodes = dirs.len() as u64;
    let row_bytes = u64::from(w) * 12 * nodes;
    let band_rows = (BAND_BYTES / row_bytes.max(1)).clamp(1, u64::from(h)) as u32;
    let bands: Vec<(u32, u32)> = (0..h)
        .step_by(band_rows as usize)
        .map(|y0| (y0, (y0 + band_rows).min(h)))
        .collect();
    let band_offset = |y0: u32| u64::from(y0) * u64::from(w) * 12 * nodes;
    let scratch_dir = opts.scratch_dir.clone().unwrap_or_else(std::env::temp_dir);
    let mut scratch = tempfile::tempfile_in(&scratch_dir).map_err(|e| {
        Error::io(
            format!(
                "cannot make a scratch file in {} (the fit needs {} MiB of disk there)",
                scratch_dir.display(),
                (u64::from(h) * row_bytes) >> 20
            ),
            e,
        )
    })?;
    let mut bytes = Vec::new();
    for (k, &node) in used.iter().enumerate() {
        if observer.cancelled() {
            return Err(cancelled());
        }
        let img = source.node(node)?;
        let node = k as u32;
        let texels = reduce(&img, factor, w, h);
        for &(y0, y1) in &bands {
            let n = u64::from(y1 - y0) * u64::from(w);
            bytes.clear();
            for t in &texels[(y0 * w) as usize..(y1 * w) as usize] {
                for c in t {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
            scratch
                .seek(SeekFrom::Start(band_offset(y0) + u64::from(node) * n * 12))
                .and_then(|_| scratch.write_all(&bytes))
                .map_err(|e| {
                    Error::io("cannot write the fit's scratch file (is the disk full?)", e)
                })?;
        }
        observer.nodes_read(1);
    }

    let settings = FitSettings::new(model);
    let count = (w * h) as usize;
    let mut maps = FittedMaps {
        width: w,
        height: h,
        texels: vec![AnalyticTexel::default(); count],
        rms: vec![0.0; count],
        outliers: vec![0; count],
    };
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    let mut band = Vec::new();
    for &(y0, y1) in &bands {
        let texels = ((y1 - y0) * w) as usize;
        band.resize(texels * 12 * nodes as usize, 0u8);
        scratch
            .seek(SeekFrom::Start(band_offset(y0)))
            .and_then(|_| scratch.read_exact(&mut band))
            .map_err(|e| Error::io("cannot read the fit's scratch file back", e))?;
        let band = &band;
        let value = |node: usize, i: usize, c: usize| {
            let at = ((node * texels + i) * 3 + c) * 4;
            f64::from(f32::from_le_bytes(band[at..at + 4].try_into().unwrap()))
        };
        let range = (y0 * w) as usize..(y1 * w) as usize;
        // Chunks handed out in order to whichever worker is free; each texel's result lands in its
        // own place, so the order they finish in does not matter.
        let work = Mutex::new(
            maps.texels[range.clone()]
                .chunks_mut(CHUNK)
                .zip(maps.rms[range.clone()].chunks_mut(CHUNK))
                .zip(maps.outliers[range].chunks_mut(CHUNK))
                .enumerate(),
        );
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    let mut scratch = FitScratch::default();
                    let mut samples = Vec::with_capacity(dirs.len());
                    while !observer.cancelled() {
                        let next = work.lock().unwrap_or_else(|p| p.into_inner()).next();
                        let Some((index, ((texel_out, rms_out), outliers_out))) = next else {
                            return;
                        };
                        for k in 0..texel_out.len() {
                            let i = index * CHUNK + k;
                            samples.clear();
                            for (node, &l) in dirs.iter().enumerate() {
                                let v = [value(node, i, 0), value(node, i, 1), value(node, i, 2)];
                                if v.iter().all(|x| x.is_finite()) {
                                    samples.push(FitSample { light: l, value: v });
                                }
                            }
                            let fit = fit_texel(&samples, &settings, None, &mut scratch);
                            texel_out[k] = fit.texel;
                            rms_out[k] = fit.rms;
                            outliers_out[k] = fit.outliers;
                        }
                        observer.texels_fitted(texel_out.len() as u64);
                    }
                });
            }
        });
        if observer.cancelled() {
            return Err(cancelled());
        }
    }
    Ok(maps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_size_keeps_the_longer_side_within_the_limit() {
        assert_eq!(fitted_size(1024, 512, 0), (1, 1024, 512));
        assert_eq!(fitted_size(1024, 512, 256), (4, 256, 128));
        assert_eq!(fitted_size(300, 100, 256), (2, 150, 50));
        assert_eq!(fitted_size(257, 3, 256), (2, 129, 2));
        assert_eq!(fitted_size(100, 100, 256), (1, 100, 100));
    }

    fn file_with(phi: Vec<f32>, dir: &std::path::Path) -> MaterialFile {
        let grid = crate::AngleGrid::new(vec![30.0, 60.0], phi).unwrap();
        let layers: Vec<_> = (0..grid.measured_node_count())
            .map(|i| LinearImage::filled(2, 2, [0.1 + i as f32 * 0.01, 0.2, 0.3, 1.0]))
            .collect();
        let path = dir.join("f.abtf");
        crate::write_material(&path, grid, &layers, crate::WriteOptions::default()).unwrap();
        MaterialFile::open(&path).unwrap()
    }

    #[test]
    fn anisotropy_needs_two_azimuths_that_are_not_a_half_turn_apart() {
        let dir = tempfile::tempdir().unwrap();
        let aniso = AnalyticModel::GgxAniso;
        let half_turn = file_with(vec![0.0, 180.0], dir.path());
        let (m, notes) = fitted_model(&half_turn, aniso, &[]);
        assert_eq!(m, AnalyticModel::Ggx);
        assert!(
            notes[0].contains("half a turn") || notes[0].contains("half turn"),
            "{notes:?}"
        );
        let four = file_with(vec![0.0, 90.0, 180.0, 270.0], dir.path());
        assert_eq!(fitted_model(&four, aniso, &[]).0, aniso);
        // Holding out φ 90° and 270° on both rings leaves 0° and 180° only.
        let odd: Vec<u32> = [1, 3, 5, 7].to_vec();
        assert_eq!(fitted_model(&four, aniso, &odd).0, AnalyticModel::Ggx);
        // A file of one rotation says so; isotropic models stay as asked.
        let one = file_with(vec![0.0], dir.path());
        let (m, notes) = fitted_model(&one, aniso, &[]);
        assert_eq!(m, AnalyticModel::Ggx);
        assert!(notes[0].contains("one rotation"), "{notes:?}");
        assert_eq!(
            fitted_model(&one, AnalyticModel::Lambert, &[]).0,
            AnalyticModel::Lambert
        );
    }

    #[test]
    fn excluded_nodes_are_left_out_and_excluding_all_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let f = file_with(vec![0.0, 90.0, 180.0, 270.0], dir.path());
        let opts = |exclude: Vec<u32>| FitFileOptions {
            mip: 0,
            max_side: 0,
            scratch_dir: None,
            exclude_nodes: exclude,
        };
        struct Count(std::sync::atomic::AtomicU64);
        impl FitObserver for Count {
            fn nodes_read(&self, n: u64) {
                self.0.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
            }
        }
        let c = Count(std::sync::atomic::AtomicU64::new(0));
        fit_file(&f, AnalyticModel::Lambert, &opts(vec![1, 3]), &c).unwrap();
        assert_eq!(c.0.load(std::sync::atomic::Ordering::Relaxed), 6);
        let e = fit_file(
            &f,
            AnalyticModel::Lambert,
            &opts((0..8).collect()),
            &Unobserved,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("every measured node is excluded"),
            "{e}"
        );
    }

    #[test]
    fn the_box_filter_averages_the_texels_that_exist() {
        let img = LinearImage {
            width: 3,
            height: 1,
            texels: vec![
                [1.0, 0.0, 0.0, 1.0],
                [3.0, 0.0, 0.0, 1.0],
                [5.0, 2.0, 0.0, 1.0],
            ],
        };
        let r = reduce(&img, 2, 2, 1);
        assert_eq!(r, vec![[2.0, 0.0, 0.0], [5.0, 2.0, 0.0]]);
    }
}
