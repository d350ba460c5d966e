//! Running a scenario in lockstep through the real pair (the `launch` binary) from another tool.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `launch` binary beside the running executable, built first when started by cargo.
pub fn launcher() -> Result<PathBuf, bench::sibling_binaries::SiblingError> {
    let mut paths = bench::sibling_binaries::beside_this_executable(&[("bench", "launch")])?;
    Ok(paths.remove(0))
}

/// Why a lockstep run of a scenario gave no run folder.
#[derive(Debug, thiserror::Error)]
pub enum LockstepError {
    /// The launcher could not be started (no such file, not executable, …).
    #[error("cannot run the launcher {}: {source}", launcher.display())]
    Start {
        /// The launcher given.
        launcher: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The launcher ran and ended with a failure; its standard error says why.
    #[error("{}: the launcher failed:\n{stderr}", scenario.display())]
    Failed {
        /// The scenario it ran.
        scenario: PathBuf,
        /// What the launcher wrote on standard error.
        stderr: String,
    },
}

/// Runs `scenario` in lockstep into `out` (one pair) and returns the pair's run folder.
pub fn run(launcher: &Path, scenario: &Path, out: &Path) -> Result<PathBuf, LockstepError> {
    let _ = std::fs::remove_dir_all(out);
    let output = Command::new(launcher)
        .arg(scenario)
        .args(["--lockstep", "--no-progress"])
        .arg("--out")
        .arg(out)
        .output()
        .map_err(|source| LockstepError::Start { launcher: launcher.to_path_buf(), source })?;
    if !output.status.success() {
        return Err(LockstepError::Failed {
            scenario: scenario.to_path_buf(),
            stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        });
    }
    Ok(out.join("pair0"))
}
