//! `compare`: draws several runs' latencies on one percentile-distribution plot (one colour per
//! run) and prints a table of their round trips, deadline misses and placement, e.g. the default
//! wait strategy against `busy-poll` and `event`.
//!
//! Exit status: 0 when the picture is written, 2 when an argument is not what is allowed (a
//! folder that is not a run folder, more or fewer labels than runs), 1 when the picture cannot
//! be drawn or written.

use bench::histogram::format_ns;
use bench::latency_plot::{
    LegendEntry, LineKind, PercentilePoint, PlotCurve, draw_percentile_plot, latency_label, read_run_latencies,
    run_name,
};
use bench::summary::LATENCY_NAMES;
use clap::Parser;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Runs one picture can tell apart: one colour each.
const MAX_RUNS: usize = 10;

/// Command-line options.
#[derive(Parser, Debug)]
#[command(
    name = "compare",
    version,
    about = "Draw several runs' latencies on one percentile-distribution plot and tabulate them"
)]
struct Cli {
    /// Run folders: a pair's folder (runs/<run>/pair0) or a launcher's --out folder (its pair0 is
    /// used).
    #[arg(required = true, value_name = "RUN_DIR")]
    runs: Vec<PathBuf>,
    /// The picture to write (PNG).
    #[arg(long, default_value = "compare.png")]
    out: PathBuf,
    /// Legend name of a run, once per RUN_DIR in the same order (default: the folder's name and
    /// the run's wait strategy).
    #[arg(long = "label", value_name = "NAME")]
    labels: Vec<String>,
    /// Draw every latency of each run (one line style per latency), not only the round trip.
    #[arg(long)]
    all: bool,
}

/// What went wrong, and with which exit status.
enum Failure {
    /// Bad input: exit 2.
    Usage(String),
    /// The picture could not be made: exit 1.
    Draw(String),
}

/// One run to compare.
struct Run {
    /// Legend name.
    label: String,
    /// Table name: the label given, else the folder's name (the wait has a column of its own).
    name: String,
    /// Its `summary.json`.
    summary: Value,
    /// Its latency distributions, in [`LATENCY_NAMES`] order.
    latencies: Vec<(&'static str, Vec<PercentilePoint>)>,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(e)) => {
            eprintln!("compare: error: {e}");
            ExitCode::from(2)
        }
        Err(Failure::Draw(e)) => {
            eprintln!("compare: error: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    if cli.runs.len() > MAX_RUNS {
        return Err(Failure::Usage(format!(
            "{} run folders given; at most {MAX_RUNS} fit one picture (one colour each)",
            cli.runs.len()
        )));
    }
    if !cli.labels.is_empty() && cli.labels.len() != cli.runs.len() {
        return Err(Failure::Usage(format!(
            "{} --label given for {} run folders: give one per RUN_DIR, in the same order, or none",
            cli.labels.len(),
            cli.runs.len()
        )));
    }
    if !cli.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(Failure::Usage(format!("--out {}: the picture is a PNG; name a .png file", cli.out.display())));
    }
    let mut runs = Vec::new();
    for (i, given) in cli.runs.iter().enumerate() {
        let (dir, note) = resolve(given).map_err(Failure::Usage)?;
        if let Some(note) = note {
            eprintln!("compare: {note}");
        }
        let summary = read_summary(&dir).map_err(Failure::Usage)?;
        let latencies = read_run_latencies(&dir).map_err(|e| Failure::Usage(e.to_string()))?;
        let folder = run_name(&given.canonicalize().unwrap_or_else(|_| given.clone()));
        let (name, label) = match (cli.labels.get(i), summary.get("wait").and_then(Value::as_str)) {
            (Some(label), _) => (label.clone(), label.clone()),
            (None, Some(wait)) => (folder.clone(), format!("{folder} · {wait}")),
            (None, None) => (folder.clone(), folder),
        };
        runs.push(Run { label, name, summary, latencies });
    }

