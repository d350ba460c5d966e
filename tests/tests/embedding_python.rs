//! The Python package's own tests (`controller/python/tests/`, pytest), run by `cargo test` so
//! that one command runs every test. The package is built and installed the way a user does it,
//! `pip install ./controller/python` (maturin through pip), into the tests' virtual environment
//! under the target directory, with maturin 1.16, numpy, pytest and mypy from PyPI.

use std::process::Command;
use tests::python::{run_ok, venv_with};
use tests::{binary, workspace_root};

#[test]
fn the_python_package_installs_with_pip_and_its_tests_pass() {
    let python = venv_with(&["maturin>=1.16,<1.17", "numpy", "pytest", "mypy"]);
    // The package, built from this checkout as a user builds it (rebuilt when the sources change).
    run_ok(
        Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--force-reinstall", "--no-deps"])
            .arg(workspace_root().join("controller/python")),
        "pip install ./controller/python",
    );
    // The pytest fixture runs the pair and `controller replay`: give it this test run's binaries.
    let bin_dir = binary("controller", "controller").parent().expect("bin dir").to_owned();
    binary("plant", "plant");
    binary("bench", "launch");
    run_ok(
        Command::new(&python)
            .current_dir(workspace_root())
            .env_remove("CARGO")
            .env("SPACE_ARM_BIN_DIR", &bin_dir)
            .args(["-m", "pytest", "-q", "controller/python/tests"]),
        "pytest controller/python/tests",
    );
}
