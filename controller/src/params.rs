//! Typed parameters of both laws, for `N` joints, and their validation.
//!
//! These are what [`Ptppc::new`](crate::Ptppc) and [`TraditionalPpc::new`](crate::TraditionalPpc)
//! take; a scenario file's `[controller]` table (feature `scenario`) is turned into them, so both
//! ways in share one set of rules and messages. Field names match the scenario-file keys, and a
//! refusal names the key (`controller.k[4]`, joint index 1-based); see [`crate::validation`].

use crate::funnel::FunnelSet;
use crate::performance::DecayProfile;
use crate::td::TdGains;
use crate::validation::{ConfigError, open_interval, positive, positive_each};
use ipc_types::JOINT_COUNT;

/// Default torque limit per joint, N m. The paper has none; its S1 torques stay below 15 N m.
pub const DEFAULT_TORQUE_LIMIT_NM: f64 = 100.0;

/// Most tracking-differentiator sub-steps per sample interval.
pub const MAX_TD_SUBSTEPS: u32 = 1000;

/// α⁰ and α^T (or α^∞) of one family of funnels, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunnelParams<const N: usize = JOINT_COUNT> {
    /// α⁰ per joint (rad for q, rad/s for x); must exceed `steady`.
    pub initial: [f64; N],
    /// α^T (or α^∞) per joint, the steady-state half-width; > 0.
    pub steady: [f64; N],
}

impl<const N: usize> FunnelParams<N> {
    /// The same α⁰ and α^T for every joint.
    pub const fn uniform(initial: f64, steady: f64) -> Self {
        Self { initial: [initial; N], steady: [steady; N] }
    }

    /// α^T > 0 and finite, α⁰ > α^T and finite, for every joint; `name` is `funnel_q` or `funnel_x`.
    fn validate(&self, name: &str) -> Result<(), ConfigError> {
        positive_each(&format!("controller.{name}.steady"), &self.steady)?;
        for i in 0..N {
            let (a0, at) = (self.initial[i], self.steady[i]);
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

    /// The funnel set these widths describe, with decay profile `profile` and overshoot index δ.
    fn funnel_set(&self, profile: DecayProfile, delta: f64) -> FunnelSet<N> {
        FunnelSet::new(profile, self.initial, self.steady, delta)
    }
}

/// Tracking differentiator gains per joint, eq. (15), and the integration sub-steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdParams<const N: usize = JOINT_COUNT> {
    /// Gains per joint (all > 0).
    pub gains: [TdGains; N],
    /// Backward-Euler sub-steps per sample interval, 1 to [`MAX_TD_SUBSTEPS`].
    pub substeps: u32,
}

impl<const N: usize> Default for TdParams<N> {
    /// The paper's gains ([`TdGains::PAPER`]) on every joint, one sub-step per sample.
    fn default() -> Self {
        Self { gains: [TdGains::PAPER; N], substeps: 1 }
    }
}

impl<const N: usize> TdParams<N> {
    /// Every gain finite and > 0 (all joints' p0 first, then p1, …), sub-steps in range.
    fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.gains;
        for (name, values) in [
            ("p0", g.map(|g| g.p0)),
            ("p1", g.map(|g| g.p1)),
            ("p2", g.map(|g| g.p2)),
            ("s1", g.map(|g| g.s1)),
            ("s2", g.map(|g| g.s2)),
        ] {
            positive_each(&format!("controller.td.{name}"), &values)?;
        }
        if !(1..=MAX_TD_SUBSTEPS).contains(&self.substeps) {
            return Err(ConfigError::OutOfRange {
                field: "controller.td.substeps".into(),
                value: f64::from(self.substeps),
                allowed: format!("an integer from 1 to {MAX_TD_SUBSTEPS}"),
            });
        }
        Ok(())
    }
}

/// Parameters of the PTPPC, eqs. (20)–(29): funnels on q̃ and x narrowing to their steady widths at
/// the prescribed time T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PtppcParams<const N: usize = JOINT_COUNT> {
    /// Overshoot index δ ∈ (0, 1).
    pub delta: f64,
    /// Decrease-rate index γ ∈ (0, 1) of eq. (6).
    pub gamma: f64,
    /// ξ of eq. (20), 1/s; must exceed max H_q (Theorem 1, see [`xi_lower_bound`](Self::xi_lower_bound)).
    pub xi: f64,
    /// Gain k per joint (> 0).
    pub k: [f64; N],
    /// Prescribed settling time T, s (> 0).
    pub settling_time_s: f64,
    /// |τ| limit per joint, N m (> 0); the scenario files' default is [`DEFAULT_TORQUE_LIMIT_NM`].
    pub torque_limit_nm: [f64; N],
    /// Funnels on q̃, rad.
    pub funnel_q: FunnelParams<N>,
    /// Funnels on x, rad/s.
    pub funnel_x: FunnelParams<N>,
    /// Differentiator gains and sub-steps.
    pub td: TdParams<N>,
}

impl PtppcParams<JOINT_COUNT> {
    /// The paper's scenario S1 (`scenarios/s1.toml`'s `[controller]` table, which a test keeps
    /// equal to this): the gains and funnels of the paper's Table 2, with the scenario files'
    /// default torque limit and TD.
    pub fn paper_s1() -> Self {
        PtppcParams {
            delta: 0.9,
            gamma: 0.8,
            xi: 0.6,
            k: [3.0, 25.0, 6.0, 8.0, 25.0, 5.0],
            settling_time_s: 20.0,
            torque_limit_nm: [DEFAULT_TORQUE_LIMIT_NM; JOINT_COUNT],
            funnel_q: FunnelParams::uniform(1.32, 0.01),
            funnel_x: FunnelParams::uniform(1.72, 0.1),
            td: TdParams::default(),
        }
    }
}

