//! Multi-panel line plots as PNG, with plotters' bitmap backend and a font
//! shipped in the repository (`assets/fonts/DejaVuSans.ttf`, Bitstream Vera
//! licence), so that plots render on a machine without any system font.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

/// The bundled font, registered as `sans-serif`.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Distinct colours for the series of one panel.
const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// Solid, in the panel's next colour.
    Solid,
    /// Dashed black (reference curves such as the analytic response).
    Reference,
    /// Unjoined dots, in the panel's next colour (individual runs).
    Points,
    /// Thin light grey (one of many runs).
    Faint,
    /// Thin red (a failed run among many).
    Failed,
    /// A filled area whose outline is the series (a percentile band: the
    /// upper curve forward, the lower one backward), light blue.
    Band,
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (none if empty).
    pub name: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values (NaN points are skipped).
    pub y: Vec<f64>,
    /// Style.
    pub line: Line,
}

/// One chart.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw the plot: {message}")]
pub struct PlotError {
    path: String,
    message: String,
}

fn register_bundled_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file checked in with the sources.
        let _ = register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Draws `panels` on a grid of `columns` columns under `title` into a PNG.
pub fn draw(path: &Path, title: &str, columns: usize, panels: &[Panel]) -> Result<(), PlotError> {
    register_bundled_font();
    let fail = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (760 * columns as u32, 440 * rows as u32 + 60);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root.titled(title, (FAMILY, 30)).map_err(|e| fail(&e))?;
    let areas = root.split_evenly((rows, columns));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_panel(area, panel).map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}

/// Values beyond this magnitude are left out of the axis ranges: a span
/// that overflows f64 sends plotters' tick computation into an endless loop.
const PLOTTABLE: f64 = 1e300;

/// The x and y ranges of a panel, padded so flat curves still show.
fn ranges(panel: &Panel) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let finite = |v: &[f64]| v.iter().copied().filter(|x| x.abs() <= PLOTTABLE).collect::<Vec<_>>();
    let xs: Vec<f64> = panel.series.iter().flat_map(|s| finite(&s.x)).collect();
    let ys: Vec<f64> = panel.series.iter().flat_map(|s| finite(&s.y)).collect();
    let span = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
    };
    let (x0, x1) = span(&xs);
    let (y0, y1) = span(&ys);
    let pad = ((y1 - y0) * 0.08).max(1e-9 * y0.abs().max(y1.abs())).max(1e-12);
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    (x0..x1, y0 - pad..y1 + pad)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (xr, yr) = ranges(panel);
    let (xspan, span) = (xr.end - xr.start, yr.end - yr.start);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FAMILY, 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(96)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .x_label_formatter(&|x| short(*x, xspan))
        .y_label_formatter(&|y| short(*y, span))
        .draw()?;
    let mut next = 0;
    for s in &panel.series {
        let points =
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (*x, *y));
        let name = s.name.clone();
        let named = !name.is_empty();
        match s.line {
            Line::Solid | Line::Faint | Line::Failed => {
                let style = match s.line {
                    Line::Faint => RGBColor(110, 110, 110).mix(0.5).stroke_width(1),
                    Line::Failed => RGBColor(214, 39, 40).mix(0.8).stroke_width(1),
                    _ => {
                        next += 1;
                        COLORS[(next - 1) % COLORS.len()].stroke_width(2)
                    }
                };
                let anno = chart.draw_series(LineSeries::new(points, style))?;
                if named {
                    let key = ShapeStyle {
                        stroke_width: 2,
                        ..style
                    };
                    anno.label(name)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], key));
                }
            }
            Line::Reference => {
                let style = BLACK.stroke_width(2);
                let anno = chart.draw_series(DashedLineSeries::new(points, 7, 5, style))?;
                if named {
                    anno.label(name)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], style));
                }
            }
            Line::Points => {
                let color = COLORS[next % COLORS.len()].mix(0.6);
                next += 1;
                let anno = chart.draw_series(points.map(|p| Circle::new(p, 3, color.filled())))?;
                if named {
                    anno.label(name)
                        .legend(move |(x, y)| Circle::new((x + 4, y), 3, color.filled()));
                }
            }
            Line::Band => {
                let fill = RGBColor(31, 119, 180).mix(0.22).filled();
                let anno = chart.draw_series(std::iter::once(Polygon::new(points.collect::<Vec<_>>(), fill)))?;
                if named {
                    anno.label(name)
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 24, y + 5)], fill));
                }
            }
        }
    }
    if panel.series.iter().all(|s| s.name.is_empty()) {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FAMILY, 15))
        .draw()
}

/// Axis numbers: plain for ordinary magnitudes, exponent form otherwise;
/// rounding noise (below 1e-9 of the axis span) shows as 0.
fn short(y: f64, span: f64) -> String {
    let a = y.abs();
    if a <= 1e-9 * span {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let s = format!("{y:.4}");
        let s = s.trim_end_matches('0');
        s.trim_end_matches('.').to_string()
    } else {
        format!("{y:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_renders_with_the_bundled_font() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.png");
        let x: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let panel = Panel {
            title: "A test".into(),
            x_label: "time (s)".into(),
            y_label: "deviation (m)".into(),
            series: vec![
                Series {
                    name: "sin".into(),
                    y: x.iter().map(|t| t.sin()).collect(),
                    x: x.clone(),
                    line: Line::Solid,
                },
                Series {
                    name: "ref".into(),
                    y: x.clone(),
                    x: x.clone(),
                    line: Line::Reference,
                },
                Series {
                    name: "flat".into(),
                    y: vec![0.0; 100],
                    x,
                    line: Line::Solid,
                },
            ],
        };
        draw(&path, "Title", 2, &[panel.clone(), panel]).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 10_000);
    }

    /// Values that span more than f64 can hold are drawn without hanging.
    #[test]
    fn extreme_values_do_not_hang_the_axes() {
        let dir = tempfile::tempdir().unwrap();
        let panel = Panel {
            title: "extremes".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                name: "s".into(),
                x: vec![-f64::MAX, 0.0, 1.0, f64::MAX, f64::INFINITY],
                y: vec![f64::MAX, -f64::MAX, 1e300, -1e300, f64::NAN],
                line: Line::Solid,
            }],
        };
        let (xr, yr) = ranges(&panel);
        assert!((xr.end - xr.start).is_finite() && (yr.end - yr.start).is_finite());
        draw(&dir.path().join("e.png"), "extremes", 1, &[panel]).unwrap();
    }

    #[test]
    fn axis_numbers_are_short() {
        assert_eq!(short(0.1, 1.0), "0.1");
        assert_eq!(short(-0.0125, 1.0), "-0.0125");
        assert_eq!(short(2.0, 1.0), "2");
        assert_eq!(short(1.5e-7, 1e-6), "1.50e-7");
        assert_eq!(short(-1.1e-16, 0.6), "0");
    }
}
