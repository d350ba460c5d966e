//! Rotations: the matrices a model is built from (axis-angle, URDF roll-pitch-yaw), and the rotation
//! part `E` of a Plücker transform with a cheap form for joints about a coordinate axis.
//!
//! Most URDF joints turn about x, y or z of a frame that is not rotated against its parent. Their `E` is
//! a plane rotation, and every product with it touches two rows or columns instead of three: a tensor's
//! congruence `Eᵀ M E` costs 24 multiplications instead of 54, a vector product 4 instead of 9. Pinocchio
//! specialises its `JointModelRX/RY/RZ` for the same reason.

use super::kernel::{M3, V3};
use super::{Matrix3, Vector3, skew};

/// Rotation matrix of angle `theta` (rad) about the unit axis `axis` (Rodrigues' formula):
/// `R = 1 + sin θ [a]× + (1 − cos θ) [a]×²`. Rotates vectors actively (child axes in parent coordinates).
pub fn axis_angle_rotation(axis: &Vector3, theta: f64) -> Matrix3 {
    let k = skew(axis);
    let (s, c) = theta.sin_cos();
    Matrix3::identity() + k * s + (k * k) * (1.0 - c)
}

/// Rotation matrix of URDF roll-pitch-yaw angles `[roll, pitch, yaw]` (rad): `R = Rz(yaw) Ry(pitch)
/// Rx(roll)`, i.e. roll about x first, then pitch about the fixed y, then yaw about the fixed z.
pub fn rpy_matrix(rpy: &Vector3) -> Matrix3 {
    axis_angle_rotation(&Vector3::z(), rpy.z)
        * axis_angle_rotation(&Vector3::y(), rpy.y)
        * axis_angle_rotation(&Vector3::x(), rpy.x)
}

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

/// `E = ᴮR_A`, the rotation of a Plücker transform (crate-internal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rotation {
    /// Any rotation matrix.
    General(M3),
    /// `E = R_k(θ)ᵀ` for a rotation by `θ` about coordinate axis `k`, with `c = cos θ`, `s = sin θ`.
    /// With `(i, j)` the cyclic pair after `k` (`(1, 2)` for x, `(2, 0)` for y, `(0, 1)` for z), `R_k`
    /// maps `i ↦ c i + s j`, `j ↦ −s i + c j`.
    Planar { axis: Axis, c: f64, s: f64 },
}

/// Dispatches to a helper whose plane indices `(I, J)` are constants, so that the products compile to
/// straight-line code with the 3×3 arrays in registers.
macro_rules! planar {
    ($axis:expr, $f:ident($($arg:expr),*)) => {
        match $axis {
            Axis::X => $f::<1, 2>($($arg),*),
            Axis::Y => $f::<2, 0>($($arg),*),
            Axis::Z => $f::<0, 1>($($arg),*),
        }
    };
}

#[inline(always)]
fn planar_mul_v<const I: usize, const J: usize>(c: f64, s: f64, v: &V3) -> V3 {
    let mut out = *v;
    out.0[I] = c * v.0[I] + s * v.0[J];
    out.0[J] = c * v.0[J] - s * v.0[I];
    out
}

/// `Eᵀ M E = R_k M R_kᵀ`: mix rows `I, J`, then columns `I, J` (24 multiplications).
#[inline(always)]
fn planar_congruence<const I: usize, const J: usize>(c: f64, s: f64, m: &M3) -> M3 {
    let mut t = *m;
    for col in 0..3 {
        let (mi, mj) = (m.0[I][col], m.0[J][col]);
        t.0[I][col] = c * mi - s * mj;
        t.0[J][col] = s * mi + c * mj;
    }
    for row in &mut t.0 {
        let (ti, tj) = (row[I], row[J]);
        row[I] = c * ti - s * tj;
        row[J] = s * ti + c * tj;
    }
    t
}

