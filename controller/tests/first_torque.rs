//! The S1 configuration's first torque, computed by hand from eq. (29) with q = 0 and ω = 0.

use controller::{ControlLaw, ControllerScenario};

fn s1() -> Box<dyn ControlLaw> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/s1.toml");
    ControllerScenario::from_file(path.as_ref()).unwrap().build().unwrap()
}

#[test]
fn s1_first_torque_matches_the_hand_computed_value() {
    let mut law = s1();
    let out = law.start(0.0, &[0.0; 6]).unwrap();
    let expected = [3.2811, 13.8946, 4.7284, 1.8156, 13.8946, 2.0280];
    for i in 0..6 {
        assert!(
            (out.tau_nm[i] - expected[i]).abs() < 1e-4,
            "joint {}: τ = {}, expected {}",
            i + 1,
            out.tau_nm[i],
            expected[i]
        );
    }
    assert_eq!(out.status.0, 0, "no status bit on a clean first step");
}

#[test]
fn s1_first_torque_is_reproduced_by_the_second_step_at_rest() {
    // With q held at 0 the TD stays at rest and only the funnels narrow a little in 1 ms.
    let mut law = s1();
    let first = law.start(0.0, &[0.0; 6]).unwrap();
    let second = law.step(0.001, &[0.0; 6]);
    for i in 0..6 {
        assert!((second.tau_nm[i] - first.tau_nm[i]).abs() < 1e-2 * first.tau_nm[i].abs());
    }
    assert_eq!(law.counters().steps, 2);
}

#[test]
fn the_same_input_gives_bit_identical_torques() {
    let run = || {
        let mut law = s1();
        let mut out = vec![law.start(0.0, &[0.0; 6]).unwrap().tau_nm];
        for k in 1..2000 {
            let t = k as f64 * 1e-3;
            let q = [0.3 * (t * 0.7).sin(), 0.2 * t, -0.1 * t, 0.05, 0.1 * (t * 2.0).cos() - 0.1, 0.0];
            out.push(law.step(t, &q).tau_nm);
        }
        out
    };
    let (a, b) = (run(), run());
    assert!(a.iter().zip(&b).all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())));
}

#[test]
fn the_traditional_ppc_first_torque_is_minus_k_r_x_eta_x() {
    let text = include_str!("../../scenarios/s1.toml")
        .replace("law = \"ptppc\"", "law = \"traditional_ppc\"")
        .replace("[controller.td]", "[controller.traditional_ppc]\ndecay_rate_per_s = 0.25\n\n[controller.td]");
    let mut law = ControllerScenario::from_toml_str(&text).unwrap().build().unwrap();
    assert_eq!(law.name(), "traditional_ppc");
    let out = law.start(0.0, &[0.0; 6]).unwrap();
    let k = [3.0, 25.0, 6.0, 8.0, 25.0, 5.0];
    let target = [30.0f64, 30.0, 30.0, 10.0, 30.0, 15.0];
    for i in 0..6 {
        // x(0) = ξ q̃(0) < 0: branch e(0) < 0, θ = x/α⁰_x, μ = ln(δ(1+θ)/(δ−θ)), R = (1+δ)/((δ−θ)(1+θ))/α⁰.
        let x = 0.6 * -target[i].to_radians();
        let theta = x / 1.72;
        let eta = (0.9 * (1.0 + theta) / (0.9 - theta)).ln();
        let r = 1.9 / ((0.9 - theta) * (1.0 + theta)) / 1.72;
        let expected = -k[i] * r * eta;
        assert!((out.tau_nm[i] - expected).abs() < 1e-12, "joint {}: {} vs {expected}", i + 1, out.tau_nm[i]);
    }
}
