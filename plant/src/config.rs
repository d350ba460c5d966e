//! The `[plant]` table of a scenario file: what model, how to integrate, what acts on the base.

use std::path::{Path, PathBuf};

use serde::Deserialize;

#[cfg(doc)]
use crate::error::ScenarioFileError;
use crate::error::{ModelLoadError, PlantConfigError};
use crate::model::ArmModel;
use scenario_file::{ScenarioReadError, check_top_level_tables, read_scenario_file};

/// Settings of the simulated plant, read from the `[plant]` table of a TOML file.
///
/// Every field has a default (the S1 plant); unknown fields inside `[plant]` are an error. The
/// other tables of a scenario file (`[controller]`, `[reference]`, `[run]`) are not looked into,
/// but a top-level table outside those four and `[plant]` is an error naming it and the nearest
/// allowed one ([`ScenarioFileError::UnknownTable`]). Example:
///
/// ```
/// let cfg = plant::config::PlantConfig::from_toml_str(r#"
///     [plant]
///     model = "models/space_arm.urdf"
///     substeps = 4
///     base_attitude_pd = false   # S2: free-floating base …
///     disturbance = false        # … and no disturbance
///     [controller]
///     k = [3, 25, 6, 8, 25, 5]
/// "#)?;
/// assert_eq!(cfg.substeps, 4);
/// # Ok::<(), plant::error::PlantConfigError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// URDF of the arm and base; relative paths are resolved against the directory given to
    /// [`PlantConfig::load_model`] (e.g. the scenario file's directory). Default `models/space_arm.urdf`.
    pub model: PathBuf,
    /// RK4 steps per control period, 1..=1000. Default 1 (see [`DEFAULT_SUBSTEPS`]).
    pub substeps: u32,
    /// Whether the base attitude PD loop is on. Default `true`.
    pub base_attitude_pd: bool,
    /// Base attitude PD proportional gain (N m/rad), 0..=1e5. Default 300.
    pub base_kp_nm_per_rad: f64,
    /// Base attitude PD derivative gain (N m s/rad), 0..=1e5. Default 190.
    pub base_kd_nms_per_rad: f64,
    /// Whether the sinusoidal disturbance acts on the joints and the base. Default `true`.
    pub disturbance: bool,
    /// Disturbance peak amplitude (N m), 0..=1e3. Default 0.1.
    pub disturbance_amplitude_nm: f64,
    /// Disturbance frequency (Hz), 0..=1e3. Default 0.1.
    pub disturbance_frequency_hz: f64,
    /// Gravitational acceleration in world coordinates (m/s²), each component within ±100.
    /// Default `[0, 0, 0]` (orbit).
    pub gravity_mps2: [f64; 3],
    /// Initial joint angles (rad), one per joint; empty (the default) means all zero. Scenario S4
    /// starts at its reference's initial value so the error starts inside its funnel.
    pub initial_q_rad: Vec<f64>,
}

/// Default RK4 steps per control period.
///
/// One RK4 step per 1 ms period is already converged for this plant: over 40 s of S1-like motion (a joint
/// PD driving the arm to the S1 set-point, base PD and disturbance on) the joint angles with 1, 2, 4 and 10
/// sub-steps differ from a 40-sub-step reference by at most 5e-14 rad (round-off); the plant's own
/// dynamics are slow (base PD ≤ 0.5 Hz, joint rates of a few rad/s, armature-dominated joints), and the
/// stiff part of the loop (the controller's differentiator) lives in the controller. Each more sub-step
/// costs about one more plant step (`docs/performance.md`, "Plant dynamics") and buys nothing here; raise
/// `substeps` for models with much faster motion.
pub const DEFAULT_SUBSTEPS: u32 = 1;

