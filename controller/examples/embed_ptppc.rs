//! The PTPPC in a loop of your own: a 6-joint law built in code drives a toy plant, decoupled
//! joint inertias I_i q̈_i = τ_i integrated by semi-implicit Euler at 1 kHz, for 10 s toward a
//! set-point, then prints each joint's final |q̃| and whether it stayed inside its funnel.
//!
//! Run: `cargo run -p controller --example embed_ptppc --no-default-features`.
//!
//! The inertias are about those the paper's arm shows each joint at q = 0, each with the 10 kg m²
//! armature of `models/space_arm.urdf`. A much lighter joint would break the sampled-data limit
//! α^T_x ≥ √(k (4/(1+δ))² h / (2 I)) at h = 1 ms (docs/model-and-limits.md, "Sampled-data
//! limit"): the law would ring at the sample rate instead of settling.

use controller::{ControlLaw, FunnelParams, Ptppc, PtppcParams, Reference, TdParams};

const H: f64 = 1e-3; // control period, s
const DURATION_S: f64 = 10.0;
const INERTIA_KG_M2: [f64; 6] = [115.0, 110.0, 30.0, 10.5, 11.0, 10.2];
const TARGET_DEG: [f64; 6] = [30.0, 30.0, 30.0, 10.0, 30.0, 15.0];

/// Whether e lies inside the funnel (−δα, α) (wide side positive) or (−α, δα).
fn inside(e: f64, alpha: f64, delta: f64, wide_side_positive: bool) -> bool {
    if wide_side_positive { e > -delta * alpha && e < alpha } else { e > -alpha && e < delta * alpha }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = PtppcParams {
        delta: 0.9,
        gamma: 0.8,
        xi: 1.2, // Theorem 1: ξ > max H_q, ≈ 1.00 1/s for these funnels and T
        k: [3.0, 25.0, 6.0, 8.0, 25.0, 5.0],
        settling_time_s: 8.0,
        torque_limit_nm: [100.0; 6],
        funnel_q: FunnelParams::uniform(1.32, 0.01),
        funnel_x: FunnelParams::uniform(1.72, 0.1),
        td: TdParams::default(),
    };
    let mut law = Ptppc::new(params, Reference::SetPoint { q_rad: TARGET_DEG.map(f64::to_radians) })?;

    let (mut q, mut qd) = ([0.0; 6], [0.0; 6]);
    let mut tau = law.start(0.0, &q)?.tau_nm;
    let mut stayed_inside = [true; 6];
    let steps = (DURATION_S / H).round() as u64;
    for k in 1..=steps {
        // The plant: the torque is held over one period; velocity first, then angle.
        for i in 0..6 {
            qd[i] += H * tau[i] / INERTIA_KG_M2[i];
            q[i] += H * qd[i];
        }
        let out = law.step(k as f64 * H, &q);
        if out.status.is_rejected() {
            return Err(format!("step {k} rejected: status {:#x}", out.status.0).into());
        }
        tau = out.tau_nm;
        let d = law.diagnostics();
        for i in 0..6 {
            stayed_inside[i] &= inside(d.q_err_rad[i], d.alpha_q[i], d.delta, d.q_branch_non_negative[i]);
        }
    }

    let d = law.diagnostics();
    let (t_s, bound) = (params.settling_time_s, params.xi_lower_bound());
    println!("PTPPC, 6 joints, {DURATION_S} s at 1 kHz to {TARGET_DEG:?} deg; T = {t_s} s, max H_q = {bound:.3} 1/s");
    for i in 0..6 {
        let verdict = if stayed_inside[i] { "yes" } else { "no" };
        println!(
            "joint {}: |q~| = {:.3e} rad, steady bound {} rad, inside its funnel throughout: {verdict}",
            i + 1,
            d.q_err_rad[i].abs(),
            params.funnel_q.steady[i]
        );
    }
    println!("funnel clamps: {}, saturated steps: {}", law.counters().funnel_clamps(), law.counters().saturated);
    Ok(())
}
