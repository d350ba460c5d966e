//! The Python package's own tests (`controller/python/tests/`, pytest), run by `cargo test` so
//! that one command runs every test. The package is built and installed the way a user does it,
//! `pip install ./controller/python` (maturin through pip), into a virtual environment under the
//! target directory, created on first use with maturin 1.16, numpy and pytest from PyPI.

use std::path::{Path, PathBuf};
use std::process::Command;
use tests::{binary, workspace_root};

/// The virtual environment's folder under target/.
fn venv_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent().and_then(Path::parent).and_then(Path::parent).expect("target/").join("python-venv")
}

fn run(cmd: &mut Command, what: &str) {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    assert!(
        out.status.success(),
        "{what} failed:\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_python_package_installs_with_pip_and_its_tests_pass() {
    let venv = venv_dir();
    let python = venv.join("bin/python");
    if !python.exists() {
        run(Command::new("python3").args(["-m", "venv"]).arg(&venv), "python3 -m venv");
    }
    let pip = |args: &[&str]| {
        let mut cmd = Command::new(&python);
        cmd.args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"]).args(args);
        cmd
    };
    run(&mut pip(&["maturin>=1.16,<1.17", "numpy", "pytest", "mypy"]), "pip install maturin numpy pytest mypy");
    // The package, built from this checkout as a user builds it (rebuilt when the sources change).
    run(
        pip(&["--force-reinstall", "--no-deps"]).arg(workspace_root().join("controller/python")),
        "pip install ./controller/python",
    );
    // The pytest fixture runs the pair and `controller replay`: give it this test run's binaries.
    let bin_dir = binary("controller", "controller").parent().expect("bin dir").to_owned();
    binary("plant", "plant");
    binary("bench", "launch");
    run(
        Command::new(&python).current_dir(workspace_root()).env("SPACE_ARM_BIN_DIR", &bin_dir).args([
            "-m",
            "pytest",
            "-q",
            "controller/python/tests",
        ]),
        "pytest controller/python/tests",
    );
}
