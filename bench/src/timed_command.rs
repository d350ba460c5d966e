//! The benchmarks' way to time a whole command: wall clock from spawn to exit, run from the
//! workspace's root with its output discarded.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// The workspace's root, where the scenario paths the benchmarks give are relative to.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace").to_owned()
}

/// Runs `program` with `args` from the workspace root, output discarded (and `CARGO` removed
/// from its environment, so that the launcher finds its sibling binaries as a user's would);
/// returns its wall time, s. Panics, failing the benchmark, if it cannot start or fails.
pub fn timed(program: &Path, args: &[&str]) -> f64 {
    run(program, args, false).0
}

/// [`timed`], keeping what the program printed on its standard output.
pub fn timed_with_output(program: &Path, args: &[&str]) -> (f64, String) {
    run(program, args, true)
}

fn run(program: &Path, args: &[&str], keep_stdout: bool) -> (f64, String) {
    let started = Instant::now();
    let child = Command::new(program)
        .args(args)
        .current_dir(workspace_root())
        .env_remove("CARGO")
        .stdout(if keep_stdout { Stdio::piped() } else { Stdio::null() })
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", program.display()));
    let output = child.wait_with_output().unwrap_or_else(|e| panic!("cannot wait for {}: {e}", program.display()));
    let seconds = started.elapsed().as_secs_f64();
    assert!(output.status.success(), "{} {args:?} failed: {}", program.display(), output.status);
    (seconds, String::from_utf8_lossy(&output.stdout).into_owned())
}
