//! A free-floating system (no base PD, no disturbance, no gravity) conserves its total momentum under
//! any joint torques, and its kinetic energy when the torques are zero.

mod common;

use plant::Plant;
use plant::config::PlantConfig;
use plant::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use plant::state::State;

const PERIOD_S: f64 = 1e-3;
const STEPS: usize = 10_000; // 10 s

/// A moving start: the base drifts and tumbles, every joint turns.
fn moving_start() -> State<6> {
    State {
        base_position: Vector3::new(0.5, -0.3, 0.2),
        base_orientation: UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.4)),
        base_velocity: Vector6::new(0.02, -0.03, 0.05, 0.1, 0.05, -0.08),
        q: JointVector::from([0.3, -0.5, 0.8, 0.1, -0.4, 0.6]),
        qd: JointVector::from([0.2, -0.3, 0.25, 0.5, -0.4, 0.3]),
    }
}

fn free_floating_plant(substeps: u32) -> Plant<6> {
    let config = PlantConfig { substeps, ..PlantConfig::free_floating() };
    let mut plant = Plant::new(common::space_arm(), &config).expect("valid configuration");
    plant.set_state(moving_start()).expect("finite state");
    plant
}

fn relative_change(now: &Vector3, start: &Vector3) -> f64 {
    (now - start).norm() / start.norm()
}

#[test]
fn total_momentum_stays_constant_under_joint_torques_for_ten_seconds() {
    let mut plant = free_floating_plant(2);
    let start = plant.total_momentum();
    assert!(start.linear.norm() > 1.0 && start.angular.norm() > 1.0, "the test needs momentum to conserve");
    let (mut worst_linear, mut worst_angular) = (0.0f64, 0.0f64);
    for k in 0..STEPS {
        let t = k as f64 * PERIOD_S;
        // Torques that change every period (zero-order hold), of a few N m on 10 kg m² joints.
        let torque: [f64; 6] = std::array::from_fn(|j| 3.0 * (0.7 * t + j as f64).sin());
        plant.step(&torque, t, PERIOD_S).expect("finite step");
        if k % 10 == 9 {
            let h = plant.total_momentum();
            worst_linear = worst_linear.max(relative_change(&h.linear, &start.linear));
            worst_angular = worst_angular.max(relative_change(&h.angular, &start.angular));
        }
    }
    println!("relative momentum change over 10 s: linear {worst_linear:.2e}, angular {worst_angular:.2e}");
    assert!(worst_linear <= 1e-9, "linear momentum drifted by {worst_linear:e}");
    assert!(worst_angular <= 1e-9, "angular momentum drifted by {worst_angular:e}");
    // The torques did work: the arm's energy changed, so the momentum test was not trivial.
    let mut reference = free_floating_plant(2);
    for k in 0..STEPS {
        reference.step(&[0.0; 6], k as f64 * PERIOD_S, PERIOD_S).expect("finite step");
    }
    assert!((plant.state().q - reference.state().q).amax() > 0.5);
}

#[test]
fn kinetic_energy_stays_constant_with_zero_torques_for_ten_seconds() {
    let mut plant = free_floating_plant(2);
    let start = plant.kinetic_energy();
    let mut worst = 0.0f64;
    for k in 0..STEPS {
        plant.step(&[0.0; 6], k as f64 * PERIOD_S, PERIOD_S).expect("finite step");
        if k % 10 == 9 {
            worst = worst.max(((plant.kinetic_energy() - start) / start).abs());
        }
    }
    println!("relative kinetic-energy change over 10 s: {worst:.2e}");
    assert!(worst <= 1e-8, "kinetic energy drifted by {worst:e}");
}

#[test]
fn an_external_base_torque_does_change_the_momentum() {
    // Negative control: the base PD is an external torque, so angular momentum must not be conserved.
    let config = PlantConfig { substeps: 1, disturbance: false, ..PlantConfig::default() };
    let mut plant = Plant::new(common::space_arm(), &config).expect("valid configuration");
    let start_state = State { base_orientation: UnitQuaternion::identity(), ..moving_start() };
    plant.set_state(start_state).expect("finite state");
    let start = plant.total_momentum();
    for k in 0..1000 {
        plant.step(&[1.0; 6], k as f64 * PERIOD_S, PERIOD_S).expect("finite step");
    }
    assert!(relative_change(&plant.total_momentum().angular, &start.angular) > 1e-3);
    // A force-free base keeps its linear momentum even with the PD on (the PD is a pure torque).
    assert!(relative_change(&plant.total_momentum().linear, &start.linear) < 1e-9);
}
