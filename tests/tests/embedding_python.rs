//! The Python package as a user gets it, by the routes of `docs/embedding.md` and
//! `controller/python/README.md`, run exactly as written (see [`tests::doc_routes`]): the abi3
//! wheel built once with maturin, installed into a fresh virtual environment on a `PATH` without
//! cargo, rustc or rustup, and then the package's own tests (pytest), a run folder replayed in
//! Python bit for bit, and the documented benchmark commands, all with that environment's Python.

use std::ffi::OsString;
use std::path::Path;
use std::process::Command;
use tests::doc_routes::{Sandbox, block, run_block};
use tests::workspace_root;

const ROUTES: &str = "docs/embedding.md";
const PACKAGE_README: &str = "controller/python/README.md";

/// `cmd` as in a shell where the virtual environment `venv` is active: its `bin` first on `PATH`.
fn activated<'a>(cmd: &'a mut Command, venv: &Path) -> &'a mut Command {
    let path = cmd.get_envs().find(|(k, _)| *k == "PATH").and_then(|(_, v)| v.map(OsString::from));
    let path = path.unwrap_or_else(|| std::env::var_os("PATH").unwrap_or_default());
    let dirs = std::iter::once(venv.join("bin")).chain(std::env::split_paths(&path));
    cmd.env("PATH", std::env::join_paths(dirs).expect("PATH entries")).env("VIRTUAL_ENV", venv)
}

#[test]
fn the_wheel_installs_without_rust_and_the_packages_tests_and_examples_pass() {
    let sandbox = Sandbox::new("python");
    run_block(&mut sandbox.command(&block(ROUTES, "python-wheel")), "python-wheel");
    let wheels: Vec<String> = std::fs::read_dir(sandbox.path("wheels"))
        .expect("maturin wrote no wheels folder")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        wheels.len() == 1 && wheels[0].starts_with("space_arm_controller-") && wheels[0].contains("-abi3-"),
        "expected one abi3 wheel: {wheels:?}"
    );

    // The machine without Rust: nothing there can build the package from source.
    let no_rust = run_block(&mut sandbox.command_without_rust("command -v cargo rustc rustup || true"), "no Rust");
    assert!(
        no_rust.stdout.is_empty(),
        "cargo, rustc or rustup still on PATH: {}",
        String::from_utf8_lossy(&no_rust.stdout)
    );
    let install = run_block(&mut sandbox.command_without_rust(&block(ROUTES, "python-install")), "python-install");
    let printed = String::from_utf8_lossy(&install.stdout);
    let version = printed.lines().last().unwrap_or_default();
    assert_eq!(version, format!("{} ptppc", env!("CARGO_PKG_VERSION")), "the installed package's version and law");

    // A lockstep run (the routes' own block, which builds the release binaries on the way).
    run_block(&mut sandbox.command(&block(ROUTES, "run-to-replay")), "run-to-replay");
    // The package's tests run the pair and `controller replay`: the release binaries just built.
    let venv = sandbox.path(".venvs/space-arm");
    let bin_dir = workspace_root().join("target/release");
    let mut tests = sandbox.command_without_rust(&block(PACKAGE_README, "python-tests"));
    run_block(activated(&mut tests, &venv).env("SPACE_ARM_BIN_DIR", &bin_dir), "python-tests");
    for name in ["python-bench", "python-timeit"] {
        run_block(activated(&mut sandbox.command_without_rust(&block(PACKAGE_README, name)), &venv), name);
    }

    // The run replayed by the README's Python lines: the last torque they print is the run's
    // controller's, bit for bit.
    let snippet = block(PACKAGE_README, "python-replay-run");
    let mut python = sandbox.command_without_rust("exec python -c \"$SNIPPET\"");
    let replayed = run_block(activated(&mut python, &venv).env("SNIPPET", &snippet), "python-replay-run");
    let printed = String::from_utf8_lossy(&replayed.stdout);
    let (count, last) = printed.trim().split_once(" samples; last torque ").unwrap_or_else(|| panic!("{printed}"));
    assert_eq!(count, "40000", "{printed}");
    let from_python: Vec<u64> =
        last.trim_matches(['[', ']']).split(", ").map(|c| c.parse::<f64>().unwrap().to_bits()).collect();
    let mut logged = csv::Reader::from_path(sandbox.path("runs/s1/pair0/controller.csv")).unwrap();
    let header = logged.headers().unwrap().clone();
    let last_row = logged.records().last().unwrap().unwrap();
    let from_run: Vec<u64> = (1..=6)
        .map(|i| {
            let column = header.iter().position(|h| h == format!("tau_{i}")).unwrap();
            last_row[column].parse::<f64>().unwrap().to_bits()
        })
        .collect();
    assert_eq!(from_python, from_run, "the Python replay's last torque is not the run's");
    let _ = std::fs::remove_dir_all(&sandbox.home);
}
