//! The controller's part of a scenario file (`[controller]` and `[reference]`), validated
//! before anything starts.
//!
//! A scenario file is TOML; the plant and the launcher read their own tables (`[plant]`,
//! `[run]`) from the same file and this module ignores them. Inside the tables read here unknown
//! keys are errors, so a misspelt gain cannot silently fall back to a default. Per-joint values
//! take a number (all joints) or an array of six. See `scenarios/s1.toml` for a complete example.

use crate::funnel::FunnelSet;
use crate::law::ControlLaw;
use crate::per_joint::PerJoint;
use crate::performance::DecayProfile;
use crate::ppc::TraditionalPpc;
use crate::ptppc::Ptppc;
use crate::reference::Reference;
use crate::td::{TdGains, TrackingDifferentiator};
use crate::tracking::TrackingCore;
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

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

/// Default torque limit per joint, N m. The paper has none; its S1 torques stay below 15 N m.
pub const DEFAULT_TORQUE_LIMIT_NM: f64 = 100.0;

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

/// Why a configuration was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {message}")]
    Read {
        /// The path given.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not valid TOML or does not match the expected tables and types.
    #[error("scenario file is not valid: {message}")]
    Parse {
        /// The parser's message, with line and column.
        message: String,
    },
    /// A number lies outside its allowed range.
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// The key, e.g. `controller.funnel_q.initial[3]` (joint index 1-based).
        field: String,
        /// The value found.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// ξ does not exceed the largest decay rate of the q funnels (Theorem 1: ξ > max H_q).
    #[error(
        "controller.xi = {xi} must exceed max_t H_q(t) = {required:.6} 1/s (Theorem 1), computed from \
         funnel_q, settling_time_s and gamma"
    )]
    XiTooSmall {
        /// The ξ given, 1/s.
        xi: f64,
        /// max H_q, 1/s.
        required: f64,
    },
    /// A key needed by the chosen options is missing, or two keys exclude each other.
    #[error("{field}: {reason}")]
    Inconsistent {
        /// The key concerned.
        field: String,
        /// What is needed instead.
        reason: String,
    },
}

/// Checks that `value` lies in the open interval (lo, hi).
fn open_interval(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if value > lo && value < hi {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field: field.into(), value, allowed: format!("{lo} < value < {hi}") })
    }
}

/// Checks that `value` is finite and > 0.
fn positive(field: &str, value: f64) -> Result<(), ConfigError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field: field.into(), value, allowed: "a finite number > 0".into() })
    }
}

/// Checks that every joint's value is finite and > 0.
fn positive_each(field: &str, values: &PerJoint) -> Result<(), ConfigError> {
    for (i, &v) in values.0.iter().enumerate() {
        positive(&format!("{field}[{}]", i + 1), v)?;
    }
    Ok(())
}

fn finite_each(field: &str, values: &PerJoint) -> Result<(), ConfigError> {
    for (i, &v) in values.0.iter().enumerate() {
        if !v.is_finite() {
            return Err(ConfigError::OutOfRange {
                field: format!("{field}[{}]", i + 1),
                value: v,
                allowed: "a finite number".into(),
            });
        }
    }
    Ok(())
}

impl FunnelConfig {
    fn validate(&self, name: &str) -> Result<(), ConfigError> {
        positive_each(&format!("controller.{name}.steady"), &self.steady)?;
        for i in 0..6 {
            let (a0, at) = (self.initial.0[i], self.steady.0[i]);
            if !(a0 > at && a0.is_finite()) {
                return Err(ConfigError::OutOfRange {
                    field: format!("controller.{name}.initial[{}]", i + 1),
                    value: a0,
                    allowed: format!("a finite number > controller.{name}.steady[{}] = {at} (α⁰ > α^T > 0)", i + 1),
                });
            }
        }
        Ok(())
    }
}

impl ControllerConfig {
    /// The decay profile of eq. (6) shared by both PTPPC funnels.
    pub fn prescribed_time_profile(&self) -> DecayProfile {
        DecayProfile::PrescribedTime { settling_time_s: self.settling_time_s, gamma: self.gamma }
    }

    fn funnel_q_set(&self) -> FunnelSet {
        FunnelSet::new(self.prescribed_time_profile(), self.funnel_q.initial.0, self.funnel_q.steady.0, self.delta)
    }

    /// Theorem 1's lower bound on ξ: max over t and joints of H_q, 1/s.
    pub fn xi_lower_bound(&self) -> f64 {
        self.funnel_q_set().max_decay_rate()
    }

