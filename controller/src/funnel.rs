//! A set of `N` funnels (one per joint) sharing one decay profile: α_i(t), θ_i, η_i and R_i.

use crate::performance::{DecayProfile, PerformanceFunction, ProfileValue};
use crate::transform::{BeforeLog, Branch, ErrorTransform};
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
        let inv_delta = 1.0 / self.delta;
        let mut alpha = [0.0; N];
        let mut inv_alpha = [0.0; N];
        let mut parts = [BeforeLog { theta: 0.0, log_argument: 1.0, dmu_dtheta: 0.0, clamped: false }; N];
        let done = self.transform_pairs(phi, e, inv_delta, &mut alpha, &mut inv_alpha, &mut parts);
        for i in done..N {
            alpha[i] = self.performance_function(i).at_profile(phi).0;
            inv_alpha[i] = 1.0 / alpha[i];
            let transform = ErrorTransform { delta: self.delta, branch: self.branches[i] };
            parts[i] = transform.apply_scaled_before_log(e[i], inv_alpha[i], inv_delta);
        }
        // The platform's `ln`, one value at a time: a vectorised fdlibm logarithm of our own
        // measured slower in this step (and would have changed the law's last bits).
        std::array::from_fn(|i| FunnelSample {
            alpha: alpha[i],
            eta: parts[i].finish().eta,
            r: parts[i].dmu_dtheta * inv_alpha[i],
            error_used: parts[i].theta * alpha[i],
            clamped: parts[i].clamped,
        })
    }
}

impl<const N: usize> FunnelSet<N> {
    /// α, 1/α and the transform up to its logarithm for joints in pairs, two per SSE2 register,
    /// with the operations of [`PerformanceFunction::at_profile`] and
    /// [`ErrorTransform::apply_scaled_before_log`] in their order, so the bits are theirs (see
    /// [`crate::lanes`]); the branch is folded into per-joint constants. Returns how many joints
    /// it did (an even number).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn transform_pairs(
        &self,
        phi: ProfileValue,
        e: &[f64; N],
        inv_delta: f64,
        alpha_out: &mut [f64; N],
        inv_alpha_out: &mut [f64; N],
        parts: &mut [BeforeLog; N],
    ) -> usize {
        use crate::lanes::{F64x2, Lane, LaneMask};
        use crate::transform::CLAMP_MARGIN;
        let d = self.delta;
        // Per joint: θ's bounds held inside Ω, and (a, b) = (p + θ, r − θ) with the scale s.
        let bounds = |i: usize| {
            let (lower, upper) = ErrorTransform { delta: d, branch: self.branches[i] }.omega();
            let margin = CLAMP_MARGIN * (upper - lower);
            (lower + margin, upper - margin)
        };
        let constants = |i: usize| match self.branches[i] {
            Branch::NonNegative => (d, 1.0, inv_delta),
            Branch::Negative => (1.0, d, d),
        };
        let splat = F64x2::splat;
        let mut j = 0;
        while j + 2 <= N {
            let ((lo0, hi0), (lo1, hi1)) = (bounds(j), bounds(j + 1));
            let ((p0, r0, s0), (p1, r1, s1)) = (constants(j), constants(j + 1));
            let (lower, upper) = (F64x2::new(lo0, lo1), F64x2::new(hi0, hi1));
            let (p, r, scale) = (F64x2::new(p0, p1), F64x2::new(r0, r1), F64x2::new(s0, s1));

            let steady = F64x2::load(&self.steady, j);
            let alpha = splat(phi.phi) * (F64x2::load(&self.initial, j) - steady) + steady;
            let inv_alpha = splat(1.0) / alpha;
            let raw = F64x2::load(e, j) * inv_alpha;
            let inside = raw.gt(lower).and(raw.lt(upper));
            let theta = F64x2::select(raw.is_nan(), splat(0.0), raw.clamp(lower, upper));
            let (a, b) = (p + theta, r - theta);
            let inv_ab = splat(1.0) / (a * b);
            let log_argument = a * a * inv_ab * scale;
            let dmu_dtheta = splat(1.0 + d) * inv_ab;

            alpha.store(alpha_out, j);
            inv_alpha.store(inv_alpha_out, j);
            for lane in 0..2 {
                parts[j + lane] = BeforeLog {
                    theta: theta.get(lane),
                    log_argument: log_argument.get(lane),
                    dmu_dtheta: dmu_dtheta.get(lane),
                    clamped: !inside.get(lane),
                };
            }
            j += 2;
        }
        j
    }

    /// Elsewhere every joint goes through the scalar path.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn transform_pairs(
        &self,
        _: ProfileValue,
        _: &[f64; N],
        _: f64,
        _: &mut [f64; N],
        _: &mut [f64; N],
        _: &mut [BeforeLog; N],
    ) -> usize {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xorshift::uniform;

    fn same_bits(a: &FunnelSample, b: &FunnelSample) -> bool {
        [(a.alpha, b.alpha), (a.eta, b.eta), (a.r, b.r), (a.error_used, b.error_used)]
            .iter()
            .all(|(x, y)| x.to_bits() == y.to_bits())
            && a.clamped == b.clamped
    }

    #[test]
    fn joints_taken_in_pairs_give_the_bits_of_one_joint_at_a_time() {
        // Seven joints: three SSE2 pairs and one left over on x86-64. Each is checked against a
        // one-joint set, which takes the scalar path everywhere.
        let mut next = uniform(0x9E37_79B9_7F4A_7C15);
        let special = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 1e300, -1e-300];
        for round in 0..20_000 {
            let delta = 0.05 + 0.9 * next();
            let initial: [f64; 7] = std::array::from_fn(|_| 0.1 + 3.0 * next());
            let steady: [f64; 7] = std::array::from_fn(|i| initial[i] * (0.001 + 0.5 * next()));
            let mut set = FunnelSet::new(
                DecayProfile::PrescribedTime { settling_time_s: 20.0, gamma: 0.8 },
                initial,
                steady,
                delta,
            );
            set.fix_branches(&std::array::from_fn(|_| next() - 0.5));
            let phi = ProfileValue { phi: next(), phi_dot: -next() };
            // Errors inside the funnel, near and beyond its edges, and a few that are not numbers.
            let e: [f64; 7] = std::array::from_fn(|i| match (round + i) % 11 {
                0 => special[(round / 11 + i) % special.len()],
                1 | 2 => (next() - 0.5) * 4.0 * initial[i],
                _ => (next() * (1.0 + delta) - delta) * (phi.phi * (initial[i] - steady[i]) + steady[i]),
            });
            let together = set.evaluate(phi, &e);
            for i in 0..7 {
                let one = FunnelSet::<1>::new(set.profile, [initial[i]], [steady[i]], delta);
                let one = FunnelSet { branches: [set.branches[i]], ..one };
                let alone = one.evaluate(phi, &[e[i]])[0];
                assert!(same_bits(&together[i], &alone), "joint {i}, e = {}: {:?} vs {alone:?}", e[i], together[i]);
            }
        }
    }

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
