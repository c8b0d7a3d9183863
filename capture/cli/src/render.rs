//! `abtf render`: a preview picture through the CPU reference ([`abtf::Material::evaluate`]).
//!
//! - **Plane**: the sample fills the picture (u left → right, v bottom → top; picture row 0 is the top),
//!   lit and seen from fixed (θ, φ) directions in the sample's tangent frame.
//! - **Sphere**: an orthographic view of a unit sphere on a dark background. Camera frame: x right, y up,
//!   z toward the viewer; the light is a camera-space direction (θ from the view axis, φ
//!   counter-clockwise from +x). The material is mapped by longitude/latitude, tiled so that one tile
//!   keeps the sample's aspect at the equator.

use abtf::{sh, tiling, Interpolation, Material, Tiling};
use abtf_capture::args::AnglePair;
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::output::{save_png, srgb8, PngEffort};
use abtf_capture::progress::Progress;
use glam::{DMat3, DVec3, Vec3};
use image::RgbImage;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Which object is rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Plane,
    Sphere,
}

/// What `abtf render` was asked to do.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub input: PathBuf,
    pub out: PathBuf,
    pub light: AnglePair,
    /// Plane only: the view direction in tangent space (default straight down the normal).
    pub view: AnglePair,
    pub shape: Shape,
    /// Picture width in pixels (the plane's height follows the sample's aspect; the sphere is square).
    pub size: u32,
    pub mode: Interpolation,
    /// Multiplies linear values before sRGB encoding.
    pub exposure: f32,
    /// A sky of constant radiance (linear RGB) adding environment light through the material's SH
    /// projection (abtf::sh, what the Unity shaders' ABTF_SH_AMBIENT draws), or None: the light only.
    pub sky: Option<[f32; 3]>,
    /// Surface tiles: N × N on the plane, N around the sphere's equator (None: the plane shows the
    /// material once, the sphere [`SPHERE_TILES_AROUND`]).
    pub tiles: Option<u32>,
    /// Stochastic hex tiling ([`abtf::tiling::hex_taps`]) of a repeating material.
    pub stochastic: bool,
    /// Seed of the Wang layout / hex offsets.
    pub seed: u32,
    /// `input` is an `abtf fit` folder: render the fitted analytic material (its maps as written,
    /// [`crate::fit::read_maps`]) instead of a measured one.
    pub fit: bool,
    pub quiet: bool,
}

/// What a render evaluates: a measured material through the CPU reference, or a fitted analytic one.
trait Shading: Sync {
    /// Texels across and up (the plane's aspect, the sphere's tile aspect).
    fn size(&self) -> (u32, u32);
    /// Linear RGB at material coordinates (u, v) for unit tangent-space `light` and `view`.
    fn shade(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        mode: Interpolation,
    ) -> Result<[f32; 3]>;
}

impl Shading for Material {
    fn size(&self) -> (u32, u32) {
        (self.width(), self.height())
    }
    fn shade(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        mode: Interpolation,
    ) -> Result<[f32; 3]> {
        self.evaluate(u, v, light, view, mode)
            .context("evaluating the material")
    }
}

impl Shading for crate::fit::FittedMaps {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    /// The maps bilinearly filtered (repeating, texel centres at (i + ½) / width, as a GPU samples
    /// them), the normal renormalised, then the analytic BRDF (`abtf::analytic::reflectance`). The
    /// interpolation mode is the measured material's; a fitted one has no directions to blend.
    fn shade(
        &self,
        u: f32,
        v: f32,
        light: [f32; 3],
        view: [f32; 3],
        _: Interpolation,
    ) -> Result<[f32; 3]> {
        let t = self.sample(u, v);
        let r = abtf::analytic::reflectance(&t, light.map(f64::from), view.map(f64::from));
        Ok(r.map(|c| c as f32))
    }
}

/// Largest `--tiles`.
pub const MAX_TILES: u32 = 4096;

/// How surface points (tile units) become material samples: the file's tiling, or hex tiling.
struct Surface {
    tiling: Tiling,
    stochastic: bool,
    seed: u32,
}

impl Surface {
    /// The material coordinates and weights that make up surface point `p` (tile units); unused
    /// taps have weight 0 (no allocation per pixel).
    fn taps(&self, p: [f32; 2]) -> [([f32; 2], f32); 3] {
        if self.stochastic {
            tiling::hex_taps(p, self.seed)
        } else {
            let uv = self.tiling.material_uv(p, self.seed);
            [(uv, 1.0), (uv, 0.0), (uv, 0.0)]
        }
    }

    /// `f(u, v)` blended over the taps of surface point `p`.
    fn blend(
        &self,
        p: [f32; 2],
        mut f: impl FnMut(f32, f32) -> Result<[f32; 3]>,
    ) -> Result<[f32; 3]> {
        let mut acc = Vec3::ZERO;
        for (uv, w) in self.taps(p) {
            if w == 0.0 {
                continue;
            }
            acc += Vec3::from(f(uv[0], uv[1])?) * w;
        }
        Ok(acc.to_array())
    }
}

