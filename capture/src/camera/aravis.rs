//! GenICam machine-vision cameras (GigE Vision, USB3 Vision) through Aravis 0.8 — what a real rig uses.
//!
//! Opening a camera ([`AravisCamera::open`]):
//! - switches off everything that would make the samples non-linear or non-repeatable where the camera
//!   has it: `ExposureAuto`, `GainAuto`, `GammaEnable`, `LUTEnable`;
//! - picks the deepest linear pixel format the camera offers (see [`PREFERRED_FORMATS`]) unless one is
//!   asked for, so frames stay at the sensor's bit depth;
//! - arms a software trigger (`TriggerSelector=FrameStart`, `TriggerMode=On`, `TriggerSource=Software`)
//!   and starts a continuous acquisition with a few buffers queued: each [`Camera::capture`] then sets
//!   the exposure, fires one trigger and waits for that frame. Cameras without a software trigger fall
//!   back to one single-frame acquisition per capture (slower, same frames).
//!
//! Exposure: `ExposureTime` (or `ExposureTimeAbs` on older cameras) is set in µs, checked against the
//! camera's bounds first, and the value the camera *applied* (read back, rounded to whole µs — cameras
//! quantise exposure to line times) is what the [`Frame`] records.
//!
//! Pixel formats decoded (PFNC / GigE Vision names), all stored as linear u16 samples, top row first:
//!
//! | format | channels | bit depth | layout |
//! | --- | --- | --- | --- |
//! | Mono8 | 1 | 8 | one byte per pixel |
//! | Mono10, Mono12, Mono14, Mono16 | 1 | 10/12/14/16 | little-endian u16, LSB-aligned |
//! | Mono10p, Mono12p | 1 | 10/12 | PFNC LSB-first bit stream, no row padding |
//! | Mono10Packed, Mono12Packed | 1 | 10/12 | GigE Vision: 2 pixels in 3 bytes, the middle byte holds both low parts |
//! | RGB8 (RGB8Packed), BGR8 (BGR8Packed) | 3 | 8 | interleaved bytes (BGR reordered to RGB) |
//! | RGB10, RGB12, RGB16 (and BGR10, BGR12) | 3 | 10/12/16 | interleaved little-endian u16 |
//!
//! Bayer (colour-filter mosaic), YUV, planar, signed and 8-bit-with-alpha formats are refused with an
//! error that lists what the camera offers and what this backend decodes: a mosaic is not a linear RGB
//! image, and demosaicing belongs to a later processing step, not the camera.

use super::{Camera, Frame};
use crate::error::{CliError, Result};
use ::aravis::prelude::*;
use ::aravis::{Auto, BufferStatus};
use std::time::Duration;

/// Formats tried, in order, when none is asked for: the deepest linear one the camera offers wins.
pub const PREFERRED_FORMATS: [&str; 16] = [
    "Mono16",
    "Mono14",
    "Mono12",
    "Mono12p",
    "Mono12Packed",
    "Mono10",
    "Mono10p",
    "Mono10Packed",
    "RGB16",
    "RGB12",
    "RGB10",
    "RGB8",
    "RGB8Packed",
    "BGR8",
    "BGR8Packed",
    "Mono8",
];

/// How a pixel format's bytes become samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One byte per sample.
    U8,
    /// Little-endian u16 per sample, value in the low `bit_depth` bits.
    U16Le,
    /// PFNC "p" formats: samples of `bit_depth` bits packed LSB first into a continuous bit stream.
    PackedLsb,
    /// GigE Vision "Packed" formats: two samples in three bytes, high bits in bytes 0 and 2, the low
    /// bits of both in byte 1 (sample 0 in bits 0.., sample 1 in bits 4..).
    GevPacked,
}

/// A decodable pixel format: its PFNC code, channels, bit depth and layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleFormat {
    pub name: &'static str,
    pub code: u32,
    pub channels: u8,
    pub bit_depth: u8,
    pub layout: Layout,
    /// Three channels stored blue first.
    pub bgr: bool,
}

const fn fmt(
    name: &'static str,
    code: u32,
    channels: u8,
    bit_depth: u8,
    layout: Layout,
    bgr: bool,
) -> SampleFormat {
    SampleFormat {
        name,
        code,
        channels,
        bit_depth,
        layout,
        bgr,
    }
}

