//! The plant and controller as two real processes over iceoryx2, started by the launcher or by
//! hand, in lockstep and in real time.
//!
//! These tests share the machine's two cores, so they run one at a time (a process-wide lock);
//! none of them asserts on time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tests::{binary, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn s1() -> PathBuf {
    workspace_root().join("scenarios/s1.toml")
}

/// Runs the launcher with `args`, making sure the process binaries exist first.
fn launch(args: &[&str], out: &Path) -> Output {
    binary("plant", "plant");
    binary("controller", "controller");
    let output = Command::new(binary("bench", "launch"))
        // The binaries are already built for this test run; the launcher need not call cargo.
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--no-progress")
        .output()
        .expect("run the launcher");
    assert!(
        output.status.success(),
        "launcher failed:\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn s1_in_lockstep_keeps_every_error_inside_its_funnel_and_steady_region() {
    let _guard = serial();
    let out = scratch_dir("s1_lockstep");
    let output = launch(&[s1().to_str().unwrap(), "--lockstep"], &out);
    let dir = out.join("pair0");
    let s = summary(&dir);
    assert_eq!(s["plant_ending"], "Completed", "{s:#}");
    assert_eq!(s["controller_ending"], "LastSample");
    assert_eq!(s["cycles"], 40_000);
    assert_eq!(s["deadline_misses"], 0);
    assert_eq!(s["funnel_clamps"], 0, "no θ left Ω");
    for j in s["joints"].as_array().unwrap() {
        assert_eq!(j["q_inside_funnel_always"], true, "{j:#}");
        assert_eq!(j["x_inside_funnel_always"], true, "{j:#}");
        assert_eq!(j["q_inside_steady_region_after_t"], true, "{j:#}");
        assert_eq!(j["x_inside_steady_region_after_t"], true, "{j:#}");
        assert!(j["worst_abs_q_err_after_t"].as_f64().unwrap() < j["bound_q"].as_f64().unwrap());
        assert!(j["settled_at_s"].as_f64().unwrap() <= 20.0, "settled before T: {j:#}");
    }
    // The summary table was printed.
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("deadline misses 0") && stdout.contains("round trip"), "{stdout}");

    // The telemetry parses with the documented columns, one row per cycle.
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t_s");
    assert_eq!(header.len(), 17 + 3 * 6);
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 40_000);
    assert!(rows.iter().all(|r| r.len() == header.len() && r.iter().all(|v| v.is_finite())));

    // The histograms deserialize: every tagged interval of the V2 log, and the .hgrm files.
    let log = std::fs::read(dir.join("histograms.hlog")).unwrap();
    let tags = bench_histogram_tags(&log);
    for name in ["round_trip", "compute", "sensor_one_way", "torque_one_way"] {
        let (count, _) =
            tags.iter().find(|(t, _)| t == name).map(|(_, c)| *c).unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(count, 40_000, "{name}");
        let hgrm = std::fs::read_to_string(dir.join(format!("{name}.hgrm"))).unwrap();
        assert!(hgrm.contains("Total count    =        40000]"), "{hgrm}");
    }
}

/// (tag, (count, max)) of every histogram in an interval log.
fn bench_histogram_tags(log: &[u8]) -> Vec<(String, (u64, u64))> {
    bench::histogram::read_interval_log(log)
        .expect("V2 interval log")
        .into_iter()
        .map(|(t, h)| (t, (h.len(), h.max())))
        .collect()
}

