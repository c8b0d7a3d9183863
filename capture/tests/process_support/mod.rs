//! A simulated session for the `process` tests: SimulatedCamera + FixedRig written through
//! SessionWriter, with the rotation centre off the image centre, backlash-like reached ≠ commanded
//! angles, sensor noise and a dark offset.

#![allow(dead_code)]

use abtf::{AngleGrid, LinearImage, Metadata, TexelFormat, WriteOptions, Writer};
use abtf_capture::camera::simulated::{constants, Effects, FixedRig, SimulatedCamera};
use abtf_capture::camera::Camera;
use abtf_capture::register::{table_turn, Transform};
use abtf_capture::session::{
    CameraInfo, FrameKind, ReferenceLighting, Schedule, ScheduleLed, ScheduleRoi, SessionWriter,
};
use abtf_capture::synthesize::SampleModel;
use std::path::Path;
use std::sync::Arc;

/// What a simulated session was made of.
pub struct Scene {
    pub camera: SimulatedCamera,
    pub schedule: Schedule,
    /// The true rotation centre, pixels (origin at the top-left pixel's corner).
    pub centre: (f64, f64),
    /// The true table angle of each rotation (what the rig reports as reached).
    pub reached: Vec<f64>,
}

pub struct Setup {
    pub size: u32,
    pub sample_px: f64,
    pub model_texels: u32,
    pub thetas: Vec<f64>,
    pub table_deg: Vec<f64>,
    pub backlash: Vec<f64>,
    pub exposures_us: Vec<u32>,
    pub centre_offset: (f64, f64),
    pub roi: ScheduleRoi,
    pub effects: &'static str,
    /// A photograph (tests/photos/NAME) as the sample instead of the built-in board.
    pub photo: Option<&'static str>,
    /// Relief of the sample, texel pitches per unit luminance (0: flat).
    pub relief: f64,
    /// The reference light's polar angle, degrees: the schedule's lowest LED (an arc LED, whose azimuth
    /// turns with the table in the sample's frame) unless set; 0: a light on the table's axis.
    pub reference_theta: Option<f64>,
    /// Shoot the calibration target instead of the sample.
    pub calibration_target: bool,
}

/// tests/photos/NAME.
pub fn photo_path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/photos")
        .join(name)
}

impl Setup {
    /// 256² frames, 4 LEDs of the 20-LED arc × 6 rotations, centre offset (6, −4) px.
    pub fn standard() -> Setup {
        Setup {
            size: 256,
            sample_px: 176.0,
            model_texels: 128,
            thetas: vec![2.25, 24.75, 47.25, 69.75],
            table_deg: vec![0.0, 60.0, 120.0, 180.0, 240.0, 300.0],
            backlash: vec![0.12, 0.31, -0.27, 0.18, -0.35, 0.22],
            exposures_us: vec![constants::NOMINAL_EXPOSURE_US],
            centre_offset: (6.0, -4.0),
            roi: ScheduleRoi {
                x: 70,
                y: 60,
                width: 128,
                height: 128,
            },
            effects: "noise,dark",
            photo: None,
            relief: 0.0,
            reference_theta: None,
            calibration_target: false,
        }
    }

    /// A small, fast session for the bad-input tests: 128², 2 LEDs × 3 rotations.
    pub fn small() -> Setup {
        Setup {
            size: 128,
            sample_px: 96.0,
            model_texels: 64,
            thetas: vec![2.25, 47.25],
            table_deg: vec![0.0, 120.0, 240.0],
            backlash: vec![0.0, 0.2, -0.2],
            exposures_us: vec![constants::NOMINAL_EXPOSURE_US],
            centre_offset: (3.0, -2.0),
            roi: ScheduleRoi {
                x: 35,
                y: 30,
                width: 64,
                height: 64,
            },
            effects: "noise,dark",
            photo: None,
            relief: 0.0,
            reference_theta: None,
            calibration_target: false,
        }
    }
}

