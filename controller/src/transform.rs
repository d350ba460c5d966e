//! Error transformation, eqs. (7)–(13): maps a funnel-bounded error to an unbounded state.
//!
//! With θ = e/α (eq. 7) and the overshoot index δ ∈ (0, 1), the branch is fixed once by the sign
//! of the first error e(0):
//!
//! ```text
//! e(0) ≥ 0:  Ω = (−δ, 1),  μ(θ) = ln((δ + θ) / (δ(1 − θ))),  ∂μ/∂θ = (1 + δ)/((δ + θ)(1 − θ))
//! e(0) < 0:  Ω = (−1, δ),  μ(θ) = ln(δ(1 + θ) / (δ − θ)),    ∂μ/∂θ = (1 + δ)/((δ − θ)(1 + θ))
//! ```
//!
//! μ is smooth, strictly increasing and maps Ω onto ℝ, with μ(0) = 0 and ∂μ/∂θ ≥ 4/(1+δ)
//! (eq. 11). The control law uses η = μ(θ), R = (∂μ/∂θ)/α and H = −α̇/α (eq. 13).
//!
//! In discrete time θ can leave Ω between two samples, where μ is undefined. [`ErrorTransform::
//! apply`] then holds θ just inside Ω (a fraction [`CLAMP_MARGIN`] of Ω's width from the edge) and
//! reports the clamp, so the law's output stays finite and the event is counted.

/// How far inside Ω a θ that left it is held, as a fraction of Ω's width (1 + δ).
///
/// Any value gives a finite torque; at 1e-3 the barrier terms are already in the thousands, so the
/// torque limit, not this margin, sets what the actuator sees.
pub const CLAMP_MARGIN: f64 = 1e-3;

/// Which side of the funnel is the wide one, fixed by the sign of the first error (eq. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// e(0) ≥ 0: −δα < e < α, Ω = (−δ, 1).
    NonNegative,
    /// e(0) < 0: −α < e < δα, Ω = (−1, δ).
    Negative,
}

impl Branch {
    /// The branch eq. (4) selects for a first error `e0` (zero counts as non-negative).
    pub fn for_initial_error(e0: f64) -> Self {
        if e0 >= 0.0 { Self::NonNegative } else { Self::Negative }
    }
}

/// μ, ∂μ/∂θ and Ω for one overshoot index and branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorTransform {
    /// Overshoot index δ ∈ (0, 1).
    pub delta: f64,
    /// Branch fixed by the sign of e(0).
    pub branch: Branch,
}

/// Result of transforming one error sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transformed {
    /// Normalised error θ actually used (inside Ω), dimensionless.
    pub theta: f64,
    /// η = μ(θ), dimensionless.
    pub eta: f64,
    /// ∂μ/∂θ at θ, dimensionless.
    pub dmu_dtheta: f64,
    /// Whether θ had left Ω and was held just inside.
    pub clamped: bool,
}

impl ErrorTransform {
    /// Ω = (lower, upper) as an open interval of θ.
    #[inline]
    pub fn omega(&self) -> (f64, f64) {
        match self.branch {
            Branch::NonNegative => (-self.delta, 1.0),
            Branch::Negative => (-1.0, self.delta),
        }
    }

    /// μ(θ), eq. (8). Only meaningful for θ ∈ Ω.
    #[inline]
    pub fn mu(&self, theta: f64) -> f64 {
        let d = self.delta;
        match self.branch {
            Branch::NonNegative => ((d + theta) / (d * (1.0 - theta))).ln(),
            Branch::Negative => ((d * (1.0 + theta)) / (d - theta)).ln(),
        }
    }

    /// ∂μ/∂θ, eq. (10). Only meaningful for θ ∈ Ω.
    #[inline]
    pub fn dmu_dtheta(&self, theta: f64) -> f64 {
        let d = self.delta;
        match self.branch {
            Branch::NonNegative => (1.0 + d) / ((d + theta) * (1.0 - theta)),
            Branch::Negative => (1.0 + d) / ((d - theta) * (1.0 + theta)),
        }
    }

