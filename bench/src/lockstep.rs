//! Running a scenario in lockstep through the real pair (the `launch` binary) from another tool.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `launch` binary beside the running executable.
pub fn launcher() -> Result<PathBuf, String> {
    let path = std::env::current_exe().map_err(|e| e.to_string())?.with_file_name("launch");
    if path.exists() {
        Ok(path)
    } else {
        Err(format!("cannot find the launcher at {}; build the workspace first", path.display()))
    }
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
