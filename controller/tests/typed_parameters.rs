//! Typed parameters build the same law as a scenario file, bit for bit for S1's six joints, and
//! the same law builds and runs for other joint counts.
//!
//! The comparison input is the smooth approach to S1's set-point that `tests/tests/replay_cli.rs`
//! writes (`write_log`): q = q_r (1 − e^(−t/2)), one sample per millisecond. No S1 lockstep run is
//! committed to the repository (run folders go to scratch directories and are not checked in), and
//! a test must not depend on files that only exist after someone ran the plant. The approach starts
//! at rest at q = 0 as S1 does, stays inside both funnels, and moves every joint every step, so q̃,
//! x, the TD estimate and both funnels change each step and every term of eq. (29) is exercised.

use controller::{
    ConfigError, ControlLaw, ControllerScenario, FunnelParams, Ptppc, PtppcParams, Reference, StepOutput, TdParams,
    TraditionalPpc, TraditionalPpcParams, status,
};

const S1: &str = include_str!("../../scenarios/s1.toml");
const S1_TARGET_DEG: [f64; 6] = [30.0, 30.0, 30.0, 10.0, 30.0, 15.0];
const H: f64 = 1e-3;

/// `scenarios/s1.toml`'s `[controller]` table as typed parameters.
fn s1_params() -> PtppcParams<6> {
    PtppcParams::paper_s1()
}

/// `scenarios/s1.toml`'s `[reference]` table.
fn s1_reference() -> Reference<6> {
    Reference::SetPoint { q_rad: S1_TARGET_DEG.map(f64::to_radians) }
}

/// The replay input of `tests/tests/replay_cli.rs`: a smooth approach to `target`.
fn approach<const N: usize>(target: [f64; N], samples: usize) -> Vec<(f64, [f64; N])> {
    (0..samples)
        .map(|k| {
            let t = k as f64 * H;
            (t, target.map(|qr| qr * (1.0 - (-t / 2.0).exp())))
        })
        .collect()
}

/// Runs `law` over `input`: start on the first sample, step on the rest.
fn run<const N: usize>(law: &mut dyn ControlLaw<N>, input: &[(f64, [f64; N])]) -> Vec<StepOutput<N>> {
    let mut out = vec![law.start(input[0].0, &input[0].1).expect("the approach starts inside the funnels")];
    out.extend(input[1..].iter().map(|(t, q)| law.step(*t, q)));
    out
}

fn assert_bit_identical(typed: &[StepOutput], file: &[StepOutput]) {
    assert_eq!(typed.len(), file.len());
    for (k, (a, b)) in typed.iter().zip(file).enumerate() {
        for i in 0..6 {
            assert_eq!(a.tau_nm[i].to_bits(), b.tau_nm[i].to_bits(), "step {k} joint {}", i + 1);
        }
        assert_eq!(a.status, b.status, "step {k}");
    }
}

#[test]
fn the_s1_file_reads_as_exactly_these_typed_parameters() {
    let scenario = ControllerScenario::from_toml_str(S1).unwrap();
    assert_eq!(scenario.controller.ptppc_params(), s1_params());
    assert_eq!(scenario.reference.to_reference().unwrap(), s1_reference());
}

#[test]
fn a_typed_s1_ptppc_gives_the_file_built_torques_and_status_bit_for_bit_over_1000_steps() {
    let input = approach(S1_TARGET_DEG.map(f64::to_radians), 1000);
    let mut typed = Ptppc::new(s1_params(), s1_reference()).unwrap();
    let mut file = ControllerScenario::from_toml_str(S1).unwrap().build().unwrap();
    let (a, b) = (run(&mut typed, &input), run(file.as_mut(), &input));
    assert_bit_identical(&a, &b);
    assert_eq!(typed.name(), file.name());
    assert_eq!(typed.counters(), file.counters());
    assert_eq!(typed.counters().steps, 1000);
    assert_eq!(typed.diagnostics(), file.diagnostics());
    // The first torque is the hand-computed one of first_torque.rs, and nothing was rejected.
    assert!((a[0].tau_nm[0] - 3.2811).abs() < 1e-4 && (a[0].tau_nm[1] - 13.8946).abs() < 1e-4);
    assert!(a.iter().all(|o| !o.status.is_rejected()));
}

#[test]
fn a_typed_traditional_ppc_gives_the_file_built_torques_bit_for_bit() {
    let text = S1
        .replace("law = \"ptppc\"", "law = \"traditional_ppc\"")
        .replace("[controller.td]", "[controller.traditional_ppc]\ndecay_rate_per_s = 0.25\n\n[controller.td]");
    let p = s1_params();
    let params = TraditionalPpcParams {
        delta: p.delta,
        xi: p.xi,
        k: p.k,
        decay_rate_per_s: 0.25,
        torque_limit_nm: p.torque_limit_nm,
        funnel_x: p.funnel_x,
        td: p.td,
    };
    let input = approach(S1_TARGET_DEG.map(f64::to_radians), 1000);
    let mut typed = TraditionalPpc::new(params, s1_reference()).unwrap();
    let mut file = ControllerScenario::from_toml_str(&text).unwrap().build().unwrap();
    assert_bit_identical(&run(&mut typed, &input), &run(file.as_mut(), &input));
    assert_eq!(typed.name(), "traditional_ppc");
    assert!(typed.diagnostics().alpha_q.iter().all(|a| a.is_infinite()));
}

