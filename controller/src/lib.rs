//! The PTPPC/TD controller of Fan, Jing and Bernelli-Zazzera, "Nonlinear Tracking Differentiator
//! based Prescribed Performance Control for Space Manipulator", as a plain, allocation-free
//! library.
//!
//! The control law sees joint angles only: a hyperbolic-sine tracking differentiator ([`td`])
//! reconstructs joint velocity, and prescribed-time funnels ([`performance`], [`transform`])
//! bound the angle error and an auxiliary state ([`ptppc`]). The traditional exponential-funnel
//! PPC of the paper's comparison is [`ppc`]. Both implement [`ControlLaw`]. Nothing here touches
//! IPC: the `controller` binary is the thin process adapter around this library.
//!
//! ```
//! use controller::{ControllerScenario, ControlLaw};
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/s1.toml")).unwrap();
//! let mut law = ControllerScenario::from_toml_str(&text).unwrap().build().unwrap();
//! let first = law.start(0.0, &[0.0; 6]).unwrap();
//! assert!((first.tau_nm[0] - 3.2811).abs() < 1e-4);
//! let next = law.step(0.001, &[0.0; 6]);
//! assert!(next.tau_nm.iter().all(|t| t.is_finite()));
//! ```

pub mod config;
pub mod diagnostics_log;
pub mod funnel;
pub mod law;
pub mod per_joint;
pub mod performance;
pub mod ppc;
pub mod ptppc;
pub mod reference;
pub mod replay;
pub mod td;
mod tracking;
pub mod transform;

pub use config::{ConfigError, ControllerConfig, ControllerScenario, LawKind, ReferenceConfig};
pub use law::{ControlLaw, InitialConditionError, StepCounters, StepDiagnostics, StepOutput, StepStatus};
pub use reference::Reference;
