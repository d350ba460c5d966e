//! What `run.mcap` costs a lockstep run of S1 end to end, and its size, against the exporter it
//! replaced, measured in the same run.
//!
//! Each round runs, back to back, with the launcher of this build:
//! 1. `launch --lockstep --no-mcap` (the floor: the loop, the CSV files and the summary);
//! 2. `launch --lockstep` (run.mcap recorded while the run goes on, through the Foxglove SDK);
//! 3. `launch --export-mcap` of round 1's folder (the same file, written after the run);
//!
//! and, when `MCAP_BASELINE_LAUNCH` names the `launch` binary of an earlier build (with its `plant`
//! and `controller` beside it), with that launcher:
//! 4. `launch --lockstep --no-mcap` and 5. `launch --lockstep` (its JSON exporter, after the run),
//!
//! so the two builds' costs are measured on the same machine in the same minutes. The end-to-end
//! times are wall clock from exec to exit, with `--no-progress`; the report gives the median and
//! the minimum of `MCAP_ROUNDS` rounds (default 5), the added time (2 − 1, 5 − 4), and the file
//! sizes.
//!
//! A second part measures what `--foxglove` costs the real-time loop: `MCAP_LIVE_S` seconds (default
//! 10; 0 skips it) of S1 in real time without it, with it and no viewer, and with it and a viewer
//! subscribed to `/tf` and `/plant/state` (`tests/python/foxglove_live_client.py`, run with the
//! Python of `target/python-venv`, which `cargo test` makes; skipped where it is missing), each
//! setting's round trip from its `summary.json`.
//!
//! Run: `cargo bench -p bench --bench mcap_write`; for the comparison, build the earlier commit
//! in a worktree (`git worktree add /tmp/old <commit> && cd /tmp/old && cargo build --release -p
//! bench --bin launch -p plant --bin plant -p controller --bin controller`) and run with
//! `MCAP_BASELINE_LAUNCH=/tmp/old/target/release/launch`.

use bench::repeats::{median, range};
use bench::timed_command::workspace_root;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One measured command: its wall time, s, and the size of the `run.mcap` it left, bytes.
struct Sample {
    seconds: f64,
    bytes: Option<u64>,
}

/// Runs `launch` with `args`; fails the benchmark if it fails.
fn timed(launch: &Path, args: &[&str], out: &Path) -> Sample {
    let seconds = bench::timed_command::timed(launch, args);
    let bytes = std::fs::metadata(out.join("pair0/run.mcap")).ok().map(|m| m.len());
    Sample { seconds, bytes }
}

/// `launch --lockstep` of S1 into a fresh `out`, with `extra` options.
fn lockstep(launch: &Path, out: &Path, extra: &[&str]) -> Sample {
    let _ = std::fs::remove_dir_all(out);
    let out_arg = out.to_str().expect("a UTF-8 path");
    let mut args = vec!["scenarios/s1.toml", "--lockstep", "--no-progress", "--out", out_arg];
    args.extend_from_slice(extra);
    timed(launch, &args, out)
}

/// Prints one line of the table; returns the median.
fn row(what: &str, samples: &[Sample]) -> f64 {
    let seconds: Vec<f64> = samples.iter().map(|s| s.seconds).collect();
    let size =
        samples.last().and_then(|s| s.bytes).map_or_else(|| "—".to_owned(), |b| format!("{:.1} MB", b as f64 / 1e6));
    let m = median(seconds.clone());
    println!("{what:<58} {m:>8.3} s {:>8.3} s {size:>10}", range(&seconds).0);
    m
}

/// Round trip p50, p99, p99.9 (ns) and deadline misses of a run folder's `summary.json`.
fn round_trip(run_dir: &Path) -> (u64, u64, u64, u64) {
    let text = std::fs::read_to_string(run_dir.join("summary.json")).expect("summary.json");
    let summary: serde_json::Value = serde_json::from_str(&text).expect("summary.json is JSON");
    let rtt = &summary["latency_ns"]["round_trip"];
    let n = |v: &serde_json::Value| v.as_u64().unwrap_or(0);
    (n(&rtt["p50"]), n(&rtt["p99"]), n(&rtt["p999"]), n(&summary["deadline_misses"]))
}

