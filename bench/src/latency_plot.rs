//! `latency.png`: the HdrHistogram percentile-distribution picture of a run's latencies, as
//! HdrHistogram's own plotter draws `.hgrm` files: latency (log) against the percentile on a
//! 1/(1 − p) log axis out to 99.999 %, where the tail that makes deadline misses is as wide as
//! the median.
//!
//! Everything is read from the run folder's `<name>.hgrm` files (and the machine baseline's
//! `baseline_cpu<N>.hgrm` when the probe wrote them), so a folder copied elsewhere can be drawn
//! again. The `compare` binary draws several runs with the same functions.

use crate::summary::LATENCY_NAMES;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// File name of the picture in a run folder.
pub const LATENCY_PNG: &str = "latency.png";

/// Pixel size of the picture: small enough to stay well under 200 kB as a PNG.
pub const PICTURE_SIZE: (u32, u32) = (1000, 600);

/// The highest percentile drawn, as a fraction: 99.999 %.
pub const TOP_PERCENTILE: f64 = 0.99999;

/// Narrowest and widest legend column right of the chart, px: the legend never covers a curve.
const LEGEND_WIDTH: (u32, u32) = (160, 380);

/// Legend text size, px.
const LEGEND_FONT: u32 = 14;

/// Why a latency picture could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum LatencyPlotError {
    /// A latency histogram the run folder should hold is not there.
    #[error(
        "{} holds no {file}: not the folder of a finished run (launch writes round_trip.hgrm, compute.hgrm, sensor_one_way.hgrm, torque_one_way.hgrm and wake_lateness.hgrm into each pair's folder)",
        dir.display()
    )]
    MissingHistogram {
        /// The folder.
        dir: PathBuf,
        /// The file it lacks.
        file: String,
    },
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// An `.hgrm` file holds a row that is not `value percentile count [1/(1-p)]`.
    #[error("{}, line {line}: {reason}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong with it.
        reason: String,
    },
    /// DejaVu Sans could not be loaded.
    #[error(transparent)]
    Font(#[from] crate::font::FontError),
    /// Plotters could not draw or write the picture.
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The picture.
        path: PathBuf,
        /// Plotters' message.
        message: String,
    },
}

/// One row of an `.hgrm` percentile distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PercentilePoint {
    /// Fraction of samples at or below `value_us`, 0 to 1.
    pub percentile: f64,
    /// Latency, µs.
    pub value_us: f64,
}

/// A percentile distribution: the rows of one `.hgrm` file, rising percentile.
pub type Distribution = Vec<PercentilePoint>;

/// How a curve is stroked: distinguishes latencies when colour tells runs apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// Solid, 2 px.
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dashes.
    ShortDashed,
    /// Dots.
    Dotted,
    /// Solid, 1 px.
    Thin,
}

/// One curve of a percentile plot.
#[derive(Debug, Clone)]
pub struct PlotCurve {
    /// The distribution, in file order (rising percentile).
    pub points: Vec<PercentilePoint>,
    /// Palette index.
    pub colour: usize,
    /// Stroke.
    pub kind: LineKind,
}

/// One line of the legend.
#[derive(Debug, Clone)]
pub struct LegendEntry {
    /// Text.
    pub label: String,
    /// Palette index, or `None` for black (a line kind shared by several colours).
    pub colour: Option<usize>,
    /// Stroke of the sample line.
    pub kind: LineKind,
}

/// Ten colours that stay apart on white (matplotlib's tab10).
const PALETTE: [RGBColor; 10] = [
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
];

/// The x coordinate of percentile `p` (a fraction): 1/(1 − p), so 90 % sits at 10, 99 % at 100
/// and each further nine one decade on. `None` for p outside [0, 1) (100 % is infinitely far).
pub fn tail_factor(p: f64) -> Option<f64> {
    (0.0..1.0).contains(&p).then(|| 1.0 / (1.0 - p))
}

