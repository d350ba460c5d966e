//! Identities between the algorithms over many random states: CRBA's matrix is symmetric positive
//! definite, `M · ABA(τ) + bias = τ`, RNEA inverts ABA, and energy and momentum agree with `M`.

mod common;

use nalgebra::DMatrix;
use plant::dynamics::{aba, crba, kinetic_energy, momentum, rnea, rnea_bias};
use plant::math::{Vector3, Vector6};
use plant::model::{ArmModel, BaseKind, ModelLoader};
use plant::state::{GeneralizedForce, State};

const STATES: usize = 200;

fn full_matrix<const N: usize>(m: &plant::dynamics::MassMatrix<N>) -> DMatrix<f64> {
    DMatrix::from_fn(6 + N, 6 + N, |r, c| m.get(r, c).expect("index in range"))
}

fn relative_residual<const N: usize>(lhs: &GeneralizedForce<N>, rhs: &GeneralizedForce<N>, scale: f64) -> f64 {
    (*lhs - *rhs).max_abs() / scale
}

#[test]
fn the_mass_matrix_is_symmetric_positive_definite_at_random_states() {
    let model = common::space_arm();
    let mut rng = common::XorShift::new(1);
    for k in 0..STATES {
        let state: State<6> = common::random_state(&mut rng);
        let m = full_matrix(&crba(&model, &state.q));
        let asymmetry = (&m - m.transpose()).amax() / m.amax();
        assert!(asymmetry <= 1e-14, "state {k}: asymmetry {asymmetry:e}");
        let eigen = m.clone().symmetric_eigen();
        let min = eigen.eigenvalues.min();
        assert!(min > 0.0, "state {k}: smallest eigenvalue {min}");
        assert!(m.clone().cholesky().is_some(), "state {k}: Cholesky failed");
    }
}

#[test]
fn mass_matrix_times_aba_plus_bias_gives_back_the_applied_force() {
    let model = common::space_arm();
    let mut rng = common::XorShift::new(2);
    let mut worst = 0.0f64;
    for k in 0..STATES {
        let state: State<6> = common::random_state(&mut rng);
        let tau: GeneralizedForce<6> = common::random_force(&mut rng);
        let a = aba(&model, &state, &tau);
        let m = crba(&model, &state.q);
        let b = rnea_bias(&model, &state);
        let lhs = m.mul(&a) + b;
        let scale = tau.max_abs().max(b.max_abs()).max(m.mul(&a).max_abs());
        let residual = relative_residual(&lhs, &tau, scale);
        worst = worst.max(residual);
        assert!(residual <= 1e-10, "state {k}: relative residual {residual:e}");
    }
    println!("worst relative residual of M a + b = tau over {STATES} states: {worst:.2e}");
}

#[test]
fn rnea_of_the_aba_acceleration_gives_back_the_applied_force_with_gravity_on() {
    let model = common::space_arm().with_gravity(Vector3::new(0.3, -1.0, -9.81));
    let mut rng = common::XorShift::new(3);
    for k in 0..STATES {
        let state: State<6> = common::random_state(&mut rng);
        let tau: GeneralizedForce<6> = common::random_force(&mut rng);
        let back = rnea(&model, &state, &aba(&model, &state, &tau));
        let residual = relative_residual(&back, &tau, tau.max_abs().max(back.max_abs()));
        assert!(residual <= 1e-10, "state {k}: relative residual {residual:e}");
    }
}

#[test]
fn a_fixed_base_satisfies_the_joint_rows_of_the_same_identity() {
    let model: ArmModel<6> = ModelLoader::new()
        .base(BaseKind::Fixed)
        .load_file(common::space_arm_path())
        .expect("the space arm loads with a fixed base");
    let mut rng = common::XorShift::new(4);
    for k in 0..STATES {
        let mut state: State<6> = common::random_state(&mut rng);
        state.base_velocity = Vector6::zeros();
        let tau: GeneralizedForce<6> = common::random_force(&mut rng);
        let a = aba(&model, &state, &tau);
        assert_eq!(a.base, Vector6::zeros(), "a fixed base does not accelerate");
        let m = crba(&model, &state.q);
        let b = rnea_bias(&model, &state);
        let lhs = m.joints * a.joints + b.joints;
        let residual = (lhs - tau.joints).amax() / tau.joints.amax().max(b.joints.amax());
        assert!(residual <= 1e-10, "state {k}: relative residual {residual:e}");
    }
}

#[test]
fn kinetic_energy_and_momentum_agree_with_the_mass_matrix() {
    let model = common::space_arm();
    let mut rng = common::XorShift::new(5);
    for k in 0..STATES {
        let state: State<6> = common::random_state(&mut rng);
        let m = crba(&model, &state.q);
        let from_matrix = m.kinetic_energy(&state.base_velocity, &state.qd);
        let from_bodies = kinetic_energy(&model, &state);
        assert!(((from_matrix - from_bodies) / from_bodies).abs() < 1e-12, "state {k}");
        // The base rows of M ν are the system's spatial momentum in base coordinates.
        let h_base = m.base * state.base_velocity + m.coupling * state.qd;
        let r = state.base_rotation();
        let linear = r * Vector3::new(h_base[3], h_base[4], h_base[5]);
        let angular = r * Vector3::new(h_base[0], h_base[1], h_base[2]) + state.base_position.cross(&linear);
        let h = momentum(&model, &state);
        assert!((h.linear - linear).amax() < 1e-12 * linear.amax(), "state {k}");
        assert!((h.angular - angular).amax() < 1e-12 * angular.amax(), "state {k}");
    }
}

#[test]
fn the_armature_appears_on_the_joint_diagonal_only() {
    let with = common::space_arm();
    let without = with.clone().with_armature([0.0; 6]).expect("zero armature is valid");
    let mut rng = common::XorShift::new(6);
    let state: State<6> = common::random_state(&mut rng);
    let a = crba(&with, &state.q);
    let b = crba(&without, &state.q);
    assert_eq!(a.base, b.base);
    assert_eq!(a.coupling, b.coupling);
    let difference = a.joints - b.joints;
    for r in 0..6 {
        for c in 0..6 {
            let expected = if r == c { 10.0 } else { 0.0 };
            assert!((difference[(r, c)] - expected).abs() < 1e-12, "entry ({r}, {c})");
        }
    }
}
