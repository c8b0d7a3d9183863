//! The sample model: a synthetic, physically plausible anisotropic sample ([`SampleModel`]) that the
//! rig simulator's camera photographs, `abtf synthesize` renders for every light of a grid, the test
//! kit's ground-truth materials are made of and the report measures against.
//!
//! The sample is a 2 × 2 board of patches separated by dark grout (u right, v up, seen from above):
//!
//! | top-left: brushed aluminium, four tiles brushed at 0°, 45°, 90°, 135° (anisotropic Ward) | top-right: plain-weave fabric, red warp along v and gold weft along u, fibre sheen (Kajiya–Kay) |
//! |---|---|
//! | bottom-left: printed paper, a checker strip, "abtf" in ink, a halftone ramp, paper bump | bottom-right: deep-blue paint under a clear coat, with metallic flakes that glint for specific lights |
//!
//! Values are reflectance factors with the cosine included: π · BRDF(l, v) · cos θ, i.e. the radiance
//! ratio relative to a perfect white diffuser lit along the normal (so white paper lit from above is
//! ≈ 0.8, and every value of this model stays ≲ 1 apart from a few specular peaks, clipped on output).
//! Everything is deterministic (fixed seed).

use crate::error::{Error, Result};
use crate::font;
use glam::{DMat3, DVec3};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

/// The fixed seed of every random choice in the sample.
pub const SEED: u32 = 0xABF0_2024;

/// A 3-vector (direction or linear RGB): the model's interface; the arithmetic is glam's [`DVec3`].
pub type Vec3 = [f64; 3];

fn dot(a: Vec3, b: Vec3) -> f64 {
    DVec3::from(a).dot(DVec3::from(b))
}

/// `v` over its length, +z for the zero vector. Divided rather than multiplied by the reciprocal
/// (glam's `normalize_or`), so the model's numbers stay those it had before glam.
fn normalize(v: Vec3) -> Vec3 {
    let v = DVec3::from(v);
    let l = v.length();
    let unit = if l > 0.0 { v / l } else { DVec3::Z };
    unit.to_array()
}

/// The halfway vector of two directions, unit.
fn halfway(l: Vec3, v: Vec3) -> Vec3 {
    normalize((DVec3::from(l) + DVec3::from(v)).to_array())
}

fn scale(v: Vec3, s: f64) -> Vec3 {
    (DVec3::from(v) * s).to_array()
}

/// A 32-bit integer hash (lowbias32 by Chris Wellons), mixed with a seed.
pub fn hash(a: u32, b: u32, seed: u32) -> u32 {
    let mut x = a
        .wrapping_mul(0x9E37_79B1)
        .wrapping_add(b.wrapping_mul(0x85EB_CA77))
        .wrapping_add(seed.wrapping_mul(0xC2B2_AE3D));
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    x
}

/// A uniform number in [0, 1) from a lattice point.
fn rand01(a: i64, b: i64, seed: u32) -> f64 {
    hash(a as u32, b as u32, seed) as f64 / 4_294_967_296.0
}

/// Smooth value noise in [0, 1] at (x, y) in lattice units.
fn value_noise(x: f64, y: f64, seed: u32) -> f64 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let (xi, yi) = (xi as i64, yi as i64);
    let a = rand01(xi, yi, seed);
    let b = rand01(xi + 1, yi, seed);
    let c = rand01(xi, yi + 1, seed);
    let d = rand01(xi + 1, yi + 1, seed);
    let bottom = a + (b - a) * sx;
    let top = c + (d - c) * sx;
    bottom + (top - bottom) * sy
}

