//! `controller replay` on recorded joint-angle logs, run as the real binary.

use controller::{ControlLaw, ControllerScenario};
use ipc_types::status;
use std::path::Path;
use std::process::Command;
use tests::{binary, lockstep_s1_run, scratch_dir, workspace_root};

fn s1_path() -> std::path::PathBuf {
    workspace_root().join("scenarios/s1.toml")
}

/// A smooth approach to the S1 set-point, one row per millisecond.
fn write_log(path: &Path, rows: usize) -> Vec<(f64, [f64; 6])> {
    let target = [30.0f64, 30.0, 30.0, 10.0, 30.0, 15.0].map(f64::to_radians);
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6\n");
    let mut samples = Vec::new();
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        let q = target.map(|qr| qr * (1.0 - (-t / 2.0).exp()));
        text.push_str(&format!("{t},{},{},{},{},{},{}\n", q[0], q[1], q[2], q[3], q[4], q[5]));
        samples.push((t, q));
    }
    std::fs::write(path, text).unwrap();
    samples
}

fn run_replay(dir: &Path, input_text: Option<&str>) -> std::process::Output {
    let input = dir.join("q.csv");
    if let Some(text) = input_text {
        std::fs::write(&input, text).unwrap();
    }
    Command::new(binary("controller", "controller"))
        .arg("replay")
        .arg("--scenario")
        .arg(s1_path())
        .arg("--input")
        .arg(&input)
        .arg("--output")
        .arg(dir.join("tau.csv"))
        .output()
        .expect("spawn controller")
}

