//! The differentiator's fast path: two Newton evaluations per joint with the polynomial sinh,
//! written once over a [`Lane`] type so that the same operations, in the same order, run on one
//! joint at a time (`f64`) or on two joints per SSE2 register (x86-64's baseline); both give
//! the same bits (see [`crate::lanes`]). The six joints go in three registers.

use super::StepCoefficients;
#[cfg(target_arch = "x86_64")]
use crate::lanes::F64x2;
use crate::lanes::Lane;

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

/// What the fast path found for one joint: the two Newton iterates and the four sinh arguments
/// it evaluated, from which the caller decides whether to accept ω₂.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct TwoSteps {
    /// ω₁ = ω₀ − g(ω₀)/g′(ω₀).
    pub w1: f64,
    /// ω₂ = ω₁ − g(ω₁)/g′(ω₁).
    pub w2: f64,
    /// The sinh arguments at ω₀ and ω₁; the polynomial holds only where all are within ±0.5.
    pub arguments: [f64; 4],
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

/// Two Newton steps for `M` independent lanes, stage by stage so their chains interleave.
/// (Plain loops: `std::array::from_fn` left its closure out of line, one call per lane.)
#[inline(always)]
fn two_steps<L: Lane, const M: usize>(
    c: &[Coefficients<L>; M],
    y0: &[L; M],
    w0: &[L; M],
    q_end: &[L; M],
) -> ([L; M], [L; M], [[L; 4]; M]) {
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
    let mut w2 = [zero; M];
    let mut arguments = [[zero; 4]; M];
    for i in 0..M {
        w2[i] = w1[i] - second[i].0 / second[i].1;
        arguments[i] = [first[i].2, first[i].3, second[i].2, second[i].3];
    }
    (w1, w2, arguments)
}

/// The fast path's two Newton steps for each of `N` joints from (y₀, ω₀) towards `q_end`.
#[inline(always)]
pub(super) fn two_newton_steps<const N: usize>(
    c: &[StepCoefficients; N],
    y0: &[f64; N],
    w0: &[f64; N],
    q_end: &[f64; N],
) -> [TwoSteps; N] {
    let mut out = [TwoSteps::default(); N];
    let done = paired(c, y0, w0, q_end, &mut out);
    for j in done..N {
        let lane = |f: fn(&StepCoefficients) -> f64| f(&c[j]);
        let cj = [Coefficients {
            h: lane(|c| c.h),
            k1: lane(|c| c.k1),
            k2: lane(|c| c.k2),
            s1: lane(|c| c.s1),
            s2_over_p0: lane(|c| c.s2_over_p0),
            slope1: lane(|c| c.slope1),
            slope2: lane(|c| c.slope2),
        }];
        let (w1, w2, arguments) = two_steps(&cj, &[y0[j]], &[w0[j]], &[q_end[j]]);
        out[j] = TwoSteps { w1: w1[0], w2: w2[0], arguments: arguments[0] };
    }
    out
}

/// The joints in pairs, two per SSE2 register, three registers side by side (six joints) and
/// then one; returns how many joints it solved (an even number; the rest go one by one).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn paired<const N: usize>(
    c: &[StepCoefficients; N],
    y0: &[f64; N],
    w0: &[f64; N],
    q_end: &[f64; N],
    out: &mut [TwoSteps; N],
) -> usize {
    let mut j = 0;
    while j + 6 <= N {
        pairs_from::<3, N>(j, c, y0, w0, q_end, out);
        j += 6;
    }
    while j + 2 <= N {
        pairs_from::<1, N>(j, c, y0, w0, q_end, out);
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
    y0: &[f64; N],
    w0: &[f64; N],
    q_end: &[f64; N],
    out: &mut [TwoSteps; N],
) {
    let pair = |i: usize, f: fn(&StepCoefficients) -> f64| F64x2::new(f(&c[j + 2 * i]), f(&c[j + 2 * i + 1]));
    let zero = F64x2::splat(0.0);
    let mut coefficients =
        [Coefficients { h: zero, k1: zero, k2: zero, s1: zero, s2_over_p0: zero, slope1: zero, slope2: zero }; P];
    for (i, slot) in coefficients.iter_mut().enumerate() {
        *slot = Coefficients {
            h: pair(i, |c| c.h),
            k1: pair(i, |c| c.k1),
            k2: pair(i, |c| c.k2),
            s1: pair(i, |c| c.s1),
            s2_over_p0: pair(i, |c| c.s2_over_p0),
            slope1: pair(i, |c| c.slope1),
            slope2: pair(i, |c| c.slope2),
        };
    }
    let load = |v: &[f64; N]| -> [F64x2; P] {
        let mut out = [zero; P];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = F64x2::new(v[j + 2 * i], v[j + 2 * i + 1]);
        }
        out
    };
    let (w1, w2, arguments) = two_steps(&coefficients, &load(y0), &load(w0), &load(q_end));
    for i in 0..P {
        for lane in 0..2 {
            out[j + 2 * i + lane] =
                TwoSteps { w1: w1[i].get(lane), w2: w2[i].get(lane), arguments: arguments[i].map(|a| a.get(lane)) };
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn paired<const N: usize>(
    _: &[StepCoefficients; N],
    _: &[f64; N],
    _: &[f64; N],
    _: &[f64; N],
    _: &mut [TwoSteps; N],
) -> usize {
    0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::td::TdGains;

    /// Deterministic xorshift stream of values in [−0.5, 0.5).
    fn centred(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    fn bits(t: &TwoSteps) -> [u64; 6] {
        [t.w1, t.w2, t.arguments[0], t.arguments[1], t.arguments[2], t.arguments[3]].map(f64::to_bits)
    }

    /// `N` joints at once against each joint alone (one joint: the scalar path everywhere).
    fn check<const N: usize>(next: &mut impl FnMut() -> f64, scale: f64) {
        let gains: [TdGains; N] = std::array::from_fn(|_| TdGains {
            p0: 18.0 + 10.0 * next(),
            p1: 18.0 + 10.0 * next(),
            p2: 18.0 + 10.0 * next(),
            s1: 9.0 + 5.0 * next(),
            s2: 9.0 + 5.0 * next(),
        });
        let h = 1e-3 * (1.0 + next());
        let c: [StepCoefficients; N] = std::array::from_fn(|j| StepCoefficients::new(&gains[j], h));
        let y0: [f64; N] = std::array::from_fn(|_| next());
        let w0: [f64; N] = std::array::from_fn(|_| next() * scale);
        let q: [f64; N] = std::array::from_fn(|j| y0[j] + next() * 0.1 * scale);
        let together = two_newton_steps(&c, &y0, &w0, &q);
        for j in 0..N {
            let alone = two_newton_steps(&[c[j]], &[y0[j]], &[w0[j]], &[q[j]])[0];
            assert_eq!(bits(&together[j]), bits(&alone), "joint {j} of {N}: {:?} vs {alone:?}", together[j]);
        }
    }

    #[test]
    fn joints_taken_in_pairs_give_the_bits_of_one_joint_at_a_time() {
        // Six joints (three pairs), seven (three pairs and one), two (one pair), with states
        // where the polynomial holds and where it does not (the caller then falls back).
        let mut next = centred(0x2545_F491_4F6C_DD1D);
        for round in 0..20_000 {
            let scale = [0.01, 1.0, 30.0][round % 3];
            check::<6>(&mut next, scale);
            check::<7>(&mut next, scale);
            check::<2>(&mut next, scale);
        }
    }
}
