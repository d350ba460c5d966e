//! The interface every control law offers to the processes, replay and benchmarks, for an arm of
//! `N` joints (default 6, the wire contract's [`ipc_types::JOINT_COUNT`]).

use ipc_types::{JOINT_COUNT, status};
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

/// The highest joint index with a clamp bit of its own in the status word.
const LAST_JOINT_WITH_OWN_BIT: usize = 7;

/// The status bit flagging a q-funnel clamp of joint `joint` (0-based): `CLAMP_Q_JOINT0 << joint`.
///
/// The status word has clamp bits for joints 0–7; joints 8 and beyond share the last bit (that of
/// joint 7), while the per-joint counters of [`StepCounters`] stay exact.
pub const fn clamp_q_bit(joint: usize) -> u32 {
    status::CLAMP_Q_JOINT0 << bit_index(joint)
}

/// The status bit flagging an x-funnel clamp of joint `joint` (0-based): `CLAMP_X_JOINT0 << joint`.
///
/// Joints 8 and beyond share the last bit (that of joint 7); the per-joint counters are exact.
pub const fn clamp_x_bit(joint: usize) -> u32 {
    status::CLAMP_X_JOINT0 << bit_index(joint)
}

/// The shift of `joint`'s clamp bit, capped so that it never reaches the next bit group (and never
/// shifts by 32 or more).
const fn bit_index(joint: usize) -> u32 {
    if joint < LAST_JOINT_WITH_OWN_BIT { joint as u32 } else { LAST_JOINT_WITH_OWN_BIT as u32 }
}

/// Torques and status of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput<const N: usize = JOINT_COUNT> {
    /// Joint torques τ, N m; always finite.
    pub tau_nm: [f64; N],
    /// How the torque was obtained.
    pub status: StepStatus,
}

impl<const N: usize> StepOutput<N> {
    /// The safe output sent whenever no control law result exists: zero torque (the joints coast,
    /// no energy is injected) with the given status.
    pub fn safe(status_bits: u32) -> Self {
        Self { tau_nm: [0.0; N], status: StepStatus(status_bits) }
    }
}

impl<const N: usize> Default for StepOutput<N> {
    /// Zero torque, no status bit.
    fn default() -> Self {
        Self::safe(0)
    }
}

/// Internal signals of the last accepted step, for logs, summaries and plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepDiagnostics<const N: usize = JOINT_COUNT> {
    /// Time since start t − t0 (the funnels' clock), s.
    pub time_s: f64,
    /// Reference q_r(t), rad.
    pub q_ref_rad: [f64; N],
    /// Reference velocity q̇_r(t), rad/s.
    pub qd_ref_rad_s: [f64; N],
    /// Joint-angle error q̃ = q − q_r, rad.
    pub q_err_rad: [f64; N],
    /// TD velocity estimate ω, rad/s.
    pub velocity_estimate_rad_s: [f64; N],
    /// Auxiliary state x = ξ q̃ + (ω − q̇_r), rad/s.
    pub x: [f64; N],
    /// Joint-angle funnel half-width α_q(t), rad; +∞ for a law without a q funnel.
    pub alpha_q: [f64; N],
    /// Auxiliary-state funnel half-width α_x(t), rad/s.
    pub alpha_x: [f64; N],
    /// Funnel overshoot index δ (the narrow side of each funnel is δ·α).
    pub delta: f64,
    /// Whether each joint's q funnel has its wide side positive (q̃(0) ≥ 0).
    pub q_branch_non_negative: [bool; N],
    /// Whether each joint's x funnel has its wide side positive (x(0) ≥ 0).
    pub x_branch_non_negative: [bool; N],
}

impl<const N: usize> Default for StepDiagnostics<N> {
    /// Every signal zero, every branch negative: what a law reports before its first step.
    fn default() -> Self {
        Self {
            time_s: 0.0,
            q_ref_rad: [0.0; N],
            qd_ref_rad_s: [0.0; N],
            q_err_rad: [0.0; N],
            velocity_estimate_rad_s: [0.0; N],
            x: [0.0; N],
            alpha_q: [0.0; N],
            alpha_x: [0.0; N],
            delta: 0.0,
            q_branch_non_negative: [false; N],
            x_branch_non_negative: [false; N],
        }
    }
}

