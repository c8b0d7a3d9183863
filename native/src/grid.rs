//! The angle grid: measured light elevations θ and azimuths φ, and its *nodes* — the points a lookup
//! returns (θ × φ measured nodes plus the pole node).

use crate::error::{Error, Result};

/// The measured light directions: every θ in `theta_deg` × every φ in `phi_deg` (a full grid).
///
/// θ is the polar angle from the surface normal in degrees, strictly increasing within [0, 90]; φ the
/// azimuth in the sample's tangent frame in degrees, counter-clockwise from +u seen from above, strictly
/// increasing within [0, 360). Spacing may be non-uniform. A θ = 0 ring is allowed: its images all show
/// the same physical direction (the table turns under a zenith light).
///
/// Node `t * phi_count + p` is the direction (θ\[t\], φ\[p\]); one extra node after the grid, the
/// *pole node* ([`AngleGrid::pole_node`]), is the mean of the first ring's values and the value of the
/// lookup at θ = 0 (see [`crate::lookup`]). Nodes are not stored slices: a raw file stores one layer per
/// node, a PCA file coefficient slices ([`crate::source::NodeSource`] turns nodes into values).
#[derive(Clone, Debug, PartialEq)]
pub struct AngleGrid {
    theta_deg: Vec<f32>,
    phi_deg: Vec<f32>,
}

impl AngleGrid {
    /// Checks the rules above; an error names the first offending angle.
    pub fn new(theta_deg: Vec<f32>, phi_deg: Vec<f32>) -> Result<Self> {
        check_axis("θ", &theta_deg, 0.0, 90.0, true)?;
        check_axis("φ", &phi_deg, 0.0, 360.0, false)?;
        // Node counts are u32 everywhere (with the pole node): refuse a grid they cannot count.
        let nodes = (theta_deg.len() as u64) * (phi_deg.len() as u64);
        if nodes >= u32::MAX as u64 {
            return Err(Error::invalid(format!(
                "a {} × {} grid has {nodes} nodes (at most {})",
                theta_deg.len(),
                phi_deg.len(),
                u32::MAX - 1
            )));
        }
        Ok(AngleGrid { theta_deg, phi_deg })
    }

    /// A grid with `theta_count` rings at equal steps of 90 / theta_count degrees, the first at half a
    /// step (the paper's 20 equiangular LEDs on a quarter arc), and `phi_count` equal azimuth steps from 0.
    pub fn uniform(theta_count: u32, phi_count: u32) -> Result<Self> {
        if theta_count == 0 || phi_count == 0 {
            return Err(Error::invalid("a grid needs at least one θ and one φ"));
        }
        let step = 90.0 / theta_count as f64;
        let theta = (0..theta_count)
            .map(|i| ((i as f64 + 0.5) * step) as f32)
            .collect();
        let phi = (0..phi_count)
            .map(|i| (i as f64 * 360.0 / phi_count as f64) as f32)
            .collect();
        AngleGrid::new(theta, phi)
    }

    /// The rings' polar angles, degrees.
    pub fn theta_deg(&self) -> &[f32] {
        &self.theta_deg
    }

    /// The azimuths, degrees.
    pub fn phi_deg(&self) -> &[f32] {
        &self.phi_deg
    }

    pub fn theta_count(&self) -> u32 {
        self.theta_deg.len() as u32
    }

    pub fn phi_count(&self) -> u32 {
        self.phi_deg.len() as u32
    }

    /// Measured nodes: theta_count × phi_count.
    pub fn measured_node_count(&self) -> u32 {
        self.theta_count() * self.phi_count()
    }

    /// Every node: the measured ones plus the pole node. A raw file stores one layer per node, in node
    /// order; a PCA file stores coefficient slices instead (see [`crate::source`]).
    pub fn node_count(&self) -> u32 {
        self.measured_node_count() + 1
    }

    /// The node of ring `t`, azimuth `p`.
    pub fn node(&self, t: u32, p: u32) -> u32 {
        t * self.phi_count() + p
    }

    /// The pole node: the mean of ring 0's values, the lookup's value at θ = 0.
    pub fn pole_node(&self) -> u32 {
        self.measured_node_count()
    }

    /// The (θ, φ) in degrees of a measured node, or `None` for the pole node or beyond.
    pub fn node_angles(&self, node: u32) -> Option<(f32, f32)> {
        if node >= self.measured_node_count() {
            return None;
        }
        let t = node / self.phi_count();
        let p = node % self.phi_count();
        Some((self.theta_deg[t as usize], self.phi_deg[p as usize]))
    }
}

fn check_axis(name: &str, v: &[f32], lo: f32, hi: f32, hi_inclusive: bool) -> Result<()> {
    if v.is_empty() {
        return Err(Error::format(format!("the {name} list is empty")));
    }
    for (i, &a) in v.iter().enumerate() {
        let in_range = a.is_finite() && a >= lo && (a < hi || (hi_inclusive && a == hi));
        if !in_range {
            let bound = if hi_inclusive { "]" } else { ")" };
            return Err(Error::format(format!(
                "{name}[{i}] = {a}° is outside [{lo}, {hi}{bound}"
            )));
        }
        if i > 0 && a <= v[i - 1] {
            return Err(Error::format(format!(
                "{name} must be strictly increasing: {name}[{}] = {}°, {name}[{i}] = {a}°",
                i - 1,
                v[i - 1]
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_grid_matches_the_rig() {
        let g = AngleGrid::uniform(20, 24).unwrap();
        assert_eq!(g.theta_deg()[0], 2.25);
        assert_eq!(g.theta_deg()[19], 87.75);
        assert_eq!(g.phi_deg()[1], 15.0);
        assert_eq!(g.node_count(), 481);
        assert_eq!(g.pole_node(), 480);
        assert_eq!(g.node_angles(25), Some((6.75, 15.0)));
    }

    #[test]
    fn grids_that_break_the_rules_are_refused_naming_the_angle() {
        let e = AngleGrid::new(vec![10.0, 10.0], vec![0.0]).unwrap_err();
        assert!(e.to_string().contains("θ[1]"), "{e}");
        let e = AngleGrid::new(vec![10.0], vec![0.0, 360.0]).unwrap_err();
        assert!(e.to_string().contains("φ[1]"), "{e}");
        assert!(AngleGrid::new(vec![f32::NAN], vec![0.0]).is_err());
        assert!(AngleGrid::new(vec![0.0, 90.0], vec![0.0]).is_ok());
        assert!(AngleGrid::new(vec![90.5], vec![0.0]).is_err());
        assert!(AngleGrid::new(vec![], vec![0.0]).is_err());
    }
}
