//! The controller's part of a scenario file (`[controller]` and `[reference]`), validated
//! before anything starts (feature `scenario`).
//!
//! A scenario file is TOML; the plant and the launcher read their own tables (`[plant]`,
//! `[run]`) from the same file and this module does not look inside them. A top-level table
//! outside those four (`[controller]`, `[reference]`, `[plant]`, `[run]`) is an error naming it and
//! the nearest allowed one, and inside the tables read here unknown keys are errors, so neither a
//! misspelt table nor a misspelt gain can silently fall back to a default. Files are read only if
//! they are regular files of at most 1 MiB ([`read_scenario_text`], the `scenario-file` crate). Per-joint values
//! take a number (all joints) or an array of six: scenario files are for the wire contract's
//! [`JOINT_COUNT`] joints. See `scenarios/s1.toml` for a complete example.
//!
//! This layer only reads: the tables become typed parameters ([`PtppcParams`],
//! [`TraditionalPpcParams`], [`Reference`]), and the laws' constructors check them, so a file and
//! code are held to the same rules with the same messages.
//!
//! ```
//! use controller::{ControlLaw, ControllerScenario};
//! let text = r#"
//!     [reference]
//!     kind = "set_point"
//!     q_deg = 10.0
//!     [controller]
//!     delta = 0.9
//!     gamma = 0.8
//!     xi = 0.6
//!     k = 3.0
//!     settling_time_s = 20.0
//!     funnel_q = { initial = 1.32, steady = 0.01 }
//!     funnel_x = { initial = 1.72, steady = 0.1 }
//! "#;
//! let mut law = ControllerScenario::from_toml_str(text)?.build()?;
//! assert_eq!(law.name(), "ptppc");
//! assert!(law.start(0.0, &[0.0; 6])?.tau_nm.iter().all(|t| *t > 0.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::law::ControlLaw;
use crate::params::{FunnelParams, PtppcParams, TdParams, TraditionalPpcParams};
use crate::per_joint::PerJoint;
use crate::performance::DecayProfile;
use crate::ppc::TraditionalPpc;
use crate::ptppc::Ptppc;
use crate::reference::Reference;
use crate::td::TdGains;
use crate::validation::finite_each;
use ipc_types::JOINT_COUNT;
use scenario_file::{ScenarioReadError, check_top_level_tables};
use serde::Deserialize;
use std::path::Path;

pub use crate::params::DEFAULT_TORQUE_LIMIT_NM;
pub use crate::validation::ConfigError;

/// Which control law to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// The paper's PTPPC, eq. (29).
    #[default]
    Ptppc,
    /// The comparison PPC: eq. (52) on x only.
    TraditionalPpc,
}

/// α⁰ and α^T (or α^∞) of one family of funnels.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FunnelConfig {
    /// α⁰ per joint (rad for q, rad/s for x).
    pub initial: PerJoint,
    /// α^T per joint, the steady-state half-width.
    pub steady: PerJoint,
}

/// Settings of the traditional PPC (eq. 52); its α⁰ and α^∞ are `funnel_x`'s initial and steady.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraditionalPpcConfig {
    /// β of eq. (52), 1/s.
    pub decay_rate_per_s: f64,
}

/// Tracking differentiator gains, eq. (15); defaults are the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TdConfig {
    /// p0, 1/s.
    pub p0: PerJoint,
    /// p1.
    pub p1: PerJoint,
    /// p2.
    pub p2: PerJoint,
    /// s1, 1/rad.
    pub s1: PerJoint,
    /// s2.
    pub s2: PerJoint,
    /// Backward-Euler sub-steps per sample interval.
    pub substeps: u32,
}

impl Default for TdConfig {
    fn default() -> Self {
        let g = TdGains::PAPER;
        Self {
            p0: PerJoint::all(g.p0),
            p1: PerJoint::all(g.p1),
            p2: PerJoint::all(g.p2),
            s1: PerJoint::all(g.s1),
            s2: PerJoint::all(g.s2),
            substeps: 1,
        }
    }
}

fn default_torque_limit() -> PerJoint {
    PerJoint::all(DEFAULT_TORQUE_LIMIT_NM)
}

