//! FRAMES.csv: the list of captured images and the light direction of each.
//!
//! ```text
//! path,theta_deg,phi_deg
//! frames/t05.625_p000.png,5.625,0
//! "frames/with, comma.png",5.625,30
//! ```
//!
//! The first line is exactly that header (a UTF-8 byte-order mark and spaces around names are
//! tolerated). One row per image; paths are relative to the CSV's folder; fields may be quoted with `"`
//! (a doubled `""` inside quotes is one quote; read by the `csv` crate, RFC 4180, so a `"` inside an
//! unquoted field is a literal character). A quoted field may not span lines (an unclosed quote is an
//! error naming its row). Blank lines are skipped. θ is in [0, 90] degrees, φ in
//! [0, 360). The θ axis and the φ axis of the grid are the sorted distinct values, and every (θ, φ) cell
//! needs exactly one row. Errors name the 1-based line number ("row 7").

use abtf::AngleGrid;
use abtf_capture::error::{CliError, Context, Result};
use std::path::{Path, PathBuf};

/// The header line every manifest starts with.
pub const HEADER: [&str; 3] = ["path", "theta_deg", "phi_deg"];

/// One image of the manifest.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// 1-based line number in the CSV.
    pub row: usize,
    /// The image, resolved against the CSV's folder.
    pub path: PathBuf,
    /// The path as written in the CSV (for messages).
    pub written_path: String,
    pub theta_deg: f32,
    pub phi_deg: f32,
}

/// A checked manifest: the grid and the frames in layer order (θ-major: all φ of the first θ first).
#[derive(Clone, Debug)]
pub struct Manifest {
    pub grid: AngleGrid,
    /// `grid.measured_node_count()` frames; frame `i` is layer `i`.
    pub frames: Vec<Frame>,
}

impl Manifest {
    /// Reads and checks a manifest file.
    pub fn load(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).with_context(|| {
            format!(
                "cannot read the manifest {} (give --manifest the path of a FRAMES.csv)",
                path.display()
            )
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Manifest::parse(&text, dir)
            .with_context(|| format!("{} is not a usable manifest", path.display()))
    }

    /// Parses manifest text; image paths are resolved against `dir`.
    pub fn parse(text: &str, dir: &Path) -> Result<Manifest> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // Records with their 1-based line numbers (the csv crate skips blank lines itself).
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(text.as_bytes());
        let mut records = Vec::new();
        // The 1-based line a record starts on (what `row N` means), from its byte offset, which the
        // csv crate gives before the line ends and blank lines it skipped; counted on from the previous
        // record, so the whole file is scanned once.
        let bytes = text.as_bytes();
        let (mut scanned, mut line) = (0usize, 1usize);
        let mut line_at = |byte: u64| {
            let mut b = (byte as usize).min(bytes.len());
            while b < bytes.len() && matches!(bytes[b], b'\r' | b'\n') {
                b += 1;
            }
            if b >= scanned {
                line += bytes[scanned..b].iter().filter(|&&c| c == b'\n').count();
                scanned = b;
            }
            line
        };
        for record in reader.records() {
            let record = record.map_err(|e| {
                let row = e.position().map_or(0, |p| line_at(p.byte()));
                row_err(row, format!("not a CSV record: {e}"))
            })?;
            let row = record.position().map_or(0, |p| line_at(p.byte()));
            if record.iter().any(|f| f.contains('\n') || f.contains('\r')) {
                return Err(row_err(
                    row,
                    "a quoted field is not closed (fields cannot span lines)",
                ));
            }
            let fields: Vec<String> = record.iter().map(str::to_owned).collect();
            // A line of spaces is a record of one blank field: skipped like an empty line.
            if fields.len() == 1 && fields[0].trim().is_empty() {
                continue;
            }
            records.push((row, fields));
        }
        let mut records = records.into_iter();
        let Some((header_row, names)) = records.next() else {
            return Err(CliError::msg(format!(
                "the file is empty; it must start with the header line `{}`",
                HEADER.join(",")
            )));
        };
        let names: Vec<&str> = names.iter().map(|s| s.trim()).collect();
        if names != HEADER {
            return Err(row_err(
                header_row,
                format!(
                    "the header is `{}`; it must be exactly `{}` (columns in that order)",
                    names.join(","),
                    HEADER.join(",")
                ),
            ));
        }

        let mut frames = Vec::new();
        for (row, fields) in records {
            frames.push(parse_row(row, &fields, dir)?);
        }
        if frames.is_empty() {
            return Err(CliError::msg(
                "the manifest has a header but no rows; add one row per image",
            ));
        }
        arrange(frames)
    }
}

