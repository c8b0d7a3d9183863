//! Comma-separated command-line values: `--light 45,30`, `--roi 10,20,256,256`, `--size-mm 100,75`.
//! Each type parses with `FromStr`, so clap reports a bad value together with the flag it came from.

use abtf::{Compression, Interpolation, TexelFormat};
use clap::ValueEnum;
use std::str::FromStr;

fn numbers<const N: usize>(s: &str, what: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {what} ({N} comma-separated numbers), got {s:?}"
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{p:?} is not a number (in {what} {s:?})"))?;
    }
    Ok(out)
}

/// A direction as (θ, φ) in degrees: θ from the normal (or the view axis), φ counter-clockwise from +x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnglePair {
    pub theta_deg: f64,
    pub phi_deg: f64,
}

impl AnglePair {
    /// The unit vector: (sin θ cos φ, sin θ sin φ, cos θ).
    pub fn direction(&self) -> [f64; 3] {
        let (t, p) = (self.theta_deg.to_radians(), self.phi_deg.to_radians());
        [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
    }
}

impl FromStr for AnglePair {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let [theta_deg, phi_deg] = numbers::<2>(s, "THETA,PHI in degrees")?;
        if !(0.0..=180.0).contains(&theta_deg) {
            return Err(format!(
                "θ = {theta_deg}° is outside [0, 180] (θ > 90 is below the horizon)"
            ));
        }
        Ok(AnglePair { theta_deg, phi_deg })
    }
}

/// A sky's constant radiance, linear RGB, each ≥ 0 (`--sky 0.6,0.7,0.9`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyRgb(pub [f32; 3]);

impl FromStr for SkyRgb {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v = numbers::<3>(s, "R,G,B linear radiance")?;
        if v.iter().any(|c| !(0.0..=1e6).contains(c)) {
            return Err(format!("{s:?}: each channel must be in [0, 1e6]"));
        }
        Ok(SkyRgb(v.map(|c| c as f32)))
    }
}

/// A crop rectangle in pixels; (x, y) is the top-left corner in image coordinates (row 0 at the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Roi {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Roi {
    /// Checks that the rectangle lies inside a `w × h` image.
    pub fn check(&self, w: u32, h: u32) -> Result<(), String> {
        let right = self.x as u64 + self.width as u64;
        let bottom = self.y as u64 + self.height as u64;
        if right > w as u64 || bottom > h as u64 {
            return Err(format!(
                "--roi {},{},{},{} reaches to x = {right}, y = {bottom}, outside the {w}×{h} images \
                 — choose a rectangle inside the image",
                self.x, self.y, self.width, self.height
            ));
        }
        Ok(())
    }
}

impl FromStr for Roi {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v = numbers::<4>(s, "X,Y,W,H in pixels")?;
        if v.iter()
            .any(|&c| c < 0.0 || c.fract() != 0.0 || c > u32::MAX as f64)
        {
            return Err(format!("--roi {s:?}: X,Y,W,H must be whole pixels ≥ 0"));
        }
        let [x, y, width, height] = v.map(|c| c as u32);
        if width == 0 || height == 0 {
            return Err(format!(
                "--roi {s:?}: the width and height must be at least 1"
            ));
        }
        Ok(Roi {
            x,
            y,
            width,
            height,
        })
    }
}

/// Physical size of the sample in millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeMm {
    pub width: f64,
    pub height: f64,
}

impl FromStr for SizeMm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let [width, height] = numbers::<2>(s, "W,H in millimetres")?;
        if width <= 0.0 || height <= 0.0 {
            return Err(format!("--size-mm {s:?}: both sizes must be positive"));
        }
        Ok(SizeMm { width, height })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_and_rectangles_parse_and_bad_ones_say_why() {
        let a: AnglePair = "45, 30".parse().unwrap();
        assert_eq!((a.theta_deg, a.phi_deg), (45.0, 30.0));
        assert!("45".parse::<AnglePair>().unwrap_err().contains("2 comma"));
        assert!("200,0".parse::<AnglePair>().is_err());
        let r: Roi = "1,2,3,4".parse().unwrap();
        assert_eq!((r.x, r.y, r.width, r.height), (1, 2, 3, 4));
        assert!(r.check(4, 6).is_ok());
        assert!(r.check(3, 6).is_err());
        assert!("1,2,0,4".parse::<Roi>().is_err());
        assert!("1.5,2,3,4".parse::<Roi>().is_err());
        assert!("0,75".parse::<SizeMm>().is_err());
    }
}