/// Fractal noise: four octaves of value noise, in [0, 1].
fn fbm(x: f64, y: f64, seed: u32) -> f64 {
    let (mut sum, mut amp, mut f, mut norm) = (0.0, 0.5, 1.0, 0.0);
    for o in 0..4 {
        sum += amp * value_noise(x * f, y * f, seed.wrapping_add(o));
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}

/// A unit normal tilted from +z by `tilt` radians toward azimuth `azimuth` radians.
fn tilted(tilt: f64, azimuth: f64) -> Vec3 {
    [
        tilt.sin() * azimuth.cos(),
        tilt.sin() * azimuth.sin(),
        tilt.cos(),
    ]
}

/// Ward's anisotropic specular BRDF (normalised form), with roughness `ax` along `tx` and `ay` along
/// `ty` (both in the surface plane of `n`).
fn ward(l: Vec3, v: Vec3, n: Vec3, tx: Vec3, ty: Vec3, ax: f64, ay: f64) -> f64 {
    let (nl, nv) = (dot(n, l), dot(n, v));
    if nl <= 0.0 || nv <= 0.0 {
        return 0.0;
    }
    let h = halfway(l, v);
    let nh = dot(n, h);
    if nh <= 0.0 {
        return 0.0;
    }
    let (hx, hy) = (dot(h, tx) / ax, dot(h, ty) / ay);
    let e = -(hx * hx + hy * hy) / (nh * nh);
    e.exp() / (4.0 * PI * ax * ay * (nl * nv).sqrt())
}

/// What one texel of the sample is made of (precomputed once; evaluated per light).
#[derive(Clone, Copy, Debug)]
enum Surface {
    /// Rough dark filler between patches (and any matte grey: the calibration target's cells).
    Grout { albedo: f64 },
    /// Brushed metal: brush direction angle (radians from +u), specular colour, roughness along and
    /// across the brush.
    Brushed {
        brush: f64,
        spec: Vec3,
        along: f64,
        across: f64,
        diffuse: f64,
    },
    /// A woven thread on top at this texel: its direction angle, colour, tilted normal and tangent.
    Thread {
        color: Vec3,
        normal: Vec3,
        tangent: Vec3,
        occlusion: f64,
    },
    /// Paper or ink: diffuse colour, a bumped normal, and a gloss strength (ink is slightly glossy).
    Print {
        albedo: Vec3,
        normal: Vec3,
        gloss: f64,
    },
    /// A texel of a photographed sample: its linear albedo (Lambert) and [`PHOTO_SHEEN`].
    Photo { albedo: Vec3 },
    /// A patch of the colour target (`abtf simulate --colour-target`): matte (Lambert), with the
    /// measured reflectance spectrum of ColorChecker patch `patch` ([`crate::colour::chart`]).
    Chart { patch: u8 },
    /// Clear-coated paint, optionally with a metallic flake (its normal and colour).
    Paint {
        base: Vec3,
        flake: Option<(Vec3, Vec3)>,
    },
}

/// The synthetic sample: `size × size` texels, rows bottom first (texel (x, y) at u = (x + 0.5) / size,
/// v = (y + 0.5) / size), each with its own surface.
pub struct SampleModel {
    size: u32,
    texels: Vec<Surface>,
    /// Relief: each texel's macro-surface normal (unit, tangent space), from a height field
    /// ([`SampleModel::with_relief`]); `None`: flat. The texel's surface is evaluated in the frame
    /// of this normal, so its shading depends on the light direction as a real relief's does.
    relief: Option<Vec<Vec3>>,
}

/// The patch kinds of the sample, for [`SampleModel::single_patch`] (`abtf synthesize --patch`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Patch {
    /// Brushed aluminium, four tiles brushed at 0°, 45°, 90°, 135°.
    Brushed,
    /// Plain-weave fabric with fibre sheen.
    Woven,
    /// Car paint: deep blue under a clear coat, with metallic flakes.
    Paint,
}

/// Width of the grout lines, in sample units (the sample is 1 × 1).
const GROUT: f64 = 0.014;
/// Weave pitch: thread spacing in sample units.
const WEAVE_PITCH: f64 = 1.0 / 40.0;
/// Flake cell size in sample units.
const FLAKE_CELL: f64 = 1.0 / 72.0;
/// Angular width of a flake's glint, radians.
const FLAKE_SIGMA: f64 = 0.10;
/// Speckle cells (value-noise lattice cells) of the calibration target across its width.
pub const CALIBRATION_CELLS: u32 = 48;
/// Strength of a photographed sample's anisotropic sheen (Ward, roughness 0.18 along u, 0.45 across).
const PHOTO_SHEEN: f64 = 0.05;

/// `w` (tangent space) in the frame of the unit normal `n`: the minimal rotation taking +z to `n`,
/// inverted (Rodrigues' formula about z × n). For n = +z this is the identity.
fn to_local(n: Vec3, w: Vec3) -> Vec3 {
    let n = DVec3::from(n);
    let k = 1.0 / (1.0 + n.z);
    let (a, b, c) = (1.0 - n.x * n.x * k, -n.x * n.y * k, 1.0 - n.y * n.y * k);
    // The rotation's columns t1, t2, n: the frame's tangents and normal; its transpose takes w into
    // the frame.
    let frame = DMat3::from_cols(DVec3::new(a, b, -n.x), DVec3::new(b, c, -n.y), n);
    frame.transpose_mul_vec3(DVec3::from(w)).to_array()
}

impl SampleModel {
    /// A sample of these texels without relief.
    fn flat(size: u32, texels: Vec<Surface>) -> SampleModel {
        SampleModel {
            size,
            texels,
            relief: None,
        }
    }

    /// Builds the sample at `size × size` texels.
    pub fn new(size: u32) -> SampleModel {
        let texels = (0..size * size)
            .into_par_iter()
            .map(|i| {
                let (x, y) = (i % size, i / size);
                let s = (x as f64 + 0.5) / size as f64;
                let t = (y as f64 + 0.5) / size as f64;
                surface_at(s, t)
            })
            .collect();
        SampleModel::flat(size, texels)
    }

