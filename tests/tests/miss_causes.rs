//! Every deadline miss explained: faults injected into a real-time pair are found under the
//! cause they are, in `summary.json`'s `miss_causes` (which sums to `deadline_misses`) and in
//! `misses.csv` (one row per missed cycle of `timing.csv`).
//!
//! The faults: the controller stopped (SIGSTOP) for 5 ms at a time, a law too slow for its
//! deadline (1000 TD sub-steps in a debug build), the plant stopped for 5 ms at a time, and a
//! killed controller. The runs share the machine's two cores, so they run one at a time; nothing
//! asserts on time beyond what the faults themselves impose.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::Mutex;
use std::time::Duration;
use tests::{binary, child_named, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Starts the launcher on `scenario` in real time for `seconds`, writing to `out`.
fn start(scenario: &Path, seconds: &str, out: &Path) -> Child {
    binary("plant", "plant");
    binary("controller", "controller");
    Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(scenario)
        .args(["--duration-s", seconds, "--no-mcap", "--no-progress", "--out"])
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the launcher")
}

/// `CLOCK_MONOTONIC` now, ns: the clock of `timing.csv`'s `wake_ns`.
fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes into the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Stops `pid` for `each`, `times` times, `every` apart; returns each stop's start and end
/// (`CLOCK_MONOTONIC`, ns).
fn stop_repeatedly(pid: libc::pid_t, times: u32, each: Duration, every: Duration) -> Vec<(u64, u64)> {
    let mut stops = Vec::new();
    for _ in 0..times {
        std::thread::sleep(every);
        let start = monotonic_ns();
        // SAFETY: kill on the pid of a process this test started (through the launcher).
        unsafe { libc::kill(pid, libc::SIGSTOP) };
        std::thread::sleep(each);
        // SAFETY: as above.
        unsafe { libc::kill(pid, libc::SIGCONT) };
        stops.push((start, monotonic_ns()));
    }
    stops
}

fn context(output: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// The run's miss causes from `summary.json`, checked against its deadline misses and against
/// `misses.csv` and `timing.csv`: one cause per missed cycle, and only those.
fn checked_causes(dir: &Path, output: &Output) -> BTreeMap<String, u64> {
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
        .unwrap_or_else(|e| panic!("summary.json: {e}\n{}", context(output)));
    let misses = summary["deadline_misses"].as_u64().unwrap();
    let counts: BTreeMap<String, u64> = serde_json::from_value(summary["miss_causes"]["counts"].clone()).unwrap();
    assert_eq!(
        counts.values().sum::<u64>(),
        misses,
        "miss_causes {counts:?} sums to deadline_misses\n{}",
        context(output)
    );
    let missed_rows = missed_cycles(dir);
    let misses_csv = std::fs::read_to_string(dir.join("misses.csv")).unwrap();
    let explained: Vec<u64> =
        misses_csv.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(explained, missed_rows, "misses.csv has a row for every missed cycle of timing.csv, and only those");
    assert!(misses_csv.lines().skip(1).all(|l| !l.split(',').nth(1).unwrap().is_empty()), "every row has a cause");
    if misses > 0 {
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(stdout.contains(&format!("deadline misses {misses}: ")), "the table explains the misses\n{stdout}");
    }
    counts
}

/// The cycles of `timing.csv` that missed (not the start-up).
fn missed_cycles(dir: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(dir.join("timing.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|c| *c == n).unwrap();
    let (cycle, missed, startup) = (col("cycle"), col("missed"), col("startup"));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| r[missed] == "1" && r[startup] == "0")
        .map(|r| r[cycle].parse().unwrap())
        .collect()
}

fn count(counts: &BTreeMap<String, u64>, cause: &str) -> u64 {
    counts.get(cause).copied().unwrap_or(0)
}

/// The stops are not blamed on the law: no compute miss falls in a cycle that woke during a stop
/// or within 3 ms after it. Elsewhere a compute miss is allowed: on a loaded machine (CI shares
/// its two cores) a preempted step can outlast its budget now and then, and is then rightly one
/// (a count such as "at most one in ten" failed on such a step in a run with six misses).
fn assert_no_stop_is_blamed_on_compute(dir: &Path, stops: &[(u64, u64)]) {
    let timing = bench::run_folder::Columns::read(&dir.join("timing.csv")).unwrap();
    let (cycles, wakes) = (timing.column("cycle").unwrap(), timing.column("wake_ns").unwrap());
    let misses = std::fs::read_to_string(dir.join("misses.csv")).unwrap();
    let mut compute = 0;
    for row in misses.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        if cells[1] != "compute" {
            continue;
        }
        compute += 1;
        let cycle: f64 = cells[0].parse().unwrap();
        let at = cycles.iter().position(|c| *c == cycle).expect("a missed cycle is a row of timing.csv");
        let wake = wakes[at] as u64;
        let in_stop =
            stops.iter().any(|&(start, end)| wake >= start.saturating_sub(1_000_000) && wake <= end + 3_000_000);
        assert!(!in_stop, "cycle {cycle}, woken during a stop {stops:?}, is blamed on compute: {row}");
    }
    // The stops themselves were seen, so the check above had cycles to look at.
    let first = wakes.first().copied().unwrap_or(0.0) as u64;
    assert!(stops.iter().all(|&(start, _)| start > first), "every stop came after the run began");
    eprintln!("{compute} compute miss(es), none in a stop");
}

#[test]
fn a_controller_stopped_for_5_ms_is_found_not_running_or_skipping_never_computing() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let out = scratch_dir("miss_causes_controller_stopped");
    let launcher = start(&workspace_root().join("scenarios/s1.toml"), "3", &out);
    let controller = child_named(launcher.id(), "controller");
    let stops = stop_repeatedly(controller, 5, Duration::from_millis(5), Duration::from_millis(400));
    let output = launcher.wait_with_output().unwrap();
    let counts = checked_causes(&out.join("pair0"), &output);
    let away = count(&counts, "controller_not_running") + count(&counts, "skipped") + count(&counts, "lost");
    assert!(away >= 3, "five 5 ms stops of the controller explain its misses: {counts:?}\n{}", context(&output));
    assert_no_stop_is_blamed_on_compute(&out.join("pair0"), &stops);
}

#[test]
fn a_law_too_slow_for_its_deadline_is_found_computing() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let out = scratch_dir("miss_causes_slow_law");
    // S1 with 1000 TD sub-steps per sample: a debug build takes several deadlines per step.
    let dir = out.join("scenario");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(workspace_root().join("scenarios/s1.toml")).unwrap();
    let model = workspace_root().join("models/space_arm.urdf");
    let slow = text
        .replace("substeps = 1 ", "substeps = 1000 ")
        .replace("model = \"../models/space_arm.urdf\"", &format!("model = {:?}", model.display().to_string()));
    assert!(slow.contains("substeps = 1000"), "S1 names its TD sub-steps as expected");
    let scenario: PathBuf = dir.join("slow.toml");
    std::fs::write(&scenario, slow).unwrap();
    let output = start(&scenario, "1", &out.join("run")).wait_with_output().unwrap();
    let run = out.join("run/pair0");
    let counts = checked_causes(&run, &output);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let causes = &summary["miss_causes"];
    if causes["max_compute_ns"].as_u64().unwrap() > causes["compute_budget_ns"].as_u64().unwrap() {
        assert!(count(&counts, "compute") >= 1, "a step over its budget is blamed on compute: {counts:?}");
    } else {
        // A machine fast enough to run 1000 sub-steps in half a deadline: nothing to blame.
        assert_eq!(count(&counts, "compute"), 0, "{counts:?}");
        eprintln!("note: this machine ran 1000 TD sub-steps within the compute budget; compute was not exercised");
    }
    assert!(String::from_utf8_lossy(&output.stdout).contains("by compute (max "), "{}", context(&output));
}