/// Counts of notable events since start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepCounters<const N: usize = JOINT_COUNT> {
    /// Accepted steps (including the first).
    pub steps: u64,
    /// Steps on which joint i's θ_q was clamped into Ω.
    pub q_clamps: [u64; N],
    /// Steps on which joint i's θ_x was clamped into Ω.
    pub x_clamps: [u64; N],
    /// Inputs rejected as non-finite.
    pub rejected_non_finite: u64,
    /// Inputs rejected as not later than the previous one, or as too far after it (including the
    /// samples that confirmed a re-synchronisation before it took place).
    pub rejected_out_of_order: u64,
    /// Times the clock was re-synchronised after a gap longer than
    /// [`MAX_SAMPLE_INTERVAL_S`](crate::tracking::MAX_SAMPLE_INTERVAL_S) (a pause).
    pub resyncs: u64,
    /// Steps whose torque hit the limit on at least one joint.
    pub saturated: u64,
}

impl<const N: usize> Default for StepCounters<N> {
    /// Every count zero.
    fn default() -> Self {
        Self {
            steps: 0,
            q_clamps: [0; N],
            x_clamps: [0; N],
            rejected_non_finite: 0,
            rejected_out_of_order: 0,
            resyncs: 0,
            saturated: 0,
        }
    }
}

impl<const N: usize> StepCounters<N> {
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

/// A joint-space control law for `N` joints fed by joint angles only.
///
/// Lifecycle: [`start`](Self::start) with the first sample (checks Theorem 1's initial
/// conditions), then [`step`](Self::step) once per sample. `step` before a successful start
/// returns the safe output with [`status::NOT_STARTED`].
pub trait ControlLaw<const N: usize = JOINT_COUNT>: Send {
    /// Short name, e.g. `"ptppc"`.
    fn name(&self) -> &'static str;

    /// Starts at the first sample (t0, q0): fixes the funnel branches by the signs of q̃(0) and
    /// x(0), checks both lie inside their funnels, starts the TD at rest at q0, and returns the
    /// torque for this sample. t0 is the funnels' time origin.
    fn start(&mut self, t0: f64, q0: &[f64; N]) -> Result<StepOutput<N>, InitialConditionError>;

    /// One control step for the sample (t, q): t in s (must increase), q in rad.
    ///
    /// Real-time safe: no allocation, no lock, no I/O, bounded time. Never returns a non-finite
    /// torque: non-finite or out-of-order input yields [`StepOutput::safe`] with a status bit and
    /// leaves the state unchanged.
    fn step(&mut self, t: f64, q: &[f64; N]) -> StepOutput<N>;

    /// Internal signals of the last accepted step.
    fn diagnostics(&self) -> &StepDiagnostics<N>;

    /// Event counts since start.
    fn counters(&self) -> &StepCounters<N>;

    /// Forgets the start: the next sample must go through [`start`](Self::start) again.
    fn reset(&mut self);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_bits_are_per_joint_up_to_joint_7_and_shared_beyond() {
        assert_eq!(clamp_q_bit(0), status::CLAMP_Q_JOINT0);
        assert_eq!(clamp_x_bit(5), status::CLAMP_X_JOINT0 << 5);
        assert_eq!(clamp_q_bit(7), 1 << 7);
        assert_eq!(clamp_x_bit(7), 1 << 15);
        for joint in [8, 9, 31, 32, 1000, usize::MAX] {
            assert_eq!(clamp_q_bit(joint), clamp_q_bit(7), "joint {joint}");
            assert_eq!(clamp_x_bit(joint), clamp_x_bit(7), "joint {joint}");
        }
        for joint in 0..64 {
            assert_eq!(clamp_q_bit(joint) & !status::CLAMP_Q_MASK, 0, "q bit of joint {joint} inside its mask");
            assert_eq!(clamp_x_bit(joint) & !status::CLAMP_X_MASK, 0, "x bit of joint {joint} inside its mask");
        }
    }
}
