//! Array-backed spatial algebra for the dynamics' inner loops (crate-internal).
//!
//! Why not nalgebra's operators here: in an unoptimised build (what `cargo test` runs) every operation
//! on a fixed-size nalgebra type goes through many generic layers, which made the dynamics, and the long
//! conservation tests that run them, many times slower than they need be. These plain `[f64; 3]` types
//! with `#[inline(always)]` operators stay cheap in any build and compile to the same straight-line code
//! as nalgebra's in release (timings: `docs/performance.md`, "Plant dynamics"). The public API stays in nalgebra types; conversion happens at the boundary.
//!
//! Conventions as in [`crate::math`]: spatial vectors `[angular; linear]`, matrices row-major here
//! (`m.0[row][col]`), nalgebra storage is column-major.

use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::ArrayStorage;

use super::{JointVector, Matrix3, Matrix6, Vector3, Vector6};

/// A 3-vector.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct V3(pub [f64; 3]);

impl V3 {
    pub const ZERO: V3 = V3([0.0; 3]);

    #[inline(always)]
    pub fn from_na(v: &Vector3) -> V3 {
        V3(v.data.0[0])
    }

    #[inline(always)]
    pub fn to_na(self) -> Vector3 {
        Vector3::from_array_storage(ArrayStorage([self.0]))
    }

    #[inline(always)]
    pub fn dot(&self, o: &V3) -> f64 {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }

