//! Colour: what a real camera's RGB is under the rig's LEDs ([`spectral`]), the colour target
//! ([`chart`]), and CIELAB and CIEDE2000 ([`delta_e`]). The correction `abtf calibrate` fits and
//! `abtf process` applies is abtf-capture's `colour::correction`.

pub mod chart;
pub mod delta_e;
pub mod spectral;
