//! `abtf`: assemble, inspect, validate, render and contact-sheet ABTF material files.

use abtf::{Compression, Interpolation, TexelFormat};
use abtf_capture::args::{AnglePair, Roi, SizeMm, SkyRgb};
use abtf_capture::assemble::{assemble, AssembleOptions, InputColor};
use abtf_capture::render::{render, RenderOptions, Shape};
use abtf_capture::synthesize::{synthesize, FrameFormat, Patch, SynthesizeOptions};
use abtf_capture::{contact_sheet, convert, diff, inspect, note, tile, validate, CliError};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// Writes to stdout through the locked handle and flushes it, so that a failure shows here and not in
/// an exit-time flush nobody checks. A closed pipe (`abtf inspect --json | head -c1`) returns the
/// [`StdoutClosed`] error, which ends the command quietly with status 0 (what coreutils do under
/// SIGPIPE); any other failure (a full disk behind `>`) is an error naming stdout. Expands to `?`: use
/// it in functions returning `Result<_, CliError>`.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        write!(stdout, $($t)*)
            .and_then(|()| stdout.flush())
            .map_err(stdout_error)?;
    }};
}
/// [`out!`] with a newline.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        writeln!(stdout, $($t)*)
            .and_then(|()| stdout.flush())
            .map_err(stdout_error)?;
    }};
}

/// The cause of the error [`out!`] returns when stdout is a closed pipe: `main` exits quietly with
/// status 0 instead of reporting it.
#[derive(Debug)]
struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the reader of stdout has gone")
    }
}

impl std::error::Error for StdoutClosed {}

/// A failed write to stdout as the command's error ([`StdoutClosed`] for a closed pipe).
fn stdout_error(e: std::io::Error) -> CliError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        CliError::with_source("stdout is closed", StdoutClosed)
    } else {
        CliError::with_source("cannot write to stdout", e)
    }
}

