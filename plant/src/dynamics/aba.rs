//! Articulated-body algorithm (forward dynamics) for a floating or fixed base.

use crate::math::kernel::{SV, Sym6, joint_array, joint_vector};
use crate::math::{Transform, Vector6};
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
///   the base's true acceleration is `a₀ = a'₀ + a_g` (`a_g = [0; ᵇR_w g]`, gravity in base axes).
///
/// Units: `Q.base` is a wrench `[n; f]` (N m, N) in base coordinates about the base origin, `Q.joints`
/// torques (N m). Result: base spatial acceleration in base coordinates (rad/s², m/s²), equal to the
/// time derivative of [`State::base_velocity`]'s components; joint accelerations (rad/s²). For a fixed
/// base the base acceleration is zero and `Q.base` is ignored.
///
/// Real-time: O(N), no allocation, no locks. If the articulated base inertia is not positive definite
/// (impossible for a model that loaded, but possible for a non-finite state) the base result is NaN.
pub fn aba<const N: usize>(
    model: &ArmModel<N>,
    state: &State<N>,
    force: &GeneralizedForce<N>,
) -> GeneralizedAcceleration<N> {
    let floating = model.base_kind == BaseKind::Floating;
    let a_g = gravity_in_base(model, state);
    let v0 = if floating { SV::from_na(&state.base_velocity) } else { SV::ZERO };
    let q = joint_array(&state.q);
    let qd = joint_array(&state.qd);
    let tau = joint_array(&force.joints);

    let mut xs = [Transform::IDENTITY; N];
    let mut c = [SV::ZERO; N];
    let mut pa = [SV::ZERO; N];

    let mut v_parent = v0;
    for i in 0..N {
        let joint = &model.joints[i];
        xs[i] = joint.transform(q[i]);
        let vj = SV::angular(joint.axis * qd[i]);
        let v = xs[i].motion(&v_parent) + vj;
        c[i] = v.cross_motion(&vj);
        pa[i] = v.cross_force(&joint.rigid.mul(&v));
        v_parent = v;
    }

    // Inward pass. In a chain each body has one child, so the child's articulated contribution is
    // carried in one variable instead of an array of 6×6 inertias.
    let mut u_vec = [SV::ZERO; N];
    let mut d_inv = [0.0; N];
    let mut u = [0.0; N];
    let mut carry_inertia = Sym6::ZERO;
    let mut carry_force = SV::ZERO;
    for i in (0..N).rev() {
        let joint = &model.joints[i];
        let axis = &joint.axis;
        let ia = joint.inertia + carry_inertia;
        let pa_i = pa[i] + carry_force;
        let ui = ia.mul_axis(axis);
        let inv = 1.0 / (axis.dot(&ui.ang) + joint.armature);
        let us = tau[i] - axis.dot(&pa_i.ang);
        u_vec[i] = ui;
        d_inv[i] = inv;
        u[i] = us;
        let ia_art = ia.sub_outer(&ui, inv);
        let pa_art = pa_i + ia_art.mul(&c[i]) + ui * (us * inv);
        carry_inertia = xs[i].sym_to_parent(&ia_art);
        carry_force = xs[i].tr_force(&pa_art);
    }
    let ia0 = model.base_inertia + carry_inertia;
    let pa0 = v0.cross_force(&model.base_rigid.mul(&v0)) - SV::from_na(&force.base) + carry_force;

    let a0_prime = if floating {
        match ia0.solve(&pa0) {
            Some(x) => -x,
            None => SV::from_na(&Vector6::repeat(f64::NAN)),
        }
    } else {
        -a_g
    };

    let mut qdd = [0.0; N];
    let mut a_parent = a0_prime;
    for i in 0..N {
        let a = xs[i].motion(&a_parent) + c[i];
        qdd[i] = (u[i] - u_vec[i].dot(&a)) * d_inv[i];
        a_parent = a + SV::angular(model.joints[i].axis * qdd[i]);
    }
    GeneralizedAcceleration {
        base: if floating { (a0_prime + a_g).to_na() } else { Vector6::zeros() },
        joints: joint_vector(qdd),
    }
}