    #[inline(always)]
    pub fn cross(&self, o: &V3) -> V3 {
        let (a, b) = (&self.0, &o.0);
        V3([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}

impl Neg for V3 {
    type Output = V3;
    #[inline(always)]
    fn neg(self) -> V3 {
        V3([-self.0[0], -self.0[1], -self.0[2]])
    }
}

impl Mul<f64> for V3 {
    type Output = V3;
    #[inline(always)]
    fn mul(self, k: f64) -> V3 {
        V3([self.0[0] * k, self.0[1] * k, self.0[2] * k])
    }
}

impl AddAssign for V3 {
    #[inline(always)]
    fn add_assign(&mut self, o: V3) {
        *self = *self + o;
    }
}

/// A 3×3 matrix, row-major.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct M3(pub [[f64; 3]; 3]);

impl M3 {
    pub const ZERO: M3 = M3([[0.0; 3]; 3]);
    pub const IDENTITY: M3 = M3([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);

    #[inline(always)]
    pub fn from_na(m: &Matrix3) -> M3 {
        M3(m.data.0).transpose()
    }

    #[inline(always)]
    pub fn to_na(self) -> Matrix3 {
        Matrix3::from_array_storage(ArrayStorage(self.transpose().0))
    }

    #[inline(always)]
    pub fn transpose(&self) -> M3 {
        let m = &self.0;
        M3([[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]])
    }

    /// `[v]×`, with `[v]× u = v × u`.
    #[inline(always)]
    pub fn skew(v: &V3) -> M3 {
        let [x, y, z] = v.0;
        M3([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    }

    /// `a bᵀ`.
    #[inline(always)]
    pub fn outer(a: &V3, b: &V3) -> M3 {
        let (a, b) = (&a.0, &b.0);
        M3([
            [a[0] * b[0], a[0] * b[1], a[0] * b[2]],
            [a[1] * b[0], a[1] * b[1], a[1] * b[2]],
            [a[2] * b[0], a[2] * b[1], a[2] * b[2]],
        ])
    }

    /// `M v`.
    #[inline(always)]
    pub fn mul_v(&self, v: &V3) -> V3 {
        let (m, v) = (&self.0, &v.0);
        V3([
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ])
    }

    /// `Mᵀ v`.
    #[inline(always)]
    pub fn tr_mul_v(&self, v: &V3) -> V3 {
        let (m, v) = (&self.0, &v.0);
        V3([
            m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
        ])
    }

    /// `A B`.
    #[inline(always)]
    pub fn matmul(&self, o: &M3) -> M3 {
        let (a, b) = (&self.0, &o.0);
        let mut out = [[0.0; 3]; 3];
        for (r, row) in out.iter_mut().enumerate() {
            row[0] = a[r][0] * b[0][0] + a[r][1] * b[1][0] + a[r][2] * b[2][0];
            row[1] = a[r][0] * b[0][1] + a[r][1] * b[1][1] + a[r][2] * b[2][1];
            row[2] = a[r][0] * b[0][2] + a[r][1] * b[1][2] + a[r][2] * b[2][2];
        }
        M3(out)
    }

    /// `Aᵀ B`.
    #[inline(always)]
    pub fn tr_mul(&self, o: &M3) -> M3 {
        let (a, b) = (&self.0, &o.0);
        let mut out = [[0.0; 3]; 3];
        for (r, row) in out.iter_mut().enumerate() {
            row[0] = a[0][r] * b[0][0] + a[1][r] * b[1][0] + a[2][r] * b[2][0];
            row[1] = a[0][r] * b[0][1] + a[1][r] * b[1][1] + a[2][r] * b[2][1];
            row[2] = a[0][r] * b[0][2] + a[1][r] * b[1][2] + a[2][r] * b[2][2];
        }
        M3(out)
    }

    /// `Eᵀ M E`: a tensor given in B axes, expressed in A axes, for `E = ᴮR_A`.
    #[inline(always)]
    pub fn congruence(&self, e: &M3) -> M3 {
        e.tr_mul(&self.matmul(e))
    }

    /// `Eᵀ M E` for a symmetric `M`: only the upper triangle is computed, then mirrored.
    #[inline(always)]
    pub fn sym_congruence(&self, e: &M3) -> M3 {
        let t = self.matmul(e);
        let (e, t) = (&e.0, &t.0);
        let entry = |r: usize, c: usize| e[0][r] * t[0][c] + e[1][r] * t[1][c] + e[2][r] * t[2][c];
        let (m00, m01, m02, m11, m12, m22) =
            (entry(0, 0), entry(0, 1), entry(0, 2), entry(1, 1), entry(1, 2), entry(2, 2));
        M3([[m00, m01, m02], [m01, m11, m12], [m02, m12, m22]])
    }

    /// `A Bᵀ`.
    #[inline(always)]
    pub fn mul_tr(&self, o: &M3) -> M3 {
        self.matmul(&o.transpose())
    }

    /// Inverse of a symmetric positive-definite matrix by cofactors; `None` unless the leading minors
    /// are positive and finite.
    #[inline(always)]
    pub fn sym_inverse(&self) -> Option<M3> {
        let m = &self.0;
        let (a, b, c, d, e, f) = (m[0][0], m[0][1], m[0][2], m[1][1], m[1][2], m[2][2]);
        let minor2 = a * d - b * b;
        let (c00, c01, c02) = (d * f - e * e, c * e - b * f, b * e - c * d);
        let det = a * c00 + b * c01 + c * c02;
        if !(a > 0.0 && minor2 > 0.0 && det > 0.0 && det.is_finite()) {
            return None;
        }
        let inv = 1.0 / det;
        let (c11, c12, c22) = (a * f - c * c, b * c - a * e, minor2);
        Some(M3([
            [c00 * inv, c01 * inv, c02 * inv],
            [c01 * inv, c11 * inv, c12 * inv],
            [c02 * inv, c12 * inv, c22 * inv],
        ]))
    }

    /// Row `r` as a vector.
    #[inline(always)]
    pub fn row(&self, r: usize) -> V3 {
        V3(self.0[r])
    }

    /// `[v]× M` for a symmetric `M`: column `k` is `v × col_k = v × row_k`.
    #[inline(always)]
    pub fn skew_mul_sym(&self, v: &V3) -> M3 {
        M3([v.cross(&self.row(0)).0, v.cross(&self.row(1)).0, v.cross(&self.row(2)).0]).transpose()
    }

    /// `M [v]×`: row `k` is `row_k × v`.
    #[inline(always)]
    pub fn mul_skew(&self, v: &V3) -> M3 {
        M3([self.row(0).cross(v).0, self.row(1).cross(v).0, self.row(2).cross(v).0])
    }
}

impl Add for M3 {
    type Output = M3;
    #[inline(always)]
    fn add(self, o: M3) -> M3 {
        let (a, b) = (&self.0, &o.0);
        M3([
            [a[0][0] + b[0][0], a[0][1] + b[0][1], a[0][2] + b[0][2]],
            [a[1][0] + b[1][0], a[1][1] + b[1][1], a[1][2] + b[1][2]],
            [a[2][0] + b[2][0], a[2][1] + b[2][1], a[2][2] + b[2][2]],
        ])
    }
}

impl Sub for M3 {
    type Output = M3;
    #[inline(always)]
    fn sub(self, o: M3) -> M3 {
        let (a, b) = (&self.0, &o.0);
        M3([
            [a[0][0] - b[0][0], a[0][1] - b[0][1], a[0][2] - b[0][2]],
            [a[1][0] - b[1][0], a[1][1] - b[1][1], a[1][2] - b[1][2]],
            [a[2][0] - b[2][0], a[2][1] - b[2][1], a[2][2] - b[2][2]],
        ])
    }
}

impl Mul<f64> for M3 {
    type Output = M3;
    #[inline(always)]
    fn mul(self, k: f64) -> M3 {
        let a = &self.0;
        M3([
            [a[0][0] * k, a[0][1] * k, a[0][2] * k],
            [a[1][0] * k, a[1][1] * k, a[1][2] * k],
            [a[2][0] * k, a[2][1] * k, a[2][2] * k],
        ])
    }
}

impl AddAssign for M3 {
    #[inline(always)]
    fn add_assign(&mut self, o: M3) {
        *self = *self + o;
    }
}

impl SubAssign for M3 {
    #[inline(always)]
    fn sub_assign(&mut self, o: M3) {
        *self = *self - o;
    }
}

/// A spatial vector `[ang; lin]` (motion or force).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct SV {
    pub ang: V3,
    pub lin: V3,
}

impl SV {
    pub const ZERO: SV = SV { ang: V3::ZERO, lin: V3::ZERO };

    /// A pure rotation `[a; 0]` (a revolute joint's motion).
    #[inline(always)]
    pub fn angular(a: V3) -> SV {
        SV { ang: a, lin: V3::ZERO }
    }

    #[inline(always)]
    pub fn from_na(v: &Vector6) -> SV {
        let d = &v.data.0[0];
        SV { ang: V3([d[0], d[1], d[2]]), lin: V3([d[3], d[4], d[5]]) }
    }

    #[inline(always)]
    pub fn to_na(self) -> Vector6 {
        let (a, l) = (self.ang.0, self.lin.0);
        Vector6::from_array_storage(ArrayStorage([[a[0], a[1], a[2], l[0], l[1], l[2]]]))
    }

    #[inline(always)]
    pub fn dot(&self, o: &SV) -> f64 {
        self.ang.dot(&o.ang) + self.lin.dot(&o.lin)
    }

    /// Motion cross product `self ×ₘ m = [ω × m_ω; ω × m_v + v × m_ω]`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &SV) -> SV {
        SV { ang: self.ang.cross(&m.ang), lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang) }
    }

    /// Force cross product `self ×* f = [ω × n + v × f; ω × f]`.
    #[inline(always)]
    pub fn cross_force(&self, f: &SV) -> SV {
        SV { ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin), lin: self.ang.cross(&f.lin) }
    }
}

impl Add for SV {
    type Output = SV;
    #[inline(always)]
    fn add(self, o: SV) -> SV {
        SV { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }
}

impl Sub for SV {
    type Output = SV;
    #[inline(always)]
    fn sub(self, o: SV) -> SV {
        SV { ang: self.ang - o.ang, lin: self.lin - o.lin }
    }
}

impl Neg for SV {
    type Output = SV;
    #[inline(always)]
    fn neg(self) -> SV {
        SV { ang: -self.ang, lin: -self.lin }
    }
}

impl Mul<f64> for SV {
    type Output = SV;
    #[inline(always)]
    fn mul(self, k: f64) -> SV {
        SV { ang: self.ang * k, lin: self.lin * k }
    }
}

impl AddAssign for SV {
    #[inline(always)]
    fn add_assign(&mut self, o: SV) {
        *self = *self + o;
    }
}

/// A symmetric spatial matrix `[a b; bᵀ c]` (an articulated-body inertia).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Sym6 {
    pub a: M3,
    pub b: M3,
    pub c: M3,
}

impl Sym6 {
    pub const ZERO: Sym6 = Sym6 { a: M3::ZERO, b: M3::ZERO, c: M3::ZERO };

    /// Reads the upper blocks of a (symmetric) nalgebra matrix.
    pub fn from_na(m: &Matrix6) -> Sym6 {
        let d = &m.data.0; // d[col][row]
        let block = |r0: usize, c0: usize| {
            M3([
                [d[c0][r0], d[c0 + 1][r0], d[c0 + 2][r0]],
                [d[c0][r0 + 1], d[c0 + 1][r0 + 1], d[c0 + 2][r0 + 1]],
                [d[c0][r0 + 2], d[c0 + 1][r0 + 2], d[c0 + 2][r0 + 2]],
            ])
        };
        Sym6 { a: block(0, 0), b: block(0, 3), c: block(3, 3) }
    }

    /// The full symmetric matrix, row-major.
    pub fn to_rows(self) -> [[f64; 6]; 6] {
        let mut out = [[0.0; 6]; 6];
        for r in 0..3 {
            for c in 0..3 {
                out[r][c] = self.a.0[r][c];
                out[r][c + 3] = self.b.0[r][c];
                out[r + 3][c] = self.b.0[c][r];
                out[r + 3][c + 3] = self.c.0[r][c];
            }
        }
        out
    }

    pub fn to_na(self) -> Matrix6 {
        // A symmetric matrix is its own transpose, so row-major rows are column-major columns.
        Matrix6::from_array_storage(ArrayStorage(self.to_rows()))
    }

    /// `I v = [a ω + b v; bᵀ ω + c v]`.
    #[inline(always)]
    pub fn mul(&self, v: &SV) -> SV {
        SV { ang: self.a.mul_v(&v.ang) + self.b.mul_v(&v.lin), lin: self.b.tr_mul_v(&v.ang) + self.c.mul_v(&v.lin) }
    }

    /// `I [s; 0] = [a s; bᵀ s]`.
    #[inline(always)]
    pub fn mul_axis(&self, s: &V3) -> SV {
        SV { ang: self.a.mul_v(s), lin: self.b.tr_mul_v(s) }
    }

    /// `I − k u uᵀ`.
    #[inline(always)]
    pub fn sub_outer(&self, u: &SV, k: f64) -> Sym6 {
        Sym6 {
            a: self.a - M3::outer(&u.ang, &u.ang) * k,
            b: self.b - M3::outer(&u.ang, &u.lin) * k,
            c: self.c - M3::outer(&u.lin, &u.lin) * k,
        }
    }

    /// Solves `I x = y` for a positive-definite `I`; `None` if it is not (a pivot ≤ 0 or not finite).
    ///
    /// Block elimination on the 3×3 blocks: `x₂ = c⁻¹ (y₂ − bᵀ x₁)` with `x₁` from the Schur complement
    /// `(a − b c⁻¹ bᵀ) x₁ = y₁ − b c⁻¹ y₂`. Both `c` and the complement are positive definite when `I`
    /// is, so both 3×3 solves are safe; straight-line code, no square roots.
    pub fn solve(&self, y: &SV) -> Option<SV> {
        let c_inv = self.c.sym_inverse()?;
        let b_cinv = self.b.matmul(&c_inv);
        let schur = self.a - b_cinv.mul_tr(&self.b);
        let x1 = schur.sym_inverse()?.mul_v(&(y.ang - b_cinv.mul_v(&y.lin)));
        let x2 = c_inv.mul_v(&(y.lin - self.b.tr_mul_v(&x1)));
        Some(SV { ang: x1, lin: x2 })
    }
}

impl Add for Sym6 {
    type Output = Sym6;
    #[inline(always)]
    fn add(self, o: Sym6) -> Sym6 {
        Sym6 { a: self.a + o.a, b: self.b + o.b, c: self.c + o.c }
    }
}

impl AddAssign for Sym6 {
    #[inline(always)]
    fn add_assign(&mut self, o: Sym6) {
        *self = *self + o;
    }
}

/// A rigid-body inertia in structured form: mass `m`, first moment `h = m c`, rotational inertia `Ī_o`
/// about the frame origin. As a matrix `[Ī_o, [h]×; [h]×ᵀ, m 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Rigid {
    pub mass: f64,
    pub h: V3,
    pub i: M3,
}

impl Rigid {
    pub const ZERO: Rigid = Rigid { mass: 0.0, h: V3::ZERO, i: M3::ZERO };