#[test]
fn two_pairs_in_parallel_give_the_same_results_as_one_pair() {
    let _guard = serial();
    let one = scratch_dir("one_pair");
    let two = scratch_dir("two_pairs");
    launch(&[s1().to_str().unwrap(), "--lockstep", "--duration-s", "8"], &one);
    let output = launch(&[s1().to_str().unwrap(), "--lockstep", "--duration-s", "8", "--pairs", "2"], &two);
    // Lockstep has no deadline that loops sharing CPUs could make it miss: no warning (a real-time
    // launch's is the launcher's unit test `oversubscription_is_warned_of_in_real_time_only`).
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("loops share CPUs"), "{stderr}");
    let reference = std::fs::read(one.join("pair0/telemetry.csv")).unwrap();
    let reference_ctrl = std::fs::read(one.join("pair0/controller.csv")).unwrap();
    assert_eq!(reference.iter().filter(|b| **b == b'\n').count(), 8001);
    for pair in ["pair0", "pair1"] {
        assert!(std::fs::read(two.join(pair).join("telemetry.csv")).unwrap() == reference, "{pair} telemetry differs");
        assert!(std::fs::read(two.join(pair).join("controller.csv")).unwrap() == reference_ctrl, "{pair} log differs");
    }
    // Distinct service names: the two pairs did not talk to each other.
    let (a, b) = (summary(&two.join("pair0")), summary(&two.join("pair1")));
    assert_ne!(a["pair"], b["pair"]);
}

