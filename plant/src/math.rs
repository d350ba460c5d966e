//! Spatial (6-D) algebra in Featherstone's notation, on fixed-size nalgebra types.
//!
//! Conventions used by every module of this crate:
//! - A spatial **motion** vector (velocity, acceleration, joint axis) is `[ω; v]`: angular part first,
//!   then the linear velocity of the body-fixed point that coincides with the frame origin. Units rad/s and
//!   m/s (or rad/s², m/s²).
//! - A spatial **force** vector is `[n; f]`: moment about the frame origin first (N m), then force (N).
//! - [`Transform`] `ᴮX_A` maps motion vectors from frame A coordinates to frame B coordinates; its dual
//!   `ᴮX*_A` maps force vectors. It is stored as the rotation `E = ᴮR_A` and the position `r` of B's
//!   origin expressed in A (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §2.8).

use nalgebra::SMatrix;

/// 3-vector of `f64`.
pub type Vector3 = nalgebra::Vector3<f64>;
/// 3×3 matrix of `f64`.
pub type Matrix3 = nalgebra::Matrix3<f64>;
/// Spatial 6-vector of `f64` (motion `[ω; v]` or force `[n; f]`).
pub type Vector6 = nalgebra::Vector6<f64>;
/// Spatial 6×6 matrix of `f64` (inertias, articulated inertias).
pub type Matrix6 = nalgebra::Matrix6<f64>;
/// Unit quaternion of `f64` (rotations).
pub type UnitQuaternion = nalgebra::UnitQuaternion<f64>;
/// Fixed-size column vector of `N` joint values.
pub type JointVector<const N: usize> = nalgebra::SVector<f64, N>;
/// Fixed-size `R × C` matrix of `f64`.
pub type Matrix<const R: usize, const C: usize> = SMatrix<f64, R, C>;

/// Skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3) -> Matrix3 {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Angular part `[ω]` of a spatial vector.
#[inline]
pub fn angular(v: &Vector6) -> Vector3 {
    Vector3::new(v[0], v[1], v[2])
}

/// Linear part `[v]` of a spatial vector.
#[inline]
pub fn linear(v: &Vector6) -> Vector3 {
    Vector3::new(v[3], v[4], v[5])
}

/// Spatial vector from its angular and linear parts.
#[inline]
pub fn spatial(angular: &Vector3, linear: &Vector3) -> Vector6 {
    Vector6::new(angular.x, angular.y, angular.z, linear.x, linear.y, linear.z)
}

/// Motion cross product `v ×ₘ m = [ω × m_ω; ω × m_v + v_o × m_ω]` (Featherstone eq. 2.31).
///
/// Rate of change of the motion vector `m` fixed in a frame that moves with spatial velocity `v`;
/// both vectors in the same coordinates.
#[inline]
pub fn cross_motion(v: &Vector6, m: &Vector6) -> Vector6 {
    let w = angular(v);
    let vo = linear(v);
    let mw = angular(m);
    let mv = linear(m);
    spatial(&w.cross(&mw), &(w.cross(&mv) + vo.cross(&mw)))
}

/// Force cross product `v ×* f = [ω × n + v_o × f; ω × f]` (Featherstone eq. 2.32), `= −(v ×ₘ)ᵀ f`.
///
/// Rate of change of the force vector `f` fixed in a frame moving with spatial velocity `v`; with
/// `f = I v` it is the gyroscopic term of the Newton–Euler equation. Same coordinates for both.
#[inline]
pub fn cross_force(v: &Vector6, f: &Vector6) -> Vector6 {
    let w = angular(v);
    let vo = linear(v);
    let n = angular(f);
    let fl = linear(f);
    spatial(&(w.cross(&n) + vo.cross(&fl)), &w.cross(&fl))
}

/// Rotation matrix of angle `theta` (rad) about the unit axis `axis` (Rodrigues' formula):
/// `R = 1 + sin θ [a]× + (1 − cos θ) [a]×²`. Rotates vectors actively (child axes in parent coordinates).
pub fn axis_angle_rotation(axis: &Vector3, theta: f64) -> Matrix3 {
    let k = skew(axis);
    let (s, c) = theta.sin_cos();
    Matrix3::identity() + k * s + (k * k) * (1.0 - c)
}

/// Plücker transform `ᴮX_A` between two frames.
///
/// `rot = E = ᴮR_A` turns A-coordinates into B-coordinates; `trans = r` is B's origin in A coordinates (m).
/// As a 6×6 matrix, `ᴮX_A = [E 0; −E[r]× E]` for motion and `ᴮX*_A = [E −E[r]×; 0 E]` for force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// `E = ᴮR_A`: rotation from A-coordinates to B-coordinates.
    pub rot: Matrix3,
    /// `r`: position of B's origin relative to A's origin, in A coordinates (m).
    pub trans: Vector3,
}