    /// Reads a rigid-body spatial inertia matrix.
    pub fn from_sym(s: &Sym6) -> Rigid {
        // b = [h]× = [[0, −h_z, h_y], [h_z, 0, −h_x], [−h_y, h_x, 0]]
        Rigid { mass: s.c.0[0][0], h: V3([s.b.0[2][1], s.b.0[0][2], s.b.0[1][0]]), i: s.a }
    }

    pub fn to_sym(self) -> Sym6 {
        Sym6 { a: self.i, b: M3::skew(&self.h), c: M3::IDENTITY * self.mass }
    }

    /// `I v = [Ī_o ω + h × v; m v − h × ω]`.
    #[inline(always)]
    pub fn mul(&self, v: &SV) -> SV {
        SV { ang: self.i.mul_v(&v.ang) + self.h.cross(&v.lin), lin: v.lin * self.mass - self.h.cross(&v.ang) }
    }

    /// `I [s; 0] = [Ī_o s; s × h]`.
    #[inline(always)]
    pub fn mul_axis(&self, s: &V3) -> SV {
        SV { ang: self.i.mul_v(s), lin: s.cross(&self.h) }
    }

    #[inline(always)]
    pub fn add(&self, o: &Rigid) -> Rigid {
        Rigid { mass: self.mass + o.mass, h: self.h + o.h, i: self.i + o.i }
    }
}

/// Joint values as an nalgebra vector without going through generic constructors.
#[inline(always)]
pub(crate) fn joint_vector<const N: usize>(values: [f64; N]) -> JointVector<N> {
    JointVector::<N>::from_array_storage(ArrayStorage([values]))
}

/// The values of an nalgebra joint vector.
#[inline(always)]
pub(crate) fn joint_array<const N: usize>(v: &JointVector<N>) -> [f64; N] {
    v.data.0[0]
}
