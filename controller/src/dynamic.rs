//! A control law whose joint count is known only at run time, for the bindings (C, Python):
//! slices in and out instead of `[f64; N]`, one trait object for every law and joint count.
//!
//! [`DynLaw`] wraps any [`ControlLaw<N>`]; the joint count is checked on every call (a slice of
//! the wrong length is an error, never a panic), and nothing on the step path allocates. Laws
//! are built from a scenario's TOML text ([`from_toml`], 6 joints, feature `scenario`) or from
//! run-time PTPPC parameters ([`ptppc_from_spec`], 1 to [`MAX_JOINTS`] joints).

use crate::law::{ControlLaw, InitialConditionError, StepCounters, StepDiagnostics, StepOutput};
use crate::params::{FunnelParams, PtppcParams, TdParams};
use crate::reference::Reference;
use crate::td::TdGains;
use crate::validation::ConfigError;
use crate::{Ptppc, TraditionalPpc};
use thiserror::Error;

/// The largest joint count [`ptppc_from_spec`] builds (the status word has clamp bits for 8).
pub const MAX_JOINTS: usize = 8;

/// Why a call on a [`DynLaw`] was refused. The law's state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum CallError {
    /// A joint-angle slice of the wrong length.
    #[error("{what} has {given} values; this law has {joints} joints")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// Its length.
        given: usize,
        /// The law's joint count.
        joints: usize,
    },
    /// An output slice too short for the law's joints.
    #[error("{what} has room for {given} values; this law has {joints} joints")]
    TooShort {
        /// Which argument.
        what: &'static str,
        /// Its length.
        given: usize,
        /// The law's joint count.
        joints: usize,
    },
}

/// Why `start` failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StartError {
    /// The arguments do not fit the law.
    #[error(transparent)]
    Call(#[from] CallError),
    /// The first sample violates the law's initial conditions (Theorem 1).
    #[error(transparent)]
    InitialCondition(#[from] InitialConditionError),
}

/// The per-joint signals of the last accepted step, as slices of the law's joint count.
#[derive(Debug, Clone, Copy)]
pub struct DynDiagnostics<'a> {
    /// t − t0, s.
    pub time_s: f64,
    /// Joint-angle error q̃, rad.
    pub q_err_rad: &'a [f64],
    /// Auxiliary state x, rad/s.
    pub x: &'a [f64],
    /// TD velocity estimate ω, rad/s.
    pub velocity_estimate_rad_s: &'a [f64],
    /// q funnel half-width α_q, rad (+∞ for a law without a q funnel).
    pub alpha_q: &'a [f64],
    /// x funnel half-width α_x, rad/s.
    pub alpha_x: &'a [f64],
}

/// A control law of run-time joint count.
pub trait DynLaw: Send {
    /// Its joint count.
    fn joints(&self) -> usize;
    /// Its name (`ptppc`, `traditional_ppc`).
    fn name(&self) -> &'static str;
    /// [`ControlLaw::start`]: writes the first torque into `tau_out[..joints]`, returns the status bits.
    fn start(&mut self, t0: f64, q0: &[f64], tau_out: &mut [f64]) -> Result<u32, StartError>;
    /// [`ControlLaw::step`]: writes the torque into `tau_out[..joints]`, returns the status bits.
    /// Real-time safe: no allocation, no lock.
    fn step(&mut self, t: f64, q: &[f64], tau_out: &mut [f64]) -> Result<u32, CallError>;
    /// The last accepted step's signals.
    fn diagnostics(&self) -> DynDiagnostics<'_>;
    /// Accepted steps and rejections since start.
    fn steps_and_rejections(&self) -> (u64, u64);
    /// [`ControlLaw::reset`]: back to the state before `start`.
    fn reset(&mut self);
}

/// A `ControlLaw<N>` seen through [`DynLaw`].
struct Fixed<L, const N: usize>(L);

impl<L, const N: usize> Fixed<L, N> {
    fn angles<'q>(q: &'q [f64], what: &'static str) -> Result<&'q [f64; N], CallError> {
        q.try_into().map_err(|_| CallError::WrongLength { what, given: q.len(), joints: N })
    }

    fn write(out: StepOutput<N>, tau_out: &mut [f64]) -> Result<u32, CallError> {
        Self::check_room(tau_out)?;
        tau_out[..N].copy_from_slice(&out.tau_nm);
        Ok(out.status.0)
    }

    fn check_room(tau_out: &[f64]) -> Result<(), CallError> {
        if tau_out.len() < N {
            return Err(CallError::TooShort { what: "tau_out", given: tau_out.len(), joints: N });
        }
        Ok(())
    }
}

