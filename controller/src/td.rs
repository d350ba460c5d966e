//! Hyperbolic-sine tracking differentiator, eq. (15): reconstructs joint velocity from sampled
//! joint angles.
//!
//! Per joint, with input q(t), position estimate y and velocity estimate ω (rad, rad/s):
//!
//! ```text
//! ẏ = ω
//! ω̇ = −p0² (p1 sinh(s1 (y − q)) + p2 sinh(s2 ω / p0))
//! ```
//!
//! Linearised, this is y = H(s) q with H(s) = a/(s² + b s + a), a = p0² p1 s1, b = p0 p2 s2. With
//! the paper's gains (p = 18, s = 9) the poles are near −18 and −2900 1/s, and the sinh terms make
//! the system far stiffer still for large errors (the effective damping grows like cosh). Explicit
//! integrators at a 1 ms period are unstable (h·λ ≈ −2.9 already in the linear regime), so each
//! sub-step is an implicit (backward) Euler step — L-stable, so the fast pole is damped rather than
//! rung — solved exactly by a safeguarded Newton iteration on one scalar, ω:
//!
//! ```text
//! g(ω₁) = ω₁ − ω₀ + h p0² (p1 sinh(s1 (y₀ + h ω₁ − q₁)) + p2 sinh(s2 ω₁ / p0)) = 0,  y₁ = y₀ + h ω₁
//! ```
//!
//! g is strictly increasing with g′ ≥ 1, so the root is unique and lies within |g(ω₀)| of ω₀:
//! that bracket makes a Newton iteration with bisection fallback always converge. The sinh
//! arguments are saturated at ±[`SINH_ARGUMENT_LIMIT`] so that nothing overflows for any finite
//! input (g stays increasing with g′ ≥ 1), and the saturation is reported.

mod fast_path;

use fast_path::sinh_cosh_polynomial;
use ipc_types::JOINT_COUNT;

/// Largest |argument| passed to sinh/cosh (sinh(40) ≈ 1.2e17). Reached only for angle errors
/// above 40/s1 rad or velocity estimates above 40·p0/s2 rad/s (4.4 rad, 80 rad/s with the paper's
/// gains), far outside any physical motion of the arm.
pub const SINH_ARGUMENT_LIMIT: f64 = 40.0;

/// Newton iterations allowed per sub-step; the usual count is 2–4.
const MAX_ITERATIONS: u32 = 100;

/// Gains of one joint's tracking differentiator (all > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdGains {
    /// p0, 1/s: overall bandwidth.
    pub p0: f64,
    /// p1, dimensionless: position-error gain.
    pub p1: f64,
    /// p2, dimensionless: velocity damping gain.
    pub p2: f64,
    /// s1, 1/rad: position-error sinh scale.
    pub s1: f64,
    /// s2, dimensionless: velocity sinh scale.
    pub s2: f64,
}

impl TdGains {
    /// The paper's gains: p0 = p1 = p2 = 18, s1 = s2 = 9.
    pub const PAPER: Self = Self { p0: 18.0, p1: 18.0, p2: 18.0, s1: 9.0, s2: 9.0 };

    /// a = p0² p1 s1 of the linearised transfer function H(s) = a/(s² + b s + a), 1/s².
    pub fn linear_stiffness(&self) -> f64 {
        self.p0 * self.p0 * self.p1 * self.s1
    }

    /// b = p0 p2 s2 of the linearised transfer function, 1/s.
    pub fn linear_damping(&self) -> f64 {
        self.p0 * self.p2 * self.s2
    }
}

/// sinh(x) and cosh(x) with x saturated at ±[`SINH_ARGUMENT_LIMIT`]; the returned slope is 0 where
/// saturated (the derivative of the saturated function).
///
/// For |x| ≤ 0.5, the usual case near steady state, a Taylor polynomial (truncation below 1e-16
/// relative) replaces `exp` and its reciprocal: cheaper, and free of the cancellation in
/// (eˣ − e⁻ˣ)/2 near zero.
#[inline]
fn guarded_sinh_cosh(x: f64) -> (f64, f64, bool) {
    let saturated = x.abs() > SINH_ARGUMENT_LIMIT;
    let xc = x.clamp(-SINH_ARGUMENT_LIMIT, SINH_ARGUMENT_LIMIT);
    let (sinh, cosh) = if xc.abs() <= 0.5 {
        sinh_cosh_polynomial(xc)
    } else {
        let e = xc.exp();
        let inv = 1.0 / e;
        (0.5 * (e - inv), 0.5 * (e + inv))
    };
    (sinh, if saturated { 0.0 } else { cosh }, saturated)
}

/// State of one joint's differentiator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TdState {
    /// y: estimate of the joint angle, rad.
    pub position: f64,
    /// ω: estimate of the joint velocity, rad/s.
    pub velocity: f64,
}