fn row_err(row: usize, msg: impl std::fmt::Display) -> CliError {
    CliError::msg(format!("row {row}: {msg}"))
}

fn parse_row(row: usize, fields: &[String], dir: &Path) -> Result<Frame> {
    if fields.len() != 3 {
        return Err(row_err(
            row,
            format!(
                "{} fields; each row needs 3: path,theta_deg,phi_deg (quote a path that holds a comma)",
                fields.len()
            ),
        ));
    }
    let written_path = fields[0].trim().to_string();
    if written_path.is_empty() {
        return Err(row_err(row, "the path is empty"));
    }
    let number = |i: usize, name: &str| -> Result<f64> {
        let s = fields[i].trim();
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| row_err(row, format!("{name} {s:?} is not a number (degrees)")))
    };
    let theta = number(1, "theta_deg")?;
    let phi = number(2, "phi_deg")?;
    if !(0.0..=90.0).contains(&theta) {
        return Err(row_err(
            row,
            format!("theta_deg {theta} is outside [0, 90] (θ is measured from the normal)"),
        ));
    }
    if !(0.0..360.0).contains(&phi) {
        return Err(row_err(
            row,
            format!(
                "phi_deg {phi} is outside [0, 360) (write it as {}°)",
                phi.rem_euclid(360.0)
            ),
        ));
    }
    let (theta_deg, phi_deg) = (theta as f32, phi as f32);
    if phi_deg >= 360.0 {
        return Err(row_err(
            row,
            format!("phi_deg {phi} rounds to 360°; write 0"),
        ));
    }
    Ok(Frame {
        row,
        path: dir.join(&written_path),
        written_path,
        theta_deg,
        phi_deg,
    })
}

fn fmt_deg(v: f32) -> String {
    format!("{v}°")
}

