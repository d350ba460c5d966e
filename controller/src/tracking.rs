//! What every funnel law shares: accepting samples, running the TD, forming q̃ and x, and
//! limiting the torque.

use crate::funnel::FunnelSet;
use crate::law::{InitialConditionError, StepCounters, StepOutput, StepStatus};
use crate::reference::Reference;
use crate::td::TrackingDifferentiator;
use ipc_types::JOINT_COUNT;
use ipc_types::status;

/// Longest interval between two samples that the law integrates over, s: 1000 periods at 1 kHz.
/// A later sample is rejected as out of order, leaving the state as it was, unless it begins a
/// re-synchronisation (see [`RESYNC_SAMPLES`]).
pub const MAX_SAMPLE_INTERVAL_S: f64 = 1.0;

/// Consecutive samples, each later than the one before by at most [`MAX_SAMPLE_INTERVAL_S`], that
/// re-synchronise the law's clock after a gap longer than that (a process paused by SIGSTOP, a
/// host that stopped the machine): the first `RESYNC_SAMPLES − 1` of them are answered with the
/// safe output (`REJECTED_OUT_OF_ORDER`), the last is a normal step, and the law goes on from it.
///
/// One sample stamped far in the future therefore never becomes the clock: the next real sample,
/// in order with the accepted ones, is accepted and forgets it. Only a run of consistent samples
/// does, which is what a real pause of any length produces. At the re-synchronisation the TD
/// restarts, as at the law's start, at rest on the first sample after the gap and integrates the
/// confirming samples; the funnels and the reference go on at the samples' time (their clock is
/// time since the start, which a pause does not reset), so the law re-enters as the paper defines
/// it at that time, with the branches fixed at the start.
pub const RESYNC_SAMPLES: u32 = 3;

/// Tracking errors of `N` joints at one accepted sample: what a law's funnel terms see.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingErrors<const N: usize = JOINT_COUNT> {
    /// Time since start (the funnels' clock), s.
    pub since_start_s: f64,
    /// q_r(t), rad.
    pub q_ref: [f64; N],
    /// q̇_r(t), rad/s.
    pub qd_ref: [f64; N],
    /// q̃ = q − q_r, rad.
    pub q_err: [f64; N],
    /// ω, rad/s.
    pub velocity: [f64; N],
    /// x = ξ q̃ + ω − q̇_r, rad/s.
    pub x: [f64; N],
    /// Status bits raised while accepting (TD saturation).
    pub status_bits: u32,
}

