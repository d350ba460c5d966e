//! The messages of [`TOPIC_PLANT_STATE`](super::TOPIC_PLANT_STATE), one per `telemetry.csv` row:
//! the plant's state at the start of the cycle, protobuf-encoded by the Foxglove SDK (an f64 is
//! carried as its 8 bytes, so a reader gets the very value of the CSV).

use super::JOINTS;
use foxglove::Encode;

/// A 3-vector.
#[derive(Debug, Clone, Copy, Encode)]
pub(super) struct Xyz {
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
#[derive(Debug, Clone, Copy, Encode)]
pub(super) struct Wxyz {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

/// A message of [`TOPIC_PLANT_STATE`](super::TOPIC_PLANT_STATE).
#[derive(Debug, Clone, Encode)]
pub(super) struct PlantState {
    t: f64,
    base_position: Xyz,
    base_orientation: Wxyz,
    base_linear_velocity: Xyz,
    base_angular_velocity: Xyz,
    q: [f64; JOINTS],
    qd: [f64; JOINTS],
}

// Offsets in a telemetry row (the order of `plant::telemetry::CSV_HEADER`); the applied forces
// of `plant_applied` are in the same row.
pub(super) const P_T: usize = 0;
pub(super) const P_POSITION: usize = 1;
pub(super) const P_ORIENTATION: usize = 4;
const P_LINEAR: usize = 8;
const P_ANGULAR: usize = 11;
pub(super) const P_Q: usize = 14;
const P_QD: usize = P_Q + JOINTS;
pub(super) const P_TAU: usize = P_QD + JOINTS;
pub(super) const P_BASE_TAU: usize = P_TAU + JOINTS;

impl PlantState {
    /// From a `telemetry.csv` row.
    pub(super) fn from_row(r: &[f64]) -> Self {
        let o = &r[P_ORIENTATION..];
        Self {
            t: r[P_T],
            base_position: Xyz::new(&r[P_POSITION..]),
            base_orientation: Wxyz { w: o[0], x: o[1], y: o[2], z: o[3] },
            base_linear_velocity: Xyz::new(&r[P_LINEAR..]),
            base_angular_velocity: Xyz::new(&r[P_ANGULAR..]),
            q: joints(&r[P_Q..]),
            qd: joints(&r[P_QD..]),
        }
    }
}

/// The first [`JOINTS`] values of `v`.
pub(super) fn joints(v: &[f64]) -> [f64; JOINTS] {
    std::array::from_fn(|i| v[i])
}
