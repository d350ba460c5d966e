//! `controller replay` on recorded joint-angle logs, run as the real binary.

use controller::{ControlLaw, ControllerScenario};
use ipc_types::status;
use std::path::Path;
use std::process::Command;
use tests::{binary, scratch_dir, workspace_root};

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
        .arg("--config")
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