/// The label of the x tick at `x = 1/(1 − p)`: "0 %", "90 %", "99 %", … for x a power of ten
/// from 1 to 10⁹, else `None` (the light lines between decades carry no label).
pub fn percentile_tick_label(x: f64) -> Option<String> {
    if !(x.is_finite() && x >= 1.0) {
        return None;
    }
    let decades = x.log10().round();
    if (x / 10f64.powf(decades) - 1.0).abs() > 1e-6 || decades > 9.0 {
        return None;
    }
    let nines = decades as usize;
    Some(match nines {
        0 => "0 %".to_owned(),
        1 => "90 %".to_owned(),
        // 99.9…9 % with nines − 2 nines after the point.
        n => format!("{:.*} %", n - 2, 100.0 - 10f64.powi(2 - n as i32)),
    })
}

/// The points of a distribution in plot coordinates (1/(1 − p), µs), cut at percentile `top`:
/// every row below it, then the value at `top` itself (that of the first row at or above it,
/// often the maximum), so the curve ends at the axis's edge at the right height.
pub fn curve_points(points: &[PercentilePoint], top: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = points
        .iter()
        .take_while(|r| r.percentile < top)
        .filter_map(|r| Some((tail_factor(r.percentile)?, r.value_us)))
        .collect();
    if let (Some(edge), Some(r)) = (tail_factor(top), points.iter().find(|r| r.percentile >= top)) {
        out.push((edge, r.value_us));
    }
    out
}

/// A row of `.hgrm` text that is not `value_us percentile total_count [1/(1-p)]` ([`parse_hgrm`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {reason}")]
pub struct HgrmParseError {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong with the row, and what a row holds.
    pub reason: String,
}

/// Parses HdrHistogram's `.hgrm` text (as [`crate::histogram::LatencyHistogram::write_hgrm`]
/// writes it): the header line, then rows `value_us percentile total_count [1/(1-p)]`, then `#`
/// lines. Errors carry the 1-based line number.
pub fn parse_hgrm(text: &str) -> Result<Vec<PercentilePoint>, HgrmParseError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("Value") {
            continue;
        }
        let mut fields = line.split_whitespace();
        let refused = |reason: String| HgrmParseError { line: i + 1, reason };
        let mut number = |what: &str| -> Result<f64, HgrmParseError> {
            let field = fields
                .next()
                .ok_or_else(|| refused(format!("no {what} in {line:?} (rows are: value percentile total_count)")))?;
            field.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                refused(format!("{what} {field:?} is not a number (rows are: value percentile total_count)"))
            })
        };
        let value_us = number("value")?;
        let percentile = number("percentile")?;
        if !(0.0..=1.0).contains(&percentile) {
            return Err(refused(format!("percentile {percentile} is outside 0 to 1")));
        }
        if value_us < 0.0 {
            return Err(refused(format!("value {value_us} is negative (latencies are 0 or more)")));
        }
        out.push(PercentilePoint { percentile, value_us });
    }
    Ok(out)
}

/// Reads and parses one `.hgrm` file.
pub fn read_hgrm(path: &Path) -> Result<Vec<PercentilePoint>, LatencyPlotError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| LatencyPlotError::Read { path: path.to_path_buf(), source })?;
    parse_hgrm(&text).map_err(|HgrmParseError { line, reason }| LatencyPlotError::Parse {
        path: path.to_path_buf(),
        line,
        reason,
    })
}

/// The run's latency distributions from `dir`: `(name, rows)` for each of [`LATENCY_NAMES`], in
/// that order. A missing file is [`LatencyPlotError::MissingHistogram`].
pub fn read_run_latencies(dir: &Path) -> Result<Vec<(&'static str, Distribution)>, LatencyPlotError> {
    LATENCY_NAMES
        .iter()
        .map(|name| {
            let file = format!("{name}.hgrm");
            let path = dir.join(&file);
            if !path.is_file() {
                return Err(LatencyPlotError::MissingHistogram { dir: dir.to_path_buf(), file });
            }
            Ok((*name, read_hgrm(&path)?))
        })
        .collect()
}

