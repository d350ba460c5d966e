//! Section 8: the launcher's machine baseline checked against the tool people trust. Debian's
//! `cyclictest` (package `rt-tests`) and the probe `launch` runs before every real-time pair
//! ([`pair_runtime::realtime::baseline::probe`]) measure the same thing, one after the other in
//! this run: the wake-up lateness of an absolute 1 ms `clock_nanosleep` on the pair's CPUs (0 and
//! 1), SCHED_FIFO 80 where permitted, for the same length. `cyclictest` runs twice: as people run
//! it (`-m -S -p 80 -i 1000`, with `-S` spelt `-a CPUS -t N -d 0` so it takes the pair's CPUs
//! only), which also holds `/dev/cpu_dma_latency` at 0 to keep the CPUs out of deep idle states,
//! and with `--default-system`, which does not, as the probe does not. `-v -N -q` makes it print
//! every sample in ns, so both sides' percentiles come from the raw samples, by the same rule.

use bench::histogram::format_ns;
use pair_runtime::realtime::baseline::{Baseline, probe, probe_request, quantile};
use std::process::Command;
use std::time::Duration;

/// The loops' SCHED_FIFO priority (the processes' default `--priority`).
const PRIORITY: u8 = pair_runtime::process::options::RealtimeArgs::DEFAULT_PRIORITY;

/// One measurement of one CPU: its label and sorted samples, ns.
struct Measured {
    source: &'static str,
    cpu: usize,
    sorted_ns: Vec<u64>,
}

/// Runs the section: probe, then `cyclictest` twice, `seconds` each, and prints them side by side.
pub fn section(seconds: u64) {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut pair_cpus = vec![0];
    if cpus > 1 {
        pair_cpus.push(1);
    }
    let list = pair_cpus.iter().map(ToString::to_string).collect::<Vec<_>>().join(",");
    let date = Command::new("date").args(["-u", "+%Y-%m-%d %H:%M UTC"]).output();
    println!(
        "\n8. machine baseline: the launcher's probe against cyclictest, cpu {list}, 1 ms absolute wakes, {seconds} s each ({})",
        date.map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned()).unwrap_or_default()
    );

    let requests: Vec<_> = pair_cpus.iter().map(|&cpu| probe_request(true, true, cpu, PRIORITY)).collect();
    let probed = match probe(&requests, Duration::from_secs(seconds)) {
        Ok(b) => b,
        Err(e) => {
            println!("   the probe did not run: {e}");
            return;
        }
    };
    if let Some(warning) = probed.warning() {
        println!("   probe: {warning}");
    }
    let fifo = probed.threads.iter().all(|t| matches!(t.outcome.fifo, Some(Ok(_))));
    let policy = probed.threads.first().map(|t| t.policy()).unwrap_or_default();
    let mut rows = probe_rows(&probed);

    let cyclictest = match ensure_cyclictest() {
        Ok(version) => Some(version),
        Err(why) => {
            println!("   cyclictest: {why}; only the probe is shown");
            None
        }
    };
    if let Some(version) = &cyclictest {
        for (source, extra) in [("cyclictest", None), ("cyclictest --default-system", Some("--default-system"))] {
            match run_cyclictest(&pair_cpus, seconds, fifo, extra) {
                Ok(samples) => {
                    rows.extend(samples.into_iter().map(|(cpu, sorted_ns)| Measured { source, cpu, sorted_ns }))
                }
                Err(e) => println!("   {source} failed: {e}"),
            }
        }
        println!("   ({version}; scheduling {policy}; probe first, then cyclictest, then cyclictest --default-system)");
    }

    println!(
        "   {:<4} {:<28} {:>7} {:>10} {:>10} {:>10} {:>10}",
        "cpu", "source", "count", "p50", "p99", "p99.9", "max"
    );
    for cpu in &pair_cpus {
        for row in rows.iter().filter(|r| r.cpu == *cpu) {
            let q = |p| quantile(&row.sorted_ns, p).map_or_else(|| "–".to_owned(), format_ns);
            println!(
                "   {:<4} {:<28} {:>7} {:>10} {:>10} {:>10} {:>10}",
                cpu,
                row.source,
                row.sorted_ns.len(),
                q(0.5),
                q(0.99),
                q(0.999),
                q(1.0)
            );
        }
        let of = |source: &str| rows.iter().find(|r| r.cpu == *cpu && r.source == source);
        if let (Some(p), Some(c)) = (of("probe"), of("cyclictest")) {
            let ratio = |q: f64| {
                let (a, b) = (quantile(&p.sorted_ns, q).unwrap_or(0), quantile(&c.sorted_ns, q).unwrap_or(0));
                if b == 0 { "–".to_owned() } else { format!("{:.2}", a as f64 / b as f64) }
            };
            println!(
                "   {:<4} {:<28} {:>7} {:>10} {:>10} {:>10} {:>10}",
                cpu,
                "ratio probe / cyclictest",
                "",
                ratio(0.5),
                ratio(0.99),
                ratio(0.999),
                ratio(1.0)
            );
        }
    }
    println!(
        "   where they differ: cyclictest locks its memory (-m) and, unless --default-system, holds /dev/cpu_dma_latency at 0 for its run (no deep C-states: faster wakes from idle); the probe runs in the launcher's process without either, as the launcher does before a pair. Both sleep to absolute CLOCK_MONOTONIC deadlines and skip deadlines passed during a stall, so their maxima are the same kind of number; the tails (p99.9, max) are single events and differ from run to run more than the medians do."
    );
}

