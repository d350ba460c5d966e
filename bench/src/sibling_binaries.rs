//! Finding the workspace's other binaries (the plant, the controller, the bridge, the launcher)
//! beside the running one, built with the same cargo profile.
//!
//! Started by `cargo run`, a program first brings the binaries it needs up to date with the same
//! cargo (`CARGO` is set), so an edit to another package is never run stale and `cargo run -p
//! paper --bin report` works on a fresh checkout, where `launch` was never built.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Why a binary could not be made ready.
#[derive(Debug, thiserror::Error)]
pub enum SiblingError {
    /// The running executable's own path is unknown.
    #[error("cannot locate this executable: {0}")]
    OwnPath(std::io::Error),
    /// `cargo build` could not be started.
    #[error("cannot run cargo to build {packages}: {source}")]
    Cargo {
        /// The packages it was to build.
        packages: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// `cargo build` failed; its messages went to the terminal.
    #[error("building {packages} failed (see above)")]
    BuildFailed {
        /// The packages it was to build.
        packages: String,
    },
    /// The binary is not there (not started by cargo, and not built).
    #[error("cannot find the {name} binary at {}; build the workspace first (cargo build --release --workspace)", path.display())]
    Missing {
        /// The binary's name.
        name: String,
        /// Where it was looked for.
        path: PathBuf,
    },
}

/// Paths of `binaries` ((package, binary name) each) in the running executable's folder, built
/// first when this process was started by cargo.
pub fn beside_this_executable(binaries: &[(&str, &str)]) -> Result<Vec<PathBuf>, SiblingError> {
    let exe = std::env::current_exe().map_err(SiblingError::OwnPath)?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    if let Some(cargo) = std::env::var_os("CARGO") {
        let packages = binaries.iter().map(|(p, _)| *p).collect::<Vec<_>>().join(", ");
        let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap_or(Path::new("."));
        let mut build = Command::new(cargo);
        build.current_dir(workspace).args(["build", "--quiet"]);
        for (package, name) in binaries {
            build.args(["-p", package, "--bin", name]);
        }
        if dir.file_name().is_some_and(|p| p == "release") {
            build.arg("--release");
        }
        let status = build.status().map_err(|source| SiblingError::Cargo { packages: packages.clone(), source })?;
        if !status.success() {
            return Err(SiblingError::BuildFailed { packages });
        }
    }
    binaries
        .iter()
        .map(|(_, name)| {
            let path = dir.join(name);
            if path.exists() { Ok(path) } else { Err(SiblingError::Missing { name: (*name).to_owned(), path }) }
        })
        .collect()
}