/// Builds the grid from the distinct angles and orders the frames by layer; every cell exactly once.
fn arrange(frames: Vec<Frame>) -> Result<Manifest> {
    let mut thetas: Vec<f32> = frames.iter().map(|f| f.theta_deg).collect();
    let mut phis: Vec<f32> = frames.iter().map(|f| f.phi_deg).collect();
    for v in [&mut thetas, &mut phis] {
        v.sort_by(f32::total_cmp);
        v.dedup();
    }
    let (nt, np) = (thetas.len(), phis.len());
    let index = |v: &[f32], a: f32| v.binary_search_by(|x| x.total_cmp(&a)).unwrap();
    let mut cells: Vec<Option<usize>> = vec![None; nt * np];
    for (i, f) in frames.iter().enumerate() {
        let cell = index(&thetas, f.theta_deg) * np + index(&phis, f.phi_deg);
        if let Some(prev) = cells[cell] {
            return Err(row_err(
                f.row,
                format!(
                    "θ {}, φ {} is already given by row {} — every grid cell needs exactly one image; \
                     remove one of the two rows",
                    fmt_deg(f.theta_deg),
                    fmt_deg(f.phi_deg),
                    frames[prev].row
                ),
            ));
        }
        cells[cell] = Some(i);
    }
    if let Some(missing) = cells.iter().position(Option::is_none) {
        let (t, p) = (thetas[missing / np], phis[missing % np]);
        let rows_with = |pred: &dyn Fn(&Frame) -> bool| -> String {
            let rows: Vec<String> = frames
                .iter()
                .filter(|f| pred(f))
                .take(6)
                .map(|f| f.row.to_string())
                .collect();
            rows.join(", ")
        };
        return Err(CliError::msg(format!(
            "no row for θ {}, φ {}: θ {} appears on row(s) {} and φ {} on row(s) {}, so the grid \
             ({nt} θ × {np} φ) needs that cell too — add a row for it, or fix the angle in the row \
             that should have it",
            fmt_deg(t),
            fmt_deg(p),
            fmt_deg(t),
            rows_with(&|f| f.theta_deg == t),
            fmt_deg(p),
            rows_with(&|f| f.phi_deg == p),
        )));
    }
    let grid = AngleGrid::new(thetas, phis).context("the angles do not form a valid grid")?;
    let mut slots: Vec<Option<Frame>> = frames.into_iter().map(Some).collect();
    let ordered = cells
        .iter()
        .map(|c| {
            slots[c.expect("all cells present")]
                .take()
                .expect("each frame once")
        })
        .collect();
    Ok(Manifest {
        grid,
        frames: ordered,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Manifest> {
        Manifest::parse(text, Path::new("dir"))
    }

    #[test]
    fn rows_are_ordered_theta_major_whatever_the_file_order() {
        let m = parse(
            "path,theta_deg,phi_deg\nb.png,30,90\na.png,10,90\n\n\"c, d.png\",10,0\nd.png,30,0\n",
        )
        .unwrap();
        assert_eq!(m.grid.theta_deg(), &[10.0, 30.0]);
        assert_eq!(m.grid.phi_deg(), &[0.0, 90.0]);
        let names: Vec<&str> = m.frames.iter().map(|f| f.written_path.as_str()).collect();
        assert_eq!(names, ["c, d.png", "a.png", "d.png", "b.png"]);
        assert_eq!(m.frames[0].row, 5);
        assert_eq!(m.frames[0].path, Path::new("dir").join("c, d.png"));
    }

    #[test]
    fn quoted_fields_unescape_doubled_quotes() {
        let m = parse("path,theta_deg,phi_deg\n\"a \"\"b\"\".png\", 10 ,0\n").unwrap();
        assert_eq!(m.frames[0].written_path, "a \"b\".png");
        // An unclosed quote runs to the end of the file: refused, naming its row.
        let e = parse("path,theta_deg,phi_deg\n\"open,10,0\nb.png,10,0\n").unwrap_err();
        assert!(
            e.to_string().starts_with("row 2:") && e.to_string().contains("not closed"),
            "{e}"
        );
        // RFC 4180: a quote inside an unquoted field is part of it.
        let m = parse("path,theta_deg,phi_deg\na\"b.png,10,0\n").unwrap();
        assert_eq!(m.frames[0].written_path, "a\"b.png");
        // Windows line ends and a byte-order mark.
        let m = parse("\u{feff}path,theta_deg,phi_deg\r\na.png,10,0\r\n\r\n").unwrap();
        assert_eq!(m.frames[0].row, 2);
    }

    #[test]
    fn bad_rows_are_named_by_line_number() {
        let e = parse("path,theta_deg,phi_deg\na.png,10,0\na2.png,10,0\n").unwrap_err();
        assert!(e.to_string().starts_with("row 3:"), "{e}");
        assert!(e.to_string().contains("row 2"), "{e}");
        let e = parse("path,theta_deg,phi_deg\na.png,95,0\n").unwrap_err();
        assert!(e.to_string().starts_with("row 2:"), "{e}");
        let e = parse("path,theta_deg,phi_deg\na.png,10,360\n").unwrap_err();
        assert!(e.to_string().contains("[0, 360)"), "{e}");
        let e = parse("path,theta_deg,phi_deg\na.png,ten,0\n").unwrap_err();
        assert!(e.to_string().contains("not a number"), "{e}");
        let e = parse("path,phi_deg,theta_deg\n").unwrap_err();
        assert!(e.to_string().starts_with("row 1:"), "{e}");
        let e = parse("path,theta_deg,phi_deg\na.png,10,0\nb.png,20,90\n").unwrap_err();
        assert!(e.to_string().contains("no row for θ 10°, φ 90°"), "{e}");
    }
}
