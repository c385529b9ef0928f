//! Figures: a small description of panels, axes and series, drawn with plotters to SVG
//! and PNG. Text uses the DejaVu Sans font shipped in `assets/`, so nothing needs to be
//! installed.

use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Pixel size of one panel.
const PANEL_SIZE: (u32, u32) = (640, 480);
/// Series colours, in order (colour-blind-safe Okabe–Ito palette).
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// The shipped label font.
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// An axis: its label (with units) and whether it is logarithmic.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Label, units included.
    pub label: String,
    /// Logarithmic (base 10) scale.
    pub log: bool,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: &str) -> Self {
        Self {
            label: label.into(),
            log: false,
        }
    }

    /// A logarithmic axis.
    pub fn log(label: &str) -> Self {
        Self {
            label: label.into(),
            log: true,
        }
    }

    fn map(&self, v: f64) -> Option<f64> {
        if self.log {
            (v > 0.0 && v.is_finite()).then(|| v.log10())
        } else {
            v.is_finite().then_some(v)
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone)]
pub enum Style {
    /// Markers, with optional symmetric vertical error bars.
    Points {
        /// One error per point (same units as y).
        y_err: Option<Vec<f64>>,
    },
    /// A polyline through the points.
    Line,
    /// Bars of the given width centred on each x, from 0 to y.
    Bars {
        /// Bar width in x units.
        width: f64,
    },
    /// Line segments `[(x0, y0), (x1, y1)]`, one per pair of points, with a stroke width.
    Segments {
        /// Stroke width in pixels.
        stroke: u32,
    },
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry (empty: none).
    pub label: String,
    /// The points (for segments: consecutive pairs).
    pub points: Vec<(f64, f64)>,
    /// How to draw them.
    pub style: Style,
    /// Palette index, or `None` for light grey.
    pub colour: Option<usize>,
}

impl Series {
    /// Markers with error bars.
    pub fn points(
        label: &str,
        points: Vec<(f64, f64)>,
        y_err: Option<Vec<f64>>,
        colour: usize,
    ) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Points { y_err },
            colour: Some(colour),
        }
    }

    /// A line.
    pub fn line(label: &str, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Line,
            colour: Some(colour),
        }
    }
}

/// One panel: a title, two axes and its series.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Series, drawn in order.
    pub series: Vec<Series>,
}

/// A figure: panels on a grid, saved as `<name>.svg` and `<name>.png`.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem.
    pub name: String,
    /// Caption for the report.
    pub caption: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
}

impl Figure {
    /// A one-panel figure.
    pub fn single(name: &str, caption: &str, panel: Panel) -> Self {
        Self {
            name: name.into(),
            caption: caption.into(),
            panels: vec![panel],
            columns: 1,
        }
    }

    /// Writes `<dir>/<name>.svg` and `<dir>/<name>.png`; returns the SVG path.
    pub fn save(&self, dir: &Path) -> Result<PathBuf, String> {
        let svg = self.save_svg(dir)?;
        let (size, rows, columns) = self.layout();
        let png = dir.join(format!("{}.png", self.name));
        self.draw(
            BitMapBackend::new(&png, size).into_drawing_area(),
            rows,
            columns,
        )
        .map_err(|e| format!("{}: {e}", png.display()))?;
        Ok(svg)
    }

    /// Writes `<dir>/<name>.svg` alone; returns its path.
    pub fn save_svg(&self, dir: &Path) -> Result<PathBuf, String> {
        register_font();
        let (size, rows, columns) = self.layout();
        let svg = dir.join(format!("{}.svg", self.name));
        self.draw(
            SVGBackend::new(&svg, size).into_drawing_area(),
            rows,
            columns,
        )
        .map_err(|e| format!("{}: {e}", svg.display()))?;
        Ok(svg)
    }

    /// The figure drawn as pixels: `(width, height, rgb)`, `rgb` row by row from the
    /// top, three bytes per pixel (what a PNG of it holds).
    pub fn rgb(&self) -> Result<(u32, u32, Vec<u8>), String> {
        register_font();
        let (size, rows, columns) = self.layout();
        let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
        self.draw(
            BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area(),
            rows,
            columns,
        )?;
        Ok((size.0, size.1, pixels))
    }

    /// Pixel size, rows and columns of the figure's grid.
    fn layout(&self) -> ((u32, u32), usize, usize) {
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let size = (PANEL_SIZE.0 * columns as u32, PANEL_SIZE.1 * rows as u32);
        (size, rows, columns)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
        rows: usize,
        columns: usize,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        for (panel, area) in self.panels.iter().zip(root.split_evenly((rows, columns))) {
            draw_panel(panel, &area).map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())
    }
}

