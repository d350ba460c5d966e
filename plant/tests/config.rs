//! The `[plant]` table: read among other tables, strict inside, every range checked with the field's
//! name, its value and what is allowed.

mod common;

use plant::config::{DEFAULT_SUBSTEPS, PlantConfig};
use plant::error::{PlantConfigError, ScenarioFileError};
use plant::run_config::{RunConfig, RunConfigError};

#[test]
fn a_scenario_file_with_other_tables_yields_its_plant_table() {
    let text = r#"
        [reference]
        q_deg = [30, 30, 30, 10, 30, 15]
        [controller]
        k = [3.0, 25.0, 6.0, 8.0, 25.0, 5.0]
        unknown_to_the_plant = "fine"
        [plant]
        model = "models/space_arm.urdf"
        substeps = 4
        base_attitude_pd = false
        disturbance = false
        base_kp_nm_per_rad = 250.0
        gravity_mps2 = [0.0, 0.0, -9.81]
        [run]
        duration_s = 40.0
    "#;
    let config = PlantConfig::from_toml_str(text).expect("valid");
    assert_eq!(config.substeps, 4);
    assert!(!config.base_attitude_pd && !config.disturbance);
    assert_eq!(config.base_kp_nm_per_rad, 250.0);
    assert_eq!(config.base_kd_nms_per_rad, 190.0, "unset fields keep their defaults");
    assert_eq!(config.gravity_mps2, [0.0, 0.0, -9.81]);
}

#[test]
fn without_a_plant_table_the_defaults_are_the_s1_plant() {
    let config = PlantConfig::from_toml_str("[run]\nduration_s = 1.0\n").expect("valid");
    assert_eq!(config, PlantConfig::default());
    assert_eq!(config.substeps, DEFAULT_SUBSTEPS);
    assert!(config.base_attitude_pd && config.disturbance);
    assert_eq!((config.disturbance_amplitude_nm, config.disturbance_frequency_hz), (0.1, 0.1));
    assert_eq!(PlantConfig::free_floating(), PlantConfig { base_attitude_pd: false, disturbance: false, ..config });
}

#[test]
fn an_unknown_field_inside_plant_is_refused_by_name() {
    let err = PlantConfig::from_toml_str("[plant]\nsubstep = 4\n").expect_err("typo");
    assert!(matches!(err, PlantConfigError::Parse { .. }), "{err:?}");
    assert!(err.to_string().contains("substep"), "{err}");
}

#[test]
fn a_wrongly_typed_field_is_refused() {
    let err = PlantConfig::from_toml_str("[plant]\ndisturbance = \"yes\"\n").expect_err("string for bool");
    assert!(err.to_string().contains("disturbance"), "{err}");
}

#[test]
fn out_of_range_values_name_the_field_the_value_and_the_allowed_range() {
    let cases = [
        ("substeps = 0", "substeps", 0.0),
        ("substeps = 5000", "substeps", 5000.0),
        ("base_kp_nm_per_rad = -1.0", "base_kp_nm_per_rad", -1.0),
        ("base_kd_nms_per_rad = 1e9", "base_kd_nms_per_rad", 1e9),
        ("disturbance_amplitude_nm = -0.1", "disturbance_amplitude_nm", -0.1),
        ("disturbance_frequency_hz = inf", "disturbance_frequency_hz", f64::INFINITY),
        ("gravity_mps2 = [0.0, 0.0, -1000.0]", "gravity_mps2[2]", -1000.0),
    ];
    for (line, field, value) in cases {
        let err = PlantConfig::from_toml_str(&format!("[plant]\n{line}\n")).expect_err(line);
        match &err {
            PlantConfigError::OutOfRange { field: f, value: v, allowed } => {
                assert_eq!((*f, *v), (field, value), "{line}");
                assert!(!allowed.is_empty());
                let message = err.to_string();
                assert!(message.contains(field) && message.contains("allowed"), "{message}");
            }
            other => panic!("{line}: unexpected {other:?}"),
        }
    }
    let nan = PlantConfig::from_toml_str("[plant]\nbase_kp_nm_per_rad = nan\n").expect_err("NaN");
    assert!(matches!(nan, PlantConfigError::OutOfRange { field: "base_kp_nm_per_rad", .. }));
}

#[test]
fn a_missing_file_is_reported_with_its_path() {
    let err = PlantConfig::from_toml_file("/nonexistent/s1.toml").expect_err("no file");
    assert!(matches!(err, PlantConfigError::FileRead { .. }) && err.to_string().contains("/nonexistent/s1.toml"));
}

#[test]
fn the_model_path_is_resolved_against_the_given_directory() {
    let config = PlantConfig::default();
    let model =
        config.load_model::<6>(common::workspace_root()).expect("models/space_arm.urdf under the workspace root");
    assert_eq!(model.name(), "space_arm");
    let err = config.load_model::<6>("/nonexistent").expect_err("wrong directory");
    assert!(err.to_string().contains("/nonexistent/models/space_arm.urdf"), "{err}");
}

