//! The interface every control law offers to the processes, replay and benchmarks.

use ipc_types::status;
use thiserror::Error;

/// Status bits of one step; the bit layout is the wire contract's ([`ipc_types::status`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepStatus(pub u32);

impl StepStatus {
    /// Whether every bit of `bits` is set.
    pub fn contains(self, bits: u32) -> bool {
        self.0 & bits == bits
    }

    /// Sets `bits`.
    pub fn insert(&mut self, bits: u32) {
        self.0 |= bits;
    }

    /// Whether the torque is the documented safe output (input rejected or not started).
    pub fn is_rejected(self) -> bool {
        self.0 & status::REJECTED_MASK != 0
    }
}

/// Torques and status of one control step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutput {
    /// Joint torques τ, N m; always finite.
    pub tau_nm: [f64; 6],
    /// How the torque was obtained.
    pub status: StepStatus,
}

impl StepOutput {
    /// The safe output sent whenever no control law result exists: zero torque (the joints coast,
    /// no energy is injected) with the given status.
    pub fn safe(status_bits: u32) -> Self {
        Self { tau_nm: [0.0; 6], status: StepStatus(status_bits) }
    }
}

/// Internal signals of the last accepted step, for logs, summaries and plots.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepDiagnostics {
    /// Sample time t, s.
    pub time_s: f64,
    /// Reference q_r(t), rad.
    pub q_ref_rad: [f64; 6],
    /// Reference velocity q̇_r(t), rad/s.
    pub qd_ref_rad_s: [f64; 6],
    /// Joint-angle error q̃ = q − q_r, rad.
    pub q_err_rad: [f64; 6],
    /// TD velocity estimate ω, rad/s.
    pub velocity_estimate_rad_s: [f64; 6],
    /// Auxiliary state x = ξ q̃ + (ω − q̇_r), rad/s.
    pub x: [f64; 6],
    /// Joint-angle funnel half-width α_q(t), rad; +∞ for a law without a q funnel.
    pub alpha_q: [f64; 6],
    /// Auxiliary-state funnel half-width α_x(t), rad/s.
    pub alpha_x: [f64; 6],
    /// Funnel overshoot index δ (the narrow side of each funnel is δ·α).
    pub delta: f64,
    /// Whether each joint's q funnel has its wide side positive (q̃(0) ≥ 0).
    pub q_branch_non_negative: [bool; 6],
    /// Whether each joint's x funnel has its wide side positive (x(0) ≥ 0).
    pub x_branch_non_negative: [bool; 6],
}

/// Counts of notable events since start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepCounters {
    /// Accepted steps (including the first).
    pub steps: u64,
    /// Steps on which joint i's θ_q was clamped into Ω.
    pub q_clamps: [u64; 6],
    /// Steps on which joint i's θ_x was clamped into Ω.
    pub x_clamps: [u64; 6],
    /// Inputs rejected as non-finite.
    pub rejected_non_finite: u64,
    /// Inputs rejected as not later than the previous one.
    pub rejected_out_of_order: u64,
    /// Steps whose torque hit the limit on at least one joint.
    pub saturated: u64,
}

impl StepCounters {
    /// Total funnel clamps over every joint and both funnels.
    pub fn funnel_clamps(&self) -> u64 {
        self.q_clamps.iter().chain(&self.x_clamps).sum()
    }
}

/// Why the first sample could not start the controller (Theorem 1's initial conditions).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum InitialConditionError {
    /// |q̃_i(0)| ≥ α⁰_q,i: the joint starts outside its angle funnel.
    #[error(
        "joint {joint}: initial angle error |q~(0)| = {abs_error} rad is not inside its funnel; \
         controller.funnel_q.initial must exceed it (it is {alpha0})"
    )]
    AngleOutsideFunnel {
        /// Joint index, 1-based as in the paper.
        joint: usize,
        /// |q̃_i(0)|, rad.
        abs_error: f64,
        /// α⁰_q,i, rad.
        alpha0: f64,
    },
    /// |x_i(0)| ≥ α⁰_x,i: the auxiliary state starts outside its funnel.
    #[error(
        "joint {joint}: initial auxiliary state |x(0)| = {abs_x} rad/s is not inside its funnel; \
         controller.funnel_x.initial must exceed it (it is {alpha0})"
    )]
    AuxiliaryOutsideFunnel {
        /// Joint index, 1-based as in the paper.
        joint: usize,
        /// |x_i(0)|, rad/s.
        abs_x: f64,
        /// α⁰_x,i, rad/s.
        alpha0: f64,
    },
    /// The first sample had a non-finite time or angle.
    #[error("the first sample has a non-finite time or joint angle (t = {time_s}); all must be finite")]
    NonFiniteInput {
        /// The sample's time, s.
        time_s: f64,
    },
}

/// A joint-space control law fed by joint angles only.
///
/// Lifecycle: [`start`](Self::start) with the first sample (checks Theorem 1's initial
/// conditions), then [`step`](Self::step) once per sample. `step` before a successful start
/// returns the safe output with [`status::NOT_STARTED`].
pub trait ControlLaw: Send {
    /// Short name, e.g. `"ptppc"`.
    fn name(&self) -> &'static str;

    /// Starts at the first sample (t0, q0): fixes the funnel branches by the signs of q̃(0) and
    /// x(0), checks both lie inside their funnels, starts the TD at rest at q0, and returns the
    /// torque for this sample. t0 is the funnels' time origin.
    fn start(&mut self, t0: f64, q0: &[f64; 6]) -> Result<StepOutput, InitialConditionError>;

    /// One control step for the sample (t, q): t in s (must increase), q in rad.
    ///
    /// Real-time safe: no allocation, no lock, no I/O, bounded time. Never returns a non-finite
    /// torque: non-finite or out-of-order input yields [`StepOutput::safe`] with a status bit and
    /// leaves the state unchanged.
    fn step(&mut self, t: f64, q: &[f64; 6]) -> StepOutput;

    /// Internal signals of the last accepted step.
    fn diagnostics(&self) -> &StepDiagnostics;

    /// Event counts since start.
    fn counters(&self) -> &StepCounters;

    /// Forgets the start: the next sample must go through [`start`](Self::start) again.
    fn reset(&mut self);
}
