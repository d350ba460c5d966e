//! Bad input and a θ pushed outside Ω both give finite torques and the right status bits.

use controller::{ControlLaw, ControllerScenario};
use ipc_types::status;

fn started_s1() -> Box<dyn ControlLaw> {
    let text = include_str!("../../scenarios/s1.toml");
    let mut law = ControllerScenario::from_toml_str(text).unwrap().build().unwrap();
    law.start(0.0, &[0.0; 6]).unwrap();
    law
}

#[test]
fn nan_and_infinite_inputs_give_the_safe_output_and_leave_the_state_alone() {
    let mut law = started_s1();
    let before = *law.diagnostics();
    for (t, q) in [
        (0.001, [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
        (0.001, [0.0, 0.0, 0.0, 0.0, 0.0, f64::INFINITY]),
        (f64::NAN, [0.0; 6]),
        (f64::INFINITY, [0.0; 6]),
    ] {
        let out = law.step(t, &q);
        assert_eq!(out.tau_nm, [0.0; 6]);
        assert!(out.status.contains(status::REJECTED_NON_FINITE), "{:#x}", out.status.0);
        assert!(out.status.is_rejected());
    }
    assert_eq!(*law.diagnostics(), before);
    assert_eq!(law.counters().rejected_non_finite, 4);
    // The next good sample is processed normally.
    let out = law.step(0.001, &[0.0; 6]);
    assert!(!out.status.is_rejected() && out.tau_nm.iter().all(|t| t.is_finite() && *t != 0.0));
}

#[test]
fn a_sample_not_later_than_the_previous_one_is_rejected_as_out_of_order() {
    let mut law = started_s1();
    law.step(0.002, &[0.0; 6]);
    for t in [0.002, 0.001] {
        let out = law.step(t, &[0.0; 6]);
        assert_eq!(out.status.0, status::REJECTED_OUT_OF_ORDER);
        assert_eq!(out.tau_nm, [0.0; 6]);
    }
    assert_eq!(law.counters().rejected_out_of_order, 2);
}

#[test]
fn a_step_before_start_reports_not_started() {
    let text = include_str!("../../scenarios/s1.toml");
    let mut law = ControllerScenario::from_toml_str(text).unwrap().build().unwrap();
    let out = law.step(0.0, &[0.0; 6]);
    assert_eq!(out.status.0, status::NOT_STARTED);
    assert_eq!(out.tau_nm, [0.0; 6]);
}

#[test]
fn a_theta_pushed_outside_omega_is_clamped_flagged_per_joint_counted_and_finite() {
    let mut law = started_s1();
    // Joint 3 jumps 2 rad past its target: θ_q far outside Ω; x follows.
    let mut q = [0.0; 6];
    q[2] = 30f64.to_radians() + 2.0;
    let out = law.step(0.001, &q);
    assert!(out.tau_nm.iter().all(|t| t.is_finite()));
    assert!(out.status.contains(status::CLAMP_Q_JOINT0 << 2), "{:#x}", out.status.0);
    assert_eq!(out.status.0 & status::CLAMP_Q_MASK, status::CLAMP_Q_JOINT0 << 2, "only joint 3's q bit");
    assert!(out.status.contains(status::CLAMP_X_JOINT0 << 2), "{:#x}", out.status.0);
    assert!(out.status.contains(status::TORQUE_SATURATED));
    assert_eq!(out.tau_nm[2], -100.0, "pushed back at the torque limit");
    assert_eq!(law.counters().q_clamps, [0, 0, 1, 0, 0, 0]);
    assert_eq!(law.counters().x_clamps, [0, 0, 1, 0, 0, 0]);
    assert_eq!(law.counters().funnel_clamps(), 2);
}

#[test]
fn an_absurd_jump_saturates_the_td_but_every_output_stays_finite() {
    let mut law = started_s1();
    let mut t = 0.0;
    for jump in [1e3, -1e6, 1e12, 0.0] {
        t += 0.001;
        let out = law.step(t, &[jump; 6]);
        assert!(out.tau_nm.iter().all(|v| v.is_finite()), "{:?}", out.tau_nm);
        assert!(law.diagnostics().velocity_estimate_rad_s.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn one_sample_stamped_far_in_the_future_does_not_lock_out_the_real_ones() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/s1.toml")).unwrap();
    let mut law = controller::ControllerScenario::from_toml_str(&text).unwrap().build().unwrap();
    law.start(0.0, &[0.0; 6]).unwrap();
    assert!(!law.step(0.001, &[0.0; 6]).status.is_rejected());
    let forged = law.step(1e303, &[0.0; 6]);
    assert!(forged.status.contains(ipc_types::status::REJECTED_OUT_OF_ORDER) && forged.tau_nm == [0.0; 6]);
    // The next real sample is answered as if the forged one never came.
    let real = law.step(0.002, &[0.0; 6]);
    assert!(!real.status.is_rejected(), "status {:#x}", real.status.0);
    assert!(law.diagnostics().velocity_estimate_rad_s.iter().all(|w| w.is_finite()));
}

/// S1's law started and stepped at 1 kHz over `[0, until_s]` on the reference's own angles.
fn s1_run_until(until_s: f64) -> Box<dyn ControlLaw> {
    let mut law = started_s1();
    let mut t = 0.0;
    while t < until_s {
        t += 0.001;
        assert!(!law.step(t, &[0.0; 6]).status.is_rejected());
    }
    law
}

#[test]
fn a_pause_over_one_second_is_followed_by_control_again_within_three_samples() {
    use controller::tracking::RESYNC_SAMPLES;
    for pause_s in [1.5, 5.0, 3600.0] {
        let mut law = s1_run_until(0.5);
        let t_resume = 0.5 + pause_s;
        for k in 0..100u32 {
            let t = t_resume + f64::from(k) * 0.001;
            let out = law.step(t, &[0.01; 6]);
            if k + 1 < RESYNC_SAMPLES {
                assert_eq!(out.status.0, status::REJECTED_OUT_OF_ORDER, "pause {pause_s} s, sample {k}");
                assert_eq!(out.tau_nm, [0.0; 6]);
            } else {
                assert!(!out.status.is_rejected(), "pause {pause_s} s, sample {k}: status {:#x}", out.status.0);
                assert!(out.tau_nm.iter().all(|v| v.is_finite()));
                // The funnels go on at the samples' time: a pause does not restart them.
                assert!((law.diagnostics().time_s - t).abs() < 1e-12, "{} vs {t}", law.diagnostics().time_s);
            }
        }
        let c = law.counters();
        assert_eq!(c.rejected_out_of_order, u64::from(RESYNC_SAMPLES - 1), "pause {pause_s} s");
        assert_eq!(c.resyncs, 1);
        assert!(law.diagnostics().velocity_estimate_rad_s.iter().all(|w| w.is_finite()));
    }
}

#[test]
fn a_stray_future_sample_during_a_pause_delays_the_resynchronisation_but_does_not_take_the_clock() {
    let mut law = s1_run_until(0.1);
    // The pause ends at t = 2.0; one stray sample stamped far ahead arrives among the real ones.
    assert!(law.step(2.000, &[0.0; 6]).status.is_rejected());
    assert!(law.step(1e9, &[0.0; 6]).status.is_rejected(), "the stray sample is not accepted");
    // The real samples begin a new run: three in order re-synchronise on the third.
    assert!(law.step(2.001, &[0.0; 6]).status.is_rejected());
    assert!(law.step(2.002, &[0.0; 6]).status.is_rejected());
    let out = law.step(2.003, &[0.0; 6]);
    assert!(!out.status.is_rejected(), "status {:#x}", out.status.0);
    assert!(!law.step(2.004, &[0.0; 6]).status.is_rejected());
    assert_eq!(law.counters().resyncs, 1);
}

#[test]
fn samples_in_order_after_a_stray_gap_sample_are_accepted_as_if_it_never_came() {
    let mut law = s1_run_until(0.1);
    let mut twin = s1_run_until(0.1);
    assert!(law.step(5.0, &[0.0; 6]).status.is_rejected());
    let (a, b) = (law.step(0.101, &[0.0; 6]), twin.step(0.101, &[0.0; 6]));
    assert_eq!(a.tau_nm.map(f64::to_bits), b.tau_nm.map(f64::to_bits));
    assert_eq!(a.status, b.status);
    // The run that 5.0 began is forgotten: two more samples after it do not re-synchronise.
    assert!(law.step(5.001, &[0.0; 6]).status.is_rejected());
    assert!(law.step(5.002, &[0.0; 6]).status.is_rejected());
    assert_eq!(law.counters().resyncs, 0);
}