/// Largest picture side accepted, pixels.
pub const MAX_SIZE: u32 = 8192;
pub use crate::sphere::SPHERE_TILES_AROUND;
/// Sub-pixel samples per axis on the sphere (smooth silhouette).
const SPHERE_SUPERSAMPLE: u32 = 2;
/// Linear background behind the sphere.
const BACKGROUND: [f32; 3] = [0.008, 0.009, 0.011];

/// Renders and writes the picture; returns its size.
pub fn render(opts: &RenderOptions) -> Result<(u32, u32)> {
    if opts.size == 0 || opts.size > MAX_SIZE {
        return Err(CliError::msg(format!(
            "--size {} is outside 1..={MAX_SIZE} pixels",
            opts.size
        )));
    }
    if !(opts.exposure.is_finite() && opts.exposure >= 0.0) {
        return Err(CliError::msg(format!(
            "--exposure {} must be a finite number ≥ 0",
            opts.exposure
        )));
    }
    if opts.tiles.is_some_and(|n| n == 0 || n > MAX_TILES) {
        return Err(CliError::msg(format!(
            "--tiles {} is outside 1..={MAX_TILES}",
            opts.tiles.unwrap_or(0)
        )));
    }
    if opts.fit {
        if opts.sky.is_some() {
            return Err(CliError::msg(
                "--sky is for a measured material (its spherical-harmonics projection); a fitted one \
                 has none",
            ));
        }
        if opts.stochastic {
            return Err(CliError::msg(
                "--stochastic is for a measured material, not --fit",
            ));
        }
        let maps = crate::fit::read_maps(&opts.input)?;
        let surface = Surface {
            tiling: Tiling::Repeat,
            stochastic: false,
            seed: opts.seed,
        };
        let img = match opts.shape {
            Shape::Plane => render_plane(&maps, opts, &surface, None)?,
            Shape::Sphere => render_sphere(&maps, opts, &surface, None)?,
        };
        save_png(&img, &opts.out, PngEffort::Small)?;
        return Ok(img.dimensions());
    }
    let material = Material::open(&opts.input)
        .with_context(|| format!("cannot open {}", opts.input.display()))?;
    let tiling = material.file().tiling().clone();
    if opts.stochastic && tiling != Tiling::Repeat {
        return Err(CliError::msg(format!(
            "{} is a Wang tile atlas: it is laid out tile by tile (--tiles N); --stochastic is for \
             repeating materials",
            opts.input.display()
        )));
    }
    // Without --tiles a plane shows the file as stored (a Wang atlas as its atlas).
    let surface = Surface {
        tiling: if opts.tiles.is_some() || opts.shape == Shape::Sphere {
            tiling
        } else {
            Tiling::Repeat
        },
        stochastic: opts.stochastic,
        seed: opts.seed,
    };
    let sky = match opts.sky {
        None => None,
        Some(rgb) => {
            if !opts.quiet {
                abtf_capture::note!(
                    "projecting the material onto spherical harmonics (environment light)"
                );
            }
            let image = sh::project(&material, 0, |_, _| {})
                .context("projecting the material onto spherical harmonics")?;
            Some(Sky {
                image,
                probe: sh::unity_sh_constant(rgb),
                falloff: material.metadata().observer_falloff,
            })
        }
    };
    let img = match opts.shape {
        Shape::Plane => render_plane(&material, opts, &surface, sky.as_ref())?,
        Shape::Sphere => render_sphere(&material, opts, &surface, sky.as_ref())?,
    };
    save_png(&img, &opts.out, PngEffort::Small)?;
    Ok(img.dimensions())
}

/// The environment light of a render: the material's SH projection and the sky's probe.
struct Sky {
    image: sh::ShImage,
    probe: sh::UnitySh,
    falloff: abtf::ObserverFalloff,
}

impl Sky {
    /// The ambient term at (u, v) for a tangent frame (`to_tangent`: rows t, b, n in the render's
    /// space) and the tangent-space view, with the material's observer fall-off — as
    /// AbtfShadeAmbient draws it.
    fn ambient(&self, u: f32, v: f32, to_tangent: DMat3, view_ts: DVec3) -> Vec3 {
        let len = view_ts.length();
        let f = if len > 0.0 {
            self.falloff.factor(view_ts.z / len) as f32
        } else {
            0.0
        };
        // The core takes the frame's rows: the columns of the transpose.
        let frame = to_tangent.transpose().to_cols_array_2d();
        let a = sh::shade_ambient(&sh::sample(&self.image, u, v), &self.probe, frame);
        Vec3::from(a) * f
    }
}

