//! Property: the control step on arbitrary `f64` input.
//!
//! A PTPPC built from typed parameters (random torque limits, TD sub-steps and reference), started
//! on a valid first sample, is fed arbitrary sequences of (t, q): NaN, ±inf, subnormals, huge
//! values, and times that go forward, repeat, go back or jump anywhere. For every output:
//!
//! * every torque is finite and |τ_i| ≤ the joint's torque limit;
//! * a non-finite input is answered with exactly the safe output (zero torque) and exactly
//!   `REJECTED_NON_FINITE`; a finite input whose time is not after the last accepted one, with
//!   exactly `REJECTED_OUT_OF_ORDER`;
//! * an accepted input carries neither of those two bits (nor `NOT_STARTED`, `DEADLINE_MISSED`,
//!   clamp bits of joints that do not exist, or undefined bits); `TORQUE_SATURATED` is set iff a
//!   torque sits at its limit (or was mapped to the safe output);
//! * a rejected input leaves the state alone: a copy of the law fed only the accepted inputs gives
//!   bit-identical outputs, and the rejection counters match the inputs;
//! * a time more than `MAX_SAMPLE_INTERVAL_S` after the last accepted one is rejected, unless it
//!   completes `RESYNC_SAMPLES` consecutive in-order samples after such a gap: that one is a
//!   normal step (the re-synchronisation, modelled here apart from the law's code).
//!
//! Runs under `cargo test` (no feature needed). `PROPTEST_CASES` overrides the case count.

use controller::{ControlLaw, Ptppc, PtppcParams, Reference, StepOutput, TdParams};
use ipc_types::status;
use proptest::prelude::*;

/// Every status bit the step may set (clamp bits of the six joints, and bits 16–20).
const DEFINED_STEP_BITS: u32 = 0x3f
    | (0x3f << 8)
    | status::REJECTED_NON_FINITE
    | status::REJECTED_OUT_OF_ORDER
    | status::TORQUE_SATURATED
    | status::NOT_STARTED
    | status::TD_SATURATED;

/// What the sample-order rule makes of a finite sample.
#[derive(Debug, PartialEq)]
enum Verdict {
    Accept,
    Reject,
    Resync,
}

/// The sample-order rule, restated from its documentation (`controller::tracking`): in order
/// within `MAX_SAMPLE_INTERVAL_S` is accepted; after a longer gap, `RESYNC_SAMPLES` consecutive
/// in-order samples re-synchronise on the last of them.
struct OrderModel {
    t_prev: f64,
    /// (samples seen since a gap, the last one's time).
    run: Option<(u32, f64)>,
}

impl OrderModel {
    fn judge(&mut self, t: f64) -> Verdict {
        use controller::tracking::{MAX_SAMPLE_INTERVAL_S, RESYNC_SAMPLES};
        if t <= self.t_prev {
            return Verdict::Reject;
        }
        if t - self.t_prev <= MAX_SAMPLE_INTERVAL_S {
            self.t_prev = t;
            self.run = None;
            return Verdict::Accept;
        }
        let seen = match self.run {
            Some((n, last)) if t > last && t - last <= MAX_SAMPLE_INTERVAL_S => n + 1,
            _ => 1,
        };
        if seen < RESYNC_SAMPLES {
            self.run = Some((seen, t));
            Verdict::Reject
        } else {
            self.t_prev = t;
            self.run = None;
            Verdict::Resync
        }
    }
}

/// S1's typed parameters with the given torque limits and TD sub-steps.
fn params(torque_limit_nm: [f64; 6], substeps: u32) -> PtppcParams {
    let s1 = PtppcParams::paper_s1();
    PtppcParams { torque_limit_nm, td: TdParams { substeps, ..s1.td }, ..s1 }
}

/// An `f64` that is often hostile: NaN (of several payloads), ±inf, ±0, subnormals, the extremes,
/// or any bit pattern at all.
fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<u64>().prop_map(f64::from_bits),
        1 => Just(f64::NAN),
        1 => Just(-f64::NAN),
        1 => Just(f64::from_bits(0x7ff0_0000_0000_0001)), // signalling NaN
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::from_bits(1)),                     // smallest subnormal
        1 => Just(-f64::MIN_POSITIVE / 2.0),              // a negative subnormal
        1 => Just(f64::MAX),
        1 => Just(f64::MIN),
        1 => Just(f64::EPSILON),
        1 => (-300i32..=308).prop_map(|e| 10f64.powi(e)),
        1 => (-300i32..=308).prop_map(|e| -(10f64.powi(e))),
    ]
}

/// How one sample's time is chosen, relative to the last accepted sample's.
#[derive(Debug, Clone)]
enum TimeInput {
    /// t_prev + dt, dt > 0 in a plausible range (most samples).
    Advance(f64),
    /// Exactly t_prev again.
    Repeat,
    /// t_prev − dt.
    Back(f64),
    /// The next representable number after t_prev (the smallest forward step there is).
    NextUp,
    /// Any value at all.
    Absolute(f64),
    /// The previous sample's time (accepted or not) + dt: after a gap, runs of these
    /// re-synchronise the clock.
    FollowLast(f64),
}

