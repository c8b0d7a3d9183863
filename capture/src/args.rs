//! Comma-separated command-line values: `--light 45,30`, `--roi 10,20,256,256`, `--size-mm 100,75`.
//! Each type parses with `FromStr`, so clap reports a bad value together with the flag it came from.

use std::str::FromStr;

fn numbers<const N: usize>(s: &str, what: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {what} ({N} comma-separated numbers), got {s:?}"
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{p:?} is not a number (in {what} {s:?})"))?;
    }
    Ok(out)
}

/// A direction as (θ, φ) in degrees: θ from the normal (or the view axis), φ counter-clockwise from +x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnglePair {
    pub theta_deg: f64,
    pub phi_deg: f64,
}

impl AnglePair {
    /// The unit vector: (sin θ cos φ, sin θ sin φ, cos θ).
    pub fn direction(&self) -> [f64; 3] {
        let (t, p) = (self.theta_deg.to_radians(), self.phi_deg.to_radians());
        [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
    }
}

impl FromStr for AnglePair {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let [theta_deg, phi_deg] = numbers::<2>(s, "THETA,PHI in degrees")?;
        if !(0.0..=180.0).contains(&theta_deg) {
            return Err(format!(
                "θ = {theta_deg}° is outside [0, 180] (θ > 90 is below the horizon)"
            ));
        }
        Ok(AnglePair { theta_deg, phi_deg })
    }
}

/// A sky's constant radiance, linear RGB, each ≥ 0 (`--sky 0.6,0.7,0.9`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyRgb(pub [f32; 3]);

impl FromStr for SkyRgb {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v = numbers::<3>(s, "R,G,B linear radiance")?;
        if v.iter().any(|c| !(0.0..=1e6).contains(c)) {
            return Err(format!("{s:?}: each channel must be in [0, 1e6]"));
        }
        Ok(SkyRgb(v.map(|c| c as f32)))
    }
}

/// A crop rectangle in pixels; (x, y) is the top-left corner in image coordinates (row 0 at the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Roi {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Roi {
    /// Checks that the rectangle lies inside a `w × h` image.
    pub fn check(&self, w: u32, h: u32) -> Result<(), String> {
        let right = self.x as u64 + self.width as u64;
        let bottom = self.y as u64 + self.height as u64;
        if right > w as u64 || bottom > h as u64 {
            return Err(format!(
                "--roi {},{},{},{} reaches to x = {right}, y = {bottom}, outside the {w}×{h} images \
                 — choose a rectangle inside the image",
                self.x, self.y, self.width, self.height
            ));
        }
        Ok(())
    }
}

impl FromStr for Roi {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let v = numbers::<4>(s, "X,Y,W,H in pixels")?;
        if v.iter()
            .any(|&c| c < 0.0 || c.fract() != 0.0 || c > u32::MAX as f64)
        {
            return Err(format!("--roi {s:?}: X,Y,W,H must be whole pixels ≥ 0"));
        }
        let [x, y, width, height] = v.map(|c| c as u32);
        if width == 0 || height == 0 {
            return Err(format!(
                "--roi {s:?}: the width and height must be at least 1"
            ));
        }
        Ok(Roi {
            x,
            y,
            width,
            height,
        })
    }
}

/// Physical size of the sample in millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeMm {
    pub width: f64,
    pub height: f64,
}

impl FromStr for SizeMm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let [width, height] = numbers::<2>(s, "W,H in millimetres")?;
        if width <= 0.0 || height <= 0.0 {
            return Err(format!("--size-mm {s:?}: both sizes must be positive"));
        }
        Ok(SizeMm { width, height })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_and_rectangles_parse_and_bad_ones_say_why() {
        let a: AnglePair = "45, 30".parse().unwrap();
        assert_eq!((a.theta_deg, a.phi_deg), (45.0, 30.0));
        assert!("45".parse::<AnglePair>().unwrap_err().contains("2 comma"));
        assert!("200,0".parse::<AnglePair>().is_err());
        let r: Roi = "1,2,3,4".parse().unwrap();
        assert_eq!((r.x, r.y, r.width, r.height), (1, 2, 3, 4));
        assert!(r.check(4, 6).is_ok());
        assert!(r.check(3, 6).is_err());
        assert!("1,2,0,4".parse::<Roi>().is_err());
        assert!("1.5,2,3,4".parse::<Roi>().is_err());
        assert!("0,75".parse::<SizeMm>().is_err());
    }
}