impl<L: ControlLaw<N> + Send, const N: usize> DynLaw for Fixed<L, N> {
    fn joints(&self) -> usize {
        N
    }

    fn name(&self) -> &'static str {
        self.0.name()
    }

    fn start(&mut self, t0: f64, q0: &[f64], tau_out: &mut [f64]) -> Result<u32, StartError> {
        let q0 = Self::angles(q0, "q0")?;
        Self::check_room(tau_out)?;
        let out = self.0.start(t0, q0)?;
        Ok(Self::write(out, tau_out)?)
    }

    #[inline]
    fn step(&mut self, t: f64, q: &[f64], tau_out: &mut [f64]) -> Result<u32, CallError> {
        let q = Self::angles(q, "q")?;
        Self::check_room(tau_out)?;
        let out = self.0.step(t, q);
        Self::write(out, tau_out)
    }

    fn diagnostics(&self) -> DynDiagnostics<'_> {
        let d: &StepDiagnostics<N> = self.0.diagnostics();
        DynDiagnostics {
            time_s: d.time_s,
            q_err_rad: &d.q_err_rad,
            x: &d.x,
            velocity_estimate_rad_s: &d.velocity_estimate_rad_s,
            alpha_q: &d.alpha_q,
            alpha_x: &d.alpha_x,
        }
    }

    fn steps_and_rejections(&self) -> (u64, u64) {
        let c: &StepCounters<N> = self.0.counters();
        (c.steps, c.rejected_non_finite + c.rejected_out_of_order)
    }

    fn reset(&mut self) {
        self.0.reset();
    }
}

/// Wraps a law of a compile-time joint count.
pub fn boxed<L: ControlLaw<N> + Send + 'static, const N: usize>(law: L) -> Box<dyn DynLaw> {
    Box::new(Fixed::<L, N>(law))
}

/// The law a scenario's TOML text describes (its `[controller]` and `[reference]` tables; other
/// tables are checked by name only), validated with the same rules and messages as the
/// `controller` command.
#[cfg(feature = "scenario")]
pub fn from_toml(text: &str) -> Result<Box<dyn DynLaw>, ConfigError> {
    use crate::config::{ControllerScenario, LawParams};
    let scenario = ControllerScenario::from_toml_str(text)?;
    let reference = scenario.reference.to_reference()?;
    Ok(match scenario.controller.law_params()? {
        LawParams::Ptppc(p) => boxed(Ptppc::new(p, reference)?),
        LawParams::TraditionalPpc(p) => boxed(TraditionalPpc::new(p, reference)?),
    })
}

/// PTPPC parameters of run-time joint count: [`PtppcParams`] with slices, plus a set-point
/// reference. Every slice must have `joints` values; the TD gains are the same for every joint.
#[derive(Debug, Clone, Copy)]
pub struct PtppcSpec<'a> {
    /// Joint count, 1 to [`MAX_JOINTS`].
    pub joints: usize,
    /// δ ∈ (0, 1).
    pub delta: f64,
    /// γ ∈ (0, 1).
    pub gamma: f64,
    /// ξ > 0, 1/s.
    pub xi: f64,
    /// T > 0, s.
    pub settling_time_s: f64,
    /// k per joint (> 0).
    pub k: &'a [f64],
    /// |τ| limit per joint, N m (> 0).
    pub torque_limit_nm: &'a [f64],
    /// α⁰_q per joint, rad.
    pub funnel_q_initial: &'a [f64],
    /// α^T_q per joint, rad.
    pub funnel_q_steady: &'a [f64],
    /// α⁰_x per joint, rad/s.
    pub funnel_x_initial: &'a [f64],
    /// α^T_x per joint, rad/s.
    pub funnel_x_steady: &'a [f64],
    /// TD gains, every joint.
    pub td_gains: TdGains,
    /// TD sub-steps per sample (1 to 1000).
    pub td_substeps: u32,
    /// Set-point q_r per joint, rad.
    pub reference_q_rad: &'a [f64],
}

/// Builds a PTPPC of `spec.joints` joints, validated with the same rules and messages as a
/// scenario file's (`controller.k[2] = -1 is out of range …`).
pub fn ptppc_from_spec(spec: &PtppcSpec<'_>) -> Result<Box<dyn DynLaw>, ConfigError> {
    macro_rules! build_for {
        ($($n:literal)*) => {
            match spec.joints {
                $($n => build::<$n>(spec),)*
                n => Err(ConfigError::OutOfRange {
                    field: "controller.joints".into(),
                    value: n as f64,
                    allowed: format!("an integer from 1 to {MAX_JOINTS}"),
                }),
            }
        };
    }
    build_for!(1 2 3 4 5 6 7 8)
}

