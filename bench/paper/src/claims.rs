//! The paper's section-4 claims, checked by numbers from run folders.
//!
//! Each claim names the scenarios it compares, the measured values, and whether it holds. The
//! report writes them as a table (`REPORT.md`) and as `claims.json`, which CI checks.

use bench::run_folder::{Columns, NoColumnError, ReadColumnsError};
use bench::summary::{JointSummary, Summary};
use ipc_types::JOINT_COUNT;
use pair_runtime::process::stats::{StatsReadError, read_json};
use serde::Serialize;
use std::path::Path;

/// Why a run folder's files could not be read for the claims.
#[derive(Debug, thiserror::Error)]
pub enum RunFactsError {
    /// `summary.json` is missing, unfinished or not a summary.
    #[error(transparent)]
    Summary(#[from] StatsReadError),
    /// `controller.csv` or `telemetry.csv` is missing or holds a cell that is not a number.
    #[error(transparent)]
    Records(#[from] ReadColumnsError),
}

/// One checked claim.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Claim {
    /// Stable identifier, e.g. `s1_converges_before_t`.
    pub id: &'static str,
    /// The claim in the paper's words.
    pub statement: &'static str,
    /// Scenarios it rests on.
    pub scenarios: &'static str,
    /// What was measured, in words with numbers.
    pub measured: String,
    /// Whether the measurement supports the claim.
    pub holds: bool,
}

/// What the claims need from one run folder.
#[derive(Debug, Clone)]
pub struct RunFacts {
    /// `summary.json`.
    pub summary: Summary,
    /// `controller.csv`.
    pub log: Columns,
    /// `telemetry.csv`.
    pub telemetry: Columns,
}

impl RunFacts {
    /// Reads a pair's run folder.
    pub fn read(dir: &Path) -> Result<Self, RunFactsError> {
        Ok(Self {
            summary: read_json(&dir.join("summary.json"))?,
            log: Columns::read(&dir.join(controller::diagnostics_log::CSV_NAME))?,
            telemetry: Columns::read(&dir.join("telemetry.csv"))?,
        })
    }

    fn joints(&self) -> &[JointSummary] {
        &self.summary.joints
    }

    fn all_joints(&self, holds: impl Fn(&JointSummary) -> bool) -> bool {
        !self.joints().is_empty() && self.joints().iter().all(holds)
    }

    /// Largest commanded |τ| over all joints, N m.
    pub fn peak_torque(&self) -> f64 {
        self.joints().iter().map(|j| j.max_abs_tau).fold(0.0, f64::max)
    }

    /// Root-mean-square commanded torque over all joints and steps, N m: the control effort (the
    /// peak sits at t = 0, where every T gives the same first torque, so it cannot tell them apart).
    pub fn rms_torque(&self) -> Result<f64, NoColumnError> {
        let (mut sum, mut n) = (0.0, 0usize);
        for j in 1..=JOINT_COUNT {
            for v in self.log.column(&format!("tau_{j}"))? {
                sum += v * v;
                n += 1;
            }
        }
        Ok(if n == 0 { 0.0 } else { (sum / n as f64).sqrt() })
    }

    /// Latest settling time over joints (q̃ and x), s; infinite if one never settles.
    pub fn latest_settling(&self) -> f64 {
        self.joints()
            .iter()
            .flat_map(|j| [j.settled_at_s, j.x_settled_at_s])
            .map(|t| t.unwrap_or(f64::INFINITY))
            .fold(0.0, f64::max)
    }

    /// Largest overshoot over joints, rad: how far q̃ crossed zero to the side opposite its start.
    pub fn peak_overshoot(&self) -> Result<f64, NoColumnError> {
        let mut worst: f64 = 0.0;
        for j in 1..=JOINT_COUNT {
            let e = self.log.column(&format!("q_err_{j}"))?;
            let sign = e.first().copied().unwrap_or(0.0).signum();
            worst = e.iter().fold(worst, |m, v| m.max(-sign * v));
        }
        Ok(worst)
    }

    /// Largest TD velocity error |ω − q̇| over joints in the simulated-time window [from, to), rad/s.
    pub fn td_error(&self, from_s: f64, to_s: f64) -> Result<f64, NoColumnError> {
        let t = self.log.column("t_s")?;
        let mut worst: f64 = 0.0;
        for j in 1..=JOINT_COUNT {
            let omega = self.log.column(&format!("omega_{j}"))?;
            let qd = self.telemetry.column(&format!("qd{j}_radps"))?;
            for k in 0..t.len().min(qd.len()) {
                if t[k] >= from_s && t[k] < to_s {
                    worst = worst.max((omega[k] - qd[k]).abs());
                }
            }
        }
        Ok(worst)
    }

    fn funnels_held(&self) -> bool {
        self.all_joints(|j| j.q_inside_funnel_always == Some(true))
            && self.all_joints(|j| j.x_inside_funnel_always == Some(true))
    }

