//! The plant step as the run loop sees it: deterministic, refuses bad input without changing state,
//! applies the base PD and the disturbance as documented, and converges in the number of sub-steps.

mod common;

use plant::Plant;
use plant::config::PlantConfig;
use plant::environment::Disturbance;
use plant::error::{PlantSetStateError, PlantStepError};
use plant::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use plant::model::{BaseKind, ModelLoader};
use plant::state::State;
use plant::telemetry::TelemetryRecord;

const H: f64 = 1e-3;

fn s1_plant() -> Plant<6> {
    Plant::new(common::space_arm(), &PlantConfig::default()).expect("the default configuration is valid")
}

fn set_point_torque(state: &State<6>) -> [f64; 6] {
    let q_ref = [30.0f64, 30.0, 30.0, 10.0, 30.0, 15.0].map(f64::to_radians);
    std::array::from_fn(|j| -100.0 * (state.q[j] - q_ref[j]) - 150.0 * state.qd[j])
}

fn run(plant: &mut Plant<6>, steps: usize) -> Vec<TelemetryRecord<6>> {
    (0..steps)
        .map(|k| {
            let torque = set_point_torque(plant.state());
            plant.step(&torque, k as f64 * H, H).expect("finite step")
        })
        .collect()
}

fn bits(r: &TelemetryRecord<6>) -> Vec<u64> {
    let mut out = vec![r.t.to_bits()];
    for group in [
        &r.base_position[..],
        &r.base_orientation_wxyz,
        &r.base_linear_velocity,
        &r.base_angular_velocity,
        &r.q,
        &r.qd,
        &r.joint_torque,
        &r.base_torque,
    ] {
        out.extend(group.iter().map(|v| v.to_bits()));
    }
    out
}

#[test]
fn the_same_inputs_give_bit_identical_telemetry() {
    let (mut a, mut b) = (s1_plant(), s1_plant());
    let ra = run(&mut a, 1500);
    let rb = run(&mut b, 1500);
    for (k, (x, y)) in ra.iter().zip(&rb).enumerate() {
        assert_eq!(bits(x), bits(y), "record {k} differs");
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn a_non_finite_torque_is_refused_and_leaves_the_state_unchanged() {
    let mut plant = s1_plant();
    run(&mut plant, 10);
    let before = *plant.state();
    let err = plant.step(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0], 0.01, H).expect_err("NaN torque");
    assert!(matches!(err, PlantStepError::NonFiniteTorque { joint: 2, .. }), "{err:?}");
    assert_eq!(*plant.state(), before);
}

#[test]
fn a_bad_period_or_start_time_is_refused() {
    let mut plant = s1_plant();
    for h in [0.0, -1e-3, f64::INFINITY, f64::NAN] {
        let err = plant.step(&[0.0; 6], 0.0, h).expect_err("bad period");
        assert!(matches!(err, PlantStepError::InvalidPeriod { .. }), "{err:?}");
    }
    assert!(matches!(plant.step(&[0.0; 6], f64::NAN, H), Err(PlantStepError::InvalidTime { .. })));
    assert_eq!(*plant.state(), State::default());
}

#[test]
fn a_diverging_step_is_discarded() {
    let mut plant = s1_plant();
    let before = *plant.state();
    // 1e300 N m is finite, but the state it produces is not.
    let err = plant.step(&[1e300; 6], 0.0, H).expect_err("overflow");
    assert_eq!(err, PlantStepError::Diverged { t: 0.0 });
    assert_eq!(*plant.state(), before);
}

#[test]
fn set_state_refuses_non_finite_values_and_a_moving_fixed_base() {
    let mut plant = s1_plant();
    let bad = State::<6> { qd: JointVector::from([0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0]), ..State::default() };
    assert_eq!(plant.set_state(bad), Err(PlantSetStateError::NotFinite { field: "qd" }));
    let fixed = ModelLoader::new().base(BaseKind::Fixed).load_file::<6>(common::space_arm_path()).expect("loads");
    let mut fixed_plant = Plant::new(fixed, &PlantConfig::free_floating()).expect("valid configuration");
    let moving = State::<6> { base_velocity: Vector6::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0), ..State::default() };
    assert!(matches!(fixed_plant.set_state(moving), Err(PlantSetStateError::FixedBaseMoving { .. })));
}

