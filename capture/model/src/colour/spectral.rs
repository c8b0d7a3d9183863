//! Spectra: the published tables (capture/model/data/colour, 5 nm from 380 to 780 nm), the rig's white-LED
//! model, and the simulated camera's colour — what a real camera's RGB is for a reflectance under a
//! real light.
//!
//! Units: reflectance factors in [0, 1] per wavelength; light spectra relative (only ratios matter);
//! camera responses normalised so that a perfect white under the *nominal* LED gives green 1 (a raw
//! camera's scale: red and blue below 1, so an uncorrected camera shows a colour cast).

use glam::{DMat3, DVec3};
use std::sync::OnceLock;

/// Samples per spectrum: 380, 385, …, 780 nm.
pub const SAMPLES: usize = 81;
/// A spectrum sampled at [`wavelength_nm`].
pub type Spectrum = [f64; SAMPLES];
pub type Vec3 = [f64; 3];

/// The wavelength of sample `i`, nanometres.
pub fn wavelength_nm(i: usize) -> f64 {
    380.0 + 5.0 * i as f64
}

/// The tables, parsed once.
struct Tables {
    cmf: [Spectrum; 3],
    d65: Spectrum,
    chart_names: Vec<String>,
    chart: Vec<Spectrum>,
    /// Every sensor's r, g, b sensitivities, in [`SENSORS`] order.
    sensors: Vec<[Spectrum; 3]>,
}

/// Parses a table of `columns` data columns after the wavelength: a header row, then 81 rows at
/// 380..=780 nm in 5 nm steps. The tables are shipped with the program; a malformed one is a build
/// defect (and the unit tests read every one).
fn parse(name: &str, text: &str, columns: usize) -> (Vec<String>, Vec<Spectrum>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or_else(|| panic!("{name}: empty"))
        .split(',')
        .skip(1)
        .map(str::to_string)
        .collect();
    assert_eq!(header.len(), columns, "{name}: header columns");
    let mut out = vec![[0.0; SAMPLES]; columns];
    let mut rows = 0;
    for (i, line) in lines.filter(|l| !l.trim().is_empty()).enumerate() {
        let cells: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse().unwrap_or_else(|_| panic!("{name}: `{c}`")))
            .collect();
        assert_eq!(cells.len(), columns + 1, "{name}: row {i}");
        assert_eq!(cells[0], wavelength_nm(i), "{name}: row {i} wavelength");
        for (c, v) in cells[1..].iter().enumerate() {
            out[c][i] = *v;
        }
        rows += 1;
    }
    assert_eq!(rows, SAMPLES, "{name}: rows");
    (header, out)
}

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let three = |name, text| {
            let (_, v) = parse(name, text, 3);
            [v[0], v[1], v[2]]
        };
        let (_, d65) = parse(
            "cie_d65.csv",
            include_str!("../../data/colour/cie_d65.csv"),
            1,
        );
        let (chart_names, chart) = parse(
            "colorchecker_ohta1997.csv",
            include_str!("../../data/colour/colorchecker_ohta1997.csv"),
            24,
        );
        let (_, npl) = parse(
            "nikon_d5100_npl.csv",
            include_str!("../../data/colour/nikon_d5100_npl.csv"),
            3,
        );
        let (names, academy) = parse(
            "rawtoaces_cameras.csv",
            include_str!("../../data/colour/rawtoaces_cameras.csv"),
            3 * (SENSORS.len() - 1),
        );
        let mut sensors = Vec::with_capacity(SENSORS.len());
        for s in &SENSORS {
            if s.name == "nikon-d5100" {
                sensors.push([npl[0], npl[1], npl[2]]);
                continue;
            }
            let column = |c: &str| {
                let want = format!("{}:{c}", s.name);
                let i = names
                    .iter()
                    .position(|n| *n == want)
                    .unwrap_or_else(|| panic!("rawtoaces_cameras.csv: no column `{want}`"));
                academy[i]
            };
            sensors.push([column("r"), column("g"), column("b")]);
        }
        Tables {
            cmf: three(
                "cie1931_2deg.csv",
                include_str!("../../data/colour/cie1931_2deg.csv"),
            ),
            d65: d65[0],
            chart_names,
            chart,
            sensors,
        }
    })
}