    fn held_bounds(&self) -> bool {
        self.funnels_held() && self.summary.funnel_clamps == 0
    }
}

fn bounds_claim(id: &'static str, scenarios: &'static str, run: &RunFacts) -> Claim {
    let t = run.summary.settling_time_s;
    let settled = run.latest_settling();
    Claim {
        id,
        statement: "all joint errors and auxiliary states stay inside their funnels and reach their stability regions before T",
        scenarios,
        measured: format!(
            "funnels held at every step: {}; funnel clamps {}; last entry into the steady-state region at {settled:.3} s (T = {t} s); inside it from T on: {}",
            run.funnels_held(),
            run.summary.funnel_clamps,
            run.all_joints(|j| j.q_inside_steady_region_after_t == Some(true))
                && run.all_joints(|j| j.x_inside_steady_region_after_t == Some(true))
        ),
        holds: run.held_bounds()
            && settled <= t
            && run.all_joints(|j| j.q_inside_steady_region_after_t == Some(true))
            && run.all_joints(|j| j.x_inside_steady_region_after_t == Some(true)),
    }
}

/// The claims that the runs at hand can decide; a claim whose scenarios were not run is left out.
pub fn evaluate(runs: &std::collections::BTreeMap<String, RunFacts>) -> Result<Vec<Claim>, NoColumnError> {
    let mut claims = Vec::new();
    let get = |name: &str| runs.get(name);
    if let Some(s1) = get("s1") {
        claims.push(bounds_claim("s1_bounds_and_convergence_before_t", "S1", s1));
        let early = s1.td_error(0.0, 1.0)?;
        let late = s1.td_error(30.0, 40.0)?;
        claims.push(Claim {
            id: "s1_td_error_converges",
            statement: "the TD's velocity estimation error converges to (near) zero after a short transient",
            scenarios: "S1",
            measured: format!("max |ω − q̇| over t < 1 s: {early:.3e} rad/s; over 30–40 s: {late:.3e} rad/s"),
            holds: late < 1e-3 && late < 0.01 * early,
        });
    }
    if let Some(s2) = get("s2") {
        claims.push(bounds_claim("s2_bounds_and_convergence_before_t", "S2", s2));
    }
    if let Some(s3) = get("s3") {
        claims.push(bounds_claim("s3_bounds_and_convergence_before_t", "S3", s3));
    }
    if let (Some(s1), Some(s3)) = (get("s1"), get("s3")) {
        let (a, b) = (s1.rms_torque()?, s3.rms_torque()?);
        claims.push(Claim {
            id: "s3_needs_less_torque_than_s1",
            statement: "a longer prescribed time (T = 30 s) needs smaller control torques than T = 20 s",
            scenarios: "S1, S3",
            measured: format!(
                "RMS |τ| over 40 s: T = 20 s {a:.4} N m, T = 30 s {b:.4} N m; peak |τ| (at t = 0, equal by construction) {:.3} vs {:.3} N m",
                s1.peak_torque(),
                s3.peak_torque()
            ),
            holds: b < a,
        });
    }
    if let (Some(s1), Some(s2)) = (get("s1"), get("s2")) {
        let (o1, o2) = (s1.peak_overshoot()?, s2.peak_overshoot()?);
        let (t1, t2) = (s1.rms_torque()?, s2.rms_torque()?);
        claims.push(Claim {
            id: "base_motion_and_disturbance_increase_overshoot_and_torque",
            statement: "base motion and the disturbance increase the joint-angle overshoot and the control torques",
            scenarios: "S1, S2",
            measured: format!(
                "peak overshoot: with base PD + disturbance {o1:.3e} rad, without {o2:.3e} rad; RMS |τ| over 40 s: {t1:.4} N m vs {t2:.4} N m"
            ),
            holds: o1 > o2 && t1 > t2,
        });
    }
    if let Some(s5) = get("s5") {
        let crossed: Vec<String> = s5
            .joints()
            .iter()
            .filter(|j| j.q_inside_funnel_always == Some(false))
            .map(|j| format!("q̃{}", j.joint))
            .collect();
        claims.push(Claim {
            id: "traditional_ppc_lets_a_state_cross_its_practical_bound",
            statement: "the traditional PPC bounds only x, so some joint error crosses the practical (PTPPC) bound",
            scenarios: "S5",
            measured: if crossed.is_empty() {
                format!(
                    "no joint error left the PTPPC's q funnel; x held its exponential funnel: {}; peak |τ| {:.3} N m",
                    s5.all_joints(|j| j.x_inside_funnel_always == Some(true)),
                    s5.peak_torque()
                )
            } else {
                format!("outside the PTPPC's q funnel at some step: {}", crossed.join(", "))
            },
            holds: !crossed.is_empty(),
        });
    }
    if let Some(s4) = get("s4") {
        claims.push(Claim {
            id: "s4_as_printed_holds_at_1_khz",
            statement: "time-varying tracking (eq. 51) with α^T_x = 0.01 keeps every state inside its funnel",
            scenarios: "S4 (as printed, started on the reference)",
            measured: format!(
                "funnel clamps {} (θ left Ω between samples); x held its funnel on every joint: {}; peak |τ| {:.1} N m (limit 100). \
                 By lockstep search (`feasibility`) the loop holds (no clamp, no torque at its limit) down to α^T_x ≈ 0.095 rad/s; the c·h/I rule predicts 0.074",
                s4.summary.funnel_clamps,
                s4.all_joints(|j| j.x_inside_funnel_always == Some(true)),
                s4.peak_torque()
            ),
            holds: s4.held_bounds(),
        });
    }
    if let Some(s4h) = get("s4_holdable") {
        let worst_q = s4h.joints().iter().filter_map(|j| j.worst_abs_q_err_after_t).fold(0.0, f64::max);
        claims.push(bounds_claim("s4_holdable_bounds_and_convergence_before_t", "S4 with α^T_x = 0.1", s4h));
        claims.last_mut().expect("just pushed").measured.push_str(&format!("; worst |q̃| after T {worst_q:.2e} rad"));
    }
    Ok(claims)
}

/// The claims as a Markdown table.
pub fn markdown_table(claims: &[Claim]) -> String {
    let mut out = String::from("| claim | scenarios | measured | holds |\n|---|---|---|---|\n");
    for c in claims {
        out.push_str(&format!(
            "| {} (`{}`) | {} | {} | {} |\n",
            c.statement,
            c.id,
            c.scenarios,
            c.measured.replace('|', "\\|"),
            if c.holds { "yes" } else { "**no**" }
        ));
    }
    out
}
