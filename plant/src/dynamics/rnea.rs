//! Recursive Newton–Euler algorithm: inverse dynamics and the bias force.

use crate::math::Transform;
use crate::math::kernel::{SV, joint_array, joint_vector};
use crate::model::{ArmModel, BaseKind};
use crate::state::{GeneralizedAcceleration, GeneralizedForce, State};

use super::gravity_in_base;

/// Inverse dynamics by the recursive Newton–Euler algorithm: `Q = M(q) a + b(q, ν)`
/// (Featherstone 2008, Table 5.1, with a floating base as body 0).
///
/// Outward, in body coordinates: `vᵢ = ⁱX_λ v_λ + Sᵢ q̇ᵢ`, `a'ᵢ = ⁱX_λ a'_λ + Sᵢ q̈ᵢ + vᵢ ×ₘ Sᵢ q̇ᵢ`
/// starting from `a'₀ = a₀ − a_g` (gravity as a fictitious base acceleration), and
/// `fᵢ = Iᵢ a'ᵢ + vᵢ ×* Iᵢ vᵢ`. Inward: `τᵢ = Sᵢᵀ fᵢ + Aᵢ q̈ᵢ` (armature), `f_λ += ⁱX_λᵀ fᵢ`; the base
/// wrench is `f₀ = I₀ a'₀ + v₀ ×* I₀ v₀ + Σ children`.
///
/// Units: `accel.base` base spatial acceleration (rad/s², m/s², base coordinates) as returned by
/// [`aba`](super::aba), `accel.joints` rad/s². Result: base wrench `[n; f]` (N m, N) about the base
/// origin in base coordinates, joint torques (N m). For a fixed base, `accel.base` and the base
/// velocity are taken as zero and the result's `base` is the wrench the weld must supply.
///
/// Real-time: O(N), no allocation.
pub fn rnea<const N: usize>(
    model: &ArmModel<N>,
    state: &State<N>,
    accel: &GeneralizedAcceleration<N>,
) -> GeneralizedForce<N> {
    let floating = model.base_kind == BaseKind::Floating;
    let a_g = gravity_in_base(model, state);
    let (v0, a0) =
        if floating { (SV::from_na(&state.base_velocity), SV::from_na(&accel.base) - a_g) } else { (SV::ZERO, -a_g) };
    let q = joint_array(&state.q);
    let qd = joint_array(&state.qd);
    let qdd = joint_array(&accel.joints);

    let mut xs = [Transform::IDENTITY; N];
    let mut f = [SV::ZERO; N];
    let mut v_parent = v0;
    let mut a_parent = a0;
    for i in 0..N {
        let joint = &model.joints[i];
        xs[i] = joint.transform(q[i]);
        let vj = SV::angular(joint.axis * qd[i]);
        let v = xs[i].motion(&v_parent) + vj;
        let a = xs[i].motion(&a_parent) + SV::angular(joint.axis * qdd[i]) + v.cross_motion(&vj);
        f[i] = joint.rigid.mul(&a) + v.cross_force(&joint.rigid.mul(&v));
        v_parent = v;
        a_parent = a;
    }

    let mut base = model.base_rigid.mul(&a0) + v0.cross_force(&model.base_rigid.mul(&v0));
    let mut tau = [0.0; N];
    for i in (0..N).rev() {
        let joint = &model.joints[i];
        tau[i] = joint.axis.dot(&f[i].ang) + joint.armature * qdd[i];
        let to_parent = xs[i].tr_force(&f[i]);
        if i > 0 {
            f[i - 1] += to_parent;
        } else {
            base += to_parent;
        }
    }
    GeneralizedForce { base: base.to_na(), joints: joint_vector(tau) }
}

/// The bias force `b(q, ν) = C(q, ν) ν + g(q)`: [`rnea`] with zero acceleration.
///
/// It is the generalized force (base wrench in base coordinates, N m and N; joint torques, N m) that
/// keeps every acceleration at zero. Without gravity (the default) it is the Coriolis and centrifugal
/// term alone. Real-time: O(N), no allocation.
pub fn rnea_bias<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> GeneralizedForce<N> {
    rnea(model, state, &GeneralizedAcceleration::zeros())
}
