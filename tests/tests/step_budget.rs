//! The step's worst-case instruction count, per law and joint count, stays within 5 % of the
//! figures committed in `bench/step-budget.json`: a change that lengthens the worst path (more
//! Newton iterations allowed, a costlier branch) fails here. Counted by callgrind, so the test is
//! deterministic (instructions, not time); it counts the release build, the one users run.

use std::path::PathBuf;
use std::process::Command;
use tests::workspace_root;

/// The release build of `step_budget`, built now with the cargo running this test.
fn release_step_budget() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> → target/
    let target = exe.parent().and_then(|p| p.parent()).and_then(|p| p.parent()).expect("target/<profile>/deps");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(workspace_root())
        .args(["build", "--release", "--quiet", "-p", "bench", "--bin", "step_budget"])
        .status()
        .expect("run cargo build");
    assert!(status.success(), "cargo build --release -p bench --bin step_budget failed");
    target.join("release/step_budget")
}

#[test]
fn the_worst_step_stays_within_its_committed_instruction_budget() {
    if Command::new("valgrind").arg("--version").output().is_err() {
        eprintln!(
            "skipped: valgrind is not installed (Debian: apt-get install valgrind), so the step's instruction budget is not checked"
        );
        return;
    }
    let output = Command::new(release_step_budget())
        .current_dir(workspace_root())
        .args(["--check", "bench/step-budget.json"])
        .output()
        .expect("run step_budget");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let all = format!("{}\nstdout:\n{stdout}\nstderr:\n{}", output.status, String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "{all}");
    assert!(stdout.contains("check: every worst count is within 5 % of bench/step-budget.json"), "{all}");
    // Every law and joint count was counted, each over the same inputs.
    for key in ["ptppc", "traditional_ppc"] {
        for joints in [1, 6, 8] {
            let row = stdout.lines().find(|l| {
                let mut w = l.split_whitespace();
                w.next() == Some(key) && w.next() == Some(&joints.to_string())
            });
            assert!(row.is_some(), "no row for {key} with {joints} joints in\n{all}");
        }
    }
}
