//! Cameras, behind one trait: the simulated camera (coupled to the rig emulator's true state), a folder
//! of pre-shot frames, and — later — GenICam (Aravis) and OpenCV VideoCapture backends.
//!
//! Frames stay linear at the camera's bit depth (no gamma, no scaling to 8 bits), and each records the
//! exposure time it was taken with.

#[cfg(feature = "aravis")]
pub mod aravis;
pub mod folder;
pub mod simulated;
pub mod spec;
#[cfg(feature = "registration")]
pub mod videocapture;

use crate::error::Result;

/// One captured frame: linear sensor counts, rows top row first (the camera's own order; the
/// assembly step flips to ABTF's bottom-first order).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// 1 (mono) or 3 (RGB, interleaved).
    pub channels: u8,
    /// Significant bits per sample (8, 12, 16); samples are stored in u16 either way.
    pub bit_depth: u8,
    /// `width × height × channels` samples.
    pub data: Vec<u16>,
    /// Exposure time this frame was taken with, microseconds.
    pub exposure_us: u32,
}

impl Frame {
    /// The largest sample value the bit depth allows (the saturation level).
    pub fn max_value(&self) -> u16 {
        ((1u32 << self.bit_depth) - 1) as u16
    }

    /// Sample `c` of pixel (x, y), y = 0 at the top.
    pub fn get(&self, x: u32, y: u32, c: u8) -> u16 {
        self.data[((y * self.width + x) * self.channels as u32 + c as u32) as usize]
    }
}

/// A camera the scan can drive.
pub trait Camera: Send {
    /// What the camera is, for the session journal and the file's metadata ("simulated 512×512 16-bit").
    fn describe(&self) -> String;
    /// Takes one frame with the given exposure time in microseconds.
    fn capture(&mut self, exposure_us: u32) -> Result<Frame>;
}
