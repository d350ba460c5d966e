//! Wire contract between the plant and the controller processes.
//!
//! Two samples cross the process boundary once per control period (1 ms):
//!
//! * [`SensorSample`], plant → controller: cycle index, simulated time and joint angles. No joint
//!   velocity is sent: the controller is partial-state by design and reconstructs q̇ itself.
//! * [`TorqueCommand`], controller → plant: the cycle it answers, time stamps for latency
//!   accounting, joint torques and [`status`] bits.
//!
//! Both are `#[repr(C)]`, `Copy`, and carry only fixed-size numbers, so they can be placed in
//! shared memory and read by C, C++ or Python peers. `include/space_arm_ipc.h` declares the same
//! layout for C and C++; the workspace's `tests` crate compiles it and checks every offset.
//!
//! Units are in the field names: `_s` seconds, `_ns` nanoseconds of `CLOCK_MONOTONIC`,
//! `_rad` radians, `_nm` newton metres.
//!
//! This crate is the contract only: no transport, no dependency. The iceoryx2 transport, the
//! wait strategies and the process runtime are the `pair-runtime` crate (`ipc-types/pair-runtime`),
//! which registers these types with iceoryx2 under [`SENSOR_SAMPLE_TYPE_NAME`] and
//! [`TORQUE_COMMAND_TYPE_NAME`] through [`WirePayload`].

pub mod service;
pub mod status;

pub use service::{ServiceNameError, ServiceNames};

/// Version of this contract. Bumped on any change of layout or meaning; it is also part of the
/// iceoryx2 type names, so peers built against different versions refuse to connect.
pub const CONTRACT_VERSION: u32 = 1;

/// Number of arm joints carried by every sample.
pub const JOINT_COUNT: usize = 6;

/// iceoryx2 type name of [`SensorSample`]; peers in other languages must register this name.
pub const SENSOR_SAMPLE_TYPE_NAME: &str = "space_arm::SensorSample::v1";

/// iceoryx2 type name of [`TorqueCommand`]; peers in other languages must register this name.
pub const TORQUE_COMMAND_TYPE_NAME: &str = "space_arm::TorqueCommand::v1";

/// [`SensorSample::flags`] bit: this is the last sample of the run; the controller answers it and
/// then stops.
pub const SENSOR_FLAG_LAST_SAMPLE: u32 = 1 << 0;

/// [`SensorSample::flags`] bit: the plant runs in lockstep (waits for every torque) rather than
/// against the wall clock. Informational; the controller behaves the same in both modes.
pub const SENSOR_FLAG_LOCKSTEP: u32 = 1 << 1;

/// Joint angles measured by the plant at the start of cycle `cycle` (plant → controller).
///
/// Layout (80 bytes, 8-byte aligned): see `include/space_arm_ipc.h`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct SensorSample {
    /// [`CONTRACT_VERSION`] of the sender.
    pub contract_version: u32,
    /// `SENSOR_FLAG_*` bits.
    pub flags: u32,
    /// Cycle index k, starting at 0 and increasing by one per period.
    pub cycle: u64,
    /// Simulated time t_k = k·h of this sample, seconds.
    pub sim_time_s: f64,
    /// `CLOCK_MONOTONIC` time at which the plant published the sample, nanoseconds.
    pub publish_time_ns: u64,
    /// Joint angles q(t_k), radians.
    pub q_rad: [f64; JOINT_COUNT],
}

/// Joint torques answering one [`SensorSample`] (controller → plant).
///
/// Layout (88 bytes, 8-byte aligned): see `include/space_arm_ipc.h`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct TorqueCommand {
    /// [`CONTRACT_VERSION`] of the sender.
    pub contract_version: u32,
    /// [`status`] bits describing how the torque was computed.
    pub status: u32,
    /// The [`SensorSample::cycle`] this command answers.
    pub cycle: u64,
    /// [`SensorSample::publish_time_ns`] of the answered sample, echoed for round-trip accounting.
    pub sensor_publish_time_ns: u64,
    /// `CLOCK_MONOTONIC` time at which the controller received the sample, nanoseconds.
    pub receive_time_ns: u64,
    /// `CLOCK_MONOTONIC` time just before the controller published this command, nanoseconds.
    pub send_time_ns: u64,
    /// Joint torques τ, newton metres; always finite.
    pub tau_nm: [f64; JOINT_COUNT],
}

/// A sample type of this contract: what a transport needs to carry it between processes.
///
/// # Safety
///
/// Implementors are `#[repr(C)]`, `Copy`, hold only fixed-size numbers (no pointers, no
/// references, no padding that carries meaning) and have the layout `include/space_arm_ipc.h`
/// declares, so their bytes may be shared with another process as they are.
pub unsafe trait WirePayload: Copy + Default + core::fmt::Debug + 'static {
    /// The type name peers register (iceoryx2 matches it together with size and alignment).
    const TYPE_NAME: &'static str;
}

// SAFETY: `#[repr(C)]`, `Copy`, numbers only; layout checked against the C header by the tests.
unsafe impl WirePayload for SensorSample {
    const TYPE_NAME: &'static str = SENSOR_SAMPLE_TYPE_NAME;
}

// SAFETY: as for `SensorSample`.
unsafe impl WirePayload for TorqueCommand {
    const TYPE_NAME: &'static str = TORQUE_COMMAND_TYPE_NAME;
}
