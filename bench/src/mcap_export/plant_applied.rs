//! The messages of [`TOPIC_PLANT_APPLIED`](super::TOPIC_PLANT_APPLIED), one per `telemetry.csv`
//! row: the generalized forces the plant applied over the cycle.

use super::JOINTS;
use super::plant_state::{P_BASE_TAU, P_T, P_TAU, joints};
use foxglove::Encode;

/// A message of [`TOPIC_PLANT_APPLIED`](super::TOPIC_PLANT_APPLIED).
#[derive(Debug, Clone, Encode)]
pub(super) struct PlantApplied {
    t: f64,
    joint_torque: [f64; JOINTS],
    base_torque: [f64; 3],
}

impl PlantApplied {
    /// From a `telemetry.csv` row.
    pub(super) fn from_row(r: &[f64]) -> Self {
        let b = &r[P_BASE_TAU..];
        Self { t: r[P_T], joint_torque: joints(&r[P_TAU..]), base_torque: [b[0], b[1], b[2]] }
    }
}
