//! What a session shot instead of a sample (a calibration or colour target): stored in session.json,
//! chosen by the command line, modelled by the simulator's sample model. A leaf module: the session and
//! the sample model both use it, neither through the other.

use serde::{Deserialize, Serialize};

/// What a session shot instead of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Target {
    /// A flat, matte, high-contrast pattern for the rig's geometry (`abtf calibrate`).
    CalibrationTarget,
    /// A colour target — the 24-patch ColorChecker Classic — for the camera's colour (`abtf
    /// calibrate`; the layout in capture/model/src/colour/chart.rs).
    ColourTarget,
}

impl Target {
    /// The target the command-line flags `--colour-target` and `--calibration-target` name (the colour
    /// one wins; clap refuses both), `None` for a sample.
    pub fn from_flags(calibration_target: bool, colour_target: bool) -> Option<Target> {
        if colour_target {
            Some(Target::ColourTarget)
        } else if calibration_target {
            Some(Target::CalibrationTarget)
        } else {
            None
        }
    }
}