/// Writes the session into `dir` and returns the scene (for the truth).
pub fn simulate(dir: &Path, s: &Setup) -> Scene {
    let centre = (
        s.size as f64 / 2.0 + s.centre_offset.0,
        s.size as f64 / 2.0 + s.centre_offset.1,
    );
    let rig = FixedRig::new(0.0, None, centre);
    let photo = s.photo.map(photo_path);
    let model = Arc::new(
        SampleModel::on_plate(
            s.model_texels,
            abtf_capture::simulate::PLATE_MM,
            photo.as_deref(),
            s.relief,
            s.calibration_target
                .then_some(abtf_capture::session::Target::CalibrationTarget),
            Default::default(),
        )
        .unwrap(),
    );
    let effects = Effects::parse(s.effects).unwrap();
    let mut camera =
        SimulatedCamera::new(model, rig.clone(), s.size, s.size, s.sample_px, effects, 7);
    let schedule = Schedule {
        name: "simulated".into(),
        leds: s
            .thetas
            .iter()
            .enumerate()
            .map(|(i, &t)| ScheduleLed {
                index: (i * 5) as u32,
                theta_deg: t,
                gain: 1.0,
            })
            .collect(),
        table_deg: s.table_deg.clone(),
        exposures_us: s.exposures_us.clone(),
        reference: ReferenceLighting {
            // A light of its own (index 20, after the arc's 20) where one is set: the rig's ring light.
            led: if s.reference_theta.is_some() { 20 } else { 0 },
            theta_deg: s.reference_theta.unwrap_or(s.thetas[0]),
            exposure_us: constants::NOMINAL_EXPOSURE_US,
        },
        dark_frames: 4,
        roi: s.roi,
        camera: CameraInfo {
            description: camera.describe(),
            width: s.size,
            height: s.size,
            bit_depth: constants::BIT_DEPTH,
        },
        rig: "simulated 20-LED quarter arc on a rotary table".into(),
        counts_per_unit_per_us: if effects.saturation {
            constants::SATURATING_GAIN_PER_US
        } else {
            constants::GAIN_PER_US
        },
        centre_px: None,
        size_mm: None,
        flat: None,
        arc_azimuth_deg: Some(0.0),
        target: s
            .calibration_target
            .then_some(abtf_capture::session::Target::CalibrationTarget),
    };
    let reached: Vec<f64> = s
        .table_deg
        .iter()
        .zip(&s.backlash)
        .map(|(r, b)| r + b)
        .collect();
    let mut w = SessionWriter::create_or_resume(dir, &schedule).unwrap();
    for (key, mut meta) in w.remaining().into_iter().enumerate() {
        let angle = meta.rotation.map(|j| reached[j as usize]).unwrap_or(0.0);
        rig.set_angle(angle);
        let led = match meta.kind {
            FrameKind::Dark => None,
            _ => {
                let i = meta.led.unwrap();
                let theta = if meta.kind == FrameKind::Reference {
                    schedule.reference.theta_deg
                } else {
                    schedule.led(i).unwrap().theta_deg
                };
                Some((i, theta, 1.0))
            }
        };
        rig.set_led(led);
        if meta.rotation.is_some() {
            meta.reached_deg = Some(angle);
        }
        camera.set_frame_key(key as u64);
        let frame = camera.capture(meta.exposure_us).unwrap();
        w.append(&meta, &frame).unwrap();
    }
    Scene {
        camera,
        schedule,
        centre,
        reached,
    }
}

impl Scene {
    /// Per rotation, the registration error of `p` against the truth (pixels), and their RMS.
    pub fn errors(&self, p: &abtf_capture::process::Processed) -> (Vec<f64>, f64) {
        let per: Vec<f64> = (0..p.rotations.len())
            .map(|j| self.registration_error_px(j, &p.transform(j)))
            .collect();
        let rms = (per.iter().map(|e| e * e).sum::<f64>() / per.len() as f64).sqrt();
        (per, rms)
    }

    /// PSNR of the processed file `out` against the truth on its grid (written into `dir`), dB.
    pub fn psnr(&self, out: &Path, dir: &Path) -> f64 {
        let grid = abtf::MaterialFile::open(out).unwrap().grid().clone();
        let truth = dir.join("truth.abtf");
        self.write_truth(&truth, &grid);
        // Over every node and channel, as `abtf diff` reports it (that command is the command
        // line's, a crate above this one).
        let (fa, fb) = (
            abtf::MaterialFile::open(out).unwrap(),
            abtf::MaterialFile::open(&truth).unwrap(),
        );
        let (sa, sb) = (
            abtf::NodeSource::new(&fa).unwrap(),
            abtf::NodeSource::new(&fb).unwrap(),
        );
        let (mut sum_sq, mut count) = (0.0f64, 0usize);
        for node in 0..sa.node_count() {
            let (x, y) = (sa.node(node).unwrap(), sb.node(node).unwrap());
            for (x, y) in x.texels.iter().zip(&y.texels) {
                for c in 0..3 {
                    let d = (x[c] - y[c]) as f64;
                    sum_sq += d * d;
                }
            }
            count += 3 * x.texels.len();
        }
        10.0 * (1.0 / (sum_sq / count as f64)).log10()
    }

    /// Every rotation's true transform (for `ProcessOptions::known_transforms`: the oracle).
    pub fn true_transforms(&self) -> Vec<Transform> {
        (0..self.reached.len())
            .map(|j| self.true_transform(j))
            .collect()
    }

    /// The true transform of rotation `j` back to 0° (OpenCV coordinates).
    pub fn true_transform(&self, j: usize) -> Transform {
        table_turn(self.reached[j], self.centre)
    }

    /// RMS over the ROI's pixel centres of the distance between where `est` and the truth say each
    /// 0°-frame pixel comes from in rotation `j`'s frame.
    pub fn registration_error_px(&self, j: usize, est: &Transform) -> f64 {
        let (a, b) = (
            est.inverse().unwrap(),
            self.true_transform(j).inverse().unwrap(),
        );
        let r = self.schedule.roi;
        let mut sq = 0.0;
        for y in r.y..r.y + r.height {
            for x in r.x..r.x + r.width {
                let (p, q) = (a.apply((x as f64, y as f64)), b.apply((x as f64, y as f64)));
                sq += (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2);
            }
        }
        (sq / (r.width * r.height) as f64).sqrt()
    }

    /// Writes the truth material on the grid the processed file uses.
    pub fn write_truth(&self, path: &Path, grid: &AngleGrid) {
        let r = self.schedule.roi;
        let opts = WriteOptions {
            texel_format: TexelFormat::Rgba16Float,
            metadata: Metadata::default(),
            ..WriteOptions::default()
        };
        let mut w = Writer::create(path, grid.clone(), r.width, r.height, opts).unwrap();
        for &theta in grid.theta_deg() {
            for &phi in grid.phi_deg() {
                let (st, ct) = (theta as f64).to_radians().sin_cos();
                let (sp, cp) = (phi as f64).to_radians().sin_cos();
                let img: LinearImage = self
                    .camera
                    .truth([st * cp, st * sp, ct], (r.x, r.y, r.width, r.height));
                w.push_layer(&img).unwrap();
            }
        }
        w.finish().unwrap();
    }
}
