//! Bits of [`TorqueCommand::status`](crate::TorqueCommand::status).
//!
//! The controller sets them; the plant counts them. Joint-indexed bits are `BASE << joint` for
//! joints 0‥5.

/// Joint `i`'s normalised angle error θ_q left the open set Ω and was held just inside it:
/// `CLAMP_Q_JOINT0 << i`.
pub const CLAMP_Q_JOINT0: u32 = 1 << 0;
/// Joint `i`'s normalised auxiliary state θ_x left Ω and was held just inside it:
/// `CLAMP_X_JOINT0 << i`.
pub const CLAMP_X_JOINT0: u32 = 1 << 8;
/// Mask of all six q-funnel clamp bits.
pub const CLAMP_Q_MASK: u32 = 0x3f;
/// Mask of all six x-funnel clamp bits.
pub const CLAMP_X_MASK: u32 = 0x3f << 8;
/// The input had a non-finite time or joint angle; the safe output (zero torque) was sent and the
/// controller state was not advanced.
pub const REJECTED_NON_FINITE: u32 = 1 << 16;
/// The input's time was not later than the previous accepted one; the safe output (zero torque)
/// was sent and the controller state was not advanced.
pub const REJECTED_OUT_OF_ORDER: u32 = 1 << 17;
/// At least one joint torque was limited to the configured torque limit.
pub const TORQUE_SATURATED: u32 = 1 << 18;
/// The controller has not been started (no valid first sample); the safe output was sent.
pub const NOT_STARTED: u32 = 1 << 19;
/// The tracking differentiator's sinh argument reached its overflow guard this step.
pub const TD_SATURATED: u32 = 1 << 20;
/// The plant substituted this command because none arrived before the deadline (set by the plant
/// in its own records only; a controller never sends it).
pub const DEADLINE_MISSED: u32 = 1 << 21;
/// Mask of the bits meaning the torque is the documented safe output, not a control law result.
pub const REJECTED_MASK: u32 = REJECTED_NON_FINITE | REJECTED_OUT_OF_ORDER | NOT_STARTED;
