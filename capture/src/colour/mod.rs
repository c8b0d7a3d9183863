//! Colour: what a real camera's RGB is under the rig's LEDs ([`spectral`]), the colour target
//! ([`chart`]), CIELAB and CIEDE2000 ([`delta_e`]), and the correction `abtf calibrate` fits and
//! `abtf process` applies ([`correction`]).

pub mod chart;
pub mod correction;
pub mod delta_e;
pub mod spectral;
