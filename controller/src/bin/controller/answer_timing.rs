//! Per answered sample, when the controller took it and sent its answer, what it dropped before
//! it, and how long its wait was kept from running: `controller_timing.csv`, the controller's
//! half of every deadline miss's explanation (the launcher joins it with the plant's
//! `timing.csv` by cycle).
//!
//! Columns: `cycle`, `receive_ns` and `send_ns` (`CLOCK_MONOTONIC`, the stamps the answer
//! carries), `skipped_before` (samples that arrived and were passed over for this newer one),
//! `lost_before` (cycles before this one that never arrived: the queue dropped the oldest),
//! `wait_stall_ns` (the longest time the wait for this sample was kept from running).

use std::io::Write;

/// The timing of one answered sample.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AnswerTiming {
    /// The sample's cycle.
    pub cycle: u64,
    /// When the controller took the sample, ns.
    pub receive_ns: u64,
    /// When it sent the answer, ns.
    pub send_ns: u64,
    /// Newer samples replaced this many queued ones just before it.
    pub skipped_before: u32,
    /// Cycles between the previous answered sample and the skipped ones that never arrived.
    pub lost_before: u32,
    /// The longest stretch the wait for this sample was kept from running, ns.
    pub wait_stall_ns: u64,
}

/// Header of `controller_timing.csv`.
pub const CSV_HEADER: &str = "cycle,receive_ns,send_ns,skipped_before,lost_before,wait_stall_ns";

/// Appends one row (with `\n`) to `out`.
pub fn write_csv_row(r: &AnswerTiming, out: &mut Vec<u8>) {
    // Writing into a Vec cannot fail.
    let _ = writeln!(
        out,
        "{},{},{},{},{},{}",
        r.cycle, r.receive_ns, r.send_ns, r.skipped_before, r.lost_before, r.wait_stall_ns
    );
}
