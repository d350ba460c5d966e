//! The controller's per-step log: what it saw and computed each cycle, for summaries and plots.
//!
//! CSV columns: `cycle,t_s,status`, then per joint i = 1‥6 `q_err_i` (rad), `x_i` (rad/s),
//! `omega_i` (TD velocity estimate, rad/s), `alpha_q_i` (rad; `inf` for a law without a q
//! funnel), `alpha_x_i` (rad/s), `tau_i` (N m).

use crate::law::{StepDiagnostics, StepOutput};
use std::io::{self, Write};

/// One logged step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogRecord {
    /// Cycle index of the answered sample.
    pub cycle: u64,
    /// The law's diagnostics after the step.
    pub diagnostics: StepDiagnostics,
    /// What was sent.
    pub output: StepOutput,
}

/// The CSV header of [`LogRecord`] rows.
pub fn csv_header() -> String {
    let mut h = String::from("cycle,t_s,status");
    for name in ["q_err", "x", "omega", "alpha_q", "alpha_x", "tau"] {
        for i in 1..=6 {
            h.push_str(&format!(",{name}_{i}"));
        }
    }
    h
}

impl LogRecord {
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
pub fn write_csv(records: &[LogRecord], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{}", csv_header())?;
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
        write_csv(&[LogRecord::default()], &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        let header_cells = lines.next().unwrap().split(',').count();
        assert_eq!(header_cells, 3 + 36);
        assert_eq!(lines.next().unwrap().split(',').count(), header_cells);
    }
}