fn build<const N: usize>(spec: &PtppcSpec<'_>) -> Result<Box<dyn DynLaw>, ConfigError> {
    let array = |field: &str, values: &[f64]| -> Result<[f64; N], ConfigError> {
        values.try_into().map_err(|_| ConfigError::Inconsistent {
            field: format!("controller.{field}"),
            reason: format!("has {} values; expected one per joint ({N})", values.len()),
        })
    };
    let params = PtppcParams::<N> {
        delta: spec.delta,
        gamma: spec.gamma,
        xi: spec.xi,
        k: array("k", spec.k)?,
        settling_time_s: spec.settling_time_s,
        torque_limit_nm: array("torque_limit_nm", spec.torque_limit_nm)?,
        funnel_q: FunnelParams {
            initial: array("funnel_q.initial", spec.funnel_q_initial)?,
            steady: array("funnel_q.steady", spec.funnel_q_steady)?,
        },
        funnel_x: FunnelParams {
            initial: array("funnel_x.initial", spec.funnel_x_initial)?,
            steady: array("funnel_x.steady", spec.funnel_x_steady)?,
        },
        td: TdParams { gains: [spec.td_gains; N], substeps: spec.td_substeps },
    };
    let reference = Reference::SetPoint { q_rad: array("reference.q_rad", spec.reference_q_rad)? };
    Ok(boxed(Ptppc::new(params, reference)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec<'a>(joints: usize, per_joint: &'a [f64], target: &'a [f64]) -> PtppcSpec<'a> {
        PtppcSpec {
            joints,
            delta: 0.9,
            gamma: 0.8,
            xi: 0.6,
            settling_time_s: 20.0,
            k: per_joint,
            torque_limit_nm: per_joint,
            funnel_q_initial: &[1.32; 16][..joints],
            funnel_q_steady: &[0.01; 16][..joints],
            funnel_x_initial: &[1.72; 16][..joints],
            funnel_x_steady: &[0.1; 16][..joints],
            td_gains: TdGains::PAPER,
            td_substeps: 1,
            reference_q_rad: target,
        }
    }

    #[test]
    fn a_law_of_any_joint_count_steps_like_the_typed_law_and_refuses_wrong_lengths() {
        let mut law = ptppc_from_spec(&spec(7, &[3.0; 7], &[0.5; 7])).unwrap();
        let mut typed = Ptppc::<7>::new(
            PtppcParams {
                delta: 0.9,
                gamma: 0.8,
                xi: 0.6,
                k: [3.0; 7],
                settling_time_s: 20.0,
                torque_limit_nm: [3.0; 7],
                funnel_q: FunnelParams::uniform(1.32, 0.01),
                funnel_x: FunnelParams::uniform(1.72, 0.1),
                td: TdParams::default(),
            },
            Reference::SetPoint { q_rad: [0.5; 7] },
        )
        .unwrap();
        let mut tau = [0.0; 8];
        let status = law.start(0.0, &[0.0; 7], &mut tau).unwrap();
        let first = typed.start(0.0, &[0.0; 7]).unwrap();
        assert_eq!((status, &tau[..7]), (first.status.0, &first.tau_nm[..]));
        let status = law.step(0.001, &[0.01; 7], &mut tau).unwrap();
        let next = typed.step(0.001, &[0.01; 7]);
        assert_eq!((status, &tau[..7]), (next.status.0, &next.tau_nm[..]));
        assert_eq!(
            law.step(0.002, &[0.0; 6], &mut tau),
            Err(CallError::WrongLength { what: "q", given: 6, joints: 7 })
        );
        assert_eq!(
            law.step(0.002, &[0.0; 7], &mut tau[..3]),
            Err(CallError::TooShort { what: "tau_out", given: 3, joints: 7 })
        );
        assert_eq!(law.steps_and_rejections(), (2, 0), "refused calls do not step the law");
    }

    #[test]
    fn bad_specs_are_refused_naming_the_key() {
        let err = ptppc_from_spec(&spec(9, &[3.0; 9], &[0.5; 9])).err().unwrap();
        assert!(err.to_string().contains("controller.joints"), "{err}");
        let err = ptppc_from_spec(&spec(3, &[3.0; 2], &[0.5; 3])).err().unwrap();
        assert!(
            err.to_string().contains("controller.k") && err.to_string().contains("expected one per joint (3)"),
            "{err}"
        );
        let err = ptppc_from_spec(&spec(2, &[3.0, -1.0], &[0.5; 2])).err().unwrap();
        assert!(err.to_string().contains("controller.k[2]"), "{err}");
    }
}