/// Theorem 1's initial condition on the q funnels: α⁰_q,i > |q̃_i(0)| for every joint.
pub(crate) fn check_angle_funnels<const N: usize>(
    funnels: &FunnelSet<N>,
    e: &TrackingErrors<N>,
) -> Result<(), InitialConditionError> {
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
pub(crate) fn check_auxiliary_funnels<const N: usize>(
    funnels: &FunnelSet<N>,
    e: &TrackingErrors<N>,
) -> Result<(), InitialConditionError> {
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
pub(crate) struct TrackingCore<const N: usize> {
    td: TrackingDifferentiator<N>,
    reference: Reference<N>,
    xi: f64,
    torque_limit_nm: [f64; N],
    /// (t0, t of the last accepted sample) once started.
    clock: Option<(f64, f64)>,
    /// The samples after a gap that may re-synchronise the clock, and the TD they drive.
    resync: Resync<N>,
    pub counters: StepCounters<N>,
}

/// A re-synchronisation in progress: the samples seen since a gap, and a TD restarted on the
/// first of them, kept apart from the law's until [`RESYNC_SAMPLES`] of them agree.
#[derive(Debug, Clone)]
struct Resync<const N: usize> {
    /// Consistent samples seen since the gap (0: none in progress).
    seen: u32,
    /// The time of the last of them, s.
    t_last: f64,
    /// The TD restarted on the first of them.
    td: TrackingDifferentiator<N>,
    /// Whether a sinh argument saturated in `td` since the restart.
    saturated: bool,
}

impl<const N: usize> TrackingCore<N> {
    pub fn new(td: TrackingDifferentiator<N>, reference: Reference<N>, xi: f64, torque_limit_nm: [f64; N]) -> Self {
        let resync = Resync { seen: 0, t_last: f64::NAN, td: td.clone(), saturated: false };
        Self { td, reference, xi, torque_limit_nm, clock: None, resync, counters: StepCounters::default() }
    }

    fn errors_at(&self, t: f64, t0: f64, q: &[f64; N], status_bits: u32) -> TrackingErrors<N> {
        let (q_ref, qd_ref) = self.reference.at(t);
        let velocity = self.td.velocities();
        let mut q_err = [0.0; N];
        let mut x = [0.0; N];
        for i in 0..N {
            q_err[i] = q[i] - q_ref[i];
            x[i] = self.xi * q_err[i] + (velocity[i] - qd_ref[i]);
        }
        TrackingErrors { since_start_s: t - t0, q_ref, qd_ref, q_err, velocity, x, status_bits }
    }

    /// Starts the TD at rest at q0 and returns the errors of the first sample.
    pub fn start(&mut self, t0: f64, q0: &[f64; N]) -> Result<TrackingErrors<N>, InitialConditionError> {
        if !t0.is_finite() || q0.iter().any(|v| !v.is_finite()) {
            return Err(InitialConditionError::NonFiniteInput { time_s: t0 });
        }
        self.td.reset(q0);
        self.resync.seen = 0;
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
        self.resync.seen = 0;
    }

    /// Gates the sample and advances the TD; on rejection returns the safe output to send.
    #[inline]
    pub fn accept(&mut self, t: f64, q: &[f64; N]) -> Result<TrackingErrors<N>, StepOutput<N>> {
        let Some((t0, t_prev)) = self.clock else {
            return Err(StepOutput::safe(status::NOT_STARTED));
        };
        if !t.is_finite() || q.iter().any(|v| !v.is_finite()) {
            self.counters.rejected_non_finite += 1;
            return Err(StepOutput::safe(status::REJECTED_NON_FINITE));
        }
        // A time not after the previous one is out of order. One far after it is out of order too,
        // unless it and the samples after it re-synchronise the clock (see RESYNC_SAMPLES): one
        // sample stamped far in the future must not become the clock, or every later real sample
        // would be rejected (and the TD would integrate over the jump).
        if t <= t_prev {
            self.counters.rejected_out_of_order += 1;
            return Err(StepOutput::safe(status::REJECTED_OUT_OF_ORDER));
        }
        if t - t_prev > MAX_SAMPLE_INTERVAL_S {
            return self.after_gap(t0, t, q);
        }
        self.resync.seen = 0;
        let saturated = self.td.advance(t - t_prev, q);
        self.clock = Some((t0, t));
        Ok(self.errors_at(t, t0, q, if saturated { status::TD_SATURATED } else { 0 }))
    }

    /// A sample more than [`MAX_SAMPLE_INTERVAL_S`] after the last accepted one: counts towards a
    /// re-synchronisation if it follows the previous such sample in order, or begins one.
    #[cold]
    fn after_gap(&mut self, t0: f64, t: f64, q: &[f64; N]) -> Result<TrackingErrors<N>, StepOutput<N>> {
        let r = &mut self.resync;
        if r.seen > 0 && t > r.t_last && t - r.t_last <= MAX_SAMPLE_INTERVAL_S {
            r.saturated |= r.td.advance(t - r.t_last, q);
            r.seen += 1;
        } else {
            // The first sample after the gap, or one that does not follow the run in progress (a
            // stray sample began it): restart on this one.
            r.td.reset(q);
            r.saturated = false;
            r.seen = 1;
        }
        r.t_last = t;
        if r.seen < RESYNC_SAMPLES {
            self.counters.rejected_out_of_order += 1;
            return Err(StepOutput::safe(status::REJECTED_OUT_OF_ORDER));
        }
        r.seen = 0;
        std::mem::swap(&mut self.td, &mut r.td);
        let saturated = r.saturated;
        self.clock = Some((t0, t));
        self.counters.resyncs += 1;
        Ok(self.errors_at(t, t0, q, if saturated { status::TD_SATURATED } else { 0 }))
    }

    /// Limits τ to ±torque limit, counts the step, and packs the output. A non-finite τ cannot
    /// arise from finite funnel terms, but is mapped to the safe output rather than sent.
    #[inline]
    pub fn finish(&mut self, tau: [f64; N], mut status_bits: u32) -> StepOutput<N> {
        let mut out = [0.0; N];
        for i in 0..N {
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
        StepOutput { tau_nm: out, status: StepStatus(status_bits) }
    }
}
