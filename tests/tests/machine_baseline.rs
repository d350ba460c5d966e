//! The machine baseline: before a real-time run, `launch` measures how late a 1 ms timer wakes
//! on the CPUs the pair will use, and stores it beside the pair's numbers (`baseline.json`,
//! `baseline_cpu<N>.hgrm`, `summary.json`, the table, `histograms.hlog`).
//!
//! These tests share the machine's cores, so they run one at a time; none asserts on time.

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

/// Runs the launcher on S1 for 1 s with `args` into `out`.
fn launch(args: &[&str], out: &Path) -> Output {
    binary("plant", "plant");
    binary("controller", "controller");
    Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(s1())
        .args(["--duration-s", "1", "--no-mcap", "--no-progress"])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run the launcher")
}

fn succeeded(output: &Output) -> (String, String) {
    let (stdout, stderr) =
        (String::from_utf8_lossy(&output.stdout).into_owned(), String::from_utf8_lossy(&output.stderr).into_owned());
    assert!(output.status.success(), "launcher failed:\nstdout:\n{stdout}\nstderr:\n{stderr}");
    (stdout, stderr)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The baseline's files in a run folder.
fn baseline_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("baseline"))
        .collect();
    names.sort();
    names
}

#[test]
fn a_real_time_run_stores_the_machine_baseline_of_each_cpu_beside_the_pairs_numbers() {
    let _guard = serial();
    let out = scratch_dir("machine_baseline_rt");
    let (stdout, stderr) = succeeded(&launch(&["--baseline-s", "1"], &out));
    let dir = out.join("pair0");
    // The pair's loops are pinned to CPU 0 and CPU 1 (CPU 0 twice on a one-CPU machine).
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let expected: Vec<u64> = if cpus > 1 { vec![0, 1] } else { vec![0] };
    let mut files: Vec<String> = expected.iter().map(|c| format!("baseline_cpu{c}.hgrm")).collect();
    files.insert(0, "baseline.json".into());
    assert_eq!(baseline_files(&dir), files);

    let file = json(&dir.join("baseline.json"));
    let summary = json(&dir.join("summary.json"));
    let baseline = &summary["machine_baseline"];
    assert_eq!(baseline["seconds"], 1.0, "{baseline:#}");
    let per_cpu = baseline["cpus"].as_array().unwrap();
    assert_eq!(per_cpu.iter().map(|c| c["cpu"].as_u64().unwrap()).collect::<Vec<_>>(), expected, "{baseline:#}");
    for (i, c) in per_cpu.iter().enumerate() {
        // 1 s of 1 ms wakes is 1000; a stall skips deadlines, so only a floor is asserted.
        let count = c["count"].as_u64().unwrap();
        assert!((500..=1000).contains(&count), "{c:#}");
        let (p50, p99, p999, max) =
            (c["p50_ns"].as_u64(), c["p99_ns"].as_u64(), c["p999_ns"].as_u64(), c["max_ns"].as_u64());
        assert!(p50 <= p99 && p99 <= p999 && p999 <= max, "{c:#}");
        assert!(!c["policy"].as_str().unwrap().is_empty());
        assert_eq!(&file["cpus"][i], c, "summary.json carries baseline.json's figures");
        let hgrm = std::fs::read_to_string(dir.join(format!("baseline_cpu{}.hgrm", expected[i]))).unwrap();
        assert!(hgrm.contains(&format!("Total count    = {count:>12}]")), "{hgrm}");
    }

    // The table and the launcher's own line say it.
    assert!(
        stdout.contains("  machine baseline (wake-up lateness of a 1 ms timer, 1 s before the run): cpu 0 ("),
        "{stdout}"
    );
    assert!(stderr.contains("launch: machine baseline over 1 s on cpu 0"), "{stderr}");

    // histograms.hlog holds each CPU's histogram beside the loop's, with the same counts.
    let log = std::fs::read(dir.join("histograms.hlog")).unwrap();
    let tags = bench::histogram::read_interval_log(&log).expect("V2 interval log");
    assert!(tags.iter().any(|(t, _)| t == "round_trip"));
    for (i, c) in per_cpu.iter().enumerate() {
        let tag = format!("baseline_cpu{}", expected[i]);
        let (_, h) = tags.iter().find(|(t, _)| *t == tag).unwrap_or_else(|| panic!("{tag} missing from the hlog"));
        assert_eq!(h.len(), c["count"].as_u64().unwrap(), "{tag}");
    }
}

#[test]
fn no_baseline_skips_the_probe_and_writes_none_of_its_files() {
    let _guard = serial();
    let out = scratch_dir("machine_baseline_off");
    let (stdout, stderr) = succeeded(&launch(&["--no-baseline"], &out));
    let dir = out.join("pair0");
    assert_eq!(baseline_files(&dir), Vec::<String>::new());
    assert!(json(&dir.join("summary.json"))["machine_baseline"].is_null());
    assert!(!stdout.contains("machine baseline") && !stderr.contains("machine baseline"), "{stdout}\n{stderr}");
    let tags = bench::histogram::read_interval_log(&std::fs::read(dir.join("histograms.hlog")).unwrap()).unwrap();
    assert!(
        tags.iter().all(|(t, _)| !t.starts_with("baseline")),
        "{:?}",
        tags.iter().map(|t| &t.0).collect::<Vec<_>>()
    );
}

#[test]
fn a_lockstep_run_has_no_machine_baseline() {
    let _guard = serial();
    let out = scratch_dir("machine_baseline_lockstep");
    let (stdout, _) = succeeded(&launch(&["--lockstep"], &out));
    let dir = out.join("pair0");
    assert_eq!(baseline_files(&dir), Vec::<String>::new());
    assert!(json(&dir.join("summary.json"))["machine_baseline"].is_null());
    assert!(!stdout.contains("machine baseline"), "{stdout}");
}

#[test]
fn a_baseline_length_out_of_range_is_refused_before_anything_starts() {
    let _guard = serial();
    let out = scratch_dir("machine_baseline_bad_length").join("run");
    let output = launch(&["--baseline-s", "0"], &out);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--baseline-s") && stderr.contains("allowed 0.1 to 600 s"), "{stderr}");
    assert!(!out.exists(), "nothing was written");
}
