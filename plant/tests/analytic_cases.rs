//! Cases with a closed-form answer: a bar on a hinge (with armature, with and without gravity), and one
//! system written two ways (skewed joint axis vs rotated joint frame).

mod common;

use plant::Plant;
use plant::config::PlantConfig;
use plant::dynamics::{aba, crba};
use plant::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use plant::model::{ArmModel, BaseKind, ModelLoader};
use plant::state::{GeneralizedForce, State};

/// Inertia of the bar about the hinge and the hinge's armature (kg m²), from tests/data/single_link.urdf.
const BAR_INERTIA: f64 = 0.16686666666666666 + 2.0 * 0.5 * 0.5;
const BAR_ARMATURE: f64 = 0.5;

fn single_link() -> ArmModel<1> {
    ModelLoader::new()
        .base(BaseKind::Fixed)
        .load_file(common::test_data("single_link.urdf"))
        .expect("single_link.urdf loads with a fixed base")
}

fn quiet_config() -> PlantConfig {
    PlantConfig { substeps: 1, ..PlantConfig::free_floating() }
}

#[test]
fn a_fixed_base_link_with_armature_under_constant_torque_follows_tau_t_squared_over_two_i() {
    let model = single_link();
    assert_eq!(model.armature(), [BAR_ARMATURE]);
    let mut plant = Plant::new(model, &quiet_config()).expect("valid configuration");
    let (tau, h, steps) = (0.8, 1e-3, 2000);
    for k in 0..steps {
        plant.step(&[tau], k as f64 * h, h).expect("finite step");
    }
    let t = steps as f64 * h;
    let expected = tau * t * t / (2.0 * (BAR_INERTIA + BAR_ARMATURE));
    let got = plant.joint_angles()[0];
    assert!(((got - expected) / expected).abs() < 1e-12, "theta({t}) = {got}, expected {expected}");
    let expected_rate = tau * t / (BAR_INERTIA + BAR_ARMATURE);
    assert!(((plant.state().qd[0] - expected_rate) / expected_rate).abs() < 1e-12);
    // Without the armature the same torque would have turned the bar 1.75 times as far.
    let without = tau * t * t / (2.0 * BAR_INERTIA);
    assert!((got - without).abs() > 0.1 * without);
}

#[test]
fn with_gravity_on_the_bar_swings_with_the_pendulum_period() {
    let g = 9.81;
    let model = single_link();
    let config = PlantConfig { gravity_mps2: [0.0, 0.0, -g], ..quiet_config() };
    let mut plant = Plant::new(model, &config).expect("valid configuration");
    let theta0 = 0.01;
    plant.set_state(State { q: JointVector::<1>::new(theta0), ..State::default() }).expect("finite state");
    let h = 1e-3;
    // Times of downward zero crossings of θ, by linear interpolation.
    let mut crossings = Vec::new();
    let mut previous = theta0;
    for k in 0..8000 {
        plant.step(&[0.0], k as f64 * h, h).expect("finite step");
        let theta = plant.joint_angles()[0];
        if previous > 0.0 && theta <= 0.0 {
            crossings.push((k as f64 + previous / (previous - theta)) * h);
        }
        previous = theta;
    }
    assert!(crossings.len() >= 3, "the bar must swing: {crossings:?}");
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let m_g_d = 2.0 * g * 0.5;
    // Small-oscillation period, with the first finite-amplitude correction (1 + θ₀²/16).
    let expected =
        2.0 * std::f64::consts::PI * ((BAR_INERTIA + BAR_ARMATURE) / m_g_d).sqrt() * (1.0 + theta0 * theta0 / 16.0);
    assert!(((measured - expected) / expected).abs() < 1e-5, "period {measured} s, expected {expected} s");
    // Gravity pulls the bar towards θ = 0: the amplitude stays θ₀ (no energy gain or loss).
    let peak = (0..2000).fold(0.0f64, |m, k| {
        plant.step(&[0.0], (8000 + k) as f64 * h, h).expect("finite step");
        m.max(plant.joint_angles()[0].abs())
    });
    assert!((peak - theta0).abs() < 1e-6 * theta0 + 1e-7, "amplitude {peak}");
}

fn two_link(file: &str) -> ArmModel<2> {
    ArmModel::from_urdf_file(common::test_data(file)).expect("two-link test model loads")
}

#[test]
fn a_skewed_joint_axis_gives_the_same_dynamics_as_the_equivalent_rotated_model() {
    let skewed = two_link("skewed_axis.urdf");
    let rotated = two_link("rotated_frame.urdf");
    let mut rng = common::XorShift::new(7);
    for _ in 0..50 {
        let state: State<2> = common::random_state(&mut rng);
        let force: GeneralizedForce<2> = common::random_force(&mut rng);
        let a = aba(&skewed, &state, &force);
        let b = aba(&rotated, &state, &force);
        let scale = b.joints.amax().max(b.base.amax());
        assert!((a.joints - b.joints).amax() < 1e-12 * scale, "{:?} vs {:?}", a.joints, b.joints);
        assert!((a.base - b.base).amax() < 1e-12 * scale);
        let ma = crba(&skewed, &state.q);
        let mb = crba(&rotated, &state.q);
        assert!((ma.joints - mb.joints).amax() < 1e-12 * mb.joints.amax());
        assert!((ma.coupling - mb.coupling).amax() < 1e-12 * mb.coupling.amax());
    }
    // And a whole trajectory: 2 s of motion under joint torques from a moving initial state.
    let start = State::<2> {
        base_orientation: UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 0.2, -0.3)),
        base_velocity: Vector6::new(0.05, -0.02, 0.03, 0.1, 0.0, -0.1),
        qd: JointVector::<2>::new(0.4, -0.6),
        ..State::default()
    };
    let config = PlantConfig { substeps: 2, ..PlantConfig::free_floating() };
    let mut plants = [skewed, rotated].map(|m| {
        let mut p = Plant::new(m, &config).expect("valid configuration");
        p.set_state(start).expect("finite state");
        p
    });
    let h = 1e-3;
    for k in 0..2000 {
        let t = k as f64 * h;
        let torque = [0.5 * (2.0 * t).sin(), -0.3];
        for p in &mut plants {
            p.step(&torque, t, h).expect("finite step");
        }
    }
    let [a, b] = &plants;
    assert!((a.state().q - b.state().q).amax() < 1e-11);
    assert!((a.state().qd - b.state().qd).amax() < 1e-11);
    assert!((a.state().base_position - b.state().base_position).amax() < 1e-11);
    assert!(a.state().base_orientation.angle_to(&b.state().base_orientation) < 1e-11);
    // The joints did move, so the comparison means something.
    assert!(b.state().q.amax() > 0.3);
}
