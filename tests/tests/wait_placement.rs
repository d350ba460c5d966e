//! The default wait adapts to where the process runs (issue 21, item 4): unpinned, or on its
//! peer's CPU, the default's spin window would take the CPU the peer needs, so it becomes event
//! waits, and the process says so in its start line and its stats; a strategy given on the
//! command line is kept as given. None of these tests asserts on time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use tests::{binary, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn s1() -> PathBuf {
    workspace_root().join("scenarios/s1.toml")
}

/// `controller run` with `args` and no plant: it prints its start line, then gives up after a
/// short connect timeout. Returns its stderr.
fn controller_without_plant(name: &str, args: &[&str]) -> String {
    let pair = format!("{name}-{}", std::process::id());
    let out: Output = Command::new(binary("controller", "controller"))
        .args(["run", "--scenario", s1().to_str().unwrap(), "--pair", &pair, "--log-capacity", "100"])
        .args(["--connect-timeout-s", "0.3"])
        .args(args)
        .env_remove("SPACE_ARM_DOMAIN")
        .output()
        .expect("run the controller");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "no plant came, yet the controller ended well: {stderr}");
    stderr
}

/// The `wait …,` part of the controller's start line.
fn start_line_wait(stderr: &str) -> &str {
    let line = stderr.lines().find(|l| l.contains(" law, wait ")).unwrap_or_else(|| panic!("no start line: {stderr}"));
    let from = line.find(" wait ").expect("wait") + 1;
    let to = line[from..].find(", memory ").map_or(line.len(), |i| from + i);
    &line[from..to]
}

#[test]
fn an_unpinned_controller_whose_default_spin_starved_a_foreign_plant_reports_event_waits() {
    let _guard = serial();
    let stderr = controller_without_plant("unpinned", &["--no-rt"]);
    let wait = start_line_wait(&stderr);
    assert!(wait.starts_with("wait spin-then-sleep (100 µs window) → event (not pinned: "), "{wait}");
}

#[test]
fn a_wait_given_on_the_command_line_is_kept_unpinned() {
    let _guard = serial();
    for (given, shown) in [
        (&["--wait", "spin-then-sleep"][..], "wait spin-then-sleep (100 µs window)"),
        (&["--spin-us", "20"][..], "wait spin-then-sleep (20 µs window)"),
        (&["--wait", "busy-poll"][..], "wait busy-poll"),
    ] {
        let mut args = vec!["--no-rt"];
        args.extend_from_slice(given);
        let stderr = controller_without_plant("given", &args);
        assert_eq!(start_line_wait(&stderr), shown, "{given:?}");
    }
}

#[test]
fn a_controller_pinned_to_its_peers_cpu_drops_the_default_spin() {
    let _guard = serial();
    // CPU 0 exists on every machine; pinning needs no privilege (SCHED_FIFO may be refused).
    let stderr = controller_without_plant("peer-cpu", &["--cpu", "0", "--peer-cpu", "0", "--no-fifo"]);
    let wait = start_line_wait(&stderr);
    let one_cpu = std::thread::available_parallelism().map_or(1, |n| n.get()) == 1;
    let why = if one_cpu { "one CPU, shared with the peer" } else { "shares cpu 0 with its peer" };
    assert_eq!(wait, format!("wait spin-then-sleep (100 µs window) → event ({why})"), "{stderr}");
}

/// Runs the launcher for a 1 s S1 with `args`; returns (plant's, controller's) `wait` stats.
fn launched_waits(name: &str, args: &[&str]) -> (String, String) {
    binary("plant", "plant");
    binary("controller", "controller");
    let out = scratch_dir(name);
    let run = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .env_remove("SPACE_ARM_DOMAIN")
        .current_dir(workspace_root())
        .args(["scenarios/s1.toml", "--duration-s", "1", "--no-progress", "--no-mcap", "--out"])
        .arg(&out)
        .args(args)
        .output()
        .expect("run the launcher");
    // Real time on a shared machine may miss deadlines (exit 0 or not); the stats are what counts.
    let read = |file: &str| -> String {
        let path: PathBuf = Path::new(&out).join("pair0").join(file);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!("{}: {e}\nlauncher stderr:\n{}", path.display(), String::from_utf8_lossy(&run.stderr))
        });
        let json: serde_json::Value = serde_json::from_str(&text).expect("stats JSON");
        json["wait"].as_str().expect("a wait field").to_owned()
    };
    (read("plant_stats.json"), read("controller_stats.json"))
}

#[test]
fn an_unpinned_launch_runs_both_processes_on_event_waits_and_records_why() {
    let _guard = serial();
    let (plant, controller) = launched_waits("placement_no_rt", &["--no-rt"]);
    for wait in [&plant, &controller] {
        assert!(wait.starts_with("spin-then-sleep → event (not pinned: "), "{wait}");
    }
}

#[test]
fn a_lockstep_launch_keeps_the_spin_window_unpinned_but_yields_the_cpu_in_it() {
    let _guard = serial();
    let (plant, controller) = launched_waits("placement_lockstep", &["--no-rt", "--lockstep"]);
    for wait in [&plant, &controller] {
        assert!(wait.starts_with("spin-then-sleep → yield-then-sleep (not pinned: "), "{wait}");
    }
}

#[test]
fn a_pinned_lockstep_pair_keeps_its_spin_and_two_pairs_on_two_cpus_share_one_cpu_each() {
    let _guard = serial();
    let (plant, controller) = launched_waits("placement_lockstep_pinned", &["--lockstep"]);
    if std::thread::available_parallelism().map_or(1, |n| n.get()) != 2 {
        return; // The layouts below are this project's 2-CPU machines'.
    }
    assert_eq!((plant.as_str(), controller.as_str()), ("spin-then-sleep", "spin-then-sleep"));
    // Two pairs: pair i's processes both on CPU i, handing the CPU over by yielding.
    let (plant, controller) = launched_waits("placement_lockstep_pairs", &["--lockstep", "--pairs", "2"]);
    let shared = "spin-then-sleep → yield-then-sleep (shares cpu 0 with its peer)";
    assert_eq!((plant.as_str(), controller.as_str()), (shared, shared));
}

#[test]
fn a_pinned_launch_keeps_the_default_spin_with_the_peer_on_the_other_cpu() {
    let _guard = serial();
    // Pinned without SCHED_FIFO, so that the 1 s run takes nothing from the machine's other work.
    let (plant, controller) = launched_waits("placement_pinned", &["--no-fifo"]);
    if std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2 {
        assert_eq!((plant.as_str(), controller.as_str()), ("spin-then-sleep", "spin-then-sleep"));
    } else {
        assert!(plant.contains("→ event") && controller.contains("→ event"), "{plant} / {controller}");
    }
}