/// The real-time round trip without `--foxglove`, with it, and with it and a viewer.
fn live_cost(launch: &Path, scratch: &Path, seconds: f64) {
    let python = workspace_root().join("target/python-venv/bin/python");
    let duration = seconds.to_string();
    println!("\nreal-time S1, {seconds} s per setting: round trip from summary.json");
    println!("{:<44} {:>10} {:>10} {:>10} {:>8}", "", "p50", "p99", "p99.9", "misses");
    for setting in ["without --foxglove", "--foxglove, no viewer", "--foxglove, a viewer subscribed"] {
        let out = scratch.join(setting.replace([' ', ',', '-'], "_"));
        let _ = std::fs::remove_dir_all(&out);
        let port = std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map_or(0, |a| a.port());
        let address = format!("127.0.0.1:{port}");
        let out_arg = out.to_str().expect("a UTF-8 path");
        let mut args = vec!["scenarios/s1.toml", "--duration-s", &duration, "--no-progress", "--out", out_arg];
        if setting != "without --foxglove" {
            args.extend(["--foxglove", &address]);
        }
        let viewer = if setting.ends_with("subscribed") {
            if !python.exists() {
                println!("{setting:<44} skipped: no {} (cargo test makes it)", python.display());
                continue;
            }
            let client = workspace_root().join("tests/python/foxglove_live_client.py");
            Some(
                Command::new(&python)
                    .arg(client)
                    .arg(port.to_string())
                    .arg(out.join("pair0"))
                    .args(["20", "0.001"])
                    .stdout(Stdio::piped())
                    .stderr(Stdio::null())
                    .spawn()
                    .expect("start the viewer"),
            )
        } else {
            None
        };
        timed(launch, &args, &out);
        let decoded = viewer.map(|v| {
            let said = v.wait_with_output().map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned());
            said.unwrap_or_default()
        });
        let (p50, p99, p999, misses) = round_trip(&out.join("pair0"));
        println!("{setting:<44} {p50:>7} ns {p99:>7} ns {p999:>7} ns {misses:>8}");
        if let Some(decoded) = decoded {
            println!("  the viewer: {decoded}");
        }
    }
}

fn main() {
    let rounds: usize = std::env::var("MCAP_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(5);
    let launch = PathBuf::from(env!("CARGO_BIN_EXE_launch"));
    let baseline = std::env::var_os("MCAP_BASELINE_LAUNCH").map(PathBuf::from);
    let scratch = std::env::temp_dir().join(format!("mcap_write-{}", std::process::id()));
    let (mut floor, mut recorded, mut exported) = (Vec::new(), Vec::new(), Vec::new());
    let (mut old_floor, mut old_exported) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        eprintln!("round {} of {rounds}", round + 1);
        floor.push(lockstep(&launch, &scratch.join("floor"), &["--no-mcap"]));
        recorded.push(lockstep(&launch, &scratch.join("recorded"), &[]));
        let folder = scratch.join("floor/pair0");
        let folder_arg = folder.to_str().expect("a UTF-8 path");
        let mut export = timed(&launch, &["--export-mcap", folder_arg], &scratch.join("floor"));
        export.bytes = std::fs::metadata(folder.join("run.mcap")).ok().map(|m| m.len());
        exported.push(export);
        if let Some(old) = &baseline {
            old_floor.push(lockstep(old, &scratch.join("old-floor"), &["--no-mcap"]));
            old_exported.push(lockstep(old, &scratch.join("old-exported"), &[]));
        }
    }

    println!("\nrun.mcap of a lockstep S1 run (40 000 cycles), {rounds} rounds, wall clock from exec to exit");
    println!("{:<58} {:>10} {:>10} {:>10}", "", "median", "min", "run.mcap");
    let f = row("this build: launch --lockstep --no-mcap (floor)", &floor);
    let r = row("this build: launch --lockstep (recorded during the run)", &recorded);
    let e = row("this build: launch --export-mcap (the same file, after)", &exported);
    println!("added by run.mcap, recorded during the run: {:+.3} s (median); export after the run: {e:.3} s", r - f);
    if baseline.is_some() {
        let of = row("baseline: launch --lockstep --no-mcap", &old_floor);
        let oe = row("baseline: launch --lockstep (its exporter, after the run)", &old_exported);
        println!("added by the baseline's run.mcap: {:+.3} s (median)", oe - of);
        println!("this build's added time / the baseline's: {:.2}", (r - f) / (oe - of));
        if let (Some(new), Some(old)) =
            (recorded.last().and_then(|s| s.bytes), old_exported.last().and_then(|s| s.bytes))
        {
            println!(
                "run.mcap size, this build / the baseline's: {:.3} ({new} / {old} bytes)",
                new as f64 / old as f64
            );
        }
    } else {
        println!("(set MCAP_BASELINE_LAUNCH to an earlier build's launch to compare with its exporter)");
    }
    let live_s: f64 = std::env::var("MCAP_LIVE_S").ok().and_then(|v| v.parse().ok()).unwrap_or(10.0);
    if live_s > 0.0 {
        live_cost(&launch, &scratch, live_s);
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
