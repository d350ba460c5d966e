//! What one point's run gave, read from its run folder: whether the loop held, how hard it
//! pushed, and how much it oscillated before T. One row of `sweep.csv` after the inputs.

use bench::run_folder::{NoColumnError, ReadColumnsError, read_controller_log};
use bench::summary::Summary;
use controller::ControllerScenario;
use controller::performance::{DecayProfile, PerformanceFunction};
use ipc_types::JOINT_COUNT;
use pair_runtime::process::stats::{ControllerStats, StatsReadError, read_json};
use std::path::Path;

/// Why a point's run folder gave no results.
#[derive(Debug, thiserror::Error)]
pub enum PointResultError {
    /// `summary.json` or `controller_stats.json` is missing, unfinished or not what it should
    /// be.
    #[error(transparent)]
    Stats(#[from] StatsReadError),
    /// The controller's log (`controller.csv` or `controller.f64`) is missing or holds a cell
    /// that is not a number.
    #[error(transparent)]
    Records(#[from] ReadColumnsError),
    /// The controller's log lacks a column the results are computed from.
    #[error(transparent)]
    Column(#[from] NoColumnError),
}

/// Steps in the first second are not counted as saturated for [`PointResult::holds`]: a funnel
/// controller may start at its torque limit and still hold.
pub const SATURATION_GRACE_S: f64 = 1.0;

/// The results of one point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Every joint's q̃ and x inside their funnels at every step and inside their steady-state
    /// regions from T on, no funnel clamp, and no torque at its limit after
    /// [`SATURATION_GRACE_S`].
    pub holds: bool,
    /// Some joint's q̃ left the PTPPC's q funnel (for the traditional PPC: its practical bound).
    pub q_left_ptppc_funnel: bool,
    /// How much of the q funnel q̃ used at its worst, over joints and steps: 1 is the boundary.
    pub q_funnel_usage: f64,
    /// Every joint's x inside its funnel at every step.
    pub x_funnel_held: bool,
    /// Funnel clamp events (joints × steps, q and x).
    pub funnel_clamps: u64,
    /// Steps with a torque at its limit.
    pub saturated_steps: u64,
    /// Of those, the steps from [`SATURATION_GRACE_S`] on.
    pub saturated_steps_after_1s: u64,
    /// max |q̃| over joints from T on, rad (NaN if the run ended before T).
    pub worst_q_err_after_t: f64,
    /// max |x| over joints from T on, rad/s (NaN as above).
    pub worst_x_after_t: f64,
    /// Largest commanded |τ|, N m.
    pub peak_tau_nm: f64,
    /// RMS commanded τ over joints and steps, N m.
    pub rms_tau_nm: f64,
    /// Before T: the largest excursion of q̃ past zero, to the side opposite its start, rad.
    pub overshoot_q: f64,
    /// Before T: the same for x, rad/s.
    pub overshoot_x: f64,
    /// Before T: sign changes of q̃, summed over joints.
    pub zero_crossings_q: u64,
    /// Before T: sign changes of x, summed over joints.
    pub zero_crossings_x: u64,
    /// Before T: total variation Σ|q̃(k+1) − q̃(k)|, summed over joints, rad.
    pub total_variation_q: f64,
    /// Before T: the same for x, rad/s.
    pub total_variation_x: f64,
    /// How the plant's loop ended (`Completed` for a full run).
    pub plant_ending: String,
    /// Wall time of the plant's loop, s (the only column that differs between two runs of a
    /// point).
    pub run_time_s: f64,
    /// The control law that ran.
    pub law: String,
}

/// The names of the result columns, in `sweep.csv` order.
pub const RESULT_COLUMNS: [&str; 20] = [
    "holds",
    "q_left_ptppc_funnel",
    "q_funnel_usage",
    "x_funnel_held",
    "funnel_clamps",
    "saturated_steps",
    "saturated_steps_after_1s",
    "worst_q_err_after_t",
    "worst_x_after_t",
    "peak_tau_nm",
    "rms_tau_nm",
    "overshoot_q",
    "overshoot_x",
    "zero_crossings_q",
    "zero_crossings_x",
    "total_variation_q",
    "total_variation_x",
    "plant_ending",
    "run_time_s",
    "law",
];

/// How a signal oscillated before T.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Oscillation {
    overshoot: f64,
    crossings: u64,
    variation: f64,
}

impl Oscillation {
    /// Adds one joint's signal `v` over the steps with `t < t_end`.
    fn add(&mut self, t: &[f64], v: &[f64], t_end: f64) {
        let n = t.iter().take_while(|tk| **tk < t_end).count().min(v.len());
        let Some(first) = v.first() else { return };
        let start = first.signum();
        for k in 0..n {
            self.overshoot = self.overshoot.max(-start * v[k]);
            if k > 0 {
                self.variation += (v[k] - v[k - 1]).abs();
                if v[k] * v[k - 1] < 0.0 {
                    self.crossings += 1;
                }
            }
        }
    }
}

/// The fraction of its funnel `e` uses: 1 on the boundary, on the wide side (`α`) or the narrow
/// one (`δα`) as the branch of the run gives.
fn funnel_usage(e: f64, alpha: f64, delta: f64, non_negative: bool) -> f64 {
    let (wide, narrow) = if non_negative { (e, -e) } else { (-e, e) };
    (wide / alpha).max(narrow / (delta * alpha))
}

/// A flag as `sweep.csv` writes it.
fn yes_no(b: bool) -> String {
    if b { "yes".into() } else { "no".into() }
}

impl PointResult {
    /// Reads the results of the pair run folder `dir`, run from `scenario`.
    pub fn read(dir: &Path, scenario: &ControllerScenario) -> Result<Self, PointResultError> {
        let summary: Summary = read_json(&dir.join("summary.json"))?;
        let ctrl: ControllerStats = read_json(&dir.join("controller_stats.json"))?;
        let log = read_controller_log(dir, None)?;
        let c = &scenario.controller;
        let t = log.column("t_s")?;
        let profile = DecayProfile::PrescribedTime { settling_time_s: c.settling_time_s, gamma: c.gamma };
        let (mut q_usage, mut saturated_after, mut sum_sq, mut n_tau) = (0.0f64, 0u64, 0.0, 0usize);
        let (mut osc_q, mut osc_x) = (Oscillation::default(), Oscillation::default());
        let mut at_limit = vec![false; t.len()];
        for i in 0..JOINT_COUNT {
            let j = i + 1;
            let q_err = log.column(&format!("q_err_{j}"))?;
            let x = log.column(&format!("x_{j}"))?;
            let alpha_logged = log.column(&format!("alpha_q_{j}"))?;
            let tau = log.column(&format!("tau_{j}"))?;
            let funnel =
                PerformanceFunction { profile, initial: c.funnel_q.initial.0[i], steady: c.funnel_q.steady.0[i] };
            let branch = ctrl.q_branch_non_negative.get(i).copied().unwrap_or(true);
            let limit = c.torque_limit_nm.0[i];
            for k in 0..t.len() {
                // A law without a q funnel logs NaN; it is judged against the PTPPC's, as the
                // summary judges it.
                let alpha = if alpha_logged[k].is_finite() { alpha_logged[k] } else { funnel.value(t[k]) };
                q_usage = q_usage.max(funnel_usage(q_err[k], alpha, c.delta, branch));
                at_limit[k] |= tau[k].abs() >= limit;
                sum_sq += tau[k] * tau[k];
                n_tau += 1;
            }
            osc_q.add(&t, &q_err, c.settling_time_s);
            osc_x.add(&t, &x, c.settling_time_s);
        }
        for (k, at) in at_limit.iter().enumerate() {
            if *at && t[k] >= SATURATION_GRACE_S {
                saturated_after += 1;
            }
        }
        let all = |f: &dyn Fn(&bench::summary::JointSummary) -> Option<bool>| {
            !summary.joints.is_empty() && summary.joints.iter().all(|j| f(j) == Some(true))
        };
        // NaN unless every joint has a value (a run that ended before T has none).
        let worst = |f: &dyn Fn(&bench::summary::JointSummary) -> Option<f64>| {
            let values: Option<Vec<f64>> = summary.joints.iter().map(f).collect();
            match values {
                Some(v) if !v.is_empty() => v.into_iter().fold(f64::NEG_INFINITY, f64::max),
                _ => f64::NAN,
            }
        };
        let q_held = all(&|j| j.q_inside_funnel_always);
        let x_held = all(&|j| j.x_inside_funnel_always);
        let steady = all(&|j| j.q_inside_steady_region_after_t) && all(&|j| j.x_inside_steady_region_after_t);
        let result = Self {
            holds: q_held && x_held && steady && summary.funnel_clamps == 0 && saturated_after == 0,
            q_left_ptppc_funnel: !q_held,
            q_funnel_usage: q_usage,
            x_funnel_held: x_held,
            funnel_clamps: summary.funnel_clamps,
            saturated_steps: ctrl.saturated_steps,
            saturated_steps_after_1s: saturated_after,
            worst_q_err_after_t: worst(&|j| j.worst_abs_q_err_after_t),
            worst_x_after_t: worst(&|j| j.worst_abs_x_after_t),
            peak_tau_nm: summary.joints.iter().map(|j| j.max_abs_tau).fold(0.0, f64::max),
            rms_tau_nm: if n_tau == 0 { 0.0 } else { (sum_sq / n_tau as f64).sqrt() },
            overshoot_q: osc_q.overshoot.max(0.0),
            overshoot_x: osc_x.overshoot.max(0.0),
            zero_crossings_q: osc_q.crossings,
            zero_crossings_x: osc_x.crossings,
            total_variation_q: osc_q.variation,
            total_variation_x: osc_x.variation,
            plant_ending: format!("{:?}", summary.plant_ending),
            run_time_s: summary.loop_wall_s,
            law: summary.law,
        };
        Ok(result)
    }

