//! Performance functions α(t): the funnel half-widths that bound a tracking error.
//!
//! Both functions of the paper have the form
//!
//! ```text
//! α(t) = φ(t)·(α⁰ − α^∞) + α^∞,        α̇(t) = φ̇(t)·(α⁰ − α^∞)
//! ```
//!
//! with a decay profile φ falling from φ(0) = 1 towards 0:
//!
//! * prescribed time, eq. (6): φ(t) = ((T − t)/T)^(1/(1−γ)) for 0 ≤ t ≤ T and 0 after, so α
//!   reaches its steady value α^T exactly at t = T and stays there;
//! * exponential (traditional PPC), eq. (52): φ(t) = e^(−βt), reaching α^∞ only asymptotically.
//!
//! The profile is shared by every joint (the paper uses one T and γ), so a controller evaluates it
//! once per step with [`DecayProfile::evaluate`] and then each joint's α with
//! [`PerformanceFunction::at_profile`]. Time t is seconds since the controller started.

/// φ(t) and φ̇(t) of a decay profile at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileValue {
    /// φ(t), dimensionless, in [0, 1].
    pub phi: f64,
    /// φ̇(t), 1/s, ≤ 0.
    pub phi_dot: f64,
}

/// How a funnel narrows from its initial to its steady half-width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DecayProfile {
    /// Eq. (6): φ(t) = ((T − t)/T)^(1/(1−γ)) on [0, T], 0 after.
    PrescribedTime {
        /// Prescribed settling time T, seconds (> 0).
        settling_time_s: f64,
        /// Decrease-rate index γ ∈ (0, 1).
        gamma: f64,
    },
    /// Eq. (52): φ(t) = e^(−βt).
    Exponential {
        /// Decay rate β, 1/s (> 0).
        decay_rate_per_s: f64,
    },
}

impl DecayProfile {
    /// Evaluates φ(t) and φ̇(t); t < 0 is treated as t = 0.
    ///
    /// Prescribed time, with p = 1/(1−γ) and s = (T − t)/T:
    /// φ = s^p, φ̇ = −(p/T)·s^(p−1) for t ≤ T; φ = φ̇ = 0 after. Exponential: φ = e^(−βt),
    /// φ̇ = −β e^(−βt). Real-time safe: no allocation, one `powf` or `exp`.
    #[inline]
    pub fn evaluate(&self, t: f64) -> ProfileValue {
        let t = t.max(0.0);
        match *self {
            Self::PrescribedTime { settling_time_s, gamma } => {
                if t >= settling_time_s {
                    return ProfileValue { phi: 0.0, phi_dot: 0.0 };
                }
                let p = 1.0 / (1.0 - gamma);
                let s = (settling_time_s - t) / settling_time_s;
                let s_pow = s.powf(p - 1.0);
                ProfileValue { phi: s_pow * s, phi_dot: -(p / settling_time_s) * s_pow }
            }
            Self::Exponential { decay_rate_per_s } => {
                let phi = (-decay_rate_per_s * t).exp();
                ProfileValue { phi, phi_dot: -decay_rate_per_s * phi }
            }
        }
    }
}

/// One funnel half-width α(t) = φ(t)(α⁰ − α^∞) + α^∞ (rad for joint angles, rad/s for the
/// auxiliary state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerformanceFunction {
    /// How the funnel narrows.
    pub profile: DecayProfile,
    /// α⁰ = α(0), > `steady`.
    pub initial: f64,
    /// α^T (prescribed time) or α^∞ (exponential), > 0.
    pub steady: f64,
}

