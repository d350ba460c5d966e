//! Running a scenario in lockstep through the real pair (the `launch` binary) from another tool.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `launch` binary beside the running executable, built first when started by cargo.
pub fn launcher() -> Result<PathBuf, bench::sibling_binaries::SiblingError> {
    let mut paths = bench::sibling_binaries::beside_this_executable(&[("bench", "launch")])?;
    Ok(paths.remove(0))
}

/// Runs `scenario` in lockstep into `out` (one pair) and returns the pair's run folder.
pub fn run(launcher: &Path, scenario: &Path, out: &Path) -> Result<PathBuf, String> {
    let _ = std::fs::remove_dir_all(out);
    let output = Command::new(launcher)
        .arg(scenario)
        .args(["--lockstep", "--no-progress"])
        .arg("--out")
        .arg(out)
        .output()
        .map_err(|e| format!("cannot run the launcher: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "{}: the launcher failed:\n{}",
            scenario.display(),
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    Ok(out.join("pair0"))
}
