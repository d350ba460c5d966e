//! Two joints per SSE2 register, for the law's per-joint arithmetic.
//!
//! Each IEEE-754 addition, subtraction, multiplication and division is exactly rounded, lane
//! by lane, and Rust never fuses or reorders floating-point operations, so code written once
//! over [`Lane`] gives the same bits on `f64` (one joint at a time) and on [`F64x2`] (two per
//! instruction). SSE2 is part of x86-64's baseline: no feature check, and the default build
//! stays portable. (A 256-bit AVX2 form was measured slower on this project's 2-vCPU VM: the
//! compiler's AVX2 code for the six joints shuffled and spilled more than it gained.)

use std::ops::{Add, Div, Mul, Sub};

/// The arithmetic shared by the scalar and the vector forms.
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// The result of a comparison, lane by lane.
    type Mask: LaneMask;
    /// Every lane set to `v`.
    fn splat(v: f64) -> Self;
    /// |x| (the sign bit cleared, as `f64::abs`).
    fn abs(self) -> Self;
    /// `self <= other` (false where either is NaN, as the scalar operator).
    fn le(self, other: Self) -> Self::Mask;
}

/// Logic on comparison results.
pub(crate) trait LaneMask: Copy {
    /// Both hold.
    fn and(self, other: Self) -> Self;
    /// Either holds.
    fn or(self, other: Self) -> Self;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
}

impl LaneMask for bool {
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        self && other
    }
    #[inline(always)]
    fn or(self, other: Self) -> Self {
        self || other
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use sse2::F64x2;

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::{Lane, LaneMask};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Sub};

    /// Two f64 lanes in an SSE2 register.
    #[derive(Clone, Copy)]
    pub(crate) struct F64x2(__m128d);

    /// A lane mask: all ones where a comparison held.
    #[derive(Clone, Copy)]
    pub(crate) struct Mask(__m128d);

    impl F64x2 {
        /// Lanes (a, b).
        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> Self {
            // SAFETY (all blocks in this module): SSE2 is part of x86-64's baseline, and no
            // intrinsic here touches memory but through a reference's own bytes.
            Self(unsafe { _mm_set_pd(b, a) })
        }

        /// Lanes `v[j]`, `v[j + 1]`.
        #[inline(always)]
        pub(crate) fn load(v: &[f64], j: usize) -> Self {
            Self::new(v[j], v[j + 1])
        }

        /// Lane 0 or 1.
        #[inline(always)]
        pub(crate) fn get(self, lane: usize) -> f64 {
            let mut out = [0.0; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out[lane]
        }

        /// Writes the lanes to `v[j]`, `v[j + 1]`.
        #[inline(always)]
        pub(crate) fn store(self, v: &mut [f64], j: usize) {
            v[j] = self.get(0);
            v[j + 1] = self.get(1);
        }

        /// Lanes where `self > other` (false where either is NaN).
        #[inline(always)]
        pub(crate) fn gt(self, other: Self) -> Mask {
            Mask(unsafe { _mm_cmpgt_pd(self.0, other.0) })
        }

        /// Lanes where `self < other` (false where either is NaN).
        #[inline(always)]
        pub(crate) fn lt(self, other: Self) -> Mask {
            Mask(unsafe { _mm_cmplt_pd(self.0, other.0) })
        }

        /// Lanes where `self` is NaN.
        #[inline(always)]
        pub(crate) fn is_nan(self) -> Mask {
            Mask(unsafe { _mm_cmpunord_pd(self.0, self.0) })
        }

        /// `f64::clamp(self, lo, hi)` for lanes that are not NaN (lo < hi, neither NaN).
        #[inline(always)]
        pub(crate) fn clamp(self, lo: Self, hi: Self) -> Self {
            // maxpd/minpd return their second operand when the first is NaN; for a number they
            // are the comparisons `clamp` makes.
            Self(unsafe { _mm_min_pd(_mm_max_pd(self.0, lo.0), hi.0) })
        }

        /// `self` where `mask` holds, `other` elsewhere.
        #[inline(always)]
        pub(crate) fn select(mask: Mask, then: Self, otherwise: Self) -> Self {
            Self(unsafe { _mm_or_pd(_mm_and_pd(mask.0, then.0), _mm_andnot_pd(mask.0, otherwise.0)) })
        }
    }

    impl LaneMask for Mask {
        #[inline(always)]
        fn and(self, other: Self) -> Self {
            Mask(unsafe { _mm_and_pd(self.0, other.0) })
        }

        #[inline(always)]
        fn or(self, other: Self) -> Self {
            Mask(unsafe { _mm_or_pd(self.0, other.0) })
        }
    }

    impl Mask {
        /// Lane 0 or 1.
        #[inline(always)]
        pub(crate) fn get(self, lane: usize) -> bool {
            let bits = unsafe { _mm_movemask_pd(self.0) };
            bits & (1 << lane) != 0
        }
    }

    impl Lane for F64x2 {
        type Mask = Mask;

        #[inline(always)]
        fn splat(v: f64) -> Self {
            Self(unsafe { _mm_set1_pd(v) })
        }

        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }

        #[inline(always)]
        fn le(self, other: Self) -> Mask {
            Mask(unsafe { _mm_cmple_pd(self.0, other.0) })
        }
    }

    macro_rules! lane_op {
        ($trait:ident, $method:ident, $intrinsic:ident) => {
            impl $trait for F64x2 {
                type Output = Self;
                #[inline(always)]
                fn $method(self, rhs: Self) -> Self {
                    // One exactly rounded operation per lane, as the scalar operator.
                    Self(unsafe { $intrinsic(self.0, rhs.0) })
                }
            }
        };
    }
    lane_op!(Add, add, _mm_add_pd);
    lane_op!(Sub, sub, _mm_sub_pd);
    lane_op!(Mul, mul, _mm_mul_pd);
    lane_op!(Div, div, _mm_div_pd);
}
