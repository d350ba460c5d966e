//! The same PTPPC for a 7-joint arm (`N = 7`, a redundant arm's joint count): built in code,
//! driven toward a set-point through a toy plant of decoupled joint inertias at 1 kHz, it settles
//! inside its steady bound α^T_q by the prescribed time T. Prints each joint's final error against
//! that bound.
//!
//! Run: `cargo run -p controller --example seven_joints --no-default-features`.
//!
//! The plant is that of `embed_ptppc` with one more joint: I_i q̈_i = τ_i, semi-implicit Euler,
//! inertias of 10–120 kg m² (reflected rotor inertia included, as in `models/space_arm.urdf`).

use controller::{ControlLaw, FunnelParams, Ptppc, PtppcParams, Reference, TdParams};

const N: usize = 7;
const H: f64 = 1e-3; // control period, s
const DURATION_S: f64 = 12.0;
const INERTIA_KG_M2: [f64; N] = [118.0, 112.0, 65.0, 30.0, 11.0, 10.5, 10.2];
const TARGET_DEG: [f64; N] = [20.0, -35.0, 15.0, 40.0, -25.0, 30.0, 10.0];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params: PtppcParams<N> = PtppcParams {
        delta: 0.9,
        gamma: 0.8,
        xi: 1.2, // Theorem 1: ξ > max H_q, ≈ 1.00 1/s for these funnels and T
        k: [3.0, 25.0, 10.0, 6.0, 8.0, 25.0, 5.0],
        settling_time_s: 8.0,
        torque_limit_nm: [100.0; N],
        funnel_q: FunnelParams::uniform(1.32, 0.01),
        funnel_x: FunnelParams::uniform(1.72, 0.1),
        td: TdParams::default(),
    };
    let mut law: Ptppc<N> = Ptppc::new(params, Reference::SetPoint { q_rad: TARGET_DEG.map(f64::to_radians) })?;

    let (mut q, mut qd) = ([0.0; N], [0.0; N]);
    let mut tau = law.start(0.0, &q)?.tau_nm;
    // Largest |q̃| of each joint from T on: what "settled by T" has to bound.
    let mut worst_after_t = [0.0f64; N];
    let steps = (DURATION_S / H).round() as u64;
    for k in 1..=steps {
        for i in 0..N {
            qd[i] += H * tau[i] / INERTIA_KG_M2[i];
            q[i] += H * qd[i];
        }
        let t = k as f64 * H;
        let out = law.step(t, &q);
        if out.status.is_rejected() {
            return Err(format!("step {k} rejected: status {:#x}", out.status.0).into());
        }
        tau = out.tau_nm;
        if t >= params.settling_time_s {
            for i in 0..N {
                worst_after_t[i] = worst_after_t[i].max(law.diagnostics().q_err_rad[i].abs());
            }
        }
    }

    let d = law.diagnostics();
    let t_s = params.settling_time_s;
    println!("PTPPC, {N} joints, {DURATION_S} s at 1 kHz to {TARGET_DEG:?} deg; T = {t_s} s");
    for i in 0..N {
        let bound = params.funnel_q.steady[i];
        let verdict = if worst_after_t[i] < bound { "settled" } else { "NOT settled" };
        println!(
            "joint {}: final |q~| = {:.3e} rad, worst after T = {:.3e} rad, steady bound {bound} rad: {verdict}",
            i + 1,
            d.q_err_rad[i].abs(),
            worst_after_t[i]
        );
    }
    println!("funnel clamps: {}, saturated steps: {}", law.counters().funnel_clamps(), law.counters().saturated);
    Ok(())
}
