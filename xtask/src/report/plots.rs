//! The report's figures: SVG (text as SVG text) and PNG (text rasterised with DejaVu Sans, when the
//! font is installed) of the same chart.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One named series of (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A chart: points (`lines` false) or polylines, x optionally logarithmic.
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub lines: bool,
    pub series: &'a [Series],
    /// A horizontal reference line (a target), labelled.
    pub target: Option<(f64, &'a str)>,
}

const W: u32 = 900;
const H: u32 = 560;

/// Registers DejaVu Sans for the PNG backend; false when the font is missing (PNG then skipped).
pub fn init_fonts() -> bool {
    let path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    match std::fs::read(path) {
        Ok(bytes) => {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
        }
        Err(_) => false,
    }
}

/// Writes `<base>.svg` and, when `png`, `<base>.png`; returns the file names written.
pub fn write(chart: &Chart<'_>, base: &Path, png: bool) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let svg = base.with_extension("svg");
    {
        let root = SVGBackend::new(&svg, (W, H)).into_drawing_area();
        draw(chart, root).map_err(|e| format!("{}: {e}", svg.display()))?;
    }
    out.push(file_name(&svg));
    if png {
        let p = base.with_extension("png");
        {
            let root = BitMapBackend::new(&p, (W, H)).into_drawing_area();
            draw(chart, root).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        out.push(file_name(&p));
    }
    Ok(out)
}

fn file_name(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

fn bounds(chart: &Chart<'_>) -> ((f64, f64), (f64, f64)) {
    let pts = chart.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if let Some((t, _)) = chart.target {
        y0 = y0.min(t);
        y1 = y1.max(t);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (1.0, 10.0, 0.0, 1.0);
    }
    let (xm, ym) = if chart.log_x {
        (1.0, (y1 - y0).max(1.0) * 0.08)
    } else {
        ((x1 - x0).max(1e-9) * 0.05, (y1 - y0).max(1.0) * 0.08)
    };
    if chart.log_x {
        ((x0 / 1.5, x1 * 1.5), (y0 - ym, y1 + ym))
    } else {
        ((x0 - xm, x1 + xm), (y0 - ym, y1 + ym))
    }
}

fn draw<DB: DrawingBackend>(
    chart: &Chart<'_>,
    root: DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let ((x0, x1), (y0, y1)) = bounds(chart);
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
        RGBColor(0, 0, 0),
    ];
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60);
    macro_rules! body {
        ($ctx:expr) => {{
            let mut ctx = $ctx;
            ctx.configure_mesh()
                .x_desc(chart.x_label)
                .y_desc(chart.y_label)
                .label_style(("sans-serif", 13))
                .draw()?;
            if let Some((t, label)) = chart.target {
                ctx.draw_series(LineSeries::new(
                    vec![(x0, t), (x1, t)],
                    BLACK.mix(0.5).stroke_width(1),
                ))?
                .label(label)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.5)));
            }
            for (i, s) in chart.series.iter().enumerate() {
                let c = colors[i % colors.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                if chart.lines {
                    ctx.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?;
                }
                ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
            }
            ctx.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font(("sans-serif", 12))
                .position(SeriesLabelPosition::LowerRight)
                .draw()?;
        }};
    }
    if chart.log_x {
        body!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?);
    } else {
        body!(builder.build_cartesian_2d(x0..x1, y0..y1)?);
    }
    root.present()?;
    Ok(())
}