/// The machine baseline's distributions in `dir`: `(cpu, rows)` for every `baseline_cpu<N>.hgrm`
/// by CPU number, then `baseline_unpinned.hgrm` (cpu `None`, the probe of an unpinned run); none
/// when the probe did not run.
pub fn read_baselines(dir: &Path) -> Result<Vec<(Option<usize>, Distribution)>, LatencyPlotError> {
    let entries =
        std::fs::read_dir(dir).map_err(|source| LatencyPlotError::Read { path: dir.to_path_buf(), source })?;
    let mut out = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let cpu = match name.to_str().and_then(|n| n.strip_prefix("baseline_")?.strip_suffix(".hgrm")) {
            Some("unpinned") => None,
            Some(n) => match n.strip_prefix("cpu").and_then(|n| n.parse::<usize>().ok()) {
                Some(cpu) => Some(cpu),
                None => continue,
            },
            None => continue,
        };
        out.push((cpu, read_hgrm(&entry.path())?));
    }
    // CPUs by number, the unpinned probe last.
    out.sort_by_key(|(cpu, _)| cpu.map_or((1, 0), |c| (0, c)));
    Ok(out)
}

/// The legend name of the machine baseline of `cpu`: "machine baseline cpu 1", or "machine
/// baseline any cpu" for an unpinned probe.
pub fn baseline_label(cpu: Option<usize>) -> String {
    cpu.map_or_else(|| "machine baseline any cpu".to_owned(), |c| format!("machine baseline cpu {c}"))
}

/// The legend name of a latency: `round_trip` → "round trip".
pub fn latency_label(name: &str) -> String {
    name.replace('_', " ")
}

