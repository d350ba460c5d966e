//! Offline replay: runs a control law over a recorded log of joint angles.
//!
//! Input CSV: header `t,q1,q2,q3,q4,q5,q6` (s, rad), one row per sample in time order. Output
//! CSV: header `t,tau1,…,tau6,status` (s, N m, status bits as a decimal integer, see
//! [`ipc_types::status`]). The first row starts the law (Theorem 1's initial conditions are
//! checked there); every later row is one [`ControlLaw::step`], so a row with a non-finite value
//! or a time not after the previous one yields the safe output and its status bit, exactly as
//! the live controller would answer it.

use crate::law::{ControlLaw, InitialConditionError};
use std::io::{Read, Write};
use thiserror::Error;

/// The input header the replay expects.
pub const INPUT_HEADER: [&str; 7] = ["t", "q1", "q2", "q3", "q4", "q5", "q6"];

/// The output header the replay writes.
pub const OUTPUT_HEADER: [&str; 8] = ["t", "tau1", "tau2", "tau3", "tau4", "tau5", "tau6", "status"];

/// Why a replay stopped.
#[derive(Debug, Error)]
pub enum ReplayError {
    /// The input's header is not `t,q1,…,q6`.
    #[error("input header is {found:?}; expected exactly t,q1,q2,q3,q4,q5,q6")]
    Header {
        /// The header found.
        found: Vec<String>,
    },
    /// A row could not be read or has a cell that is not a number.
    #[error("input line {line}: {message}")]
    Row {
        /// 1-based line number in the input file.
        line: u64,
        /// What was wrong.
        message: String,
    },
    /// The input has a header but no sample.
    #[error("input has no samples after its header")]
    Empty,
    /// The first sample violates the law's initial conditions.
    #[error("input line 2 cannot start the controller: {0}")]
    Start(#[from] InitialConditionError),
    /// Writing the output failed.
    #[error("cannot write output: {0}")]
    Write(String),
}

/// What a replay did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReplaySummary {
    /// Samples processed (output rows written).
    pub samples: u64,
    /// Rows answered with the safe output.
    pub rejected: u64,
    /// Rows on which at least one funnel clamped.
    pub clamped: u64,
}

fn write_err(e: impl std::fmt::Display) -> ReplayError {
    ReplayError::Write(e.to_string())
}

/// Replays `input` through `law`, writing one output row per input row.
pub fn replay(law: &mut dyn ControlLaw, input: impl Read, output: impl Write) -> Result<ReplaySummary, ReplayError> {
    let mut reader = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(input);
    let header = reader.headers().map_err(|e| ReplayError::Row { line: 1, message: e.to_string() })?;
    if header.iter().ne(INPUT_HEADER) {
        return Err(ReplayError::Header { found: header.iter().map(str::to_owned).collect() });
    }
    let mut writer = csv::Writer::from_writer(output);
    writer.write_record(OUTPUT_HEADER).map_err(write_err)?;

    let mut summary = ReplaySummary::default();
    let mut record = csv::StringRecord::new();
    let mut row = [0.0f64; 7];
    let mut cells = [
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
    ];
    loop {
        let line = reader.position().line();
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(ReplayError::Row { line, message: e.to_string() }),
        }
        if record.len() != 7 {
            return Err(ReplayError::Row {
                line,
                message: format!("has {} cells; expected 7 (t and q1..q6)", record.len()),
            });
        }
        for (i, cell) in record.iter().enumerate() {
            row[i] = cell.parse().map_err(|_| ReplayError::Row {
                line,
                message: format!("{} = {cell:?} is not a number", INPUT_HEADER[i]),
            })?;
        }
        let t = row[0];
        let q: [f64; 6] = std::array::from_fn(|i| row[i + 1]);
        let out = if summary.samples == 0 { law.start(t, &q)? } else { law.step(t, &q) };
        summary.samples += 1;
        summary.rejected += u64::from(out.status.is_rejected());
        summary.clamped +=
            u64::from(out.status.0 & (ipc_types::status::CLAMP_Q_MASK | ipc_types::status::CLAMP_X_MASK) != 0);

        use std::fmt::Write as _;
        for c in cells.iter_mut() {
            c.clear();
        }
        let _ = write!(cells[0], "{t}");
        for i in 0..6 {
            let _ = write!(cells[i + 1], "{}", out.tau_nm[i]);
        }
        let _ = write!(cells[7], "{}", out.status.0);
        writer.write_record(&cells).map_err(write_err)?;
    }
    writer.flush().map_err(write_err)?;
    if summary.samples == 0 {
        return Err(ReplayError::Empty);
    }
    Ok(summary)
}