    /// A sample scanned from a photograph, as `abtf simulate --sample IMAGE` does: the image's central
    /// square resampled to `size × size` texels (area-averaged: the photo's detail finer than a texel
    /// is blurred, as optics blur it) gives the albedo (sRGB decoded to linear), and each texel is a
    /// diffuse surface with a faint anisotropic sheen along u ([`Surface::Photo`]). Relief is added
    /// with [`SampleModel::with_relief`].
    pub fn from_photo(path: &Path, size: u32) -> Result<SampleModel> {
        let img = image::open(path)
            .map_err(|cause| Error::Photo {
                path: path.to_owned(),
                cause,
            })?
            .to_rgb32f();
        let (w, h) = img.dimensions();
        let side = w.min(h);
        if side < 16 {
            return Err(Error::Invalid(format!(
                "the sample photograph {} is {w}×{h} pixels; it needs at least 16 × 16",
                path.display()
            )));
        }
        let square =
            image::imageops::crop_imm(&img, (w - side) / 2, (h - side) / 2, side, side).to_image();
        let small = image::imageops::resize(&square, size, size, image::imageops::Triangle);
        let linear = |c: f32| abtf::texel::srgb_to_linear(c.clamp(0.0, 1.0)) as f64;
        let texels = (0..size * size)
            .map(|i| {
                // Rows bottom first: texel row y is the image's row size − 1 − y.
                let (x, y) = (i % size, i / size);
                let p = small.get_pixel(x, size - 1 - y).0;
                Surface::Photo {
                    albedo: p.map(linear).map(|c| 0.02 + 0.93 * c),
                }
            })
            .collect();
        Ok(SampleModel::flat(size, texels))
    }

    /// A calibration target (`abtf simulate --calibration-target`): flat and matte, a random speckle of
    /// black (reflectance 0.05) and white (0.85) blobs, about [`CALIBRATION_CELLS`] across — the pattern
    /// digital image correlation uses: high contrast everywhere, smooth at the scale of a pixel (so
    /// sub-pixel flow does not lock to the pixel grid), and never periodic (so registration cannot
    /// settle on a wrong blob). Lambertian: a turn of the table changes nothing but where it is.
    ///
    /// The four scale marks of [`crate::scale`] sit on it, their square centred on the plate, the
    /// plate `plate_mm` across (`abtf simulate`: its `PLATE_MM`): `abtf calibrate` measures the pixel
    /// scale from them. Each texel near a mark is the mean of 8 × 8 points (the marks' edges anti-aliased, so
    /// their centres are where the drawing says).
    pub fn calibration_target(size: u32, plate_mm: f64) -> SampleModel {
        let f = CALIBRATION_CELLS as f64 / size as f64;
        // Steepened toward black and white, but still smooth.
        let speckle = |x: f64, y: f64| {
            let v = value_noise(x * f, y * f, SEED ^ 0xCA1);
            0.05 + 0.80 / (1.0 + (-(v - 0.5) * 12.0).exp())
        };
        let mm = plate_mm / size as f64;
        let to_mm = |x: f64, y: f64| ((x - size as f64 / 2.0) * mm, (y - size as f64 / 2.0) * mm);
        let reach = crate::scale::MARK_CLEAR_RADIUS_MM + 2.0 * mm;
        let texels = (0..size * size)
            .map(|i| {
                let (x, y) = ((i % size) as f64, (i / size) as f64);
                let centre = to_mm(x + 0.5, y + 0.5);
                let albedo = if crate::scale::mark_distance_mm(centre) < reach {
                    (0..64)
                        .map(|k| {
                            let (sx, sy) = (
                                x + (k % 8) as f64 / 8.0 + 1.0 / 16.0,
                                y + (k / 8) as f64 / 8.0 + 1.0 / 16.0,
                            );
                            match crate::scale::mark_at(to_mm(sx, sy)) {
                                Some(black) => 0.85 - 0.80 * black,
                                None => speckle(sx, sy),
                            }
                        })
                        .sum::<f64>()
                        / 64.0
                } else {
                    speckle(x + 0.5, y + 0.5)
                };
                Surface::Grout { albedo }
            })
            .collect();
        SampleModel::flat(size, texels)
    }

    /// The colour target (`abtf simulate --colour-target`): the ColorChecker's 24 patches filling the
    /// sample square in the layout of [`crate::colour::chart`], on its black frame; flat and matte.
    /// Each patch has its measured spectrum, so a camera with its own colour
    /// ([`crate::colour::spectral::SpectralCamera`]) sees it as a real one would.
    ///
    /// The chart covers the central [`crate::colour::chart::SIMULATED_CHART_FRACTION`] of the square
    /// (so it lies inside the simulation's default ROI, wherever the rotation centre is); the frame
    /// surrounds it. `setup`: the chart turned, or a patch torn off (the frame shows through).
    pub fn colour_chart(size: u32, setup: crate::colour::chart::ChartSetup) -> SampleModel {
        let k = crate::colour::chart::SIMULATED_CHART_FRACTION;
        let texels = (0..size * size)
            .map(|i| {
                let (x, y) = (i % size, i / size);
                let s = ((x as f64 + 0.5) / size as f64 - 0.5) / k + 0.5;
                let t = ((y as f64 + 0.5) / size as f64 - 0.5) / k + 0.5;
                let (s, t) = if (0.0..1.0).contains(&s) && (0.0..1.0).contains(&t) {
                    setup.turn.upright(s, t)
                } else {
                    (s, t)
                };
                match crate::colour::chart::patch_at(s, t).filter(|&p| Some(p) != setup.missing) {
                    Some(p) => Surface::Chart { patch: p as u8 },
                    None => Surface::Grout {
                        albedo: crate::colour::chart::FRAME_REFLECTANCE,
                    },
                }
            })
            .collect();
        SampleModel::flat(size, texels)
    }

