//! What the fuzz targets share: the scenarios they build laws from, and the checks each input must
//! pass. Every check panics on a violation, which libFuzzer reports as a crash and saves as an
//! artifact. The same properties run under `cargo test` as proptest properties (see README.md).

use controller::{ControlLaw, ControllerScenario, PtppcParams, StepOutput, TdParams};
use ipc_types::{CONTRACT_VERSION, TorqueCommand, status};
use std::sync::OnceLock;

/// Scenario S1 (PTPPC).
pub const S1: &str = include_str!("../../../scenarios/s1.toml");
/// Scenario S5 (traditional PPC).
pub const S5: &str = include_str!("../../../scenarios/s5.toml");

/// The replay's output header.
pub const OUTPUT_HEADER: &str = "t,tau1,tau2,tau3,tau4,tau5,tau6,status";

/// The torque limit of S1 and S5, N m.
pub const SCENARIO_TORQUE_LIMIT_NM: f64 = 100.0;

/// Every status bit a step may set: the six joints' clamp bits and bits 16–20.
pub const DEFINED_STEP_BITS: u32 = 0x3f
    | (0x3f << 8)
    | status::REJECTED_NON_FINITE
    | status::REJECTED_OUT_OF_ORDER
    | status::TORQUE_SATURATED
    | status::NOT_STARTED
    | status::TD_SATURATED;

/// Whether a refusal's message points somewhere (the property tests' rule,
/// [`scenario_mutations::names_a_place`]). Panics (a finding) if it is empty or points nowhere.
pub fn assert_names_a_place(reader: &str, message: &str) {
    assert!(!message.trim().is_empty(), "{reader}: an error with an empty message");
    assert!(scenario_mutations::names_a_place(message), "{reader}: the error names no key, table or line: {message:?}");
}

/// A scenario parsed once per process.
pub fn scenario(text: &'static str, cell: &'static OnceLock<ControllerScenario>) -> &'static ControllerScenario {
    cell.get_or_init(|| ControllerScenario::from_toml_str(text).expect("the scenario is valid"))
}

/// Checks the rows a replay wrote: the output header, then `t`, six finite torques within
/// `limit`, and a decimal status word; a rejected row carries zero torque. Returns (rows,
/// rejected rows).
pub fn check_replay_output(output: &[u8], limit: f64) -> (u64, u64) {
    let text = std::str::from_utf8(output).expect("the output is UTF-8");
    let mut lines = text.lines();
    let (mut rows, mut rejected) = (0, 0);
    match lines.next() {
        None => return (0, 0),
        Some(header) => assert_eq!(header, OUTPUT_HEADER),
    }
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 8, "output row {line:?}");
        cells[0].parse::<f64>().unwrap_or_else(|_| panic!("output t {:?} is not a number", cells[0]));
        let mut tau = [0.0; 6];
        for i in 0..6 {
            tau[i] = cells[i + 1].parse::<f64>().unwrap_or_else(|_| panic!("output tau {:?}", cells[i + 1]));
            assert!(tau[i].is_finite() && tau[i].abs() <= limit, "output row {line:?}: tau{} = {}", i + 1, tau[i]);
        }
        let bits: u32 = cells[7].parse().unwrap_or_else(|_| panic!("output status {:?}", cells[7]));
        if bits & status::REJECTED_MASK != 0 {
            rejected += 1;
            assert_eq!(tau, [0.0; 6], "a rejected row must carry the safe output: {line:?}");
        }
        rows += 1;
    }
    (rows, rejected)
}

/// Checks one output of a started law: finite torques within `limit`, defined bits only.
pub fn assert_bounded(out: &StepOutput, limit: &[f64; 6]) {
    for i in 0..6 {
        assert!(out.tau_nm[i].is_finite(), "tau[{i}] = {} is not finite ({:#x})", out.tau_nm[i], out.status.0);
        assert!(out.tau_nm[i].abs() <= limit[i], "|tau[{i}]| = {} exceeds the limit {}", out.tau_nm[i], limit[i]);
    }
    assert_eq!(out.status.0 & !DEFINED_STEP_BITS, 0, "undefined status bits in {:#x}", out.status.0);
}