    /// Checks every rule; the first broken one is returned, naming the key, its value and the
    /// allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        open_interval("controller.delta", self.delta, 0.0, 1.0)?;
        open_interval("controller.gamma", self.gamma, 0.0, 1.0)?;
        positive("controller.settling_time_s", self.settling_time_s)?;
        positive("controller.xi", self.xi)?;
        positive_each("controller.k", &self.k)?;
        positive_each("controller.torque_limit_nm", &self.torque_limit_nm)?;
        self.funnel_q.validate("funnel_q")?;
        self.funnel_x.validate("funnel_x")?;
        let td = &self.td;
        for (name, v) in [("p0", &td.p0), ("p1", &td.p1), ("p2", &td.p2), ("s1", &td.s1), ("s2", &td.s2)] {
            positive_each(&format!("controller.td.{name}"), v)?;
        }
        if !(1..=1000).contains(&td.substeps) {
            return Err(ConfigError::OutOfRange {
                field: "controller.td.substeps".into(),
                value: f64::from(td.substeps),
                allowed: "an integer from 1 to 1000".into(),
            });
        }
        match (self.law, &self.traditional_ppc) {
            (LawKind::Ptppc, _) => {
                let required = self.xi_lower_bound();
                // NaN-safe: anything but a definite "greater" is refused.
                if self.xi.partial_cmp(&required) != Some(std::cmp::Ordering::Greater) {
                    return Err(ConfigError::XiTooSmall { xi: self.xi, required });
                }
            }
            (LawKind::TraditionalPpc, None) => {
                return Err(ConfigError::Inconsistent {
                    field: "controller.traditional_ppc".into(),
                    reason: "law = \"traditional_ppc\" needs a [controller.traditional_ppc] table with decay_rate_per_s (β of eq. 52)".into(),
                });
            }
            (LawKind::TraditionalPpc, Some(t)) => {
                positive("controller.traditional_ppc.decay_rate_per_s", t.decay_rate_per_s)?
            }
        }
        Ok(())
    }

    fn td_gains(&self) -> [TdGains; 6] {
        let td = &self.td;
        std::array::from_fn(|i| TdGains {
            p0: td.p0.0[i],
            p1: td.p1.0[i],
            p2: td.p2.0[i],
            s1: td.s1.0[i],
            s2: td.s2.0[i],
        })
    }

    /// Validates, then builds the configured law tracking `reference`.
    pub fn build(&self, reference: Reference) -> Result<Box<dyn ControlLaw>, ConfigError> {
        self.validate()?;
        let td = TrackingDifferentiator::new(self.td_gains(), self.td.substeps);
        let core = TrackingCore::new(td, reference, self.xi, self.torque_limit_nm.0);
        Ok(match (self.law, self.traditional_ppc) {
            (LawKind::TraditionalPpc, Some(t)) => {
                let profile = DecayProfile::Exponential { decay_rate_per_s: t.decay_rate_per_s };
                let funnel_x = FunnelSet::new(profile, self.funnel_x.initial.0, self.funnel_x.steady.0, self.delta);
                Box::new(TraditionalPpc::new(core, funnel_x, self.k.0))
            }
            _ => {
                let profile = self.prescribed_time_profile();
                let funnel_x = FunnelSet::new(profile, self.funnel_x.initial.0, self.funnel_x.steady.0, self.delta);
                Box::new(Ptppc::new(core, self.funnel_q_set(), funnel_x, self.k.0))
            }
        })
    }
}

impl ReferenceConfig {
    /// Validates and converts to a [`Reference`].
    pub fn to_reference(&self) -> Result<Reference, ConfigError> {
        match self {
            Self::SetPoint { q_rad, q_deg } => match (q_rad, q_deg) {
                (Some(rad), None) => {
                    finite_each("reference.q_rad", rad)?;
                    Ok(Reference::SetPoint { q_rad: rad.0 })
                }
                (None, Some(deg)) => {
                    finite_each("reference.q_deg", deg)?;
                    Ok(Reference::SetPoint { q_rad: deg.0.map(f64::to_radians) })
                }
                _ => Err(ConfigError::Inconsistent {
                    field: "reference".into(),
                    reason: "kind = \"set_point\" needs exactly one of q_rad or q_deg".into(),
                }),
            },
            Self::Sinusoid { amplitude_rad, angular_frequency_rad_s, phase_rad, offset_rad } => {
                finite_each("reference.amplitude_rad", amplitude_rad)?;
                finite_each("reference.angular_frequency_rad_s", angular_frequency_rad_s)?;
                finite_each("reference.phase_rad", phase_rad)?;
                finite_each("reference.offset_rad", offset_rad)?;
                Ok(Reference::Sinusoid {
                    amplitude_rad: amplitude_rad.0,
                    angular_frequency_rad_s: angular_frequency_rad_s.0,
                    phase_rad: phase_rad.0,
                    offset_rad: offset_rad.0,
                })
            }
        }
    }
}

impl ControllerScenario {
    /// Parses the `[controller]` and `[reference]` tables of a scenario's TOML text and validates
    /// them.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let scenario: Self = toml::from_str(text).map_err(|e| ConfigError::Parse { message: e.to_string() })?;
        scenario.controller.validate()?;
        scenario.reference.to_reference()?;
        Ok(scenario)
    }

    /// Reads and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::Read { path: path.display().to_string(), message: e.to_string() })?;
        Self::from_toml_str(&text)
    }

    /// Builds the configured law with its reference.
    pub fn build(&self) -> Result<Box<dyn ControlLaw>, ConfigError> {
        self.controller.build(self.reference.to_reference()?)
    }
}
