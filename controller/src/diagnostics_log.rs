//! The controller's per-step log: what it saw and computed each cycle, for summaries and plots.
//!
//! CSV columns: `cycle,t_s,status`, then per joint i = 1‥N `q_err_i` (rad), `x_i` (rad/s),
//! `omega_i` (TD velocity estimate, rad/s), `alpha_q_i` (rad; `inf` for a law without a q
//! funnel), `alpha_x_i` (rad/s), `tau_i` (N m).
//!
//! Plain `std::io` formatting: no CSV crate, so it is there without the `scenario` feature.

use crate::law::{StepDiagnostics, StepOutput};
use ipc_types::JOINT_COUNT;
use std::io::{self, Write};

/// One logged step of an `N`-joint law (default 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRecord<const N: usize = JOINT_COUNT> {
    /// Cycle index of the answered sample.
    pub cycle: u64,
    /// The law's diagnostics after the step.
    pub diagnostics: StepDiagnostics<N>,
    /// What was sent.
    pub output: StepOutput<N>,
}

impl<const N: usize> Default for LogRecord<N> {
    /// Cycle 0, default diagnostics, the zero output.
    fn default() -> Self {
        Self { cycle: 0, diagnostics: StepDiagnostics::default(), output: StepOutput::default() }
    }
}

/// The CSV header of [`LogRecord`] rows for `joints` joints.
pub fn csv_header(joints: usize) -> String {
    let mut h = String::from("cycle,t_s,status");
    for name in ["q_err", "x", "omega", "alpha_q", "alpha_x", "tau"] {
        for i in 1..=joints {
            h.push_str(&format!(",{name}_{i}"));
        }
    }
    h
}

impl<const N: usize> LogRecord<N> {
    /// Writes the record as one CSV row (shortest round-trip floats).
    pub fn write_csv_row(&self, out: &mut impl Write) -> io::Result<()> {
        let d = &self.diagnostics;
        write!(out, "{},{},{}", self.cycle, d.time_s, self.output.status.0)?;
        for values in [&d.q_err_rad, &d.x, &d.velocity_estimate_rad_s, &d.alpha_q, &d.alpha_x, &self.output.tau_nm] {
            for v in values {
                write!(out, ",{v}")?;
            }
        }
        writeln!(out)
    }
}

/// Writes a whole log as CSV.
pub fn write_csv<const N: usize>(records: &[LogRecord<N>], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{}", csv_header(N))?;
    for r in records {
        r.write_csv_row(out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_has_as_many_cells_as_the_header() {
        let mut buf = Vec::new();
        write_csv(&[LogRecord::<JOINT_COUNT>::default()], &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        let header_cells = lines.next().unwrap().split(',').count();
        assert_eq!(header_cells, 3 + 36);
        assert_eq!(lines.next().unwrap().split(',').count(), header_cells);
    }

    #[test]
    fn a_seven_joint_row_has_six_columns_per_joint() {
        let mut buf = Vec::new();
        write_csv(&[LogRecord::<7>::default()], &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        assert!(lines.next().unwrap().ends_with(",tau_6,tau_7"));
        assert_eq!(lines.next().unwrap().split(',').count(), 3 + 42);
    }
}
