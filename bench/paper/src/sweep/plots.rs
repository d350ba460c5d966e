//! Pictures of a sweep: a heat map of one result over two swept keys, or a line of it over one.
//! Axes with a single value do not count; log-spaced axes are drawn on a log scale.

use super::axes::{Axis, Grid};
use crate::plots::DrawError;
use bench::font::{FontError, load_font};
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Pixel size of a sweep's pictures.
const SIZE: (u32, u32) = (1100, 900);

/// Why a sweep's picture could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The font the pictures' text is drawn with is missing or unusable.
    #[error(transparent)]
    Font(#[from] FontError),
    /// The picture could not be drawn or written.
    #[error(transparent)]
    Draw(#[from] DrawError),
    /// A heat map was given other than one value per cell.
    #[error("{}: {values} values for a {rows} × {cols} grid", path.display())]
    ValueCount {
        /// The picture.
        path: PathBuf,
        /// The values given.
        values: usize,
        /// Rows of the grid.
        rows: usize,
        /// Columns of the grid.
        cols: usize,
    },
    /// `--plot` names a column `sweep.csv` does not have.
    #[error("--plot {metric}: no such column in sweep.csv; allowed: {}", allowed.join(", "))]
    NoColumn {
        /// The column asked for.
        metric: String,
        /// The table's columns.
        allowed: Vec<String>,
    },
}

/// A value for an axis tick: short, in the form that reads best for its size.
fn tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-2 {
        format!("{v:.2e}")
    } else {
        format!("{:.3}", v).trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

/// A heat map of `values` (one per point, first axis slowest) with `rows` along y and `cols`
/// along x, coloured from the smallest to the largest finite value; NaN cells are grey.
pub fn heat_map(
    path: &Path,
    title: &str,
    rows: &Axis,
    cols: &Axis,
    values: &[f64],
    label: &str,
) -> Result<(), PlotError> {
    load_font()?;
    let err = |e: &dyn std::fmt::Display| DrawError::new(path, e);
    let (ny, nx) = (rows.values.len(), cols.values.len());
    if values.len() != nx * ny {
        return Err(PlotError::ValueCount { path: path.to_path_buf(), values: values.len(), rows: ny, cols: nx });
    }
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo, if hi > lo { hi } else { lo + 1.0 }) } else { (0.0, 1.0) };
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 170);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..(nx as f64 - 0.5), -0.5..(ny as f64 - 0.5))
        .map_err(|e| err(&e))?;
    let at = |axis: &Axis, v: f64| axis.values.get(v.round().max(0.0) as usize).map_or(String::new(), |x| tick(*x));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx.min(8))
        .y_labels(ny.min(10))
        .x_label_formatter(&|v| at(cols, *v))
        .y_label_formatter(&|v| at(rows, *v))
        .x_desc(&cols.key)
        .y_desc(&rows.key)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    let colour = |v: f64| -> RGBColor {
        if v.is_finite() { ViridisRGB::get_color_normalized(v, lo, hi) } else { RGBColor(190, 190, 190) }
    };
    chart
        .draw_series((0..ny).flat_map(|r| (0..nx).map(move |c| (r, c))).map(|(r, c)| {
            let (x, y) = (c as f64, r as f64);
            Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], colour(values[r * nx + c]).filled())
        }))
        .map_err(|e| err(&e))?;
    // The colour bar.
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(70)
        .margin_bottom(70)
        .margin_right(10)
        .y_label_area_size(80)
        .caption(label, ("sans-serif", 14))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| err(&e))?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    let steps = 100;
    scale
        .draw_series((0..steps).map(|s| {
            let (a, b) = (lo + (hi - lo) * s as f64 / steps as f64, lo + (hi - lo) * (s + 1) as f64 / steps as f64);
            Rectangle::new([(0.0, a), (1.0, b)], colour((a + b) / 2.0).filled())
        }))
        .map_err(|e| err(&e))?;
    Ok(root.present().map_err(|e| err(&e))?)
}

/// A line of `values` (one per value of `axis`) against `axis`.
pub fn line_plot(path: &Path, title: &str, axis: &Axis, values: &[f64], label: &str) -> Result<(), PlotError> {
    load_font()?;
    let err = |e: &dyn std::fmt::Display| DrawError::new(path, e);
    let points: Vec<(f64, f64)> = axis
        .values
        .iter()
        .copied()
        .zip(values.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let (x0, x1) = axis.values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let (y0, y1) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (y0, y1) = if y0.is_finite() { (y0, y1) } else { (0.0, 1.0) };
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| err(&e))?;
    let style = ShapeStyle { color: RGBColor(31, 119, 180).to_rgba(), filled: true, stroke_width: 2 };
    macro_rules! draw {
        ($x_range:expr) => {{
            let mut chart = ChartBuilder::on(&root)
                .margin(16)
                .x_label_area_size(60)
                .y_label_area_size(90)
                .build_cartesian_2d($x_range, (y0 - pad)..(y1 + pad))
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(&axis.key)
                .y_desc(label)
                .x_labels(6)
                .max_light_lines(1)
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(|e| err(&e))?;
            chart.draw_series(LineSeries::new(points.iter().copied(), style)).map_err(|e| err(&e))?;
            chart.draw_series(points.iter().map(|p| Circle::new(*p, 4, style))).map_err(|e| err(&e))?;
        }};
    }
    if axis.log && x0 > 0.0 {
        draw!((x0..x1.max(x0 * 1.001)).log_scale());
    } else {
        draw!(x0..x1.max(x0 + 1e-12));
    }
    Ok(root.present().map_err(|e| err(&e))?)
}

/// The axes with more than one value.
pub fn varied_axes(grid: &Grid) -> Vec<&Axis> {
    grid.axes.iter().filter(|a| a.values.len() > 1).collect()
}

/// Draws, for each of `metrics` (columns of `sweep.csv`), a heat map if two keys vary or a line
/// plot if one does, into `dir` as `heatmap_<metric>.png` or `line_<metric>.png`. The table
/// must hold every point (a partial sweep is not drawn). Returns the files written.
pub fn draw_metrics(
    dir: &Path,
    grid: &Grid,
    columns: &BTreeMap<String, Vec<f64>>,
    metrics: &[String],
) -> Result<Vec<PathBuf>, PlotError> {
    let varied = varied_axes(grid);
    let rows = columns.get("point").map_or(0, Vec::len);
    if rows != grid.len() || !(1..=2).contains(&varied.len()) {
        return Ok(Vec::new());
    }
    let mut written = Vec::new();
    for metric in metrics {
        let values = columns.get(metric).ok_or_else(|| PlotError::NoColumn {
            metric: metric.clone(),
            allowed: columns.keys().cloned().collect(),
        })?;
        let title = format!("{metric} over the sweep");
        if let [row_axis, col_axis] = varied[..] {
            let path = dir.join(format!("heatmap_{metric}.png"));
            heat_map(&path, &title, row_axis, col_axis, values, metric)?;
            written.push(path);
        } else {
            let path = dir.join(format!("line_{metric}.png"));
            line_plot(&path, &title, varied[0], values, metric)?;
            written.push(path);
        }
    }
    Ok(written)
}
