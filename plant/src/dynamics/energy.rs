//! Total momentum and kinetic energy: what a free-floating system conserves.

use crate::math::kernel::{SV, joint_array};
use crate::math::{Transform, Vector3, Vector6};
use crate::model::{ArmModel, BaseKind};
use crate::state::State;

/// Total momentum of all bodies, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    /// Linear momentum `Σ mᵢ ṗ_cᵢ` (kg m/s), world coordinates.
    pub linear: Vector3,
    /// Angular momentum about the world origin (kg m²/s), world coordinates.
    pub angular: Vector3,
}

/// Total spatial momentum `h = Σᵢ ⁰Xᵢᵀ Iᵢ vᵢ` of all bodies, moved to the world frame.
///
/// Each body's momentum `Iᵢ vᵢ` (body coordinates) is carried inwards like a force
/// (`h_λ += ⁱX_λᵀ hᵢ`) to the base, then to the world with `ʷX*_b`: `L_w = R L_b + p × (R P_b)`,
/// `P_w = R P_b`, where `R` is base-to-world and `p` the base position (m). The armature adds no
/// momentum: as a reflected inertia it only appears on the joint diagonal of the mass matrix, never in
/// the base rows. With no external force and no gravity this is constant in time.
pub fn momentum<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> Momentum {
    let v0 = base_velocity(model, state);
    let q = joint_array(&state.q);
    let qd = joint_array(&state.qd);
    let mut xs = [Transform::IDENTITY; N];
    let mut h = [SV::ZERO; N];
    let mut v_parent = v0;
    for i in 0..N {
        let joint = &model.joints[i];
        xs[i] = joint.transform(q[i]);
        let v = xs[i].motion(&v_parent) + SV::angular(joint.axis * qd[i]);
        h[i] = joint.rigid.mul(&v);
        v_parent = v;
    }
    let mut h_base = model.base_rigid.mul(&v0);
    for i in (0..N).rev() {
        let to_parent = xs[i].tr_force(&h[i]);
        if i > 0 {
            h[i - 1] += to_parent;
        } else {
            h_base += to_parent;
        }
    }
    // ʷX_b has E = ᵇR_w = Rᵀ and r = p; its transpose carries a force from base to world coordinates.
    let base_in_world = Transform::new(&state.base_rotation().transpose(), &state.base_position);
    let h_world = base_in_world.tr_force(&h_base);
    Momentum { linear: h_world.lin.to_na(), angular: h_world.ang.to_na() }
}

/// Kinetic energy `T = ½ Σᵢ vᵢᵀ Iᵢ vᵢ + ½ Σᵢ Aᵢ q̇ᵢ²` (J), equal to `½ νᵀ M ν` with the armature `Aᵢ`.
///
/// Body velocities `vᵢ` in body coordinates from the outward recursion `vᵢ = ⁱX_λ v_λ + Sᵢ q̇ᵢ`.
/// With zero applied forces and no gravity this is constant in time.
pub fn kinetic_energy<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> f64 {
    let v0 = base_velocity(model, state);
    let q = joint_array(&state.q);
    let qd = joint_array(&state.qd);
    let mut twice_t = v0.dot(&model.base_rigid.mul(&v0));
    let mut v_parent = v0;
    for i in 0..N {
        let joint = &model.joints[i];
        let v = joint.transform(q[i]).motion(&v_parent) + SV::angular(joint.axis * qd[i]);
        twice_t += v.dot(&joint.rigid.mul(&v)) + joint.armature * qd[i] * qd[i];
        v_parent = v;
    }
    0.5 * twice_t
}

fn base_velocity<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> SV {
    match model.base_kind {
        BaseKind::Floating => SV::from_na(&state.base_velocity),
        BaseKind::Fixed => SV::from_na(&Vector6::zeros()),
    }
}