impl PerformanceFunction {
    /// α(t).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.at_profile(self.profile.evaluate(t)).0
    }

    /// α̇(t), per second.
    #[inline]
    pub fn derivative(&self, t: f64) -> f64 {
        self.at_profile(self.profile.evaluate(t)).1
    }

    /// (α, α̇) from an already evaluated profile, so several joints can share one evaluation.
    #[inline]
    pub fn at_profile(&self, profile: ProfileValue) -> (f64, f64) {
        let span = self.initial - self.steady;
        (profile.phi * span + self.steady, profile.phi_dot * span)
    }

    /// H(t) = −α̇(t)/α(t) ≥ 0, eq. (13), per second.
    #[inline]
    pub fn decay_rate(&self, t: f64) -> f64 {
        let (alpha, alpha_dot) = self.at_profile(self.profile.evaluate(t));
        -alpha_dot / alpha
    }

    /// max over t ≥ 0 of H(t) = −α̇/α, per second: Theorem 1 needs ξ greater than this for the
    /// joint-angle funnels.
    ///
    /// Prescribed time, with Δ = α⁰ − α^T, p = 1/(1−γ) and s = (T − t)/T:
    /// H(s) = (p/T)·Δ s^(p−1) / (Δ s^p + α^T). Setting dH/ds = 0 gives Δ s*^p = (p − 1) α^T, so
    /// the maximum sits at s* = ((p−1) α^T/Δ)^(1/p) when s* < 1, where H = (p/T)·Δ s*^(p−1)/(p α^T);
    /// otherwise at t = 0, H = (p/T)·Δ/α⁰. Exponential: H is largest at t = 0, H = β Δ/α⁰.
    pub fn max_decay_rate(&self) -> f64 {
        let span = self.initial - self.steady;
        match self.profile {
            DecayProfile::PrescribedTime { settling_time_s, gamma } => {
                let p = 1.0 / (1.0 - gamma);
                let s_star = ((p - 1.0) * self.steady / span).powf(1.0 / p);
                if s_star < 1.0 {
                    (p / settling_time_s) * span * s_star.powf(p - 1.0) / (p * self.steady)
                } else {
                    (p / settling_time_s) * span / self.initial
                }
            }
            DecayProfile::Exponential { decay_rate_per_s } => decay_rate_per_s * span / self.initial,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S1_Q: PerformanceFunction = PerformanceFunction {
        profile: DecayProfile::PrescribedTime { settling_time_s: 20.0, gamma: 0.8 },
        initial: 1.32,
        steady: 0.01,
    };

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn prescribed_time_alpha_matches_hand_computed_values_before_and_after_t() {
        // p = 1/(1−0.8) = 5. At t = 5 s: s = 0.75, s^5 = 0.2373046875,
        // α = 0.2373046875·1.31 + 0.01 = 0.320869140625;
        // α̇ = −(5/20)·0.75^4·1.31 = −0.25·0.31640625·1.31 = −0.103623046875.
        assert!(close(S1_Q.value(5.0), 0.320869140625, 1e-14));
        assert!(close(S1_Q.derivative(5.0), -0.103623046875, 1e-14));
        // t = 0: α = α⁰, α̇ = −(p/T)Δ = −0.3275.
        assert!(close(S1_Q.value(0.0), 1.32, 1e-15));
        assert!(close(S1_Q.derivative(0.0), -0.3275, 1e-14));
        // t ≥ T: α = α^T, α̇ = 0.
        for t in [20.0, 25.0, 40.0] {
            assert_eq!(S1_Q.value(t), 0.01);
            assert_eq!(S1_Q.derivative(t), 0.0);
        }
    }

    #[test]
    fn prescribed_time_derivative_agrees_with_a_central_difference() {
        for &t in &[0.5, 3.0, 10.0, 17.0, 19.9] {
            let h = 1e-6;
            let numeric = (S1_Q.value(t + h) - S1_Q.value(t - h)) / (2.0 * h);
            assert!(close(S1_Q.derivative(t), numeric, 1e-7), "t = {t}");
        }
    }

    #[test]
    fn exponential_alpha_matches_hand_computed_values() {
        let f = PerformanceFunction {
            profile: DecayProfile::Exponential { decay_rate_per_s: 0.5 },
            initial: 1.72,
            steady: 0.1,
        };
        // t = 2: e^(−1) = 0.36787944117144233; α = 1.62·e^(−1) + 0.1; α̇ = −0.5·1.62·e^(−1).
        let e = (-1.0f64).exp();
        assert!(close(f.value(2.0), 1.62 * e + 0.1, 1e-15));
        assert!(close(f.derivative(2.0), -0.81 * e, 1e-15));
        assert!(close(f.value(0.0), 1.72, 1e-15));
        assert!(close(f.max_decay_rate(), 0.5 * 1.62 / 1.72, 1e-15));
    }

    #[test]
    fn the_s1_joint_funnel_has_max_decay_rate_near_0_402() {
        let max = S1_Q.max_decay_rate();
        assert!((max - 0.4018).abs() < 5e-4, "max H_q = {max}");
        // The closed form really is the maximum of a dense sample of H(t).
        let sampled = (0..200_000).map(|i| S1_Q.decay_rate(i as f64 * 1e-4)).fold(0.0, f64::max);
        assert!(close(max, sampled, 1e-6), "closed form {max}, sampled {sampled}");
    }

    #[test]
    fn a_funnel_whose_maximum_h_is_at_t0_uses_the_t0_branch() {
        // Large steady/initial ratio: s* ≥ 1, so max H = (p/T)Δ/α⁰.
        let f = PerformanceFunction {
            profile: DecayProfile::PrescribedTime { settling_time_s: 10.0, gamma: 0.5 },
            initial: 1.0,
            steady: 0.9,
        };
        assert!(close(f.max_decay_rate(), (2.0 / 10.0) * 0.1 / 1.0, 1e-14));
        assert!(close(f.max_decay_rate(), f.decay_rate(0.0), 1e-14));
    }
}