impl Rotation {
    /// The matrix `E`.
    pub fn matrix(&self) -> M3 {
        match *self {
            Rotation::General(e) => e,
            Rotation::Planar { axis, c, s } => {
                let (i, j) = match axis {
                    Axis::X => (1, 2),
                    Axis::Y => (2, 0),
                    Axis::Z => (0, 1),
                };
                let mut e = M3::IDENTITY;
                e.0[i][i] = c;
                e.0[i][j] = s;
                e.0[j][i] = -s;
                e.0[j][j] = c;
                e
            }
        }
    }

    /// `E v`.
    #[inline(always)]
    pub fn mul_v(&self, v: &V3) -> V3 {
        match *self {
            Rotation::General(ref e) => e.mul_v(v),
            Rotation::Planar { axis, c, s } => planar!(axis, planar_mul_v(c, s, v)),
        }
    }

    /// `Eᵀ v`.
    #[inline(always)]
    pub fn tr_mul_v(&self, v: &V3) -> V3 {
        match *self {
            Rotation::General(ref e) => e.tr_mul_v(v),
            Rotation::Planar { axis, c, s } => planar!(axis, planar_mul_v(c, -s, v)),
        }
    }

    /// `Eᵀ M E` for any `M`.
    #[inline(always)]
    pub fn congruence(&self, m: &M3) -> M3 {
        match *self {
            Rotation::General(ref e) => m.congruence(e),
            Rotation::Planar { axis, c, s } => planar!(axis, planar_congruence(c, s, m)),
        }
    }

    /// `Eᵀ M E` for a symmetric `M`.
    #[inline(always)]
    pub fn sym_congruence(&self, m: &M3) -> M3 {
        match *self {
            Rotation::General(ref e) => m.sym_congruence(e),
            Rotation::Planar { axis, c, s } => planar!(axis, planar_congruence(c, s, m)),
        }
    }

    /// `E₁ E₂` as a general rotation.
    pub fn compose(&self, inner: &Rotation) -> Rotation {
        Rotation::General(self.matrix().matmul(&inner.matrix()))
    }

    /// `Eᵀ`.
    pub fn transpose(&self) -> Rotation {
        match *self {
            Rotation::General(e) => Rotation::General(e.transpose()),
            Rotation::Planar { axis, c, s } => Rotation::Planar { axis, c, s: -s },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_nalgebras_roll_pitch_yaw_and_turns_x_to_y_under_a_quarter_yaw() {
        let quarter_yaw = rpy_matrix(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert!((quarter_yaw * Vector3::x() - Vector3::y()).norm() < 1e-15);
        let (roll, pitch, yaw) = (0.3, -1.1, 2.4);
        let expected = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw);
        assert!((rpy_matrix(&Vector3::new(roll, pitch, yaw)) - expected.matrix()).norm() < 1e-15);
    }

    #[test]
    fn the_planar_form_agrees_with_its_matrix_for_every_axis() {
        // R_x(θ)ᵀ e_y = (0, c, −s): E v for the x-axis form.
        let (s, c) = 0.4f64.sin_cos();
        let ey = Rotation::Planar { axis: Axis::X, c, s }.mul_v(&V3([0.0, 1.0, 0.0]));
        assert!((ey - V3([0.0, c, -s])).0.iter().all(|d| d.abs() < 1e-16));
        let m = M3([[0.5, 0.1, -0.2], [0.3, 0.4, 0.05], [-0.1, 0.2, 0.9]]);
        let v = V3([0.3, -1.2, 0.7]);
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let (s, c) = 0.83f64.sin_cos();
            let planar = Rotation::Planar { axis, c, s };
            let general = Rotation::General(planar.matrix());
            let close = |a: &M3, b: &M3| (0..3).all(|r| (0..3).all(|k| (a.0[r][k] - b.0[r][k]).abs() < 1e-15));
            assert!((planar.tr_mul_v(&v) - general.tr_mul_v(&v)).0.iter().all(|d| d.abs() < 1e-15));
            assert!((planar.mul_v(&v) - general.mul_v(&v)).0.iter().all(|d| d.abs() < 1e-15));
            assert!(close(&planar.congruence(&m), &general.congruence(&m)));
            assert!(close(&planar.transpose().matrix(), &planar.matrix().transpose()));
        }
    }
}