#[test]
fn a_plant_stopped_for_5_ms_is_blamed_for_its_late_cycles_never_the_controllers_compute() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let out = scratch_dir("miss_causes_plant_stopped");
    let launcher = start(&workspace_root().join("scenarios/s1.toml"), "3", &out);
    let plant = child_named(launcher.id(), "plant");
    let stops = stop_repeatedly(plant, 5, Duration::from_millis(5), Duration::from_millis(400));
    let output = launcher.wait_with_output().unwrap();
    let dir = out.join("pair0");
    checked_causes(&dir, &output);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary["plant_overruns"].as_u64().unwrap() >= 1, "the plant woke late after its stops: {summary:#}");
    assert_no_stop_is_blamed_on_compute(&dir, &stops);
    // A plant stall is no miss by itself (the deadline runs from its actual wake-up, and an
    // answer it takes late is applied), but its overdue cycles come in a burst: a miss on a cycle
    // on which the plant woke later than the deadline is the plant's.
    let text = std::fs::read_to_string(dir.join("misses.csv")).unwrap();
    for row in text.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        let lateness: u64 = cells[2].parse().unwrap();
        if lateness > 500_000 {
            assert_eq!(cells[1], "plant_not_running", "a miss in a cycle the plant woke {lateness} ns late: {row}");
        }
    }
}

#[test]
fn the_misses_after_a_killed_controller_are_no_answer() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let out = scratch_dir("miss_causes_controller_killed");
    let launcher = start(&workspace_root().join("scenarios/s1.toml"), "4", &out);
    let controller = child_named(launcher.id(), "controller");
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: kill on the pid of a process this test started (through the launcher).
    unsafe { libc::kill(controller, libc::SIGKILL) };
    let output = launcher.wait_with_output().unwrap();
    assert!(!output.status.success(), "a killed controller fails the run\n{}", context(&output));
    // The controller's stats never finished, so there is no summary: the causes come from the
    // records themselves.
    let dir = out.join("pair0");
    let timing = bench::run_folder::Columns::read(&dir.join("timing.csv")).unwrap();
    let (misses, causes) = bench::miss_causes::miss_causes(&dir, &timing, 500_000).unwrap();
    assert!(!misses.is_empty(), "the plant missed until it found the controller gone");
    let last = misses.last().unwrap();
    assert_eq!(last.cause.name(), "no_answer", "{misses:?}");
    // How many cycles pass before the plant finds its peer's node dead depends on where in the
    // cycle the kill lands (a few cycles); each of them is a miss without an answer.
    assert!(count(&causes.counts, "no_answer") >= 1, "{:?}", causes.counts);
    assert_eq!(misses.len() as u64, causes.counts.values().sum::<u64>());
    assert_eq!(misses.iter().map(|m| m.cycle).collect::<Vec<_>>(), missed_cycles(&dir));
}