/// The `[controller]` table.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Control law; default `ptppc`.
    #[serde(default)]
    pub law: LawKind,
    /// Overshoot index δ ∈ (0, 1).
    pub delta: f64,
    /// Decrease-rate index γ ∈ (0, 1) of eq. (6).
    pub gamma: f64,
    /// ξ of eq. (20), 1/s; must exceed max H_q (Theorem 1).
    pub xi: f64,
    /// Gain k per joint (> 0).
    pub k: PerJoint,
    /// Prescribed settling time T, s.
    pub settling_time_s: f64,
    /// |τ| limit per joint, N m; default [`DEFAULT_TORQUE_LIMIT_NM`].
    #[serde(default = "default_torque_limit")]
    pub torque_limit_nm: PerJoint,
    /// Funnels on q̃ (rad).
    pub funnel_q: FunnelConfig,
    /// Funnels on x (rad/s).
    pub funnel_x: FunnelConfig,
    /// Required when `law = "traditional_ppc"`.
    #[serde(default)]
    pub traditional_ppc: Option<TraditionalPpcConfig>,
    /// Differentiator gains; default the paper's.
    #[serde(default)]
    pub td: TdConfig,
}

/// The `[reference]` table.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceConfig {
    /// Constant target; give exactly one of `q_rad` or `q_deg`.
    SetPoint {
        /// Target, rad.
        q_rad: Option<PerJoint>,
        /// Target, degrees.
        q_deg: Option<PerJoint>,
    },
    /// q_r = A sin(ω t + φ) + c per joint.
    Sinusoid {
        /// A, rad.
        amplitude_rad: PerJoint,
        /// ω, rad/s.
        angular_frequency_rad_s: PerJoint,
        /// φ, rad.
        phase_rad: PerJoint,
        /// c, rad.
        offset_rad: PerJoint,
    },
}

/// The tables of a scenario file this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct ControllerScenario {
    /// `[controller]`.
    pub controller: ControllerConfig,
    /// `[reference]`.
    pub reference: ReferenceConfig,
}

impl FunnelConfig {
    /// The typed funnel widths.
    pub fn to_params(&self) -> FunnelParams<JOINT_COUNT> {
        FunnelParams { initial: self.initial.0, steady: self.steady.0 }
    }
}

impl TdConfig {
    /// The typed gains and sub-steps.
    pub fn to_params(&self) -> TdParams<JOINT_COUNT> {
        TdParams {
            gains: std::array::from_fn(|i| TdGains {
                p0: self.p0.0[i],
                p1: self.p1.0[i],
                p2: self.p2.0[i],
                s1: self.s1.0[i],
                s2: self.s2.0[i],
            }),
            substeps: self.substeps,
        }
    }
}

/// The typed parameters of the law a `[controller]` table selects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawParams {
    /// `law = "ptppc"`.
    Ptppc(PtppcParams<JOINT_COUNT>),
    /// `law = "traditional_ppc"`.
    TraditionalPpc(TraditionalPpcParams<JOINT_COUNT>),
}

impl ControllerConfig {
    /// The decay profile of eq. (6) shared by both PTPPC funnels.
    pub fn prescribed_time_profile(&self) -> DecayProfile {
        self.ptppc_params().prescribed_time_profile()
    }

    /// Theorem 1's lower bound on ξ: max over t and joints of H_q, 1/s.
    pub fn xi_lower_bound(&self) -> f64 {
        self.ptppc_params().xi_lower_bound()
    }

    /// The table read as PTPPC parameters (whatever `law` says; not validated).
    pub fn ptppc_params(&self) -> PtppcParams<JOINT_COUNT> {
        PtppcParams {
            delta: self.delta,
            gamma: self.gamma,
            xi: self.xi,
            k: self.k.0,
            settling_time_s: self.settling_time_s,
            torque_limit_nm: self.torque_limit_nm.0,
            funnel_q: self.funnel_q.to_params(),
            funnel_x: self.funnel_x.to_params(),
            td: self.td.to_params(),
        }
    }

    /// The table read as traditional-PPC parameters, if it has a `[controller.traditional_ppc]`
    /// table (not validated).
    pub fn traditional_ppc_params(&self) -> Option<TraditionalPpcParams<JOINT_COUNT>> {
        self.traditional_ppc.map(|t| TraditionalPpcParams {
            delta: self.delta,
            xi: self.xi,
            k: self.k.0,
            decay_rate_per_s: t.decay_rate_per_s,
            torque_limit_nm: self.torque_limit_nm.0,
            funnel_x: self.funnel_x.to_params(),
            td: self.td.to_params(),
        })
    }

