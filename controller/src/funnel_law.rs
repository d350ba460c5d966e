//! The one [`ControlLaw`] implementation behind both of the paper's laws.
//!
//! A funnel law is the shared tracking machinery (input gate, TD, reference, torque limit,
//! counters, diagnostics) plus a law's *funnel terms*: which funnels it keeps, how it checks
//! Theorem 1's initial conditions on them, and its torque formula. [`FunnelLaw`] is the former,
//! generic over the latter ([`FunnelTerms`]); [`Ptppc`](crate::Ptppc) and
//! [`TraditionalPpc`](crate::TraditionalPpc) are aliases of it with their terms.

use crate::law::{
    ControlLaw, InitialConditionError, StepCounters, StepDiagnostics, StepOutput, clamp_q_bit, clamp_x_bit,
};
use crate::tracking::{TrackingCore, TrackingErrors};
use std::fmt::Debug;

/// The funnel terms of one step: the torque before limiting and the funnel signals behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunnelTorque<const N: usize> {
    /// τ before the torque limit, N m.
    pub tau_nm: [f64; N],
    /// α_q(t) per joint, rad; +∞ for a law without a q funnel.
    pub alpha_q: [f64; N],
    /// α_x(t) per joint, rad/s.
    pub alpha_x: [f64; N],
    /// Whether joint i's θ_q left Ω and was clamped.
    pub q_clamped: [bool; N],
    /// Whether joint i's θ_x left Ω and was clamped.
    pub x_clamped: [bool; N],
}

pub(crate) mod sealed {
    /// Keeps [`FunnelTerms`](super::FunnelTerms) to this crate's laws, so the shared
    /// implementation's guarantees are this crate's to keep.
    pub trait Sealed {}
}

/// What distinguishes one funnel law from another; implemented by [`PtppcTerms`](crate::ptppc::PtppcTerms)
/// and [`TraditionalPpcTerms`](crate::ppc::TraditionalPpcTerms) only (sealed).
pub trait FunnelTerms<const N: usize>: sealed::Sealed + Clone + Debug + Send {
    /// The law's name, reported by [`ControlLaw::name`].
    const NAME: &'static str;

    /// Theorem 1's initial conditions at the first sample: every joint's errors strictly inside
    /// its funnels; the error names the first joint that is not.
    fn check_initial(&self, first: &TrackingErrors<N>) -> Result<(), InitialConditionError>;

    /// Fixes every funnel's branch by the sign of the first sample's errors (eq. 4).
    fn fix_branches(&mut self, first: &TrackingErrors<N>);

    /// The funnel terms of one accepted sample. Real-time safe: no allocation; finite for finite
    /// errors.
    fn evaluate(&self, e: &TrackingErrors<N>) -> FunnelTorque<N>;

    /// The overshoot index δ of the funnels.
    fn delta(&self) -> f64;

    /// Whether each joint's (q, x) funnel has its wide side positive.
    fn branches_non_negative(&self) -> ([bool; N], [bool; N]);
}

/// A funnel law of `N` joints with funnel terms `T`: see the [module](self) documentation.
#[derive(Debug, Clone)]
pub struct FunnelLaw<const N: usize, T> {
    core: TrackingCore<N>,
    terms: T,
    diagnostics: StepDiagnostics<N>,
}

impl<const N: usize, T: FunnelTerms<N>> FunnelLaw<N, T> {
    /// Assembles a law from validated parts (the laws' constructors check their parameters).
    pub(crate) fn from_parts(core: TrackingCore<N>, terms: T) -> Self {
        // A law without joints is a configuration mistake, caught when it is compiled.
        const { assert!(N >= 1, "a control law needs at least one joint") };
        Self { core, terms, diagnostics: StepDiagnostics::default() }
    }

    /// The law's funnel terms.
    pub(crate) fn terms(&self) -> &T {
        &self.terms
    }

    /// One accepted sample: the law's terms, then the shared bookkeeping.
    #[inline]
    fn control(&mut self, e: &TrackingErrors<N>) -> StepOutput<N> {
        let f = self.terms.evaluate(e);
        let mut bits = e.status_bits;
        for i in 0..N {
            if f.q_clamped[i] {
                bits |= clamp_q_bit(i);
                self.core.counters.q_clamps[i] += 1;
            }
            if f.x_clamped[i] {
                bits |= clamp_x_bit(i);
                self.core.counters.x_clamps[i] += 1;
            }
        }
        let (q_branch_non_negative, x_branch_non_negative) = self.terms.branches_non_negative();
        // Field by field in place: building the struct and assigning it cost a 400-byte memcpy
        // call every step. The exhaustive pattern keeps a new field from being left stale.
        let StepDiagnostics {
            time_s,
            q_ref_rad,
            qd_ref_rad_s,
            q_err_rad,
            velocity_estimate_rad_s,
            x,
            alpha_q,
            alpha_x,
            delta,
            q_branch_non_negative: q_branches,
            x_branch_non_negative: x_branches,
        } = &mut self.diagnostics;
        *time_s = e.since_start_s;
        *q_ref_rad = e.q_ref;
        *qd_ref_rad_s = e.qd_ref;
        *q_err_rad = e.q_err;
        *velocity_estimate_rad_s = e.velocity;
        *x = e.x;
        *alpha_q = f.alpha_q;
        *alpha_x = f.alpha_x;
        *delta = self.terms.delta();
        *q_branches = q_branch_non_negative;
        *x_branches = x_branch_non_negative;
        self.core.finish(f.tau_nm, bits)
    }
}

impl<const N: usize, T: FunnelTerms<N>> ControlLaw<N> for FunnelLaw<N, T> {
    fn name(&self) -> &'static str {
        T::NAME
    }

    fn start(&mut self, t0: f64, q0: &[f64; N]) -> Result<StepOutput<N>, InitialConditionError> {
        let e = self.core.start(t0, q0)?;
        self.terms.check_initial(&e)?;
        self.terms.fix_branches(&e);
        self.core.commit_start(t0);
        Ok(self.control(&e))
    }

    #[inline]
    fn step(&mut self, t: f64, q: &[f64; N]) -> StepOutput<N> {
        match self.core.accept(t, q) {
            Ok(e) => self.control(&e),
            Err(safe) => safe,
        }
    }

    fn diagnostics(&self) -> &StepDiagnostics<N> {
        &self.diagnostics
    }

    fn counters(&self) -> &StepCounters<N> {
        &self.core.counters
    }

    fn reset(&mut self) {
        self.core.reset();
    }
}
