//! The calibration target's scale marks as printed (capture/SESSION.md, "Calibration target"): four
//! black discs of radius [`MARK_RADIUS_MM`], each in a clear white disc of radius
//! [`MARK_CLEAR_RADIUS_MM`], their centres on the corners of a square of side [`MARK_SPACING_MM`].
//! The simulated target draws them from here; `abtf calibrate` finds them in frames
//! (abtf-capture's `scale`).

/// Side of the square the four scale marks' centres lie on, millimetres (the target as documented).
pub const MARK_SPACING_MM: f64 = 90.0;
/// Radius of a scale mark's black disc, millimetres.
pub const MARK_RADIUS_MM: f64 = 5.0;
/// Radius of the clear white disc around each mark, millimetres (nothing else is printed there).
pub const MARK_CLEAR_RADIUS_MM: f64 = 10.0;

/// The scale-mark drawing of the calibration target at a point: `Some(coverage of black)` inside a
/// mark's clear disc (0 = white … 1 = black), `None` outside every clear disc (the speckle shows).
/// `p` and the marks' centres are in millimetres from the marks' square's centre.
pub fn mark_at(p: (f64, f64)) -> Option<f64> {
    let d = mark_distance_mm(p);
    (d < MARK_CLEAR_RADIUS_MM).then_some(if d < MARK_RADIUS_MM { 1.0 } else { 0.0 })
}

/// Distance from `p` to the nearest scale mark's centre, millimetres (coordinates as for
/// [`mark_at`]).
pub fn mark_distance_mm(p: (f64, f64)) -> f64 {
    let h = MARK_SPACING_MM / 2.0;
    [(-h, -h), (h, -h), (h, h), (-h, h)]
        .iter()
        .map(|c| (p.0 - c.0).hypot(p.1 - c.1))
        .fold(f64::INFINITY, f64::min)
}