    /// Normalises `error` by `alpha` (> 0), holds θ inside Ω, and evaluates μ and ∂μ/∂θ.
    ///
    /// Real-time safe: no allocation; finite for any finite `error` and `alpha` > 0.
    #[inline]
    pub fn apply(&self, error: f64, alpha: f64) -> Transformed {
        self.apply_scaled(error, 1.0 / alpha, 1.0 / self.delta)
    }

    /// [`apply`](Self::apply) with 1/α and 1/δ given, in two divisions instead of five: with
    /// (a, b) = (δ + θ, 1 − θ) on the e(0) ≥ 0 branch and (1 + θ, δ − θ) on the other,
    /// ∂μ/∂θ = (1 + δ)/(a b) and μ = ln(a²/(a b) · s) with s = 1/δ or δ respectively.
    #[inline]
    pub fn apply_scaled(&self, error: f64, inv_alpha: f64, inv_delta: f64) -> Transformed {
        self.apply_scaled_before_log(error, inv_alpha, inv_delta).finish()
    }

    /// [`apply_scaled`](Self::apply_scaled) up to the logarithm, which [`BeforeLog::finish`]
    /// takes: a caller with several joints computes this part for two joints at a time.
    #[inline]
    pub fn apply_scaled_before_log(&self, error: f64, inv_alpha: f64, inv_delta: f64) -> BeforeLog {
        let (lower, upper) = self.omega();
        let margin = CLAMP_MARGIN * (upper - lower);
        let raw = error * inv_alpha;
        let inside = raw > lower + margin && raw < upper - margin;
        // f64::clamp passes NaN through; a NaN θ (unknown error) is treated as no error at all.
        let theta = if raw.is_nan() { 0.0 } else { raw.clamp(lower + margin, upper - margin) };
        let d = self.delta;
        let (a, b, scale) = match self.branch {
            Branch::NonNegative => (d + theta, 1.0 - theta, inv_delta),
            Branch::Negative => (1.0 + theta, d - theta, d),
        };
        let inv_ab = 1.0 / (a * b);
        BeforeLog { theta, log_argument: a * a * inv_ab * scale, dmu_dtheta: (1.0 + d) * inv_ab, clamped: !inside }
    }
}

/// A [`Transformed`] whose η = ln(`log_argument`) is still to be taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeforeLog {
    /// Normalised error θ actually used (inside Ω), dimensionless.
    pub theta: f64,
    /// The positive number whose logarithm is η.
    pub log_argument: f64,
    /// ∂μ/∂θ at θ, dimensionless.
    pub dmu_dtheta: f64,
    /// Whether θ had left Ω and was held just inside.
    pub clamped: bool,
}