/// A change to S1's parameters, made to the file's text (`from` → `to`) and to the typed value.
type Mutation = (&'static str, &'static str, fn(&mut PtppcParams<6>));

#[test]
fn typed_parameters_are_refused_with_the_scenario_files_messages() {
    let cases: [Mutation; 4] = [
        ("gamma = 0.8", "gamma = 1.5", |p| p.gamma = 1.5),
        ("xi = 0.6", "xi = 0.4", |p| p.xi = 0.4),
        ("k = [3.0, 25.0, 6.0, 8.0, 25.0, 5.0]", "k = [3.0, 25.0, 6.0, -8.0, 25.0, 5.0]", |p| p.k[3] = -8.0),
        ("substeps = 1 ", "substeps = 0 ", |p| p.td.substeps = 0),
    ];
    for (from, to, change) in cases {
        assert!(S1.contains(from), "{from}");
        let file_error = ControllerScenario::from_toml_str(&S1.replace(from, to)).unwrap_err();
        let mut params = s1_params();
        change(&mut params);
        let typed_error = Ptppc::new(params, s1_reference()).unwrap_err();
        assert_eq!(typed_error, file_error);
        assert_eq!(typed_error.to_string(), file_error.to_string());
    }
    let nan_target = Reference::SetPoint { q_rad: [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0] };
    let err = Ptppc::new(s1_params(), nan_target).unwrap_err();
    assert!(matches!(err, ConfigError::OutOfRange { ref field, .. } if field == "reference.q_rad[3]"), "{err}");
}

/// S1's funnels and gains, with one gain k = 5 on every joint, for any joint count.
fn uniform_params<const N: usize>() -> PtppcParams<N> {
    PtppcParams {
        delta: 0.9,
        gamma: 0.8,
        xi: 0.6,
        k: [5.0; N],
        settling_time_s: 20.0,
        torque_limit_nm: [100.0; N],
        funnel_q: FunnelParams::uniform(1.32, 0.01),
        funnel_x: FunnelParams::uniform(1.72, 0.1),
        td: TdParams::default(),
    }
}

#[test]
fn a_seven_joint_ptppc_runs_with_finite_torques_and_no_rejection() {
    let target: [f64; 7] = [30.0, -30.0, 30.0, 10.0, -30.0, 15.0, 20.0].map(f64::to_radians);
    let mut law: Ptppc<7> = Ptppc::new(uniform_params(), Reference::SetPoint { q_rad: target }).unwrap();
    let out = run(&mut law, &approach(target, 1000));
    assert!(out.iter().all(|o| o.tau_nm.iter().all(|t| t.is_finite())));
    assert!(out.iter().all(|o| !o.status.is_rejected()), "no rejection");
    assert!(out.iter().all(|o| o.status.0 & (status::CLAMP_Q_MASK | status::CLAMP_X_MASK) == 0), "no clamp");
    assert_eq!(law.counters().steps, 1000);
    assert_eq!(law.counters().funnel_clamps(), 0);
    // Joint 7 is a joint like the others: its error is shrinking towards its target.
    let d = law.diagnostics();
    assert!(d.q_err_rad[6].abs() < target[6].abs() && d.q_err_rad[6] < 0.0, "{:?}", d.q_err_rad);
    assert!(out[999].tau_nm[6] != 0.0);
}

#[test]
fn a_joint_beyond_the_eighth_flags_the_last_clamp_bit_and_counts_exactly() {
    let mut law: Ptppc<9> = Ptppc::new(uniform_params(), Reference::SetPoint { q_rad: [0.0; 9] }).unwrap();
    law.start(0.0, &[0.0; 9]).unwrap();
    // Joint 9 (index 8) jumps 2 rad: far outside its q funnel.
    let mut q = [0.0; 9];
    q[8] = 2.0;
    let out = law.step(H, &q);
    assert!(out.tau_nm.iter().all(|t| t.is_finite()));
    assert_eq!(out.status.0 & status::CLAMP_Q_MASK, status::CLAMP_Q_JOINT0 << 7, "{:#x}", out.status.0);
    assert_eq!(law.counters().q_clamps, [0, 0, 0, 0, 0, 0, 0, 0, 1]);
}

#[test]
fn a_one_joint_traditional_ppc_builds_and_steps() {
    let params = TraditionalPpcParams {
        delta: 0.9,
        xi: 0.6,
        k: [5.0],
        decay_rate_per_s: 0.25,
        torque_limit_nm: [100.0],
        funnel_x: FunnelParams::uniform(1.72, 0.1),
        td: TdParams::default(),
    };
    let mut law = TraditionalPpc::new(params, Reference::SetPoint { q_rad: [0.3] }).unwrap();
    let out = run(&mut law, &approach([0.3], 100));
    assert!(out.iter().all(|o| o.tau_nm[0].is_finite() && !o.status.is_rejected()));
}