/// The probe's rows, one per CPU.
fn probe_rows(b: &Baseline) -> Vec<Measured> {
    b.threads
        .iter()
        .map(|t| Measured { source: "probe", cpu: t.cpu.unwrap_or(0), sorted_ns: t.lateness_ns.clone() })
        .collect()
}

/// `cyclictest`'s version line, installing `rt-tests` first when it is missing and this runs as
/// root; otherwise why it cannot run.
fn ensure_cyclictest() -> Result<String, String> {
    let version = || {
        // `cyclictest --help` prints "cyclictest V 2.40" first (and exits non-zero).
        Command::new("cyclictest").arg("--help").output().ok().and_then(|o| {
            let text = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
            text.lines().next().map(|l| l.trim().to_owned())
        })
    };
    if let Some(v) = version() {
        return Ok(v);
    }
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("not installed; install Debian's rt-tests (`sudo apt-get install rt-tests`) and run again".into());
    }
    println!("   cyclictest is missing: installing rt-tests (apt-get install -y -q rt-tests)");
    let install =
        || Command::new("apt-get").args(["install", "-y", "-q", "rt-tests"]).status().is_ok_and(|s| s.success());
    if !install() {
        let _ = Command::new("apt-get").args(["update", "-q"]).status();
        if !install() {
            return Err("`apt-get install -y rt-tests` failed (see above)".into());
        }
    }
    version().ok_or_else(|| "rt-tests was installed but cyclictest does not run".into())
}

/// Runs `cyclictest -m -p 80 -i 1000 -a CPUS -t N -d 0 -D S -N -v -q` (plus `extra`) and returns
/// each CPU's sorted samples, ns. Without SCHED_FIFO (`fifo` false) it runs at `-p 0`
/// (SCHED_OTHER), as the probe then did.
fn run_cyclictest(
    cpus: &[usize],
    seconds: u64,
    fifo: bool,
    extra: Option<&str>,
) -> Result<Vec<(usize, Vec<u64>)>, String> {
    let list = cpus.iter().map(ToString::to_string).collect::<Vec<_>>().join(",");
    let priority_text = PRIORITY.to_string();
    let mut cmd = Command::new("cyclictest");
    cmd.args(["-m", "-p", if fifo { &priority_text } else { "0" }, "-i", "1000", "-a", &list]).args([
        "-t",
        &cpus.len().to_string(),
        "-d",
        "0",
        "-D",
        &format!("{seconds}s"),
        "-N",
        "-v",
        "-q",
    ]);
    if let Some(extra) = extra {
        cmd.arg(extra);
    }
    let output = cmd.output().map_err(|e| format!("cannot run cyclictest: {e}"))?;
    if !output.status.success() {
        return Err(format!("exit {}: {}", output.status, String::from_utf8_lossy(&output.stderr).trim()));
    }
    let text = String::from_utf8_lossy(&output.stdout);
    parse_verbose(&text, cpus).ok_or_else(|| "its output held no samples".to_owned())
}

/// Each thread's samples from `cyclictest -v -N` output (`thread: cycle: latency_ns` lines),
/// thread `i` on `cpus[i]` (round-robin over `-a`, confirmed by its "Thread i using cpu N."
/// lines where printed), sorted.
fn parse_verbose(text: &str, cpus: &[usize]) -> Option<Vec<(usize, Vec<u64>)>> {
    let mut cpu_of: Vec<usize> = cpus.to_vec();
    let mut samples: Vec<Vec<u64>> = vec![Vec::new(); cpus.len()];
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("Thread ")
            && let Some((thread, cpu)) = rest.trim_end_matches('.').split_once(" using cpu ")
            && let (Ok(thread), Ok(cpu)) = (thread.trim().parse::<usize>(), cpu.trim().parse::<usize>())
            && thread < cpu_of.len()
        {
            cpu_of[thread] = cpu;
            continue;
        }
        let fields: Vec<&str> = line.split(':').map(str::trim).collect();
        if let [thread, _cycle, latency] = fields[..]
            && let (Ok(thread), Ok(latency)) = (thread.parse::<usize>(), latency.parse::<u64>())
            && thread < samples.len()
        {
            samples[thread].push(latency);
        }
    }
    if samples.iter().all(Vec::is_empty) {
        return None;
    }
    Some(
        samples
            .into_iter()
            .zip(cpu_of)
            .map(|(mut s, cpu)| {
                s.sort_unstable();
                (cpu, s)
            })
            .collect(),
    )
}
