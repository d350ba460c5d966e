//! Prescribed-time prescribed-performance control (PTPPC), eqs. (20)–(29).
//!
//! ```text
//! x   = ξ q̃ + ω̃                                   (20)  auxiliary state, rad/s
//! α_q, α_x: eq. (6) with one T and γ               (21)–(22)
//! θ_q = q̃/α_q, θ_x = x/α_x → η = μ(θ), R = μ′/α    (25)–(28)
//! τ   = −R_q q̃ − η_q − k R_x η_x                    (29)  N m
//! ```
//!
//! All matrices are diagonal, so the law is `N` independent scalar laws sharing a clock.

use crate::funnel::FunnelSet;
use crate::funnel_law::{FunnelLaw, FunnelTerms, FunnelTorque, sealed};
use crate::law::InitialConditionError;
use crate::params::PtppcParams;
use crate::performance::DecayProfile;
use crate::reference::Reference;
use crate::td::TrackingDifferentiator;
use crate::tracking::{TrackingCore, TrackingErrors, check_angle_funnels, check_auxiliary_funnels};
use crate::transform::Branch;
use crate::validation::ConfigError;
use ipc_types::JOINT_COUNT;

/// The paper's controller for `N` joints (default 6): funnels on q̃ and x, both narrowing to their
/// steady width at T. Built by `Ptppc::new` from [`PtppcParams`]; runs as a
/// [`ControlLaw`](crate::ControlLaw).
pub type Ptppc<const N: usize = JOINT_COUNT> = FunnelLaw<N, PtppcTerms<N>>;

/// The PTPPC's funnel terms: eq. (29) on funnels of q̃ and x.
#[derive(Debug, Clone)]
pub struct PtppcTerms<const N: usize> {
    funnel_q: FunnelSet<N>,
    funnel_x: FunnelSet<N>,
    k: [f64; N],
}

impl<const N: usize> sealed::Sealed for PtppcTerms<N> {}

impl<const N: usize> FunnelTerms<N> for PtppcTerms<N> {
    const NAME: &'static str = "ptppc";

    fn check_initial(&self, first: &TrackingErrors<N>) -> Result<(), InitialConditionError> {
        check_angle_funnels(&self.funnel_q, first)?;
        check_auxiliary_funnels(&self.funnel_x, first)
    }

    fn fix_branches(&mut self, first: &TrackingErrors<N>) {
        self.funnel_q.fix_branches(&first.q_err);
        self.funnel_x.fix_branches(&first.x);
    }

    /// Eq. (29) for one accepted sample.
    #[inline]
    fn evaluate(&self, e: &TrackingErrors<N>) -> FunnelTorque<N> {
        // One shared profile: the paper imposes identical γ and T on both funnels.
        let phi = self.funnel_q.profile.evaluate(e.since_start_s);
        let fq = self.funnel_q.evaluate(phi, &e.q_err);
        let fx = self.funnel_x.evaluate(phi, &e.x);
        let mut out = FunnelTorque {
            tau_nm: [0.0; N],
            alpha_q: [0.0; N],
            alpha_x: [0.0; N],
            q_clamped: [false; N],
            x_clamped: [false; N],
        };
        for i in 0..N {
            out.tau_nm[i] = -fq[i].r * fq[i].error_used - fq[i].eta - self.k[i] * fx[i].r * fx[i].eta;
            out.alpha_q[i] = fq[i].alpha;
            out.alpha_x[i] = fx[i].alpha;
            out.q_clamped[i] = fq[i].clamped;
            out.x_clamped[i] = fx[i].clamped;
        }
        out
    }

    fn delta(&self) -> f64 {
        self.funnel_q.delta
    }

    fn branches_non_negative(&self) -> ([bool; N], [bool; N]) {
        (
            self.funnel_q.branches.map(|b| b == Branch::NonNegative),
            self.funnel_x.branches.map(|b| b == Branch::NonNegative),
        )
    }
}

impl<const N: usize> FunnelLaw<N, PtppcTerms<N>> {
    /// A PTPPC tracking `reference`, after checking `params` (then the reference) against every
    /// rule; the error names the first broken one (see [`PtppcParams::validate`]).
    pub fn new(params: PtppcParams<N>, reference: Reference<N>) -> Result<Self, ConfigError> {
        params.validate()?;
        reference.validate()?;
        let td = TrackingDifferentiator::new(params.td.gains, params.td.substeps);
        let core = TrackingCore::new(td, reference, params.xi, params.torque_limit_nm);
        let terms = PtppcTerms { funnel_q: params.funnel_q_set(), funnel_x: params.funnel_x_set(), k: params.k };
        Ok(Self::from_parts(core, terms))
    }

    /// Theorem 1's lower bound on ξ: max over t and joints of H_q = −α̇_q/α_q, 1/s.
    pub fn xi_lower_bound(&self) -> f64 {
        self.terms().funnel_q.max_decay_rate()
    }

    /// The shared decay profile of both funnels.
    pub fn profile(&self) -> DecayProfile {
        self.terms().funnel_q.profile
    }
}
