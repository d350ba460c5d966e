//! Spatial (6-D) algebra in Featherstone's notation.
//!
//! Conventions used by every module of this crate:
//! - A spatial **motion** vector (velocity, acceleration, joint axis) is `[ω; v]`: angular part first,
//!   then the linear velocity of the body-fixed point that coincides with the frame origin. Units rad/s
//!   and m/s (or rad/s², m/s²).
//! - A spatial **force** vector is `[n; f]`: moment about the frame origin first (N m), then force (N).
//! - [`Transform`] `ᴮX_A` maps motion vectors from frame A coordinates to frame B coordinates; its dual
//!   `ᴮX*_A` maps force vectors.
//!
//! The public API uses nalgebra's fixed-size types (aliases below). The dynamics' inner loops run on a
//! crate-internal array kernel with the same conventions (see `kernel.rs` for why), and joint
//! transforms about a coordinate axis use a plane-rotation form (`rotation.rs`, beside the axis-angle and
//! roll-pitch-yaw rotation matrices).

pub(crate) mod kernel;
mod rotation;
mod transform;

pub(crate) use rotation::{Axis, Rotation};
pub use rotation::{axis_angle_rotation, rpy_matrix};
pub use transform::Transform;

use kernel::{M3, SV, Sym6, V3};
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
pub fn skew(a: &Vector3) -> Matrix3 {
    M3::skew(&V3::from_na(a)).to_na()
}

/// Angular part `ω` of a spatial vector `[ω; v]`.
pub fn angular(v: &Vector6) -> Vector3 {
    SV::from_na(v).ang.to_na()
}

/// Linear part `v` of a spatial vector `[ω; v]`.
pub fn linear(v: &Vector6) -> Vector3 {
    SV::from_na(v).lin.to_na()
}

/// Spatial vector `[angular; linear]` from its parts.
pub fn spatial(angular: &Vector3, linear: &Vector3) -> Vector6 {
    SV { ang: V3::from_na(angular), lin: V3::from_na(linear) }.to_na()
}

/// Motion cross product `v ×ₘ m = [ω × m_ω; ω × m_v + v_o × m_ω]` (Featherstone eq. 2.31).
///
/// Rate of change of the motion vector `m` fixed in a frame that moves with spatial velocity `v`;
/// both vectors in the same coordinates.
pub fn cross_motion(v: &Vector6, m: &Vector6) -> Vector6 {
    SV::from_na(v).cross_motion(&SV::from_na(m)).to_na()
}

/// Force cross product `v ×* f = [ω × n + v_o × f; ω × f]` (Featherstone eq. 2.32), `= −(v ×ₘ)ᵀ f`.
///
/// Rate of change of the force vector `f` fixed in a frame moving with spatial velocity `v`; with
/// `f = I v` it is the gyroscopic term of the Newton–Euler equation. Same coordinates for both.
pub fn cross_force(v: &Vector6, f: &Vector6) -> Vector6 {
    SV::from_na(v).cross_force(&SV::from_na(f)).to_na()
}

/// Spatial inertia at a frame origin of a rigid body of mass `m` (kg) with centre of mass `c` (m, frame
/// coordinates) and rotational inertia `inertia_com` about the centre of mass in frame axes (kg m²):
/// `I = [Ī_c + m [c]×[c]×ᵀ, m [c]×; m [c]×ᵀ, m 1]` (Featherstone eq. 2.63).
pub fn rigid_body_inertia(mass: f64, com: &Vector3, inertia_com: &Matrix3) -> Matrix6 {
    let cx = M3::skew(&V3::from_na(com));
    Sym6 { a: M3::from_na(inertia_com) + cx.matmul(&cx.transpose()) * mass, b: cx * mass, c: M3::IDENTITY * mass }
        .to_na()
}

/// Solves `A x = b` for a symmetric positive-definite 6×6 `A` by Cholesky factorisation.
///
/// Returns `None` when `A` is not positive definite (a pivot ≤ 0 or not finite). No allocation.
pub fn solve_spd6(a: &Matrix6, b: &Vector6) -> Option<Vector6> {
    Sym6::from_na(a).solve(&SV::from_na(b)).map(SV::to_na)
}

