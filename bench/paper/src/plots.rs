//! PNG figures of a run, in the layout of the paper's: one panel per joint, funnel boundaries
//! dashed, the prescribed time T marked.
//!
//! Text is drawn with DejaVu Sans, loaded from the system (Debian package `fonts-dejavu-core`).

use plotters::coord::CoordTranslate;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A picture could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct DrawError {
    /// The PNG file being drawn.
    pub path: PathBuf,
    /// What the plotting library said (a missing font, a folder that cannot be written, …).
    pub message: String,
}

impl DrawError {
    /// The error of drawing `path`, for the plotting library's `reason`.
    pub fn new(path: &Path, reason: &dyn std::fmt::Display) -> Self {
        Self { path: path.to_path_buf(), message: reason.to_string() }
    }
}

/// Pixel size of every figure.
pub const FIGURE_SIZE: (u32, u32) = (1200, 900);

/// One curve of a panel.
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// (t, value) points.
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed (funnel boundaries, references).
    pub dashed: bool,
    /// Colour index into the palette.
    pub colour: usize,
}

/// One panel: a title and its curves.
pub struct Panel {
    /// Panel title, e.g. `joint 3`.
    pub title: String,
    /// Curves.
    pub curves: Vec<Curve>,
}

/// The colours of curves, in order.
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

fn bounds(panel: &Panel) -> (f64, f64, f64, f64) {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for c in &panel.curves {
        for &(x, y) in &c.points {
            if x.is_finite() && y.is_finite() {
                b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
            }
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, -1.0, 1.0);
    }
    let pad = ((b.3 - b.2) * 0.05).max(1e-12);
    (b.0, b.1.max(b.0 + 1e-9), b.2 - pad, b.3 + pad)
}

/// Draws `panels` in a grid of `rows` × `cols` with a figure title, axis labels and, if given, a
/// vertical line at the prescribed time `t_mark`.
pub fn draw_figure(
    path: &Path,
    title: &str,
    y_label: &str,
    panels: &[Panel],
    (rows, cols): (usize, usize),
    t_mark: Option<f64>,
) -> Result<(), DrawError> {
    let err = |e: &dyn std::fmt::Display| DrawError::new(path, e);
    let root = BitMapBackend::new(path, FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(|e| err(&e))?;
    for (area, panel) in root.split_evenly((rows, cols)).iter().zip(panels) {
        let (x0, x1, y0, y1) = bounds(panel);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        mesh(&mut chart, "t (s)", y_label).map_err(|e| err(&e))?;
        for c in &panel.curves {
            let colour = PALETTE[c.colour % PALETTE.len()];
            let style =
                ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: if c.dashed { 1 } else { 2 } };
            let series = if c.dashed {
                chart.draw_series(DashedLineSeries::new(c.points.iter().copied(), 6, 4, style)).map_err(|e| err(&e))?
            } else {
                chart.draw_series(LineSeries::new(c.points.iter().copied(), style)).map_err(|e| err(&e))?
            };
            series.label(c.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour));
        }
        if let Some(t) = t_mark.filter(|t| *t > x0 && *t < x1) {
            chart
                .draw_series(DashedLineSeries::new(vec![(t, y0), (t, y1)], 3, 3, BLACK.stroke_width(1)))
                .map_err(|e| err(&e))?
                .label(format!("T = {t} s"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
        }
        legend(&mut chart, 12, SeriesLabelPosition::UpperRight).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

/// Draws the axes of a panel of `chart`, labelled `x_desc` and `y_desc`, in the figures' style.
pub(crate) fn mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .max_light_lines(0)
        .draw()
}

/// Draws the legend of `chart`'s labelled series, in `font_size` at `position`.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_size: u32,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font_size))
        .position(position)
        .draw()
}

/// Draws a latency percentile plot (HdrHistogram style): latency against 1/(1 − percentile) on a
/// log axis, one curve per named sample set (ns in, µs drawn).
pub fn draw_percentiles(path: &Path, title: &str, sets: &[(&str, Vec<u64>)]) -> Result<(), DrawError> {
    let err = |e: &dyn std::fmt::Display| DrawError::new(path, e);
    let root = BitMapBackend::new(path, FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut curves = Vec::new();
    let mut y_max: f64 = 1.0;
    for (name, samples) in sets {
        let mut s = samples.clone();
        s.sort_unstable();
        let n = s.len();
        if n == 0 {
            continue;
        }
        let points: Vec<(f64, f64)> = (0..n)
            .step_by((n / 2000).max(1))
            .chain(std::iter::once(n - 1))
            .map(|i| {
                let p = i as f64 / n as f64;
                ((1.0 / (1.0 - p)).max(1.0), s[i].max(1) as f64 / 1e3)
            })
            .collect();
        y_max = y_max.max(s[n - 1] as f64 / 1e3);
        curves.push((name.to_string(), points));
    }
    let x_max = sets.iter().map(|(_, s)| s.len() as f64).fold(10.0, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((1.0..x_max).log_scale(), (0.1..y_max * 1.2).log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("1/(1 − percentile)   (10 = p90, 100 = p99, 1000 = p99.9)")
        .y_desc("latency (µs)")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, (name, points)) in curves.into_iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour));
    }
    legend(&mut chart, 14, SeriesLabelPosition::UpperLeft).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}
