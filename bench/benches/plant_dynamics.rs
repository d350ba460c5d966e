//! Compute time of the plant's dynamics: ABA, CRBA and RNEA of the space arm, and one full plant step.
//!
//! Every call is timed on its own (`Instant` before and after) into an HDR histogram in nanoseconds,
//! then p50 / p99 / p99.9 / max are printed beside what Pinocchio 4.1 reaches on the same kind of model
//! (12-DoF floating base) on this kind of machine (docs/model-and-limits.md#pinocchio-reference-timings;
//! our own figures are in docs/performance.md, "Plant dynamics"). Those are anchors from an earlier
//! run, not measured beside ours, so the ratio (ours / Pinocchio's at p50; the goal for ABA is ≤ 1.0)
//! drifts with the host's load.
//!
//! Inputs cycle through 1024 seeded random states so that no call sees the same numbers twice in a row.
//! The clock's own cost (one `Instant::now()` pair) is measured and printed; it is included in every
//! figure, so the figures are upper bounds.
//!
//! Run: `cargo bench -p bench --bench plant_dynamics` (release profile).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use hdrhistogram::Histogram;
use ipc_types::JOINT_COUNT;
use plant::Plant;
use plant::config::PlantConfig;
use plant::dynamics::{aba, crba, rnea_bias};
use plant::math::{JointVector, UnitQuaternion, Vector3, Vector6};
use plant::model::ArmModel;
use plant::state::{GeneralizedForce, State};

/// Calls timed per measured function.
const CALLS: usize = 200_000;
/// Untimed calls before each measurement (caches, branch predictors, CPU frequency).
const WARMUP: usize = 20_000;
/// Number of distinct inputs cycled through.
const INPUTS: usize = 1024;
/// Control period of the plant step (s).
const PERIOD_S: f64 = 1e-3;

/// Pinocchio 4.1, 12-DoF floating-base model of this arm, p50 on a 2-vCPU VM, ns
/// (docs/model-and-limits.md#pinocchio-reference-timings).
const PINOCCHIO_ABA_NS: f64 = 1950.0;
const PINOCCHIO_CRBA_NS: f64 = 450.0;
const PINOCCHIO_RNEA_NS: f64 = 840.0;

/// xorshift64*: seeded inputs, identical on every run.
struct XorShift(u64);

impl XorShift {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        lo + (hi - lo) * (bits as f64 / (1u64 << 53) as f64)
    }
}

fn new_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, 60_000_000_000, 3).expect("valid histogram bounds")
}

/// Times `CALLS` calls of `f(i)` one by one, after `WARMUP` untimed calls.
fn measure(mut f: impl FnMut(usize)) -> Histogram<u64> {
    for i in 0..WARMUP {
        f(i);
    }
    let mut hist = new_histogram();
    for i in 0..CALLS {
        let start = Instant::now();
        f(i);
        let ns = start.elapsed().as_nanos() as u64;
        hist.saturating_record(ns.max(1));
    }
    hist
}

fn report(name: &str, hist: &Histogram<u64>, reference_ns: Option<f64>) {
    let p50 = hist.value_at_quantile(0.50);
    let reference = match reference_ns {
        Some(r) => format!("{:>9.0} {:>7.2}x", r, p50 as f64 / r),
        None => format!("{:>9} {:>8}", "-", "-"),
    };
    println!(
        "{:<34} {:>8} {:>8} {:>8} {:>8} {:>9} {}",
        name,
        hist.len(),
        p50,
        hist.value_at_quantile(0.99),
        hist.value_at_quantile(0.999),
        hist.max(),
        reference
    );
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = PlantConfig::default();
    let model: ArmModel<JOINT_COUNT> = config.load_model(&root).expect("models/space_arm.urdf loads");

    let mut rng = XorShift(0x5eed_1234_abcd_0001);
    let states: Vec<State<JOINT_COUNT>> = (0..INPUTS)
        .map(|_| State {
            base_position: Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
            base_orientation: UnitQuaternion::from_scaled_axis(Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0))),
            base_velocity: Vector6::from_fn(|_, _| rng.uniform(-0.5, 0.5)),
            q: JointVector::from_fn(|_, _| rng.uniform(-3.0, 3.0)),
            qd: JointVector::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
        })
        .collect();
    let forces: Vec<GeneralizedForce<JOINT_COUNT>> = (0..INPUTS)
        .map(|_| GeneralizedForce {
            base: Vector6::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
            joints: JointVector::from_fn(|_, _| rng.uniform(-10.0, 10.0)),
        })
        .collect();

    let clock = measure(|_| {
        black_box(());
    });
    let aba_hist = measure(|i| {
        let k = i % INPUTS;
        black_box(aba(black_box(&model), black_box(&states[k]), black_box(&forces[k])));
    });
    let crba_hist = measure(|i| {
        black_box(crba(black_box(&model), black_box(&states[i % INPUTS].q)));
    });
    let rnea_hist = measure(|i| {
        black_box(rnea_bias(black_box(&model), black_box(&states[i % INPUTS])));
    });

    // One full plant step of the S1 plant (PD and disturbance on), driven by a joint PD towards the
    // S1 set-point computed outside the timed region, so the run stays physical for all 2.2e5 steps.
    let q_ref = [30.0f64, 30.0, 30.0, 10.0, 30.0, 15.0].map(f64::to_radians);
    let step_hist = |substeps: u32| {
        let cfg = PlantConfig { substeps, ..config.clone() };
        let mut plant = Plant::new(model.clone(), &cfg).expect("valid default configuration");
        let mut hist = new_histogram();
        for k in 0..(WARMUP + CALLS) {
            let s = plant.state();
            let torque: [f64; JOINT_COUNT] = std::array::from_fn(|j| -50.0 * (s.q[j] - q_ref[j]) - 100.0 * s.qd[j]);
            let t_k = k as f64 * PERIOD_S;
            let start = Instant::now();
            let record = plant
                .step(black_box(&torque), black_box(t_k), black_box(PERIOD_S))
                .expect("the plant step stays finite");
            let ns = start.elapsed().as_nanos() as u64;
            black_box(record);
            if k >= WARMUP {
                hist.saturating_record(ns.max(1));
            }
        }
        hist
    };
    let step_default = step_hist(config.substeps);
    let step_10 = step_hist(10);

    println!("plant dynamics, space arm ({JOINT_COUNT} joints + floating base), times in ns");
    println!(
        "clock overhead (empty timed call): p50 {} ns, included in every figure below",
        clock.value_at_quantile(0.5)
    );
    println!(
        "{:<34} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>8}",
        "measure", "calls", "p50", "p99", "p99.9", "max", "pinoc.p50", "ratio"
    );
    report("forward dynamics (ABA)", &aba_hist, Some(PINOCCHIO_ABA_NS));
    report("mass matrix (CRBA)", &crba_hist, Some(PINOCCHIO_CRBA_NS));
    report("bias forces (RNEA, a = 0)", &rnea_hist, Some(PINOCCHIO_RNEA_NS));
    report(&format!("plant step, {} RK4 substep(s)", config.substeps), &step_default, None);
    report("plant step, 10 RK4 substeps", &step_10, None);
    let ratio = aba_hist.value_at_quantile(0.5) as f64 / PINOCCHIO_ABA_NS;
    println!(
        "ABA p50 is {:.2}x Pinocchio's 1.95 us (goal <= 1.0x): {}",
        ratio,
        if ratio <= 1.0 { "met" } else { "NOT met" }
    );
}