/// The ColorChecker Classic's 24 reflectance spectra in chart order (row by row from the top left),
/// with their names (Ohta 1997).
pub fn chart_patches() -> (&'static [String], &'static [Spectrum]) {
    let t = tables();
    (&t.chart_names, &t.chart)
}

/// A camera sensor whose measured spectral sensitivities ship with the program (capture/model/data/colour).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorInfo {
    /// The name `--effects camera-colour=NAME` takes.
    pub name: &'static str,
    /// The camera, and where its sensitivities were measured.
    pub description: &'static str,
}

/// Every sensor the simulated camera can have. The first is the default: a Canon EOS 5D Mark II, a
/// full-frame DSLR long used for material and cultural-heritage capture, whose sensitivities are
/// among the nearest to colorimetric of the published ones (report § 8 ranks them all under the rig's
/// LED). The Nikon D5100 was the first sensor the simulator had; it is kept, and is among the farthest.
pub const SENSORS: [SensorInfo; 11] = [
    SensorInfo {
        name: "canon-eos-5d-mark-ii",
        description: "Canon EOS 5D Mark II (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "nikon-d5100",
        description: "Nikon D5100 (NPL, Darrodi et al. 2015)",
    },
    SensorInfo {
        name: "arri-d21",
        description: "ARRI D-21 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "canon-powershot-s90",
        description: "Canon PowerShot S90 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "canon-xti",
        description: "Canon EOS 400D / Digital Rebel XTi (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "nikon-d200",
        description: "Nikon D200 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "nikon-d7000",
        description: "Nikon D7000 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "nikon-d700",
        description: "Nikon D700 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "nikon-d70",
        description: "Nikon D70 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "sony-ilce-7rm2",
        description: "Sony α7R II / ILCE-7RM2 (AMPAS rawtoaces, 2017)",
    },
    SensorInfo {
        name: "sony-ilce-7sm2",
        description: "Sony α7S II / ILCE-7SM2 (AMPAS rawtoaces, 2017)",
    },
];

/// One of [`SENSORS`], by index; the default is the first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sensor(usize);

impl Sensor {
    /// The sensor called `name`, or an error naming every sensor.
    pub fn from_name(name: &str) -> Result<Sensor, String> {
        SENSORS
            .iter()
            .position(|s| s.name == name)
            .map(Sensor)
            .ok_or_else(|| {
                format!(
                    "unknown camera sensor `{name}`; the sensors are {}",
                    SENSORS.map(|s| s.name).join(", ")
                )
            })
    }

    pub fn all() -> impl Iterator<Item = Sensor> {
        (0..SENSORS.len()).map(Sensor)
    }

    pub fn info(self) -> &'static SensorInfo {
        &SENSORS[self.0]
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Its relative r, g, b sensitivities (peak about 1), as published.
    pub fn sensitivities(self) -> &'static [Spectrum; 3] {
        &tables().sensors[self.0]
    }
}

/// CIE standard illuminant D65, relative spectral power.
pub fn d65() -> &'static Spectrum {
    &tables().d65
}

/// CIE XYZ of a reflectance `r` lit by D65 and seen by the CIE 1931 2° observer, scaled so a perfect
/// white has Y = 1.
pub fn xyz_d65(r: &Spectrum) -> Vec3 {
    let t = tables();
    let y_white: f64 = (0..SAMPLES).map(|i| t.d65[i] * t.cmf[1][i]).sum();
    [0, 1, 2].map(|k| {
        (0..SAMPLES)
            .map(|i| r[i] * t.d65[i] * t.cmf[k][i])
            .sum::<f64>()
            / y_white
    })
}

