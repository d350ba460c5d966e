//! The examples run and print what they claim: every joint's final error is inside its steady
//! bound, read back from the printed numbers (not from the examples' own verdicts alone).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The newest modification time of the files an example binary is built from.
fn newest_source_time() -> std::time::SystemTime {
    fn walk(dir: &Path, newest: &mut std::time::SystemTime) {
        for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, newest);
            } else if let Ok(modified) = entry.metadata().and_then(|m| m.modified()) {
                *newest = (*newest).max(modified);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut newest = std::time::SystemTime::UNIX_EPOCH;
    walk(&root.join("src"), &mut newest);
    walk(&root.join("examples"), &mut newest);
    newest
}

/// `target/<profile>/examples/<name>`, built with this test's cargo when missing or stale (`cargo
/// test` builds the examples, but `cargo test --test examples` alone does not).
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe.parent().and_then(Path::parent).expect("test runs from target/<profile>/deps");
    let path = profile_dir.join("examples").join(name);
    let fresh = std::fs::metadata(&path).and_then(|m| m.modified()).is_ok_and(|built| built >= newest_source_time());
    if !fresh {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        // The examples need no feature: the law alone builds fastest.
        cmd.args(["build", "--quiet", "-p", "controller", "--no-default-features", "--example", name]);
        if profile_dir.file_name().is_some_and(|p| p == "release") {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("run cargo build");
        assert!(status.success(), "cargo build -p controller --example {name} failed");
    }
    path
}

/// Runs an example and returns its standard output, failing on a non-zero exit.
fn run(name: &str) -> String {
    let out = Command::new(example(name)).output().expect("spawn example");
    assert!(out.status.success(), "{name} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The number printed right after `key` in `line`, e.g. `number_after("a = 1.5 rad", "a = ")`.
fn number_after(line: &str, key: &str) -> f64 {
    let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key:?} not in {line:?}")) + key.len()..];
    let token = rest.split([' ', ',']).next().unwrap_or_default();
    token.parse().unwrap_or_else(|_| panic!("{token:?} after {key:?} is not a number in {line:?}"))
}

/// The lines of `output` reporting one joint, checked to be joints 1‥`joints` in order.
fn joint_lines(output: &str, joints: usize) -> Vec<&str> {
    let lines: Vec<&str> = output.lines().filter(|l| l.starts_with("joint ")).collect();
    assert_eq!(lines.len(), joints, "{output}");
    for (i, line) in lines.iter().enumerate() {
        assert!(line.starts_with(&format!("joint {}:", i + 1)), "{line}");
    }
    lines
}

#[test]
fn embed_ptppc_brings_every_joint_inside_its_steady_bound_without_leaving_its_funnel() {
    let output = run("embed_ptppc");
    for line in joint_lines(&output, 6) {
        let (error, bound) = (number_after(line, "|q~| = "), number_after(line, "steady bound "));
        assert!(error.is_finite() && error < bound, "{line}");
        assert!(line.ends_with("inside its funnel throughout: yes"), "{line}");
    }
    assert!(output.contains("funnel clamps: 0,"), "{output}");
}

#[test]
fn seven_joints_settles_every_joint_inside_its_steady_bound_from_t_on() {
    let output = run("seven_joints");
    assert!(output.starts_with("PTPPC, 7 joints"), "{output}");
    for line in joint_lines(&output, 7) {
        let bound = number_after(line, "steady bound ");
        let (last, worst) = (number_after(line, "final |q~| = "), number_after(line, "worst after T = "));
        assert!(last <= worst && worst < bound, "{line}");
        assert!(line.ends_with(": settled"), "{line}");
    }
}
