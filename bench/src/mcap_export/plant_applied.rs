//! The messages of [`TOPIC_PLANT_APPLIED`](super::TOPIC_PLANT_APPLIED), one per `telemetry.csv`
//! row: the generalized forces the plant applied over the cycle.

use super::JOINTS;
use super::plant_state::{P_BASE_TAU, P_T, P_TAU};
use serde::Serialize;

/// A message of [`TOPIC_PLANT_APPLIED`](super::TOPIC_PLANT_APPLIED).
#[derive(Debug, Serialize)]
pub(super) struct PlantApplied<'a> {
    t: f64,
    joint_torque: &'a [f64],
    base_torque: &'a [f64],
}

impl<'a> PlantApplied<'a> {
    /// From a `telemetry.csv` row.
    pub(super) fn from_row(r: &'a [f64]) -> Self {
        Self { t: r[P_T], joint_torque: &r[P_TAU..P_TAU + JOINTS], base_torque: &r[P_BASE_TAU..P_BASE_TAU + 3] }
    }
}