impl<const N: usize> PtppcParams<N> {
    /// The decay profile of eq. (6) shared by both funnels.
    pub fn prescribed_time_profile(&self) -> DecayProfile {
        DecayProfile::PrescribedTime { settling_time_s: self.settling_time_s, gamma: self.gamma }
    }

    /// The q funnels these parameters describe.
    pub(crate) fn funnel_q_set(&self) -> FunnelSet<N> {
        self.funnel_q.funnel_set(self.prescribed_time_profile(), self.delta)
    }

    /// The x funnels these parameters describe.
    pub(crate) fn funnel_x_set(&self) -> FunnelSet<N> {
        self.funnel_x.funnel_set(self.prescribed_time_profile(), self.delta)
    }

    /// Theorem 1's lower bound on ξ: max over t and joints of H_q = −α̇_q/α_q, 1/s.
    pub fn xi_lower_bound(&self) -> f64 {
        self.funnel_q_set().max_decay_rate()
    }

    /// Checks every rule, in a fixed order; the first broken one is returned, naming the key, its
    /// value and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_ranges()?;
        let required = self.xi_lower_bound();
        // NaN-safe: anything but a definite "greater" is refused.
        if self.xi.partial_cmp(&required) != Some(std::cmp::Ordering::Greater) {
            return Err(ConfigError::XiTooSmall { xi: self.xi, required });
        }
        Ok(())
    }

    /// Every rule but Theorem 1's bound on ξ. A scenario file for the traditional PPC is held to
    /// these too: it still carries the PTPPC funnel that the paper's comparison judges it against.
    pub(crate) fn validate_ranges(&self) -> Result<(), ConfigError> {
        open_interval("controller.delta", self.delta, 0.0, 1.0)?;
        open_interval("controller.gamma", self.gamma, 0.0, 1.0)?;
        positive("controller.settling_time_s", self.settling_time_s)?;
        positive("controller.xi", self.xi)?;
        positive_each("controller.k", &self.k)?;
        positive_each("controller.torque_limit_nm", &self.torque_limit_nm)?;
        self.funnel_q.validate("funnel_q")?;
        self.funnel_x.validate("funnel_x")?;
        self.td.validate()
    }
}

/// Parameters of the traditional PPC of the paper's comparison: an exponential funnel, eq. (52),
/// on x only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraditionalPpcParams<const N: usize = JOINT_COUNT> {
    /// Overshoot index δ ∈ (0, 1).
    pub delta: f64,
    /// ξ of eq. (20), 1/s (> 0).
    pub xi: f64,
    /// Gain k per joint (> 0).
    pub k: [f64; N],
    /// β of eq. (52), 1/s (> 0).
    pub decay_rate_per_s: f64,
    /// |τ| limit per joint, N m (> 0).
    pub torque_limit_nm: [f64; N],
    /// Funnels on x, rad/s: α⁰ and α^∞ of eq. (52).
    pub funnel_x: FunnelParams<N>,
    /// Differentiator gains and sub-steps.
    pub td: TdParams<N>,
}

impl<const N: usize> TraditionalPpcParams<N> {
    /// The exponential decay profile of eq. (52).
    pub fn exponential_profile(&self) -> DecayProfile {
        DecayProfile::Exponential { decay_rate_per_s: self.decay_rate_per_s }
    }

    /// The x funnels these parameters describe.
    pub(crate) fn funnel_x_set(&self) -> FunnelSet<N> {
        self.funnel_x.funnel_set(self.exponential_profile(), self.delta)
    }

    /// Checks every rule, in the same order as [`PtppcParams::validate`] (the same keys, the same
    /// messages), then β.
    pub fn validate(&self) -> Result<(), ConfigError> {
        open_interval("controller.delta", self.delta, 0.0, 1.0)?;
        positive("controller.xi", self.xi)?;
        positive_each("controller.k", &self.k)?;
        positive_each("controller.torque_limit_nm", &self.torque_limit_nm)?;
        self.funnel_x.validate("funnel_x")?;
        self.td.validate()?;
        positive("controller.traditional_ppc.decay_rate_per_s", self.decay_rate_per_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s1() -> PtppcParams<JOINT_COUNT> {
        PtppcParams::paper_s1()
    }

    #[test]
    fn the_s1_parameters_are_accepted_and_their_xi_bound_is_near_0_402() {
        assert_eq!(s1().validate(), Ok(()));
        assert!((s1().xi_lower_bound() - 0.4018).abs() < 5e-4);
    }

    #[test]
    fn the_first_broken_rule_is_reported_with_the_scenario_key() {
        let mut p = s1();
        p.k[3] = -8.0;
        p.td.substeps = 0;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "controller.k[4] = -8 is out of range: allowed a finite number > 0"
        );
        p.k[3] = 8.0;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "controller.td.substeps = 0 is out of range: allowed an integer from 1 to 1000"
        );
        p.td.substeps = 1;
        p.td.gains[2].s1 = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().starts_with("controller.td.s1[3] = NaN"));
    }

    #[test]
    fn the_traditional_ppc_checks_beta_last_and_not_xi_against_the_q_funnel() {
        let p = TraditionalPpcParams {
            delta: 0.9,
            xi: 0.1,
            k: [1.0; 3],
            decay_rate_per_s: 0.0,
            torque_limit_nm: [10.0; 3],
            funnel_x: FunnelParams::uniform(1.0, 0.1),
            td: TdParams::default(),
        };
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "controller.traditional_ppc.decay_rate_per_s = 0 is out of range: allowed a finite number > 0"
        );
        assert_eq!(TraditionalPpcParams { decay_rate_per_s: 0.25, ..p }.validate(), Ok(()));
    }
}
