//! The records' numbers formatted by `float_text` against std's formatter, the floor, in the same
//! run: the text the writer threads of the controller and the plant spend most of their time on.
//!
//! It runs `launch --lockstep --no-mcap` of S1 once, reads every number of its `controller.csv`
//! (std's `{}` form) and `telemetry.csv` (`{}` or `{:e}` as `plant::telemetry::in_plain_form`
//! chooses), and formats each file's numbers, comma-separated into one
//! buffer, with std and with `float_text`, in turns. The two texts must be byte-identical (the
//! benchmark stops otherwise); it prints ns per number at the median of the rounds and the ratio.
//!
//! Run: `cargo bench -p bench --bench record_numbers` (`RECORD_NUMBERS_ROUNDS`, default 7).

use bench::repeats::{median, range};
use bench::run_folder::Columns;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which text a file's numbers are written in.
#[derive(Clone, Copy)]
enum Form {
    /// `{}` everywhere (`controller.csv`).
    Plain,
    /// `{}` near 1, `{:e}` far from it (`telemetry.csv`).
    Telemetry,
}

fn with_std(values: &[f64], form: Form, out: &mut Vec<u8>) {
    for &v in values {
        let _ = match form {
            Form::Telemetry if !plant::telemetry::in_plain_form(v) => write!(out, "{v:e},"),
            _ => write!(out, "{v},"),
        };
    }
}

fn with_float_text(values: &[f64], form: Form, out: &mut Vec<u8>) {
    for &v in values {
        let _ = match form {
            Form::Telemetry if !plant::telemetry::in_plain_form(v) => float_text::write_exponent(out, v),
            _ => float_text::write_plain(out, v),
        };
        out.push(b',');
    }
}

/// Every number of `file`, row after row.
fn numbers_of(file: &Path) -> Vec<f64> {
    let columns = Columns::read(file).unwrap_or_else(|e| panic!("{e}"));
    let names = columns.names();
    let by_column: Vec<Vec<f64>> = names.iter().map(|n| columns.column(n).expect("a named column")).collect();
    (0..columns.len()).flat_map(|row| by_column.iter().map(move |c| c[row])).collect()
}

fn nanoseconds_per_number(values: &[f64], write: impl Fn(&[f64], &mut Vec<u8>), out: &mut Vec<u8>) -> f64 {
    out.clear();
    let start = Instant::now();
    write(values, out);
    start.elapsed().as_nanos() as f64 / values.len() as f64
}

fn measure(file: &str, values: &[f64], form: Form, rounds: usize) {
    let (mut std_text, mut ours_text) = (Vec::with_capacity(values.len() * 24), Vec::with_capacity(values.len() * 24));
    let (mut std_ns, mut ours_ns) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        std_ns.push(nanoseconds_per_number(values, |v, o| with_std(v, form, o), &mut std_text));
        ours_ns.push(nanoseconds_per_number(values, |v, o| with_float_text(v, form, o), &mut ours_text));
        assert!(std_text == ours_text, "{file}: float_text's text differs from std's");
    }
    let ((slo, shi), (olo, ohi)) = (range(&std_ns), range(&ours_ns));
    let (s, o) = (median(std_ns), median(ours_ns));
    println!(
        "{file}: {} numbers, {:.1} MB of text, byte-identical\n  std {s:.1} ns per number ({slo:.1}–{shi:.1}), float_text {o:.1} ns ({olo:.1}–{ohi:.1}): {:.2}× std's time",
        values.len(),
        std_text.len() as f64 / 1e6,
        o / s
    );
}

fn main() {
    let rounds: usize = std::env::var("RECORD_NUMBERS_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(7).max(1);
    let launch = PathBuf::from(env!("CARGO_BIN_EXE_launch"));
    let out = std::env::temp_dir().join(format!("record_numbers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let out_arg = out.to_str().expect("a UTF-8 path");
    bench::timed_command::timed(
        &launch,
        &["scenarios/s1.toml", "--lockstep", "--no-mcap", "--no-progress", "--out", out_arg],
    );
    let pair = out.join("pair0");
    measure("controller.csv", &numbers_of(&pair.join("controller.csv")), Form::Plain, rounds);
    measure("telemetry.csv", &numbers_of(&pair.join("telemetry.csv")), Form::Telemetry, rounds);
    let _ = std::fs::remove_dir_all(&out);
}
