//! The messages of [`TOPIC_CONTROLLER_STEP`](super::TOPIC_CONTROLLER_STEP), one per
//! `controller.csv` row: what the controller saw and computed for one sample.

use super::JOINTS;
use super::csv_rows::Rows;
use serde::Serialize;

/// A message of [`TOPIC_CONTROLLER_STEP`](super::TOPIC_CONTROLLER_STEP).
#[derive(Debug, Serialize)]
pub(super) struct ControllerStep<'a> {
    cycle: u64,
    t: f64,
    status: u64,
    q_err: &'a [f64],
    x: &'a [f64],
    omega: &'a [f64],
    alpha_q: &'a [f64],
    alpha_x: &'a [f64],
    tau: &'a [f64],
}

impl<'a> ControllerStep<'a> {
    /// From a row of `cycle,t_s,status` and six groups of [`JOINTS`] (the CSV's order).
    pub(super) fn from_row(r: &'a [f64]) -> Self {
        let group = |g: usize| &r[3 + g * JOINTS..3 + (g + 1) * JOINTS];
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

/// The cycle of `controller.csv`'s current row, or `None` at its end. A cycle that is not a whole
/// number below 2^53 ends the file with a note: the rows from there on cannot be placed.
pub(super) fn cycle_of(steps: &mut Rows<f64>, notes: &mut Vec<String>) -> Option<u64> {
    match steps.row().map(|r| r[0]) {
        Some(c) if c >= 0.0 && c.fract() == 0.0 && c < 2f64.powi(53) => Some(c as u64),
        Some(c) => {
            notes.push(format!(
                "controller.csv line {}: cycle {c} is not a cycle number; the rows from there on are left out",
                steps.line_no
            ));
            steps.stop();
            None
        }
        None => None,
    }
}
