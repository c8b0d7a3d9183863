//! The simulated camera: renders the synthetic sample ([`SampleModel`], known ground truth) as the rig's
//! camera would see it — lit by the active LED, turned with the table's *actual* angle about a rotation
//! centre that need not be the image centre — with only the sensor and lighting effects a scenario asks
//! for ([`Effects`]).
//!
//! Geometry: image x to the right, y down (row 0 at the top); the world's tangent frame has u along +x and
//! v along −y (up in the picture), z toward the camera. The LEDs sit on an arc at world azimuth 0° (+u)
//! unless [`SimulatedCamera::with_arc_azimuth`] puts it at α; LED elevation θ is measured from the
//! zenith (an LED at θ 0 is on the table's axis: a ring light). A table turned by R (counter-clockwise
//! seen from above) carries the sample with it, so in the sample's own frame the light arrives from
//! azimuth α − R.
//!
//! Determinism: every random draw is a hash of (seed, frame key, pixel, channel, purpose) — no running
//! generator — so the same scenario and seed give bit-identical frames, in any order and after a resume.

use super::{Camera, Frame};
use crate::colour::spectral::{Sensor, SpectralCamera};
use crate::error::{CliError, Result};
use abtf::LinearImage;
use abtf_model::{hash, SampleModel, Vec3};
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// The LED that is on: its index on the arc, its elevation θ from the zenith (degrees) and its relative
/// intensity in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LitLed {
    pub index: u32,
    pub elevation_deg: f64,
    pub intensity: f64,
}

/// What the simulated camera needs to know about the rig: its true state (from the emulator in a
/// simulated scan, fixed values in tests).
pub trait RigView: Send + Sync {
    /// The table's actual angle, degrees, counter-clockwise seen from above.
    fn table_angle_deg(&self) -> f64;
    /// The lit LED, or `None` when all LEDs are off.
    fn lit_led(&self) -> Option<LitLed>;
    /// The table's rotation centre in image pixels (x right, y down).
    fn centre_px(&self) -> (f64, f64);
}

/// A rig view with settable values (tests, and scenes without an emulator).
#[derive(Debug, Default)]
pub struct FixedRig {
    state: Mutex<FixedState>,
}

#[derive(Debug, Default)]
struct FixedState {
    angle_deg: f64,
    led: Option<LitLed>,
    centre_px: (f64, f64),
}

impl FixedRig {
    /// A rig at `angle_deg` with LED `led` = (index, elevation °, intensity) lit (or none).
    pub fn new(angle_deg: f64, led: Option<(u32, f64, f64)>, centre_px: (f64, f64)) -> Arc<Self> {
        let rig = Arc::new(FixedRig::default());
        rig.set_angle(angle_deg);
        rig.set_led(led);
        rig.state.lock().unwrap().centre_px = centre_px;
        rig
    }

    /// Moves the table to `angle_deg`.
    pub fn set_angle(&self, angle_deg: f64) {
        self.state.lock().unwrap().angle_deg = angle_deg;
    }

    /// Lights LED `led` (index, elevation, intensity), or switches all off with `None`.
    pub fn set_led(&self, led: Option<(u32, f64, f64)>) {
        self.state.lock().unwrap().led = led.map(|(index, elevation_deg, intensity)| LitLed {
            index,
            elevation_deg,
            intensity,
        });
    }
}

impl RigView for FixedRig {
    fn table_angle_deg(&self) -> f64 {
        self.state.lock().unwrap().angle_deg
    }
    fn lit_led(&self) -> Option<LitLed> {
        self.state.lock().unwrap().led
    }
    fn centre_px(&self) -> (f64, f64) {
        self.state.lock().unwrap().centre_px
    }
}

