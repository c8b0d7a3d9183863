//! The sample model: the simulator's physics, shared by the rig simulator (abtf-capture's simulated
//! camera), `abtf synthesize`, the test kit's ground-truth materials and the report.
//!
//! - [`sample`]: the synthetic sample ([`SampleModel`]): analytic SVBRDFs (brushed metal, woven
//!   fabric, printed paper, car paint with flakes), relief, a photographed sample, the calibration
//!   target and the colour chart; reflectance factors with the cosine included.
//! - [`colour`]: spectra (CIE tables, the ColorChecker, measured camera sensitivities, the rig's white
//!   LEDs), the colour chart's layout and references, CIELAB and CIEDE2000.
//! - [`scale`]: the calibration target's scale marks as printed; [`target`]: which target is on the
//!   table; [`font`]: the bitmap font the printed patch and the contact sheet's labels use.
//!
//! Pure Rust, no system libraries: nothing here needs OpenCV, Aravis or a GPU.

pub mod colour;
pub mod error;
pub mod font;
pub mod sample;
pub mod scale;
pub mod target;

pub use error::{Error, Result};
pub use sample::{hash, Patch, SampleModel, Vec3, CALIBRATION_CELLS, SEED};
