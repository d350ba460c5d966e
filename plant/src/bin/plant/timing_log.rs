//! Per-cycle time stamps of the loop, kept in a preallocated log and written to `timing.csv`
//! while the run goes on. The launcher turns them into HDR histograms.
//!
//! Columns (all `CLOCK_MONOTONIC` ns, 0 where not applicable): `cycle`, `scheduled_ns` (the
//! cycle's absolute wake-up time; 0 in lockstep), `wake_ns`, `publish_ns` (sensor sample sent),
//! `controller_receive_ns`, `controller_send_ns` (from the torque command), `torque_receive_ns`
//! (plant took the command), `status` (the command's status bits, plus `DEADLINE_MISSED` when
//! none came in time), `missed` (1 if no command came by the deadline and the previous torque was
//! held), `rejected` (1 if a command came in time but could not be applied; the previous torque
//! was held), `stalled` (1 if zero torque was applied because the controller was alive but
//! silent past the stall timeout).

use std::io::Write;

/// The stamps of one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CycleTiming {
    /// Cycle index k.
    pub cycle: u64,
    /// Absolute scheduled wake-up, ns (0 in lockstep).
    pub scheduled_ns: u64,
    /// Actual wake-up, ns.
    pub wake_ns: u64,
    /// Sensor sample published, ns.
    pub publish_ns: u64,
    /// Controller took the sample, ns (from the command; 0 if missed).
    pub controller_receive_ns: u64,
    /// Controller sent the command, ns (0 if missed).
    pub controller_send_ns: u64,
    /// Plant took the command, ns (0 if missed).
    pub torque_receive_ns: u64,
    /// Status bits of the applied command.
    pub status: u32,
    /// Whether no command came by the deadline (the previous torque was held).
    pub missed: bool,
    /// Whether a command came in time but could not be applied (another contract version or a
    /// non-finite torque; the previous torque was held).
    pub rejected: bool,
    /// Whether zero torque was applied because the controller was stalled (alive, silent past
    /// the stall timeout).
    pub stalled: bool,
}

/// Header of `timing.csv`.
pub const CSV_HEADER: &str = "cycle,scheduled_ns,wake_ns,publish_ns,controller_receive_ns,controller_send_ns,torque_receive_ns,status,missed,rejected,stalled";

/// Appends one cycle's row (with `\n`) to `out`.
pub fn write_csv_row(r: &CycleTiming, out: &mut Vec<u8>) {
    // Writing into a Vec cannot fail.
    let _ = writeln!(
        out,
        "{},{},{},{},{},{},{},{},{},{},{}",
        r.cycle,
        r.scheduled_ns,
        r.wake_ns,
        r.publish_ns,
        r.controller_receive_ns,
        r.controller_send_ns,
        r.torque_receive_ns,
        r.status,
        u8::from(r.missed),
        u8::from(r.rejected),
        u8::from(r.stalled)
    );
}