impl BeforeLog {
    /// The transformed sample, with η = ln(`log_argument`).
    #[inline]
    pub fn finish(self) -> Transformed {
        Transformed {
            theta: self.theta,
            eta: self.log_argument.ln(),
            dmu_dtheta: self.dmu_dtheta,
            clamped: self.clamped,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    const POS: ErrorTransform = ErrorTransform { delta: 0.9, branch: Branch::NonNegative };
    const NEG: ErrorTransform = ErrorTransform { delta: 0.9, branch: Branch::Negative };

    #[test]
    fn mu_and_its_slope_match_hand_computed_values_on_both_branches() {
        // θ = 0.5, e(0) ≥ 0: μ = ln(1.4/(0.9·0.5)) = ln(3.111…) = 1.1349799328389845,
        // ∂μ/∂θ = 1.9/(1.4·0.5) = 2.7142857142857144.
        assert!(close(POS.mu(0.5), (1.4f64 / 0.45).ln(), 1e-15));
        assert!(close(POS.mu(0.5), 1.1349799328389845, 1e-14));
        assert!(close(POS.dmu_dtheta(0.5), 2.7142857142857144, 1e-15));
        // θ = −0.5, e(0) < 0: μ = ln(0.9·0.5/1.4) = −1.1349799328389845 (odd mirror),
        // ∂μ/∂θ = 1.9/(1.4·0.5).
        assert!(close(NEG.mu(-0.5), -1.1349799328389845, 1e-14));
        assert!(close(NEG.dmu_dtheta(-0.5), 2.7142857142857144, 1e-15));
        // μ(0) = 0 on both; ∂μ/∂θ(0) = (1+δ)/δ.
        assert_eq!(POS.mu(0.0), 0.0);
        assert_eq!(NEG.mu(0.0), 0.0);
        assert!(close(POS.dmu_dtheta(0.0), 1.9 / 0.9, 1e-15));
    }

    #[test]
    fn the_slope_is_the_derivative_of_mu_and_at_least_4_over_1_plus_delta() {
        for tr in [POS, NEG] {
            let (lo, hi) = tr.omega();
            for i in 1..100 {
                let theta = lo + (hi - lo) * i as f64 / 100.0;
                let h = 1e-7;
                let numeric = (tr.mu(theta + h) - tr.mu(theta - h)) / (2.0 * h);
                assert!(close(tr.dmu_dtheta(theta), numeric, 1e-6), "{:?} θ = {theta}", tr.branch);
                assert!(tr.dmu_dtheta(theta) >= 4.0 / 1.9 - 1e-12);
            }
        }
    }

    #[test]
    fn branch_follows_the_sign_of_the_first_error_with_zero_non_negative() {
        assert_eq!(Branch::for_initial_error(0.0), Branch::NonNegative);
        assert_eq!(Branch::for_initial_error(1e-300), Branch::NonNegative);
        assert_eq!(Branch::for_initial_error(-1e-300), Branch::Negative);
        assert_eq!(POS.omega(), (-0.9, 1.0));
        assert_eq!(NEG.omega(), (-1.0, 0.9));
    }

    #[test]
    fn the_two_division_form_agrees_with_the_textbook_formulas() {
        for tr in [POS, NEG] {
            let (lo, hi) = tr.omega();
            for i in 1..1000 {
                let theta = lo + (hi - lo) * i as f64 / 1000.0;
                let t = tr.apply(theta * 0.37, 0.37);
                assert!(close(t.eta, tr.mu(t.theta), 1e-13), "{:?} θ = {theta}", tr.branch);
                assert!(close(t.dmu_dtheta, tr.dmu_dtheta(t.theta), 1e-13), "{:?} θ = {theta}", tr.branch);
            }
        }
    }

    #[test]
    fn apply_divides_by_alpha_and_reports_no_clamp_inside_omega() {
        let t = POS.apply(0.25, 0.5);
        assert_eq!(t.theta, 0.5);
        assert!(close(t.dmu_dtheta, 2.7142857142857144, 1e-14));
        assert!(!t.clamped);
        assert!(close(t.eta, 1.1349799328389845, 1e-14));
    }

    #[test]
    fn a_theta_outside_omega_is_held_just_inside_and_stays_finite() {
        for tr in [POS, NEG] {
            let (lo, hi) = tr.omega();
            for error in [10.0, -10.0, f64::MAX, -f64::MAX, f64::INFINITY, 1.0, -1.0] {
                let t = tr.apply(error, 1.0);
                assert!(t.clamped, "{:?} e = {error}", tr.branch);
                assert!(t.theta > lo && t.theta < hi);
                assert!(t.eta.is_finite() && t.dmu_dtheta.is_finite());
            }
            for error in [0.5, -0.5, 0.0] {
                assert!(!tr.apply(error, 1.0).clamped);
            }
        }
    }

    #[test]
    fn a_nan_error_is_clamped_not_propagated() {
        let t = POS.apply(f64::NAN, 1.0);
        assert!(t.clamped);
        assert_eq!(t.theta, 0.0);
        assert!(t.eta.abs() < 1e-15, "η = {}", t.eta);
    }
}
