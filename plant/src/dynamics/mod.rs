//! Featherstone's rigid-body algorithms for a serial arm on a floating (or fixed) base.
//!
//! All of them take an [`ArmModel`] and a [`State`], work
//! in body coordinates (each body's own frame, base quantities in the base frame), use fixed-size
//! arrays only and never allocate, so each may be called in a 1 kHz loop.
//!
//! The equation of motion they describe (the paper's eq. 1, with the armature `A` on the joint diagonal):
//! `M(q) a + b(q, ν) = Q`, where `a = [ν̇_b; q̈]`, `b` = Coriolis, centrifugal and gravity terms and
//! `Q = [f_b; τ]` the applied generalized force.
//!
//! - [`aba`]: forward dynamics `a = M⁻¹ (Q − b)` in O(N), the one the integrator calls;
//! - [`crba`]: the mass matrix `M` in blocks;
//! - [`rnea`] / [`rnea_bias`]: inverse dynamics `Q = M a + b` and the bias `b`;
//! - [`momentum`] and [`kinetic_energy`]: the conserved quantities of a free-floating system.

mod aba;
mod crba;
mod energy;
mod rnea;

pub use aba::aba;
pub use crba::{MassMatrix, crba};
pub use energy::{Momentum, kinetic_energy, momentum};
pub use rnea::{rnea, rnea_bias};

use crate::math::kernel::{SV, V3};
use crate::model::ArmModel;
use crate::state::State;

/// Spatial acceleration of gravity in base coordinates, `a_g = [0; ᵇR_w g]` (m/s²).
///
/// Uniform gravity is equivalent to accelerating the whole world by `−g`: the algorithms start from a
/// fictitious base acceleration `a'_0 = a_0 − a_g` and are then free of gravity (Featherstone §5.3).
#[inline]
pub(crate) fn gravity_in_base<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> SV {
    if model.gravity == crate::math::Vector3::zeros() {
        return SV::ZERO;
    }
    SV { ang: V3::ZERO, lin: V3::from_na(&state.base_orientation.inverse_transform_vector(&model.gravity)) }
}
