//! Every validation rule refuses a bad value with a message naming the key, the value and what is
//! allowed.

use controller::{ConfigError, ControlLaw, ControllerScenario, InitialConditionError, ScenarioFileError};

const S1: &str = include_str!("../../scenarios/s1.toml");

/// S1 with one `key = value` line replaced (the key must appear once, at a line start).
fn s1_with(key: &str, value: &str) -> String {
    let mut found = false;
    let text: Vec<String> = S1
        .lines()
        .map(|line| {
            if line.trim_start().starts_with(&format!("{key} ")) || line.trim_start().starts_with(&format!("{key}=")) {
                found = true;
                format!("{key} = {value}")
            } else {
                line.to_owned()
            }
        })
        .collect();
    assert!(found, "{key} not in s1.toml");
    text.join("\n")
}

fn refused(text: &str) -> (ConfigError, String) {
    let err = ControllerScenario::from_toml_str(text).expect_err("must be refused");
    let msg = err.to_string();
    (err, msg)
}

#[test]
fn the_s1_file_is_accepted() {
    ControllerScenario::from_toml_str(S1).unwrap();
}

#[test]
fn delta_outside_the_open_unit_interval_is_refused() {
    for bad in ["1.0", "0.0", "-0.2", "nan"] {
        let (err, msg) = refused(&s1_with("delta", bad));
        assert!(matches!(err, ConfigError::OutOfRange { ref field, .. } if field == "controller.delta"), "{msg}");
        assert!(msg.contains("controller.delta") && msg.contains("0 < value < 1"), "{msg}");
    }
}

#[test]
fn gamma_outside_the_open_unit_interval_is_refused() {
    let (_, msg) = refused(&s1_with("gamma", "1.5"));
    assert_eq!(msg, "controller.gamma = 1.5 is out of range: allowed 0 < value < 1");
}

#[test]
fn an_initial_width_not_above_the_steady_width_is_refused_naming_the_joint() {
    let (_, msg) = refused(&s1_with("initial", "[1.32, 1.32, 0.005, 1.32, 1.32, 1.32]"));
    assert!(msg.starts_with("controller.funnel_q.initial[3] = 0.005 is out of range"), "{msg}");
    assert!(msg.contains("> controller.funnel_q.steady[3] = 0.01"), "{msg}");
}

#[test]
fn a_non_positive_steady_width_is_refused() {
    let (_, msg) = refused(&s1_with("steady", "0.0"));
    assert_eq!(msg, "controller.funnel_q.steady[1] = 0 is out of range: allowed a finite number > 0");
}

#[test]
fn a_non_positive_gain_k_is_refused_naming_the_joint() {
    let (_, msg) = refused(&s1_with("k", "[3.0, 25.0, 6.0, -8.0, 25.0, 5.0]"));
    assert_eq!(msg, "controller.k[4] = -8 is out of range: allowed a finite number > 0");
}

#[test]
fn xi_not_above_the_largest_decay_rate_is_refused_with_the_bound() {
    let (err, msg) = refused(&s1_with("xi", "0.4"));
    match err {
        ConfigError::XiTooSmall { xi, required } => {
            assert_eq!(xi, 0.4);
            assert!((required - 0.4018).abs() < 5e-4, "{required}");
        }
        other => panic!("{other:?}"),
    }
    assert!(msg.contains("controller.xi = 0.4 must exceed max_t H_q(t) = 0.4018"), "{msg}");
}

#[test]
fn other_positive_quantities_are_checked_too() {
    for (key, value, field) in [
        ("settling_time_s", "0.0", "controller.settling_time_s"),
        ("torque_limit_nm", "-1.0", "controller.torque_limit_nm[1]"),
        ("p0", "0.0", "controller.td.p0[1]"),
        ("s2", "-9.0", "controller.td.s2[1]"),
        ("substeps", "0", "controller.td.substeps"),
    ] {
        let (_, msg) = refused(&s1_with(key, value));
        assert!(msg.starts_with(&format!("{field} = ")), "{key}: {msg}");
        assert!(msg.contains("allowed"), "{key}: {msg}");
    }
}

