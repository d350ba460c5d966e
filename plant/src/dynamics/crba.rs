//! Composite-rigid-body algorithm: the joint-space mass matrix of a floating-base arm.

use nalgebra::ArrayStorage;

use crate::math::kernel::{Rigid, SV, joint_array};
use crate::math::{JointVector, Matrix, Matrix6, Transform, Vector6};
use crate::model::ArmModel;
use crate::state::{GeneralizedAcceleration, GeneralizedForce};

/// The (6 + N) × (6 + N) mass matrix in the blocks of the paper's eq. (1):
/// `M = [M_b M_bm; M_bmᵀ D]`.
///
/// Rows and columns are ordered as the generalized velocity: base `[ω; v]` (base coordinates), then the
/// joints. Units: `M_b` kg m² / kg m / kg; `M_bm` kg m² (angular rows) and kg m (linear rows); `D` kg m².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrix<const N: usize> {
    /// `M_b`: the composite spatial inertia of the whole system at the base origin, base coordinates.
    pub base: Matrix6,
    /// `M_bm`: column `i` is the spatial momentum (base coordinates) per unit rate of joint `i`.
    pub coupling: Matrix<6, N>,
    /// `D`: the joint-space block, armature included on its diagonal.
    pub joints: Matrix<N, N>,
}

impl<const N: usize> MassMatrix<N> {
    /// Entry `(row, col)` of the full matrix, `0 ≤ row, col < 6 + N`; `None` outside.
    pub fn get(&self, row: usize, col: usize) -> Option<f64> {
        match (row < 6, col < 6) {
            _ if row >= 6 + N || col >= 6 + N => None,
            (true, true) => Some(self.base[(row, col)]),
            (true, false) => Some(self.coupling[(row, col - 6)]),
            (false, true) => Some(self.coupling[(col, row - 6)]),
            (false, false) => Some(self.joints[(row - 6, col - 6)]),
        }
    }

    /// The product `M a` (a generalized force: N m, N).
    pub fn mul(&self, a: &GeneralizedAcceleration<N>) -> GeneralizedForce<N> {
        GeneralizedForce {
            base: self.base * a.base + self.coupling * a.joints,
            joints: self.coupling.tr_mul(&a.base) + self.joints * a.joints,
        }
    }

    /// Kinetic energy `½ νᵀ M ν` of a generalized velocity (J): `base` `[ω; v]` (base coordinates),
    /// `joints` rates (rad/s).
    pub fn kinetic_energy(&self, base: &Vector6, joints: &JointVector<N>) -> f64 {
        let a = GeneralizedAcceleration { base: *base, joints: *joints };
        let p = self.mul(&a);
        0.5 * (base.dot(&p.base) + joints.dot(&p.joints))
    }
}

/// The mass matrix by the composite-rigid-body algorithm (Featherstone 2008, Table 6.2 and §9.4).
///
/// Composite inertias inward: `Iᶜᵢ = Iᵢ + Σ_children ʲX_ᵢᵀ Iᶜⱼ ʲX_ᵢ`, `M_b = Iᶜ₀`. For each joint `i`,
/// `F = Iᶜᵢ Sᵢ`, `Dᵢᵢ = Sᵢᵀ F + Aᵢ` (armature), then walking to the base `F ← ʲX_λᵀ F`,
/// `Dᵢⱼ = Dⱼᵢ = Sⱼᵀ F`, and finally `M_bm[:, i] = ¹X₀ᵀ F` (base coordinates). Depends on `q` only
/// (rad); base pose and velocities do not enter. For a fixed-base model only `joints` is the mass
/// matrix of the system; `base` and `coupling` are what they would be were the base free.
///
/// Real-time: O(N²), no allocation.
pub fn crba<const N: usize>(model: &ArmModel<N>, q: &JointVector<N>) -> MassMatrix<N> {
    let q = joint_array(q);
    let mut xs = [Transform::IDENTITY; N];
    // Composite inertias stay rigid-body inertias, so they move between frames in structured form.
    let mut ic = [Rigid::ZERO; N];
    for i in 0..N {
        xs[i] = model.joints[i].transform(q[i]);
        ic[i] = model.joints[i].rigid;
    }
    let mut base = model.base_rigid;
    for i in (0..N).rev() {
        let to_parent = xs[i].rigid_to_parent(&ic[i]);
        if i > 0 {
            ic[i - 1] = ic[i - 1].add(&to_parent);
        } else {
            base = base.add(&to_parent);
        }
    }

    // Column-major storage: coupling[i] is column i (6 rows), joints[i][j] is row j of column i.
    let mut coupling = [[0.0; 6]; N];
    let mut joints = [[0.0; N]; N];
    for i in 0..N {
        let axis = &model.joints[i].axis;
        let mut f: SV = ic[i].mul_axis(axis);
        joints[i][i] = axis.dot(&f.ang) + model.joints[i].armature;
        let mut j = i;
        while j > 0 {
            f = xs[j].tr_force(&f);
            j -= 1;
            let hij = model.joints[j].axis.dot(&f.ang);
            joints[i][j] = hij;
            joints[j][i] = hij;
        }
        f = xs[0].tr_force(&f);
        let (a, l) = (f.ang.0, f.lin.0);
        coupling[i] = [a[0], a[1], a[2], l[0], l[1], l[2]];
    }
    MassMatrix {
        base: base.to_sym().to_na(),
        coupling: Matrix::<6, N>::from_array_storage(ArrayStorage(coupling)),
        joints: Matrix::<N, N>::from_array_storage(ArrayStorage(joints)),
    }
}