/// The opt-in effects (`--effects` names). With none, a frame is the exact reflectance × a fixed gain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Effects {
    /// `noise`: photon shot noise (Poisson, as a Gaussian of variance = counts) + read noise.
    pub noise: bool,
    /// `dark`: a dark offset with a fixed per-pixel pattern, present with the LEDs off too.
    pub dark: bool,
    /// `vignetting`: lens fall-off toward the image corners and the LED's non-uniform illumination.
    pub vignetting: bool,
    /// `led-variation`: each LED a few percent brighter or dimmer than nominal.
    pub led_variation: bool,
    /// `saturation`: a gain at which highlights clip at the sensor's full scale.
    pub saturation: bool,
    /// `ambient`: stray room light, independent of the LEDs.
    pub ambient: bool,
    /// `backlash`: the table reaches an angle a little off the commanded one (modelled by the rig
    /// emulator; the camera always renders the true angle).
    pub backlash: bool,
    /// `camera-colour`: the camera has a real camera's colour — every surface's spectrum under the
    /// rig's white LED through a real sensor's spectral sensitivities ([`crate::colour::spectral`])
    /// instead of exact Rec. 709; without it the camera is colorimetric. `camera-colour=NAME` picks
    /// the sensor ([`crate::colour::spectral::SENSORS`]); plain `camera-colour` is the default one.
    pub camera_colour: bool,
    /// The sensor `camera-colour` simulates.
    pub sensor: Sensor,
    /// `led-colour`: each LED's colour temperature a little off nominal (a few hundred kelvin; with
    /// `camera-colour`).
    pub led_colour: bool,
}

/// Every effect name, in documentation order.
pub const EFFECT_NAMES: [&str; 9] = [
    "noise",
    "dark",
    "vignetting",
    "led-variation",
    "saturation",
    "ambient",
    "backlash",
    "camera-colour",
    "led-colour",
];

impl Effects {
    /// Parses a comma list such as `noise,dark,backlash` (`""` or `none` for no effects;
    /// `camera-colour=NAME` for a camera of sensor NAME).
    pub fn parse(list: &str) -> Result<Effects> {
        let mut e = Effects::default();
        for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            if let Some(sensor) = name.strip_prefix("camera-colour=") {
                e.camera_colour = true;
                e.sensor = Sensor::from_name(sensor).map_err(CliError::msg)?;
                continue;
            }
            match name {
                "none" => {}
                "noise" => e.noise = true,
                "dark" => e.dark = true,
                "vignetting" => e.vignetting = true,
                "led-variation" => e.led_variation = true,
                "saturation" => e.saturation = true,
                "ambient" => e.ambient = true,
                "backlash" => e.backlash = true,
                "camera-colour" => e.camera_colour = true,
                "led-colour" => e.led_colour = true,
                other => {
                    return Err(CliError::msg(format!(
                        "unknown effect `{other}`; the effects are {}",
                        EFFECT_NAMES.join(", ")
                    )))
                }
            }
        }
        Ok(e)
    }
}

/// Sensor and scene constants of the simulation.
pub mod constants {
    /// Sensor bit depth.
    pub const BIT_DEPTH: u8 = 16;
    /// Counts per unit reflectance per microsecond of exposure, without `saturation`: a reflectance of
    /// 4 reaches full scale at [`NOMINAL_EXPOSURE_US`], so only rare specular peaks clip.
    pub const GAIN_PER_US: f64 = 65535.0 / 4.0 / NOMINAL_EXPOSURE_US as f64;
    /// With `saturation`, a reflectance of 0.5 reaches full scale: highlights clip.
    pub const SATURATING_GAIN_PER_US: f64 = 65535.0 / 0.5 / NOMINAL_EXPOSURE_US as f64;
    /// The exposure the gains are stated for, microseconds.
    pub const NOMINAL_EXPOSURE_US: u32 = 20_000;
    /// Mean dark offset, counts, and the amplitude of its fixed per-pixel pattern.
    pub const DARK_COUNTS: f64 = 96.0;
    pub const DARK_PATTERN_COUNTS: f64 = 12.0;
    /// Read noise, counts RMS.
    pub const READ_NOISE_COUNTS: f64 = 4.0;
    /// Stray light, in reflectance units (as if a diffuse light of this strength were always on).
    pub const AMBIENT: f64 = 0.01;
    /// Largest per-LED deviation from nominal intensity (± fraction).
    pub const LED_VARIATION: f64 = 0.05;
    /// Brightness change across the image width from the LED's non-uniform beam (fraction).
    pub const LED_BEAM_TILT: f64 = 0.06;
    /// Reflectance of the table top around the sample.
    pub const TABLE_ALBEDO: f64 = 0.04;
    /// Largest per-LED tilt of the pump against the phosphors with `led-colour`
    /// ([`crate::colour::spectral::white_led`]): about ±300 K.
    pub const LED_COLOUR_TILT: f64 = 0.05;
}

