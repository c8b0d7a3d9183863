//! Colour: what a real camera's RGB is under the rig's LEDs ([`spectral`]), the colour target
//! ([`chart`]) and CIELAB / CIEDE2000 ([`delta_e`]) come from the sample model (abtf-model); the
//! correction `abtf calibrate` fits and `abtf process` applies is here ([`correction`]).

pub use abtf_model::colour::{chart, delta_e, spectral};
pub mod correction;