/// Index of the first missed cycle in a run's timing.csv, if any.
fn first_miss(dir: &Path) -> Option<usize> {
    let text = std::fs::read_to_string(dir.join("timing.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let missed = header.iter().position(|c| *c == "missed").expect("a missed column");
    lines.position(|l| l.split(',').nth(missed) == Some("1"))
}

#[test]
fn a_real_time_run_without_misses_matches_lockstep_bit_for_bit() {
    let _guard = serial();
    let rt = scratch_dir("rt_vs_lockstep_rt");
    let ls = scratch_dir("rt_vs_lockstep_ls");
    launch(&[s1().to_str().unwrap(), "--duration-s", "3"], &rt);
    launch(&[s1().to_str().unwrap(), "--duration-s", "3", "--lockstep"], &ls);
    let rt_rows: Vec<String> =
        std::fs::read_to_string(rt.join("pair0/telemetry.csv")).unwrap().lines().map(str::to_owned).collect();
    let ls_rows: Vec<String> =
        std::fs::read_to_string(ls.join("pair0/telemetry.csv")).unwrap().lines().map(str::to_owned).collect();
    assert_eq!(ls_rows.len(), 3001);
    match first_miss(&rt.join("pair0")) {
        None => {
            assert_eq!(summary(&rt.join("pair0"))["deadline_misses"], 0);
            assert!(rt_rows == ls_rows, "no misses, yet the real-time trajectory differs from lockstep");
        }
        Some(k) => {
            // A miss holds the previous torque, so the runs may part from cycle k on; before it
            // they must still agree exactly (row k + 1 is the state integrated over cycle k).
            eprintln!("real-time run missed cycle {k}: comparing the {k} cycles before it");
            assert!(rt_rows[..=k] == ls_rows[..=k], "trajectories differ before the first miss");
        }
    }
}

/// Spawns a plant and a controller by hand for pair `pair` in real time for `seconds`.
fn spawn_pair(pair: &str, seconds: &str) -> (std::process::Child, std::process::Child) {
    // Both binaries first: a build between the two spawns could outlast the connect timeout.
    let (controller_bin, plant_bin) = (binary("controller", "controller"), binary("plant", "plant"));
    let controller = Command::new(controller_bin)
        .args(["run", "--scenario", s1().to_str().unwrap(), "--pair", pair, "--no-rt"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let plant = Command::new(plant_bin)
        .args(["--scenario", s1().to_str().unwrap(), "--pair", pair, "--duration-s", seconds, "--no-rt"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (plant, controller)
}

/// Waits up to `limit` for `child` to exit; returns its output or panics on a hang.
fn exits_within(child: std::process::Child, limit: Duration, who: &str) -> Output {
    let start = Instant::now();
    let pid = child.id();
    let waiter = std::thread::spawn(move || child.wait_with_output().unwrap());
    while !waiter.is_finished() {
        if start.elapsed() > limit {
            // SAFETY: kill on a child pid; no memory-safety preconditions.
            unsafe { libc::kill(pid as i32, libc::SIGKILL) };
            panic!("the {who} hung for {limit:?} after its peer was killed");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    waiter.join().unwrap()
}

fn kill9(child: &mut std::process::Child) {
    // SAFETY: kill on a child pid; no memory-safety preconditions.
    unsafe { libc::kill(child.id() as i32, libc::SIGKILL) };
    let _ = child.wait();
}

#[test]
fn killing_the_controller_stops_the_plant_with_a_message_and_a_restart_works() {
    let _guard = serial();
    let pair = format!("kill-controller-{}", std::process::id());
    let (plant, mut controller) = spawn_pair(&pair, "30");
    std::thread::sleep(Duration::from_millis(1500));
    kill9(&mut controller);
    let out = exits_within(plant, Duration::from_secs(5), "plant");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("controller is gone"), "{stderr}");

    // Same pair name again: no stale-resource error, the run completes.
    let (plant, controller) = spawn_pair(&pair, "1");
    let p = exits_within(plant, Duration::from_secs(30), "restarted plant");
    let c = exits_within(controller, Duration::from_secs(10), "restarted controller");
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
}

#[test]
fn killing_the_plant_stops_the_controller_with_a_message() {
    let _guard = serial();
    let pair = format!("kill-plant-{}", std::process::id());
    let (mut plant, controller) = spawn_pair(&pair, "30");
    std::thread::sleep(Duration::from_millis(1500));
    kill9(&mut plant);
    let out = exits_within(controller, Duration::from_secs(5), "controller");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("plant is dead") || stderr.contains("plant is gone"), "{stderr}");
}

#[test]
fn a_run_shorter_than_t_reports_no_after_t_results() {
    let _guard = serial();
    let out = scratch_dir("shorter_than_t");
    let output = launch(&[s1().to_str().unwrap(), "--lockstep", "--duration-s", "2"], &out);
    let s = summary(&out.join("pair0"));
    assert_eq!(s["controller_started"], true);
    for j in s["joints"].as_array().unwrap() {
        for key in ["worst_abs_q_err_after_t", "worst_abs_x_after_t", "q_inside_steady_region_after_t"] {
            assert!(j[key].is_null(), "{key} must be null without a step after T: {j:#}");
        }
        assert_eq!(j["q_inside_funnel_always"], true, "the funnels are still judged: {j:#}");
    }
    let note = s["after_t_note"].as_str().expect("a note saying why");
    assert!(note.contains("before T = 20 s"), "{note}");
    assert!(String::from_utf8_lossy(&output.stdout).contains("after T: the run ended"));
}

#[test]
fn a_refused_start_is_reported_as_such_not_as_funnels_held() {
    let _guard = serial();
    let out = scratch_dir("refused_start");
    // S4 as printed, started from q(0) = 0 instead of on its reference: α⁰_q = 0.1 < |q_r(0)|.
    let text = std::fs::read_to_string(workspace_root().join("scenarios/s4.toml")).unwrap();
    let model = workspace_root().join("models/space_arm.urdf");
    let text: String =
        text.lines()
            .filter(|l| !l.starts_with("initial_q_rad"))
            .map(|l| {
                if l.starts_with("model =") {
                    format!("model = {:?}", model.display().to_string())
                } else {
                    l.to_owned()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
    let scenario = scratch_dir("refused_start_scenario").join("s4_from_zero.toml");
    std::fs::write(&scenario, text).unwrap();
    binary("plant", "plant");
    binary("controller", "controller");
    let output = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(&scenario)
        .args(["--lockstep", "--no-progress", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!output.status.success(), "a refused start is a failed run");
    let s = summary(&out.join("pair0"));
    assert_eq!(s["controller_started"], false, "{s:#}");
    assert_eq!(s["plant_ending"], "ControllerRefusedStart");
    for j in s["joints"].as_array().unwrap() {
        assert!(j["q_inside_funnel_always"].is_null() && j["x_inside_funnel_always"].is_null(), "{j:#}");
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("the controller never started") && !stdout.contains("q, x"), "{stdout}");
}

#[test]
fn a_hang_up_of_the_terminal_writes_every_record_and_the_summary() {
    use std::os::unix::process::CommandExt;
    let _guard = serial();
    let out = scratch_dir("hang_up");
    binary("plant", "plant");
    binary("controller", "controller");
    // The launcher and its pair in a process group of their own, as a terminal's job would be.
    let child = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(s1())
        // No machine baseline: its 2 s would leave less than the 1000 cycles asserted below
        // before the hang-up 3 s in.
        .args(["--duration-s", "10", "--no-progress", "--no-baseline", "--out"])
        .arg(&out)
        .process_group(0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(3));
    // SAFETY: kill with a negative pid signals the child's process group; no memory is involved.
    unsafe { libc::kill(-(child.id() as libc::pid_t), libc::SIGHUP) };
    let output = child.wait_with_output().unwrap();
    let s = summary(&out.join("pair0"));
    assert_eq!(s["plant_ending"], "Interrupted", "{s:#}");
    let rows = std::fs::read_to_string(out.join("pair0/telemetry.csv")).unwrap().lines().count() - 1;
    assert!(rows >= 1000 && rows as u64 == s["cycles"].as_u64().unwrap(), "{rows} rows, summary {s:#}");
    assert!(String::from_utf8_lossy(&output.stdout).contains("round trip"), "the summary was printed");
}

#[test]
fn a_run_folder_is_never_reused_silently() {
    let _guard = serial();
    let out = scratch_dir("reused_run_folder");
    std::fs::create_dir_all(out.join("pair0")).unwrap();
    std::fs::write(out.join("pair0/plant_stats.json"), "{}").unwrap();
    let output = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(s1())
        .args(["--lockstep", "--no-progress", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("already holds files") && stderr.contains("another --out"), "{stderr}");
    assert_eq!(std::fs::read_to_string(out.join("pair0/plant_stats.json")).unwrap(), "{}", "untouched");
}

#[test]
fn a_plant_with_a_run_dir_it_cannot_write_refuses_to_start() {
    let started = Instant::now();
    let output = Command::new(binary("plant", "plant"))
        .arg("--scenario")
        .arg(s1())
        .args(["--out", "/proc/space-arm-no-such-dir", "--connect-timeout-s", "30"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("/proc/space-arm-no-such-dir") && stderr.contains("writable --out"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(20), "refused at once, not after waiting for a controller");
}

#[test]
fn a_run_whose_buffers_cannot_fit_in_memory_is_refused_before_it_starts() {
    let available = pair_runtime::process::preflight::available_memory_bytes().unwrap_or(u64::MAX);
    // 86400 s (the documented maximum) needs about 30 GB for the plant's records.
    if available > 29_000_000_000 {
        eprintln!("skipped: this machine has {} GB available, enough for a day's records", available / 1_000_000_000);
        return;
    }
    let output = Command::new(binary("plant", "plant"))
        .arg("--scenario")
        .arg(s1())
        .args(["--duration-s", "86400"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("GB of preallocated buffers are needed") && stderr.contains("--duration-s"), "{stderr}");
}

/// Sends `signal` to `child`.
fn signal(child: &std::process::Child, signal: libc::c_int) {
    // SAFETY: kill on a child's pid; no memory-safety preconditions.
    unsafe { libc::kill(child.id() as libc::pid_t, signal) };
}

#[test]
fn a_frozen_controller_is_reported_as_stalled_and_the_plant_applies_zero_torque() {
    let _guard = serial();
    let pair = format!("frozen-rt-{}", std::process::id());
    let dir = scratch_dir("frozen_controller_realtime");
    let (controller_bin, plant_bin) = (binary("controller", "controller"), binary("plant", "plant"));
    let controller = Command::new(controller_bin)
        .args(["run", "--scenario", s1().to_str().unwrap(), "--pair", &pair, "--no-rt"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let plant = Command::new(plant_bin)
        .args(["--scenario", s1().to_str().unwrap(), "--pair", &pair, "--duration-s", "6", "--no-rt"])
        .args(["--stall-timeout-ms", "300", "--out"])
        .arg(&dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    signal(&controller, libc::SIGSTOP);
    std::thread::sleep(Duration::from_millis(1500));
    signal(&controller, libc::SIGCONT);
    let out = exits_within(plant, Duration::from_secs(30), "plant");
    let _ = exits_within(controller, Duration::from_secs(10), "controller");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("controller stalled") && stderr.contains("answers again"), "{stderr}");
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plant_stats.json")).unwrap()).unwrap();
    assert!(stats["stalled_cycles"].as_u64().unwrap() > 500, "{stats:#}");

    // From the plant's records: within the stall timeout (+ 1 s of slack) of the freeze's first
    // miss, it applies zero torque (`stalled`), and keeps doing so while the freeze lasts.
    let timing = std::fs::read_to_string(dir.join("timing.csv")).unwrap();
    let mut lines = timing.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (missed_col, stalled_col) = (column("missed"), column("stalled"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let missed: Vec<bool> = rows.iter().map(|r| r[missed_col] == "1").collect();
    let stalled: Vec<bool> = rows.iter().map(|r| r[stalled_col] == "1").collect();
    // The freeze: the first run of 100 consecutive misses (a start-up miss or two may come before).
    let freeze = (0..missed.len() - 100).find(|&k| missed[k..k + 100].iter().all(|m| *m)).expect("the freeze");
    let first_stalled = stalled.iter().position(|s| *s).expect("zero torque was applied");
    assert!(
        first_stalled >= freeze && first_stalled - freeze <= 300 + 1000,
        "stalled from {first_stalled}, freeze from {freeze}"
    );
    assert!((first_stalled..first_stalled + 400).all(|k| missed[k] && stalled[k]), "zero torque throughout the freeze");
    assert!(!stalled[stalled.len() - 1], "the controller's torques are applied again after SIGCONT");
}

#[test]
fn a_frozen_controller_ends_a_lockstep_run_with_a_clear_message() {
    let _guard = serial();
    let pair = format!("frozen-ls-{}", std::process::id());
    let (controller_bin, plant_bin) = (binary("controller", "controller"), binary("plant", "plant"));
    let controller = Command::new(controller_bin)
        .args(["run", "--scenario", s1().to_str().unwrap(), "--pair", &pair, "--no-rt"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let plant = Command::new(plant_bin)
        .args(["--scenario", s1().to_str().unwrap(), "--pair", &pair, "--duration-s", "600", "--lockstep", "--no-rt"])
        .args(["--stall-timeout-ms", "500"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    signal(&controller, libc::SIGSTOP);
    let out = exits_within(plant, Duration::from_secs(20), "plant");
    signal(&controller, libc::SIGCONT);
    signal(&controller, libc::SIGKILL);
    let _ = controller.wait_with_output();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("controller stalled: its process is alive but has not answered cycle"), "{stderr}");
}

#[test]
fn a_second_controller_a_second_plant_and_a_stranger_cannot_join_a_live_pair() {
    let _guard = serial();
    let (controller_bin, plant_bin) = (binary("controller", "controller"), binary("plant", "plant"));
    let run = |pair: &str, dir: &Path| {
        let controller = Command::new(&controller_bin)
            .args(["run", "--scenario", s1().to_str().unwrap(), "--pair", pair, "--no-rt", "--out"])
            .arg(dir)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let plant = Command::new(&plant_bin)
            .args(["--scenario", s1().to_str().unwrap(), "--pair", pair, "--lockstep", "--duration-s", "30", "--no-rt"])
            .arg("--out")
            .arg(dir)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        (plant, controller)
    };
    let undisturbed = scratch_dir("exclusive_undisturbed");
    let (plant, controller) = run(&format!("undisturbed-{}", std::process::id()), &undisturbed);
    assert!(exits_within(plant, Duration::from_secs(120), "plant").status.success());
    assert!(exits_within(controller, Duration::from_secs(10), "controller").status.success());

    let live = scratch_dir("exclusive_live");
    let pair = format!("exclusive-{}", std::process::id());
    let (plant, controller) = run(&pair, &live);
    std::thread::sleep(Duration::from_millis(1000));
    let second_controller = Command::new(&controller_bin)
        .args(["run", "--scenario", s1().to_str().unwrap(), "--pair", &pair, "--no-rt"])
        .output()
        .unwrap();
    let second_plant = Command::new(&plant_bin)
        .args(["--scenario", s1().to_str().unwrap(), "--pair", &pair, "--no-rt", "--duration-s", "1"])
        .output()
        .unwrap();
    // The stranger stays on the pair's services until the run ends, so the plant's watch sees it.
    let (forged, stranger) = forge_into(&pair);
    let p = exits_within(plant, Duration::from_secs(120), "plant");
    drop(stranger);
    let c = exits_within(controller, Duration::from_secs(10), "controller");
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    assert_eq!(forged, (false, false), "a stranger could create a publisher on (sensor, torque)");
    for (who, out, node) in [("controller", &second_controller, "controller."), ("plant", &second_plant, "plant.")] {
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "the second {who} must refuse: {stderr}");
        assert!(
            stderr.contains(&format!("pair role {node}{pair} is already played by a live process (pid")),
            "{who}: {stderr}"
        );
    }
    for file in ["telemetry.csv", "controller.csv"] {
        assert!(
            std::fs::read(live.join(file)).unwrap() == std::fs::read(undisturbed.join(file)).unwrap(),
            "{file}: the live pair's records differ from an undisturbed run"
        );
    }
    // The attempt is counted and reported: the plant names the stranger, and nothing of its was
    // answered or applied (no rejected, late or out-of-order sample or command).
    let plant_stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(live.join("plant_stats.json")).unwrap()).unwrap();
    let strangers = plant_stats["strangers"].as_array().unwrap();
    assert!(
        strangers.iter().any(|s| s["pid"] == std::process::id() && s["services"].as_array().unwrap().len() >= 2),
        "the stranger (this test, pid {}) is not reported: {plant_stats:#}",
        std::process::id()
    );
    assert!(String::from_utf8_lossy(&p.stderr).contains("a process that is not this pair's opened its services: pid"));
    let controller_stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(live.join("controller_stats.json")).unwrap()).unwrap();
    for (stats, key) in [(&plant_stats, "rejected_commands"), (&plant_stats, "late_answers")]
        .into_iter()
        .chain([(&controller_stats, "rejected_out_of_order"), (&controller_stats, "version_mismatches")])
    {
        assert_eq!(stats[key], 0, "{key}");
    }
}

/// A stranger on the same machine (same user) opens a live pair's services, as iceoryx2's own
/// tools or bindings would, and tries to publish forged sensor samples and torque commands.
/// Returns whether it got a publisher on (sensor, torque), and its node and services, which stay
/// open until dropped.
fn forge_into(pair: &str) -> ((bool, bool), Box<dyn std::any::Any>) {
    use iceoryx2::prelude::*;
    use pair_runtime::wire::Wire;
    let node = NodeBuilder::new().create::<ipc::Service>().expect("stranger's node");
    let name = |s: &str| ServiceName::new(&format!("space_arm/{pair}/{s}")).unwrap();
    let sensor = node.service_builder(&name("sensor")).publish_subscribe::<Wire<ipc_types::SensorSample>>().open();
    let torque = node.service_builder(&name("torque")).publish_subscribe::<Wire<ipc_types::TorqueCommand>>().open();
    let sensor = sensor.expect("the stranger can open the live pair's sensor service");
    let torque = torque.expect("the stranger can open the live pair's torque service");
    let forged_sensor = sensor.publisher_builder().create().is_ok_and(|p| {
        let forged =
            ipc_types::SensorSample { contract_version: 1, cycle: u64::MAX / 2, sim_time_s: 1e9, ..Default::default() };
        p.loan_uninit().is_ok_and(|s| s.write_payload(Wire(forged)).send().is_ok())
    });
    let forged_torque = torque.publisher_builder().create().is_ok_and(|p| {
        let forged = ipc_types::TorqueCommand { contract_version: 1, tau_nm: [90.0; 6], ..Default::default() };
        p.loan_uninit().is_ok_and(|s| s.write_payload(Wire(forged)).send().is_ok())
    });
    ((forged_sensor, forged_torque), Box::new((node, sensor, torque)))
}
