//! The controller's C ABI from C and C++: the examples in `controller/c-api/examples/` are
//! compiled against the committed headers and the static library, with warnings as errors, and
//! run. The C replay of a lockstep S1 run's folder must give the torques and status bits of
//! `controller replay`, bit for bit; the C++ example's `update()` must not allocate; bad input
//! must get the Rust answers.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use tests::{binary, lockstep_s1_run, replay_output_bits, scratch_dir, workspace_root};

/// The static library, built with the same cargo and profile as this test.
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe.parent().and_then(Path::parent).expect("target/<profile>/deps").to_owned();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut build = Command::new(cargo);
    build.current_dir(workspace_root()).args(["build", "--quiet", "-p", "space-arm-controller-c", "--lib"]);
    if profile_dir.file_name().is_some_and(|p| p == "release") {
        build.arg("--release");
    }
    assert!(build.status().expect("run cargo").success(), "building the C ABI library failed");
    profile_dir.join("libspace_arm_controller.a")
}

/// Compiles `sources` (C or C++ by `compiler`) into `out` against the headers and the library.
fn compile(compiler: &str, standard: &str, sources: &[PathBuf], out: &Path) {
    let root = workspace_root();
    let output = Command::new(compiler)
        .args([standard, "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1"])
        .arg(format!("-I{}", root.join("ipc-types/include").display()))
        .arg(format!("-I{}", root.join("controller/c-api/include").display()))
        .args(sources)
        .arg(library())
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(out)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(output.status.success(), "{compiler} failed:\n{}", String::from_utf8_lossy(&output.stderr));
}

fn library() -> &'static Path {
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY.get_or_init(static_library)
}

fn example(path: &str) -> PathBuf {
    workspace_root().join("controller/c-api/examples").join(path)
}

/// `controller replay` of `input` (a CSV, or a run folder with `--from-run`) with `config` into
/// `output`.
fn cli_replay(config: &Path, input: &Path, output: &Path) -> std::process::Output {
    let option = if input.is_dir() { "--from-run" } else { "--input" };
    Command::new(binary("controller", "controller"))
        .arg("replay")
        .arg("--scenario")
        .arg(config)
        .arg(option)
        .arg(input)
        .arg("--output")
        .arg(output)
        .output()
        .unwrap()
}