impl Default for PlantConfig {
    /// The S1 plant: the paper's arm, base PD on, disturbance on, no gravity.
    fn default() -> Self {
        Self {
            model: PathBuf::from("models/space_arm.urdf"),
            substeps: DEFAULT_SUBSTEPS,
            base_attitude_pd: true,
            base_kp_nm_per_rad: 300.0,
            base_kd_nms_per_rad: 190.0,
            disturbance: true,
            disturbance_amplitude_nm: 0.1,
            disturbance_frequency_hz: 0.1,
            gravity_mps2: [0.0; 3],
            initial_q_rad: Vec::new(),
        }
    }
}

/// The top level of a scenario file: only `[plant]` is read here.
#[derive(Deserialize)]
struct ScenarioFile {
    #[serde(default)]
    plant: PlantConfig,
}

impl PlantConfig {
    /// The free-floating plant: base PD off and no disturbance (scenario S2, and the conservation tests).
    pub fn free_floating() -> Self {
        Self { base_attitude_pd: false, disturbance: false, ..Self::default() }
    }

    /// Reads the `[plant]` table of a TOML document (defaults if absent) and validates it. A
    /// top-level table other than `[controller]`, `[reference]`, `[plant]` and `[run]` is refused
    /// first.
    pub fn from_toml_str(text: &str) -> Result<Self, PlantConfigError> {
        check_top_level_tables(text)?;
        let file: ScenarioFile = toml::from_str(text).map_err(|e| PlantConfigError::Parse { reason: e.to_string() })?;
        file.plant.validate()?;
        Ok(file.plant)
    }

    /// Reads a TOML file and its `[plant]` table; see [`PlantConfig::from_toml_str`]. The file
    /// must be a regular file of at most 1 MiB, and is refused before reading otherwise
    /// ([`PlantConfigError::Scenario`]).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, PlantConfigError> {
        let path = path.as_ref();
        let text = read_scenario_file(path).map_err(|e| match e {
            ScenarioReadError::Refused(refused) => PlantConfigError::Scenario(refused),
            ScenarioReadError::Io(reason) => PlantConfigError::FileRead { path: path.display().to_string(), reason },
        })?;
        Self::from_toml_str(&text)
    }

    /// Checks every numeric field against its allowed range.
    pub fn validate(&self) -> Result<(), PlantConfigError> {
        let check = |field: &'static str, value: f64, lo: f64, hi: f64, allowed: &'static str| {
            if value.is_finite() && (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(PlantConfigError::OutOfRange { field, value, allowed })
            }
        };
        check("substeps", f64::from(self.substeps), 1.0, 1000.0, "an integer from 1 to 1000")?;
        check("base_kp_nm_per_rad", self.base_kp_nm_per_rad, 0.0, 1e5, "0 to 1e5 N m/rad")?;
        check("base_kd_nms_per_rad", self.base_kd_nms_per_rad, 0.0, 1e5, "0 to 1e5 N m s/rad")?;
        check("disturbance_amplitude_nm", self.disturbance_amplitude_nm, 0.0, 1e3, "0 to 1e3 N m")?;
        check("disturbance_frequency_hz", self.disturbance_frequency_hz, 0.0, 1e3, "0 to 1e3 Hz")?;
        for &q in &self.initial_q_rad {
            check("initial_q_rad", q, -100.0, 100.0, "finite angles within ±100 rad")?;
        }
        const GRAVITY: [&str; 3] = ["gravity_mps2[0]", "gravity_mps2[1]", "gravity_mps2[2]"];
        for (field, &g) in GRAVITY.into_iter().zip(&self.gravity_mps2) {
            check(field, g, -100.0, 100.0, "-100 to 100 m/s^2")?;
        }
        Ok(())
    }

    /// Loads [`PlantConfig::model`], resolving a relative path against `base_dir`.
    pub fn load_model<const N: usize>(&self, base_dir: impl AsRef<Path>) -> Result<ArmModel<N>, ModelLoadError> {
        let path = if self.model.is_absolute() { self.model.clone() } else { base_dir.as_ref().join(&self.model) };
        ArmModel::from_urdf_file(path)
    }
}