    /// The typed parameters of the law `law` selects. What only a file can get wrong is checked
    /// here: a traditional-PPC file must have its `[controller.traditional_ppc]` table, and its PTPPC
    /// part (the funnel the paper's comparison judges the law against) must be in range too.
    /// Everything else is checked by the parameters' own `validate`.
    pub fn law_params(&self) -> Result<LawParams, ConfigError> {
        match self.law {
            LawKind::Ptppc => Ok(LawParams::Ptppc(self.ptppc_params())),
            LawKind::TraditionalPpc => {
                self.ptppc_params().validate_ranges()?;
                self.traditional_ppc_params().map(LawParams::TraditionalPpc).ok_or_else(|| ConfigError::Inconsistent {
                    field: "controller.traditional_ppc".into(),
                    reason: "law = \"traditional_ppc\" needs a [controller.traditional_ppc] table with decay_rate_per_s (β of eq. 52)".into(),
                })
            }
        }
    }

    /// Checks every rule; the first broken one is returned, naming the key, its value and the
    /// allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self.law_params()? {
            LawParams::Ptppc(p) => p.validate(),
            LawParams::TraditionalPpc(p) => p.validate(),
        }
    }

    /// Validates, then builds the configured law tracking `reference`.
    pub fn build(&self, reference: Reference) -> Result<Box<dyn ControlLaw>, ConfigError> {
        Ok(match self.law_params()? {
            LawParams::Ptppc(p) => Box::new(Ptppc::new(p, reference)?),
            LawParams::TraditionalPpc(p) => Box::new(TraditionalPpc::new(p, reference)?),
        })
    }
}

impl ReferenceConfig {
    /// Validates and converts to a [`Reference`].
    pub fn to_reference(&self) -> Result<Reference, ConfigError> {
        let reference = match self {
            Self::SetPoint { q_rad, q_deg } => match (q_rad, q_deg) {
                (Some(rad), None) => Reference::SetPoint { q_rad: rad.0 },
                (None, Some(deg)) => {
                    // Degrees are a file's key only; checked before conversion so the message names it.
                    finite_each("reference.q_deg", &deg.0)?;
                    Reference::SetPoint { q_rad: deg.0.map(f64::to_radians) }
                }
                _ => {
                    return Err(ConfigError::Inconsistent {
                        field: "reference".into(),
                        reason: "kind = \"set_point\" needs exactly one of q_rad or q_deg".into(),
                    });
                }
            },
            Self::Sinusoid { amplitude_rad, angular_frequency_rad_s, phase_rad, offset_rad } => Reference::Sinusoid {
                amplitude_rad: amplitude_rad.0,
                angular_frequency_rad_s: angular_frequency_rad_s.0,
                phase_rad: phase_rad.0,
                offset_rad: offset_rad.0,
            },
        };
        reference.validate()?;
        Ok(reference)
    }
}

/// Reads a scenario file's text as every reader of the controller does: a regular file of at
/// most 1 MiB, refused before reading otherwise ([`ConfigError::Scenario`]); a file that cannot be
/// read is [`ConfigError::Read`].
pub fn read_scenario_text(path: &Path) -> Result<String, ConfigError> {
    scenario_file::read_scenario_file(path).map_err(|e| match e {
        ScenarioReadError::Refused(refused) => ConfigError::Scenario(refused),
        ScenarioReadError::Io(message) => ConfigError::Read { path: path.display().to_string(), message },
    })
}

impl ControllerScenario {
    /// Parses the `[controller]` and `[reference]` tables of a scenario's TOML text and validates
    /// them.
    ///
    /// A top-level table other than `[controller]`, `[reference]`, `[plant]` and `[run]` is
    /// refused first ([`ConfigError::Scenario`]).
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        check_top_level_tables(text)?;
        let scenario: Self = toml::from_str(text).map_err(|e| ConfigError::Parse { message: e.to_string() })?;
        scenario.controller.validate()?;
        scenario.reference.to_reference()?;
        Ok(scenario)
    }

    /// Reads and validates a scenario file: a regular file of at most 1 MiB, refused before
    /// reading otherwise ([`read_scenario_text`]).
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        Self::from_toml_str(&read_scenario_text(path)?)
    }

    /// Builds the configured law with its reference.
    pub fn build(&self) -> Result<Box<dyn ControlLaw>, ConfigError> {
        self.controller.build(self.reference.to_reference()?)
    }
}
