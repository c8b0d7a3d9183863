//! OpenCV VideoCapture: UVC webcams (V4L2 on Linux, DirectShow/Media Foundation on Windows), GStreamer
//! pipelines, network streams and video files — for previews and cheap rigs.
//!
//! Frames are what the backend decodes: 8-bit (BGR turned into RGB, grey kept grey) with `bit_depth` 8,
//! or 16-bit where a backend delivers it. Webcams apply gamma and auto white balance of their own: such
//! frames are *not* linear sensor counts, and a material scanned this way is only as good as a preview.
//!
//! Exposure: for a device opened by number, each new exposure switches auto-exposure off and sets
//! `CAP_PROP_EXPOSURE`, whose unit is the driver's:
//! - V4L2 (Linux): `exposure_time_absolute` in 100 µs steps — abtf sends `round(µs / 100)`;
//! - DirectShow / Media Foundation (Windows): log2 of seconds — abtf sends `round(log2(µs / 10⁶))`;
//! - any other backend: left alone.
//!
//! A driver may round, clamp or ignore the value, and reports nothing reliable back, so a [`Frame`]
//! records the exposure *asked for*. After an exposure change the next frames still sitting in the
//! driver's queue were taken with the old one: [`SETTLE_FRAMES`] frames are dropped first. Files and
//! pipelines have no exposure; their frames record the value asked for too.

use super::{Camera, Frame};
use crate::error::{CliError, Context, Result};
use opencv::core::{Mat, CV_16U, CV_8U};
use opencv::prelude::*;
use opencv::videoio;

/// Frames dropped after an exposure change on a live device (they were exposed before the change).
pub const SETTLE_FRAMES: usize = 3;

/// A VideoCapture source.
pub struct VideoCaptureCamera {
    cap: videoio::VideoCapture,
    source: String,
    /// A device (by number): exposure is settable and there is no end of stream.
    live: bool,
    backend: String,
    frames: u64,
    exposure_us: Option<u32>,
}

impl VideoCaptureCamera {
    /// Opens video device `index` (`/dev/videoN` on Linux).
    pub fn open_index(index: i32) -> Result<Self> {
        let source = format!("video device {index}");
        let cap = videoio::VideoCapture::new(index, videoio::CAP_ANY)
            .with_context(|| format!("cannot open {source} with OpenCV"))?;
        Self::finish(cap, source, true)
    }

    /// Opens a video file, URL, or GStreamer pipeline (any source containing `!`; it must end in
    /// `appsink`).
    pub fn open_source(source: &str) -> Result<Self> {
        let api = if source.contains('!') {
            videoio::CAP_GSTREAMER
        } else {
            videoio::CAP_ANY
        };
        if api == videoio::CAP_ANY
            && !source.contains("://")
            && !std::path::Path::new(source).exists()
        {
            return Err(CliError::msg(format!(
                "cannot open video {source}: no such file"
            )));
        }
        let cap = videoio::VideoCapture::from_file(source, api)
            .with_context(|| format!("cannot open {source} with OpenCV"))?;
        Self::finish(cap, source.to_string(), false)
    }

    fn finish(cap: videoio::VideoCapture, source: String, live: bool) -> Result<Self> {
        if !cap.is_opened().unwrap_or(false) {
            let hint = if live {
                "check that the camera is plugged in, that this user may open it (Linux: the \
                 `video` group), and that no other program is using it"
            } else if source.contains('!') {
                "check the pipeline with gst-launch-1.0 and that it ends in appsink"
            } else {
                "OpenCV has no backend that reads it (a codec missing?)"
            };
            return Err(CliError::msg(format!(
                "OpenCV cannot open {source}: {hint}"
            )));
        }
        let backend = cap.get_backend_name().unwrap_or_else(|_| "?".into());
        Ok(VideoCaptureCamera {
            cap,
            source,
            live,
            backend,
            frames: 0,
            exposure_us: None,
        })
    }

    /// The OpenCV backend reading the source ("V4L2", "FFMPEG", "GSTREAMER", "CV_MJPEG", …).
    pub fn backend(&self) -> &str {
        &self.backend
    }

