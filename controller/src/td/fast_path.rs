//! The differentiator's fast path: two Newton evaluations per joint with the polynomial sinh,
//! written once over a [`Lane`] type so that the same operations, in the same order, run on one
//! joint at a time (`f64`) or on two joints per SSE2 register (x86-64's baseline); both give
//! the same bits (see [`crate::lanes`]). The six joints go in three registers.

use super::{StepCoefficients, TdState};
#[cfg(target_arch = "x86_64")]
use crate::lanes::F64x2;
use crate::lanes::{Lane, LaneMask};

/// sinh(x), cosh(x) by their Taylor series to x¹⁴, accurate to 1e-16 relative for |x| ≤ 0.5.
#[inline(always)]
pub(super) fn sinh_cosh_polynomial<L: Lane>(x: L) -> (L, L) {
    // sinh = x Σ x^(2n)/(2n+1)!, cosh = Σ x^(2n)/(2n)!, n ≤ 7, Horner in x² (constant
    // coefficients: no division).
    const S: [f64; 7] = [
        1.0 / 6.0,
        1.0 / 120.0,
        1.0 / 5040.0,
        1.0 / 362880.0,
        1.0 / 39916800.0,
        1.0 / 6227020800.0,
        1.0 / 1307674368000.0,
    ];
    const C: [f64; 7] =
        [1.0 / 2.0, 1.0 / 24.0, 1.0 / 720.0, 1.0 / 40320.0, 1.0 / 3628800.0, 1.0 / 479001600.0, 1.0 / 87178291200.0];
    let k = L::splat;
    let x2 = x * x;
    let s = k(1.0)
        + x2 * (k(S[0])
            + x2 * (k(S[1]) + x2 * (k(S[2]) + x2 * (k(S[3]) + x2 * (k(S[4]) + x2 * (k(S[5]) + x2 * k(S[6])))))));
    let c = k(1.0)
        + x2 * (k(C[0])
            + x2 * (k(C[1]) + x2 * (k(C[2]) + x2 * (k(C[3]) + x2 * (k(C[4]) + x2 * (k(C[5]) + x2 * k(C[6])))))));
    (x * s, c)
}

/// One joint's (or one register's joints') step constants, as lanes.
#[derive(Clone, Copy)]
struct Coefficients<L> {
    h: L,
    k1: L,
    k2: L,
    s1: L,
    s2_over_p0: L,
    slope1: L,
    slope2: L,
}

/// What the fast path found for one joint: the state after the step, and whether the fast path
/// vouches for it (both sinh arguments within the polynomial's ±0.5 at both evaluations, and
/// the second Newton step below tolerance, or the third, by quadratic convergence, would be).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct FastStep {
    /// (y₀ + h ω₂, ω₂).
    pub next: TdState,
    /// Whether `next` may be used; otherwise the general solver redoes the joint.
    pub accepted: bool,
}

/// g(ω), g′(ω) and the two sinh arguments, with the polynomial sinh/cosh.
#[inline(never)]
fn residual<L: Lane>(c: &Coefficients<L>, y0: L, w0: L, q_end: L, w: L) -> (L, L, L, L) {
    let xa = c.s1 * (y0 + c.h * w - q_end);
    let xb = c.s2_over_p0 * w;
    let (sa, ca) = sinh_cosh_polynomial(xa);
    let (sb, cb) = sinh_cosh_polynomial(xb);
    let value = w - w0 + c.k1 * sa + c.k2 * sb;
    let slope = L::splat(1.0) + c.slope1 * ca + c.slope2 * cb;
    (value, slope, xa, xb)
}

/// Two Newton steps for `M` independent lanes, stage by stage so their chains interleave, and
/// the test of their result: (y₁, ω₂, accepted) per lane.
#[inline(always)]
fn two_steps<L: Lane, const M: usize>(
    c: &[Coefficients<L>; M],
    y0: &[L; M],
    w0: &[L; M],
    q_end: &[L; M],
) -> [(L, L, L::Mask); M] {
    let zero = L::splat(0.0);
    let mut first = [(zero, zero, zero, zero); M];
    for i in 0..M {
        first[i] = residual(&c[i], y0[i], w0[i], q_end[i], w0[i]);
    }
    let mut w1 = [zero; M];
    for i in 0..M {
        w1[i] = w0[i] - first[i].0 / first[i].1;
    }
    let mut second = [(zero, zero, zero, zero); M];
    for i in 0..M {
        second[i] = residual(&c[i], y0[i], w0[i], q_end[i], w1[i]);
    }
    let half = L::splat(0.5);
    let mut out = [(zero, zero, zero.le(zero)); M];
    for i in 0..M {
        let w2 = w1[i] - second[i].0 / second[i].1;
        let step1 = (w1[i] - w0[i]).abs();
        let step2 = (w2 - w1[i]).abs();
        let tolerance = L::splat(1e-13) * (L::splat(1.0) + w2.abs());
        let (xa0, xb0, xa1, xb1) = (first[i].2, first[i].3, second[i].2, second[i].3);
        let in_range = xa0.abs().le(half).and(xb0.abs().le(half)).and(xa1.abs().le(half)).and(xb1.abs().le(half));
        let converged = step2.le(tolerance).or((step2 * step2).le(tolerance * step1));
        out[i] = (y0[i] + c[i].h * w2, w2, in_range.and(converged));
    }
    out
}

/// The fast path for each of `N` joints from `states` towards `q_end`.
#[inline(always)]
pub(super) fn fast_steps<const N: usize>(
    c: &[StepCoefficients; N],
    states: &[TdState; N],
    q_end: &[f64; N],
) -> [FastStep; N] {
    let mut out = [FastStep::default(); N];
    let done = paired(c, states, q_end, &mut out);
    for j in done..N {
        let (y0, w0) = (states[j].position, states[j].velocity);
        let [(position, velocity, accepted)] = two_steps(&[c[j].lanes(|v| v)], &[y0], &[w0], &[q_end[j]]);
        out[j] = FastStep { next: TdState { position, velocity }, accepted };
    }
    out
}