#[test]
fn a_misspelt_key_and_a_wrong_array_length_are_parse_errors_with_the_location() {
    let (err, msg) = refused(&S1.replace("xi = 0.6", "ksi = 0.6"));
    assert!(matches!(err, ConfigError::Parse { .. }));
    assert!(msg.contains("ksi"), "{msg}");
    let (_, msg) = refused(&s1_with("k", "[3.0, 25.0]"));
    assert!(msg.contains("an array of exactly 6 numbers"), "{msg}");
}

#[test]
fn traditional_ppc_without_its_decay_rate_is_refused() {
    let (err, msg) = refused(&S1.replace("law = \"ptppc\"", "law = \"traditional_ppc\""));
    assert!(matches!(err, ConfigError::Inconsistent { .. }));
    assert!(msg.contains("decay_rate_per_s"), "{msg}");
}

#[test]
fn a_set_point_needs_exactly_one_of_radians_or_degrees() {
    let text = S1.replace("q_deg = [30.0, 30.0, 30.0, 10.0, 30.0, 15.0]", "");
    let (_, msg) = refused(&text);
    assert!(msg.contains("exactly one of q_rad or q_deg"), "{msg}");
}

fn start_error(q0: [f64; 6], text: &str) -> InitialConditionError {
    let mut law: Box<dyn ControlLaw> = ControllerScenario::from_toml_str(text).unwrap().build().unwrap();
    law.start(0.0, &q0).expect_err("start must be refused")
}

#[test]
fn a_first_angle_error_outside_the_q_funnel_is_refused_naming_the_joint_and_both_numbers() {
    // Joint 2 starts 1.5 rad beyond its 30° target: |q~(0)| = 1.5 > α⁰_q = 1.32.
    let q0 = [0.0, 30f64.to_radians() + 1.5, 0.0, 0.0, 0.0, 0.0];
    let err = start_error(q0, S1);
    match err {
        InitialConditionError::AngleOutsideFunnel { joint, abs_error, alpha0 } => {
            assert_eq!(joint, 2);
            assert!((abs_error - 1.5).abs() < 1e-12);
            assert_eq!(alpha0, 1.32);
        }
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.starts_with("joint 2: initial angle error |q~(0)| = 1.5") && msg.contains("(it is 1.32)"), "{msg}");
}

