//! The controller's per-step log: what it saw and computed each cycle, for summaries and plots.
//!
//! CSV columns: `cycle,t_s,status`, then per joint i = 1‥N `q_err_i` (rad), `x_i` (rad/s),
//! `omega_i` (TD velocity estimate, rad/s), `alpha_q_i` (rad; `inf` for a law without a q
//! funnel), `alpha_x_i` (rad/s), `tau_i` (N m).
//!
//! Plain `std::io` writing with `float_text` numbers (std's text, faster): no CSV crate, so it is
//! there without the `scenario` feature.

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
        write!(out, "{},", self.cycle)?;
        float_text::write_plain(out, d.time_s)?;
        write!(out, ",{}", self.output.status.0)?;
        for values in [&d.q_err_rad, &d.x, &d.velocity_estimate_rad_s, &d.alpha_q, &d.alpha_x, &self.output.tau_nm] {
            for &v in values {
                out.write_all(b",")?;
                // std's `{v}`, byte for byte, in half the time (the writer thread's main work).
                float_text::write_plain(out, v)?;
            }
        }
        writeln!(out)
    }

    /// Appends the record as one row of [`F64_ROWS_NAME`]: the numbers of its CSV row, in the
    /// same order, each as 8 little-endian bytes (the cycle and the status as exact `f64`s).
    /// A CSV cell reads back to the same bits (shortest round-trip form), so both files give the
    /// same columns, NaN payloads aside.
    pub fn write_f64_row(&self, out: &mut Vec<u8>) {
        let d = &self.diagnostics;
        let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
        put(self.cycle as f64);
        put(d.time_s);
        put(f64::from(self.output.status.0));
        for values in [&d.q_err_rad, &d.x, &d.velocity_estimate_rad_s, &d.alpha_q, &d.alpha_x, &self.output.tau_nm] {
            values.iter().for_each(|v| put(*v));
        }
    }
}

/// The controller's log as CSV, in its run folder.
pub const CSV_NAME: &str = "controller.csv";

/// The controller's log in binary rows (`controller run --f64-log`), instead of [`CSV_NAME`]: the line of
/// [`csv_header`], then one row of `f64`s per record ([`LogRecord::write_f64_row`]). For batch
/// runs that read the log back once and drop it: no number is formatted or parsed.
pub const F64_ROWS_NAME: &str = "controller.f64";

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
    fn a_binary_row_holds_the_numbers_of_the_csv_row_in_its_order() {
        let mut record = LogRecord::<2> { cycle: 41, ..LogRecord::default() };
        record.diagnostics.time_s = 0.041;
        record.output.status.0 = 5;
        record.diagnostics.q_err_rad = [0.1 / 3.0, -0.0];
        record.diagnostics.alpha_q = [f64::INFINITY, 2.5e-300];
        record.output.tau_nm = [-7.25, 1e17];
        let mut text = Vec::new();
        record.write_csv_row(&mut text).unwrap();
        let from_text: Vec<f64> =
            String::from_utf8(text).unwrap().trim_end().split(',').map(|c| c.parse().unwrap()).collect();
        let mut bytes = Vec::new();
        record.write_f64_row(&mut bytes);
        let from_bytes: Vec<f64> = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
        assert_eq!(from_bytes.len(), 3 + 6 * 2);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&from_bytes), bits(&from_text));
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
