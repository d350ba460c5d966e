//! Recursive Newton–Euler algorithm: inverse dynamics and the bias force.

use crate::math::{Transform, Vector3, Vector6, cross_force, cross_motion, spatial};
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
    let (v0, a0) = if floating { (state.base_velocity, accel.base - a_g) } else { (Vector6::zeros(), -a_g) };

    let mut xs = [Transform::identity(); N];
    let mut f = [Vector6::zeros(); N];
    let mut v_parent = v0;
    let mut a_parent = a0;
    for i in 0..N {
        let joint = &model.joints[i];
        xs[i] = joint.transform(state.q[i]);
        let vj = spatial(&(joint.axis * state.qd[i]), &Vector3::zeros());
        let v = xs[i].apply_motion(&v_parent) + vj;
        let a = xs[i].apply_motion(&a_parent)
            + spatial(&(joint.axis * accel.joints[i]), &Vector3::zeros())
            + cross_motion(&v, &vj);
        f[i] = joint.inertia * a + cross_force(&v, &(joint.inertia * v));
        v_parent = v;
        a_parent = a;
    }

    let mut out = GeneralizedForce::zeros();
    out.base = model.base_inertia * a0 + cross_force(&v0, &(model.base_inertia * v0));
    for i in (0..N).rev() {
        let joint = &model.joints[i];
        out.joints[i] = joint.axis.dot(&f[i].fixed_rows::<3>(0)) + joint.armature * accel.joints[i];
        let to_parent = xs[i].transpose_apply_force(&f[i]);
        if i > 0 {
            f[i - 1] += to_parent;
        } else {
            out.base += to_parent;
        }
    }
    out
}

/// The bias force `b(q, ν) = C(q, ν) ν + g(q)`: [`rnea`] with zero acceleration.
///
/// It is the generalized force (base wrench in base coordinates, N m and N; joint torques, N m) that
/// keeps every acceleration at zero. Without gravity (the default) it is the Coriolis and centrifugal
/// term alone. Real-time: O(N), no allocation.
pub fn rnea_bias<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> GeneralizedForce<N> {
    rnea(model, state, &GeneralizedAcceleration::zeros())
}