/// How one joint's angle is chosen.
#[derive(Debug, Clone)]
enum AngleInput {
    /// The reference plus a small offset (inside or near the funnel).
    Near(f64),
    /// Any value at all.
    Absolute(f64),
}

fn time_input() -> impl Strategy<Value = TimeInput> {
    prop_oneof![
        6 => prop_oneof![1e-6..0.1f64, Just(1e-3), 1e-300..1e-6f64, 0.1..1e6f64].prop_map(TimeInput::Advance),
        1 => Just(TimeInput::Repeat),
        1 => prop_oneof![1e-9..10.0f64, hostile_f64()].prop_map(TimeInput::Back),
        1 => Just(TimeInput::NextUp),
        2 => hostile_f64().prop_map(TimeInput::Absolute),
        3 => prop_oneof![1e-4..2e-3f64, 0.5..3.0f64].prop_map(TimeInput::FollowLast),
    ]
}

fn angle_input() -> impl Strategy<Value = AngleInput> {
    prop_oneof![
        4 => (-1.5..1.5f64).prop_map(AngleInput::Near),
        1 => hostile_f64().prop_map(AngleInput::Absolute),
    ]
}

/// One sample: a time and six angles, with the sample made entirely well-behaved half the time
/// (so the law keeps running between hostile samples).
fn sample_input() -> impl Strategy<Value = (TimeInput, [AngleInput; 6])> {
    prop_oneof![
        1 => ((1e-4..2e-3f64).prop_map(TimeInput::Advance), proptest::array::uniform6((-0.3..0.3f64).prop_map(AngleInput::Near))),
        1 => (time_input(), proptest::array::uniform6(angle_input())),
    ]
}

fn reference() -> impl Strategy<Value = Reference> {
    prop_oneof![
        proptest::array::uniform6(-1.0..1.0f64).prop_map(|q_rad| Reference::SetPoint { q_rad }),
        Just(Reference::paper_eq51()),
    ]
}

/// Everything one case needs.
#[derive(Debug, Clone)]
struct Case {
    torque_limit_nm: [f64; 6],
    substeps: u32,
    reference: Reference,
    t0: f64,
    /// q0 − q_r(t0), inside the funnel (|·| < α⁰_q = 1.32, and ξ·|·| < α⁰_x).
    q0_offset: [f64; 6],
    samples: Vec<(TimeInput, [AngleInput; 6])>,
}

fn case() -> impl Strategy<Value = Case> {
    (
        proptest::array::uniform6(prop_oneof![0.01..200.0f64, Just(100.0), Just(1e-9), Just(1e300)]),
        1u32..=3,
        reference(),
        prop_oneof![Just(0.0), -1e3..1e3f64, -1e12..1e12f64],
        proptest::array::uniform6(-1.0..1.0f64),
        proptest::collection::vec(sample_input(), 1..48),
    )
        .prop_map(|(torque_limit_nm, substeps, reference, t0, q0_offset, samples)| Case {
            torque_limit_nm,
            substeps,
            reference,
            t0,
            q0_offset,
            samples,
        })
}