/// Every format this backend decodes (codes from the GenICam Pixel Format Naming Convention).
pub const SUPPORTED_FORMATS: [SampleFormat; 17] = [
    fmt("Mono8", 0x0108_0001, 1, 8, Layout::U8, false),
    fmt("Mono10", 0x0110_0003, 1, 10, Layout::U16Le, false),
    fmt("Mono12", 0x0110_0005, 1, 12, Layout::U16Le, false),
    fmt("Mono14", 0x0110_0025, 1, 14, Layout::U16Le, false),
    fmt("Mono16", 0x0110_0007, 1, 16, Layout::U16Le, false),
    fmt("Mono10p", 0x010A_0046, 1, 10, Layout::PackedLsb, false),
    fmt("Mono12p", 0x010C_0047, 1, 12, Layout::PackedLsb, false),
    fmt("Mono10Packed", 0x010C_0004, 1, 10, Layout::GevPacked, false),
    fmt("Mono12Packed", 0x010C_0006, 1, 12, Layout::GevPacked, false),
    fmt("RGB8", 0x0218_0014, 3, 8, Layout::U8, false),
    fmt("BGR8", 0x0218_0015, 3, 8, Layout::U8, true),
    fmt("RGB10", 0x0230_0018, 3, 10, Layout::U16Le, false),
    fmt("BGR10", 0x0230_0019, 3, 10, Layout::U16Le, true),
    fmt("RGB12", 0x0230_001A, 3, 12, Layout::U16Le, false),
    fmt("BGR12", 0x0230_001B, 3, 12, Layout::U16Le, true),
    fmt("RGB16", 0x0230_0033, 3, 16, Layout::U16Le, false),
    // GigE Vision 1.x spelling of RGB8 shares its code; listed so the name resolves.
    fmt("RGB8Packed", 0x0218_0014, 3, 8, Layout::U8, false),
];

impl SampleFormat {
    /// The format with PFNC code `code`.
    pub fn from_code(code: u32) -> Option<SampleFormat> {
        SUPPORTED_FORMATS.iter().copied().find(|f| f.code == code)
    }

    /// Bytes one frame of `width × height` takes in this format, or `None` on overflow.
    pub fn frame_bytes(&self, width: u32, height: u32) -> Option<usize> {
        let samples = (width as usize)
            .checked_mul(height as usize)?
            .checked_mul(self.channels as usize)?;
        match self.layout {
            Layout::U8 => Some(samples),
            Layout::U16Le => samples.checked_mul(2),
            Layout::PackedLsb | Layout::GevPacked => {
                Some(samples.checked_mul(self.bit_depth as usize)?.div_ceil(8))
            }
        }
    }

    /// Decodes one frame's bytes into `width × height × channels` linear samples (RGB order).
    pub fn decode(&self, bytes: &[u8], width: u32, height: u32) -> Result<Vec<u16>> {
        let need = self.frame_bytes(width, height).ok_or_else(|| {
            CliError::msg(format!(
                "a {width}×{height} {} frame is too large",
                self.name
            ))
        })?;
        if bytes.len() < need {
            return Err(CliError::msg(format!(
                "the camera sent {} bytes for a {width}×{height} {} frame, which needs {need}",
                bytes.len(),
                self.name
            )));
        }
        let bytes = &bytes[..need];
        let n = need_samples(width, height, self.channels);
        let mut out: Vec<u16> = match self.layout {
            Layout::U8 => bytes.iter().map(|&b| u16::from(b)).collect(),
            Layout::U16Le => bytes
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]))
                .collect(),
            Layout::PackedLsb => unpack_lsb(bytes, self.bit_depth, n),
            Layout::GevPacked => unpack_gev(bytes, self.bit_depth, n),
        };
        out.truncate(n);
        if self.layout == Layout::U16Le && self.bit_depth < 16 {
            let max = (1u16 << self.bit_depth) - 1;
            // Cameras put garbage in the unused high bits now and then; clamp rather than wrap.
            for v in &mut out {
                *v = (*v).min(max);
            }
        }
        if self.bgr {
            for px in out.chunks_exact_mut(3) {
                px.swap(0, 2);
            }
        }
        Ok(out)
    }
}

fn need_samples(width: u32, height: u32, channels: u8) -> usize {
    width as usize * height as usize * channels as usize
}