    /// What is on the simulated plate: a target when `target` says (the calibration target's speckle
    /// or the colour chart; flat whatever
    /// `photo` and `relief` say, so a target session can be shot with a sample session's arguments),
    /// else `photo` ([`Self::from_photo`]) or the built-in sample, with `relief`. `plate_mm`: the
    /// plate's side, millimetres (where the calibration target's scale marks are); `chart`: how the
    /// colour chart lies ([`Self::colour_chart`]).
    pub fn on_plate(
        size: u32,
        plate_mm: f64,
        photo: Option<&Path>,
        relief: f64,
        target: Option<crate::target::Target>,
        chart: crate::colour::chart::ChartSetup,
    ) -> Result<SampleModel> {
        match target {
            Some(crate::target::Target::CalibrationTarget) => {
                return Ok(SampleModel::calibration_target(size, plate_mm))
            }
            Some(crate::target::Target::ColourTarget) => {
                return Ok(SampleModel::colour_chart(size, chart))
            }
            None => {}
        }
        match photo {
            Some(p) => SampleModel::from_photo(p, size)?,
            None => SampleModel::new(size),
        }
        .with_relief(relief)
    }

    /// The same sample with relief: a height field of `height_texels` × its luminance (lit straight
    /// from above; heights in texel pitches, so 1 means white stands one texel's width above black),
    /// its normal from central differences. Bright is high, as for gravel, weave and grain under
    /// diffuse light. 0: flat.
    pub fn with_relief(mut self, height_texels: f64) -> Result<SampleModel> {
        if !height_texels.is_finite() || !(0.0..=64.0).contains(&height_texels) {
            return Err(Error::Invalid(format!(
                "--relief {height_texels}: give a height from 0 (flat) to 64 texel pitches"
            )));
        }
        if height_texels == 0.0 {
            self.relief = None;
            return Ok(self);
        }
        let n = self.size;
        let z = [0.0, 0.0, 1.0];
        let lum: Vec<f64> = (0..n * n)
            .into_par_iter()
            .map(|i| {
                let r = self.surface_reflectance(self.texels[i as usize], z, z);
                0.2126 * r[0] + 0.7152 * r[1] + 0.0722 * r[2]
            })
            .collect();
        let at = |x: i64, y: i64| {
            let (x, y) = (x.clamp(0, n as i64 - 1), y.clamp(0, n as i64 - 1));
            lum[(y * n as i64 + x) as usize] * height_texels
        };
        let normals = (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as i64, (i / n) as i64);
                let dx = (at(x + 1, y) - at(x - 1, y)) / 2.0;
                let dy = (at(x, y + 1) - at(x, y - 1)) / 2.0;
                normalize([-dx, -dy, 1.0])
            })
            .collect();
        self.relief = Some(normals);
        Ok(self)
    }

    /// The relief's macro-surface normal at texel (x, y) (rows bottom first); +z where flat.
    pub fn normal(&self, x: u32, y: u32) -> Vec3 {
        self.relief
            .as_ref()
            .map_or([0.0, 0.0, 1.0], |r| r[(y * self.size + x) as usize])
    }

    pub fn size(&self) -> u32 {
        self.size
    }

    /// A `size × size` sample made of one patch kind only (the ground-truth materials of
    /// `abtf_testkit::materials`): texel (x, y) gets the surface of `patch` at ((x + 0.5) / size,
    /// (y + 0.5) / size), mapped into that patch's quadrant of the full sample where the patch needs it.
    pub fn single_patch(size: u32, patch: Patch) -> SampleModel {
        let texels = (0..size * size)
            .into_par_iter()
            .map(|i| {
                let (x, y) = (i % size, i / size);
                let s = (x as f64 + 0.5) / size as f64;
                let t = (y as f64 + 0.5) / size as f64;
                match patch {
                    // The brushed quadrant's four tiles (0°, 45°, 90°, 135°) over the whole image.
                    Patch::Brushed => brushed(s * 0.5, 0.5 + t * 0.4999),
                    Patch::Woven => woven(s, t),
                    Patch::Paint => paint(s, t),
                }
            })
            .collect();
        SampleModel::flat(size, texels)
    }

    /// π · BRDF · cos θ at texel (x, y) (row 0 at the bottom) for unit tangent-space light `l` and view
    /// `v` directions: linear RGB reflectance factors, cosine included; 0 for a light below the horizon.
    ///
    /// With relief the texel's surface is evaluated in the frame of its macro normal n (the minimal
    /// rotation taking +z to n): its cosine becomes n · l, and a facet turned away from the light is
    /// dark. A light or view below the sample's plane still gives 0.
    pub fn reflectance(&self, x: u32, y: u32, l: Vec3, v: Vec3) -> Vec3 {
        self.texel_with(x, y, l, v, |surf, l, v| {
            self.surface_reflectance(surf, l, v)
        })
    }

    /// What a camera with its own colour (`camera`) reads at texel (x, y): the camera's response to
    /// the texel's spectrum, cosine included — a colour-target patch's measured spectrum, and for
    /// every other surface its Rec. 709 reflectance as a smooth spectrum
    /// ([`crate::colour::spectral::rec709_basis`]). Relief as in [`Self::reflectance`].
    pub fn seen_by(
        &self,
        x: u32,
        y: u32,
        l: Vec3,
        v: Vec3,
        camera: &crate::colour::spectral::SpectralCamera,
    ) -> Vec3 {
        self.texel_with(x, y, l, v, |surf, l, v| match surf {
            Surface::Chart { patch } => camera.patches[patch as usize].map(|c| c * l[2]),
            other => camera.rgb(self.surface_reflectance(other, l, v)),
        })
    }

    /// `eval(surface, l, v)` at texel (x, y) in the frame of its relief; 0 below either horizon.
    fn texel_with(
        &self,
        x: u32,
        y: u32,
        l: Vec3,
        v: Vec3,
        eval: impl Fn(Surface, Vec3, Vec3) -> Vec3,
    ) -> Vec3 {
        if l[2] <= 0.0 || v[2] <= 0.0 {
            return [0.0; 3];
        }
        let surf = self.texels[(y * self.size + x) as usize];
        match &self.relief {
            None => eval(surf, l, v),
            Some(normals) => {
                let n = normals[(y * self.size + x) as usize];
                let (l, v) = (to_local(n, l), to_local(n, v));
                if l[2] <= 0.0 || v[2] <= 0.0 {
                    return [0.0; 3];
                }
                eval(surf, l, v)
            }
        }
    }

    /// One surface's π · BRDF · cos θ in its own frame (+z its normal).
    fn surface_reflectance(&self, surf: Surface, l: Vec3, v: Vec3) -> Vec3 {
        let up = [0.0, 0.0, 1.0];
        let f: Vec3 = match surf {
            Surface::Grout { albedo } => [albedo / PI * l[2]; 3],
            Surface::Brushed {
                brush,
                spec,
                along,
                across,
                diffuse,
            } => {
                let tx = [brush.cos(), brush.sin(), 0.0];
                let ty = [-brush.sin(), brush.cos(), 0.0];
                let s = ward(l, v, up, tx, ty, along, across) * l[2];
                let d = diffuse / PI * l[2];
                spec.map(|c| c * s + d)
            }
            Surface::Thread {
                color,
                normal,
                tangent,
                occlusion,
            } => {
                let nl = dot(normal, l).max(0.0);
                let (tl, tv) = (dot(tangent, l), dot(tangent, v));
                // Kajiya–Kay: fibres reflect into a cone around the thread direction.
                let kk = ((1.0 - tl * tl).max(0.0).sqrt() * (1.0 - tv * tv).max(0.0).sqrt()
                    - tl * tv)
                    .max(0.0);
                let sheen = 0.22 * kk.powi(24) * nl;
                let d = nl * occlusion / PI;
                color.map(|c| c * d + sheen * (0.35 + 0.65 * c))
            }
            Surface::Print {
                albedo,
                normal,
                gloss,
            } => {
                let nl = dot(normal, l).max(0.0);
                let tx = normalize([normal[2], 0.0, -normal[0]]);
                let ty = DVec3::from(normal).cross(DVec3::from(tx)).to_array();
                let s = gloss * ward(l, v, normal, tx, ty, 0.16, 0.16) * nl;
                albedo.map(|c| c / PI * nl + s)
            }
            Surface::Photo { albedo } => {
                // Lambert plus a faint sheen along u (a grain, a weave, a brushing): the lobe turns
                // with the sample, so the reference frames change with the table as real ones do.
                let s = PHOTO_SHEEN
                    * ward(l, v, up, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.18, 0.45)
                    * l[2];
                albedo.map(|c| c / PI * l[2] + s)
            }
            Surface::Chart { patch } => {
                let c = crate::colour::chart::references()[patch as usize].0;
                c.map(|c| c / PI * l[2])
            }
            Surface::Paint { base, flake } => {
                let coat = 0.007 * ward(l, v, up, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.07, 0.07);
                let diffuse = base.map(|c| c / PI);
                let glint = match flake {
                    Some((n, color)) => {
                        let h = halfway(l, v);
                        let a = dot(h, n).clamp(-1.0, 1.0).acos();
                        let g = 0.30 * (-(a / FLAKE_SIGMA).powi(2)).exp();
                        color.map(|c| c * g)
                    }
                    None => [0.0; 3],
                };
                [0, 1, 2].map(|c| (diffuse[c] + coat) * l[2] + glint[c] * l[2].sqrt())
            }
        };
        f.map(|c| c * PI)
    }

    /// The whole frame for one light as `camera` reads it ([`Self::seen_by`]), rows bottom first.
    pub fn frame_seen(
        &self,
        light: Vec3,
        camera: &crate::colour::spectral::SpectralCamera,
    ) -> Vec<Vec3> {
        let v = [0.0, 0.0, 1.0];
        (0..self.size * self.size)
            .into_par_iter()
            .map(|i| self.seen_by(i % self.size, i / self.size, light, v, camera))
            .collect()
    }

    /// The whole frame for one light, seen from straight above: linear RGB, rows bottom first.
    pub fn frame(&self, light: Vec3) -> Vec<Vec3> {
        let v = [0.0, 0.0, 1.0];
        (0..self.size * self.size)
            .into_par_iter()
            .map(|i| self.reflectance(i % self.size, i / self.size, light, v))
            .collect()
    }
}

