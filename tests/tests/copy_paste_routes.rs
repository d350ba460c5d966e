//! The embedding routes of `docs/embedding.md`, run exactly as written (see
//! [`tests::doc_routes`]): the C/C++ package staged by CMake, a CMake project and a pkg-config
//! line outside the repository that replay a lockstep run bit for bit like `controller replay`,
//! the C++ example built the same way, and the Rust examples. The Python routes are run by
//! `embedding_python.rs`; every shell block of the embedding pages must be run by one of them.

use tests::doc_routes::{Sandbox, block, names, run_block, unmarked_shell_blocks};
use tests::{replay_output_bits, workspace_root};

/// The page with the routes.
const PAGE: &str = "docs/embedding.md";

/// The pages whose every shell block a test runs.
const PAGES: [&str; 2] = [PAGE, "controller/python/README.md"];

/// The blocks run here.
const RUN_HERE: [&str; 6] = ["run-to-replay", "rust-examples", "c-package", "c-cmake", "c-pkg-config", "cpp-cmake"];

/// The blocks `embedding_python.rs` runs.
const RUN_BY_EMBEDDING_PYTHON: [&str; 6] =
    ["python-wheel", "python-install", "python-tests", "python-replay-run", "python-bench", "python-timeit"];

/// The warnings a user's project would do well to turn on, as errors here (CMake takes `CFLAGS`
/// and `CXXFLAGS` from the environment when it configures, so the blocks stay as written).
const WARNINGS: &str = "-Wall -Wextra -Werror -pedantic";

#[test]
fn every_shell_block_of_the_embedding_pages_is_run_by_a_test() {
    for page in PAGES {
        let unmarked = unmarked_shell_blocks(page);
        assert!(
            unmarked.is_empty(),
            "{page}: shell blocks no test runs (mark them <!-- tested: NAME -->): {unmarked:?}"
        );
        for name in names(page) {
            assert!(
                RUN_HERE.contains(&name.as_str()) || RUN_BY_EMBEDDING_PYTHON.contains(&name.as_str()),
                "{page}: the block {name:?} is marked tested but no test runs it"
            );
        }
    }
    let all: Vec<String> = PAGES.iter().flat_map(|page| names(page)).collect();
    for name in RUN_HERE.iter().chain(&RUN_BY_EMBEDDING_PYTHON) {
        assert!(all.iter().any(|n| n == name), "no page has the block {name:?} that a test runs");
    }
}

#[test]
fn the_c_and_cpp_routes_build_outside_the_repository_and_replay_a_run_like_controller_replay() {
    let sandbox = Sandbox::new("c");
    assert!(!sandbox.home.starts_with(workspace_root()), "the routes must run outside the repository");
    for name in ["run-to-replay", "c-package"] {
        run_block(&mut sandbox.command(&block(PAGE, name)), name);
    }
    let prefix = sandbox.path(".local");
    for file in [
        "include/space_arm_controller.h",
        "include/space_arm_ipc.h",
        "include/space_arm_controller.hpp",
        "lib/libspace_arm_controller.so",
        "lib/libspace_arm_controller.a",
        "lib/cmake/space_arm_controller/space_arm_controllerConfig.cmake",
        "lib/cmake/space_arm_controller/space_arm_controllerConfigVersion.cmake",
        "lib/pkgconfig/space_arm_controller.pc",
    ] {
        let path = prefix.join(file);
        let size = std::fs::metadata(&path).unwrap_or_else(|e| panic!("the package lacks {file}: {e}")).len();
        eprintln!("installed {file}: {size} bytes");
    }
    let mut outputs = Vec::new();
    for name in ["c-cmake", "c-pkg-config", "cpp-cmake"] {
        let mut cmd = sandbox.command(&block(PAGE, name));
        cmd.env("CFLAGS", WARNINGS).env("CXXFLAGS", WARNINGS);
        outputs.push(run_block(&mut cmd, name));
    }

    // The C programs load the installed library, not one in the repository.
    for program in ["replay/build/replay", "replay/replay_pc"] {
        let ldd = sandbox.command(&format!("ldd {}", sandbox.path(program).display())).output().unwrap();
        let ldd = String::from_utf8_lossy(&ldd.stdout);
        let line = ldd.lines().find(|l| l.contains("libspace_arm_controller.so")).unwrap_or_else(|| panic!("{ldd}"));
        assert!(line.contains(&prefix.join("lib").display().to_string()), "{program}: {line}");
    }
    // Both C builds replay the run as `controller replay` does, bit for bit.
    let rust = replay_output_bits(&sandbox.path("runs/tau_rust.csv"));
    assert_eq!(rust.len(), 40_000, "S1 is 40 s at 1 kHz");
    for c in ["runs/tau_c.csv", "runs/tau_pkg_config.csv"] {
        let from_c = replay_output_bits(&sandbox.path(c));
        assert_eq!(from_c.len(), rust.len(), "{c}");
        for (k, (a, b)) in rust.iter().zip(&from_c).enumerate() {
            assert_eq!(a, b, "{c} row {k}: controller replay and the installed C ABI differ");
        }
    }
    // The C++ example, linked to the installed static library, holds its toy plant in the funnel.
    let stdout = String::from_utf8_lossy(&outputs[2].stdout);
    let number = |key: &str| -> f64 {
        let line = stdout.lines().find(|l| l.starts_with(key)).unwrap_or_else(|| panic!("{key}: {stdout}"));
        line[key.len()..].split_whitespace().next().unwrap().parse().unwrap()
    };
    assert_eq!(number("update calls:"), 25_000.0, "{stdout}");
    assert_eq!(number("update errors:"), 0.0, "{stdout}");
    assert!(number("final max |q~|:") < 0.01, "{stdout}");
    let _ = std::fs::remove_dir_all(&sandbox.home);
}

#[test]
fn the_rust_route_runs_its_three_examples() {
    let sandbox = Sandbox::new("rust");
    let out = run_block(&mut sandbox.command(&block(PAGE, "rust-examples")), "rust-examples");
    let stdout = String::from_utf8_lossy(&out.stdout);
    // embed_ptppc and seven_joints report every joint; ping_pong its exchanges.
    let joints = stdout.lines().filter(|l| l.starts_with("joint ")).count();
    assert_eq!(joints, 6 + 7, "{stdout}");
    assert!(stdout.contains("ping") || stdout.contains("pong"), "{stdout}");
    let _ = std::fs::remove_dir_all(&sandbox.home);
}
