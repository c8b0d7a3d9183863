//! Writing outputs: PNGs and text go through `abtf`'s one atomic writer ([`abtf::atomic_file`]): a
//! fresh temporary file next to the target, renamed into place, so a failed or interrupted run never
//! leaves a half-written file under the final name.

use crate::error::{Context, Result};
use crate::CliError;
use abtf::atomic_file::AtomicFile;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageBuffer, Pixel, PixelWithColorType};
use std::path::Path;

/// How hard the PNG encoder works.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PngEffort {
    /// Fast, larger files: intermediate frames.
    Fast,
    /// Slow, smallest files: pictures people keep (previews, contact sheets, README images).
    Small,
}

fn encoder<W: std::io::Write>(w: W, effort: PngEffort) -> PngEncoder<W> {
    let level = match effort {
        PngEffort::Fast => CompressionType::Fast,
        PngEffort::Small => CompressionType::Best,
    };
    PngEncoder::new_with_quality(w, level, FilterType::Adaptive)
}

/// `img` encoded as a PNG in memory (for a file that embeds it, as a .glb does, and writes it too).
pub fn png_bytes<P>(img: &ImageBuffer<P, Vec<P::Subpixel>>, effort: PngEffort) -> Vec<u8>
where
    P: Pixel + PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
{
    let mut out = Vec::new();
    img.write_with_encoder(encoder(&mut out, effort))
        .expect("encoding a PNG into memory cannot fail");
    out
}

/// Saves `img` as a PNG at `path` atomically (temp + rename).
pub fn save_png<P>(
    img: &ImageBuffer<P, Vec<P::Subpixel>>,
    path: &Path,
    effort: PngEffort,
) -> Result<()>
where
    P: Pixel + PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
{
    let mut out =
        AtomicFile::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut w = std::io::BufWriter::new(out.file());
    img.write_with_encoder(encoder(&mut w, effort))
        .and_then(|()| {
            w.into_inner()
                .map(|_| ())
                .map_err(|e| image::ImageError::from(e.into_error()))
        })
        .with_context(|| {
            format!(
                "cannot write {} (is the folder there and writable?)",
                path.display()
            )
        })?;
    out.commit()
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Linear → 8-bit sRGB, after multiplying by `exposure`; clamped.
pub fn srgb8(linear: f32, exposure: f32) -> u8 {
    let e = abtf::texel::linear_to_srgb(linear * exposure);
    (e * 255.0 + 0.5) as u8
}

/// Writes `bytes` to `path` atomically (see [`abtf::atomic_file`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    abtf::atomic_file::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes to stdout through the locked handle and flushes it, so that a failure shows here and not in
/// an exit-time flush nobody checks. A closed pipe (`abtf inspect --json | head -c1`) returns the
/// [`StdoutClosed`] error, which ends the command quietly with status 0 (what coreutils do under
/// SIGPIPE); any other failure (a full disk behind `>`) is an error naming stdout. Expands to `?`: use
/// it in functions returning `Result<_, CliError>`.
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        write!(stdout, $($t)*)
            .and_then(|()| stdout.flush())
            .map_err($crate::output::stdout_error)?;
    }};
}
/// [`out!`] with a newline.
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        writeln!(stdout, $($t)*)
            .and_then(|()| stdout.flush())
            .map_err($crate::output::stdout_error)?;
    }};
}

/// The cause of the error [`out!`] returns when stdout is a closed pipe: `main` exits quietly with
/// status 0 instead of reporting it.
#[derive(Debug)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the reader of stdout has gone")
    }
}

impl std::error::Error for StdoutClosed {}

/// A failed write to stdout as the command's error ([`StdoutClosed`] for a closed pipe).
pub fn stdout_error(e: std::io::Error) -> CliError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        CliError::with_source("stdout is closed", StdoutClosed)
    } else {
        CliError::with_source("cannot write to stdout", e)
    }
}

/// Whether `e` is [`out!`]'s error for a closed stdout (the command line then exits quietly, 0).
pub fn is_stdout_closed(e: &CliError) -> bool {
    std::error::Error::source(e).is_some_and(|s| s.is::<StdoutClosed>())
}

/// Prints a command's report on stdout: pretty JSON with `json`, else its text (`to_text`). A closed
/// stdout ends the command quietly ([`out!`]).
pub fn print_report<T: serde::Serialize>(
    report: &T,
    json: bool,
    to_text: impl FnOnce(&T) -> String,
) -> Result<()> {
    if json {
        crate::outln!(
            "{}",
            serde_json::to_string_pretty(report).expect("the report serialises")
        );
    } else {
        crate::out!("{}", to_text(report));
    }
    Ok(())
}