/// The surface at sample coordinates (s, t) ∈ [0, 1)², t up.
fn surface_at(s: f64, t: f64) -> Surface {
    let grout =
        |a: f64| (a - 0.5).abs() < GROUT / 2.0 || !(GROUT / 2.0..=1.0 - GROUT / 2.0).contains(&a);
    if grout(s) || grout(t) {
        let n = value_noise(s * 180.0, t * 180.0, SEED ^ 7);
        return Surface::Grout {
            albedo: 0.03 + 0.03 * n,
        };
    }
    let (left, top) = (s < 0.5, t >= 0.5);
    match (left, top) {
        (true, true) => brushed(s, t),
        (false, true) => woven(s, t),
        (true, false) => printed(s, t),
        (false, false) => paint(s, t),
    }
}

fn brushed(s: f64, t: f64) -> Surface {
    // Four tiles inside the quadrant, separated by thin grout.
    let (ls, lt) = ((s * 4.0).fract(), ((t - 0.5) * 4.0).fract());
    if !(0.03..=0.97).contains(&ls) || !(0.03..=0.97).contains(&lt) {
        return Surface::Grout { albedo: 0.04 };
    }
    let tile = (s * 4.0) as u32 + 2 * (((t - 0.5) * 4.0) as u32).min(1);
    let brush = [0.0f64, 45.0, 90.0, 135.0][tile as usize % 4].to_radians();
    // Coordinate across the brush: streaks are constant along it.
    let across_coord = -s * brush.sin() + t * brush.cos();
    let along_coord = s * brush.cos() + t * brush.sin();
    let streak = value_noise(across_coord * 900.0, along_coord * 6.0, SEED ^ 11);
    let fine = value_noise(across_coord * 2600.0, along_coord * 14.0, SEED ^ 12);
    let k = 0.13 * (0.6 + 0.5 * streak + 0.2 * fine);
    Surface::Brushed {
        brush,
        spec: [0.91 * k, 0.92 * k, 0.94 * k],
        along: 0.10 + 0.03 * fine,
        across: 0.38 + 0.08 * streak,
        diffuse: 0.035 + 0.02 * streak,
    }
}

