//! The inputs whose `step` calls are counted: recorded runs of the scenarios, inputs chosen to
//! drive each data-dependent branch of the law to its expensive side, and property-generated
//! samples over the whole input space. Every case is built the same way each time (fixed seeds),
//! so a run inside valgrind and the run that reads its counts agree on what each count was.

use controller::{
    ControlLaw, ControllerScenario, FunnelParams, Ptppc, PtppcParams, Reference, TdParams, TraditionalPpc,
    TraditionalPpcParams,
};
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::fmt::Write as _;
use std::path::Path;

/// Which law a case steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LawName {
    /// The paper's PTPPC with its TD.
    Ptppc,
    /// The traditional PPC of eq. (52) with the same TD.
    TraditionalPpc,
}

impl LawName {
    /// The name the scenarios and the summary use.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ptppc => "ptppc",
            Self::TraditionalPpc => "traditional_ppc",
        }
    }
}

/// A sequence of samples (t, q) fed to a fresh law: the first to `start`, the rest to `step`.
/// Every call is counted, `start` included.
pub trait Case {
    /// The law it steps.
    fn law(&self) -> LawName;
    /// Its joint count.
    fn joints(&self) -> usize;
    /// What the inputs are, for the report.
    fn name(&self) -> &str;
    /// Calls it makes (`start` and every `step`).
    fn calls(&self) -> usize;
    /// Runs every call, each wrapped by `around`, which gets the call to make.
    fn run(&self, around: &mut dyn FnMut(&mut dyn FnMut()));
    /// Call `i`'s input, for the report: its time and joint angles.
    fn describe_call(&self, i: usize) -> String;
}

/// A [`Case`] for `N` joints.
pub struct Samples<const N: usize> {
    law: LawName,
    name: String,
    build: Box<dyn Fn() -> Box<dyn ControlLaw<N>>>,
    samples: Vec<Sample<N>>,
}

impl<const N: usize> Case for Samples<N> {
    fn law(&self) -> LawName {
        self.law
    }