/// One backward-Euler step of eq. (15) over `h` seconds towards input `q_end` (the input at the
/// end of the step). Returns the new state and whether a sinh argument saturated.
///
/// Real-time safe: no allocation; bounded iterations; finite for finite inputs.
pub fn backward_euler_step(g: &TdGains, state: TdState, q_end: f64, h: f64) -> (TdState, bool) {
    let (y0, w0) = (state.position, state.velocity);
    let k = h * g.p0 * g.p0;
    let mut saturated = false;
    // Residual g(ω) and its slope g′(ω) ≥ 1.
    let mut residual = |w: f64| {
        let (sa, ca, s1) = guarded_sinh_cosh(g.s1 * (y0 + h * w - q_end));
        let (sb, cb, s2) = guarded_sinh_cosh(g.s2 * w / g.p0);
        saturated |= s1 | s2;
        let value = w - w0 + k * (g.p1 * sa + g.p2 * sb);
        let slope = 1.0 + k * (g.p1 * g.s1 * h * ca + g.p2 * g.s2 / g.p0 * cb);
        (value, slope)
    };

    let (g0, slope0) = residual(w0);
    // Bracket from g′ ≥ 1: the root is within |g(ω₀)| of ω₀, on the side opposite g's sign.
    let (mut lo, mut hi) = if g0 > 0.0 { (w0 - g0, w0) } else { (w0, w0 - g0) };
    let (mut w, mut value, mut slope) = (w0, g0, slope0);
    // Size of the previous Newton step; 0 when there was none, which disables the estimate.
    let mut previous_step = 0.0;
    for _ in 0..MAX_ITERATIONS {
        if value == 0.0 {
            break;
        }
        if value > 0.0 {
            hi = w;
        } else {
            lo = w;
        }
        let newton = w - value / slope;
        // Take the Newton step when it stays strictly inside the bracket, else bisect.
        let (next, is_newton) = if newton > lo && newton < hi { (newton, true) } else { (0.5 * (lo + hi), false) };
        let step = (next - w).abs();
        let tolerance = 1e-13 * (1.0 + next.abs());
        // Quadratic convergence: the following Newton step would be about step²/previous_step,
        // so once that is below tolerance the next evaluation can be skipped.
        let converged =
            step <= tolerance || hi - lo <= tolerance || (is_newton && step * step <= tolerance * previous_step);
        w = next;
        if converged {
            break;
        }
        // The quadratic estimate only holds between two Newton steps.
        previous_step = if is_newton { step } else { 0.0 };
        (value, slope) = residual(w);
    }
    (TdState { position: y0 + h * w, velocity: w }, saturated)
}

/// The constants of one joint's backward-Euler residual for a step of `h` seconds, computed once
/// per step so the Newton iterations only multiply.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StepCoefficients {
    h: f64,
    /// h p0² p1.
    k1: f64,
    /// h p0² p2.
    k2: f64,
    s1: f64,
    /// s2/p0.
    s2_over_p0: f64,
    /// ∂/∂ω of the position term's sinh argument times k1: h p0² p1 s1 h.
    slope1: f64,
    /// h p0² p2 s2/p0.
    slope2: f64,
}

impl StepCoefficients {
    fn new(g: &TdGains, h: f64) -> Self {
        let k = h * g.p0 * g.p0;
        let s2_over_p0 = g.s2 / g.p0;
        Self {
            h,
            k1: k * g.p1,
            k2: k * g.p2,
            s1: g.s1,
            s2_over_p0,
            slope1: k * g.p1 * g.s1 * h,
            slope2: k * g.p2 * s2_over_p0,
        }
    }
}

/// [`backward_euler_step`] for `N` joints at once, with a fast path for the common case.
///
/// Fast path: two Newton evaluations from ω₀ with the polynomial sinh (both arguments small),
/// accepted when the second step is below tolerance or, by quadratic convergence, the third
/// would be; the joints' independent chains interleave. Any joint the fast path cannot vouch
/// for is solved again by the general safeguarded iteration. Both paths solve the same equation
/// to the same tolerance, and which one runs is a function of the inputs alone, so runs remain
/// reproducible bit for bit.
#[inline]
pub fn backward_euler_step_all<const N: usize>(
    gains: &[TdGains; N],
    states: &mut [TdState; N],
    q_end: &[f64; N],
    h: f64,
) -> bool {
    let mut coefficients = [StepCoefficients::new(&gains[0], h); N];
    for j in 1..N {
        coefficients[j] = StepCoefficients::new(&gains[j], h);
    }
    let found = fast_path::fast_steps(&coefficients, states, q_end);
    let mut saturated = false;
    for j in 0..N {
        if found[j].accepted {
            states[j] = found[j].next;
        } else {
            let (next, sat) = backward_euler_step(&gains[j], states[j], q_end[j], h);
            states[j] = next;
            saturated |= sat;
        }
    }
    saturated
}

/// `N` joints' differentiators (default 6) integrated together at the controller's sample period.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingDifferentiator<const N: usize = JOINT_COUNT> {
    gains: [TdGains; N],
    substeps: u32,
    states: [TdState; N],
    last_input: [f64; N],
}