// ---- Value types shared by several commands (the file commands in abtf-cli, the capture commands
// here): texel formats, compression, block quality, registration models, plate and target flags.
/// What `scan` and `simulate` are told of the rig's geometry and of what is on the plate.
#[derive(clap::Args)]
pub struct Plate {
    /// Where the LED arc stands, degrees counter-clockwise from image +x seen from above (0: the arc
    /// runs along the 0° frame's +x; capture/SESSION.md).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub arc_azimuth: f64,
    /// The plate holds a calibration target — flat, matte, high contrast; `simulate` shoots a random
    /// speckle, replacing --sample and --relief — not a sample: the session `abtf calibrate` takes.
    /// Shoot it on the same rig (for `simulate`: with the sample session's own arguments, so the seed,
    /// centre and backlash are the same).
    #[arg(long, conflicts_with = "colour_target")]
    pub calibration_target: bool,
    /// The plate holds a colour target — the 24-patch ColorChecker Classic (capture/model/src/colour/chart.rs
    /// gives the layout); `simulate` shoots one, replacing --sample and --relief (add the effect
    /// camera-colour for a camera with a real camera's colour): the session `abtf calibrate` fits the
    /// camera's colour correction to.
    #[arg(long)]
    pub colour_target: bool,
    /// With --colour-target: the chart has this patch torn off (1–24 in chart order, row by row from
    /// dark skin; the chart's black frame shows through) — a damaged chart, which `abtf calibrate`
    /// refuses.
    #[arg(long, value_name = "N", requires = "colour_target", value_parser = clap::value_parser!(u32).range(1..=24))]
    pub missing_patch: Option<u32>,
    /// With --colour-target: the chart lies turned clockwise by 0, 90, 180 or 270 degrees (`abtf
    /// calibrate` finds how it lies from its colours).
    #[arg(long, value_name = "DEG", default_value_t = 0, requires = "colour_target", value_parser = chart_turn)]
    pub chart_turn: u32,
}

/// `--view` of `scan` and `simulate`: the session filling in, in the browser, while it is scanned
/// (served by the `abtf` command line: abtf-cli's `view::live`).
#[derive(clap::Args, Clone, Debug, Default, PartialEq, Eq)]
pub struct LiveView {
    /// Show the session filling in, in the browser: the frames so far on a contact sheet and, once a
    /// rotation is complete, a relightable preview (`abtf view`'s page). After the scan the viewer
    /// stays up until Ctrl-C.
    #[arg(long)]
    pub view: bool,
    /// With --view: the viewer's port on 127.0.0.1 (0: a free one).
    #[arg(long, value_name = "PORT", default_value_t = 0, requires = "view")]
    pub view_port: u16,
    /// With --view: print the viewer's URL only; do not open a browser.
    #[arg(long, requires = "view")]
    pub view_no_open: bool,
}

/// `--chart-turn`: 0, 90, 180 or 270.
pub fn chart_turn(s: &str) -> std::result::Result<u32, String> {
    s.parse::<u32>()
        .ok()
        .filter(|d| crate::colour::chart::Turn::from_degrees(*d).is_some())
        .ok_or_else(|| format!("`{s}` is not a quarter turn: give 0, 90, 180 or 270"))
}

impl Plate {
    pub fn target(&self) -> Option<crate::session::Target> {
        crate::session::Target::from_flags(self.calibration_target, self.colour_target)
    }
}

/// `abtf process --placement`.
#[derive(Clone, Copy, ValueEnum)]
pub enum PlaceBy {
    Turntable,
    Registered,
}