    let (curves, legend) = picture(&runs, cli.all);
    let what = if cli.all { "Latencies" } else { "Round trip" };
    let title = format!("{what} of {} runs", runs.len());
    draw_percentile_plot(&cli.out, &title, &curves, &legend).map_err(|e| Failure::Draw(e.to_string()))?;
    print!("{}", table(&runs));
    println!("picture: {}", cli.out.display());
    Ok(())
}

/// The pair folder to read for `given`: itself when it holds `summary.json`, its `pair0` when it
/// is a launcher's output folder (with a note saying so).
fn resolve(given: &Path) -> Result<(PathBuf, Option<String>), String> {
    if given.join("summary.json").is_file() {
        return Ok((given.to_path_buf(), None));
    }
    let pair0 = given.join("pair0");
    if pair0.join("summary.json").is_file() {
        let pairs = (0..).take_while(|i| given.join(format!("pair{i}")).is_dir()).count();
        let of = if pairs > 1 { format!(" (it holds {pairs} pairs; give pair<i> for another)") } else { String::new() };
        return Ok((pair0, Some(format!("{} is a launcher folder: using its pair0{of}", given.display()))));
    }
    if !given.exists() {
        return Err(format!("{}: no such folder", given.display()));
    }
    Err(format!(
        "{} is not a run folder: it holds neither summary.json nor pair0/summary.json; give a pair's folder (runs/<run>/pair0) or the folder given to launch --out",
        given.display()
    ))
}

fn read_summary(dir: &Path) -> Result<Value, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let summary: Value =
        serde_json::from_str(&text).map_err(|e| format!("{} is not a run summary (not JSON: {e})", path.display()))?;
    if !summary.get("latency_ns").is_some_and(Value::is_object) {
        return Err(format!("{} is not a run summary: it has no latency_ns", path.display()));
    }
    Ok(summary)
}

/// The curves and legend: one colour per run; with `all`, one line style per latency and a
/// legend of runs (colours) and of latencies (styles, in black).
fn picture(runs: &[Run], all: bool) -> (Vec<PlotCurve>, Vec<LegendEntry>) {
    const KINDS: [LineKind; 5] =
        [LineKind::Solid, LineKind::Dashed, LineKind::ShortDashed, LineKind::Dotted, LineKind::Thin];
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    for (colour, run) in runs.iter().enumerate() {
        for (k, (name, points)) in run.latencies.iter().enumerate() {
            if all || *name == "round_trip" {
                curves.push(PlotCurve { points: points.clone(), colour, kind: KINDS[k % KINDS.len()] });
            }
        }
        legend.push(LegendEntry { label: run.label.clone(), colour: Some(colour), kind: LineKind::Solid });
    }
    if all {
        for (k, name) in LATENCY_NAMES.iter().enumerate() {
            legend.push(LegendEntry { label: latency_label(name), colour: None, kind: KINDS[k % KINDS.len()] });
        }
    }
    (curves, legend)
}

/// The table: one row per run, columns padded to their widest cell.
fn table(runs: &[Run]) -> String {
    let header = ["run", "wait", "rt p50", "rt p99", "rt p99.9", "rt max", "misses", "misses by cause", "placement"];
    let rows: Vec<Vec<String>> = runs.iter().map(row).collect();
    let widths: Vec<usize> = (0..header.len())
        .map(|c| rows.iter().map(|r| r[c].chars().count()).chain([header[c].chars().count()]).max().unwrap_or(0))
        .collect();
    let line = |cells: Vec<&str>| {
        let padded: Vec<String> = cells
            .iter()
            .zip(&widths)
            .enumerate()
            // Numbers right-aligned, text left-aligned; the last column is not padded.
            .map(|(c, (cell, w))| match c {
                2..=6 => format!("{cell:>w$}"),
                c if c + 1 == header.len() => (*cell).to_owned(),
                _ => format!("{cell:<w$}"),
            })
            .collect();
        format!("{}\n", padded.join("  "))
    };
    let mut out = line(header.to_vec());
    for r in &rows {
        out.push_str(&line(r.iter().map(String::as_str).collect()));
    }
    out
}

