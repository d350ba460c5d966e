//! What the controller streams live (`--live`): per kept step, the law's per-joint signals and
//! its torque and status, as flat JSON fields for PlotJuggler. The timestamp is the step's time
//! since start, t − t0 (the plant's simulated time, which starts at 0).
//!
//! Each field is named by its path in `run.mcap`'s `/controller/step` (`controller/step/q_err[0]`),
//! so PlotJuggler names the series of the UDP stream and of the recording alike.

use controller::diagnostics_log::LogRecord;
use ipc_types::JOINT_COUNT;
use pair_runtime::live::{LiveSource, TimeDecimator};
use pair_runtime::records::RecordSource;

/// The controller's log, seen as a live source.
pub struct ControllerLive {
    /// The log.
    pub log: RecordSource<LogRecord>,
    /// Which steps are sent (the same cycles as the plant's stream).
    pub decimator: TimeDecimator,
}

impl LiveSource for ControllerLive {
    fn published(&self) -> usize {
        self.log.published().len()
    }

    fn fields(&self, index: usize, field: &mut dyn FnMut(&str, f64)) -> Option<f64> {
        let r = self.log.published().get(index)?;
        let d = &r.diagnostics;
        if !self.decimator.keep(d.time_s) {
            return None;
        }
        for j in 0..JOINT_COUNT {
            field(&format!("controller/step/q_err[{j}]"), d.q_err_rad[j]);
            field(&format!("controller/step/x[{j}]"), d.x[j]);
            field(&format!("controller/step/omega[{j}]"), d.velocity_estimate_rad_s[j]);
            field(&format!("controller/step/alpha_q[{j}]"), d.alpha_q[j]);
            field(&format!("controller/step/alpha_x[{j}]"), d.alpha_x[j]);
            field(&format!("controller/step/tau[{j}]"), r.output.tau_nm[j]);
        }
        field("controller/step/status", f64::from(r.output.status.0));
        Some(d.time_s)
    }
}