fn attitude_error(plant: &Plant<6>) -> f64 {
    plant.state().base_orientation.angle_to(&plant.attitude_reference())
}

#[test]
fn the_base_attitude_pd_holds_the_initial_attitude_while_the_arm_moves() {
    let start = UnitQuaternion::from_scaled_axis(Vector3::new(0.1, -0.2, 0.3));
    let with_pd = PlantConfig { disturbance: false, ..PlantConfig::default() };
    let without_pd = PlantConfig { base_attitude_pd: false, ..with_pd.clone() };
    let mut errors = [0.0; 2];
    let mut final_errors = [0.0; 2];
    for (k, config) in [with_pd, without_pd].iter().enumerate() {
        let mut plant = Plant::new(common::space_arm(), config).expect("valid configuration");
        plant.set_state(State { base_orientation: start, ..State::default() }).expect("finite state");
        assert_eq!(plant.attitude_reference(), start);
        // 8 s of arm motion towards the S1 set-point, then 12 s at rest.
        for step in 0..20_000 {
            let torque = if step < 8000 { set_point_torque(plant.state()) } else { [0.0; 6] };
            plant.step(&torque, step as f64 * H, H).expect("finite step");
            errors[k] = f64::max(errors[k], attitude_error(&plant));
        }
        final_errors[k] = attitude_error(&plant);
    }
    // Without the PD the arm's reaction turns the base by degrees and it stays turned.
    assert!(final_errors[1] > 0.02, "free base: {:.4} rad", final_errors[1]);
    // With it the excursion is a fraction of that, and it is taken out again.
    assert!(errors[0] < 0.25 * errors[1], "peak {:.4} vs {:.4} rad", errors[0], errors[1]);
    assert!(final_errors[0] < 1e-3, "with PD the base returns to its attitude: {:.2e} rad", final_errors[0]);
}

#[test]
fn the_disturbance_is_what_the_telemetry_reports_on_a_quiet_arm() {
    let config = PlantConfig { base_attitude_pd: false, ..PlantConfig::default() };
    let mut plant = Plant::new(common::space_arm(), &config).expect("valid configuration");
    let d = Disturbance::<6>::new(config.disturbance_amplitude_nm, config.disturbance_frequency_hz);
    let (a, w) = (config.disturbance_amplitude_nm, 2.0 * std::f64::consts::PI * config.disturbance_frequency_hz);
    // Exact mean of A sin(ω s + φ) over [t, t + h].
    let mean = |t: f64, phase: f64| a * ((w * t + phase).cos() - (w * (t + H) + phase).cos()) / (w * H);
    for k in 0..3000 {
        let t = k as f64 * H;
        let record = plant.step(&[0.5; 6], t, H).expect("finite step");
        // The step reports the RK4-weighted (Simpson) mean force over [t, t + h]: exact to O(h⁴) (≈ 1e-15 here; 1e-11 leaves room for the cancellation in `mean`), while a midpoint value would be off by A ω² h²/24 ≈ 1.6e-9.
        for (j, phase) in d.joint_phases().iter().enumerate() {
            assert!((record.joint_torque[j] - (0.5 + mean(t, *phase))).abs() < 1e-11, "joint {j} at t = {t}");
        }
        for (i, phase) in d.base_phases().iter().enumerate() {
            assert!((record.base_torque[i] - mean(t, *phase)).abs() < 1e-11, "base axis {i} at t = {t}");
        }
    }
    assert!((d.at(2.5).0[0] - 0.1).abs() < 1e-12, "joint 1 peaks at 0.1 N m at t = 2.5 s (0.1 Hz, phase 0)");
}

#[test]
fn more_substeps_change_an_s1_trajectory_by_less_than_1e_11_rad() {
    let trajectory = |substeps: u32| {
        let config = PlantConfig { substeps, ..PlantConfig::default() };
        let mut plant = Plant::new(common::space_arm(), &config).expect("valid configuration");
        run(&mut plant, 2000);
        *plant.state()
    };
    let coarse = trajectory(1);
    let fine = trajectory(8);
    assert!((coarse.q - fine.q).amax() < 1e-11, "{:e}", (coarse.q - fine.q).amax());
    assert!((coarse.qd - fine.qd).amax() < 1e-11);
    assert!(coarse.q.amax() > 0.1, "the arm moved");
}
