//! A set of `N` funnels (one per joint) sharing one decay profile: α_i(t), θ_i, η_i and R_i.

use crate::performance::{DecayProfile, PerformanceFunction, ProfileValue};
use crate::transform::{Branch, ErrorTransform};
use ipc_types::JOINT_COUNT;

/// One joint's funnel evaluated at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FunnelSample {
    /// α(t), units of the error.
    pub alpha: f64,
    /// η = μ(θ), dimensionless.
    pub eta: f64,
    /// R = (∂μ/∂θ)/α, 1/(units of the error).
    pub r: f64,
    /// The error actually used, θ·α: equal to the input unless θ was clamped into Ω.
    pub error_used: f64,
    /// Whether θ left Ω and was clamped.
    pub clamped: bool,
}

/// `N` funnels α_i(t) = φ(t)(α⁰_i − α^∞_i) + α^∞_i with one profile φ and one δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunnelSet<const N: usize = JOINT_COUNT> {
    /// Shared decay profile.
    pub profile: DecayProfile,
    /// α⁰ per joint.
    pub initial: [f64; N],
    /// α^T (or α^∞) per joint.
    pub steady: [f64; N],
    /// Overshoot index δ ∈ (0, 1).
    pub delta: f64,
    /// Branch per joint, fixed at start.
    pub branches: [Branch; N],
}

impl<const N: usize> FunnelSet<N> {
    /// A funnel set with every branch non-negative until [`fix_branches`](Self::fix_branches).
    pub fn new(profile: DecayProfile, initial: [f64; N], steady: [f64; N], delta: f64) -> Self {
        Self { profile, initial, steady, delta, branches: [Branch::NonNegative; N] }
    }

    /// Joint `i`'s performance function.
    pub fn performance_function(&self, i: usize) -> PerformanceFunction {
        PerformanceFunction { profile: self.profile, initial: self.initial[i], steady: self.steady[i] }
    }

    /// Fixes each joint's branch by the sign of its first error (eq. 4).
    pub fn fix_branches(&mut self, first_errors: &[f64; N]) {
        self.branches = first_errors.map(Branch::for_initial_error);
    }

    /// The first joint (0-based) whose |e(0)| is not below α⁰, if any: Theorem 1 needs
    /// α⁰ > |e(0)|.
    pub fn first_violation(&self, first_errors: &[f64; N]) -> Option<usize> {
        // NaN-safe: anything but a definite "less" is a violation.
        (0..N).find(|&i| first_errors[i].abs().partial_cmp(&self.initial[i]) != Some(std::cmp::Ordering::Less))
    }

    /// Largest H = −α̇/α over time and joints (Theorem 1's l_H), 1/s.
    pub fn max_decay_rate(&self) -> f64 {
        (0..N).map(|i| self.performance_function(i).max_decay_rate()).fold(0.0, f64::max)
    }

    /// Evaluates all `N` funnels at profile value `phi` for the errors `e`.
    ///
    /// Real-time safe: no allocation; finite output for finite input.
    #[inline]
    pub fn evaluate(&self, phi: ProfileValue, e: &[f64; N]) -> [FunnelSample; N] {
        let mut out = [FunnelSample::default(); N];
        let inv_delta = 1.0 / self.delta;
        for i in 0..N {
            let (alpha, _) = self.performance_function(i).at_profile(phi);
            let inv_alpha = 1.0 / alpha;
            let transform = ErrorTransform { delta: self.delta, branch: self.branches[i] };
            let t = transform.apply_scaled(e[i], inv_alpha, inv_delta);
            out[i] = FunnelSample {
                alpha,
                eta: t.eta,
                r: t.dmu_dtheta * inv_alpha,
                error_used: t.theta * alpha,
                clamped: t.clamped,
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s1_q() -> FunnelSet {
        FunnelSet::new(
            DecayProfile::PrescribedTime { settling_time_s: 20.0, gamma: 0.8 },
            [1.32; JOINT_COUNT],
            [0.01; JOINT_COUNT],
            0.9,
        )
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn r_and_h_match_hand_computed_values_before_t_on_both_branches() {
        let mut set = s1_q();
        set.fix_branches(&[0.1, -0.1, 0.1, -0.1, 0.1, -0.1]);
        // t = 5 s: α = 0.320869140625, α̇ = −0.103623046875 (see performance.rs).
        let alpha = 0.320869140625;
        let theta = 0.1 / alpha;
        let phi = set.profile.evaluate(5.0);
        let out = set.evaluate(phi, &[0.1, -0.1, 0.1, -0.1, 0.1, -0.1]);
        // e ≥ 0 branch: R = (1+δ)/((δ+θ)(1−θ))/α ; e < 0 branch at −θ: (1+δ)/((δ−(−θ))(1+(−θ)))/α.
        let r_expected = 1.9 / ((0.9 + theta) * (1.0 - theta)) / alpha;
        assert!(close(out[0].r, r_expected, 1e-14));
        assert!(close(out[1].r, r_expected, 1e-14));
        assert!(close(out[0].eta, ((0.9 + theta) / (0.9 * (1.0 - theta))).ln(), 1e-14));
        assert!(close(out[1].eta, -((0.9 + theta) / (0.9 * (1.0 - theta))).ln(), 1e-14));
        // H = −α̇/α = 0.103623046875 / 0.320869140625.
        assert!(close(set.performance_function(0).decay_rate(5.0), 0.103623046875 / 0.320869140625, 1e-14));
    }

    #[test]
    fn after_t_the_funnel_is_its_steady_width_and_h_is_zero() {
        let mut set = s1_q();
        set.fix_branches(&[0.001; JOINT_COUNT]);
        let out = set.evaluate(set.profile.evaluate(30.0), &[0.005; JOINT_COUNT]);
        // α = 0.01, θ = 0.5: R = 1.9/(1.4·0.5)/0.01 = 271.42857142857144.
        assert!(close(out[0].alpha, 0.01, 1e-15));
        assert!(close(out[0].r, 271.42857142857144, 1e-13));
        assert_eq!(set.performance_function(0).decay_rate(30.0), 0.0);
    }

    #[test]
    fn the_first_violation_names_the_joint_whose_error_is_not_inside_alpha0() {
        let set = s1_q();
        assert_eq!(set.first_violation(&[0.0, 1.0, -1.31, 0.2, 0.3, 0.4]), None);
        assert_eq!(set.first_violation(&[0.0, 1.0, -1.32, 0.2, 2.0, 0.4]), Some(2));
        assert_eq!(set.first_violation(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]), Some(0));
    }
}
