//! The PTPPC/TD controller of Fan, Jing and Bernelli-Zazzera, "Nonlinear Tracking Differentiator
//! based Prescribed Performance Control for Space Manipulator", as a plain, allocation-free
//! library for an arm of any number of joints.
//!
//! The control law sees joint angles only: a hyperbolic-sine tracking differentiator ([`td`])
//! reconstructs joint velocity, and prescribed-time funnels ([`performance`], [`transform`])
//! bound the angle error and an auxiliary state ([`ptppc`]). The traditional exponential-funnel
//! PPC of the paper's comparison is [`ppc`]. Both are one implementation of [`ControlLaw`],
//! [`FunnelLaw`], with their own funnel terms. Nothing here touches IPC: the `controller` binary
//! is the thin process adapter around this library.
//!
//! Build a law in code from typed parameters ([`params`]), start it with the first sample, then
//! step it once per sample:
//!
//! ```
//! use controller::{ControlLaw, FunnelParams, Ptppc, PtppcParams, Reference, TdParams};
//! let params = PtppcParams {
//!     delta: 0.9, gamma: 0.8, xi: 0.6, k: [3.0; 6], settling_time_s: 20.0, torque_limit_nm: [100.0; 6],
//!     funnel_q: FunnelParams::uniform(1.32, 0.01), // α⁰_q, α^T_q in rad
//!     funnel_x: FunnelParams::uniform(1.72, 0.1),  // α⁰_x, α^T_x in rad/s
//!     td: TdParams::default(),                     // the paper's differentiator gains
//! };
//! let mut law = Ptppc::new(params, Reference::SetPoint { q_rad: [0.5; 6] })?;
//! let first = law.start(0.0, &[0.0; 6])?; // t0 = 0 s, q0 = 0 rad: checks Theorem 1's conditions
//! let next = law.step(0.001, &[0.0; 6]); // one sample later; real-time safe
//! assert!(first.tau_nm.iter().chain(&next.tau_nm).all(|t| t.is_finite() && *t > 0.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! **Joint count.** Every type takes the joint count as a const generic `N`, defaulting to the
//! wire contract's 6 ([`ipc_types::JOINT_COUNT`]): `Ptppc<7>` is the same law for seven joints,
//! and a law of zero joints does not compile. Status bits ([`status`]) flag funnel clamps per
//! joint for joints 0–7; joints 8 and beyond share the last bit, and the per-joint counters
//! ([`StepCounters`]) are exact.
//!
//! **Features.** `scenario`: scenario files (module `config`, TOML through serde) and offline
//! replay of CSV logs (module `replay`), both for 6 joints. `process` (default, implies
//! `scenario`): the `controller` binary. With `default-features = false` the crate is the control
//! law alone, depending on `ipc-types` (the status bits) and `thiserror`.

#[cfg(feature = "scenario")]
pub mod config;
pub mod diagnostics_log;
pub mod dynamic;
pub mod funnel;
pub mod funnel_law;
mod lanes;
pub mod law;
pub mod params;
#[cfg(feature = "scenario")]
pub mod per_joint;
pub mod performance;
pub mod ppc;
pub mod ptppc;
pub mod reference;
#[cfg(feature = "scenario")]
pub mod replay;
pub mod td;
pub mod tracking;
pub mod transform;
pub mod validation;
#[cfg(test)]
mod xorshift;

#[cfg(feature = "scenario")]
pub use config::{ControllerConfig, ControllerScenario, LawKind, ReferenceConfig};
pub use funnel_law::{FunnelLaw, FunnelTerms, FunnelTorque};
pub use ipc_types::status;
pub use law::{ControlLaw, InitialConditionError, StepCounters, StepDiagnostics, StepOutput, StepStatus};
pub use params::{DEFAULT_TORQUE_LIMIT_NM, FunnelParams, PtppcParams, TdParams, TraditionalPpcParams};
pub use ppc::{TraditionalPpc, TraditionalPpcTerms};
pub use ptppc::{Ptppc, PtppcTerms};
pub use reference::Reference;
/// Why a scenario file was refused as a whole ([`ConfigError::Scenario`]).
#[cfg(feature = "scenario")]
pub use scenario_file::ScenarioFileError;
pub use td::TdGains;
pub use validation::ConfigError;
