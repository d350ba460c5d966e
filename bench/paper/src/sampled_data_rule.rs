//! The sampled-data rule (docs/model-and-limits.md#sampled-data-limit): near steady state the law
//! damps x with a gain c ≈ k (4/(1+δ))²/α_x², and a loop sampled every h seconds stays stable
//! only while c·h/I < 2, with I the joint's diagonal of the mass matrix D(q0) (armature
//! included). Necessary, not sufficient: the differentiator's lag makes the measured limit
//! tighter.

use crate::sweep::point_scenario::CheckError;
use controller::ControllerScenario;
use ipc_types::JOINT_COUNT;
use plant::config::PlantConfig;
use std::path::Path;

/// Per joint: I (kg m²) and k, from the scenario `text` whose file is in `scenario_dir` (its
/// model loaded from there, D(q0) computed). Refused as the controller and the plant refuse it.
pub fn joint_inertias_and_gains(text: &str, scenario_dir: &Path) -> Result<Vec<(f64, f64)>, CheckError> {
    let scenario = ControllerScenario::from_toml_str(text)?;
    let plant_config = PlantConfig::from_toml_str(text)?;
    let model = plant_config.load_model::<JOINT_COUNT>(scenario_dir)?;
    let sim = plant::Plant::new(model, &plant_config)?;
    // D, the joint block of the mass matrix: its diagonal is each joint's inertia.
    let d = plant::dynamics::crba(sim.model(), &sim.state().q).joints;
    Ok((0..JOINT_COUNT).map(|j| (d[(j, j)], scenario.controller.k.0[j])).collect())
}

/// (4/(1+δ))², the law's steady-state gain factor.
pub fn gain_factor(delta: f64) -> f64 {
    (4.0 / (1.0 + delta)).powi(2)
}

/// The smallest α^T_x the rule allows for a joint of inertia `inertia` and gain `k` at period `h`.
pub fn smallest_alpha_x(inertia: f64, k: f64, delta: f64, h: f64) -> f64 {
    (k * gain_factor(delta) * h / (2.0 * inertia)).sqrt()
}

/// The lowest control rate (Hz) the rule allows for steady width `alpha_x` over all `joints`
/// ((I, k) pairs): h ≤ 2 I α² / (k (4/(1+δ))²) on every joint.
pub fn lowest_rate_hz(joints: &[(f64, f64)], delta: f64, alpha_x: f64) -> f64 {
    joints.iter().map(|(i, k)| k * gain_factor(delta) / (2.0 * i * alpha_x * alpha_x)).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_and_the_width_bounds_agree() {
        let (i, k, d) = (10.0, 25.0, 0.9);
        let rate = lowest_rate_hz(&[(i, k)], d, 0.05);
        assert!((smallest_alpha_x(i, k, d, 1.0 / rate) - 0.05).abs() < 1e-12);
    }
}