    fn joints(&self) -> usize {
        N
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn calls(&self) -> usize {
        self.samples.len()
    }

    fn run(&self, around: &mut dyn FnMut(&mut dyn FnMut())) {
        let mut law = (self.build)();
        let Some(((t0, q0), rest)) = self.samples.split_first() else { return };
        around(&mut || {
            let _ = std::hint::black_box(law.start(std::hint::black_box(*t0), std::hint::black_box(q0)));
        });
        for (t, q) in rest {
            around(&mut || {
                std::hint::black_box(law.step(std::hint::black_box(*t), std::hint::black_box(q)));
            });
        }
    }

    fn describe_call(&self, i: usize) -> String {
        let (t, q) = &self.samples[i];
        let mut text = format!("{} call {i} ({}): t = {t} s, q = [", self.name, if i == 0 { "start" } else { "step" });
        for (j, v) in q.iter().enumerate() {
            let _ = write!(text, "{}{v:e}", if j == 0 { "" } else { ", " });
        }
        if i > 0 {
            let _ = write!(text, "] after t = {} s", self.samples[i - 1].0);
        } else {
            text.push(']');
        }
        text
    }
}

/// One sample: its time, s, and every joint's angle, rad.
type Sample<const N: usize> = (f64, [f64; N]);

/// Named input sequences.
type NamedInputs<const N: usize> = Vec<(String, Vec<Sample<N>>)>;

/// Control period of the synthetic cases, s.
const H: f64 = 1e-3;

/// The synthetic laws' set-point, rad: within both funnels from q = 0.
const SET_POINT_RAD: f64 = 0.5;

/// A PTPPC for `N` joints with S1's funnels, gains and TD (the settling time and ξ of
/// `controller/examples/seven_joints.rs`, which Theorem 1 accepts), tracking a set-point.
fn ptppc<const N: usize>() -> Box<dyn ControlLaw<N>> {
    let params: PtppcParams<N> = PtppcParams {
        delta: 0.9,
        gamma: 0.8,
        xi: 1.2,
        k: [10.0; N],
        settling_time_s: 8.0,
        torque_limit_nm: [100.0; N],
        funnel_q: FunnelParams::uniform(1.32, 0.01),
        funnel_x: FunnelParams::uniform(1.72, 0.1),
        td: TdParams::default(),
    };
    Box::new(Ptppc::new(params, Reference::SetPoint { q_rad: [SET_POINT_RAD; N] }).expect("valid parameters"))
}

/// A traditional PPC for `N` joints with the funnel on x and the TD of [`ptppc`].
fn traditional_ppc<const N: usize>() -> Box<dyn ControlLaw<N>> {
    let params: TraditionalPpcParams<N> = TraditionalPpcParams {
        delta: 0.9,
        xi: 1.2,
        k: [10.0; N],
        decay_rate_per_s: 0.25,
        torque_limit_nm: [100.0; N],
        funnel_x: FunnelParams::uniform(1.72, 0.1),
        td: TdParams::default(),
    };
    Box::new(TraditionalPpc::new(params, Reference::SetPoint { q_rad: [SET_POINT_RAD; N] }).expect("valid parameters"))
}

fn builder<const N: usize>(law: LawName) -> Box<dyn Fn() -> Box<dyn ControlLaw<N>>> {
    match law {
        LawName::Ptppc => Box::new(ptppc::<N>),
        LawName::TraditionalPpc => Box::new(traditional_ppc::<N>),
    }
}

/// Samples 1 ms apart from t = 0 with every joint at `q(k)`.
fn uniform_samples<const N: usize>(steps: usize, q: impl Fn(usize) -> f64) -> Vec<Sample<N>> {
    (0..=steps).map(|k| (k as f64 * H, [q(k); N])).collect()
}

/// The inputs that drive each data-dependent branch to its expensive side, for `N` joints.
fn edge_inputs<const N: usize>() -> NamedInputs<N> {
    let mut cases: NamedInputs<N> = Vec::new();
    // The approach to the set-point (the common case), the first steps from rest, and the
    // steps after the settling time T (the profile's other branch).
    cases.push((
        "approach q = q_r (1 - e^(-t/3)), 2 s".into(),
        uniform_samples(2000, |k| SET_POINT_RAD * (1.0 - (-(k as f64) * H / 3.0).exp())),
    ));
    cases.push(("at rest at q = 0".into(), uniform_samples(5, |_| 0.0)));
    let after_t: Vec<Sample<N>> =
        (0..=20).map(|k| (if k == 0 { 0.0 } else { 9.0 + k as f64 * H }, [SET_POINT_RAD; N])).collect();
    cases.push(("on the set-point after T = 8 s".into(), after_t));
    // Rejected samples: not finite, or not after the previous one.
    for (label, bad) in [("NaN", f64::NAN), ("+infinity", f64::INFINITY)] {
        let mut s = uniform_samples::<N>(3, |_| 0.0);
        s[2].1[0] = bad;
        cases.push((format!("a {label} angle (rejected)"), s));
    }
    let mut repeated = uniform_samples::<N>(3, |_| 0.0);
    repeated[2].0 = repeated[1].0;
    cases.push(("a time that does not advance (rejected)".into(), repeated));
    // Funnel clamps: q̃ beyond α_q, and x beyond α_x through a fast move.
    cases.push(("q beyond its funnel (clamp)".into(), uniform_samples(3, |k| if k == 0 { 0.0 } else { 3.0 })));
    cases.push(("0.05 rad a step (x beyond its funnel)".into(), uniform_samples(20, |k| 0.05 * k as f64)));
    // The TD: its sinh arguments s1 (y - q) near the guard at ±40 and beyond it, and jumps of
    // every size up to where the Newton iteration's bracket is widest.
    for argument in [0.5, 0.51, 5.0, 39.9, 40.1] {
        let jump = argument / 9.0;
        cases.push((
            format!("a jump of {jump:.4} rad (sinh argument {argument})"),
            uniform_samples(4, |k| if k < 2 { 0.0 } else { jump }),
        ));
    }
    for exponent in -3..=12 {
        let jump = 10f64.powi(exponent);
        for sign in [1.0, -1.0] {
            cases.push((
                format!("a jump of {}1e{exponent} rad", if sign > 0.0 { "+" } else { "-" }),
                uniform_samples(4, |k| if k < 2 { 0.0 } else { sign * jump }),
            ));
        }
    }
    // Pauses: the sample interval, and with it the TD's step h, up to the longest the law
    // integrates over (1 s), and beyond it, where the samples after the gap re-synchronise the
    // clock (the third one steps again).
    for pause_s in [0.1, 0.5, 1.0, 10.0, 1e4] {
        let mut s: Vec<Sample<N>> = vec![(0.0, [0.0; N]), (H, [0.0; N])];
        s.extend((1..=4).map(|k| (k as f64 * H + pause_s, [0.3; N])));
        cases.push((format!("a pause of {pause_s} s"), s));
    }
    cases
}

/// Seed of the property-generated inputs (fixed: the same inputs in every run).
const PROPERTY_SEED: [u8; 32] = *b"step budget: fixed seed, 32 byte";
/// Sequences generated per law and joint count, and samples in each.
const PROPERTY_SEQUENCES: usize = 100;
const PROPERTY_SAMPLES: usize = 10;

/// Property-generated sequences for `N` joints: a start near the set-point, then samples at
/// intervals from 10 µs to 2 s, each angle near its previous value, far from it, huge or not a
/// number.
fn property_inputs<const N: usize>() -> NamedInputs<N> {
    use proptest::prelude::*;
    let angle = prop_oneof![
        4 => -0.01..0.01f64,
        3 => -std::f64::consts::PI..std::f64::consts::PI,
        1 => -1e6..1e6f64,
        1 => Just(f64::NAN),
    ];
    let sample = (1e-5f64.ln()..2f64.ln(), proptest::array::uniform::<_, N>(angle));
    let start = proptest::array::uniform::<_, N>(-1.0..1.0f64);
    let sequence = (start, proptest::collection::vec(sample, PROPERTY_SAMPLES - 1));
    let mut runner =
        TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &PROPERTY_SEED));
    (0..PROPERTY_SEQUENCES)
        .map(|n| {
            let (start, steps) = sequence.new_tree(&mut runner).expect("the strategy generates").current();
            let mut t = 0.0;
            let mut q = start.map(|e| SET_POINT_RAD + e);
            let mut samples = vec![(t, q)];
            for (log_dt, moves) in steps {
                t += log_dt.exp();
                for j in 0..N {
                    // Small moves are relative to the last angle, the others absolute.
                    q[j] = if moves[j].abs() < 0.01 { q[j] + moves[j] } else { moves[j] };
                }
                samples.push((t, q));
            }
            (format!("property-generated sequence {n}"), samples)
        })
        .collect()
}

