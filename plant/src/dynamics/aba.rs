//! Articulated-body algorithm (forward dynamics) for a floating or fixed base.

use crate::math::{Matrix6, Transform, Vector3, Vector6, cross_force, cross_motion, solve_spd6, spatial};
use crate::model::{ArmModel, BaseKind};
use crate::state::{GeneralizedAcceleration, GeneralizedForce, State};

use super::gravity_in_base;

/// Forward dynamics by the articulated-body algorithm: `a = M(q)⁻¹ (Q − b(q, ν))`.
///
/// Floating base: Featherstone, *Rigid Body Dynamics Algorithms* (2008), Table 9.6. In body coordinates,
/// with `Sᵢ = [aᵢ; 0]` the revolute joint's motion subspace (`aᵢ` unit axis) and `Aᵢ` its armature:
/// - outward: `vᵢ = ⁱX_λ v_λ + Sᵢ q̇ᵢ`, `cᵢ = vᵢ ×ₘ Sᵢ q̇ᵢ`, `Iᴬᵢ = Iᵢ`, `pᴬᵢ = vᵢ ×* Iᵢ vᵢ`
///   (base: `pᴬ₀ = v₀ ×* I₀ v₀ − f_b`);
/// - inward: `Uᵢ = Iᴬᵢ Sᵢ`, `Dᵢ = Sᵢᵀ Uᵢ + Aᵢ` (the armature enters here), `uᵢ = τᵢ − Sᵢᵀ pᴬᵢ`,
///   `Iᵃ = Iᴬᵢ − Uᵢ Uᵢᵀ / Dᵢ`, `pᵃ = pᴬᵢ + Iᵃ cᵢ + Uᵢ uᵢ / Dᵢ`,
///   `Iᴬ_λ += ⁱX_λᵀ Iᵃ ⁱX_λ`, `pᴬ_λ += ⁱX_λᵀ pᵃ`;
/// - base: `a'₀ = −(Iᴬ₀)⁻¹ pᴬ₀` (fixed base: `a'₀ = −a_g`);
/// - outward: `a'ᵢ = ⁱX_λ a'_λ + cᵢ`, `q̈ᵢ = (uᵢ − Uᵢᵀ a'ᵢ) / Dᵢ`, `a'ᵢ += Sᵢ q̈ᵢ`;
///   the base's true acceleration is `a₀ = a'₀ + a_g` (gravity, see `gravity_in_base`).
///
/// Units: `Q.base` is a wrench `[n; f]` (N m, N) in base coordinates about the base origin, `Q.joints`
/// torques (N m). Result: base spatial acceleration in base coordinates (rad/s², m/s²), equal to the
/// time derivative of [`State::base_velocity`]'s components; joint accelerations (rad/s²). For a fixed
/// base the base acceleration is zero and `Q.base` is ignored.
///
/// Real-time: O(N), no allocation, no locks. If the articulated base inertia is not positive definite
/// (impossible for a model that loaded, but possible for a non-finite state) the result is NaN.
pub fn aba<const N: usize>(
    model: &ArmModel<N>,
    state: &State<N>,
    force: &GeneralizedForce<N>,
) -> GeneralizedAcceleration<N> {
    let floating = model.base_kind == BaseKind::Floating;
    let a_g = gravity_in_base(model, state);
    let v0 = if floating { state.base_velocity } else { Vector6::zeros() };

    let mut xs = [Transform::identity(); N];
    let mut c = [Vector6::zeros(); N];
    let mut ia = [Matrix6::zeros(); N];
    let mut pa = [Vector6::zeros(); N];

    let mut v_parent = v0;
    for i in 0..N {
        let joint = &model.joints[i];
        xs[i] = joint.transform(state.q[i]);
        let vj = spatial(&(joint.axis * state.qd[i]), &Vector3::zeros());
        let v = xs[i].apply_motion(&v_parent) + vj;
        c[i] = cross_motion(&v, &vj);
        ia[i] = joint.inertia;
        pa[i] = cross_force(&v, &(joint.inertia * v));
        v_parent = v;
    }

    let mut ia0 = model.base_inertia;
    let mut pa0 = cross_force(&v0, &(model.base_inertia * v0)) - force.base;

    let mut u_vec = [Vector6::zeros(); N];
    let mut d_inv = [0.0; N];
    let mut u = [0.0; N];
    for i in (0..N).rev() {
        let joint = &model.joints[i];
        let axis = &joint.axis;
        // Uᵢ = Iᴬᵢ Sᵢ: only the angular columns of Iᴬ meet a revolute S.
        let ui = ia[i].fixed_columns::<3>(0) * axis;
        let di = axis.dot(&ui.fixed_rows::<3>(0)) + joint.armature;
        let inv = 1.0 / di;
        let us = force.joints[i] - axis.dot(&pa[i].fixed_rows::<3>(0));
        u_vec[i] = ui;
        d_inv[i] = inv;
        u[i] = us;
        let ia_art = ia[i] - ui * ui.transpose() * inv;
        let pa_art = pa[i] + ia_art * c[i] + ui * (us * inv);
        let to_parent_inertia = xs[i].inertia_to_parent(&ia_art);
        let to_parent_force = xs[i].transpose_apply_force(&pa_art);
        if i > 0 {
            ia[i - 1] += to_parent_inertia;
            pa[i - 1] += to_parent_force;
        } else {
            ia0 += to_parent_inertia;
            pa0 += to_parent_force;
        }
    }

    let a0_prime = if floating {
        match solve_spd6(&ia0, &pa0) {
            Some(x) => -x,
            None => Vector6::repeat(f64::NAN),
        }
    } else {
        -a_g
    };

    let mut out = GeneralizedAcceleration::zeros();
    let mut a_parent = a0_prime;
    for i in 0..N {
        let joint = &model.joints[i];
        let a = xs[i].apply_motion(&a_parent) + c[i];
        let qdd = (u[i] - u_vec[i].dot(&a)) * d_inv[i];
        out.joints[i] = qdd;
        a_parent = a + spatial(&(joint.axis * qdd), &Vector3::zeros());
    }
    if floating {
        out.base = a0_prime + a_g;
    }
    out
}