fn woven(s: f64, t: f64) -> Surface {
    let (gu, gv) = (s / WEAVE_PITCH, t / WEAVE_PITCH);
    let (i, j) = (gu.floor() as i64, gv.floor() as i64);
    let (fu, fv) = (gu - gu.floor(), gv - gv.floor());
    // Plain weave: the warp (along v, column i) is on top where i + j is even.
    let warp_on_top = (i + j).rem_euclid(2) == 0;
    let slub = value_noise(s * 60.0, t * 60.0, SEED ^ 21);
    let (across, along, thread_angle, color) = if warp_on_top {
        let shade = 0.85 + 0.3 * rand01(i, 0, SEED ^ 22);
        (fu, fv, PI / 2.0, [0.50 * shade, 0.06 * shade, 0.07 * shade])
    } else {
        let shade = 0.85 + 0.3 * rand01(0, j, SEED ^ 23);
        (fv, fu, 0.0, [0.62 * shade, 0.43 * shade, 0.10 * shade])
    };
    let color = color.map(|c| c * (0.9 + 0.2 * slub));
    // Across the thread its round cross-section tilts the normal by up to ±60°; along it, the thread
    // rises out of one crossing and dips into the next.
    let c = 2.0 * across - 1.0;
    let a = 2.0 * along - 1.0;
    let tilt_across = c * 60f64.to_radians();
    let tilt_along = a * 22f64.to_radians();
    let (dir, perp) = (
        [thread_angle.cos(), thread_angle.sin(), 0.0],
        [-thread_angle.sin(), thread_angle.cos(), 0.0],
    );
    let normal = normalize([
        perp[0] * tilt_across.sin() + dir[0] * tilt_along.sin(),
        perp[1] * tilt_across.sin() + dir[1] * tilt_along.sin(),
        tilt_across.cos() * tilt_along.cos(),
    ]);
    let tangent = normalize([
        dir[0] * tilt_along.cos(),
        dir[1] * tilt_along.cos(),
        -tilt_along.sin(),
    ]);
    // Fibres twist along the thread: faint diagonal stripes of darker fibre.
    let twist = 0.85 + 0.15 * ((across * 2.0 + along * 3.0) * PI * 2.0).sin();
    Surface::Thread {
        color: color.map(|c| c * twist),
        normal,
        tangent,
        occlusion: 1.0 - 0.6 * c * c * c * c,
    }
}

