//! What the plant streams live (`--live`): per kept cycle, the state at t_k, the applied torques
//! and the cycle's latencies, as flat JSON fields for PlotJuggler. The timestamp is the cycle's
//! simulated time t_k = k·h (in real time it runs with the wall clock).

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
        for (i, v) in r.base_position.iter().enumerate() {
            field(&format!("plant.base_p{}_m", axes[i]), *v);
        }
        for (name, v) in ["w", "x", "y", "z"].iter().zip(r.base_orientation_wxyz) {
            field(&format!("plant.base_q{name}"), v);
        }
        for i in 0..3 {
            field(&format!("plant.base_v{}_mps", axes[i]), r.base_linear_velocity[i]);
            field(&format!("plant.base_w{}_radps", axes[i]), r.base_angular_velocity[i]);
            field(&format!("plant.base_tau_{}_nm", axes[i]), r.base_torque[i]);
        }
        for j in 0..JOINT_COUNT {
            field(&format!("plant.q{}_rad", j + 1), r.q[j]);
            field(&format!("plant.qd{}_radps", j + 1), r.qd[j]);
            field(&format!("plant.tau{}_nm", j + 1), r.joint_torque[j]);
        }
        let answered = !c.missed && !c.rejected;
        let us = |a: u64, b: u64| a.saturating_sub(b) as f64 / 1e3;
        if answered {
            field("timing.round_trip_us", us(c.torque_receive_ns, c.publish_ns));
            field("timing.compute_us", us(c.controller_send_ns, c.controller_receive_ns));
        }
        if c.scheduled_ns > 0 {
            field("timing.wake_lateness_us", us(c.wake_ns, c.scheduled_ns));
        }
        field("timing.missed", f64::from(u8::from(c.missed)));
        field("timing.rejected", f64::from(u8::from(c.rejected)));
        field("timing.stalled", f64::from(u8::from(c.stalled)));
        field("timing.status", f64::from(c.status));
        Some(r.t)
    }
}