/// PFNC LSB-first bit stream of `bits`-bit samples.
fn unpack_lsb(bytes: &[u8], bits: u8, n: usize) -> Vec<u16> {
    let bits = bits as usize;
    let mask = (1u32 << bits) - 1;
    (0..n)
        .map(|i| {
            let bit = i * bits;
            let byte = bit / 8;
            let mut word = 0u32;
            for k in 0..3 {
                if let Some(&b) = bytes.get(byte + k) {
                    word |= u32::from(b) << (8 * k);
                }
            }
            ((word >> (bit % 8)) & mask) as u16
        })
        .collect()
}

/// GigE Vision MonoNPacked: per 3 bytes, sample 0 = B0 << (N−8) | low bits of B1, sample 1 =
/// B2 << (N−8) | B1 >> 4 (low bits).
fn unpack_gev(bytes: &[u8], bits: u8, n: usize) -> Vec<u16> {
    let low = bits - 8;
    let mask = (1u16 << low) - 1;
    let mut out = Vec::with_capacity(n + 1);
    for c in bytes.chunks(3) {
        let b0 = u16::from(c[0]);
        let b1 = u16::from(*c.get(1).unwrap_or(&0));
        out.push((b0 << low) | (b1 & mask));
        if let Some(&b2) = c.get(2) {
            out.push((u16::from(b2) << low) | ((b1 >> 4) & mask));
        }
    }
    out
}

/// What to open and how.
#[derive(Clone, Debug)]
pub struct AravisOptions {
    /// A pixel format by its GenICam name ("Mono12p"); `None` picks from [`PREFERRED_FORMATS`].
    pub pixel_format: Option<String>,
    /// How long to wait for a frame beyond its exposure time (transfer, trigger latency).
    pub frame_timeout: Duration,
    /// Use the software trigger when the camera has one (else one single-frame acquisition per frame).
    pub software_trigger: bool,
}

impl Default for AravisOptions {
    fn default() -> Self {
        AravisOptions {
            pixel_format: None,
            frame_timeout: Duration::from_secs(5),
            software_trigger: true,
        }
    }
}

/// Buffers queued on the stream.
const N_BUFFERS: usize = 4;

/// A GenICam camera opened through Aravis.
pub struct AravisCamera {
    camera: ::aravis::Camera,
    /// The running stream when software-triggered; `None` in single-frame mode.
    stream: Option<::aravis::Stream>,
    label: String,
    format: SampleFormat,
    payload: usize,
    exposure_bounds: (f64, f64),
    /// The last exposure asked for and the value the camera applied.
    exposure: Option<(u32, u32)>,
    options: AravisOptions,
}

fn arv<T>(r: std::result::Result<T, ::aravis::glib::Error>, what: &str) -> Result<T> {
    r.map_err(|e| CliError::with_source(what.to_string(), e))
}

impl AravisCamera {
    /// Opens camera `name` (a device id such as "Aravis-Fake-GV01", "Basler-21234567", or an IP
    /// address), or the first camera Aravis finds with `None`.
    pub fn open(name: Option<&str>, options: AravisOptions) -> Result<Self> {
        let who = name.map_or("the first GenICam camera".to_string(), |n| {
            format!("GenICam camera `{n}`")
        });
        let camera = ::aravis::Camera::new(name).map_err(|e| {
            CliError::with_source(
                format!(
                    "cannot open {who}: check that it is powered and connected (GigE: on this \
                     computer's subnet, no firewall on UDP 3956), that no other program (arv-viewer, \
                     the vendor's viewer) holds it, and list the cameras Aravis sees with \
                     `arv-tool-0.8` (Debian package aravis-tools-cli)"
                ),
                e,
            )
        })?;
        let id = camera
            .device_id()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| name.unwrap_or("?").to_string());
        let vendor = camera
            .vendor_name()
            .map(|s| s.to_string())
            .unwrap_or_default();
        let model = camera
            .model_name()
            .map(|s| s.to_string())
            .unwrap_or_default();

        // Nothing automatic, nothing non-linear.
        if camera.is_exposure_auto_available().unwrap_or(false) {
            arv(
                camera.set_exposure_time_auto(Auto::Off),
                &format!("cannot switch off ExposureAuto on {id}"),
            )?;
        }
        if camera.is_gain_auto_available().unwrap_or(false) {
            arv(
                camera.set_gain_auto(Auto::Off),
                &format!("cannot switch off GainAuto on {id}"),
            )?;
        }
        for feature in ["GammaEnable", "LUTEnable"] {
            if camera.is_feature_available(feature).unwrap_or(false) {
                arv(
                    camera.set_boolean(feature, false),
                    &format!("cannot switch off {feature} on {id} (frames would not be linear)"),
                )?;
            }
        }
        if !camera.is_exposure_time_available().unwrap_or(false) {
            return Err(CliError::msg(format!(
                "camera {id} has no ExposureTime feature: abtf needs to set exposure times"
            )));
        }

