//! Traditional prescribed performance control, the paper's comparison in section 4: an
//! exponential funnel, eq. (52), on the auxiliary state x only.
//!
//! ```text
//! x   = ξ q̃ + ω̃,   α_x(t) = (α⁰ − α^∞) e^(−βt) + α^∞   (52)
//! τ   = −k R_x η_x                                      N m
//! ```
//!
//! q̃ has no funnel of its own: it is bounded only through x, which is why a joint can cross the
//! bound the PTPPC would have imposed (the paper's q̃₅).

use crate::funnel::FunnelSet;
use crate::law::{ControlLaw, InitialConditionError, StepCounters, StepDiagnostics, StepOutput};
use crate::tracking::{TrackingCore, TrackingErrors, check_auxiliary_funnels};
use crate::transform::Branch;
use ipc_types::status;

/// Exponential-funnel PPC on x only.
#[derive(Debug, Clone)]
pub struct TraditionalPpc {
    core: TrackingCore,
    funnel_x: FunnelSet,
    k: [f64; 6],
    /// Sign of q̃(0) per joint, for diagnostics (q̃ has no funnel here).
    q_branch_non_negative: [bool; 6],
    diagnostics: StepDiagnostics,
}

impl TraditionalPpc {
    /// Assembles the law from validated parts (see [`crate::config::ControllerConfig::build`]).
    pub(crate) fn new(core: TrackingCore, funnel_x: FunnelSet, k: [f64; 6]) -> Self {
        Self { core, funnel_x, k, q_branch_non_negative: [true; 6], diagnostics: StepDiagnostics::default() }
    }

    #[inline]
    fn control(&mut self, e: &TrackingErrors) -> StepOutput {
        let phi = self.funnel_x.profile.evaluate(e.since_start_s);
        let fx = self.funnel_x.evaluate(phi, &e.x);
        let mut tau = [0.0; 6];
        let mut bits = e.status_bits;
        for i in 0..6 {
            tau[i] = -self.k[i] * fx[i].r * fx[i].eta;
            if fx[i].clamped {
                bits |= status::CLAMP_X_JOINT0 << i;
                self.core.counters.x_clamps[i] += 1;
            }
        }
        self.diagnostics = StepDiagnostics {
            time_s: e.since_start_s,
            q_ref_rad: e.q_ref,
            qd_ref_rad_s: e.qd_ref,
            q_err_rad: e.q_err,
            velocity_estimate_rad_s: e.velocity,
            x: e.x,
            alpha_q: [f64::INFINITY; 6],
            alpha_x: fx.map(|f| f.alpha),
            delta: self.funnel_x.delta,
            q_branch_non_negative: self.q_branch_non_negative,
            x_branch_non_negative: self.funnel_x.branches.map(|b| b == Branch::NonNegative),
        };
        self.core.finish(tau, bits)
    }
}

impl ControlLaw for TraditionalPpc {
    fn name(&self) -> &'static str {
        "traditional_ppc"
    }

    fn start(&mut self, t0: f64, q0: &[f64; 6]) -> Result<StepOutput, InitialConditionError> {
        let e = self.core.start(t0, q0)?;
        check_auxiliary_funnels(&self.funnel_x, &e)?;
        self.funnel_x.fix_branches(&e.x);
        self.q_branch_non_negative = e.q_err.map(|v| Branch::for_initial_error(v) == Branch::NonNegative);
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