/// Fills a `w × h` picture row by row in parallel; `pixel(col, row)` returns linear RGB.
fn shade<F>(w: u32, h: u32, exposure: f32, quiet: bool, pixel: F) -> Result<RgbImage>
where
    F: Fn(u32, u32) -> Result<[f32; 3]> + Sync,
{
    let progress = Progress::new(h as u64, "rows", quiet);
    let rows: Vec<Result<Vec<u8>>> = (0..h)
        .into_par_iter()
        .map(|row| {
            let mut out = Vec::with_capacity(w as usize * 3);
            for col in 0..w {
                let rgb = pixel(col, row)?;
                out.extend(rgb.map(|c| srgb8(c, exposure)));
            }
            progress.inc(1);
            Ok(out)
        })
        .collect();
    let mut buf = Vec::with_capacity(w as usize * h as usize * 3);
    for r in rows {
        buf.extend(r?);
    }
    progress.finish();
    Ok(RgbImage::from_raw(w, h, buf).expect("buffer sized to the picture"))
}

fn render_plane(
    m: &impl Shading,
    opts: &RenderOptions,
    surface: &Surface,
    sky: Option<&Sky>,
) -> Result<RgbImage> {
    let w = opts.size;
    let (mw, mh) = m.size();
    let h = ((opts.size as f64 * mh as f64 / mw as f64).round() as u32).max(1);
    let light = DVec3::from(opts.light.direction()).as_vec3().to_array();
    let view = DVec3::from(opts.view.direction()).as_vec3().to_array();
    let n = opts.tiles.unwrap_or(1) as f32;
    shade(w, h, opts.exposure, opts.quiet, |col, row| {
        // Surface point in tile units: the picture spans n × n tiles.
        let p = [
            (col as f32 + 0.5) / w as f32 * n,
            (1.0 - (row as f32 + 0.5) / h as f32) * n,
        ];
        surface.blend(p, |u, v| {
            let rgb = m.shade(u, v, light, view, opts.mode)?;
            Ok(match sky {
                None => rgb,
                Some(s) => {
                    let view_ts = DVec3::from(opts.view.direction());
                    (Vec3::from(rgb) + s.ambient(u, v, DMat3::IDENTITY, view_ts)).to_array()
                }
            })
        })
    })
}

fn render_sphere(
    m: &impl Shading,
    opts: &RenderOptions,
    surface: &Surface,
    sky: Option<&Sky>,
) -> Result<RgbImage> {
    let n = opts.size;
    let light = DVec3::from(opts.light.direction());
    // One tile spans 2π / tiles of longitude and must keep the sample's aspect at the equator.
    let tiles_u = opts.tiles.map_or(SPHERE_TILES_AROUND, |t| t as f64);
    let (mw, mh) = m.size();
    let tiles_v = tiles_u / 2.0 * mw as f64 / mh as f64;
    let ss = SPHERE_SUPERSAMPLE;
    shade(n, n, opts.exposure, opts.quiet, |col, row| {
        let mut acc = Vec3::ZERO;
        for sy in 0..ss {
            for sx in 0..ss {
                let fx = (col as f64 + (sx as f64 + 0.5) / ss as f64) / n as f64;
                let fy = (row as f64 + (sy as f64 + 0.5) / ss as f64) / n as f64;
                let (x, y) = (2.0 * fx - 1.0, 1.0 - 2.0 * fy);
                let r2 = x * x + y * y;
                let rgb = if r2 >= 1.0 {
                    BACKGROUND
                } else {
                    let z = (1.0 - r2).sqrt();
                    let normal = DVec3::new(x, y, z);
                    let lon = x.atan2(z);
                    let lat = y.clamp(-1.0, 1.0).asin();
                    let u = (tiles_u * (lon / (2.0 * PI) + 0.5)) as f32;
                    let v = (tiles_v * (lat / PI + 0.5)) as f32;
                    // ∂p/∂lon normalised; at the poles lon is undefined, any horizontal tangent will do.
                    let tangent = if x.abs() + z.abs() > 1e-9 {
                        DVec3::new(lon.cos(), 0.0, -lon.sin())
                    } else {
                        DVec3::X
                    };
                    let to_tangent = DMat3::from_rows(tangent, normal.cross(tangent), normal);
                    // The view looks down −z: toward the viewer is +z.
                    let view_ts = to_tangent * DVec3::Z;
                    surface.blend([u, v], |u, v| {
                        let lit = m.shade(
                            u,
                            v,
                            (to_tangent * light).as_vec3().to_array(),
                            view_ts.as_vec3().to_array(),
                            opts.mode,
                        )?;
                        Ok(match sky {
                            None => lit,
                            Some(s) => {
                                (Vec3::from(lit) + s.ambient(u, v, to_tangent, view_ts)).to_array()
                            }
                        })
                    })?
                };
                acc += Vec3::from(rgb);
            }
        }
        Ok((acc / (ss * ss) as f32).to_array())
    })
}