use constants::*;

/// A camera over the synthetic sample.
pub struct SimulatedCamera {
    model: Arc<SampleModel>,
    rig: Arc<dyn RigView>,
    effects: Effects,
    seed: u32,
    width: u32,
    height: u32,
    /// Side of the square sample in image pixels.
    sample_px: f64,
    frame_key: u64,
    /// A white diffuse target of this reflectance factor fills the plate instead of the sample.
    white: Option<f64>,
    /// Injected camera failures: (scheduled frame, how many captures of it fail in a row).
    failures: Vec<(u64, u32)>,
    /// Failed captures so far, per scheduled frame.
    failed: std::collections::HashMap<u64, u32>,
    /// The arc's lab azimuth α, degrees: a table at R sees the arc's light at α − R.
    arc_azimuth_deg: f64,
}

impl SimulatedCamera {
    /// A `width × height` camera seeing `model` as a square of `sample_px` pixels centred on the
    /// rotation centre.
    pub fn new(
        model: Arc<SampleModel>,
        rig: Arc<dyn RigView>,
        width: u32,
        height: u32,
        sample_px: f64,
        effects: Effects,
        seed: u32,
    ) -> Self {
        SimulatedCamera {
            model,
            rig,
            effects,
            seed,
            width,
            height,
            sample_px,
            frame_key: 0,
            white: None,
            failures: Vec::new(),
            failed: std::collections::HashMap::new(),
            arc_azimuth_deg: 0.0,
        }
    }

    /// The same camera on a rig whose arc stands at lab azimuth `deg` (counter-clockwise from image
    /// +x, seen from above) instead of 0°.
    pub fn with_arc_azimuth(mut self, deg: f64) -> Self {
        self.arc_azimuth_deg = deg;
        self
    }

    /// The same camera, failing like a real one mid-scan: each (frame, n) makes the first n captures
    /// of scheduled frame `frame` fail with a frame timeout. Positional, never timed, so a test sees the
    /// same failures on any machine.
    pub fn with_failures(mut self, failures: Vec<(u64, u32)>) -> Self {
        self.failures = failures;
        self
    }

    /// The same camera looking at a white diffuse target of reflectance factor `reflectance` that fills
    /// the whole frame (a flat-field session): Lambertian, cosine included, with every effect of the
    /// scenario still applied.
    pub fn with_white_target(mut self, reflectance: f64) -> Self {
        self.white = Some(reflectance);
        self
    }

    /// Sets the key the next frames' random draws derive from (the scan passes each scheduled frame's
    /// index, so a resumed scan reproduces the same noise).
    pub fn set_frame_key(&mut self, key: u64) {
        self.frame_key = key;
    }

    /// Every model texel's reflectance for a light `l` in the sample's frame, seen from above (rows
    /// bottom first): computed once per frame, then sampled by [`Self::reflectance_at`] — a frame has
    /// several pixels per texel and each pixel blends four texels.
    fn texel_reflectances(&self, l: Vec3, colour: Option<&SpectralCamera>) -> Vec<Vec3> {
        if self.white.is_some() {
            return Vec::new();
        }
        match colour {
            Some(camera) => self.model.frame_seen(l, camera),
            None => self.model.frame(l),
        }
    }

    /// With `camera-colour`: what the camera reads under LED `led` (its own colour with
    /// `led-colour`, a fixed draw per LED).
    fn spectral_camera(&self, led: u32) -> Option<SpectralCamera> {
        if !self.effects.camera_colour {
            return None;
        }
        let tilt = if self.effects.led_colour {
            LED_COLOUR_TILT * (2.0 * self.uniform_fixed(led, 0xC01) - 1.0)
        } else {
            0.0
        };
        Some(SpectralCamera::new(
            self.effects.sensor,
            &crate::colour::spectral::white_led(tilt),
        ))
    }

