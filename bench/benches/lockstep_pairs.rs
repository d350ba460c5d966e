//! How many lockstep pairs' worth of work this machine does at once: 1, 2 and 4 pairs of S1 side
//! by side, pinned (`launch --lockstep --pairs N`) and unpinned (`--no-rt`, as sweep points run),
//! and a sweep's points per minute with `--jobs 1` and `--jobs 2`.
//!
//! A lockstep pair has one process at work at any instant, so N pairs on C cores can do at most
//! min(N, C) pairs' work at once; the report gives each configuration's throughput (simulated
//! seconds per wall second, summed over its pairs), its ratio to one pair alone measured in the
//! same round, and that ideal. Every run writes its CSV records (`--no-mcap`: the run.mcap
//! recorder is `mcap_write`'s subject). Each figure is the median of `LOCKSTEP_ROUNDS` rounds
//! (default 3), with the range. The loop time is the slowest pair's `loop_wall_s` (its
//! `summary.json`); the end-to-end time is wall clock from exec to exit.
//!
//! The sweep part runs the 5 × 5 S5 grid (`sweep scenarios/s5.toml --set … 5 … --set … 5`) into a
//! fresh folder, once with each `--jobs`, per round; `LOCKSTEP_SWEEP=0` skips it.
//!
//! Run: `cargo bench -p bench --bench lockstep_pairs` on an otherwise idle machine.

use bench::repeats::{median, range};
use bench::timed_command::timed;
use std::path::{Path, PathBuf};

/// S1's simulated duration, s.
const SIMULATED_S: f64 = 40.0;

/// The S5 grid of the README's sweep example, 5 × 5.
const SWEEP_SETS: [&str; 2] =
    ["controller.traditional_ppc.decay_rate_per_s=0.02:2:5:log", "controller.funnel_x.steady=0.01:0.5:5:log"];

/// One run of `pairs` lockstep pairs: end to end and the slowest loop, s, and pair 0's wait.
struct PairsRun {
    end_to_end_s: f64,
    loop_s: f64,
    wait: String,
}

fn summary_field(out: &Path, pair: usize, field: &str) -> serde_json::Value {
    let path = out.join(format!("pair{pair}/summary.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let summary: serde_json::Value = serde_json::from_str(&text).expect("summary.json is JSON");
    summary[field].clone()
}

fn run_pairs(launch: &Path, out: &Path, pairs: usize, pinned: bool) -> PairsRun {
    let _ = std::fs::remove_dir_all(out);
    let pairs_arg = pairs.to_string();
    let out_arg = out.to_str().expect("a UTF-8 path");
    let mut args =
        vec!["scenarios/s1.toml", "--lockstep", "--no-mcap", "--no-progress", "--pairs", &pairs_arg, "--out", out_arg];
    if !pinned {
        args.push("--no-rt");
    }
    let end_to_end_s = timed(launch, &args);
    let loop_s = (0..pairs)
        .map(|i| summary_field(out, i, "loop_wall_s").as_f64().expect("loop_wall_s is a number"))
        .fold(0.0, f64::max);
    let wait = summary_field(out, 0, "wait").as_str().unwrap_or("?").to_owned();
    PairsRun { end_to_end_s, loop_s, wait }
}

fn main() {
    let rounds: usize = std::env::var("LOCKSTEP_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(3);
    let with_sweep = std::env::var("LOCKSTEP_SWEEP").map_or(true, |v| v != "0");
    let launch = PathBuf::from(env!("CARGO_BIN_EXE_launch"));
    let sweep = launch.with_file_name("sweep");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let scratch = std::env::temp_dir().join(format!("lockstep_pairs-{}", std::process::id()));
    let configurations: Vec<(usize, bool)> = [1, 2, 4].iter().flat_map(|&n| [(n, true), (n, false)]).collect();
    let mut runs: Vec<Vec<PairsRun>> = configurations.iter().map(|_| Vec::new()).collect();
    let mut sweep_rates: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let sweep_ready = sweep.exists();
    for round in 0..rounds {
        eprintln!("round {} of {rounds}", round + 1);
        for (c, &(pairs, pinned)) in configurations.iter().enumerate() {
            runs[c].push(run_pairs(&launch, &scratch.join("pairs"), pairs, pinned));
        }
        if with_sweep && sweep_ready {
            for (j, jobs) in ["1", "2"].iter().enumerate() {
                let dir = scratch.join(format!("sweep-jobs{jobs}"));
                let _ = std::fs::remove_dir_all(&dir);
                let dir_arg = dir.to_str().expect("a UTF-8 path");
                let args = [
                    "scenarios/s5.toml",
                    "--set",
                    SWEEP_SETS[0],
                    "--set",
                    SWEEP_SETS[1],
                    "--jobs",
                    jobs,
                    "--out",
                    dir_arg,
                    "--no-progress",
                    "--plot",
                    "holds",
                ];
                let seconds = timed(&sweep, &args);
                sweep_rates[j].push(25.0 * 60.0 / seconds);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);

    println!("\nlockstep pairs of S1 (40 s simulated each) on {cores} CPU(s), CSV records written, {rounds} rounds");
    println!(
        "{:<26} {:>13} {:>19} {:>19} {:>9} {:>7}  wait of pair 0",
        "", "loop (slowest)", "end to end", "throughput", "vs 1 pair", "ideal"
    );
    let alone: Vec<Vec<f64>> = [true, false]
        .iter()
        .map(|&pinned| {
            let c = configurations.iter().position(|&k| k == (1, pinned)).expect("one pair is measured");
            runs[c].iter().map(|r| SIMULATED_S / r.end_to_end_s).collect()
        })
        .collect();
    for (c, &(pairs, pinned)) in configurations.iter().enumerate() {
        let loops: Vec<f64> = runs[c].iter().map(|r| r.loop_s).collect();
        let ends: Vec<f64> = runs[c].iter().map(|r| r.end_to_end_s).collect();
        // Simulated seconds per wall second, all pairs together, end to end.
        let throughput: Vec<f64> = ends.iter().map(|e| pairs as f64 * SIMULATED_S / e).collect();
        let reference = &alone[usize::from(!pinned)];
        let ratios: Vec<f64> = throughput.iter().zip(reference).map(|(t, a)| t / a).collect();
        let (e_lo, e_hi) = range(&ends);
        let (t_lo, t_hi) = range(&throughput);
        println!(
            "{:<26} {:>12.3} s {:>7.3} s ({:.2}–{:.2}) {:>6.0}× ({:.0}–{:.0}) {:>8.2}× {:>6}×  {}",
            format!("{pairs} pair(s), {}", if pinned { "pinned" } else { "unpinned" }),
            median(loops),
            median(ends.clone()),
            e_lo,
            e_hi,
            median(throughput.clone()),
            t_lo,
            t_hi,
            median(ratios),
            pairs.min(cores),
            runs[c][0].wait
        );
    }
    if with_sweep && sweep_ready {
        println!("\nsweep of the 5 × 5 S5 grid (25 lockstep points of 40 s), points per minute");
        for (j, rates) in sweep_rates.iter().enumerate() {
            let (lo, hi) = range(rates);
            println!("  --jobs {}: {:>6.1} ({lo:.1}–{hi:.1})", j + 1, median(rates.clone()));
        }
        println!("  --jobs 2 / --jobs 1: {:.2}", median(sweep_rates[1].clone()) / median(sweep_rates[0].clone()));
    } else if with_sweep {
        println!("\n(sweep part skipped: {} is not built; cargo build --release -p paper)", sweep.display());
    }
}