/// Linear Rec. 709 / sRGB primaries, D65 white, from CIE XYZ (IEC 61966-2-1).
pub fn rec709_from_xyz(x: Vec3) -> Vec3 {
    mul(&XYZ_TO_REC709, x)
}

/// CIE XYZ from linear Rec. 709 (IEC 61966-2-1).
pub fn xyz_from_rec709(c: Vec3) -> Vec3 {
    mul(&REC709_TO_XYZ, c)
}

/// The matrix of IEC 61966-2-1 (sRGB), linear Rec. 709 → XYZ.
pub const REC709_TO_XYZ: [[f64; 3]; 3] = [
    [0.4124564, 0.3575761, 0.1804375],
    [0.2126729, 0.7151522, 0.0721750],
    [0.0193339, 0.1191920, 0.9503041],
];
/// Its inverse.
pub const XYZ_TO_REC709: [[f64; 3]; 3] = [
    [3.2404542, -1.5371385, -0.4985314],
    [-0.9692660, 1.8760108, 0.0415560],
    [0.0556434, -0.2040259, 1.0572252],
];

/// A row-major 3 × 3 matrix (the interface of this module) as glam's.
fn mat3(m: &[[f64; 3]; 3]) -> DMat3 {
    DMat3::from_rows(m[0].into(), m[1].into(), m[2].into())
}

/// `m · v`.
pub fn mul(m: &[[f64; 3]; 3], v: Vec3) -> Vec3 {
    (mat3(m) * DVec3::from(v)).to_array()
}

fn gaussian(centre_nm: f64, fwhm_nm: f64) -> Spectrum {
    let s = fwhm_nm / 2.354_820_045;
    std::array::from_fn(|i| (-0.5 * ((wavelength_nm(i) - centre_nm) / s).powi(2)).exp())
}

/// The rig's white LED: a phosphor-converted high-power LED — a blue InGaN pump at 450 nm with a
/// broad yellow-green garnet phosphor (545 nm) and a red nitride phosphor (630 nm), a "high CRI" white
/// of about 4500 K near the Planckian locus, as a datasheet draws one. `tilt` scales the pump by
/// 1 + 4 · tilt (LEDs of one bin differ by a few percent: the `led-colour` effect): +0.05 makes it
/// about 300 K bluer, −0.05 as much warmer.
pub fn white_led(tilt: f64) -> Spectrum {
    let pump = gaussian(450.0, 22.0);
    let green = gaussian(545.0, 105.0);
    let red = gaussian(630.0, 95.0);
    std::array::from_fn(|i| 1.2 * (1.0 + 4.0 * tilt) * pump[i] + 0.85 * green[i] + 0.65 * red[i])
}

/// Sensor `sensor`'s raw response (r, g, b) to a reflectance `r` under `light`, on the scale where a
/// perfect white under the nominal LED ([`white_led`]`(0)`) gives green 1.
pub fn camera_response(sensor: Sensor, r: &Spectrum, light: &Spectrum) -> Vec3 {
    let camera = sensor.sensitivities();
    static G_WHITE: OnceLock<Vec<f64>> = OnceLock::new();
    let g_white = G_WHITE.get_or_init(|| {
        let nominal = white_led(0.0);
        Sensor::all()
            .map(|s| {
                let g = &s.sensitivities()[1];
                (0..SAMPLES).map(|i| nominal[i] * g[i]).sum()
            })
            .collect()
    })[sensor.0];
    [0, 1, 2].map(|k| {
        (0..SAMPLES)
            .map(|i| r[i] * light[i] * camera[k][i])
            .sum::<f64>()
            / g_white
    })
}

