//! Prescribed-time prescribed-performance control (PTPPC), eqs. (20)–(29).
//!
//! ```text
//! x   = ξ q̃ + ω̃                                   (20)  auxiliary state, rad/s
//! α_q, α_x: eq. (6) with one T and γ               (21)–(22)
//! θ_q = q̃/α_q, θ_x = x/α_x → η = μ(θ), R = μ′/α    (25)–(28)
//! τ   = −R_q q̃ − η_q − k R_x η_x                    (29)  N m
//! ```
//!
//! All matrices are diagonal, so the law is six independent scalar laws sharing a clock.

use crate::funnel::{FunnelSample, FunnelSet};
use crate::law::{ControlLaw, InitialConditionError, StepCounters, StepDiagnostics, StepOutput};
use crate::performance::DecayProfile;
use crate::tracking::{TrackingCore, TrackingErrors, check_angle_funnels, check_auxiliary_funnels};
use crate::transform::Branch;
use ipc_types::status;

/// The paper's controller: funnels on q̃ and x, both narrowing to their steady width at T.
#[derive(Debug, Clone)]
pub struct Ptppc {
    core: TrackingCore,
    funnel_q: FunnelSet,
    funnel_x: FunnelSet,
    k: [f64; 6],
    diagnostics: StepDiagnostics,
}

impl Ptppc {
    /// Assembles the law from validated parts (see [`crate::config::ControllerConfig::build`]).
    pub(crate) fn new(core: TrackingCore, funnel_q: FunnelSet, funnel_x: FunnelSet, k: [f64; 6]) -> Self {
        Self { core, funnel_q, funnel_x, k, diagnostics: StepDiagnostics::default() }
    }

    /// Eq. (29) for one accepted sample.
    #[inline]
    fn control(&mut self, e: &TrackingErrors) -> StepOutput {
        // One shared profile: the paper imposes identical γ and T on both funnels.
        let phi = self.funnel_q.profile.evaluate(e.since_start_s);
        let fq = self.funnel_q.evaluate(phi, &e.q_err);
        let fx = self.funnel_x.evaluate(phi, &e.x);
        let mut tau = [0.0; 6];
        let mut bits = e.status_bits;
        for i in 0..6 {
            tau[i] = -fq[i].r * fq[i].error_used - fq[i].eta - self.k[i] * fx[i].r * fx[i].eta;
            if fq[i].clamped {
                bits |= status::CLAMP_Q_JOINT0 << i;
                self.core.counters.q_clamps[i] += 1;
            }
            if fx[i].clamped {
                bits |= status::CLAMP_X_JOINT0 << i;
                self.core.counters.x_clamps[i] += 1;
            }
        }
        self.record(e, &fq, &fx);
        self.core.finish(tau, bits)
    }

    fn record(&mut self, e: &TrackingErrors, fq: &[FunnelSample; 6], fx: &[FunnelSample; 6]) {
        self.diagnostics = StepDiagnostics {
            time_s: e.since_start_s,
            q_ref_rad: e.q_ref,
            qd_ref_rad_s: e.qd_ref,
            q_err_rad: e.q_err,
            velocity_estimate_rad_s: e.velocity,
            x: e.x,
            alpha_q: fq.map(|f| f.alpha),
            alpha_x: fx.map(|f| f.alpha),
            delta: self.funnel_q.delta,
            q_branch_non_negative: self.funnel_q.branches.map(|b| b == Branch::NonNegative),
            x_branch_non_negative: self.funnel_x.branches.map(|b| b == Branch::NonNegative),
        };
    }

    /// Theorem 1's lower bound on ξ: max over t and joints of H_q = −α̇_q/α_q, 1/s.
    pub fn xi_lower_bound(&self) -> f64 {
        self.funnel_q.max_decay_rate()
    }

    /// The shared decay profile of both funnels.
    pub fn profile(&self) -> DecayProfile {
        self.funnel_q.profile
    }
}

impl ControlLaw for Ptppc {
    fn name(&self) -> &'static str {
        "ptppc"
    }

    fn start(&mut self, t0: f64, q0: &[f64; 6]) -> Result<StepOutput, InitialConditionError> {
        let e = self.core.start(t0, q0)?;
        check_angle_funnels(&self.funnel_q, &e)?;
        check_auxiliary_funnels(&self.funnel_x, &e)?;
        self.funnel_q.fix_branches(&e.q_err);
        self.funnel_x.fix_branches(&e.x);
        self.core.commit_start(t0);
        Ok(self.control(&e))
    }

    #[inline]
    fn step(&mut self, t: f64, q: &[f64; 6]) -> StepOutput {
        match self.core.accept(t, q) {
            Ok(e) => self.control(&e),
            Err(safe) => safe,
        }
    }

    fn diagnostics(&self) -> &StepDiagnostics {
        &self.diagnostics
    }

    fn counters(&self) -> &StepCounters {
        &self.core.counters
    }

    fn reset(&mut self) {
        self.core.reset();
    }
}