#[test]
fn initial_joint_angles_set_the_starting_state_and_a_wrong_count_is_refused() {
    let model: plant::model::ArmModel<6> = plant::config::PlantConfig::default()
        .load_model(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .expect("the S1 model loads");
    let mut config = plant::config::PlantConfig {
        initial_q_rad: vec![0.872, -0.872, 0.524, -0.524, 0.35, -0.35],
        ..Default::default()
    };
    let plant = plant::Plant::new(model.clone(), &config).expect("six angles are accepted");
    assert_eq!(plant.joint_angles(), [0.872, -0.872, 0.524, -0.524, 0.35, -0.35]);
    config.initial_q_rad = vec![0.1, 0.2];
    let err = plant::Plant::new(model, &config).map(|_| ()).expect_err("two angles are refused");
    assert_eq!(
        err.to_string(),
        "[plant] initial_q_rad has 2 values; the model has 6 joints (give one per joint, or none for all zero)"
    );
}

/// The message both crates give for `[rn]` (`controller/tests/config_validation.rs` checks the same text).
const RN_MESSAGE: &str = "scenario file has an unknown top-level table `[rn]`; allowed: `[controller]`, `[reference]`, \
                          `[plant]`, `[run]`; did you mean `[run]`?";

const S1: &str = include_str!("../../scenarios/s1.toml");

#[test]
fn an_unknown_top_level_table_is_refused_by_the_plant_and_run_readers_naming_the_nearest() {
    let text = S1.replace("[run]", "[rn]");
    let plant_err = PlantConfig::from_toml_str(&text).expect_err("[rn]");
    assert!(matches!(plant_err, PlantConfigError::Scenario(ScenarioFileError::UnknownTable { .. })), "{plant_err:?}");
    assert_eq!(plant_err.to_string(), RN_MESSAGE);
    let run_err = RunConfig::from_toml_str(&text).expect_err("[rn]");
    assert!(matches!(run_err, RunConfigError::Scenario(ScenarioFileError::UnknownTable { .. })), "{run_err:?}");
    assert_eq!(run_err.to_string(), RN_MESSAGE);
    // Case and one or two edits away; the readers check every table, not only their own.
    for (wrong, right) in [("[plant]", "plant"), ("[controller]", "controller"), ("[reference]", "reference")] {
        let misspelt = match wrong {
            "[plant]" => "[Plants]",
            "[controller]" => "[contoler]",
            _ => "[refrence]",
        };
        let err = PlantConfig::from_toml_str(&S1.replace(wrong, misspelt)).expect_err(misspelt);
        assert!(err.to_string().ends_with(&format!("did you mean `[{right}]`?")), "{err}");
    }
    let err = RunConfig::from_toml_str(&format!("{S1}\n[telemetry]\nrate = 1\n")).expect_err("far from every name");
    assert_eq!(
        err.to_string(),
        "scenario file has an unknown top-level table `[telemetry]`; allowed: `[controller]`, `[reference]`, `[plant]`, `[run]`"
    );
    let err = PlantConfig::from_toml_str(&format!("substeps = 2\n{S1}")).expect_err("a key outside every table");
    assert!(err.to_string().contains("`substeps`"), "{err}");
    // The four tables are accepted, all or some.
    PlantConfig::from_toml_str(S1).expect("S1");
    RunConfig::from_toml_str(S1).expect("S1");
}

/// A scratch folder of this test binary.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("plant_config").join(name);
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
fn a_scenario_file_larger_than_one_mib_is_refused_by_the_plant_and_run_readers() {
    let dir = scratch("too_large");
    let at_limit = dir.join("at_limit.toml");
    std::fs::write(&at_limit, s1_of_size(1 << 20)).unwrap();
    PlantConfig::from_toml_file(&at_limit).expect("exactly 1 MiB is allowed");
    RunConfig::from_toml_file(&at_limit).expect("exactly 1 MiB is allowed");
    let over = dir.join("over.toml");
    std::fs::write(&over, s1_of_size((1 << 20) + 1)).unwrap();
    let expected = format!("scenario file {} is 1048577 bytes; allowed: at most 1048576 bytes (1 MiB)", over.display());
    let err = PlantConfig::from_toml_file(&over).expect_err("1 MiB + 1 byte");
    assert!(
        matches!(
            err,
            PlantConfigError::Scenario(ScenarioFileError::TooLarge { size: 1_048_577, limit: 1_048_576, .. })
        ),
        "{err:?}"
    );
    assert_eq!(err.to_string(), expected);
    assert_eq!(RunConfig::from_toml_file(&over).expect_err("1 MiB + 1 byte").to_string(), expected);
}

/// Runs `read` on another thread, so a reader that blocks fails the test instead of hanging it.
fn within_10_s<T: Send + 'static>(read: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(read());
    });
    rx.recv_timeout(std::time::Duration::from_secs(10))
        .expect("the reader blocked: it opened the file before checking it")
}

#[test]
fn a_scenario_path_that_is_not_a_regular_file_is_refused_before_reading_by_the_plant_and_run_readers() {
    let dir = scratch("not_regular");
    let fifo = dir.join("fifo.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    for (path, kind) in [
        (std::path::PathBuf::from("/dev/zero"), "a character device"),
        (fifo, "a FIFO (named pipe)"),
        (dir.clone(), "a directory"),
    ] {
        let expected = format!(
            "scenario file {} is {kind}, not a regular file; allowed: a regular file of at most 1048576 bytes (1 MiB)",
            path.display()
        );
        let p = path.clone();
        let err = within_10_s(move || PlantConfig::from_toml_file(&p)).expect_err("not a regular file");
        assert!(matches!(err, PlantConfigError::Scenario(ScenarioFileError::NotARegularFile { .. })), "{err:?}");
        assert_eq!(err.to_string(), expected);
        let p = path.clone();
        let err = within_10_s(move || RunConfig::from_toml_file(&p)).expect_err("not a regular file");
        assert!(matches!(err, RunConfigError::Scenario(ScenarioFileError::NotARegularFile { .. })), "{err:?}");
        assert_eq!(err.to_string(), expected);
    }
}