/// Smooth reflectance spectra for colours given as linear Rec. 709 reflectance (the built-in sample,
/// photographs): each of the three basis spectra returned has the Rec. 709 colour of one primary under
/// D65 (basis k: (1, 0, 0), (0, 1, 0), (0, 0, 1)), so a colour c is the spectrum Σ c_k · basis_k —
/// linear and exact in colour under D65. The basis is made from three smooth bands that partition the
/// spectrum (blue below about 495 nm, red above about 585 nm, green between; they sum to 1 at every
/// wavelength), so white is the flat reflectance of 1 and a grey is flat, as natural neutrals are; a
/// saturated colour dips a little below 0 somewhere (used only through the linear camera, never shown).
pub fn rec709_basis() -> &'static [Spectrum; 3] {
    static B: OnceLock<[Spectrum; 3]> = OnceLock::new();
    B.get_or_init(|| {
        let sigmoid = |i: usize, edge: f64| 1.0 / (1.0 + (-(wavelength_nm(i) - edge) / 12.0).exp());
        let red: Spectrum = std::array::from_fn(|i| sigmoid(i, 585.0));
        let blue: Spectrum = std::array::from_fn(|i| 1.0 - sigmoid(i, 495.0));
        let green: Spectrum = std::array::from_fn(|i| 1.0 - red[i] - blue[i]);
        let bands = [red, green, blue];
        // t[k][j]: primary k's amount in band j's colour.
        let colours = bands.map(|b| rec709_from_xyz(xyz_d65(&b)));
        let t = [0, 1, 2].map(|k| [0, 1, 2].map(|j| colours[j][k]));
        let inv = invert3(&t).expect("the three bands have independent colours");
        // basis_k = Σ_j bands_j · inv[j][k]
        [0, 1, 2]
            .map(|k| std::array::from_fn(|i| (0..3).map(|j| bands[j][i] * inv[j][k]).sum::<f64>()))
    })
}

/// The inverse of a 3 × 3 matrix, `None` when (numerically) singular: a determinant below 1e-12 in
/// magnitude, or not finite.
pub fn invert3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let m = mat3(m);
    let det = m.determinant();
    if !det.is_finite() || det.abs() < 1e-12 {
        return None;
    }
    let inv = m.try_inverse()?;
    Some([0, 1, 2].map(|r| inv.row(r).to_array()))
}

/// What the simulated camera (sensor and light) sees under one LED: its response to each ColorChecker patch, to a
/// spectrally flat reflectance of 1 (the table, a white target), and the 3 × 3 map from a colour given
/// as linear Rec. 709 reflectance ([`rec709_basis`]) to camera RGB.
#[derive(Clone, Debug)]
pub struct SpectralCamera {
    pub patches: Vec<Vec3>,
    pub flat: Vec3,
    /// Column k: the camera's response to basis spectrum k.
    pub from_rec709: [[f64; 3]; 3],
}

impl SpectralCamera {
    pub fn new(sensor: Sensor, light: &Spectrum) -> SpectralCamera {
        let (_, chart) = chart_patches();
        let cols = rec709_basis().map(|b| camera_response(sensor, &b, light));
        SpectralCamera {
            patches: chart
                .iter()
                .map(|r| camera_response(sensor, r, light))
                .collect(),
            flat: camera_response(sensor, &[1.0; SAMPLES], light),
            from_rec709: [0, 1, 2].map(|k| [0, 1, 2].map(|j| cols[j][k])),
        }
    }

    /// Camera RGB of a colour given as linear Rec. 709 reflectance.
    pub fn rgb(&self, c: Vec3) -> Vec3 {
        mul(&self.from_rec709, c)
    }
}

/// CIE 1931 xy chromaticity of a light (for reports: the LED's white point).
pub fn chromaticity(light: &Spectrum) -> [f64; 2] {
    let t = tables();
    let xyz = [0, 1, 2].map(|k| (0..SAMPLES).map(|i| light[i] * t.cmf[k][i]).sum::<f64>());
    let s = xyz[0] + xyz[1] + xyz[2];
    [xyz[0] / s, xyz[1] / s]
}