    /// Asks the driver for `exposure_us` in its own unit (see the module documentation).
    fn set_exposure(&mut self, exposure_us: u32) -> Result<()> {
        if self.exposure_us == Some(exposure_us) {
            return Ok(());
        }
        self.exposure_us = Some(exposure_us);
        if !self.live {
            return Ok(());
        }
        let (manual, value) = match self.backend.as_str() {
            // V4L2_EXPOSURE_MANUAL = 1.
            "V4L2" => (Some(1.0), (f64::from(exposure_us) / 100.0).round().max(1.0)),
            // Setting an exposure switches DirectShow / Media Foundation to manual by itself.
            "DSHOW" | "MSMF" => (None, (f64::from(exposure_us.max(1)) / 1e6).log2().round()),
            _ => return Ok(()),
        };
        // Drivers answer `false` for what they cannot do; a webcam without manual exposure still
        // takes pictures, so that is not an error.
        if let Some(manual) = manual {
            let _ = self.cap.set(videoio::CAP_PROP_AUTO_EXPOSURE, manual);
        }
        let _ = self.cap.set(videoio::CAP_PROP_EXPOSURE, value);
        for _ in 0..SETTLE_FRAMES {
            let _ = self.cap.grab();
        }
        Ok(())
    }
}

/// Turns a decoded OpenCV image (BGR / BGRA / grey, 8- or 16-bit) into a frame.
pub fn frame_from_mat(mat: &Mat, exposure_us: u32) -> Result<Frame> {
    let (rows, cols) = (mat.rows(), mat.cols());
    if rows <= 0 || cols <= 0 {
        return Err(CliError::msg("OpenCV returned an empty image"));
    }
    let owned;
    let mat = if mat.is_continuous() {
        mat
    } else {
        owned = mat.try_clone().context("cannot copy an OpenCV image")?;
        &owned
    };
    let in_ch = mat.channels() as usize;
    let depth = mat.depth();
    let bytes = mat.data_bytes().context("cannot read an OpenCV image")?;
    let samples: Vec<u16> = match depth {
        d if d == CV_8U => bytes.iter().map(|&b| u16::from(b)).collect(),
        d if d == CV_16U => bytes
            .chunks_exact(2)
            .map(|c| u16::from_ne_bytes([c[0], c[1]]))
            .collect(),
        _ => {
            return Err(CliError::msg(format!(
                "OpenCV returned an image of depth {depth}, neither 8- nor 16-bit unsigned"
            )))
        }
    };
    let bit_depth = if depth == CV_8U { 8 } else { 16 };
    let n = rows as usize * cols as usize;
    if samples.len() != n * in_ch {
        return Err(CliError::msg(format!(
            "OpenCV returned {} samples for a {cols}×{rows}×{in_ch} image",
            samples.len()
        )));
    }
    let (channels, data) = match in_ch {
        1 => (1, samples),
        3 | 4 => {
            let mut rgb = Vec::with_capacity(n * 3);
            for px in samples.chunks_exact(in_ch) {
                rgb.extend_from_slice(&[px[2], px[1], px[0]]);
            }
            (3, rgb)
        }
        c => {
            return Err(CliError::msg(format!(
                "OpenCV returned an image with {c} channels (expected 1, 3 or 4)"
            )))
        }
    };
    Ok(Frame {
        width: cols as u32,
        height: rows as u32,
        channels,
        bit_depth,
        data,
        exposure_us,
    })
}

impl Camera for VideoCaptureCamera {
    fn describe(&self) -> String {
        let w = self.cap.get(videoio::CAP_PROP_FRAME_WIDTH).unwrap_or(0.0);
        let h = self.cap.get(videoio::CAP_PROP_FRAME_HEIGHT).unwrap_or(0.0);
        format!(
            "OpenCV {} {} {w:.0}×{h:.0} (video frames, not linear sensor counts)",
            self.backend, self.source
        )
    }

    /// Reads the next frame; it records the exposure asked for (see the module documentation).
    fn capture(&mut self, exposure_us: u32) -> Result<Frame> {
        self.set_exposure(exposure_us)?;
        let mut mat = Mat::default();
        let got = self
            .cap
            .read(&mut mat)
            .with_context(|| format!("cannot read a frame from {}", self.source))?;
        if !got || mat.empty() {
            return Err(if self.live {
                CliError::msg(format!(
                    "{} stopped delivering frames after {}: was it unplugged or taken by another \
                     program?",
                    self.source, self.frames
                ))
            } else {
                CliError::msg(format!(
                    "{} has reached the end of its stream after {} frames",
                    self.source, self.frames
                ))
            });
        }
        self.frames += 1;
        frame_from_mat(&mat, exposure_us)
            .with_context(|| format!("frame {} of {}", self.frames, self.source))
    }
}