    /// Reflectance of the sample at sample coordinates (s, t) ∈ [0, 1)² (t up), bilinear between the
    /// model's texels (`texels`, from [`Self::texel_reflectances`] for the light `l` in the sample's
    /// frame); the table top outside the sample.
    ///
    /// `flat` is what the camera reads of a spectrally flat reflectance of 1 ([1, 1, 1] for a
    /// colorimetric camera): the white target and the table top are grey.
    fn reflectance_at(&self, s: f64, t: f64, l: Vec3, texels: &[Vec3], flat: Vec3) -> Vec3 {
        if let Some(rho) = self.white {
            return flat.map(|f| f * rho * l[2].max(0.0));
        }
        let n = self.model.size();
        if !(0.0..1.0).contains(&s) || !(0.0..1.0).contains(&t) {
            return flat.map(|f| f * TABLE_ALBEDO * l[2].max(0.0));
        }
        let x = s * n as f64 - 0.5;
        let y = t * n as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let clampi = |v: f64| (v.max(0.0) as u32).min(n - 1);
        let (xa, xb) = (clampi(x0), clampi(x0 + 1.0));
        let (ya, yb) = (clampi(y0), clampi(y0 + 1.0));
        let r = |x: u32, y: u32| texels[(y * n + x) as usize];
        let (a, b, c, d) = (r(xa, ya), r(xb, ya), r(xa, yb), r(xb, yb));
        [0, 1, 2].map(|i| {
            let bottom = a[i] + (b[i] - a[i]) * fx;
            let top = c[i] + (d[i] - c[i]) * fx;
            bottom + (top - bottom) * fy
        })
    }

    /// Sample coordinates (s, t) seen at image position (x, y) (pixels, y down) with the table at
    /// `angle_deg` about `centre`.
    fn sample_coords(&self, x: f64, y: f64, angle_deg: f64, centre: (f64, f64)) -> (f64, f64) {
        let (du, dv) = (x - centre.0, centre.1 - y);
        // Undo the table's turn: rotate by −R.
        let (sin, cos) = (-angle_deg).to_radians().sin_cos();
        let (su, sv) = (cos * du - sin * dv, sin * du + cos * dv);
        (0.5 + su / self.sample_px, 0.5 + sv / self.sample_px)
    }

    /// The perfectly aligned, noise-free truth for a light `light` given in the sample's frame (unit,
    /// tangent space): the region `roi` = (x, y, w, h) of the table-at-0° image, linear reflectance,
    /// rows bottom first — what `abtf process` should reconstruct.
    pub fn truth(&self, light: Vec3, roi: (u32, u32, u32, u32)) -> LinearImage {
        let centre = self.rig.centre_px();
        let (rx, ry, rw, rh) = roi;
        let model = self.texel_reflectances(light, None);
        let texels = (0..rw * rh)
            .into_par_iter()
            .map(|i| {
                let (col, row_from_bottom) = (i % rw, i / rw);
                let x = (rx + col) as f64 + 0.5;
                let y = (ry + rh - 1 - row_from_bottom) as f64 + 0.5;
                let (s, t) = self.sample_coords(x, y, 0.0, centre);
                let r = self.reflectance_at(s, t, light, &model, [1.0; 3]);
                [r[0] as f32, r[1] as f32, r[2] as f32, 1.0]
            })
            .collect();
        LinearImage {
            width: rw,
            height: rh,
            texels,
        }
    }

    fn gaussian(&self, pixel: u32, channel: u32, purpose: u32) -> f64 {
        let k = (self.frame_key as u32) ^ ((self.frame_key >> 32) as u32).rotate_left(13);
        let a = hash(pixel, channel * 16 + purpose, self.seed ^ k);
        let b = hash(
            pixel ^ 0x5bd1_e995,
            channel * 16 + purpose + 8,
            self.seed ^ k,
        );
        let u1 = (a as f64 + 1.0) / 4_294_967_297.0;
        let u2 = b as f64 / 4_294_967_296.0;
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    fn uniform_fixed(&self, a: u32, b: u32) -> f64 {
        hash(a, b, self.seed) as f64 / 4_294_967_296.0
    }
}

impl Camera for SimulatedCamera {
    fn describe(&self) -> String {
        format!(
            "simulated {}×{} {}-bit RGB camera (seed {})",
            self.width, self.height, BIT_DEPTH, self.seed
        )
    }