impl StepCoefficients {
    /// The constants as lanes, each built by `lane` from the field's value(s).
    #[inline(always)]
    fn lanes<L>(&self, lane: impl Fn(f64) -> L) -> Coefficients<L> {
        Coefficients {
            h: lane(self.h),
            k1: lane(self.k1),
            k2: lane(self.k2),
            s1: lane(self.s1),
            s2_over_p0: lane(self.s2_over_p0),
            slope1: lane(self.slope1),
            slope2: lane(self.slope2),
        }
    }
}

/// The joints in pairs, two per SSE2 register, three registers side by side (six joints) and
/// then one; returns how many joints it solved (an even number; the rest go one by one).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn paired<const N: usize>(
    c: &[StepCoefficients; N],
    states: &[TdState; N],
    q_end: &[f64; N],
    out: &mut [FastStep; N],
) -> usize {
    let mut j = 0;
    while j + 6 <= N {
        pairs_from::<3, N>(j, c, states, q_end, out);
        j += 6;
    }
    while j + 2 <= N {
        pairs_from::<1, N>(j, c, states, q_end, out);
        j += 2;
    }
    j
}

/// Joints `j .. j + 2P` in `P` registers.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn pairs_from<const P: usize, const N: usize>(
    j: usize,
    c: &[StepCoefficients; N],
    states: &[TdState; N],
    q_end: &[f64; N],
    out: &mut [FastStep; N],
) {
    let zero = F64x2::splat(0.0);
    let mut coefficients = [c[0].lanes(|_| zero); P];
    let (mut y0, mut w0, mut q) = ([zero; P], [zero; P], [zero; P]);
    for i in 0..P {
        let (a, b) = (j + 2 * i, j + 2 * i + 1);
        let (ca, cb) = (c[a].lanes(|v| v), c[b].lanes(|v| v));
        coefficients[i] = Coefficients {
            h: F64x2::new(ca.h, cb.h),
            k1: F64x2::new(ca.k1, cb.k1),
            k2: F64x2::new(ca.k2, cb.k2),
            s1: F64x2::new(ca.s1, cb.s1),
            s2_over_p0: F64x2::new(ca.s2_over_p0, cb.s2_over_p0),
            slope1: F64x2::new(ca.slope1, cb.slope1),
            slope2: F64x2::new(ca.slope2, cb.slope2),
        };
        y0[i] = F64x2::new(states[a].position, states[b].position);
        w0[i] = F64x2::new(states[a].velocity, states[b].velocity);
        q[i] = F64x2::new(q_end[a], q_end[b]);
    }
    let found = two_steps(&coefficients, &y0, &w0, &q);
    for (i, (position, velocity, accepted)) in found.into_iter().enumerate() {
        for lane in 0..2 {
            out[j + 2 * i + lane] = FastStep {
                next: TdState { position: position.get(lane), velocity: velocity.get(lane) },
                accepted: accepted.get(lane),
            };
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn paired<const N: usize>(_: &[StepCoefficients; N], _: &[TdState; N], _: &[f64; N], _: &mut [FastStep; N]) -> usize {
    0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::td::TdGains;
    use crate::xorshift::centred;

    fn bits(f: &FastStep) -> (u64, u64, bool) {
        (f.next.position.to_bits(), f.next.velocity.to_bits(), f.accepted)
    }

    /// `N` joints at once against each joint alone (one joint: the scalar path everywhere).
    /// Returns how many joints the fast path accepted.
    fn check<const N: usize>(next: &mut impl FnMut() -> f64, scale: f64) -> usize {
        let gains: [TdGains; N] = std::array::from_fn(|_| TdGains {
            p0: 18.0 + 10.0 * next(),
            p1: 18.0 + 10.0 * next(),
            p2: 18.0 + 10.0 * next(),
            s1: 9.0 + 5.0 * next(),
            s2: 9.0 + 5.0 * next(),
        });
        let h = 1e-3 * (1.0 + next());
        let c: [StepCoefficients; N] = std::array::from_fn(|j| StepCoefficients::new(&gains[j], h));
        let states: [TdState; N] = std::array::from_fn(|_| TdState { position: next(), velocity: next() * scale });
        let q: [f64; N] = std::array::from_fn(|j| states[j].position + next() * 0.1 * scale);
        let together = fast_steps(&c, &states, &q);
        for j in 0..N {
            let alone = fast_steps(&[c[j]], &[states[j]], &[q[j]])[0];
            assert_eq!(bits(&together[j]), bits(&alone), "joint {j} of {N}: {:?} vs {alone:?}", together[j]);
        }
        together.iter().filter(|f| f.accepted).count()
    }

    #[test]
    fn joints_taken_in_pairs_give_the_bits_of_one_joint_at_a_time() {
        // Six joints (three pairs), seven (three pairs and one), two (one pair), with states
        // where the fast path holds and where it does not (the caller then falls back).
        let mut next = centred(0x2545_F491_4F6C_DD1D);
        let (mut accepted, mut total) = (0, 0);
        for round in 0..20_000 {
            let scale = [1e-4, 0.01, 1.0, 30.0][round % 4];
            accepted += check::<6>(&mut next, scale) + check::<7>(&mut next, scale) + check::<2>(&mut next, scale);
            total += 15;
        }
        // Both outcomes occur, so both are compared.
        assert!(accepted > total / 10 && accepted < total * 9 / 10, "{accepted} of {total} accepted");
    }
}