/// Writes `frames` (figures of one layout) to `path` as an animated GIF, each shown
/// `delay_ms` milliseconds and the last `hold` times as long.
pub fn save_film(frames: &[Figure], path: &Path, delay_ms: u32, hold: usize) -> Result<(), String> {
    register_font();
    let Some(first) = frames.first() else {
        return Err("a film needs at least one frame".into());
    };
    let (size, rows, columns) = first.layout();
    let failed = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = BitMapBackend::gif(path, size, delay_ms)
        .map_err(|e| failed(&e))?
        .into_drawing_area();
    let last = frames.len() - 1;
    for (k, frame) in frames.iter().enumerate() {
        let repeats = if k == last { hold.max(1) } else { 1 };
        for _ in 0..repeats {
            frame
                .draw(root.clone(), rows, columns)
                .map_err(|e| failed(&e))?;
        }
    }
    Ok(())
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; failing to parse it is a build defect.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the shipped DejaVu Sans font does not parse"));
    });
}

/// Data range of the panel in mapped (log10 where logarithmic) coordinates, padded.
fn ranges(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for series in &panel.series {
        let errs = match &series.style {
            Style::Points { y_err: Some(e) } => Some(e),
            _ => None,
        };
        for (k, &(x, y)) in series.points.iter().enumerate() {
            let e = errs.map_or(0.0, |e| e[k]);
            let xs = [x - bar_half_width(series), x + bar_half_width(series)];
            for xv in xs.iter().filter_map(|&v| panel.x.map(v)) {
                x0 = x0.min(xv);
                x1 = x1.max(xv);
            }
            let mut ys = vec![y - e, y + e];
            if matches!(series.style, Style::Bars { .. }) {
                ys.push(0.0);
            }
            for yv in ys.iter().filter_map(|&v| panel.y.map(v)) {
                y0 = y0.min(yv);
                y1 = y1.max(yv);
            }
        }
    }
    let pad = |a: f64, b: f64| {
        if a > b {
            (0.0, 1.0)
        } else {
            let p = if b > a {
                0.05 * (b - a)
            } else {
                0.5 * a.abs().max(1.0)
            };
            (a - p, b + p)
        }
    };
    (pad(x0, x1), pad(y0, y1))
}

fn bar_half_width(series: &Series) -> f64 {
    match series.style {
        Style::Bars { width } => width / 2.0,
        _ => 0.0,
    }
}

/// The corner of the plot with the fewest data points (upper right on ties), where
/// the legend hides the least: each corner box is 40% wide and 35% high.
fn legend_corner(panel: &Panel, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let inside = |(x, y): (f64, f64), right: bool, upper: bool| {
        let fx = (x - x0) / (x1 - x0);
        let fy = (y - y0) / (y1 - y0);
        (if right { fx > 0.6 } else { fx < 0.4 }) && (if upper { fy > 0.65 } else { fy < 0.35 })
    };
    let points: Vec<(f64, f64)> = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter_map(|&(x, y)| Some((panel.x.map(x)?, panel.y.map(y)?)))
        .collect();
    corners
        .into_iter()
        .min_by_key(|&(_, right, upper)| {
            points.iter().filter(|&&p| inside(p, right, upper)).count()
        })
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0)
}

