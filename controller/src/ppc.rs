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
use crate::funnel_law::{FunnelLaw, FunnelTerms, FunnelTorque, sealed};
use crate::law::InitialConditionError;
use crate::params::TraditionalPpcParams;
use crate::reference::Reference;
use crate::td::TrackingDifferentiator;
use crate::tracking::{TrackingCore, TrackingErrors, check_auxiliary_funnels};
use crate::transform::Branch;
use crate::validation::ConfigError;
use ipc_types::JOINT_COUNT;

/// Exponential-funnel PPC on x only, for `N` joints (default 6). Built by `TraditionalPpc::new`
/// from [`TraditionalPpcParams`]; runs as a [`ControlLaw`](crate::ControlLaw).
pub type TraditionalPpc<const N: usize = JOINT_COUNT> = FunnelLaw<N, TraditionalPpcTerms<N>>;

/// The traditional PPC's funnel terms: τ = −k R_x η_x on an exponential funnel of x.
#[derive(Debug, Clone)]
pub struct TraditionalPpcTerms<const N: usize> {
    funnel_x: FunnelSet<N>,
    k: [f64; N],
    /// Sign of q̃(0) per joint, for diagnostics (q̃ has no funnel here).
    q_branch_non_negative: [bool; N],
}

impl<const N: usize> sealed::Sealed for TraditionalPpcTerms<N> {}

impl<const N: usize> FunnelTerms<N> for TraditionalPpcTerms<N> {
    const NAME: &'static str = "traditional_ppc";

    fn check_initial(&self, first: &TrackingErrors<N>) -> Result<(), InitialConditionError> {
        check_auxiliary_funnels(&self.funnel_x, first)
    }

    fn fix_branches(&mut self, first: &TrackingErrors<N>) {
        self.funnel_x.fix_branches(&first.x);
        self.q_branch_non_negative = first.q_err.map(|v| Branch::for_initial_error(v) == Branch::NonNegative);
    }

    #[inline]
    fn evaluate(&self, e: &TrackingErrors<N>) -> FunnelTorque<N> {
        let phi = self.funnel_x.profile.evaluate(e.since_start_s);
        let fx = self.funnel_x.evaluate(phi, &e.x);
        let mut out = FunnelTorque {
            tau_nm: [0.0; N],
            alpha_q: [f64::INFINITY; N],
            alpha_x: [0.0; N],
            q_clamped: [false; N],
            x_clamped: [false; N],
        };
        for i in 0..N {
            out.tau_nm[i] = -self.k[i] * fx[i].r * fx[i].eta;
            out.alpha_x[i] = fx[i].alpha;
            out.x_clamped[i] = fx[i].clamped;
        }
        out
    }

    fn delta(&self) -> f64 {
        self.funnel_x.delta
    }

    fn branches_non_negative(&self) -> ([bool; N], [bool; N]) {
        (self.q_branch_non_negative, self.funnel_x.branches.map(|b| b == Branch::NonNegative))
    }
}

impl<const N: usize> FunnelLaw<N, TraditionalPpcTerms<N>> {
    /// A traditional PPC tracking `reference`, after checking `params` (then the reference)
    /// against every rule; the error names the first broken one (see
    /// [`TraditionalPpcParams::validate`]).
    pub fn new(params: TraditionalPpcParams<N>, reference: Reference<N>) -> Result<Self, ConfigError> {
        params.validate()?;
        reference.validate()?;
        let td = TrackingDifferentiator::new(params.td.gains, params.td.substeps);
        let core = TrackingCore::new(td, reference, params.xi, params.torque_limit_nm);
        let terms =
            TraditionalPpcTerms { funnel_x: params.funnel_x_set(), k: params.k, q_branch_non_negative: [true; N] };
        Ok(Self::from_parts(core, terms))
    }
}
