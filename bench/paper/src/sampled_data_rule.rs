//! The sampled-data rule (docs/model-and-limits.md#sampled-data-limit): near steady state the law
//! damps x with a gain c ≈ k (4/(1+δ))²/α_x², and a loop sampled every h seconds stays stable
//! only while c·h/I < 2, with I the joint's diagonal of the mass matrix D(q0) (armature
//! included). Necessary, not sufficient: the differentiator's lag makes the measured limit
//! tighter.

use controller::ControllerScenario;
use plant::config::PlantConfig;
use std::path::Path;

/// Per joint: I (kg m²) and k, from the scenario file `path` (model loaded, D(q0) computed).
pub fn joint_inertias_and_gains(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let scenario = ControllerScenario::from_toml_str(&text).map_err(|e| e.to_string())?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let plant_config = PlantConfig::from_toml_str(&text).map_err(|e| e.to_string())?;
    let model = plant_config.load_model::<6>(&dir).map_err(|e| e.to_string())?;
    let sim = plant::Plant::new(model, &plant_config).map_err(|e| e.to_string())?;
    let m = plant::dynamics::crba(sim.model(), &sim.state().q);
    Ok((0..6).map(|j| (m.get(6 + j, 6 + j).unwrap_or(f64::NAN), scenario.controller.k.0[j])).collect())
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