        let offered: Vec<String> = arv(
            camera.dup_available_pixel_formats_as_strings(),
            &format!("cannot list the pixel formats of {id}"),
        )?
        .into_iter()
        .map(|s| s.to_string())
        .collect();
        let decodable = || {
            SUPPORTED_FORMATS
                .iter()
                .map(|f| f.name)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let chosen = match &options.pixel_format {
            Some(want) => {
                if !offered.iter().any(|o| o == want) {
                    return Err(CliError::msg(format!(
                        "camera {id} does not offer pixel format {want}; it offers {}",
                        offered.join(", ")
                    )));
                }
                want.clone()
            }
            None => PREFERRED_FORMATS
                .iter()
                .find(|p| offered.iter().any(|o| o == *p))
                .map(|p| p.to_string())
                .ok_or_else(|| {
                    CliError::msg(format!(
                        "camera {id} offers no pixel format abtf decodes as linear samples: it \
                         offers {}; abtf decodes {} (Bayer mosaics are not supported: set the \
                         camera to a Mono format)",
                        offered.join(", "),
                        decodable()
                    ))
                })?,
        };
        arv(
            camera.set_pixel_format_from_string(&chosen),
            &format!("cannot set PixelFormat {chosen} on {id}"),
        )?;
        let code = arv(
            camera.pixel_format(),
            &format!("cannot read PixelFormat on {id}"),
        )?
        .raw();
        let format = SampleFormat::from_code(code).ok_or_else(|| {
            CliError::msg(format!(
                "camera {id} reports pixel format {chosen} (code {code:#010x}), which abtf cannot \
                 decode; abtf decodes {}",
                decodable()
            ))
        })?;

        let (_, _, w, h) = arv(camera.region(), &format!("cannot read the region of {id}"))?;
        let (width, height) = (w.max(0) as u32, h.max(0) as u32);
        if width == 0 || height == 0 {
            return Err(CliError::msg(format!(
                "camera {id} reports an empty image ({width}×{height})"
            )));
        }
        let payload = arv(
            camera.payload(),
            &format!("cannot read the payload size of {id}"),
        )? as usize;
        let need = format.frame_bytes(width, height).unwrap_or(usize::MAX);
        if payload < need {
            return Err(CliError::msg(format!(
                "camera {id} announces {payload}-byte frames, less than a {width}×{height} {} frame \
                 ({need} bytes)",
                format.name
            )));
        }
        let exposure_bounds = arv(
            camera.exposure_time_bounds(),
            &format!("cannot read the exposure range of {id}"),
        )?;

        let mut cam = AravisCamera {
            camera,
            stream: None,
            label: format!(
                "GenICam {} {} serial {id}{} {width}×{height} {} {}-bit",
                vendor.trim(),
                model.trim(),
                name.map_or(String::new(), |n| format!(" (opened as {n})")),
                format.name,
                format.bit_depth
            ),
            format,
            payload,
            exposure_bounds,
            exposure: None,
            options,
        };
        if cam.options.software_trigger && cam.camera.set_trigger("Software").is_ok() {
            cam.start_stream()?;
        } else {
            let _ = cam.camera.clear_triggers();
        }
        Ok(cam)
    }

    fn start_stream(&mut self) -> Result<()> {
        if self.camera.is_gv_device() {
            // Best effort: the largest packet the path carries (jumbo frames where the NIC has them).
            let _ = self.camera.gv_auto_packet_size();
        }
        let stream = arv(
            self.camera.create_stream(),
            &format!("cannot open a stream from {}", self.label),
        )?;
        for _ in 0..N_BUFFERS {
            stream.push_buffer(::aravis::Buffer::new_allocate(self.payload));
        }
        arv(
            self.camera
                .set_acquisition_mode(::aravis::AcquisitionMode::Continuous),
            &format!("cannot set AcquisitionMode Continuous on {}", self.label),
        )?;
        arv(
            self.camera.start_acquisition(),
            &format!("cannot start the acquisition on {}", self.label),
        )?;
        self.stream = Some(stream);
        Ok(())
    }