impl<const N: usize> TrackingDifferentiator<N> {
    /// A differentiator with per-joint gains, taking `substeps` (≥ 1) backward-Euler steps per
    /// sample interval. Starts at rest at q = 0; call [`reset`](Self::reset) with the first sample.
    pub fn new(gains: [TdGains; N], substeps: u32) -> Self {
        Self { gains, substeps: substeps.max(1), states: [TdState::default(); N], last_input: [0.0; N] }
    }

    /// Starts the estimate at y = q0, ω = 0 (the paper's q̇(0) = 0).
    pub fn reset(&mut self, q0: &[f64; N]) {
        for (state, &q) in self.states.iter_mut().zip(q0) {
            *state = TdState { position: q, velocity: 0.0 };
        }
        self.last_input = *q0;
    }

    /// Advances every joint by `dt` seconds to the new sample `q`, interpolating the input
    /// linearly from the previous sample across the sub-steps (first-order hold: the sampled
    /// signal is assumed to move steadily between samples). Returns whether any sinh saturated.
    ///
    /// Real-time safe: no allocation, no lock, bounded work.
    pub fn advance(&mut self, dt: f64, q: &[f64; N]) -> bool {
        let n = self.substeps;
        let h = dt / f64::from(n);
        let mut saturated = false;
        for step in 1..=n {
            let fraction = f64::from(step) / f64::from(n);
            let q_end: [f64; N] = std::array::from_fn(|j| self.last_input[j] + (q[j] - self.last_input[j]) * fraction);
            saturated |= backward_euler_step_all(&self.gains, &mut self.states, &q_end, h);
        }
        self.last_input = *q;
        saturated
    }

    /// Current estimates y (rad) and ω (rad/s) of every joint.
    pub fn states(&self) -> &[TdState; N] {
        &self.states
    }

    /// Current velocity estimates ω, rad/s.
    pub fn velocities(&self) -> [f64; N] {
        self.states.map(|s| s.velocity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guarded_sinh_matches_std_and_saturates_beyond_the_limit() {
        for x in [-30.0, -2.0, -1e-6, 0.0, 3e-6, 0.5, 12.0, 39.0] {
            let (s, c, sat) = guarded_sinh_cosh(x);
            assert!((s - f64::sinh(x)).abs() <= 1e-15 * (1.0 + f64::sinh(x).abs()), "x = {x}");
            assert!((c - f64::cosh(x)).abs() <= 1e-15 * f64::cosh(x), "x = {x}");
            assert!(!sat);
        }
        let (s, c, sat) = guarded_sinh_cosh(1e6);
        assert!((s / f64::sinh(SINH_ARGUMENT_LIMIT) - 1.0).abs() < 1e-15);
        assert_eq!((c, sat), (0.0, true));
    }

    #[test]
    fn one_step_solves_the_implicit_equation_to_machine_precision() {
        let g = TdGains::PAPER;
        let state = TdState { position: 0.1, velocity: -2.0 };
        let h = 1e-3;
        let (next, _) = backward_euler_step(&g, state, 1.0, h);
        let residual = next.velocity - state.velocity
            + h * g.p0
                * g.p0
                * (g.p1 * (g.s1 * (next.position - 1.0)).sinh() + g.p2 * (g.s2 * next.velocity / g.p0).sinh());
        assert!(residual.abs() < 1e-9 * (1.0 + next.velocity.abs()), "residual {residual}");
        assert_eq!(next.position, state.position + h * next.velocity);
    }

    #[test]
    fn the_six_joint_fast_path_agrees_with_the_general_solver() {
        // Deterministic pseudo-random small states (xorshift), where the fast path applies.
        let mut next = crate::xorshift::centred(0x9E37_79B9_7F4A_7C15);
        let gains = [TdGains::PAPER; JOINT_COUNT];
        for _ in 0..1000 {
            let mut states: [TdState; JOINT_COUNT] =
                std::array::from_fn(|_| TdState { position: next(), velocity: next() * 0.5 });
            let q: [f64; JOINT_COUNT] = std::array::from_fn(|j| states[j].position + next() * 0.05);
            let expected: [TdState; JOINT_COUNT] =
                std::array::from_fn(|j| backward_euler_step(&gains[j], states[j], q[j], 1e-3).0);
            backward_euler_step_all(&gains, &mut states, &q, 1e-3);
            for j in 0..JOINT_COUNT {
                assert!(
                    (states[j].velocity - expected[j].velocity).abs() < 1e-11,
                    "{:?} vs {:?}",
                    states[j],
                    expected[j]
                );
            }
        }
    }

    #[test]
    fn a_huge_input_jump_saturates_but_stays_finite() {
        let (next, saturated) = backward_euler_step(&TdGains::PAPER, TdState::default(), 1e9, 1e-3);
        assert!(saturated);
        assert!(next.position.is_finite() && next.velocity.is_finite());
        assert!(next.velocity > 0.0);
    }
}
