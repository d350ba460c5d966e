//! What the plant streams live (`--live`): per kept cycle, the state at t_k, the applied torques
//! and the cycle's latencies, as flat JSON fields for PlotJuggler. The timestamp is the cycle's
//! simulated time t_k = k·h (in real time it runs with the wall clock).
//!
//! Each field is named by its path in `run.mcap`'s messages (`plant/state/q[0]`,
//! `timing/round_trip_ns`): PlotJuggler names the series `/plant/state/q[0]` both in the UDP
//! stream and in the recording, so one layout serves both.

use crate::timing_log::CycleTiming;
use ipc_types::JOINT_COUNT;
use pair_runtime::live::{LiveSource, TimeDecimator};
use pair_runtime::records::RecordSource;
use plant::telemetry::TelemetryRecord;

/// The plant's two logs, seen as one live source.
pub struct PlantLive {
    /// The telemetry log.
    pub telemetry: RecordSource<TelemetryRecord<JOINT_COUNT>>,
    /// The timing log (same index: one entry per cycle).
    pub timing: RecordSource<CycleTiming>,
    /// Which cycles are sent.
    pub decimator: TimeDecimator,
}

impl LiveSource for PlantLive {
    fn published(&self) -> usize {
        self.telemetry.published().len().min(self.timing.published().len())
    }

    fn fields(&self, index: usize, field: &mut dyn FnMut(&str, f64)) -> Option<f64> {
        let r = self.telemetry.published().get(index)?;
        let c = self.timing.published().get(index)?;
        if !self.decimator.keep(r.t) {
            return None;
        }
        let axes = ["x", "y", "z"];
        for (axis, v) in axes.iter().zip(r.base_position) {
            field(&format!("plant/state/base_position/{axis}"), v);
        }
        for (axis, v) in ["w", "x", "y", "z"].iter().zip(r.base_orientation_wxyz) {
            field(&format!("plant/state/base_orientation/{axis}"), v);
        }
        for (i, axis) in axes.iter().enumerate() {
            field(&format!("plant/state/base_linear_velocity/{axis}"), r.base_linear_velocity[i]);
            field(&format!("plant/state/base_angular_velocity/{axis}"), r.base_angular_velocity[i]);
            field(&format!("plant/applied/base_torque[{i}]"), r.base_torque[i]);
        }
        for j in 0..JOINT_COUNT {
            field(&format!("plant/state/q[{j}]"), r.q[j]);
            field(&format!("plant/state/qd[{j}]"), r.qd[j]);
            field(&format!("plant/applied/joint_torque[{j}]"), r.joint_torque[j]);
        }
        // The latencies as run.mcap's /timing has them (bench::summary::latency_samples).
        let answered = !c.missed && !c.rejected;
        let ns = |a: u64, b: u64| a.saturating_sub(b) as f64;
        if answered {
            field("timing/round_trip_ns", ns(c.torque_receive_ns, c.publish_ns));
            field("timing/compute_ns", ns(c.controller_send_ns, c.controller_receive_ns));
            field("timing/sensor_one_way_ns", ns(c.controller_receive_ns, c.publish_ns));
            field("timing/torque_one_way_ns", ns(c.torque_receive_ns, c.controller_send_ns));
        }
        if c.scheduled_ns > 0 {
            field("timing/wake_lateness_ns", ns(c.wake_ns, c.scheduled_ns));
        }
        field("timing/missed", f64::from(u8::from(c.missed)));
        field("timing/rejected", f64::from(u8::from(c.rejected)));
        field("timing/stalled", f64::from(u8::from(c.stalled)));
        field("timing/status", f64::from(c.status));
        Some(r.t)
    }
}