#[cfg(test)]
mod tests {
    use super::kernel::Rigid;
    use super::*;

    fn sample_transform() -> Transform {
        let rot = axis_angle_rotation(&Vector3::new(1.0, 2.0, -0.5).normalize(), 0.7);
        Transform::from_pose(&rot, &Vector3::new(0.3, -1.2, 0.8))
    }

    fn sample_inertia() -> Matrix6 {
        rigid_body_inertia(
            2.5,
            &Vector3::new(0.1, 0.2, -0.3),
            &Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.3),
        )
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
        assert!((id.rotation() - Matrix3::identity()).norm() < 1e-14);
        assert!(id.translation().norm() < 1e-14);
        let y = Transform::from_pose(&axis_angle_rotation(&Vector3::z(), -0.4), &Vector3::new(0.0, 0.5, 0.1));
        let m = Vector6::new(0.3, 0.2, 0.1, -1.0, 0.5, 2.0);
        let composed = y.compose(&x).apply_motion(&m);
        assert!((composed - y.apply_motion(&x.apply_motion(&m))).norm() < 1e-14);
    }

    #[test]
    fn inertia_congruence_matches_the_matrix_product() {
        let x = sample_transform();
        let inertia = sample_inertia();
        let xm = x.to_motion_matrix();
        let expected = xm.transpose() * inertia * xm;
        assert!((x.inertia_to_parent(&inertia) - expected).norm() < 1e-13);
    }

    #[test]
    fn structured_rigid_inertia_matches_the_matrix_congruence() {
        let x = sample_transform();
        let matrix = sample_inertia();
        let rigid = Rigid::from_sym(&Sym6::from_na(&matrix));
        assert!((rigid.to_sym().to_na() - matrix).norm() < 1e-15);
        assert!((x.rigid_to_parent(&rigid).to_sym().to_na() - x.inertia_to_parent(&matrix)).norm() < 1e-13);
        let v = Vector6::new(0.3, -0.2, 0.5, 1.0, -0.7, 0.4);
        assert!((rigid.mul(&SV::from_na(&v)).to_na() - matrix * v).norm() < 1e-14);
        assert!((Sym6::from_na(&matrix).mul(&SV::from_na(&v)).to_na() - matrix * v).norm() < 1e-14);
        let axis = Vector3::new(0.0, 0.6, 0.8);
        let s = spatial(&axis, &Vector3::zeros());
        assert!((rigid.mul_axis(&V3::from_na(&axis)).to_na() - matrix * s).norm() < 1e-14);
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
        let inertia = sample_inertia();
        let b = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let x = solve_spd6(&inertia, &b).expect("a rigid-body inertia is positive definite");
        assert!((inertia * x - b).norm() < 1e-12);
        assert!(solve_spd6(&-inertia, &b).is_none());
    }

    #[test]
    fn kernel_and_nalgebra_agree_on_rotations_and_skews() {
        let a = Vector3::new(0.3, -0.8, 0.5);
        let r = axis_angle_rotation(&a.normalize(), 1.3);
        let v = Vector3::new(-1.0, 0.2, 0.7);
        assert!((M3::from_na(&r).mul_v(&V3::from_na(&v)).to_na() - r * v).norm() < 1e-15);
        assert!((M3::from_na(&r).tr_mul_v(&V3::from_na(&v)).to_na() - r.transpose() * v).norm() < 1e-15);
        assert!((skew(&a) * v - a.cross(&v)).norm() < 1e-15);
        let m2 = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0);
        assert!((M3::from_na(&r).matmul(&M3::from_na(&m2)).to_na() - r * m2).norm() < 1e-14);
        assert!((M3::from_na(&r).tr_mul(&M3::from_na(&m2)).to_na() - r.transpose() * m2).norm() < 1e-14);
    }
}