fn printed(s: f64, t: f64) -> Surface {
    let (ps, pt) = (s / 0.5, t / 0.5); // quadrant coordinates in [0, 1)
    let fibre = fbm(s * 90.0, t * 90.0, SEED ^ 31);
    let paper = [0.80, 0.77, 0.70].map(|c| c * (0.92 + 0.12 * fibre));
    let blue = [0.04, 0.16, 0.45];
    let red = [0.62, 0.07, 0.05];
    let black = [0.03, 0.03, 0.035];

    let mut ink: Option<Vec3> = None;
    // A checker strip near the top.
    if (0.80..0.92).contains(&pt) && (0.06..0.94).contains(&ps) {
        let k = ((ps - 0.06) / 0.11).floor() as i64 + ((pt - 0.80) / 0.06).floor() as i64;
        if k.rem_euclid(2) == 0 {
            ink = Some(black);
        }
    }
    // "abtf" in the middle, in the bitmap font (font y grows downward).
    let text = "abtf";
    let px = 0.84 / font::text_width(text, 1) as f64;
    let (tx0, ty_top) = (0.08, 0.72);
    if ps >= tx0 && pt <= ty_top {
        let fx = ((ps - tx0) / px).floor() as i64;
        let fy = ((ty_top - pt) / px).floor() as i64;
        let ch = fx / font::ADVANCE as i64;
        let gx = fx % font::ADVANCE as i64;
        if let Some(c) = text.chars().nth(ch as usize) {
            if fy < font::GLYPH_H as i64 && font::ink(c, gx as u32, fy as u32) {
                ink = Some(if ch % 2 == 0 { blue } else { red });
            }
        }
    }
    // A halftone ramp along the bottom: dots growing from left to right.
    if (0.06..0.28).contains(&pt) && (0.06..0.94).contains(&ps) {
        let cell = 0.035;
        let (cx, cy) = ((ps / cell).fract() - 0.5, (pt / cell).fract() - 0.5);
        let radius = 0.08 + 0.42 * (ps - 0.06) / 0.88;
        if cx * cx + cy * cy < radius * radius {
            ink = Some(if pt < 0.17 { red } else { blue });
        }
    }
    // Paper bump: the gradient of a noise field tilts the normal by a few degrees.
    let e = 1e-3;
    let h = |a: f64, b: f64| fbm(a * 70.0, b * 70.0, SEED ^ 32);
    let (dx, dy) = (
        (h(s + e, t) - h(s - e, t)) / (2.0 * e),
        (h(s, t + e) - h(s, t - e)) / (2.0 * e),
    );
    let bump = 0.0022;
    let normal = normalize([-dx * bump, -dy * bump, 1.0]);
    match ink {
        Some(c) => Surface::Print {
            albedo: c.map(|v| v * (0.95 + 0.1 * fibre)),
            normal,
            gloss: 0.05,
        },
        None => Surface::Print {
            albedo: paper,
            normal,
            gloss: 0.0,
        },
    }
}

