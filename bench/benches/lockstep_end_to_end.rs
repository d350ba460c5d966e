//! A lockstep S1 run from exec to exit: the loop, the whole run with every record, and where the
//! rest of the time goes, in one run of the benchmark.
//!
//! Each round runs `launch --lockstep` of S1 (40 s simulated: every CSV record, the summary and
//! `run.mcap`) and then the same with `--no-mcap`, each into a fresh folder, with `--no-progress`.
//! It times each from exec to exit, reads the loop's wall time (`loop_wall_s`) from the summary,
//! and keeps the launcher's own `wall:` line, which splits the run into its phases on the
//! launcher's clock (start, the pair's processes, the summary, `run.mcap`). The loop is the floor
//! the end-to-end time is compared with: what the run costs beyond the computation itself.
//!
//! Run: `cargo bench -p bench --bench lockstep_end_to_end` (`LOCKSTEP_E2E_ROUNDS`, default 3).

use bench::repeats::{median, range};
use bench::timed_command::timed_with_output;
use std::path::{Path, PathBuf};

/// Simulated seconds of S1.
const SIMULATED_S: f64 = 40.0;
/// The goal: end to end at least this many times real time.
const GOAL_TIMES_REAL_TIME: f64 = 100.0;

/// One timed run.
struct Run {
    end_to_end_s: f64,
    loop_s: f64,
    wall_line: String,
}

fn run(launch: &Path, out: &Path, extra: &[&str]) -> Run {
    let _ = std::fs::remove_dir_all(out);
    let out_arg = out.to_str().expect("a UTF-8 path");
    let mut args = vec!["scenarios/s1.toml", "--lockstep", "--no-progress", "--out", out_arg];
    args.extend_from_slice(extra);
    let (end_to_end_s, stdout) = timed_with_output(launch, &args);
    let summary = out.join("pair0/summary.json");
    let text = std::fs::read_to_string(&summary).unwrap_or_else(|e| panic!("{}: {e}", summary.display()));
    let value: serde_json::Value = serde_json::from_str(&text).expect("summary.json is JSON");
    let loop_s = value["loop_wall_s"].as_f64().expect("loop_wall_s is a number");
    let wall_line = stdout.lines().find(|l| l.trim_start().starts_with("wall:")).unwrap_or("(no wall: line)");
    Run { end_to_end_s, loop_s, wall_line: wall_line.trim().to_owned() }
}

fn report(what: &str, runs: &[Run]) {
    println!("\n{what}");
    for (i, r) in runs.iter().enumerate() {
        println!(
            "  run {}: end to end {:.3} s ({:.0}× real time), loop {:.3} s ({:.0}×); {}",
            i + 1,
            r.end_to_end_s,
            SIMULATED_S / r.end_to_end_s,
            r.loop_s,
            SIMULATED_S / r.loop_s,
            r.wall_line
        );
    }
    let e2e: Vec<f64> = runs.iter().map(|r| r.end_to_end_s).collect();
    let loops: Vec<f64> = runs.iter().map(|r| r.loop_s).collect();
    let ((elo, ehi), (llo, lhi)) = (range(&e2e), range(&loops));
    let (e, l) = (median(e2e), median(loops));
    println!(
        "  median: end to end {e:.3} s ({elo:.3}–{ehi:.3}), loop {l:.3} s ({llo:.3}–{lhi:.3}); end to end / loop {:.2}",
        e / l
    );
    println!(
        "  goal: end to end >= {GOAL_TIMES_REAL_TIME:.0}× real time ({:.2} s) -> {} ({:.0}× in the median run)",
        SIMULATED_S / GOAL_TIMES_REAL_TIME,
        if SIMULATED_S / e >= GOAL_TIMES_REAL_TIME { "met" } else { "NOT met" },
        SIMULATED_S / e
    );
}

fn main() {
    let rounds: usize = std::env::var("LOCKSTEP_E2E_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(3).max(1);
    let launch = PathBuf::from(env!("CARGO_BIN_EXE_launch"));
    let scratch = std::env::temp_dir().join(format!("lockstep_end_to_end-{}", std::process::id()));
    let (mut all, mut no_mcap) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        eprintln!("round {} of {rounds}", round + 1);
        all.push(run(&launch, &scratch.join("all"), &[]));
        no_mcap.push(run(&launch, &scratch.join("no-mcap"), &["--no-mcap"]));
    }
    println!("lockstep S1 ({SIMULATED_S} s simulated), {rounds} rounds, wall clock from exec to exit");
    report("every record written (CSV files, summary, histograms, run.mcap)", &all);
    report("the same without run.mcap (--no-mcap)", &no_mcap);
    let _ = std::fs::remove_dir_all(&scratch);
}
