//! The `[plant]` table: read among other tables, strict inside, every range checked with the field's
//! name, its value and what is allowed.

mod common;

use plant::config::{DEFAULT_SUBSTEPS, PlantConfig};
use plant::error::PlantConfigError;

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