fn synthetic<const N: usize>(law: LawName, with_properties: bool) -> Vec<Box<dyn Case>> {
    let mut inputs = edge_inputs::<N>();
    if with_properties {
        inputs.extend(property_inputs::<N>());
    }
    inputs
        .into_iter()
        .map(|(name, samples)| Box::new(Samples::<N> { law, name, build: builder::<N>(law), samples }) as Box<dyn Case>)
        .collect()
}

/// The synthetic cases: for each law and for 1, 6 and 8 joints, the edge inputs and (with
/// `with_properties`) the property-generated ones.
pub fn synthetic_cases(with_properties: bool) -> Vec<Box<dyn Case>> {
    let mut cases = Vec::new();
    for law in [LawName::Ptppc, LawName::TraditionalPpc] {
        cases.extend(synthetic::<1>(law, with_properties));
        cases.extend(synthetic::<6>(law, with_properties));
        cases.extend(synthetic::<8>(law, with_properties));
    }
    cases
}

/// Why a recorded run could not be made a case.
#[derive(Debug, thiserror::Error)]
pub enum RecordedCaseError {
    /// The scenario file was refused.
    #[error("{}: {source}", path.display())]
    Scenario {
        /// The scenario file.
        path: std::path::PathBuf,
        /// Why.
        source: controller::ConfigError,
    },
    /// The run's telemetry could not be read.
    #[error(transparent)]
    Read(#[from] crate::run_folder::ReadColumnsError),
    /// The run's telemetry lacks a column.
    #[error(transparent)]
    Column(#[from] crate::run_folder::NoColumnError),
}

/// The case of a recorded run: the law of `scenario`, stepped on the joint angles its plant
/// recorded in `telemetry` (`t_s`, `q1_rad` … `q6_rad`), as the controller was.
pub fn recorded_case(name: &str, scenario: &Path, telemetry: &Path) -> Result<Box<dyn Case>, RecordedCaseError> {
    let parsed = ControllerScenario::from_file(scenario)
        .map_err(|source| RecordedCaseError::Scenario { path: scenario.to_owned(), source })?;
    let law = match parsed.controller.law {
        controller::LawKind::Ptppc => LawName::Ptppc,
        controller::LawKind::TraditionalPpc => LawName::TraditionalPpc,
    };
    // Built once here, so that a scenario the law refuses is an error, not a panic later.
    parsed.build().map_err(|source| RecordedCaseError::Scenario { path: scenario.to_owned(), source })?;
    let columns = crate::run_folder::Columns::read(telemetry)?;
    let t = columns.column("t_s")?;
    let q: Vec<Vec<f64>> =
        (1..=ipc_types::JOINT_COUNT).map(|j| columns.column(&format!("q{j}_rad"))).collect::<Result<_, _>>()?;
    let samples = (0..t.len()).map(|k| (t[k], std::array::from_fn(|j| q[j][k]))).collect();
    let build = Box::new(move || parsed.build().expect("built once already"));
    Ok(Box::new(Samples::<{ ipc_types::JOINT_COUNT }> { law, name: name.to_owned(), build, samples }))
}
