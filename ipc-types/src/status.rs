//! Bits of [`TorqueCommand::status`](crate::TorqueCommand::status).
//!
//! The controller sets them; the plant counts them. Joint-indexed bits are `BASE << joint`; the
//! word has room for joints 0‥7 (the wire carries [`JOINT_COUNT`](crate::JOINT_COUNT) = 6, a
//! library law may have up to 8 joints with a bit each).

/// Joint `i`'s normalised angle error θ_q left the open set Ω and was held just inside it:
/// `CLAMP_Q_JOINT0 << i`.
pub const CLAMP_Q_JOINT0: u32 = 1 << 0;
/// Joint `i`'s normalised auxiliary state θ_x left Ω and was held just inside it:
/// `CLAMP_X_JOINT0 << i`.
pub const CLAMP_X_JOINT0: u32 = 1 << 8;
/// Mask of the q-funnel clamp bits of joints 0‥7.
pub const CLAMP_Q_MASK: u32 = 0xff;
/// Mask of the x-funnel clamp bits of joints 0‥7.
pub const CLAMP_X_MASK: u32 = 0xff << 8;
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