fn paint(s: f64, t: f64) -> Surface {
    let mottle = fbm(s * 12.0, t * 12.0, SEED ^ 41);
    let base = [0.015, 0.045, 0.16].map(|c| c * (0.85 + 0.3 * mottle));
    let (gx, gy) = (s / FLAKE_CELL, t / FLAKE_CELL);
    let (ci, cj) = (gx.floor() as i64, gy.floor() as i64);
    let mut flake = None;
    // A flake's centre may sit in a neighbouring cell: look at the 3 × 3 block, keep the nearest hit.
    let mut best = f64::MAX;
    for dj in -1..=1 {
        for di in -1..=1 {
            let (i, j) = (ci + di, cj + dj);
            if rand01(i, j, SEED ^ 42) > 0.6 {
                continue;
            }
            let cx = i as f64 + rand01(i, j, SEED ^ 43);
            let cy = j as f64 + rand01(i, j, SEED ^ 44);
            let r = 0.22 + 0.18 * rand01(i, j, SEED ^ 45);
            let d2 = (gx - cx).powi(2) + (gy - cy).powi(2);
            if d2 < r * r && d2 < best {
                best = d2;
                let tilt = rand01(i, j, SEED ^ 46).sqrt() * 40f64.to_radians();
                let az = rand01(i, j, SEED ^ 47) * 2.0 * PI;
                let hue = rand01(i, j, SEED ^ 48);
                let color = if hue < 0.6 {
                    [1.0, 0.96, 0.86]
                } else if hue < 0.85 {
                    [0.70, 0.85, 1.0]
                } else {
                    [1.0, 0.75, 0.55]
                };
                flake = Some((tilted(tilt, az), color));
            }
        }
    }
    Surface::Paint {
        base: if flake.is_some() {
            scale(base, 0.5)
        } else {
            base
        },
        flake,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A photograph of a left-to-right luminance ramp as a temporary PNG.
    fn ramp_photo(dir: &Path) -> PathBuf {
        let path = dir.join("ramp.png");
        image::GrayImage::from_fn(64, 64, |x, _| image::Luma([(x * 4) as u8]))
            .save(&path)
            .unwrap();
        path
    }

    #[test]
    fn relief_shades_each_facet_by_where_the_light_stands() {
        let dir = tempfile::tempdir().unwrap();
        let flat = SampleModel::from_photo(&ramp_photo(dir.path()), 32).unwrap();
        let bumped = SampleModel::from_photo(&ramp_photo(dir.path()), 32)
            .unwrap()
            .with_relief(4.0)
            .unwrap();
        // Height rises with x: the facet faces −u, so a light from −u brightens it and one from +u
        // darkens it; flat, both are the same.
        let v = [0.0, 0.0, 1.0];
        let (st, ct) = 40f64.to_radians().sin_cos();
        let (from_minus_u, from_plus_u) = ([-st, 0.0, ct], [st, 0.0, ct]);
        let lum = |m: &SampleModel, l: Vec3| m.reflectance(16, 16, l, v).iter().sum::<f64>();
        assert!((lum(&flat, from_minus_u) - lum(&flat, from_plus_u)).abs() < 1e-6);
        assert!(lum(&bumped, from_minus_u) > 1.15 * lum(&bumped, from_plus_u));
        let n = bumped.normal(16, 16);
        assert!(n[0] < -0.1 && n[1].abs() < 1e-9 && (dot(n, n) - 1.0).abs() < 1e-12);
        // Straight from above, the tilted facet is darker than the flat one (its cosine is n_z, and its
        // sheen's peak moves away from the camera).
        let ratio = lum(&bumped, v) / lum(&flat, v);
        assert!(ratio < n[2], "{ratio} vs {}", n[2]);
        // A light below the sample's plane stays dark on any facet.
        assert_eq!(bumped.reflectance(16, 16, [0.99, 0.0, -0.1], v), [0.0; 3]);
        assert!(SampleModel::new(16).with_relief(f64::NAN).is_err());
        let err = SampleModel::from_photo(&dir.path().join("missing.png"), 16)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("missing.png"), "{err}");
    }

    #[test]
    fn the_local_frame_of_a_tilted_normal_is_a_rotation() {
        let n = normalize([0.3, -0.2, 0.9]);
        assert!((dot(to_local(n, n), [0.0, 0.0, 1.0]) - 1.0).abs() < 1e-12);
        let (a, b) = (normalize([0.5, 0.1, 0.7]), normalize([-0.2, 0.6, 0.4]));
        assert!((dot(to_local(n, a), to_local(n, b)) - dot(a, b)).abs() < 1e-12);
        assert_eq!(to_local([0.0, 0.0, 1.0], a), a);
    }

    #[test]
    fn the_sample_is_dark_below_the_horizon_and_bounded_above() {
        let m = SampleModel::new(48);
        let v = [0.0, 0.0, 1.0];
        for y in 0..48 {
            for x in 0..48 {
                assert_eq!(m.reflectance(x, y, [1.0, 0.0, -0.1], v), [0.0; 3]);
                let r = m.reflectance(x, y, tilted(0.6, 1.0), v);
                assert!(
                    r.iter().all(|c| c.is_finite() && *c >= 0.0 && *c < 4.0),
                    "{r:?}"
                );
            }
        }
    }

    #[test]
    fn brushed_metal_is_brighter_with_the_light_across_the_brush() {
        // Tile 0 (brush along u) sits near u = 0.12, v = 0.62.
        let m = SampleModel::new(256);
        let (x, y) = (31, 159);
        let v = [0.0, 0.0, 1.0];
        let along = m.reflectance(x, y, tilted(30f64.to_radians(), 0.0), v);
        let across = m.reflectance(x, y, tilted(30f64.to_radians(), PI / 2.0), v);
        assert!(across[0] > 3.0 * along[0], "{across:?} vs {along:?}");
    }
}