fn row(run: &Run) -> Vec<String> {
    let s = &run.summary;
    let text = |key: &str| s.get(key).and_then(Value::as_str).unwrap_or("–").to_owned();
    let rt = s.get("latency_ns").and_then(|l| l.get("round_trip"));
    let ns = |key: &str| rt.and_then(|r| r.get(key)).and_then(Value::as_u64).map_or("–".to_owned(), format_ns);
    vec![
        run.name.clone(),
        text("wait"),
        ns("p50"),
        ns("p99"),
        ns("p999"),
        ns("max"),
        s.get("deadline_misses").and_then(Value::as_u64).map_or("–".to_owned(), |m| m.to_string()),
        miss_causes(s.get("miss_causes")),
        format!("plant: {}; controller: {}", text("plant_realtime"), text("controller_realtime")),
    ]
}

/// `summary.json`'s `miss_causes` (its `counts`, cause → count, or such a map itself) as
/// "18 controller not running, 2 lost", most frequent first; "none" when every count is 0, "–"
/// when the run's summary has no such field (written before misses were attributed).
fn miss_causes(causes: Option<&Value>) -> String {
    let counts = causes.map(|c| c.get("counts").unwrap_or(c));
    let Some(map) = counts.and_then(Value::as_object) else { return "–".to_owned() };
    let mut counts: Vec<(u64, String)> = map
        .iter()
        .filter_map(|(cause, n)| Some((n.as_u64()?, cause.replace('_', " "))))
        .filter(|(n, _)| *n > 0)
        .collect();
    counts.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
    if counts.is_empty() {
        return "none".to_owned();
    }
    counts.iter().map(|(n, cause)| format!("{n} {cause}")).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misses_by_cause_read_most_frequent_first_and_say_when_unknown() {
        let causes: Value = serde_json::json!({"lost": 2, "controller_not_running": 18, "compute": 0});
        assert_eq!(miss_causes(Some(&causes)), "18 controller not running, 2 lost");
        assert_eq!(miss_causes(Some(&serde_json::json!({"lost": 0}))), "none");
        assert_eq!(miss_causes(None), "–", "a summary written before miss attribution");
        let as_launch_writes = serde_json::json!({"counts": {"lost": 98, "skipped": 6}, "max_compute_ns": 28293});
        assert_eq!(miss_causes(Some(&as_launch_writes)), "98 lost, 6 skipped");
    }

    #[test]
    fn a_folder_that_is_not_a_run_folder_is_refused_with_what_to_give() {
        let dir = std::env::temp_dir().join(format!("compare-not-a-run-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = resolve(&dir).unwrap_err();
        std::fs::remove_dir_all(&dir).ok();
        assert!(e.contains("is not a run folder") && e.contains("pair0"), "{e}");
    }

    #[test]
    fn the_table_keeps_its_columns_aligned_for_runs_with_and_without_miss_causes() {
        let summary = |wait: &str, causes: Option<Value>| {
            let mut s = serde_json::json!({
                "wait": wait, "deadline_misses": 3, "plant_realtime": "p", "controller_realtime": "c",
                "latency_ns": {"round_trip": {"count": 9, "p50": 30000, "p99": 70000, "p999": 400000, "max": 500000}}
            });
            if let Some(c) = causes {
                s["miss_causes"] = c;
            }
            s
        };
        let runs = [
            Run { label: "a".into(), name: "a".into(), summary: summary("event", None), latencies: Vec::new() },
            Run {
                label: "longer label".into(),
                name: "longer label".into(),
                summary: summary("busy-poll", Some(serde_json::json!({"lost": 3}))),
                latencies: Vec::new(),
            },
        ];
        let text = table(&runs);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        // Columns are padded by characters ("–" and "µ" are wider in bytes).
        let at = |l: &str, s: &str| l[..l.find(s).unwrap_or_else(|| panic!("{s:?} not in {l:?}"))].chars().count();
        assert_eq!(at(lines[1], "plant:"), at(lines[2], "plant:"), "{text}");
        assert!(lines[1].contains("30.0 µs") && lines[2].contains("3 lost"), "{text}");
    }
}
