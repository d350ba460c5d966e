//! The tracking differentiator at 1 kHz with the paper's gains.

use controller::reference::Reference;
use controller::td::{TdGains, TrackingDifferentiator};

const H: f64 = 1e-3;

fn paper_td() -> TrackingDifferentiator {
    TrackingDifferentiator::new([TdGains::PAPER; 6], 1)
}

#[test]
fn a_one_radian_step_stays_stable_and_finite_and_settles() {
    let mut td = paper_td();
    td.reset(&[0.0; 6]);
    let target = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
    let mut peak_velocity: f64 = 0.0;
    for _ in 0..5000 {
        td.advance(H, &target);
        for s in td.states() {
            assert!(s.position.is_finite() && s.velocity.is_finite());
            peak_velocity = peak_velocity.max(s.velocity.abs());
        }
    }
    for (s, q) in td.states().iter().zip(target) {
        assert!((s.position - q).abs() < 1e-6, "y = {} after 5 s, q = {q}", s.position);
        assert!(s.velocity.abs() < 1e-5, "ω = {} after 5 s", s.velocity);
    }
    // A stable, overdamped response stays well below the 1 rad / 1 ms finite difference.
    assert!(peak_velocity < 100.0, "peak |ω| = {peak_velocity}");
}

#[test]
fn the_velocity_of_the_eq51_reference_is_estimated_within_one_percent_after_the_transient() {
    let reference = Reference::paper_eq51();
    let Reference::Sinusoid { amplitude_rad, angular_frequency_rad_s, .. } = reference else { unreachable!() };
    let mut td = paper_td();
    td.reset(&reference.at(0.0).0);
    let mut worst = [0.0f64; 6];
    // One full period (80 s) after a 5 s transient.
    for k in 1..=85_000 {
        let t = k as f64 * H;
        let (q, qd) = reference.at(t);
        td.advance(H, &q);
        if t >= 5.0 {
            for i in 0..6 {
                worst[i] = worst[i].max((td.velocities()[i] - qd[i]).abs());
            }
        }
    }
    for i in 0..6 {
        let amplitude = (amplitude_rad[i] * angular_frequency_rad_s[i]).abs();
        assert!(worst[i] <= 0.01 * amplitude, "joint {}: worst error {} vs 1 % of {amplitude}", i + 1, worst[i]);
    }
}

#[test]
fn a_small_sine_is_differentiated_with_the_linearised_frequency_response_error() {
    // q = A sin(ωt), A = 0.01 rad, f = 0.2 Hz. Linearised: y = H(s) q, H = a/(s² + b s + a), so the
    // velocity error ω_est − q̇ = (H − 1) s q has amplitude |1 − H(jω)|·Aω.
    let g = TdGains::PAPER;
    let (a, b) = (g.linear_stiffness(), g.linear_damping());
    let w = 2.0 * std::f64::consts::PI * 0.2;
    let amp = 0.01;
    let (re, im) = (a - w * w, b * w); // s² + b s + a at s = jω
    let (nre, nim) = (-w * w, b * w); // s² + b s = (s² + b s + a) − a
    let predicted_ratio = (nre * nre + nim * nim).sqrt() / (re * re + im * im).sqrt();
    assert!((predicted_ratio - 0.0696).abs() < 1e-3, "|1 − H(jω)| = {predicted_ratio}");

    let mut td = paper_td();
    td.reset(&[0.0; 6]);
    let mut worst: f64 = 0.0;
    for k in 1..=25_000 {
        let t = k as f64 * H;
        let q = amp * (w * t).sin();
        let qd = amp * w * (w * t).cos();
        td.advance(H, &[q; 6]);
        if t >= 10.0 {
            worst = worst.max((td.velocities()[0] - qd).abs());
        }
    }
    let measured_ratio = worst / (amp * w);
    assert!(
        (measured_ratio / predicted_ratio - 1.0).abs() < 0.10,
        "measured |error|/|q̇| = {measured_ratio}, linearised prediction {predicted_ratio}"
    );
}
