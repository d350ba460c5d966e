//! Fuzz target: any bytes as a replay input log, through `controller::replay::replay`.
//!
//! The first byte picks the law (even: S1's PTPPC, odd: S5's traditional PPC); the rest is the CSV.
//! The replay returns `Ok` or an error with a message; every row it wrote has six finite torques
//! within the limit (zero on a rejected row), and on `Ok` the rows written are the samples counted.

#![no_main]

use controller::ControllerScenario;
use controller::replay::{ReplayError, replay};
use libfuzzer_sys::fuzz_target;
use space_arm_fuzz::{S1, S5, SCENARIO_TORQUE_LIMIT_NM, check_replay_output, scenario};
use std::sync::OnceLock;

static S1_SCENARIO: OnceLock<ControllerScenario> = OnceLock::new();
static S5_SCENARIO: OnceLock<ControllerScenario> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let Some((&pick, csv)) = data.split_first() else { return };
    let chosen = if pick % 2 == 0 { scenario(S1, &S1_SCENARIO) } else { scenario(S5, &S5_SCENARIO) };
    let mut law = chosen.build().expect("the scenario builds");
    let mut output = Vec::new();
    let result = replay(law.as_mut(), csv, &mut output);
    let (rows, rejected) = check_replay_output(&output, SCENARIO_TORQUE_LIMIT_NM);
    match result {
        Ok(summary) => {
            assert_eq!(summary.samples, rows, "rows written");
            assert_eq!(summary.rejected, rejected, "rejected rows");
        }
        Err(e) => {
            assert!(!e.to_string().trim().is_empty(), "an error without a message: {e:?}");
            if let ReplayError::Row { line, .. } = e {
                let lines = csv.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
                assert!(line >= 1 && line <= lines + 1, "line {line} of {lines}");
            }
        }
    }
});