impl Transform {
    /// The identity transform (B = A).
    pub fn identity() -> Self {
        Self { rot: Matrix3::identity(), trans: Vector3::zeros() }
    }

    /// Transform to a frame B whose axes, expressed in A, are the columns of `b_axes_in_a` (= ᴬR_B) and
    /// whose origin is at `b_origin_in_a` (m, A coordinates). This is how URDF origins are written.
    pub fn from_pose(b_axes_in_a: &Matrix3, b_origin_in_a: &Vector3) -> Self {
        Self { rot: b_axes_in_a.transpose(), trans: *b_origin_in_a }
    }

    /// `ᴮX_A m` for a motion vector in A coordinates: `[E ω; E (v − r × ω)]`.
    #[inline]
    pub fn apply_motion(&self, m: &Vector6) -> Vector6 {
        let w = angular(m);
        let v = linear(m);
        spatial(&(self.rot * w), &(self.rot * (v - self.trans.cross(&w))))
    }

    /// `ᴬX_B m = (ᴮX_A)⁻¹ m` for a motion vector in B coordinates: `[Eᵀ ω; Eᵀ v + r × Eᵀ ω]`.
    #[inline]
    pub fn inverse_apply_motion(&self, m: &Vector6) -> Vector6 {
        let w = self.rot.tr_mul(&angular(m));
        let v = self.rot.tr_mul(&linear(m)) + self.trans.cross(&w);
        spatial(&w, &v)
    }

    /// `ᴮX*_A f` for a force vector in A coordinates: `[E (n − r × f); E f]`.
    #[inline]
    pub fn apply_force(&self, f: &Vector6) -> Vector6 {
        let n = angular(f);
        let fl = linear(f);
        spatial(&(self.rot * (n - self.trans.cross(&fl))), &(self.rot * fl))
    }

    /// `(ᴮX_A)ᵀ f = ᴬX*_B f` for a force vector in B coordinates: `[Eᵀ n + r × Eᵀ f; Eᵀ f]`.
    ///
    /// Moves a force (or momentum) from the child frame B to the parent frame A.
    #[inline]
    pub fn transpose_apply_force(&self, f: &Vector6) -> Vector6 {
        let fl = self.rot.tr_mul(&linear(f));
        let n = self.rot.tr_mul(&angular(f)) + self.trans.cross(&fl);
        spatial(&n, &fl)
    }

    /// Composition `ᶜX_A = ᶜX_B ᴮX_A` where `self = ᶜX_B` and `inner = ᴮX_A`:
    /// `E = E_CB E_BA`, `r = r_BA + E_BAᵀ r_CB`.
    #[inline]
    pub fn compose(&self, inner: &Transform) -> Transform {
        Transform { rot: self.rot * inner.rot, trans: inner.trans + inner.rot.tr_mul(&self.trans) }
    }

    /// The inverse `ᴬX_B`: `E' = Eᵀ`, `r' = −E r`.
    pub fn inverse(&self) -> Transform {
        Transform { rot: self.rot.transpose(), trans: -(self.rot * self.trans) }
    }

    /// Congruence `ᴮX_Aᵀ I_B ᴮX_A`: a symmetric spatial inertia (rigid or articulated) given in B
    /// coordinates, expressed in A coordinates (kg, kg m, kg m²).
    ///
    /// Done in 3×3 blocks: first the rotation `I' = diag(Eᵀ,Eᵀ) I diag(E,E)` with `I' = [A B; Bᵀ C]`,
    /// then the shift by `r`: `[A − B[r]× + [r]×Bᵀ − [r]×C[r]×,  B + [r]×C;  Bᵀ − C[r]×,  C]`.
    pub fn inertia_to_parent(&self, inertia: &Matrix6) -> Matrix6 {
        let e = &self.rot;
        let a: Matrix3 = inertia.fixed_view::<3, 3>(0, 0).into_owned();
        let b: Matrix3 = inertia.fixed_view::<3, 3>(0, 3).into_owned();
        let c: Matrix3 = inertia.fixed_view::<3, 3>(3, 3).into_owned();
        let a1 = e.tr_mul(&(a * e));
        let b1 = e.tr_mul(&(b * e));
        let c1 = e.tr_mul(&(c * e));
        let rx = skew(&self.trans);
        let b1_rx = b1 * rx;
        let rx_c1 = rx * c1;
        let upper_left = a1 - b1_rx - b1_rx.transpose() - rx_c1 * rx;
        let upper_right = b1 + rx_c1;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&upper_left);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&upper_right);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&upper_right.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c1);
        out
    }

    /// The 6×6 motion-transform matrix `[E 0; −E[r]× E]` (for tests and diagnostics).
    pub fn to_motion_matrix(&self) -> Matrix6 {
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-self.rot * skew(&self.trans)));
        out
    }
}

