//! Descriptive metadata stored as UTF-8 JSON in the `META` chunk, and the observer fall-off.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// The observer fall-off: ABTF has one measured view (straight down), so other views are approximated by
/// a factor of the view's elevation (the paper's "light fall-off in relation to the observer elevation"):
///
/// `f(θv) = 1 − strength · (1 − cos(θv)^exponent)` for a view with z > 0, and `f = 0` for z ≤ 0.
///
/// `f` is exactly 1 for a view along the normal, falls to `1 − strength` at grazing views, and
/// `strength = 0` turns it off. `strength` is in [0, 1], `exponent` ≥ 0 (finite).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObserverFalloff {
    pub strength: f32,
    pub exponent: f32,
}

impl Default for ObserverFalloff {
    /// A gentle default: 25 % darker at grazing views, linear in cos θv.
    fn default() -> Self {
        ObserverFalloff {
            strength: 0.25,
            exponent: 1.0,
        }
    }
}

impl ObserverFalloff {
    /// Checks the parameter ranges.
    pub fn validate(&self) -> Result<()> {
        if !(self.strength.is_finite() && (0.0..=1.0).contains(&self.strength)) {
            return Err(Error::invalid(format!(
                "observer fall-off strength {} is outside [0, 1]",
                self.strength
            )));
        }
        if !(self.exponent.is_finite() && self.exponent >= 0.0) {
            return Err(Error::invalid(format!(
                "observer fall-off exponent {} must be finite and ≥ 0",
                self.exponent
            )));
        }
        Ok(())
    }

    /// The factor for a view direction whose normalised z component is `cos_theta_v`.
    pub fn factor(&self, cos_theta_v: f64) -> f64 {
        if cos_theta_v <= 0.0 {
            return 0.0;
        }
        let c = cos_theta_v.min(1.0);
        1.0 - self.strength as f64 * (1.0 - c.powf(self.exponent as f64))
    }
}

/// What a file says about itself. Unknown JSON members are kept in `extra` and written back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Metadata {
    /// Human-readable sample name.
    pub name: String,
    /// Physical size of the whole image (mip 0, after cropping) in millimetres: [width, height].
    /// Unity tiles the material at this true scale.
    pub size_mm: [f64; 2],
    /// ISO 8601 date (and time) of capture, if known.
    pub capture_date: Option<String>,
    /// Free text: the rig (arc, LEDs, table).
    pub rig: Option<String>,
    /// Free text: the camera and lens.
    pub camera: Option<String>,
    /// Colour primaries and white point of the linear values. Texel encoding (sRGB curve or linear) is
    /// given by the texel format, not here.
    pub color_space: String,
    /// Whether stored values include the cos θ of the light (true for captured data).
    pub cosine_included: bool,
    /// The observer fall-off parameters (overridable at evaluation time).
    pub observer_falloff: ObserverFalloff,
    /// The program that wrote the file, with its version.
    pub software: String,
    /// Free text.
    pub notes: String,
    /// Members this version does not know, preserved.
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

impl Default for Metadata {
    fn default() -> Self {
        Metadata {
            name: String::new(),
            size_mm: [100.0, 100.0],
            capture_date: None,
            rig: None,
            camera: None,
            color_space: "rec709-d65".into(),
            cosine_included: true,
            observer_falloff: ObserverFalloff::default(),
            software: concat!("abtf ", env!("CARGO_PKG_VERSION")).into(),
            notes: String::new(),
            extra: serde_json::Map::new(),
        }
    }
}

impl Metadata {
    /// Checks values a renderer relies on (positive finite size, fall-off ranges).
    pub fn validate(&self) -> Result<()> {
        if !self.size_mm.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(Error::invalid(format!(
                "physical size {:?} mm must be two positive finite numbers",
                self.size_mm
            )));
        }
        self.observer_falloff.validate()
    }

    /// The metadata as the file's META chunk stores it: pretty-printed UTF-8 JSON (native/FORMAT.md).
    pub fn to_json(&self) -> Vec<u8> {
        serde_json::to_vec_pretty(self).expect("metadata serialises")
    }

    pub(crate) fn from_json(bytes: &[u8]) -> Result<Self> {
        let m: Metadata = serde_json::from_slice(bytes).map_err(|e| {
            Error::format(format!("the META chunk is not valid metadata JSON: {e}"))
        })?;
        m.validate()
            .map_err(|e| Error::format(format!("the META chunk: {e}")))?;
        Ok(m)
    }
}
