//! What every funnel law shares: accepting samples, running the TD, forming q̃ and x, and
//! limiting the torque.

use crate::funnel::FunnelSet;
use crate::law::{InitialConditionError, StepCounters, StepOutput};
use crate::reference::Reference;
use crate::td::TrackingDifferentiator;
use ipc_types::status;

/// Tracking errors at one accepted sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackingErrors {
    /// Time since start (the funnels' clock), s.
    pub since_start_s: f64,
    /// q_r(t), rad.
    pub q_ref: [f64; 6],
    /// q̇_r(t), rad/s.
    pub qd_ref: [f64; 6],
    /// q̃ = q − q_r, rad.
    pub q_err: [f64; 6],
    /// ω, rad/s.
    pub velocity: [f64; 6],
    /// x = ξ q̃ + ω − q̇_r, rad/s.
    pub x: [f64; 6],
    /// Status bits raised while accepting (TD saturation).
    pub status_bits: u32,
}

/// Theorem 1's initial condition on the q funnels: α⁰_q,i > |q̃_i(0)| for every joint.
pub(crate) fn check_angle_funnels(funnels: &FunnelSet, e: &TrackingErrors) -> Result<(), InitialConditionError> {
    match funnels.first_violation(&e.q_err) {
        Some(i) => Err(InitialConditionError::AngleOutsideFunnel {
            joint: i + 1,
            abs_error: e.q_err[i].abs(),
            alpha0: funnels.initial[i],
        }),
        None => Ok(()),
    }
}

/// Theorem 1's initial condition on the x funnels: α⁰_x,i > |x_i(0)| for every joint.
pub(crate) fn check_auxiliary_funnels(funnels: &FunnelSet, e: &TrackingErrors) -> Result<(), InitialConditionError> {
    match funnels.first_violation(&e.x) {
        Some(i) => Err(InitialConditionError::AuxiliaryOutsideFunnel {
            joint: i + 1,
            abs_x: e.x[i].abs(),
            alpha0: funnels.initial[i],
        }),
        None => Ok(()),
    }
}

/// Input gate, TD, reference and torque limit of a funnel law.
#[derive(Debug, Clone)]
pub(crate) struct TrackingCore {
    td: TrackingDifferentiator,
    reference: Reference,
    xi: f64,
    torque_limit_nm: [f64; 6],
    /// (t0, t of the last accepted sample) once started.
    clock: Option<(f64, f64)>,
    pub counters: StepCounters,
}

impl TrackingCore {
    pub fn new(td: TrackingDifferentiator, reference: Reference, xi: f64, torque_limit_nm: [f64; 6]) -> Self {
        Self { td, reference, xi, torque_limit_nm, clock: None, counters: StepCounters::default() }
    }

    fn errors_at(&self, t: f64, t0: f64, q: &[f64; 6], status_bits: u32) -> TrackingErrors {
        let (q_ref, qd_ref) = self.reference.at(t);
        let velocity = self.td.velocities();
        let mut q_err = [0.0; 6];
        let mut x = [0.0; 6];
        for i in 0..6 {
            q_err[i] = q[i] - q_ref[i];
            x[i] = self.xi * q_err[i] + (velocity[i] - qd_ref[i]);
        }
        TrackingErrors { since_start_s: t - t0, q_ref, qd_ref, q_err, velocity, x, status_bits }
    }

    /// Starts the TD at rest at q0 and returns the errors of the first sample.
    pub fn start(&mut self, t0: f64, q0: &[f64; 6]) -> Result<TrackingErrors, InitialConditionError> {
        if !t0.is_finite() || q0.iter().any(|v| !v.is_finite()) {
            return Err(InitialConditionError::NonFiniteInput { time_s: t0 });
        }
        self.td.reset(q0);
        self.counters = StepCounters::default();
        Ok(self.errors_at(t0, t0, q0, 0))
    }

    /// Commits a successful start (after the law checked its funnels).
    pub fn commit_start(&mut self, t0: f64) {
        self.clock = Some((t0, t0));
    }

    /// Forgets the start.
    pub fn reset(&mut self) {
        self.clock = None;
    }

    /// Gates the sample and advances the TD; on rejection returns the safe output to send.
    #[inline]
    pub fn accept(&mut self, t: f64, q: &[f64; 6]) -> Result<TrackingErrors, StepOutput> {
        let Some((t0, t_prev)) = self.clock else {
            return Err(StepOutput::safe(status::NOT_STARTED));
        };
        if !t.is_finite() || q.iter().any(|v| !v.is_finite()) {
            self.counters.rejected_non_finite += 1;
            return Err(StepOutput::safe(status::REJECTED_NON_FINITE));
        }
        if t <= t_prev {
            self.counters.rejected_out_of_order += 1;
            return Err(StepOutput::safe(status::REJECTED_OUT_OF_ORDER));
        }
        let saturated = self.td.advance(t - t_prev, q);
        self.clock = Some((t0, t));
        Ok(self.errors_at(t, t0, q, if saturated { status::TD_SATURATED } else { 0 }))
    }

    /// Limits τ to ±torque limit, counts the step, and packs the output. A non-finite τ cannot
    /// arise from finite funnel terms, but is mapped to the safe output rather than sent.
    #[inline]
    pub fn finish(&mut self, tau: [f64; 6], mut status_bits: u32) -> StepOutput {
        let mut out = [0.0; 6];
        for i in 0..6 {
            let limit = self.torque_limit_nm[i];
            if tau[i].abs() > limit {
                status_bits |= status::TORQUE_SATURATED;
            }
            out[i] = tau[i].clamp(-limit, limit);
        }
        self.counters.steps += 1;
        if status_bits & status::TORQUE_SATURATED != 0 {
            self.counters.saturated += 1;
        }
        if out.iter().any(|v| !v.is_finite()) {
            self.counters.rejected_non_finite += 1;
            return StepOutput::safe(status_bits | status::REJECTED_NON_FINITE);
        }
        StepOutput { tau_nm: out, status: crate::law::StepStatus(status_bits) }
    }
}
