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
//! silent past the stall timeout), `late` (1 if the cycle missed but its answer came later,
//! within [`LATE_ANSWER_WINDOW`] cycles: the controller stamps are then the late answer's, and
//! `torque_receive_ns` is when the plant took it), `startup` (1 for a miss before the
//! controller's first answer: the start-up, not a deadline miss), `answer_wait_stall_ns` (the
//! longest time the plant's wait for the answer was kept from running).
//!
//! A row is written [`LATE_ANSWER_WINDOW`] cycles after its cycle (the last ones at the end), so
//! that a late answer can still be added to it: a late answer is data, not noise.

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
    /// Whether the cycle missed and its answer came later (the stamps are the late answer's).
    pub late: bool,
    /// Whether the miss came before the controller's first answer (the start-up).
    pub startup: bool,
    /// The longest time the plant's wait for the answer was kept from running, ns.
    pub answer_wait_stall_ns: u64,
}

/// Cycles a row waits before it is written, so that a late answer can still be added to it.
pub const LATE_ANSWER_WINDOW: usize = 256;

/// Header of `timing.csv`.
pub const CSV_HEADER: &str = "cycle,scheduled_ns,wake_ns,publish_ns,controller_receive_ns,controller_send_ns,torque_receive_ns,status,missed,rejected,stalled,late,startup,answer_wait_stall_ns";

/// Appends one cycle's row (with `\n`) to `out`.
pub fn write_csv_row(r: &CycleTiming, out: &mut Vec<u8>) {
    for (i, v) in columns(r).iter().enumerate() {
        // Writing into a Vec cannot fail.
        let _ = if i == 0 { write!(out, "{v}") } else { write!(out, ",{v}") };
    }
    out.push(b'\n');
}

/// Appends one cycle's numbers, in [`CSV_HEADER`]'s order, as little-endian `u64`s: the row of
/// the binary twin of `timing.csv` (`pair_runtime::records::binary_twin`).
pub fn write_u64_row(r: &CycleTiming, out: &mut Vec<u8>) {
    columns(r).iter().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
}

/// One cycle's numbers in [`CSV_HEADER`]'s order (a flag is 0 or 1).
fn columns(r: &CycleTiming) -> [u64; 14] {
    [
        r.cycle,
        r.scheduled_ns,
        r.wake_ns,
        r.publish_ns,
        r.controller_receive_ns,
        r.controller_send_ns,
        r.torque_receive_ns,
        u64::from(r.status),
        u64::from(r.missed),
        u64::from(r.rejected),
        u64::from(r.stalled),
        u64::from(r.late),
        u64::from(r.startup),
        r.answer_wait_stall_ns,
    ]
}

/// The last [`LATE_ANSWER_WINDOW`] cycles' rows, held back from the log so that a late answer
/// can still be added to its cycle's row. Rows come in cycle order from 0. Real-time safe once
/// made: no allocation.
pub struct PendingRows {
    rows: Box<[CycleTiming]>,
    /// Rows held so far (the next row's cycle).
    count: u64,
}

impl PendingRows {
    /// An empty window (allocated here, before the loop).
    pub fn new() -> Self {
        Self { rows: vec![CycleTiming::default(); LATE_ANSWER_WINDOW].into_boxed_slice(), count: 0 }
    }

    /// Holds `row`, the next cycle's; returns the row that leaves the window, if one does.
    #[inline]
    pub fn hold(&mut self, row: CycleTiming) -> Option<CycleTiming> {
        let slot = &mut self.rows[(self.count % LATE_ANSWER_WINDOW as u64) as usize];
        let leaving = (self.count >= LATE_ANSWER_WINDOW as u64).then_some(*slot);
        *slot = row;
        self.count += 1;
        leaving
    }

    /// Adds the late answer to cycle `cycle` (taken at `torque_receive_ns`) to that cycle's row,
    /// if the row is still held and missed; returns whether it was added.
    #[inline]
    pub fn add_late_answer(&mut self, cycle: u64, receive_ns: u64, send_ns: u64, torque_receive_ns: u64) -> bool {
        if cycle >= self.count || self.count - cycle > LATE_ANSWER_WINDOW as u64 {
            return false;
        }
        let row = &mut self.rows[(cycle % LATE_ANSWER_WINDOW as u64) as usize];
        if row.cycle != cycle || !row.missed || row.late {
            return false;
        }
        row.controller_receive_ns = receive_ns;
        row.controller_send_ns = send_ns;
        row.torque_receive_ns = torque_receive_ns;
        row.late = true;
        true
    }

    /// The rows still held, oldest first, emptying the window.
    pub fn drain(&mut self) -> impl Iterator<Item = CycleTiming> + '_ {
        let first = self.count.saturating_sub(LATE_ANSWER_WINDOW as u64);
        let (rows, count) = (&self.rows, self.count);
        self.count = 0;
        (first..count).map(move |k| rows[(k % LATE_ANSWER_WINDOW as u64) as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(cycle: u64, missed: bool) -> CycleTiming {
        CycleTiming { cycle, missed, ..CycleTiming::default() }
    }

    #[test]
    fn a_row_and_its_binary_twin_hold_the_same_numbers_in_the_headers_order() {
        let r = CycleTiming {
            cycle: 7,
            scheduled_ns: u64::MAX - 3,
            wake_ns: 11,
            status: 0x20_0000,
            missed: true,
            late: true,
            answer_wait_stall_ns: 5,
            ..CycleTiming::default()
        };
        let (mut text, mut binary) = (Vec::new(), Vec::new());
        write_csv_row(&r, &mut text);
        write_u64_row(&r, &mut binary);
        assert_eq!(String::from_utf8(text).unwrap(), "7,18446744073709551612,11,0,0,0,0,2097152,1,0,0,1,0,5\n");
        let numbers: Vec<u64> = binary.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().unwrap())).collect();
        assert_eq!(numbers, [7, u64::MAX - 3, 11, 0, 0, 0, 0, 0x20_0000, 1, 0, 0, 1, 0, 5]);
        assert_eq!(numbers.len(), CSV_HEADER.split(',').count());
    }

    #[test]
    fn rows_leave_the_window_in_order_and_a_late_answer_reaches_its_missed_row() {
        let mut pending = PendingRows::new();
        let mut written = Vec::new();
        for k in 0..(LATE_ANSWER_WINDOW as u64 + 10) {
            written.extend(pending.hold(row(k, k == 5 || k == 7)));
            if k == 9 {
                assert!(pending.add_late_answer(5, 11, 12, 13), "cycle 5 missed and is held");
                assert!(!pending.add_late_answer(5, 1, 1, 1), "only the first late answer is kept");
                assert!(!pending.add_late_answer(6, 1, 1, 1), "cycle 6 did not miss");
                assert!(!pending.add_late_answer(10, 1, 1, 1), "cycle 10 has not run");
            }
        }
        assert!(!pending.add_late_answer(7, 1, 1, 1), "cycle 7 has left the window");
        written.extend(pending.drain());
        assert_eq!(written.len(), LATE_ANSWER_WINDOW + 10);
        assert!(written.iter().enumerate().all(|(k, r)| r.cycle == k as u64), "in cycle order");
        let five = written[5];
        assert!(five.late && five.controller_receive_ns == 11 && five.controller_send_ns == 12);
        assert_eq!(five.torque_receive_ns, 13);
        assert!(!written[7].late);
    }
}