/// Tick label of a mapped coordinate, in one format per axis: linear values as
/// decimals (or `1.0e8` beyond them); a logarithmic axis spanning a decade or more
/// (`span`, in decades) as powers of ten `10³` with the ticks between them unlabelled,
/// a narrower one as `3.16e3`.
fn tick(log: bool, span: f64, v: f64) -> String {
    if !log {
        let a = v.abs();
        return if a == 0.0 || (1e-3..1e4).contains(&a) {
            let s = format!("{v:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            format!("{v:.1e}")
        };
    }
    if span < 1.0 {
        return format!("{:.2e}", 10f64.powf(v));
    }
    let power = v.round();
    if (v - power).abs() > 1e-9 {
        return String::new();
    }
    let exponent: String = format!("{power:.0}")
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    format!("10{exponent}")
}

/// Draws `panel` on `area`: its axes, its series and their legend.
fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let ((x0, x1), (y0, y1)) = ranges(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(46)
        .y_label_area_size(68)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (xlog, ylog) = (panel.x.log, panel.y.log);
    let xf = move |v: &f64| tick(xlog, x1 - x0, *v);
    let yf = move |v: &f64| tick(ylog, y1 - y0, *v);
    chart
        .configure_mesh()
        .x_desc(panel.x.label.as_str())
        .y_desc(panel.y.label.as_str())
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let mut legend = false;
    for series in &panel.series {
        legend |= draw_series(&mut chart, panel, series, y0)?;
    }
    if legend {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(legend_corner(panel, (x0, x1), (y0, y1)))
            .draw()?;
    }
    Ok(())
}

/// A panel's chart: `f64` coordinates on both axes (logarithmic axes are mapped before).
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws `series` of `panel` on `chart` (`y0`: the bottom of the y range, the bars'
/// base where 0 is off the axis) with its legend entry; whether it has one.
fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    panel: &Panel,
    series: &Series,
    y0: f64,
) -> Result<bool, DrawingAreaErrorKind<DB::ErrorType>> {
    let colour = series
        .colour
        .map_or(RGBColor(190, 190, 190), |c| PALETTE[c % PALETTE.len()]);
    let mapped: Vec<(f64, f64)> = series
        .points
        .iter()
        .map(|&(x, y)| (panel.x.map(x), panel.y.map(y)))
        .map(|(x, y)| (x.unwrap_or(f64::NAN), y.unwrap_or(f64::NAN)))
        .collect();
    let shown = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let drawn = match &series.style {
        Style::Points { y_err } => {
            if let Some(errs) = y_err {
                for (&(x, y), e) in series.points.iter().zip(errs) {
                    let (Some(xm), Some(lo), Some(hi)) =
                        (panel.x.map(x), panel.y.map(y - e), panel.y.map(y + e))
                    else {
                        continue;
                    };
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(xm, lo), (xm, hi)],
                        colour.stroke_width(1),
                    )))?;
                }
            }
            chart.draw_series(
                mapped
                    .iter()
                    .filter(shown)
                    .map(|&p| Circle::new(p, 4, colour.filled())),
            )?
        }
        Style::Line => chart.draw_series(LineSeries::new(
            mapped.iter().filter(shown).copied(),
            colour.stroke_width(2),
        ))?,
        Style::Bars { width } => {
            let base = panel.y.map(0.0).unwrap_or(y0);
            chart.draw_series(series.points.iter().filter_map(|&(x, y)| {
                let l = panel.x.map(x - width / 2.0)?;
                let r = panel.x.map(x + width / 2.0)?;
                let top = panel.y.map(y)?;
                Some(Rectangle::new(
                    [(l, base), (r, top)],
                    colour.mix(0.5).filled(),
                ))
            }))?
        }
        Style::Segments { stroke } => chart.draw_series(
            mapped
                .chunks_exact(2)
                .filter(|pair| pair.iter().all(|p| shown(&p)))
                .map(|pair| PathElement::new(vec![pair[0], pair[1]], colour.stroke_width(*stroke))),
        )?,
    };
    if series.label.is_empty() {
        return Ok(false);
    }
    drawn
        .label(series.label.as_str())
        .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 14, y + 4)], colour.filled()));
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_show_values_not_logarithms() {
        assert_eq!(tick(false, 1.0, 0.25), "0.25");
        assert_eq!(tick(false, 1.0, 0.0), "0");
        assert_eq!(tick(false, 1.0, 3.2e6), "3.2e6");
        // A log axis over decades: powers of ten only, whatever the tick positions.
        assert_eq!(tick(true, 4.0, 2.0), "10²");
        assert_eq!(tick(true, 4.0, 8.0), "10⁸");
        assert_eq!(tick(true, 4.0, -3.0), "10⁻³");
        assert_eq!(tick(true, 4.0, 3.5), "");
        // Within a decade: one scientific format for every tick.
        assert_eq!(tick(true, 0.5, 3.5), "3.16e3");
        assert_eq!(tick(true, 0.5, 3.0), "1.00e3");
    }

    #[test]
    fn log_axes_drop_non_positive_values_and_ranges_cover_error_bars() {
        assert_eq!(Axis::log("x").map(0.0), None);
        assert_eq!(Axis::log("x").map(100.0), Some(2.0));
        let panel = Panel {
            title: String::new(),
            x: Axis::linear("x"),
            y: Axis::linear("y"),
            series: vec![Series::points(
                "",
                vec![(0.0, 1.0), (1.0, 2.0)],
                Some(vec![0.5, 0.5]),
                0,
            )],
        };
        let ((x0, x1), (y0, y1)) = ranges(&panel);
        assert!(x0 < 0.0 && x1 > 1.0 && y0 < 0.5 && y1 > 2.5);
    }
}