/// `v` µs as a short label in three significant digits: "850 ns", "12 µs", "32.5 µs", "1.01 ms".
pub fn format_us(v: f64) -> String {
    let trim = |x: f64| {
        let decimals = if x >= 100.0 {
            0
        } else if x >= 10.0 {
            1
        } else {
            2
        };
        let s = format!("{x:.decimals$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
    };
    if v >= 1000.0 {
        format!("{} ms", trim(v / 1000.0))
    } else if v >= 1.0 {
        format!("{} µs", trim(v))
    } else {
        format!("{} ns", trim(v * 1000.0))
    }
}

/// The largest value of a distribution, µs.
fn max_value(points: &[PercentilePoint]) -> Option<f64> {
    points.iter().map(|r| r.value_us).reduce(f64::max)
}

/// Loads DejaVu Sans once per process (the font is kept for the process's life).
fn font() -> Result<(), LatencyPlotError> {
    Ok(crate::font::load_font()?)
}

/// Draws `dir/latency.png` from the run folder's histograms: round trip, compute, both one-way
/// hops, wake lateness and, when present, the machine baseline of each probed CPU (dashed).
/// Returns the picture's path.
pub fn write_latency_png(dir: &Path) -> Result<PathBuf, LatencyPlotError> {
    let latencies = read_run_latencies(dir)?;
    let baselines = read_baselines(dir)?;
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    let with_max = |label: String, points: &[PercentilePoint]| match max_value(points) {
        Some(m) => format!("{label} (max {})", format_us(m)),
        None => format!("{label} (no samples)"),
    };
    for (i, (name, points)) in latencies.into_iter().enumerate() {
        let kind = if name == "wake_lateness" { LineKind::Thin } else { LineKind::Solid };
        legend.push(LegendEntry { label: with_max(latency_label(name), &points), colour: Some(i), kind });
        curves.push(PlotCurve { points, colour: i, kind });
    }
    for (k, (cpu, points)) in baselines.into_iter().enumerate() {
        let colour = LATENCY_NAMES.len() + k;
        legend.push(LegendEntry {
            label: with_max(baseline_label(cpu), &points),
            colour: Some(colour),
            kind: LineKind::Dashed,
        });
        curves.push(PlotCurve { points, colour, kind: LineKind::Dashed });
    }
    let folder = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    let title =
        format!("Latency of {}{}", run_name(&folder), wait_of(dir).map_or(String::new(), |w| format!(" · wait {w}")));
    let path = dir.join(LATENCY_PNG);
    draw_percentile_plot(&path, &title, &curves, &legend)?;
    Ok(path)
}

/// A run's short name: `<launcher folder>/<pair>` for a pair folder, else the folder's name.
pub fn run_name(dir: &Path) -> String {
    let name = dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
    match dir.parent().and_then(Path::file_name) {
        Some(parent) if name.starts_with("pair") => format!("{}/{name}", parent.to_string_lossy()),
        _ => name,
    }
}

/// The wait strategy in the folder's `summary.json`, if it has one.
pub fn wait_of(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let summary: serde_json::Value = serde_json::from_str(&text).ok()?;
    summary.get("wait")?.as_str().map(str::to_owned)
}

/// Draws a percentile-distribution plot of `curves` into the PNG `path`, [`PICTURE_SIZE`], with
/// `legend` in a column of its own right of the chart.
pub fn draw_percentile_plot(
    path: &Path,
    title: &str,
    curves: &[PlotCurve],
    legend: &[LegendEntry],
) -> Result<(), LatencyPlotError> {
    font()?;
    let err = |e: &dyn std::fmt::Display| LatencyPlotError::Draw { path: path.to_path_buf(), message: e.to_string() };
    let lines: Vec<(Vec<(f64, f64)>, &PlotCurve)> =
        curves.iter().map(|c| (curve_points(&c.points, TOP_PERCENTILE), c)).collect();
    let (lo, hi) = y_range(lines.iter().flat_map(|(p, _)| p.iter().map(|(_, y)| *y)));
    let decades = (hi / lo).log10().round().max(1.0) as usize;

    let root = BitMapBackend::new(path, PICTURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(|e| err(&e))?;
    let font = ("sans-serif", LEGEND_FONT).into_text_style(&root);
    let text_width = legend.iter().filter_map(|e| root.estimate_text_size(&e.label, &font).ok()).map(|(w, _)| w).max();
    let legend_width = (text_width.unwrap_or(0) + 56).clamp(LEGEND_WIDTH.0, LEGEND_WIDTH.1);
    let (chart_area, legend_area) = root.split_horizontally(PICTURE_SIZE.0 - legend_width);
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(12)
        .x_label_area_size(46)
        .y_label_area_size(72)
        .build_cartesian_2d((1.0..tail_factor(TOP_PERCENTILE).unwrap_or(1e5)).log_scale(), (lo..hi).log_scale())
        .map_err(|e| err(&e))?;
    // Lines at 1 to 9 of each decade, labelled at 1, 2 and 5, while there is room; else only
    // the decades.
    let (mantissas, y_labels): (&[f64], usize) =
        if decades <= 3 { (&[1.0, 2.0, 5.0], 10 * decades) } else { (&[1.0], decades + 1) };
    chart
        .configure_mesh()
        .x_labels(6)
        .x_label_formatter(&|x| percentile_tick_label(*x).unwrap_or_default())
        .y_labels(y_labels)
        .y_label_formatter(&|y| {
            let m = y / 10f64.powf((y.log10() + 1e-9).floor());
            if mantissas.iter().any(|k| (m - k).abs() < 1e-6 * k) { format_us(*y) } else { String::new() }
        })
        .x_desc("percentile")
        .y_desc("latency")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .y_max_light_lines(0)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()
        .map_err(|e| err(&e))?;
    for (points, curve) in &lines {
        if points.is_empty() {
            continue;
        }
        let style = stroke(PALETTE[curve.colour % PALETTE.len()], curve.kind);
        match dash(curve.kind) {
            None => chart.draw_series(LineSeries::new(points.iter().copied(), style)).map(|_| ()),
            Some((size, gap)) => {
                chart.draw_series(DashedLineSeries::new(points.iter().copied(), size, gap, style)).map(|_| ())
            }
        }
        .map_err(|e| err(&e))?;
    }
    draw_legend(&legend_area, legend).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// Decade bounds around every value (µs), so the log axis starts and ends on labelled ticks.
fn y_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (min, max) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !min.is_finite() {
        return (1.0, 1000.0);
    }
    let lo = 10f64.powf(min.log10().floor());
    let hi = 10f64.powf((max * 1.05).log10().ceil()).max(lo * 10.0);
    // A hair beyond the decades: plotters places log ticks from rounded logarithms and would
    // otherwise drop the tick on an end.
    (lo * (1.0 - 1e-9), hi * (1.0 + 1e-9))
}

fn stroke(colour: RGBColor, kind: LineKind) -> ShapeStyle {
    let width = if kind == LineKind::Thin { 1 } else { 2 };
    ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: width }
}

/// Dash and gap lengths, px, of a dashed kind.
fn dash(kind: LineKind) -> Option<(u32, u32)> {
    match kind {
        LineKind::Solid | LineKind::Thin => None,
        LineKind::Dashed => Some((10, 5)),
        LineKind::ShortDashed => Some((4, 4)),
        LineKind::Dotted => Some((2, 4)),
    }
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    legend: &[LegendEntry],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, mut y) = (6, 24);
    for entry in legend {
        let colour = entry.colour.map_or(BLACK, |c| PALETTE[c % PALETTE.len()]);
        let style = stroke(colour, entry.kind);
        let line = vec![(x0, y), (x0 + 30, y)];
        match dash(entry.kind) {
            None => area.draw(&PathElement::new(line, style))?,
            Some((size, gap)) => area.draw(&DashedPathElement::new(line, size, gap, style))?,
        }
        let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
        area.draw(&Text::new(entry.label.clone(), (x0 + 38, y - 8), font))?;
        y += 24;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_puts_each_further_nine_one_decade_on() {
        let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-6 * b);
        assert!(close(tail_factor(0.0), 1.0));
        assert!(close(tail_factor(0.5), 2.0));
        assert!(close(tail_factor(0.9), 10.0));
        assert!(close(tail_factor(0.99), 100.0));
        assert!(close(tail_factor(0.999), 1000.0));
        assert!(close(tail_factor(TOP_PERCENTILE), 1e5));
    }

    #[test]
    fn a_percentile_of_100_or_outside_0_to_1_has_no_place_on_the_axis() {
        assert_eq!(tail_factor(1.0), None);
        assert_eq!(tail_factor(-0.1), None);
        assert_eq!(tail_factor(f64::NAN), None);
    }

    #[test]
    fn decade_ticks_read_as_percentiles_and_the_others_are_blank() {
        let labels: Vec<Option<String>> =
            [1.0, 10.0, 100.0, 1e3, 1e4, 1e5].iter().map(|x| percentile_tick_label(*x)).collect();
        let want = ["0 %", "90 %", "99 %", "99.9 %", "99.99 %", "99.999 %"];
        assert_eq!(labels, want.map(|s| Some(s.to_owned())));
        assert_eq!(percentile_tick_label(20.0), None);
        assert_eq!(percentile_tick_label(0.5), None);
        assert_eq!(percentile_tick_label(f64::INFINITY), None);
    }

    #[test]
    fn the_curve_ends_at_the_top_percentile_with_the_value_found_there() {
        let rows = [(0.0, 10.0), (0.5, 20.0), (0.99, 30.0), (0.999_99, 40.0), (1.0, 50.0)]
            .map(|(percentile, value_us)| PercentilePoint { percentile, value_us });
        let points = curve_points(&rows, 0.999);
        assert_eq!(points.len(), 4, "{points:?}");
        assert!((points[3].0 - 1000.0).abs() < 1e-6 && points[3].1 == 40.0, "{points:?}");
        // A short run whose last row below 100 % is under the top still reaches the edge at its max.
        let short = [(0.0, 10.0), (0.75, 12.0), (1.0, 90.0)]
            .map(|(percentile, value_us)| PercentilePoint { percentile, value_us });
        let points = curve_points(&short, TOP_PERCENTILE);
        assert_eq!(points.last().map(|p| p.1), Some(90.0));
        assert!(curve_points(&[], TOP_PERCENTILE).is_empty());
    }

    #[test]
    fn the_hgrm_the_histogram_writes_parses_back_to_its_rows() {
        let mut h = crate::histogram::LatencyHistogram::new();
        for v in 1..=1000u64 {
            h.record(v * 1000);
        }
        let mut text = Vec::new();
        h.write_hgrm(&mut text).unwrap();
        let rows = parse_hgrm(std::str::from_utf8(&text).unwrap()).unwrap();
        assert_eq!(rows.first().map(|r| r.percentile), Some(0.0));
        assert_eq!(rows.last().map(|r| r.percentile), Some(1.0));
        assert!((max_value(&rows).unwrap() - 1000.0).abs() < 1.0, "{rows:?}");
        assert!(rows.windows(2).all(|w| w[0].percentile <= w[1].percentile && w[0].value_us <= w[1].value_us));
    }

    #[test]
    fn a_garbled_hgrm_row_is_refused_with_its_line_number() {
        let text = "       Value     Percentile TotalCount 1/(1-Percentile)\n\n      18.367 0.000000000000          1           1.00\n      abc 0.5 3\n";
        let HgrmParseError { line, reason } = parse_hgrm(text).unwrap_err();
        assert_eq!(line, 4);
        assert!(reason.contains("\"abc\""), "{reason}");
        assert_eq!(parse_hgrm("1.0 1.5 3\n").unwrap_err().line, 1, "a percentile above 1 is refused");
    }

    #[test]
    fn latency_labels_carry_their_unit() {
        assert_eq!(format_us(0.85), "850 ns");
        assert_eq!(format_us(12.0), "12 µs");
        assert_eq!(format_us(1500.0), "1.5 ms");
        assert_eq!(format_us(1009.7), "1.01 ms", "three significant digits, not a rounded 1 ms");
        assert_eq!(format_us(369.7), "370 µs");
        assert_eq!(format_us(100.0), "100 µs");
    }

    #[test]
    fn every_baseline_histogram_is_found_in_cpu_order_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("latency-plot-baselines-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let hgrm = "       Value     Percentile TotalCount 1/(1-Percentile)\n\n       5.000 0.000000000000          1           1.00\n       5.000 1.000000000000          1\n";
        for name in ["baseline_cpu10", "baseline_unpinned", "baseline_cpu2", "baseline_cpux", "round_trip"] {
            std::fs::write(dir.join(format!("{name}.hgrm")), hgrm).unwrap();
        }
        std::fs::write(dir.join("baseline.json"), "{}").unwrap();
        let found: Vec<Option<usize>> = read_baselines(&dir).unwrap().into_iter().map(|(cpu, _)| cpu).collect();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(found, [Some(2), Some(10), None]);
        assert_eq!(baseline_label(Some(2)), "machine baseline cpu 2");
    }

    #[test]
    fn a_folder_without_histograms_is_named_in_the_error() {
        let dir = std::env::temp_dir().join(format!("latency-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = write_latency_png(&dir).unwrap_err();
        std::fs::remove_dir_all(&dir).ok();
        assert!(matches!(&e, LatencyPlotError::MissingHistogram { file, .. } if file == "round_trip.hgrm"), "{e}");
    }
}