#[test]
fn a_first_auxiliary_state_outside_the_x_funnel_is_refused_naming_the_joint_and_both_numbers() {
    // With ξ = 2 (allowed: > 0.402), joint 1's x(0) = 2·(−0.5236) = −1.047, outside α⁰_x = 0.9.
    let text = s1_with("xi", "2.0").replace("initial = 1.72", "initial = 0.9");
    let err = start_error([0.0; 6], &text);
    match err {
        InitialConditionError::AuxiliaryOutsideFunnel { joint, abs_x, alpha0 } => {
            assert_eq!(joint, 1);
            assert!((abs_x - 2.0 * 30f64.to_radians()).abs() < 1e-12);
            assert_eq!(alpha0, 0.9);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("controller.funnel_x.initial must exceed it"));
}

/// The message both crates give for `[rn]` (`plant/tests/config.rs` checks the same text).
const RN_MESSAGE: &str = "scenario file has an unknown top-level table `[rn]`; allowed: `[controller]`, `[reference]`, \
                          `[plant]`, `[run]`; did you mean `[run]`?";

#[test]
fn an_unknown_top_level_table_is_refused_naming_it_the_allowed_ones_and_the_nearest() {
    let (err, msg) = refused(&S1.replace("[run]", "[rn]"));
    assert!(
        matches!(err, ConfigError::Scenario(ScenarioFileError::UnknownTable { ref table, ref suggestion }) if table == "rn" && suggestion.as_deref() == Some("run")),
        "{err:?}"
    );
    assert_eq!(msg, RN_MESSAGE);
    // A misspelt table the controller itself needs is named as such, not as a missing table.
    let (_, msg) = refused(&S1.replace("[controller]", "[controler]"));
    assert!(msg.contains("`[controler]`") && msg.ends_with("did you mean `[controller]`?"), "{msg}");
    let (_, msg) = refused(&S1.replace("[reference]", "[Reference]"));
    assert!(msg.ends_with("did you mean `[reference]`?"), "{msg}");
    // Farther than two edits from every allowed name: no suggestion, but the list.
    let (_, msg) = refused(&format!("{S1}\n[telemetry]\nrate = 1\n"));
    assert_eq!(
        msg,
        "scenario file has an unknown top-level table `[telemetry]`; allowed: `[controller]`, `[reference]`, `[plant]`, `[run]`"
    );
    // A key outside every table.
    let (_, msg) = refused(&format!("duration_s = 40.0\n{S1}"));
    assert!(msg.contains("`duration_s`") && msg.contains("`[controller]`, `[reference]`, `[plant]`, `[run]`"), "{msg}");
}

/// A scratch folder of this test binary.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("config_validation").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// S1 padded with comment lines to exactly `bytes` bytes.
fn s1_of_size(bytes: usize) -> String {
    let mut text = format!("{S1}\n");
    while text.len() + 80 < bytes {
        text.push_str(&format!("#{}\n", "x".repeat(78)));
    }
    text.push_str(&format!("#{}\n", "x".repeat(bytes - text.len() - 2)));
    assert_eq!(text.len(), bytes);
    text
}

#[test]
fn a_scenario_file_larger_than_one_mib_is_refused_naming_the_path_the_size_and_the_limit() {
    let dir = scratch("too_large");
    let at_limit = dir.join("at_limit.toml");
    std::fs::write(&at_limit, s1_of_size(1 << 20)).unwrap();
    ControllerScenario::from_file(&at_limit).expect("exactly 1 MiB is allowed");
    let over = dir.join("over.toml");
    std::fs::write(&over, s1_of_size((1 << 20) + 1)).unwrap();
    let err = ControllerScenario::from_file(&over).expect_err("1 MiB + 1 byte");
    assert!(
        matches!(err, ConfigError::Scenario(ScenarioFileError::TooLarge { size: 1_048_577, limit: 1_048_576, .. })),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        format!("scenario file {} is 1048577 bytes; allowed: at most 1048576 bytes (1 MiB)", over.display())
    );
}

/// Runs `from_file` on another thread, so a reader that blocks fails the test instead of hanging it.
fn from_file_within_10_s(path: &std::path::Path) -> Result<ControllerScenario, ConfigError> {
    let (tx, rx) = std::sync::mpsc::channel();
    let path = path.to_path_buf();
    std::thread::spawn(move || {
        let _ = tx.send(ControllerScenario::from_file(&path));
    });
    rx.recv_timeout(std::time::Duration::from_secs(10))
        .expect("from_file blocked: it opened the file before checking it")
}

#[test]
fn a_scenario_path_that_is_not_a_regular_file_is_refused_before_reading() {
    let dir = scratch("not_regular");
    let fifo = dir.join("fifo.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    for (path, kind) in [
        (std::path::PathBuf::from("/dev/zero"), "a character device"),
        (fifo, "a FIFO (named pipe)"),
        (dir.clone(), "a directory"),
    ] {
        let err = from_file_within_10_s(&path).expect_err("not a regular file");
        assert!(
            matches!(err, ConfigError::Scenario(ScenarioFileError::NotARegularFile { .. })),
            "{}: {err:?}",
            path.display()
        );
        assert_eq!(
            err.to_string(),
            format!(
                "scenario file {} is {kind}, not a regular file; allowed: a regular file of at most 1048576 bytes (1 MiB)",
                path.display()
            )
        );
    }
}
