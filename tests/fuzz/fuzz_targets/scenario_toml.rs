//! Fuzz target: any text as a scenario file, through the controller's and the plant's readers.
//!
//! Each reader returns `Ok` or an error whose message is not empty and names a key, a table or a
//! line and column. A scenario the controller accepts must build its law, and the law must answer
//! a few samples with finite torques within the scenario's limit.

#![no_main]

use controller::ControllerScenario;
use libfuzzer_sys::fuzz_target;
use plant::config::PlantConfig;
use plant::run_config::RunConfig;
use space_arm_fuzz::{assert_bounded, assert_names_a_place};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match ControllerScenario::from_toml_str(&text) {
        Ok(scenario) => {
            let mut law = scenario.build().expect("a scenario that parsed and validated builds");
            let limit = scenario.controller.torque_limit_nm.0;
            let (q0, _) = scenario.reference.to_reference().expect("validated").at(0.0);
            // q0 on the reference: inside the angle funnel; the start may still refuse (x(0)).
            if law.start(0.0, &q0).is_ok() {
                for k in 1..=5 {
                    let out = law.step(k as f64 * 1e-3, &q0);
                    assert_bounded(&out, &limit);
                }
            }
        }
        Err(e) => assert_names_a_place("controller", &e.to_string()),
    }
    if let Err(e) = PlantConfig::from_toml_str(&text) {
        assert_names_a_place("plant", &e.to_string());
    }
    match RunConfig::from_toml_str(&text) {
        Ok(run) => {
            let _ = (run.cycles(), run.period_ns());
        }
        Err(e) => assert_names_a_place("run", &e.to_string()),
    }
});