fn same_bits(a: &StepOutput, b: &StepOutput) -> bool {
    a.status == b.status && a.tau_nm.iter().zip(&b.tau_nm).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn check_bounded(out: &StepOutput, limit: &[f64; 6]) -> Result<(), TestCaseError> {
    for i in 0..6 {
        prop_assert!(out.tau_nm[i].is_finite(), "tau[{i}] = {} is not finite ({:#x})", out.tau_nm[i], out.status.0);
        prop_assert!(out.tau_nm[i].abs() <= limit[i], "|tau[{i}]| = {} exceeds the limit {}", out.tau_nm[i], limit[i]);
    }
    prop_assert_eq!(out.status.0 & !DEFINED_STEP_BITS, 0, "undefined status bits in {:#x}", out.status.0);
    Ok(())
}

fn run_case(c: &Case) -> Result<(), TestCaseError> {
    let p = params(c.torque_limit_nm, c.substeps);
    let mut law = Ptppc::new(p, c.reference).expect("S1's parameters with a positive torque limit are valid");
    let (q_ref0, _) = c.reference.at(c.t0);
    let q0: [f64; 6] = std::array::from_fn(|i| q_ref0[i] + c.q0_offset[i]);
    let first = law.start(c.t0, &q0);
    prop_assert!(first.is_ok(), "a first sample inside the funnels must start the law: {:?}", first);
    let first = first.unwrap();
    check_bounded(&first, &c.torque_limit_nm)?;
    prop_assert!(!first.status.is_rejected(), "first output {:#x}", first.status.0);

    // The shadow law sees only the accepted samples.
    let mut shadow = law.clone();
    let mut order = OrderModel { t_prev: c.t0, run: None };
    let (mut accepted, mut non_finite, mut out_of_order, mut mapped_to_safe, mut resyncs) =
        (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut t_last = c.t0;
    for (k, (time, angles)) in c.samples.iter().enumerate() {
        let t_prev = order.t_prev;
        let t = match *time {
            TimeInput::FollowLast(dt) => t_last + dt,
            TimeInput::Advance(dt) => t_prev + dt,
            TimeInput::Repeat => t_prev,
            TimeInput::Back(dt) => t_prev - dt,
            TimeInput::NextUp => t_prev.next_up(),
            TimeInput::Absolute(t) => t,
        };
        let (q_ref, _) = c.reference.at(if t.is_finite() { t } else { t_prev });
        let q: [f64; 6] = std::array::from_fn(|i| match angles[i] {
            AngleInput::Near(offset) => q_ref[i] + offset,
            AngleInput::Absolute(v) => v,
        });
        let out = law.step(t, &q);
        if t.is_finite() {
            t_last = t;
        }
        check_bounded(&out, &c.torque_limit_nm)?;
        let finite = t.is_finite() && q.iter().all(|v| v.is_finite());
        let verdict = if finite { order.judge(t) } else { Verdict::Reject };
        if !finite {
            non_finite += 1;
            prop_assert!(
                same_bits(&out, &StepOutput::safe(status::REJECTED_NON_FINITE)),
                "sample {k} (t = {t}, q = {q:?}) is not finite: expected the safe output with REJECTED_NON_FINITE, got {out:?}"
            );
        } else if verdict == Verdict::Reject {
            out_of_order += 1;
            prop_assert!(
                same_bits(&out, &StepOutput::safe(status::REJECTED_OUT_OF_ORDER)),
                "sample {k}: t = {t} is not after {t_prev} or too far after it: expected the safe output with REJECTED_OUT_OF_ORDER, got {out:?}"
            );
        } else {
            accepted += 1;
            let s = out.status.0;
            prop_assert_eq!(
                s & (status::REJECTED_OUT_OF_ORDER | status::NOT_STARTED),
                0,
                "sample {} (t = {}, q = {:?}) accepted but flagged {:#x}",
                k,
                t,
                q,
                s
            );
            if s & status::REJECTED_NON_FINITE != 0 {
                // A finite sample whose torque could not be computed finitely: the step maps it to
                // the safe output (zero torque) rather than send it.
                mapped_to_safe += 1;
                prop_assert_eq!(out.tau_nm, [0.0; 6]);
            } else {
                let at_limit = (0..6).any(|i| out.tau_nm[i].abs() == c.torque_limit_nm[i]);
                prop_assert_eq!(
                    s & status::TORQUE_SATURATED != 0,
                    at_limit,
                    "TORQUE_SATURATED ({:#x}) disagrees with the torques {:?} and limits {:?}",
                    s,
                    out.tau_nm,
                    c.torque_limit_nm
                );
            }
            if verdict == Verdict::Resync {
                // The TD restarted on the samples after the gap, which the shadow never saw: it
                // goes on from the re-synchronised law.
                resyncs += 1;
                shadow = law.clone();
            } else {
                let shadow_out = shadow.step(t, &q);
                prop_assert!(
                    same_bits(&out, &shadow_out),
                    "sample {k}: a law that also saw the rejected samples answered {out:?}, one that did not {shadow_out:?}"
                );
            }
        }
    }
    let counters = law.counters();
    prop_assert_eq!(counters.steps, 1 + accepted);
    prop_assert_eq!(counters.rejected_out_of_order, out_of_order);
    prop_assert_eq!(counters.resyncs, resyncs);
    prop_assert_eq!(counters.rejected_non_finite, non_finite + mapped_to_safe);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_torque_is_finite_and_limited_and_every_rejection_is_the_safe_output(c in case()) {
        run_case(&c)?;
    }

    #[test]
    fn a_step_before_start_is_not_started_whatever_the_input(t in hostile_f64(), q in proptest::array::uniform6(hostile_f64())) {
        let mut law = Ptppc::new(params([100.0; 6], 1), Reference::SetPoint { q_rad: [0.5; 6] }).unwrap();
        let out = law.step(t, &q);
        prop_assert!(same_bits(&out, &StepOutput::safe(status::NOT_STARTED)), "{:?}", out);
    }

    #[test]
    fn a_first_sample_either_starts_the_law_with_bounded_torques_or_is_refused(
        t0 in hostile_f64(),
        q0 in proptest::array::uniform6(prop_oneof![3 => -2.0..2.0f64, 1 => hostile_f64()]),
    ) {
        let limit = [100.0; 6];
        let mut law = Ptppc::new(params(limit, 1), Reference::SetPoint { q_rad: [0.5; 6] }).unwrap();
        match law.start(t0, &q0) {
            Ok(out) => {
                prop_assert!(t0.is_finite() && q0.iter().all(|q| q.is_finite()));
                check_bounded(&out, &limit)?;
                prop_assert!(!out.status.is_rejected(), "{:#x}", out.status.0);
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