/// Bit-identical outputs.
pub fn same_bits(a: &StepOutput, b: &StepOutput) -> bool {
    a.status == b.status && a.tau_nm.iter().zip(&b.tau_nm).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// S1's typed parameters with the given torque limits and TD sub-steps.
pub fn s1_params(torque_limit_nm: [f64; 6], substeps: u32) -> PtppcParams {
    let s1 = PtppcParams::paper_s1();
    PtppcParams { torque_limit_nm, td: TdParams { substeps, ..s1.td }, ..s1 }
}

/// A started law and the model of what it must answer: the last accepted time, the samples seen
/// since a gap (the re-synchronisation rule of `controller::tracking`), and a copy of the law that
/// sees only the accepted samples.
pub struct StepChecker<L: ControlLaw + Clone> {
    law: L,
    shadow: L,
    limit: [f64; 6],
    t_prev: f64,
    /// (samples seen since a gap longer than `MAX_SAMPLE_INTERVAL_S`, the last one's time).
    since_gap: Option<(u32, f64)>,
    /// Whether the last accepted sample re-synchronised the clock.
    resynced: bool,
}

impl<L: ControlLaw + Clone> StepChecker<L> {
    /// Starts `law` on (t0, q0), which must be a valid first sample.
    pub fn start(mut law: L, limit: [f64; 6], t0: f64, q0: &[f64; 6]) -> Self {
        let first = law.start(t0, q0).expect("a first sample inside the funnels starts the law");
        assert_bounded(&first, &limit);
        assert!(!first.status.is_rejected(), "first output {:#x}", first.status.0);
        let shadow = law.clone();
        Self { law, shadow, limit, t_prev: t0, since_gap: None, resynced: false }
    }

    /// The last accepted sample's time.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// Steps the law on (t, q) and checks the answer against the model; returns it.
    pub fn step(&mut self, t: f64, q: &[f64; 6]) -> StepOutput {
        let out = self.law.step(t, q);
        assert_bounded(&out, &self.limit);
        if !t.is_finite() || q.iter().any(|v| !v.is_finite()) {
            assert!(
                same_bits(&out, &StepOutput::safe(status::REJECTED_NON_FINITE)),
                "(t = {t}, q = {q:?}) is not finite: expected the safe output with REJECTED_NON_FINITE, got {out:?}"
            );
        } else if !self.in_order(t) {
            assert!(
                same_bits(&out, &StepOutput::safe(status::REJECTED_OUT_OF_ORDER)),
                "t = {t} is not after {}: expected the safe output with REJECTED_OUT_OF_ORDER, got {out:?}",
                self.t_prev
            );
        } else {
            self.t_prev = t;
            let s = out.status.0;
            assert_eq!(s & (status::REJECTED_OUT_OF_ORDER | status::NOT_STARTED), 0, "accepted but {s:#x}");
            if s & status::REJECTED_NON_FINITE != 0 {
                assert_eq!(out.tau_nm, [0.0; 6], "a torque mapped to the safe output is zero");
            } else {
                let at_limit = (0..6).any(|i| out.tau_nm[i].abs() == self.limit[i]);
                assert_eq!(s & status::TORQUE_SATURATED != 0, at_limit, "TORQUE_SATURATED vs {:?}", out.tau_nm);
            }
            if self.resynced {
                // The TD restarted on the samples after the gap: the shadow goes on from here.
                self.shadow = self.law.clone();
            } else {
                let shadow = self.shadow.step(t, q);
                assert!(same_bits(&out, &shadow), "the rejected samples changed the state: {out:?} vs {shadow:?}");
            }
        }
        out
    }

    /// Whether the finite time `t` is accepted: in order within `MAX_SAMPLE_INTERVAL_S` of the
    /// last accepted one, or the `RESYNC_SAMPLES`-th consecutive in-order sample after a longer
    /// gap (then `resynced` is set). Updates the model.
    fn in_order(&mut self, t: f64) -> bool {
        use controller::tracking::{MAX_SAMPLE_INTERVAL_S, RESYNC_SAMPLES};
        self.resynced = false;
        if t <= self.t_prev {
            return false;
        }
        if t - self.t_prev > MAX_SAMPLE_INTERVAL_S {
            let seen = match self.since_gap {
                Some((n, last)) if t > last && t - last <= MAX_SAMPLE_INTERVAL_S => n + 1,
                _ => 1,
            };
            if seen < RESYNC_SAMPLES {
                self.since_gap = Some((seen, t));
                return false;
            }
            self.resynced = true;
        }
        self.since_gap = None;
        true
    }
}

/// The plant's acceptance rule for a command, replicated from `fn acceptable` in
/// `plant/src/bin/plant/cycle_loop.rs` (private to the binary): right version, finite torques.
pub fn plant_accepts(cmd: &TorqueCommand) -> bool {
    cmd.contract_version == CONTRACT_VERSION && cmd.tau_nm.iter().all(|t| t.is_finite())
}

/// Reads an `f64` from 8 bytes (zero-padded), native-endian.
pub fn f64_at(bytes: &[u8]) -> f64 {
    f64::from_bits(u64_at(bytes))
}

/// Reads a `u64` from up to 8 bytes (zero-padded), native-endian.
pub fn u64_at(bytes: &[u8]) -> u64 {
    let mut b = [0u8; 8];
    let n = bytes.len().min(8);
    b[..n].copy_from_slice(&bytes[..n]);
    u64::from_ne_bytes(b)
}
