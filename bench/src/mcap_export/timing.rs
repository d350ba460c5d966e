//! The messages of [`TOPIC_TIMING`](super::TOPIC_TIMING), one per `timing.csv` row: each cycle's
//! latencies and flags.

use foxglove::Encode;

/// `timing.csv` columns read, and their indexes in a row.
pub(super) const TIMING_COLUMNS: [&str; 11] = [
    "cycle",
    "scheduled_ns",
    "wake_ns",
    "publish_ns",
    "controller_receive_ns",
    "controller_send_ns",
    "torque_receive_ns",
    "status",
    "missed",
    "rejected",
    "stalled",
];
/// Columns an older `timing.csv` may lack (read as 0, as [`crate::summary::latency_samples`] does).
pub(super) const TIMING_OPTIONAL: [&str; 2] = ["rejected", "stalled"];
pub(super) const T_CYCLE: usize = 0;
const T_SCHEDULED: usize = 1;
pub(super) const T_WAKE: usize = 2;
const T_PUBLISH: usize = 3;
const T_C_RECEIVE: usize = 4;
const T_C_SEND: usize = 5;
const T_T_RECEIVE: usize = 6;
const T_STATUS: usize = 7;
const T_MISSED: usize = 8;
const T_REJECTED: usize = 9;
const T_STALLED: usize = 10;

/// A message of [`TOPIC_TIMING`](super::TOPIC_TIMING).
/// The latencies a cycle does not have (no answer, no schedule in lockstep) are absent: proto3
/// `optional` fields, so a reader tells "not measured" from 0.
#[derive(Debug, Clone, Encode)]
pub(super) struct CycleTiming {
    cycle: u64,
    round_trip_ns: Option<u64>,
    compute_ns: Option<u64>,
    sensor_one_way_ns: Option<u64>,
    torque_one_way_ns: Option<u64>,
    wake_lateness_ns: Option<u64>,
    missed: bool,
    rejected: bool,
    stalled: bool,
    status: u64,
}

impl CycleTiming {
    /// The latencies as [`crate::summary::latency_samples`] takes them (it subtracts in `f64`,
    /// which is exact below 2^53 ns, 104 days of uptime; this subtracts the integers).
    pub(super) fn from_row(r: &[u64]) -> Self {
        let diff = |a: usize, b: usize| r[a].saturating_sub(r[b]);
        // A rejected command's stamps are not trusted (it may be of another layout).
        let answered = r[T_MISSED] == 0 && r[T_REJECTED] == 0;
        let answer = |v: u64| answered.then_some(v);
        Self {
            cycle: r[T_CYCLE],
            round_trip_ns: answer(diff(T_T_RECEIVE, T_PUBLISH)),
            compute_ns: answer(diff(T_C_SEND, T_C_RECEIVE)),
            sensor_one_way_ns: answer(diff(T_C_RECEIVE, T_PUBLISH)),
            torque_one_way_ns: answer(diff(T_T_RECEIVE, T_C_SEND)),
            wake_lateness_ns: (r[T_SCHEDULED] > 0).then(|| diff(T_WAKE, T_SCHEDULED)),
            missed: r[T_MISSED] != 0,
            rejected: r[T_REJECTED] != 0,
            stalled: r[T_STALLED] != 0,
            status: r[T_STATUS],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latencies_are_those_of_the_summary_and_null_when_not_answered() {
        // cycle, scheduled, wake, publish, c_recv, c_send, t_recv, status, missed, rejected, stalled
        let answered = CycleTiming::from_row(&[3, 100, 110, 120, 150, 190, 230, 0, 0, 0, 0]);
        assert_eq!(answered.wake_lateness_ns, Some(10));
        assert_eq!(answered.sensor_one_way_ns, Some(30));
        assert_eq!(answered.compute_ns, Some(40));
        assert_eq!(answered.torque_one_way_ns, Some(40));
        assert_eq!(answered.round_trip_ns, Some(110));
        let missed = CycleTiming::from_row(&[4, 0, 110, 120, 0, 0, 0, 1, 1, 0, 0]);
        assert_eq!(missed.wake_lateness_ns, None, "lockstep has no schedule");
        assert_eq!((missed.round_trip_ns, missed.compute_ns, missed.missed), (None, None, true));
    }
}