/// Correlated colour temperature from xy, kelvin (McCamy 1992; within a few kelvin near the
/// Planckian locus from 2800 to 6500 K).
pub fn cct_mccamy(xy: [f64; 2]) -> f64 {
    let n = (xy[0] - 0.3320) / (xy[1] - 0.1858);
    -449.0 * n.powi(3) + 3525.0 * n * n - 6823.3 * n + 5520.33
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_parse_and_d65_white_is_the_standard_white_point() {
        let w = xyz_d65(&[1.0; SAMPLES]);
        // ISO 11664-2 tabulated at 5 nm: (0.9504, 1, 1.0888).
        assert!(
            (w[0] - 0.9504).abs() < 1e-3 && (w[2] - 1.0888).abs() < 1e-3,
            "{w:?}"
        );
        let (names, chart) = chart_patches();
        assert_eq!((names.len(), chart.len()), (24, 24));
        assert_eq!(names[0], "dark skin");
        assert!(names[23].starts_with("black"));
    }

    #[test]
    fn the_rec709_basis_reproduces_every_primary_under_d65() {
        let b = rec709_basis();
        for (k, s) in b.iter().enumerate() {
            let c = rec709_from_xyz(xyz_d65(s));
            for (j, v) in c.iter().enumerate() {
                let want = if j == k { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-9, "basis {k}: {c:?}");
            }
        }
    }

    #[test]
    fn white_upsamples_to_the_flat_spectrum() {
        let b = rec709_basis();
        for (i, ((r, g), b)) in b[0].iter().zip(&b[1]).zip(&b[2]).enumerate() {
            let sum = r + g + b;
            assert!((sum - 1.0).abs() < 2e-3, "{} nm: {sum}", wavelength_nm(i));
        }
    }

    #[test]
    fn the_led_is_a_cool_white_and_its_tilt_moves_the_colour_temperature() {
        let t0 = cct_mccamy(chromaticity(&white_led(0.0)));
        let tb = cct_mccamy(chromaticity(&white_led(0.05)));
        let tw = cct_mccamy(chromaticity(&white_led(-0.05)));
        assert!((4000.0..7000.0).contains(&t0), "{t0} K");
        assert!(tb > t0 + 100.0 && tw < t0 - 100.0, "{tw} {t0} {tb}");
    }

    #[test]
    fn the_raw_camera_is_not_colorimetric() {
        // White under the nominal LED: green 1 by construction, red and blue well off it — for every
        // sensor.
        for s in Sensor::all() {
            let w = camera_response(s, &[1.0; SAMPLES], &white_led(0.0));
            assert!((w[1] - 1.0).abs() < 1e-12, "{}", s.name());
            assert!(
                (w[0] - 1.0).abs() > 0.1 || (w[2] - 1.0).abs() > 0.1,
                "{}: {w:?}",
                s.name()
            );
        }
    }

    #[test]
    fn every_sensor_loads_peaks_near_one_and_is_named() {
        for s in Sensor::all() {
            for (k, ch) in s.sensitivities().iter().enumerate() {
                let peak = ch.iter().copied().fold(0.0, f64::max);
                assert!(
                    (0.2..=1.05).contains(&peak),
                    "{} channel {k}: {peak}",
                    s.name()
                );
            }
            assert_eq!(Sensor::from_name(s.name()), Ok(s));
        }
        assert_eq!(Sensor::default().name(), "canon-eos-5d-mark-ii");
        // Blue peaks below green, green below red, as any Bayer sensor's.
        let argmax = |c: &Spectrum| (0..SAMPLES).max_by(|&a, &b| c[a].total_cmp(&c[b])).unwrap();
        for s in Sensor::all() {
            let [r, g, b] = s.sensitivities();
            assert!(
                argmax(b) < argmax(g) && argmax(g) < argmax(r),
                "{}",
                s.name()
            );
        }
        let e = Sensor::from_name("nikon-d1").unwrap_err();
        assert!(
            e.contains("nikon-d1") && e.contains("canon-eos-5d-mark-ii"),
            "{e}"
        );
    }
}