#[derive(Parser)]
#[command(
    name = "abtf",
    version,
    about = "ABTF measured materials: capture a sample on the rig or its simulator (scan, simulate, \
             rig-emulator, process, calibrate), build and convert .abtf files (assemble, synthesize, \
             convert, tile), check them (inspect, validate, diff, contact-sheet), preview them (render) \
             and plan what a scene loads (plan)"
)]
struct Cli {
    /// Show no progress bars.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write a material in another representation: raw layers (rgba8-srgb, rgba8, rgba16f), BC7 / BC6H blocks (bc7, bc7-srgb, bc6h) or a PCA
    /// with K basis functions and f16 or 8-bit coefficients (pca4-f16 … pca16-u8).
    Convert {
        /// The .abtf file to read.
        input: PathBuf,
        /// The .abtf file to write (written to a temporary name and renamed when complete).
        output: PathBuf,
        /// rgba8-srgb | rgba8 | rgba16f | bc7 | bc7-srgb | bc6h | pcaK-f16 | pcaK-u8 (K = 4, 8, 12,
        /// 16, … 64).
        #[arg(long)]
        representation: String,
        /// How hard the BC7 / BC6H encoder searches (to bc7 | bc7-srgb | bc6h).
        #[arg(long, value_enum, default_value_t = Quality::Default)]
        quality: Quality,
        /// Compression of each blob [default: none].
        #[arg(long, value_enum)]
        compress: Option<Compress>,
    },
    /// Build an .abtf file from captured images listed in a FRAMES.csv manifest.
    Assemble {
        /// The manifest: header `path,theta_deg,phi_deg`, one row per image, paths relative to its folder.
        #[arg(long)]
        manifest: PathBuf,
        /// The .abtf file to write (written to a temporary name and renamed when complete).
        #[arg(long)]
        out: PathBuf,
        /// How 8-bit images are encoded (16-bit and float images are always read as linear).
        #[arg(long, value_enum, default_value_t = Color::Srgb)]
        color: Color,
        /// Texel format stored in the file.
        #[arg(long, value_enum, default_value_t = Texel::Rgba8Srgb)]
        texel: Texel,
        /// How hard the BC7 / BC6H encoder searches (with --texel bc7 | bc7-srgb | bc6h).
        #[arg(long, value_enum, default_value_t = Quality::Default)]
        quality: Quality,
        /// Store a full mip chain per layer.
        #[arg(long)]
        mips: bool,
        /// Compression of each layer blob.
        #[arg(long, value_enum, default_value_t = Compress::None)]
        compress: Compress,
        /// Crop every image to X,Y,W,H pixels (X,Y = top-left corner, row 0 at the image's top).
        #[arg(long, value_name = "X,Y,W,H")]
        roi: Option<Roi>,
        /// Physical size of the (cropped) sample in millimetres [default: 100 mm wide, height by aspect].
        #[arg(long, value_name = "W,H")]
        size_mm: Option<SizeMm>,
        /// Sample name stored in the metadata [default: the output file's stem].
        #[arg(long)]
        name: Option<String>,
        /// Capture date (ISO 8601) stored in the metadata [default: none].
        #[arg(long)]
        capture_date: Option<String>,
    },
    /// Print what a file holds: size, texel format, grid, layers, compression, metadata.
    Inspect {
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Read every layer and mip and check every checksum; exit 1 naming the first bad part.
    Validate { file: PathBuf },
    /// Render a preview through the CPU reference evaluation.
    Render {
        file: PathBuf,
        /// Light direction THETA,PHI in degrees (plane: tangent frame; sphere: camera frame).
        #[arg(long, value_name = "THETA,PHI")]
        light: AnglePair,
        /// View direction THETA,PHI in degrees in the tangent frame (plane only).
        #[arg(long, value_name = "THETA,PHI", default_value = "0,0")]
        view: AnglePair,
        #[arg(long, value_enum, default_value_t = ShapeArg::Plane)]
        shape: ShapeArg,
        /// Picture width in pixels (a plane's height follows the sample's aspect; a sphere is square).
        #[arg(long, default_value_t = 512)]
        size: u32,
        /// Interpolation between measured light directions.
        #[arg(long, value_enum, default_value_t = Mode::Bilinear)]
        mode: Mode,
        /// Multiplies linear values before sRGB encoding.
        #[arg(long, default_value_t = 1.0)]
        exposure: f32,
        /// Add environment light from a sky of constant radiance R,G,B (linear), through the
        /// material's spherical-harmonics projection (what Unity's ABTF_SH_AMBIENT draws).
        #[arg(long, value_name = "R,G,B")]
        sky: Option<SkyRgb>,
        /// Draw an N × N surface of tiles (plane) or N tiles around the equator (sphere) [default:
        /// the plane shows the material once, the sphere 4 tiles]. A Wang atlas (abtf tile --method
        /// wang) is laid out tile by tile without repeats; other materials repeat.
        #[arg(long, value_name = "N")]
        tiles: Option<u32>,
        /// Stochastic hex tiling of a repeating material (Mikkelsen 2022; the ABTF_TILING_HEX keyword):
        /// every hex cell offsets the material by its own amount, blended, the same for every layer.
        #[arg(long)]
        stochastic: bool,
        /// The seed of the Wang layout or of the hex offsets (AbtfSurface's tiling seed).
        #[arg(long, default_value_t = 0)]
        seed: u32,
        /// The PNG to write (sRGB, 8-bit).
        #[arg(long)]
        out: PathBuf,
    },
    /// Which layers a scene can ever read (a superset), the remap a compacted upload needs, and the
    /// shader keywords it needs.
    Plan {
        file: PathBuf,
        /// The lights: key:theta=30,phi=45[,cone=5], orbit:theta=40[,cone=2], hemisphere,
        /// world:x=..,y=..,z=..[,cone=..]; several separated by `;` (angles in degrees).
        #[arg(long, value_name = "SPEC")]
        scene: String,
        /// The interpolation the scene draws with.
        #[arg(long, value_enum, default_value_t = Mode::Bilinear)]
        mode: Mode,
        /// How far (degrees) surface orientations stray from the nominal frame.
        #[arg(long, default_value_t = 0.0, value_name = "DEG")]
        normal_cone: f64,
        /// The scene does not need anisotropy: every light is looked up at the first azimuth.
        #[arg(long)]
        isotropic: bool,
        /// Views stay along the normal: no observer fall-off keyword.
        #[arg(long)]
        no_falloff: bool,
        /// Print one JSON object (layers, remap, keywords, bytes) instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Every layer as a labelled thumbnail on one picture (rows = θ rings, columns = φ, pole first).
    ContactSheet {
        file: PathBuf,
        /// The PNG to write (sRGB, 8-bit).
        #[arg(long)]
        out: PathBuf,
        /// Thumbnail width in pixels (height by aspect).
        #[arg(long, default_value_t = 96)]
        thumb: u32,
    },
    /// Compare two materials on the same grid: per-node and overall PSNR and max abs error (linear; a
    /// PCA through its reconstructed nodes).
    Diff {
        a: PathBuf,
        b: PathBuf,
        /// Write a heatmap of the per-texel RMS error over all layers (black = equal, white ≥ 0.05).
        #[arg(long, value_name = "OUT.png")]
        heatmap: Option<PathBuf>,
        /// Print one JSON object (with `psnr_db`, `max_abs`, per-layer figures) instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Measure the rig from a session of a target and write calibration.json for `abtf process
    /// --calibration`: the rotation centre from a calibration target (a flat, matte, high-contrast
    /// pattern), the camera's colour correction from a colour target (the ColorChecker Classic).
    #[cfg(feature = "registration")]
    Calibrate {
        /// The target's session folder.
        dir: PathBuf,
        /// Where to write the calibration (JSON, capture/SESSION.md); a calibration already there
        /// keeps what this target does not measure.
        #[arg(long)]
        out: PathBuf,
        /// A colour target: the chart's rectangle in the processed target, texels X,Y,W,H (X,Y the
        /// top-left corner) [default: found].
        #[arg(long, value_name = "X,Y,W,H")]
        chart: Option<Roi>,
        /// A colour target: the correction to store [default: matrix-3x3 or root-polynomial-2,
        /// whichever has the lower leave-one-out ΔE2000].
        #[arg(long, value_enum)]
        model: Option<abtf_capture::colour::correction::CorrectionModel>,
        /// A calibration target: the side of the square its four scale marks' centres lie on, mm, as
        /// measured on the print (a target whose marks are not found is then refused) [default: 90,
        /// the documented target's; without marks the centre is calibrated and the scale is not].
        #[arg(long, value_name = "MM")]
        mark_spacing_mm: Option<f64>,
        /// A colour target: a session of a white diffuse target (same LEDs and camera) whose per-LED
        /// flat fields correct the target as `abtf process --flat` corrects the samples — give it
        /// when the samples are processed with one (a vignetting lens or uneven LEDs otherwise read
        /// as colour).
        #[arg(long, value_name = "DIR")]
        flat: Option<PathBuf>,
        /// Print the measurement as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Register, correct and crop a raw session folder (capture/SESSION.md) into an .abtf file.
    #[cfg(feature = "registration")]
    Process {
        /// The session folder (session.json, journal.csv, frames/).
        dir: PathBuf,
        /// The .abtf file to write (written to a temporary name and renamed when complete).
        #[arg(long)]
        out: PathBuf,
        /// Registration model fitted by RANSAC to the tracked corners.
        #[arg(long, value_enum, default_value_t = RegModel::Similarity)]
        model: RegModel,
        /// How each frame is resampled (once) into the 0° frame.
        #[arg(long, value_enum, default_value_t = Resample::Lanczos4)]
        resample: Resample,
        /// Texel format stored in the file.
        #[arg(long, value_enum, default_value_t = Texel::Rgba16f)]
        texel: Texel,
        /// How hard the BC7 / BC6H encoder searches (with --texel bc7 | bc7-srgb | bc6h).
        #[arg(long, value_enum, default_value_t = Quality::Default)]
        quality: Quality,
        /// Store a full mip chain per layer.
        #[arg(long)]
        mips: bool,
        /// Compression of each layer blob.
        #[arg(long, value_enum, default_value_t = Compress::None)]
        compress: Compress,
        /// A calibration file (rotation centre, LED gains) instead of DIR/calibration.json.
        #[arg(long)]
        calibration: Option<PathBuf>,
        /// Store the rotation centre fitted from the registrations here, for later scans.
        #[arg(long, value_name = "FILE.json")]
        save_calibration: Option<PathBuf>,
        /// A session of a white diffuse target (same LEDs and camera): per-LED flat fields.
        #[arg(long, value_name = "DIR")]
        flat: Option<PathBuf>,
        /// Refine each rotation's registration with ECC (most accurate; seconds per rotation).
        #[arg(long)]
        refine_ecc: bool,
        /// Without a calibration, place each rotation by `turntable`: a turn about the fitted centre by
        /// the angle the rig reported (its encoder); or by `registered`: its own registration.
        #[arg(long, value_enum, default_value_t = PlaceBy::Turntable)]
        placement: PlaceBy,
        /// Warn when the geometry's uncertainty (a bound on how far frames may be misplaced over the
        /// ROI) exceeds this many pixels.
        #[arg(long, value_name = "PX", default_value_t = abtf_capture::geometry::DEFAULT_UNCERTAINTY_LIMIT_PX)]
        uncertainty_limit: f64,
    },
    /// Drive a rig over a serial port and journal every frame to a session folder (resumable).
    Scan {
        /// The rig controller's serial port (/dev/ttyUSB0, COM3, or the rig emulator's pty).
        #[arg(long)]
        port: String,
        /// The camera: aravis:[NAME], opencv:INDEX, opencv:PATH_OR_PIPELINE or folder:DIR.
        #[arg(long)]
        camera: String,
        /// Table angles, equally spaced from 0°.
        #[arg(long)]
        rotations: u32,
        /// Region of the 0° frame that becomes the material, X,Y,W,H pixels (row 0 at the top).
        #[arg(long, value_name = "X,Y,W,H")]
        roi: Roi,
        /// The session folder; the same command on the same folder resumes.
        #[arg(long)]
        session: PathBuf,
        /// Use this many LEDs spread along the arc [default: all].
        #[arg(long)]
        leds: Option<u32>,
        /// Exposure of every frame, microseconds.
        #[arg(long, default_value_t = 20_000)]
        exposure_us: u32,
        /// Further exposures of every LED frame, an HDR bracket merged where highlights clip (µs, comma list).
        #[arg(long, value_delimiter = ',', value_name = "US,US")]
        bracket_us: Vec<u32>,
        /// Dark frames taken at the start.
        #[arg(long, default_value_t = 4)]
        dark_frames: u32,
        /// Sensor counts per unit reflectance per µs (from a white-target measurement).
        #[arg(long, default_value_t = 1.0)]
        counts_per_unit_per_us: f64,
        /// LED intensity, fraction of the maximum.
        #[arg(long, default_value_t = 1.0)]
        intensity: f32,
        /// Physical size of the ROI in millimetres [default: 100 mm wide].
        #[arg(long, value_name = "W,H")]
        size_mm: Option<SizeMm>,
        /// How far the rig may report the table from where it was sent (its backlash), degrees; further
        /// off, the position is asked again and the scan stops if it is still off.
        #[arg(long, value_name = "DEG", default_value_t = abtf_capture::rig::client::POSITION_TOLERANCE_DEG)]
        position_tolerance: f64,
        #[command(flatten)]
        plate: Plate,
    },
    /// Run the real scan against the rig emulator and the simulated camera; write the session plus
    /// DIR/truth.abtf and DIR/truth.json.
    #[cfg(feature = "registration")]
    Simulate {
        /// The session folder; the same command on the same folder resumes.
        #[arg(long)]
        session: PathBuf,
        /// Table angles, equally spaced from 0°.
        #[arg(long, default_value_t = 12)]
        rotations: u32,
        /// Use this many LEDs spread along the 20-LED arc [default: all].
        #[arg(long)]
        leds: Option<u32>,
        /// Frame side in pixels.
        #[arg(long, default_value_t = 256)]
        size: u32,
        /// Comma list of noise, dark, vignetting, led-variation, saturation, ambient, backlash,
        /// camera-colour (or camera-colour=SENSOR, e.g. nikon-d5100), led-colour (or none).
        #[arg(long, default_value = "none")]
        effects: String,
        /// The rotation centre's offset from the image centre, pixels.
        #[arg(
            long,
            value_name = "DX,DY",
            default_value = "0,0",
            allow_hyphen_values = true
        )]
        centre_offset: String,
        #[arg(long, default_value_t = 1)]
        seed: u32,
        /// Rig faults, e.g. drop-bytes=0.01,insert-bytes=0.001,flip-bits=0.001,truncate=0.01,corrupt=0.02,
        /// delay-ms=50,disconnect-after=40,stall-at=3,misreport=2,led-fail=7 (capture/PROTOCOL.md §9).
        #[arg(long, default_value = "")]
        faults: String,
        /// Camera failures, FRAME:TIMES comma list: planned frame FRAME's first TIMES captures time out.
        #[arg(long, default_value = "", value_name = "FRAME:TIMES")]
        camera_faults: String,
        /// Region of the 0° frame, X,Y,W,H [default: a centred square of 45 % of the side].
        #[arg(long, value_name = "X,Y,W,H")]
        roi: Option<Roi>,
        /// Further exposures of every LED frame after the nominal 20 000 µs: an HDR bracket (µs, comma list).
        #[arg(long, value_delimiter = ',', value_name = "US,US")]
        bracket_us: Vec<u32>,
        /// Shoot a white diffuse target (reflectance 0.99) instead of the sample: a flat-field session
        /// for `abtf process --flat DIR`.
        #[arg(long)]
        white_target: bool,
        /// Scan this photograph (PNG, JPEG, TIFF; its central square) instead of the built-in sample:
        /// albedo from the photo, a diffuse surface with a faint sheen.
        #[arg(long, value_name = "IMAGE")]
        sample: Option<PathBuf>,
        /// Relief: a height field of H texel pitches per unit luminance, so shading turns with the
        /// light as on a real sample (0: flat; 2–6 is like gravel or coarse weave).
        #[arg(long, value_name = "H", default_value_t = 0.0)]
        relief: f64,
        /// The light each rotation is registered with: `arc`, the arc's lowest LED (its azimuth turns
        /// with the table, so relief biases registration), or `axis`, a ring light around the lens on
        /// the table's axis (docs/capture.md).
        #[arg(long, value_enum, default_value_t = ReferenceLight::Arc)]
        reference_light: ReferenceLight,
        #[command(flatten)]
        plate: Plate,
    },
    /// Run the rig emulator on a pseudo-terminal and print its port, until Ctrl-C (Unix only).
    #[cfg(unix)]
    RigEmulator {
        /// Rig faults (as for `simulate`).
        #[arg(long, default_value = "")]
        faults: String,
        #[arg(long, default_value_t = 0x5EED)]
        seed: u64,
        /// A fast table and short watchdog/duty windows (tests), instead of the production rig.
        #[arg(long)]
        fast: bool,
        /// Also make this path a symbolic link to the pty (e.g. /tmp/abtf-rig).
        #[arg(long)]
        link: Option<PathBuf>,
        /// The rig has a ring light around the lens: one more light, on the table's axis (elevation 0,
        /// the last index), that `scan` registers with.
        #[arg(long)]
        axis_light: bool,
    },
    /// Make a material cover a large surface: `--method wrap` joins its opposite borders by a
    /// minimum-error cut over an overlap band; `--method wang` builds 16 Wang tiles (a 4 × 4 atlas the
    /// renderer lays out without repeats). Cuts are chosen on features spanning the layers; every
    /// texel is a copy of a measured texel. Raw, BC and PCA files (a PCA keeps its basis).
    Tile {
        /// The .abtf file to read.
        input: PathBuf,
        /// The tile to write (written to a temporary name and renamed when complete).
        #[arg(long)]
        out: PathBuf,
        /// How to tile: wrap (a seamlessly wrapping tile, the band smaller per axis) or wang (16 Wang
        /// tiles, two edge colours per axis, in a 4 × 4 atlas).
        #[arg(long, value_enum, default_value_t = TileMethod::Wrap)]
        method: TileMethod,
        /// wrap: the overlap band in texels [default: chosen between ½ and 2 × ⅛ of the smaller side, at
        /// least 2, for borders that look like the inside].
        #[arg(long)]
        band: Option<u32>,
        /// wang: the tile side in texels, even [default: half the smaller side, a multiple of 8].
        #[arg(long)]
        tile: Option<u32>,
        /// wang: the number of tiles; 16 (every edge-colour combination of two colours per axis).
        #[arg(long, default_value_t = 16)]
        tiles: u32,
        /// wang: the seed of the region search and of the measured layout.
        #[arg(long, default_value_t = 1)]
        seed: u32,
        /// Print one JSON object (sizes, seam visibility and repetition before and after) instead of
        /// text.
        #[arg(long)]
        json: bool,
    },
    /// Write a synthetic anisotropic sample as DIR/frames/*.png plus DIR/frames.csv.
    Synthesize {
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Frame width and height in pixels.
        #[arg(long, default_value_t = 256)]
        size: u32,
        /// Number of θ rings, at (i + 0.5) · 90 / N degrees.
        #[arg(long, default_value_t = 8)]
        thetas: u32,
        /// Number of φ azimuths, at i · 360 / N degrees.
        #[arg(long, default_value_t = 12)]
        phis: u32,
        #[arg(long, value_enum, default_value_t = Format::Png16)]
        format: Format,
        /// One patch kind over the whole sample instead of the 2 × 2 board.
        #[arg(long, value_enum)]
        patch: Option<Patch>,
    },
}

/// What `scan` and `simulate` are told of the rig's geometry and of what is on the plate.
#[derive(clap::Args)]
struct Plate {
    /// Where the LED arc stands, degrees counter-clockwise from image +x seen from above (0: the arc
    /// runs along the 0° frame's +x; capture/SESSION.md).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    arc_azimuth: f64,
    /// The plate holds a calibration target — flat, matte, high contrast; `simulate` shoots a random
    /// speckle, replacing --sample and --relief — not a sample: the session `abtf calibrate` takes.
    /// Shoot it on the same rig (for `simulate`: with the sample session's own arguments, so the seed,
    /// centre and backlash are the same).
    #[arg(long, conflicts_with = "colour_target")]
    calibration_target: bool,
    /// The plate holds a colour target — the 24-patch ColorChecker Classic (capture/src/colour/chart.rs
    /// gives the layout); `simulate` shoots one, replacing --sample and --relief (add the effect
    /// camera-colour for a camera with a real camera's colour): the session `abtf calibrate` fits the
    /// camera's colour correction to.
    #[arg(long)]
    colour_target: bool,
    /// With --colour-target: the chart has this patch torn off (1–24 in chart order, row by row from
    /// dark skin; the chart's black frame shows through) — a damaged chart, which `abtf calibrate`
    /// refuses.
    #[arg(long, value_name = "N", requires = "colour_target", value_parser = clap::value_parser!(u32).range(1..=24))]
    missing_patch: Option<u32>,
    /// With --colour-target: the chart lies turned clockwise by 0, 90, 180 or 270 degrees (`abtf
    /// calibrate` finds how it lies from its colours).
    #[arg(long, value_name = "DEG", default_value_t = 0, requires = "colour_target", value_parser = chart_turn)]
    chart_turn: u32,
}

/// `--chart-turn`: 0, 90, 180 or 270.
fn chart_turn(s: &str) -> std::result::Result<u32, String> {
    s.parse::<u32>()
        .ok()
        .filter(|d| abtf_capture::colour::chart::Turn::from_degrees(*d).is_some())
        .ok_or_else(|| format!("`{s}` is not a quarter turn: give 0, 90, 180 or 270"))
}

impl Plate {
    fn target(&self) -> Option<abtf_capture::session::Target> {
        abtf_capture::session::Target::from_flags(self.calibration_target, self.colour_target)
    }
}

/// `abtf process --placement`.
#[derive(Clone, Copy, ValueEnum)]
enum PlaceBy {
    Turntable,
    Registered,
}

/// `abtf simulate --reference-light`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ReferenceLight {
    /// The arc's lowest LED (the production rig).
    Arc,
    /// A ring light around the lens, on the table's axis.
    Axis,
}

#[derive(Clone, Copy, ValueEnum)]
enum Color {
    /// 8-bit values are sRGB-encoded (decoded with the sRGB curve).
    Srgb,
    /// 8-bit values are linear (divided by 255).
    Linear,
}

#[derive(Clone, Copy, ValueEnum)]
enum Texel {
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
    fn storage(self) -> (TexelFormat, Option<abtf::BlockFormat>) {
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
enum TileMethod {
    /// One tile whose opposite borders join by a minimum-error cut.
    Wrap,
    /// A Wang tile set laid out without repeats.
    Wang,
}

/// `--quality` of the BC7 / BC6H encoder.
#[derive(Clone, Copy, ValueEnum)]
enum Quality {
    /// The fastest search (Intel's "very fast" settings).
    Fast,
    /// The balanced search ("basic").
    Default,
    /// The widest search ("slow"): best PSNR, several times slower.
    Slow,
}

impl Quality {
    fn block(self) -> abtf::BlockQuality {
        match self {
            Quality::Fast => abtf::BlockQuality::Fast,
            Quality::Default => abtf::BlockQuality::Default,
            Quality::Slow => abtf::BlockQuality::Slow,
        }
    }
}

#[cfg(feature = "registration")]
#[derive(Clone, Copy, ValueEnum)]
enum RegModel {
    /// Rotation + uniform scale + translation per rotation (the default; stable under lighting changes).
    Similarity,
    /// Full projective per rotation (overfits under changed lighting).
    Homography,
    /// One rotation centre shared by all rotations, one angle each (fitted jointly).
    Table,
}

#[cfg(feature = "registration")]
#[derive(Clone, Copy, ValueEnum)]
enum Resample {
    Linear,
    Lanczos4,
}

#[derive(Clone, Copy, ValueEnum)]
enum Compress {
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
enum ShapeArg {
    Plane,
    Sphere,
}

#[derive(Clone, Copy, ValueEnum)]
enum Mode {
    Nearest,
    Bilinear,
    CatmullRom,
}

impl Mode {
    fn interpolation(self) -> Interpolation {
        match self {
            Mode::Nearest => Interpolation::Nearest,
            Mode::Bilinear => Interpolation::Bilinear,
            Mode::CatmullRom => Interpolation::CatmullRom,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    /// 8-bit sRGB PNG.
    Png8,
    /// 16-bit linear PNG.
    Png16,
}

fn run(cli: Cli) -> Result<(), CliError> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Convert {
            input,
            output,
            representation,
            quality,
            compress,
        } => {
            let c = compress.map(Compression::from);
            let summary = convert::run(&input, &output, &representation, quality.block(), c)?;
            if !quiet {
                note!("{summary}");
            }
        }
        Command::Assemble {
            manifest,
            out,
            color,
            texel,
            quality,
            mips,
            compress,
            roi,
            size_mm,
            name,
            capture_date,
        } => {
            let (texel_format, block) = texel.storage();
            let done = assemble(&AssembleOptions {
                manifest,
                out: out.clone(),
                color: match color {
                    Color::Srgb => InputColor::Srgb,
                    Color::Linear => InputColor::Linear,
                },
                texel_format,
                block,
                block_quality: quality.block(),
                mips,
                compression: compress.into(),
                roi,
                size_mm,
                name,
                capture_date,
                quiet,
            })?;
            if !quiet {
                note!(
                    "wrote {}: {}×{}, {} layers",
                    out.display(),
                    done.width,
                    done.height,
                    done.layers
                );
            }
        }
        Command::Inspect { file, json } => {
            let report = inspect::inspect(&file)?;
            if json {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("the report serialises")
                );
            } else {
                out!("{}", report.to_text());
            }
        }
        Command::Plan {
            file,
            scene,
            mode,
            normal_cone,
            isotropic,
            no_falloff,
            json,
        } => {
            let opts = abtf_capture::plan::PlanOptions {
                scene,
                interpolation: mode.interpolation(),
                normal_cone_deg: normal_cone,
                isotropic,
                no_falloff,
            };
            let report = abtf_capture::plan::plan(&file, &opts)?;
            if json {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("the report serialises")
                );
            } else {
                out!("{}", report.to_text());
            }
        }
        Command::Validate { file } => {
            outln!("{}", validate::validate(&file, quiet)?.summary());
        }
        Command::Render {
            file,
            light,
            view,
            shape,
            size,
            mode,
            exposure,
            sky,
            tiles,
            stochastic,
            seed,
            out,
        } => {
            render(&RenderOptions {
                tiles,
                stochastic,
                seed,
                input: file,
                out,
                light,
                view,
                shape: match shape {
                    ShapeArg::Plane => Shape::Plane,
                    ShapeArg::Sphere => Shape::Sphere,
                },
                size,
                mode: mode.interpolation(),
                exposure,
                sky: sky.map(|s| s.0),
                quiet,
            })?;
        }
        Command::Diff {
            a,
            b,
            heatmap,
            json,
        } => {
            let report = diff::diff(&a, &b, heatmap.as_deref(), quiet)?;
            if json {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("the report serialises")
                );
            } else {
                out!("{}", report.to_text());
            }
        }
        Command::ContactSheet { file, out, thumb } => {
            contact_sheet::contact_sheet(&file, &out, thumb, quiet)?;
        }
        #[cfg(feature = "registration")]
        Command::Calibrate {
            dir,
            out,
            chart,
            model,
            mark_spacing_mm,
            flat,
            json,
        } => {
            use abtf_capture::calibrate::{calibrate, CalibrateOptions, Outcome};
            let outcome = calibrate(&CalibrateOptions {
                session: dir,
                out: out.clone(),
                chart: chart.map(|r| [r.x, r.y, r.width, r.height]),
                model,
                mark_spacing_mm,
                flat,
                quiet: quiet || json,
            })?;
            if json {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&outcome).expect("the report serialises")
                );
            } else if quiet {
            } else if let Outcome::Colour(c) = &outcome {
                note!(
                    "wrote {}: colour correction {} (leave-one-out ΔE2000 mean {:.2}, max {:.2}; \
                     fitted mean {:.2}, max {:.2})",
                    out.display(),
                    c.colour.model.name(),
                    c.colour.leave_one_out.mean_de2000,
                    c.colour.leave_one_out.max_de2000,
                    c.colour.fitted.mean_de2000,
                    c.colour.fitted.max_de2000
                );
                if c.chart_turn_deg != 0 {
                    note!(
                        "  the chart lies turned {}° clockwise from upright (found from its colours)",
                        c.chart_turn_deg
                    );
                }
                for k in &c.candidates {
                    note!(
                        "  {:<18} leave-one-out mean {:6.2} max {:6.2}   fitted mean {:6.2} max {:6.2}",
                        k.model.name(),
                        k.leave_one_out.mean_de2000,
                        k.leave_one_out.max_de2000,
                        k.fitted.mean_de2000,
                        k.fitted.max_de2000
                    );
                }
                for p in &c.colour.patches {
                    note!(
                        "  {:<22} ΔE2000 leave-one-out {:5.2}, fitted {:5.2}",
                        p.name,
                        p.de2000,
                        p.fitted_de2000
                    );
                }
            } else if let Outcome::Geometry(c) = &outcome {
                note!(
                    "wrote {}: rotation centre {:.3}, {:.3} px ± {:.3} px ({}; {} rotations of {}×{} \
                     frames)",
                    out.display(),
                    c.centre_px[0],
                    c.centre_px[1],
                    c.centre_uncertainty_px,
                    c.method,
                    c.rotations,
                    c.camera_px[0],
                    c.camera_px[1]
                );
                if let Some(s) = &c.scale {
                    note!(
                        "  pixel scale {:.5} mm/px ± {:.5} ({} rotations; scale marks {} mm apart, \
                         {:.1} px in radius)",
                        s.mm_per_px,
                        s.uncertainty_mm_per_px,
                        s.side_px.len(),
                        s.mark_spacing_mm,
                        s.mark_radius_px
                    );
                }
            }
        }
        #[cfg(feature = "registration")]
        Command::Process {
            dir,
            out,
            model,
            resample,
            texel,
            quality,
            mips,
            compress,
            calibration,
            save_calibration,
            flat,
            refine_ecc,
            uncertainty_limit,
            placement,
        } => {
            use abtf_capture::process::{process, ProcessOptions, Resampling};
            use abtf_capture::register::Model;
            let mut opts = ProcessOptions::new(dir, out.clone());
            opts.model = match model {
                RegModel::Similarity => Model::Similarity,
                RegModel::Homography => Model::Homography,
                RegModel::Table => Model::Table,
            };
            opts.resampling = match resample {
                Resample::Linear => Resampling::Linear,
                Resample::Lanczos4 => Resampling::Lanczos4,
            };
            (opts.texel_format, opts.block) = texel.storage();
            opts.block_quality = quality.block();
            opts.mips = mips;
            opts.compression = compress.into();
            opts.calibration = calibration;
            opts.save_calibration = save_calibration;
            opts.flat = flat;
            opts.refine_ecc = refine_ecc;
            opts.quiet = quiet;
            opts.uncertainty_limit_px = uncertainty_limit;
            opts.placement = match placement {
                PlaceBy::Turntable => abtf_capture::geometry::Placement::Turntable,
                PlaceBy::Registered => abtf_capture::geometry::Placement::Registered,
            };
            let done = process(&opts)?;
            if !quiet {
                let worst = done
                    .rotations
                    .iter()
                    .map(|r| r.residual_px)
                    .fold(0.0, f64::max);
                note!(
                    "wrote {}: {}×{}, {} layers; geometry from {}, rotation centre {:.2}, {:.2} px; \
                     uncertainty {} px ({}); worst corner scatter {worst:.3} px",
                    out.display(),
                    done.width,
                    done.height,
                    done.layers,
                    done.geometry,
                    done.centre_px[0],
                    done.centre_px[1],
                    abtf_capture::process::fmt_px(done.uncertainty.px),
                    done.uncertainty.method
                );
            }
            if let Some(w) = &done.warning {
                note!("warning: {w}");
            }
        }
        Command::Scan {
            port,
            camera,
            rotations,
            roi,
            session,
            leds,
            exposure_us,
            bracket_us,
            dark_frames,
            counts_per_unit_per_us,
            intensity,
            size_mm,
            position_tolerance,
            plate,
        } => {
            use abtf_capture::rig::{safety, Rig, RigOptions};
            use abtf_capture::scan::{open_camera, plan, scan, PlanOptions, ScanOptions};
            use abtf_capture::session::PlanRoi;
            safety::install_ctrlc_handler()
                .map_err(|e| CliError::with_source("cannot install the Ctrl-C handler", e))?;
            if !(position_tolerance.is_finite()
                && position_tolerance > 0.0
                && position_tolerance <= 10.0)
            {
                return Err(CliError::msg(format!(
                    "--position-tolerance {position_tolerance}: give the rig's backlash in degrees, more than 0 and at most 10"
                )));
            }
            let opts = RigOptions {
                position_tolerance_deg: position_tolerance,
                ..RigOptions::default()
            };
            let rig = Rig::open(&port, opts).map_err(|e| {
                CliError::with_source(format!("cannot talk to the rig on {port}"), e)
            })?;
            let mut cam = open_camera(&camera, exposure_us)?;
            roi.check(cam.info.width, cam.info.height)
                .map_err(CliError::msg)?;
            let name = session
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "sample".into());
            let plan = plan(
                rig.identity(),
                &cam.info,
                &PlanOptions {
                    name,
                    rotations,
                    leds,
                    exposure_us,
                    bracket_us,
                    dark_frames,
                    roi: PlanRoi {
                        x: roi.x,
                        y: roi.y,
                        width: roi.width,
                        height: roi.height,
                    },
                    counts_per_unit_per_us,
                    centre_px: None,
                    size_mm: size_mm.map(|s| [s.width, s.height]),
                    arc_azimuth_deg: plate.arc_azimuth,
                    target: plate.target(),
                },
            )?;
            let report = scan(
                &rig,
                cam.camera.as_mut(),
                cam.replays_frames,
                &plan,
                &session,
                &ScanOptions { intensity, quiet },
            )?;
            if !quiet {
                note!(
                    "{}: {} frames journaled ({} resumed, {} retaken)",
                    session.display(),
                    report.resumed_from + report.captured,
                    report.resumed_from,
                    report.retakes
                );
            }
        }
        #[cfg(feature = "registration")]
        Command::Simulate {
            session,
            rotations,
            leds,
            size,
            effects,
            centre_offset,
            seed,
            faults,
            roi,
            bracket_us,
            white_target,
            camera_faults,
            sample,
            relief,
            reference_light,
            plate,
        } => {
            use abtf_capture::camera::simulated::Effects;
            use abtf_capture::session::PlanRoi;
            use abtf_capture::simulate::{simulate, SimulateOptions};
            let offset = parse_pair(&centre_offset, "--centre-offset")?;
            let mut o = SimulateOptions::new(&session, rotations);
            o.leds = leds;
            o.size = size;
            o.effects = Effects::parse(&effects)?;
            o.centre_offset = offset;
            o.seed = seed;
            o.faults = faults
                .parse()
                .map_err(|e| CliError::with_source("--faults", e))?;
            o.roi = roi.map(|r| PlanRoi {
                x: r.x,
                y: r.y,
                width: r.width,
                height: r.height,
            });
            o.white_target = white_target;
            o.camera_failures = abtf_capture::simulate::parse_camera_failures(&camera_faults)?;
            o.sample = sample;
            o.relief = relief;
            o.axis_light = reference_light == ReferenceLight::Axis;
            o.arc_azimuth_deg = plate.arc_azimuth;
            o.calibration_target = plate.calibration_target;
            o.colour_target = plate.colour_target;
            o.chart = abtf_capture::colour::chart::ChartSetup {
                turn: abtf_capture::colour::chart::Turn::from_degrees(plate.chart_turn)
                    .expect("clap allows 0, 90, 180 and 270"),
                missing: plate.missing_patch.map(|n| n as usize - 1),
            };
            o.bracket_us = bracket_us;
            o.quiet = quiet;
            let done = simulate(&o)?;
            if !quiet {
                note!(
                    "{}: {} frames ({} resumed); truth in {}",
                    session.display(),
                    done.report.resumed_from + done.report.captured,
                    done.report.resumed_from,
                    done.truth_abtf.display()
                );
            }
        }
        #[cfg(unix)]
        Command::RigEmulator {
            faults,
            seed,
            fast,
            link,
            axis_light,
        } => {
            use abtf_capture::rig::{spawn_pty, EmulatorConfig};
            let faults = faults
                .parse()
                .map_err(|e| CliError::with_source("--faults", e))?;
            let base = if fast {
                EmulatorConfig::fast()
            } else {
                EmulatorConfig::default()
            };
            let base = if axis_light {
                base.with_axis_light()
            } else {
                base
            };
            let emu = spawn_pty(EmulatorConfig { seed, ..base }.with_faults(faults))
                .map_err(|e| CliError::with_source("cannot start the rig emulator", e))?;
            if let Some(link) = &link {
                let _ = std::fs::remove_file(link);
                std::os::unix::fs::symlink(emu.port_path(), link).map_err(|e| {
                    CliError::with_source(format!("cannot link {}", link.display()), e)
                })?;
            }
            // The emulator serves its port whether or not anyone reads this line (scripts may use
            // --link instead): a closed stdout is not a reason to stop it.
            {
                use std::io::Write as _;
                let mut stdout = std::io::stdout().lock();
                let printed =
                    writeln!(stdout, "{}", emu.port_path().display()).and_then(|()| stdout.flush());
                match printed {
                    Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                        return Err(stdout_error(e))
                    }
                    _ => {}
                }
            }
            let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let flag = stop.clone();
            ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst))
                .map_err(|e| CliError::with_source("cannot install the Ctrl-C handler", e))?;
            while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            if let Some(link) = &link {
                let _ = std::fs::remove_file(link);
            }
            emu.stop();
        }
        Command::Tile {
            input,
            out,
            method,
            band,
            tile: tile_texels,
            tiles,
            seed,
            json,
        } => {
            let report = match method {
                TileMethod::Wrap => {
                    if tile_texels.is_some() {
                        return Err(CliError::msg(
                            "--tile is the Wang tile side; --method wrap takes --band",
                        ));
                    }
                    tile::wrap(&input, &out, band, quiet || json)?
                }
                TileMethod::Wang => {
                    if band.is_some() {
                        return Err(CliError::msg(
                            "--band is the wrap overlap; --method wang takes --tile (the tile side)",
                        ));
                    }
                    if tiles != 16 {
                        return Err(CliError::msg(format!(
                            "--tiles {tiles}: this version builds the complete set of 16 Wang tiles \
                             (two edge colours per axis); the 8-tile stochastic subset is not built"
                        )));
                    }
                    tile::wang(&input, &out, tile_texels, seed, quiet || json)?
                }
            };
            if json {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("the report serialises")
                );
            } else if !quiet {
                note!("{}", report.to_text());
            }
        }
        Command::Synthesize {
            out,
            size,
            thetas,
            phis,
            format,
            patch,
        } => {
            let manifest = synthesize(&SynthesizeOptions {
                out,
                size,
                thetas,
                phis,
                patch,
                format: match format {
                    Format::Png8 => FrameFormat::Png8,
                    Format::Png16 => FrameFormat::Png16,
                },
                quiet,
            })?;
            if !quiet {
                note!("wrote {}", manifest.display());
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version print to stdout and succeed; a usage error is a user-facing error.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader has all it wanted (`| head`): nothing to report.
        Err(e) if is_stdout_closed(&e) => ExitCode::SUCCESS,
        Err(e) => {
            note!("error: {}", e.chain());
            ExitCode::from(1)
        }
    }
}

/// Whether `e` is [`out!`]'s error for a closed stdout.
fn is_stdout_closed(e: &CliError) -> bool {
    std::error::Error::source(e).is_some_and(|s| s.is::<StdoutClosed>())
}

/// "DX,DY" → two finite numbers.
#[cfg(feature = "registration")]
fn parse_pair(s: &str, what: &str) -> Result<(f64, f64), CliError> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| CliError::msg(format!("{what} {s:?}: expected two numbers DX,DY")))?;
    match v[..] {
        [a, b] if a.is_finite() && b.is_finite() => Ok((a, b)),
        _ => Err(CliError::msg(format!(
            "{what} {s:?}: expected two numbers DX,DY"
        ))),
    }
}
