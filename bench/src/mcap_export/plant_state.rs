//! The messages of [`TOPIC_PLANT_STATE`](super::TOPIC_PLANT_STATE), one per `telemetry.csv` row:
//! the plant's state at the start of the cycle. serde_json writes an f64 in its shortest round-trip
//! form and a non-finite one as `null`.

use super::JOINTS;
use serde::Serialize;

/// A 3-vector.
#[derive(Debug, Serialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

impl Xyz {
    /// From the first three values of `v`.
    fn new(v: &[f64]) -> Self {
        Self { x: v[0], y: v[1], z: v[2] }
    }
}

/// A unit quaternion, scalar first as in the CSV.
#[derive(Debug, Serialize)]
struct Wxyz {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

/// A message of [`TOPIC_PLANT_STATE`](super::TOPIC_PLANT_STATE).
#[derive(Debug, Serialize)]
pub(super) struct PlantState<'a> {
    t: f64,
    base_position: Xyz,
    base_orientation: Wxyz,
    base_linear_velocity: Xyz,
    base_angular_velocity: Xyz,
    q: &'a [f64],
    qd: &'a [f64],
}

// Offsets in a telemetry row (the order of `plant::telemetry::CSV_HEADER`); the applied forces
// of `plant_applied` are in the same row.
pub(super) const P_T: usize = 0;
const P_POSITION: usize = 1;
const P_ORIENTATION: usize = 4;
const P_LINEAR: usize = 8;
const P_ANGULAR: usize = 11;
const P_Q: usize = 14;
const P_QD: usize = P_Q + JOINTS;
pub(super) const P_TAU: usize = P_QD + JOINTS;
pub(super) const P_BASE_TAU: usize = P_TAU + JOINTS;

impl<'a> PlantState<'a> {
    /// From a `telemetry.csv` row.
    pub(super) fn from_row(r: &'a [f64]) -> Self {
        let o = &r[P_ORIENTATION..];
        Self {
            t: r[P_T],
            base_position: Xyz::new(&r[P_POSITION..]),
            base_orientation: Wxyz { w: o[0], x: o[1], y: o[2], z: o[3] },
            base_linear_velocity: Xyz::new(&r[P_LINEAR..]),
            base_angular_velocity: Xyz::new(&r[P_ANGULAR..]),
            q: &r[P_Q..P_Q + JOINTS],
            qd: &r[P_QD..P_QD + JOINTS],
        }
    }
}