/// Spatial inertia at a frame origin of a rigid body of mass `m` (kg) with centre of mass `c` (m, frame
/// coordinates) and rotational inertia `inertia_com` about the centre of mass in frame axes (kg m²):
/// `I = [Ī_c + m [c]×[c]×ᵀ, m [c]×; m [c]×ᵀ, m 1]` (Featherstone eq. 2.63).
pub fn rigid_body_inertia(mass: f64, com: &Vector3, inertia_com: &Matrix3) -> Matrix6 {
    let cx = skew(com);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(inertia_com + cx * cx.transpose() * mass));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * mass));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx.transpose() * mass));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * mass));
    out
}

/// Solves `A x = b` for a symmetric positive-definite 6×6 `A` by an in-place Cholesky factorisation.
///
/// Returns `None` when `A` is not positive definite (a pivot ≤ 0 or not finite). No allocation.
pub fn solve_spd6(a: &Matrix6, b: &Vector6) -> Option<Vector6> {
    // Lower-triangular factor L with A = L Lᵀ, computed column by column.
    let mut l = Matrix6::zeros();
    for j in 0..6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let djj = d.sqrt();
        l[(j, j)] = djj;
        for i in (j + 1)..6 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / djj;
        }
    }
    // Forward then backward substitution.
    let mut y = Vector6::zeros();
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * y[k];
        }
        y[i] = s / l[(i, i)];
    }
    let mut x = Vector6::zeros();
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in (i + 1)..6 {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_transform() -> Transform {
        let rot = axis_angle_rotation(&Vector3::new(1.0, 2.0, -0.5).normalize(), 0.7);
        Transform::from_pose(&rot, &Vector3::new(0.3, -1.2, 0.8))
    }

    #[test]
    fn transform_methods_agree_with_the_6x6_matrix() {
        let x = sample_transform();
        let m = Vector6::new(0.1, -0.4, 0.9, 1.5, -2.0, 0.3);
        let xm = x.to_motion_matrix();
        assert!((x.apply_motion(&m) - xm * m).norm() < 1e-14);
        assert!((x.inverse_apply_motion(&x.apply_motion(&m)) - m).norm() < 1e-14);
        // X* = X⁻ᵀ, so Xᵀ is the force map from B to A.
        assert!((x.transpose_apply_force(&m) - xm.transpose() * m).norm() < 1e-14);
        let xf = xm.try_inverse().expect("a Plücker transform is invertible").transpose();
        assert!((x.apply_force(&m) - xf * m).norm() < 1e-13);
    }

    #[test]
    fn composing_with_the_inverse_gives_the_identity() {
        let x = sample_transform();
        let id = x.compose(&x.inverse());
        assert!((id.rot - Matrix3::identity()).norm() < 1e-14);
        assert!(id.trans.norm() < 1e-14);
        let y = Transform::from_pose(&axis_angle_rotation(&Vector3::z(), -0.4), &Vector3::new(0.0, 0.5, 0.1));
        let m = Vector6::new(0.3, 0.2, 0.1, -1.0, 0.5, 2.0);
        let composed = y.compose(&x).apply_motion(&m);
        assert!((composed - y.apply_motion(&x.apply_motion(&m))).norm() < 1e-14);
    }

    #[test]
    fn inertia_congruence_matches_the_matrix_product() {
        let x = sample_transform();
        let inertia = rigid_body_inertia(
            2.5,
            &Vector3::new(0.1, 0.2, -0.3),
            &Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.3),
        );
        let xm = x.to_motion_matrix();
        let expected = xm.transpose() * inertia * xm;
        assert!((x.inertia_to_parent(&inertia) - expected).norm() < 1e-13);
    }

    #[test]
    fn force_cross_is_minus_the_transpose_of_motion_cross() {
        let v = Vector6::new(0.3, -0.1, 0.7, 1.0, 2.0, -0.5);
        let f = Vector6::new(-0.2, 0.4, 0.1, 0.9, -1.1, 0.6);
        let m = Vector6::new(1.3, 0.2, -0.6, 0.1, 0.4, 0.8);
        // mᵀ (v ×* f) = −(v ×ₘ m)ᵀ f
        assert!((m.dot(&cross_force(&v, &f)) + cross_motion(&v, &m).dot(&f)).abs() < 1e-14);
    }

    #[test]
    fn spd_solver_inverts_a_spatial_inertia_and_rejects_an_indefinite_matrix() {
        let inertia = rigid_body_inertia(
            3.0,
            &Vector3::new(0.2, 0.0, 0.1),
            &Matrix3::from_diagonal(&Vector3::new(0.2, 0.3, 0.4)),
        );
        let b = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let x = solve_spd6(&inertia, &b).expect("a rigid-body inertia is positive definite");
        assert!((inertia * x - b).norm() < 1e-12);
        assert!(solve_spd6(&-inertia, &b).is_none());
    }
}