/// `abtf simulate --reference-light`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReferenceLight {
    /// The arc's lowest LED (the production rig).
    Arc,
    /// A ring light around the lens, on the table's axis.
    Axis,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Color {
    /// 8-bit values are sRGB-encoded (decoded with the sRGB curve).
    Srgb,
    /// 8-bit values are linear (divided by 255).
    Linear,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Texel {
    /// 8-bit RGBA, RGB sRGB-encoded.
    #[value(name = "rgba8-srgb")]
    Rgba8Srgb,
    /// 8-bit RGBA, linear.
    #[value(name = "rgba8")]
    Rgba8,
    /// 16-bit float RGBA, linear (keeps values above 1).
    #[value(name = "rgba16f")]
    Rgba16f,
    /// BC7 blocks, linear (1 byte a texel; 8-bit colour).
    #[value(name = "bc7")]
    Bc7,
    /// BC7 blocks, RGB sRGB-encoded (1 byte a texel; 8-bit colour).
    #[value(name = "bc7-srgb")]
    Bc7Srgb,
    /// BC6H blocks, unsigned half floats (1 byte a texel; keeps values above 1).
    #[value(name = "bc6h")]
    Bc6h,
}

impl Texel {
    /// The texel format and, for BC7 / BC6H, the block format the writer stores.
    pub fn storage(self) -> (TexelFormat, Option<abtf::BlockFormat>) {
        use abtf::BlockFormat as B;
        let block = match self {
            Texel::Rgba8Srgb => return (TexelFormat::Rgba8Srgb, None),
            Texel::Rgba8 => return (TexelFormat::Rgba8Unorm, None),
            Texel::Rgba16f => return (TexelFormat::Rgba16Float, None),
            Texel::Bc7 => B::Bc7Unorm,
            Texel::Bc7Srgb => B::Bc7Srgb,
            Texel::Bc6h => B::Bc6hUfloat,
        };
        (block.decoded(), Some(block))
    }
}

/// `abtf tile --method`.
#[derive(Clone, Copy, ValueEnum)]
pub enum TileMethod {
    /// One tile whose opposite borders join by a minimum-error cut.
    Wrap,
    /// A Wang tile set laid out without repeats.
    Wang,
}

/// `--quality` of the BC7 / BC6H encoder.
#[derive(Clone, Copy, ValueEnum)]
pub enum Quality {
    /// The fastest search (Intel's "very fast" settings).
    Fast,
    /// The balanced search ("basic").
    Default,
    /// The widest search ("slow"): best PSNR, several times slower.
    Slow,
}

impl Quality {
    pub fn block(self) -> abtf::BlockQuality {
        match self {
            Quality::Fast => abtf::BlockQuality::Fast,
            Quality::Default => abtf::BlockQuality::Default,
            Quality::Slow => abtf::BlockQuality::Slow,
        }
    }
}

#[cfg(feature = "registration")]
#[derive(Clone, Copy, ValueEnum)]
pub enum RegModel {
    /// Rotation + uniform scale + translation per rotation (the default; stable under lighting changes).
    Similarity,
    /// Full projective per rotation (overfits under changed lighting).
    Homography,
    /// One rotation centre shared by all rotations, one angle each (fitted jointly).
    Table,
}

#[cfg(feature = "registration")]
#[derive(Clone, Copy, ValueEnum)]
pub enum Resample {
    Linear,
    Lanczos4,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Compress {
    None,
    Lz4,
    Zstd,
}

impl From<Compress> for Compression {
    /// The one mapping of `--compress` onto the writer's compression.
    fn from(c: Compress) -> Compression {
        match c {
            Compress::None => Compression::None,
            Compress::Lz4 => Compression::Lz4,
            Compress::Zstd => Compression::Zstd,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ShapeArg {
    Plane,
    Sphere,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Mode {
    Nearest,
    Bilinear,
    CatmullRom,
}

impl Mode {
    pub fn interpolation(self) -> Interpolation {
        match self {
            Mode::Nearest => Interpolation::Nearest,
            Mode::Bilinear => Interpolation::Bilinear,
            Mode::CatmullRom => Interpolation::CatmullRom,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    /// 8-bit sRGB PNG.
    Png8,
    /// 16-bit linear PNG.
    Png16,
}

/// "DX,DY" → two finite numbers.
#[cfg(feature = "registration")]
pub fn parse_pair(s: &str, what: &str) -> Result<(f64, f64), crate::CliError> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| crate::CliError::msg(format!("{what} {s:?}: expected two numbers DX,DY")))?;
    match v[..] {
        [a, b] if a.is_finite() && b.is_finite() => Ok((a, b)),
        _ => Err(crate::CliError::msg(format!(
            "{what} {s:?}: expected two numbers DX,DY"
        ))),
    }
}

/// How a material written from frames stores its layers, beside the texel format (whose default
/// differs by command): the flags `assemble` and `process` share.
#[derive(clap::Args, Clone, Copy)]
pub struct LayerStorage {
    /// How hard the BC7 / BC6H encoder searches (with --texel bc7 | bc7-srgb | bc6h).
    #[arg(long, value_enum, default_value_t = Quality::Default)]
    pub quality: Quality,
    /// Store a full mip chain per layer.
    #[arg(long)]
    pub mips: bool,
    /// Compression of each layer blob.
    #[arg(long, value_enum, default_value_t = Compress::None)]
    pub compress: Compress,
}