#[test]
fn the_c_replay_of_s1_is_bit_identical_to_controller_replay() {
    let dir = scratch_dir("embedding_c_replay");
    // S1's first 10 s (the whole 40 s are replayed through the installed package in
    // `copy_paste_routes.rs`).
    let input = dir.join("run");
    lockstep_s1_run(&input, "10");
    let s1 = workspace_root().join("scenarios/s1.toml");
    let cli = cli_replay(&s1, &input, &dir.join("tau_cli.csv"));
    assert!(cli.status.success(), "{}", String::from_utf8_lossy(&cli.stderr));

    let program = dir.join("replay");
    compile("cc", "-std=c99", &[example("c/replay.c")], &program);
    let out = Command::new(&program).arg(&s1).arg(&input).arg(dir.join("tau_c.csv")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let (from_cli, from_c) = (replay_output_bits(&dir.join("tau_cli.csv")), replay_output_bits(&dir.join("tau_c.csv")));
    assert_eq!(from_cli.len(), 10_000, "10 s at 1 kHz");
    assert_eq!(from_c.len(), from_cli.len());
    for (k, (a, b)) in from_cli.iter().zip(&from_c).enumerate() {
        assert_eq!(a, b, "row {k}: controller replay and the C ABI differ");
    }
}

#[test]
fn bad_input_through_the_c_abi_gets_the_rust_answers_and_never_a_crash() {
    let dir = scratch_dir("embedding_c_bad_input");
    let s1 = workspace_root().join("scenarios/s1.toml");
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(&s1).unwrap();
    assert!(text.contains("delta = 0.9"));
    std::fs::write(&bad, text.replacen("delta = 0.9", "delta = 1.5", 1)).unwrap();
    // The command's message for the same configuration.
    std::fs::write(dir.join("q.csv"), "t,q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0,0\n").unwrap();
    let cli = cli_replay(&bad, &dir.join("q.csv"), &dir.join("out.csv"));
    let cli_message = String::from_utf8_lossy(&cli.stderr).trim().strip_prefix("error: ").unwrap().to_owned();

    let program = dir.join("abi_checks");
    compile("cc", "-std=c99", &[example("c/abi_checks.c")], &program);
    let out = Command::new(&program).arg(&s1).arg(&bad).output().unwrap();
    assert!(out.status.success(), "the checks crashed: {out:?}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let value = |key: &str| -> String {
        let line =
            stdout.lines().find(|l| l.starts_with(&format!("{key}="))).unwrap_or_else(|| panic!("{key}: {stdout}"));
        line[key.len() + 1..].to_owned()
    };
    use ipc_types::status;
    use space_arm_controller::{
        SPACE_ARM_CALL_FAILED as FAILED, SPACE_ARM_CALL_NULL_ARGUMENT as NULL, SPACE_ARM_CALL_WRONG_LENGTH as LENGTH,
        SpaceArmResult,
    };
    assert_eq!(value("invalid_config_message"), cli_message, "the C ABI and the command disagree");
    assert_eq!(value("invalid_config_result"), format!("{} handle_is_null=1", SpaceArmResult::InvalidConfig as i32));
    let null = SpaceArmResult::NullArgument as i32;
    for key in ["null_toml_result", "null_out_result", "null_params_result", "null_handle_start_result"] {
        assert_eq!(value(key), null.to_string(), "{key}");
    }
    assert_eq!(value("null_handle_reset_result"), format!("{null} joints=0"));
    assert_eq!(value("null_handle_diagnostics_result"), null.to_string());
    assert_eq!(value("null_handle_step_status"), format!("{} tau0=0", FAILED | NULL));
    assert_eq!(value("good_result"), "0 joints=6");
    assert_eq!(value("short_tau_status"), format!("{} tau0=0", FAILED | LENGTH));
    assert_eq!(value("short_q_status"), (FAILED | LENGTH).to_string());
    assert_eq!(value("null_q_status"), (FAILED | NULL).to_string());
    // NaN: the safe output and REJECTED_NON_FINITE, exactly as the Rust step answers.
    let mut law = controller::ControllerScenario::from_file(&s1).unwrap().build().unwrap();
    law.start(0.0, &[0.0; 6]).unwrap();
    let rust = law.step(0.001, &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(rust.status.0, status::REJECTED_NON_FINITE);
    assert_eq!(value("nan_status"), format!("{} tau_all_zero=1", rust.status.0));
    assert_eq!(value("diagnostics_result"), "0 steps=1 rejections=1", "refused calls did not step the law");
}

#[test]
fn the_cpp_ros2_style_update_never_allocates_and_holds_its_toy_plant_in_the_funnel() {
    let dir = scratch_dir("embedding_cpp");
    let object = dir.join("count_malloc.o");
    let cc = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-c"])
        .arg(workspace_root().join("tests/c/count_malloc.c"))
        .arg("-o")
        .arg(&object)
        .output()
        .unwrap();
    assert!(cc.status.success(), "{}", String::from_utf8_lossy(&cc.stderr));
    let program = dir.join("ros2_style_controller");
    compile("c++", "-std=c++17", &[example("cpp/ros2_style_controller.cpp"), object], &program);
    let out = Command::new(&program).arg(workspace_root().join("scenarios/s1.toml")).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let number = |key: &str| -> f64 {
        let line = stdout.lines().find(|l| l.starts_with(key)).unwrap_or_else(|| panic!("{key}: {stdout}"));
        line[key.len()..].split_whitespace().next().unwrap().parse().unwrap()
    };
    assert_eq!(number("update calls:"), 25_000.0);
    assert!(number("configure allocations:") > 0.0, "the counting malloc counts nothing: {stdout}");
    assert_eq!(number("update allocations:"), 0.0, "update() allocated: {stdout}");
    assert_eq!(number("update errors:"), 0.0);
    assert_eq!(number("rejected samples:"), 0.0);
    // A plant the law does not know, held inside the steady-state funnel after T = 20 s.
    assert!(number("final max |q~|:") < 0.01, "{stdout}");
}