    /// The pixel format frames arrive in.
    pub fn format(&self) -> SampleFormat {
        self.format
    }

    /// Whether frames are taken by software trigger (else by single-frame acquisitions).
    pub fn is_triggered(&self) -> bool {
        self.stream.is_some()
    }

    /// Sets the exposure (when it changed) and returns the value the camera applied, in µs.
    fn set_exposure(&mut self, exposure_us: u32) -> Result<u32> {
        if let Some((asked, applied)) = self.exposure {
            if asked == exposure_us {
                return Ok(applied);
            }
        }
        let (lo, hi) = self.exposure_bounds;
        let want = f64::from(exposure_us);
        if want < lo.floor() || want > hi.ceil() {
            return Err(CliError::msg(format!(
                "exposure {exposure_us} µs is outside the range of {} ({lo:.0}–{hi:.0} µs)",
                self.label
            )));
        }
        arv(
            self.camera.set_exposure_time(want.clamp(lo, hi)),
            &format!(
                "cannot set the exposure to {exposure_us} µs on {}",
                self.label
            ),
        )?;
        let read = arv(
            self.camera.exposure_time(),
            &format!("cannot read the exposure back from {}", self.label),
        )?;
        let applied = read.round().clamp(0.0, f64::from(u32::MAX)) as u32;
        self.exposure = Some((exposure_us, applied));
        Ok(applied)
    }

    fn wait_us(&self, exposure_us: u32) -> u64 {
        u64::from(exposure_us) + self.options.frame_timeout.as_micros() as u64
    }

    fn timeout_error(&self, exposure_us: u32) -> CliError {
        CliError::msg(format!(
            "{} sent no frame within {} ms of the trigger (exposure {exposure_us} µs): check the \
             cable or network (GigE: packet size/MTU, a firewall dropping UDP, a busy link), that \
             no other program holds the camera, and that the camera is not waiting for a hardware \
             trigger; a slow link needs a longer frame timeout",
            self.label,
            self.wait_us(exposure_us) / 1000
        ))
    }

    fn frame_from(&self, buffer: &::aravis::Buffer, applied_us: u32) -> Result<Frame> {
        let status = buffer.status();
        if status != BufferStatus::Success {
            let hint = match status {
                BufferStatus::MissingPackets | BufferStatus::Timeout => {
                    ": packets were lost (GigE: use a dedicated NIC, enable jumbo frames, raise the \
                     socket receive buffer, or lower the packet size)"
                }
                BufferStatus::SizeMismatch => ": the frame did not fit the buffer (region changed?)",
                _ => "",
            };
            return Err(CliError::msg(format!(
                "{} delivered an incomplete frame ({status:?}){hint}",
                self.label
            )));
        }
        let code = buffer.image_pixel_format().raw();
        let format = SampleFormat::from_code(code).ok_or_else(|| {
            CliError::msg(format!(
                "{} sent a frame in pixel format {code:#010x}, which abtf cannot decode",
                self.label
            ))
        })?;
        let width = buffer.image_width().max(0) as u32;
        let height = buffer.image_height().max(0) as u32;
        let (ptr, len) = buffer.data();
        if ptr.is_null() {
            return Err(CliError::msg(format!(
                "{} delivered a frame without data",
                self.label
            )));
        }
        // SAFETY: Aravis owns `len` bytes at `ptr` for as long as `buffer` lives, which outlives this
        // borrow; nothing writes to a buffer that has been popped from the stream.
        let bytes = unsafe { std::slice::from_raw_parts(ptr as *const u8, len) };
        let data = format.decode(bytes, width, height)?;
        Ok(Frame {
            width,
            height,
            channels: format.channels,
            bit_depth: format.bit_depth,
            data,
            exposure_us: applied_us,
        })
    }
}

impl Camera for AravisCamera {
    fn describe(&self) -> String {
        self.label.clone()
    }