    fn capture(&mut self, exposure_us: u32) -> Result<Frame> {
        if exposure_us == 0 {
            return Err(CliError::msg("an exposure time of 0 µs gives no image"));
        }
        let key = self.frame_key;
        if let Some(&(_, times)) = self.failures.iter().find(|(k, _)| *k == key) {
            let n = self.failed.entry(key).or_insert(0);
            if *n < times {
                *n += 1;
                return Err(CliError::msg(format!(
                    "simulated camera sent no frame within its timeout (injected failure {n} of {times} \
                     for frame {key})"
                )));
            }
        }
        let angle = self.rig.table_angle_deg();
        let centre = self.rig.centre_px();
        let led = self.rig.lit_led();
        let e = self.effects;
        let gain = if e.saturation {
            SATURATING_GAIN_PER_US
        } else {
            GAIN_PER_US
        } * exposure_us as f64;
        // The light in the sample's frame: the arc is at world azimuth α, the sample turned by R.
        let light = led.map(|led| {
            let (st, ct) = led.elevation_deg.to_radians().sin_cos();
            let (sp, cp) = (self.arc_azimuth_deg - angle).to_radians().sin_cos();
            let mut strength = led.intensity;
            if e.led_variation {
                strength *=
                    1.0 + LED_VARIATION * (2.0 * self.uniform_fixed(led.index, 0x1ED) - 1.0);
            }
            ([st * cp, st * sp, ct], strength)
        });
        let (w, h) = (self.width, self.height);
        let half_diag = ((w * w + h * h) as f64).sqrt() / 2.0;
        let max = ((1u32 << BIT_DEPTH) - 1) as f64;
        let colour = led.and_then(|led| self.spectral_camera(led.index));
        let flat = colour.as_ref().map_or([1.0; 3], |c| c.flat);
        let model = light.map_or_else(Vec::new, |(l, _)| {
            self.texel_reflectances(l, colour.as_ref())
        });
        let this = &*self;
        let model = &model;
        let data: Vec<u16> = (0..w * h)
            .into_par_iter()
            .flat_map_iter(|i| {
                let (px, py) = (i % w, i / w);
                let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
                let mut value = [0.0f64; 3];
                if let Some((l, strength)) = light {
                    let (s, t) = this.sample_coords(x, y, angle, centre);
                    let r = this.reflectance_at(s, t, l, model, flat);
                    let mut k = strength;
                    if e.vignetting {
                        // Lens: cos⁴ of the field angle (focal length ≈ 1.2 × the half diagonal).
                        let rr = ((x - w as f64 / 2.0).powi(2) + (y - h as f64 / 2.0).powi(2))
                            .sqrt()
                            / (1.2 * half_diag);
                        k *= 1.0 / (1.0 + rr * rr).powi(2);
                        // LED beam: brighter on the side nearer the arc (+x).
                        k *= 1.0 + LED_BEAM_TILT * (x - w as f64 / 2.0) / w as f64;
                    }
                    value = r.map(|c| c * k);
                }
                if e.ambient {
                    value = value.map(|c| c + AMBIENT);
                }
                (0..3u32).map(move |c| {
                    let mut counts = value[c as usize] * gain;
                    if e.dark {
                        counts += DARK_COUNTS
                            + DARK_PATTERN_COUNTS * (2.0 * this.uniform_fixed(i, 0xDA + c) - 1.0);
                    }
                    if e.noise {
                        counts += counts.max(0.0).sqrt() * this.gaussian(i, c, 1)
                            + READ_NOISE_COUNTS * this.gaussian(i, c, 2);
                    }
                    counts.round().clamp(0.0, max) as u16
                })
            })
            .collect();
        Ok(Frame {
            width: w,
            height: h,
            channels: 3,
            bit_depth: BIT_DEPTH,
            data,
            exposure_us,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(effects: &str, rig: Arc<FixedRig>) -> SimulatedCamera {
        let model = Arc::new(SampleModel::new(48));
        SimulatedCamera::new(
            model,
            rig,
            64,
            64,
            48.0,
            Effects::parse(effects).unwrap(),
            7,
        )
    }

    /// The white target's mean (r/g, b/g) over the frame under LED `led`.
    fn white_ratios(effects: &str, led: u32) -> (f64, f64) {
        let rig = FixedRig::new(0.0, Some((led, 0.0, 1.0)), (32.0, 32.0));
        let mut cam = camera(effects, rig).with_white_target(0.5);
        let f = cam.capture(NOMINAL_EXPOSURE_US).unwrap();
        let sum = |c: usize| {
            f.data
                .iter()
                .skip(c)
                .step_by(3)
                .map(|&v| v as f64)
                .sum::<f64>()
        };
        (sum(0) / sum(1), sum(2) / sum(1))
    }

    #[test]
    fn camera_colour_sees_white_through_the_sensor_and_led_colour_differs_per_led() {
        // Colorimetric without the effect: white is white.
        let (r, b) = white_ratios("", 0);
        assert!((r - 1.0).abs() < 1e-3 && (b - 1.0).abs() < 1e-3, "{r} {b}");
        // With it, the raw camera's white under the nominal LED.
        let want =
            SpectralCamera::new(Sensor::default(), &crate::colour::spectral::white_led(0.0)).flat;
        let (r, b) = white_ratios("camera-colour", 0);
        assert!(
            (r - want[0] / want[1]).abs() < 2e-3,
            "{r} vs {}",
            want[0] / want[1]
        );
        assert!(
            (b - want[2] / want[1]).abs() < 2e-3,
            "{b} vs {}",
            want[2] / want[1]
        );
        assert_eq!(
            white_ratios("camera-colour", 7),
            (r, b),
            "one spectrum for every LED"
        );
        // led-colour: LEDs differ, each the same every time.
        let a = white_ratios("camera-colour,led-colour", 0);
        let c = white_ratios("camera-colour,led-colour", 7);
        assert!((a.1 - c.1).abs() > 1e-3, "{a:?} {c:?}");
        assert_eq!(a, white_ratios("camera-colour,led-colour", 0));
        // Another sensor, another white; the default named is the default.
        let nikon = SpectralCamera::new(
            Sensor::from_name("nikon-d5100").unwrap(),
            &crate::colour::spectral::white_led(0.0),
        )
        .flat;
        let (rn, bn) = white_ratios("camera-colour=nikon-d5100", 0);
        assert!((rn - nikon[0] / nikon[1]).abs() < 2e-3, "{rn}");
        assert!(
            (rn - r).abs() > 0.01 || (bn - b).abs() > 0.01,
            "{rn} {bn} vs {r} {b}"
        );
        assert_eq!(
            white_ratios("camera-colour=canon-eos-5d-mark-ii", 0),
            white_ratios("camera-colour", 0)
        );
    }

    #[test]
    fn effect_names_parse_and_unknown_ones_are_refused_naming_the_list() {
        let e = Effects::parse("noise, dark,backlash").unwrap();
        assert!(e.noise && e.dark && e.backlash && !e.ambient);
        assert_eq!(Effects::parse("").unwrap(), Effects::default());
        let d = Effects::parse("camera-colour=nikon-d5100").unwrap();
        assert!(d.camera_colour && d.sensor.name() == "nikon-d5100");
        let err = Effects::parse("camera-colour=nikon-d1")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("nikon-d1") && err.contains("canon-eos-5d-mark-ii"),
            "{err}"
        );
        let err = Effects::parse("noise,glare").unwrap_err().to_string();
        assert!(
            err.contains("glare") && err.contains("led-variation"),
            "{err}"
        );
    }

    #[test]
    fn without_effects_a_frame_is_the_truth_times_the_gain() {
        let rig = FixedRig::new(0.0, Some((3, 30.0, 1.0)), (32.0, 32.0));
        let mut cam = camera("", rig);
        let f = cam.capture(NOMINAL_EXPOSURE_US).unwrap();
        let (st, ct) = 30f64.to_radians().sin_cos();
        let truth = cam.truth([st, 0.0, ct], (8, 8, 48, 48));
        for (row_from_bottom, col) in [(0, 0), (10, 20), (47, 47), (25, 3)] {
            let t = truth.get(col, row_from_bottom);
            let (x, y) = (8 + col, 8 + 47 - row_from_bottom);
            for (c, &truth) in t[..3].iter().enumerate() {
                let expected = (truth as f64 * GAIN_PER_US * NOMINAL_EXPOSURE_US as f64).round();
                assert!((f.get(x, y, c as u8) as f64 - expected).abs() <= 1.0);
            }
        }
    }

    #[test]
    fn all_leds_off_without_dark_or_ambient_is_black_and_dark_adds_only_the_offset() {
        let rig = FixedRig::new(0.0, None, (32.0, 32.0));
        assert!(camera("", rig.clone())
            .capture(1000)
            .unwrap()
            .data
            .iter()
            .all(|&v| v == 0));
        let dark = camera("dark", rig).capture(1000).unwrap();
        let mean = dark.data.iter().map(|&v| v as f64).sum::<f64>() / dark.data.len() as f64;
        assert!((mean - DARK_COUNTS).abs() < 2.0, "{mean}");
        assert!(dark
            .data
            .iter()
            .all(|&v| (v as f64 - DARK_COUNTS).abs() <= DARK_PATTERN_COUNTS + 0.5));
    }

    #[test]
    fn the_sample_turns_with_the_table_about_the_offset_centre() {
        // A texel at (s, t) seen at 0° must be seen at the rotated position at 90°.
        let centre = (30.0, 35.0);
        let rig = FixedRig::new(0.0, Some((0, 0.0, 1.0)), centre);
        let cam = camera("", rig);
        let (x, y) = (40.5, 20.5);
        let at0 = cam.sample_coords(x, y, 0.0, centre);
        // Turning by +90° counter-clockwise (seen from above, v up) moves (du, dv) to (−dv, du).
        let (du, dv) = (x - centre.0, centre.1 - y);
        let (x90, y90) = (centre.0 - dv, centre.1 - du);
        let at90 = cam.sample_coords(x90, y90, 90.0, centre);
        assert!((at0.0 - at90.0).abs() < 1e-12 && (at0.1 - at90.1).abs() < 1e-12);
    }

    #[test]
    fn noise_is_deterministic_per_seed_and_frame_key_and_differs_between_keys() {
        let rig = FixedRig::new(10.0, Some((1, 45.0, 1.0)), (32.0, 32.0));
        let mut a = camera("noise", rig.clone());
        let mut b = camera("noise", rig);
        a.set_frame_key(5);
        b.set_frame_key(5);
        let fa = a.capture(NOMINAL_EXPOSURE_US).unwrap();
        assert_eq!(fa, b.capture(NOMINAL_EXPOSURE_US).unwrap());
        b.set_frame_key(6);
        assert_ne!(fa, b.capture(NOMINAL_EXPOSURE_US).unwrap());
    }

    #[test]
    fn saturation_clips_highlights_at_full_scale_and_led_variation_scales_one_led() {
        let rig = FixedRig::new(0.0, Some((2, 20.0, 1.0)), (32.0, 32.0));
        let clipped = camera("saturation", rig.clone())
            .capture(NOMINAL_EXPOSURE_US)
            .unwrap();
        assert!(clipped.data.iter().any(|&v| v == clipped.max_value()));
        let plain = camera("", rig.clone())
            .capture(NOMINAL_EXPOSURE_US)
            .unwrap();
        assert!(plain.data.iter().all(|&v| v < plain.max_value()));
        let varied = camera("led-variation", rig)
            .capture(NOMINAL_EXPOSURE_US)
            .unwrap();
        let ratio: Vec<f64> = plain
            .data
            .iter()
            .zip(&varied.data)
            .filter(|(&p, _)| p > 2000)
            .map(|(&p, &v)| v as f64 / p as f64)
            .collect();
        let (lo, hi) = ratio
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &r| (l.min(r), h.max(r)));
        assert!(
            hi - lo < 2e-3,
            "one LED scales the whole frame uniformly: {lo}..{hi}"
        );
        assert!((lo - 1.0).abs() <= LED_VARIATION + 1e-3);
    }
}