    /// The cells of [`RESULT_COLUMNS`]. Numbers are written in Rust's shortest form that reads
    /// back to the same `f64`.
    pub fn cells(&self) -> Vec<String> {
        vec![
            yes_no(self.holds),
            yes_no(self.q_left_ptppc_funnel),
            self.q_funnel_usage.to_string(),
            yes_no(self.x_funnel_held),
            self.funnel_clamps.to_string(),
            self.saturated_steps.to_string(),
            self.saturated_steps_after_1s.to_string(),
            self.worst_q_err_after_t.to_string(),
            self.worst_x_after_t.to_string(),
            self.peak_tau_nm.to_string(),
            self.rms_tau_nm.to_string(),
            self.overshoot_q.to_string(),
            self.overshoot_x.to_string(),
            self.zero_crossings_q.to_string(),
            self.zero_crossings_x.to_string(),
            self.total_variation_q.to_string(),
            self.total_variation_x.to_string(),
            self.plant_ending.clone(),
            self.run_time_s.to_string(),
            self.law.clone(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillation_counts_crossings_variation_and_overshoot_before_t_only() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = [1.0, -0.5, 0.25, -0.1, 5.0];
        let mut o = Oscillation::default();
        o.add(&t, &v, 3.5);
        assert_eq!(o.crossings, 3);
        assert!((o.variation - (1.5 + 0.75 + 0.35)).abs() < 1e-12);
        assert_eq!(o.overshoot, 0.5);
    }

    #[test]
    fn funnel_usage_is_one_on_either_boundary() {
        assert_eq!(funnel_usage(0.2, 0.2, 0.5, true), 1.0);
        assert_eq!(funnel_usage(-0.1, 0.2, 0.5, true), 1.0);
        assert_eq!(funnel_usage(-0.2, 0.2, 0.5, false), 1.0);
        assert!(funnel_usage(0.05, 0.2, 0.5, true) < 1.0);
    }
}