    /// Takes one frame at `exposure_us`; the frame records the exposure the camera applied.
    fn capture(&mut self, exposure_us: u32) -> Result<Frame> {
        let applied = self.set_exposure(exposure_us)?;
        let wait = self.wait_us(applied.max(exposure_us));
        match &self.stream {
            Some(stream) => {
                // A frame that arrived after an earlier timeout is stale: requeue it unread.
                while let Some(stale) = stream.try_pop_buffer() {
                    stream.push_buffer(stale);
                }
                arv(
                    self.camera.software_trigger(),
                    &format!("cannot fire the software trigger on {}", self.label),
                )?;
                let buffer = stream
                    .timeout_pop_buffer(wait)
                    .ok_or_else(|| self.timeout_error(exposure_us))?;
                let frame = self.frame_from(&buffer, applied);
                stream.push_buffer(buffer);
                frame
            }
            None => {
                let buffer = self.camera.acquisition(wait).map_err(|e| {
                    CliError::with_source(self.timeout_error(exposure_us).to_string(), e)
                })?;
                self.frame_from(&buffer, applied)
            }
        }
    }
}

impl Drop for AravisCamera {
    fn drop(&mut self) {
        if self.stream.is_some() {
            let _ = self.camera.stop_acquisition();
            let _ = self.camera.clear_triggers();
        }
        self.stream = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_preferred_formats_all_decode() {
        for name in PREFERRED_FORMATS {
            let known = SUPPORTED_FORMATS.iter().any(|f| f.name == name)
                || name == "BGR8Packed"
                || name == "RGB8Packed";
            assert!(known, "{name}");
        }
    }

    #[test]
    fn mono12p_unpacks_lsb_first() {
        // Samples 0xABC, 0x123: bytes BC, 3A, 12.
        let f = SampleFormat::from_code(0x010C_0047).unwrap();
        assert_eq!(f.frame_bytes(2, 1), Some(3));
        assert_eq!(f.decode(&[0xBC, 0x3A, 0x12], 2, 1).unwrap(), [0xABC, 0x123]);
        // An odd count ends mid-byte.
        assert_eq!(f.frame_bytes(3, 1), Some(5));
        let v = f.decode(&[0xBC, 0x3A, 0x12, 0xFF, 0x0F], 3, 1).unwrap();
        assert_eq!(v, [0xABC, 0x123, 0xFFF]);
    }

    #[test]
    fn mono10p_unpacks_four_samples_in_five_bytes() {
        let f = SampleFormat::from_code(0x010A_0046).unwrap();
        let samples = [0x3FFu16, 0x001, 0x155, 0x2AA];
        let mut bytes = [0u8; 5];
        for (i, s) in samples.iter().enumerate() {
            for b in 0..10 {
                if s >> b & 1 == 1 {
                    let bit = i * 10 + b;
                    bytes[bit / 8] |= 1 << (bit % 8);
                }
            }
        }
        assert_eq!(f.decode(&bytes, 4, 1).unwrap(), samples);
    }

    #[test]
    fn gige_vision_mono12packed_puts_the_low_nibbles_in_the_middle_byte() {
        // Samples 0xABC, 0x123: B0 = AB, B1 = (3 << 4) | C, B2 = 12.
        let f = SampleFormat::from_code(0x010C_0006).unwrap();
        assert_eq!(f.decode(&[0xAB, 0x3C, 0x12], 2, 1).unwrap(), [0xABC, 0x123]);
        let f10 = SampleFormat::from_code(0x010C_0004).unwrap();
        // Samples 0x2FD, 0x0C6: B0 = BF, B1 = (2 << 4) | 1, B2 = 31.
        assert_eq!(
            f10.decode(&[0xBF, 0x21, 0x31], 2, 1).unwrap(),
            [0x2FD, 0x0C6]
        );
    }

    #[test]
    fn unpacked_formats_are_little_endian_and_clamped_to_their_depth() {
        let f = SampleFormat::from_code(0x0110_0005).unwrap();
        assert_eq!(f.bit_depth, 12);
        assert_eq!(
            f.decode(&[0xFF, 0x0F, 0x00, 0xF0], 2, 1).unwrap(),
            [4095, 4095]
        );
        let bgr = SampleFormat::from_code(0x0218_0015).unwrap();
        assert_eq!(bgr.decode(&[1, 2, 3], 1, 1).unwrap(), [3, 2, 1]);
    }

    #[test]
    fn a_short_buffer_is_an_error_that_names_the_sizes() {
        let f = SampleFormat::from_code(0x0110_0007).unwrap();
        let e = f.decode(&[0; 7], 2, 2).unwrap_err().to_string();
        assert!(e.contains("7 bytes") && e.contains("needs 8"), "{e}");
    }
}
