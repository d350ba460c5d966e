//! The messages of [`TOPIC_CONTROLLER_STEP`](super::TOPIC_CONTROLLER_STEP), one per
//! `controller.csv` row: what the controller saw and computed for one sample.

use super::JOINTS;
use super::csv_rows::Rows;
use super::plant_state::joints;
use foxglove::Encode;

/// A message of [`TOPIC_CONTROLLER_STEP`](super::TOPIC_CONTROLLER_STEP).
#[derive(Debug, Clone, Encode)]
pub(super) struct ControllerStep {
    cycle: u64,
    t: f64,
    status: u64,
    q_err: [f64; JOINTS],
    x: [f64; JOINTS],
    omega: [f64; JOINTS],
    alpha_q: [f64; JOINTS],
    alpha_x: [f64; JOINTS],
    tau: [f64; JOINTS],
}

impl ControllerStep {
    /// From a row of `cycle,t_s,status` and six groups of [`JOINTS`] (the CSV's order).
    pub(super) fn from_row(r: &[f64]) -> Self {
        let group = |g: usize| joints(&r[3 + g * JOINTS..]);
        Self {
            cycle: r[0] as u64,
            t: r[1],
            // A u32 of bits: exact in an f64.
            status: if r[2] >= 0.0 { r[2] as u64 } else { 0 },
            q_err: group(0),
            x: group(1),
            omega: group(2),
            alpha_q: group(3),
            alpha_x: group(4),
            tau: group(5),
        }
    }
}

/// The cycle of the controller log's current row, or `None` at its end. A cycle that is not a whole
/// number below 2^53 ends the file with a note: the rows from there on cannot be placed.
pub(super) fn cycle_of(steps: &mut Rows<f64>, notes: &mut Vec<String>) -> Option<u64> {
    match steps.row().map(|r| r[0]) {
        Some(c) if c >= 0.0 && c.fract() == 0.0 && c < 2f64.powi(53) => Some(c as u64),
        Some(c) => {
            let note =
                format!("{}: cycle {c} is not a cycle number; the rows from there on are left out", steps.position());
            steps.leave_out_rest(note, notes);
            None
        }
        None => None,
    }
}
