//! A controller paused (SIGSTOP) for longer than the law's longest sample interval takes control
//! back within a few cycles of SIGCONT, and the summary, its table and the launcher's exit code
//! say that control was lost for that stretch.
//!
//! Regression of: a pause over 1 s made the controller reject every later sample as out of
//! order for the rest of the run, while the summary said "funnels held" and the launcher exited 0.
//! The two runs share the machine's two cores, so they run one at a time; nothing here asserts
//! on time beyond the pause's own length.

use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;
use tests::{binary, child_named, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// The launcher's exit code for a run in which control was lost for a stretch.
const CONTROL_LOST_EXIT: i32 = 4;

/// Column `name` of a CSV file's rows, as numbers.
fn csv_column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|c| *c == name).unwrap_or_else(|| panic!("no column {name}"));
    lines.map(|l| l.split(',').nth(i).unwrap().parse().unwrap()).collect()
}

/// Runs S1 in real time, stops the controller for `pause` 1.5 s into the run, continues it, and
/// checks what the records and the summary say.
fn pause_the_controller_for(pause: Duration, test_name: &str) {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    binary("plant", "plant");
    binary("controller", "controller");
    let out = scratch_dir(test_name);
    let duration_s = 1.5 + pause.as_secs_f64() + 2.5;
    let launcher = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .args(["--duration-s", &duration_s.to_string(), "--no-mcap", "--no-progress", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the launcher");
    let controller = child_named(launcher.id(), "controller");
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: kill on the pid of a process this test started (through the launcher).
    unsafe { libc::kill(controller, libc::SIGSTOP) };
    std::thread::sleep(pause);
    // SAFETY: as above.
    unsafe { libc::kill(controller, libc::SIGCONT) };
    let output = launcher.wait_with_output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    let context = format!("stdout:\n{stdout}\nstderr:\n{stderr}");
    assert_eq!(output.status.code(), Some(CONTROL_LOST_EXIT), "{context}");

    let dir = out.join("pair0");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["plant_ending"], "Completed", "{context}");
    assert_eq!(summary["cycles"].as_f64().unwrap(), (duration_s * 1000.0).round(), "the whole run ran");
    let lost = &summary["control_lost"];
    let lost_s = lost["seconds"].as_f64().unwrap();
    // The plant holds the law's last torque for the stall timeout (0.5 s), then applies zero
    // torque until the controller answers again; the controller re-synchronises within a few
    // samples of SIGCONT.
    let pause_s = pause.as_secs_f64();
    assert!(lost_s > pause_s - 0.5 - 0.3 && lost_s < pause_s + 0.3, "control lost for {lost_s} s: {lost:#}");
    assert_eq!(lost["stretches"], 1, "{lost:#}");
    assert!(stdout.contains("CONTROL LOST") && stdout.contains("control lost for"), "{context}");
    // The run's end, not the law's last step, is what the summary calls the end of the run.
    let note = summary["after_t_note"].as_str().unwrap();
    assert!(note.contains(&format!("the run ended at t = {duration_s:.3} s")), "{note}");
    let controller_stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("controller_stats.json")).unwrap()).unwrap();
    assert_eq!(controller_stats["resyncs"], 1, "{controller_stats:#}");

    // From the plant's records: after the last stalled cycle the controller's answers are the
    // law's output again within a few cycles, and stay so to the end (bar deadline misses).
    let timing = dir.join("timing.csv");
    let (status, stalled, missed) =
        (csv_column(&timing, "status"), csv_column(&timing, "stalled"), csv_column(&timing, "missed"));
    let last_stalled = stalled.iter().rposition(|s| *s != 0.0).expect("zero torque was applied in the pause");
    let law_output = |k: usize| missed[k] == 0.0 && (status[k] as u32) & ipc_types::status::REJECTED_MASK == 0;
    let resumed = (last_stalled + 1..status.len()).find(|&k| law_output(k)).expect("control resumed");
    assert!(
        resumed - last_stalled <= 10,
        "the law's output came back {} cycles after the stall",
        resumed - last_stalled
    );
    let rejected_after = (resumed..status.len())
        .filter(|&k| missed[k] == 0.0 && (status[k] as u32) & ipc_types::status::REJECTED_MASK != 0)
        .count();
    assert_eq!(rejected_after, 0, "every answer after the re-synchronisation is a step of the law");
}

#[test]
fn a_controller_paused_for_one_and_a_half_seconds_takes_control_back_and_the_lost_stretch_is_reported() {
    pause_the_controller_for(Duration::from_millis(1500), "pause_1500ms");
}

#[test]
fn a_controller_paused_for_five_seconds_takes_control_back_and_the_lost_stretch_is_reported() {
    pause_the_controller_for(Duration::from_secs(5), "pause_5s");
}