fn parse_output(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_owned();
    let rows = lines.map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn replay_writes_one_row_per_sample_identical_to_the_library() {
    let dir = scratch_dir("replay_identical");
    let samples = write_log(&dir.join("q.csv"), 3000);
    let out = run_replay(&dir, None);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = parse_output(&dir.join("tau.csv"));
    assert_eq!(header, "t,tau1,tau2,tau3,tau4,tau5,tau6,status");
    assert_eq!(rows.len(), samples.len());

    let mut law: Box<dyn ControlLaw> = ControllerScenario::from_file(&s1_path()).unwrap().build().unwrap();
    for (k, ((t, q), row)) in samples.iter().zip(&rows).enumerate() {
        let expected = if k == 0 { law.start(*t, q).unwrap() } else { law.step(*t, q) };
        assert_eq!(row[0], *t);
        for i in 0..6 {
            assert_eq!(row[i + 1].to_bits(), expected.tau_nm[i].to_bits(), "row {k} joint {}", i + 1);
        }
        assert_eq!(row[7] as u32, expected.status.0);
    }
    // First row: the hand-computed S1 torque.
    assert!((rows[0][1] - 3.2811).abs() < 1e-4 && (rows[0][2] - 13.8946).abs() < 1e-4);
}

#[test]
fn a_non_finite_row_is_answered_with_the_safe_output_and_its_status_bit() {
    let dir = scratch_dir("replay_nan");
    let text = "t,q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0,0\n0.001,NaN,0,0,0,0,0\n0.001,0,0,0,0,0,0\n";
    let out = run_replay(&dir, Some(text));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (_, rows) = parse_output(&dir.join("tau.csv"));
    assert_eq!(rows.len(), 3);
    assert_eq!(&rows[1][1..7], &[0.0; 6]);
    assert_eq!(rows[1][7] as u32, status::REJECTED_NON_FINITE);
    assert_eq!(rows[2][7] as u32 & status::REJECTED_MASK, 0);
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 rejected"));
}

#[test]
fn a_wrong_header_is_refused_with_the_expected_one() {
    let dir = scratch_dir("replay_header");
    let out = run_replay(&dir, Some("time,a,b\n0,0,0\n"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("expected exactly t,q1,q2,q3,q4,q5,q6"), "{err}");
}

#[test]
fn a_cell_that_is_not_a_number_is_refused_with_its_line() {
    let dir = scratch_dir("replay_cell");
    let out = run_replay(&dir, Some("t,q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0,0\n0.001,0,zero,0,0,0,0\n"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("input line 3: q2 = \"zero\" is not a number"), "{err}");
}

#[test]
fn a_first_sample_outside_the_funnel_is_refused_naming_the_joint() {
    let dir = scratch_dir("replay_start");
    let out = run_replay(&dir, Some("t,q1,q2,q3,q4,q5,q6\n0,0,0,0,0,2.5,0\n"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("joint 5: initial angle error"), "{err}");
}

/// `--config` is the older name of `--scenario`, still accepted.
#[test]
fn a_missing_config_is_refused_with_its_path() {
    let dir = scratch_dir("replay_config");
    let out = Command::new(binary("controller", "controller"))
        .args(["replay", "--config", "/nonexistent/s9.toml", "--input", "q.csv", "--output", "tau.csv"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read scenario file /nonexistent/s9.toml"));
}

/// `controller replay` with explicit paths, run from `dir`.
fn replay_paths(dir: &Path, input: &Path, output: &Path) -> std::process::Output {
    replay_command(input, output).current_dir(dir).output().expect("spawn controller")
}

fn replay_command(input: &Path, output: &Path) -> Command {
    let mut cmd = Command::new(binary("controller", "controller"));
    cmd.arg("replay").arg("--scenario").arg(s1_path()).arg("--input").arg(input).arg("--output").arg(output);
    cmd
}

/// The names in `dir`, sorted: what a failed replay must not add to.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// A valid log of `rows` samples whose line `bad_line` (1-based, the header is line 1) has a cell
/// that is not a number.
fn log_with_bad_cell_at(rows: usize, bad_line: usize) -> String {
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6\n");
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        if k + 2 == bad_line {
            text.push_str(&format!("{t},0,0,oops,0,0,0\n"));
        } else {
            text.push_str(&format!("{t},0,0,0,0,0,0\n"));
        }
    }
    text
}

#[test]
fn replay_refuses_an_output_path_that_is_the_input() {
    let dir = scratch_dir("replay_same_file");
    let input = dir.join("q.csv");
    write_log(&input, 50);
    std::fs::create_dir(dir.join("sub")).unwrap();
    std::os::unix::fs::symlink(&input, dir.join("link.csv")).unwrap();
    std::fs::hard_link(&input, dir.join("hard.csv")).unwrap();
    let original = std::fs::read(&input).unwrap();
    let before = listing(&dir);
    // The same path, the same path spelt differently, a symlink to it, a hard link to it, and the
    // input given through the symlink with the real path as the output.
    let cases: [(&str, &str); 5] = [
        ("q.csv", "q.csv"),
        ("q.csv", "sub/../q.csv"),
        ("q.csv", "link.csv"),
        ("q.csv", "hard.csv"),
        ("link.csv", "q.csv"),
    ];
    for (input_arg, output_arg) in cases {
        let out = replay_paths(&dir, Path::new(input_arg), Path::new(output_arg));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{input_arg} -> {output_arg}: {err}");
        assert!(err.contains("is the same file as --input"), "{input_arg} -> {output_arg}: {err}");
        assert!(err.contains(output_arg) && err.contains(input_arg), "{err}");
        assert!(std::fs::read(&input).unwrap() == original, "{input_arg} -> {output_arg}: input changed");
        assert_eq!(listing(&dir), before, "{input_arg} -> {output_arg}: files appeared");
    }
}

#[test]
fn replay_refuses_an_output_path_that_is_the_scenario_file() {
    let dir = scratch_dir("replay_output_is_config");
    let config = dir.join("s1.toml");
    std::fs::copy(s1_path(), &config).unwrap();
    write_log(&dir.join("q.csv"), 50);
    let original = std::fs::read(&config).unwrap();
    let out = Command::new(binary("controller", "controller"))
        .args(["replay", "--scenario", "s1.toml", "--input", "q.csv", "--output", "./s1.toml"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("is the same file as --config"), "{err}");
    assert!(std::fs::read(&config).unwrap() == original, "the scenario file changed");
}

#[test]
fn replay_leaves_no_output_behind_when_a_cell_at_line_502_is_bad() {
    let dir = scratch_dir("replay_no_partial_output");
    let input = dir.join("q.csv");
    std::fs::write(&input, log_with_bad_cell_at(1000, 502)).unwrap();
    let before = listing(&dir);
    let out = replay_paths(&dir, &input, &dir.join("tau.csv"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("input line 502: q3 = \"oops\" is not a number"), "{err}");
    assert_eq!(listing(&dir), before, "no output and no temporary file may be left behind");
}

#[test]
fn replay_leaves_an_existing_output_byte_identical_when_it_fails() {
    let dir = scratch_dir("replay_keeps_old_output");
    let output = dir.join("tau.csv");
    let old = b"t,tau1,tau2,tau3,tau4,tau5,tau6,status\n0,1,2,3,4,5,6,0\n".to_vec();
    std::fs::write(&output, &old).unwrap();
    let bad_cell = dir.join("bad_cell.csv");
    std::fs::write(&bad_cell, log_with_bad_cell_at(1000, 502)).unwrap();
    let bad_header = dir.join("bad_header.csv");
    std::fs::write(&bad_header, "time,a,b\n0,0,0\n").unwrap();
    let not_a_file = dir.join("a_folder");
    std::fs::create_dir(&not_a_file).unwrap();
    let before = listing(&dir);
    for (input, expected) in [
        (&bad_cell, "input line 502"),
        (&bad_header, "expected exactly t,q1,q2,q3,q4,q5,q6"),
        (&not_a_file, "input line 1"), // reading a folder is an I/O error
    ] {
        let out = replay_paths(&dir, input, &output);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(expected), "{err}");
        assert!(std::fs::read(&output).unwrap() == old, "{}: the old output changed", input.display());
        assert_eq!(listing(&dir), before, "{}: files appeared", input.display());
    }
}

#[test]
fn replay_leaves_no_partial_output_when_writing_fails() {
    use std::os::unix::process::CommandExt;
    let dir = scratch_dir("replay_write_error");
    let input = dir.join("q.csv");
    write_log(&input, 3000);
    let output = dir.join("tau.csv");
    let old = b"previous result\n".to_vec();
    std::fs::write(&output, &old).unwrap();
    let before = listing(&dir);
    let mut cmd = replay_command(&input, &output);
    // A 4 KiB file-size limit (RLIMIT_FSIZE) with SIGXFSZ ignored: writing past it fails with
    // EFBIG, an I/O error in the middle of the output.
    // SAFETY: setrlimit and signal are async-signal-safe; nothing is allocated between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let limit = libc::rlimit { rlim_cur: 4096, rlim_max: 4096 };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot write output"), "{err}");
    assert!(std::fs::read(&output).unwrap() == old, "the old output changed");
    assert_eq!(listing(&dir), before, "files appeared");
}

#[test]
fn replay_replaces_an_existing_output_only_on_success() {
    let dir = scratch_dir("replay_replaces_output");
    let input = dir.join("q.csv");
    let samples = write_log(&input, 100);
    let output = dir.join("tau.csv");
    std::fs::write(&output, "stale\n").unwrap();
    let out = replay_paths(&dir, &input, &output);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = parse_output(&output);
    assert_eq!(header, "t,tau1,tau2,tau3,tau4,tau5,tau6,status");
    assert_eq!(rows.len(), samples.len());
    assert_eq!(listing(&dir), ["q.csv", "tau.csv"], "no temporary file is left behind");
}

#[test]
fn replay_from_a_run_folder_reproduces_the_runs_torques_bit_for_bit() {
    let dir = scratch_dir("replay_from_run");
    let run = dir.join("run");
    lockstep_s1_run(&run, "5");
    // A launch folder of one pair and the pair's own folder name the same telemetry.
    for folder in [run.clone(), run.join("pair0")] {
        let output = dir.join("tau.csv");
        let replay = Command::new(binary("controller", "controller"))
            .args(["replay", "--scenario"])
            .arg(s1_path())
            .arg("--from-run")
            .arg(&folder)
            .arg("--output")
            .arg(&output)
            .output()
            .unwrap();
        assert!(replay.status.success(), "{}", String::from_utf8_lossy(&replay.stderr));
        // The torques the run's controller logged, and the replay's, as f64 bit patterns.
        let mut logged = csv::Reader::from_path(run.join("pair0/controller.csv")).unwrap();
        let header = logged.headers().unwrap().clone();
        let column = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (t, tau): (usize, Vec<usize>) = (column("t_s"), (1..=6).map(|i| column(&format!("tau_{i}"))).collect());
        let logged: Vec<Vec<u64>> = logged
            .records()
            .map(|r| {
                let r = r.unwrap();
                std::iter::once(t).chain(tau.iter().copied()).map(|c| r[c].parse::<f64>().unwrap().to_bits()).collect()
            })
            .collect();
        let (_, replayed) = parse_output(&output);
        assert_eq!(logged.len(), 5000, "5 s at 1 kHz");
        assert_eq!(replayed.len(), logged.len(), "one replayed row per logged step");
        for (k, (a, b)) in logged.iter().zip(&replayed).enumerate() {
            let b: Vec<u64> = b[..7].iter().map(|v| v.to_bits()).collect();
            assert_eq!(a, &b, "row {k} of {}: the run's t and torques differ from the replay's", folder.display());
        }
    }
}

#[test]
fn replay_from_a_folder_without_one_runs_telemetry_says_what_it_found() {
    let dir = scratch_dir("replay_from_run_refused");
    std::fs::create_dir_all(dir.join("two/pair0")).unwrap();
    std::fs::create_dir_all(dir.join("two/pair1")).unwrap();
    std::fs::write(dir.join("two/pair0/telemetry.csv"), "t_s\n").unwrap();
    std::fs::write(dir.join("two/pair1/telemetry.csv"), "t_s\n").unwrap();
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    for (folder, expected) in [
        ("empty", "no telemetry.csv in it or in a folder of it"),
        ("two", "it holds 2 pairs (pair0, pair1); give one of their folders"),
        ("missing", "not a folder"),
    ] {
        let out = Command::new(binary("controller", "controller"))
            .args(["replay", "--scenario"])
            .arg(s1_path())
            .arg("--from-run")
            .arg(dir.join(folder))
            .arg("--output")
            .arg(dir.join("tau.csv"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected), "{folder}: {stderr}");
        assert!(!dir.join("tau.csv").exists(), "no output on a refusal");
    }
}
