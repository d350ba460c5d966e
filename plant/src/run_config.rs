//! The `[run]` table of a scenario file: how long and how fast the loop runs.
//!
//! ```toml
//! [run]
//! duration_s = 40.0   # simulated time, s
//! period_s = 0.001    # control period h, s
//! deadline_us = 500   # real time: how long after a cycle's wake-up the torque may arrive
//! ```

use scenario_file::{ScenarioReadError, check_top_level_tables, read_scenario_file};
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

/// Timing of a plant/controller run. Every field has a default (the paper's 40 s at 1 kHz).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Simulated duration, s (one period ≤ d ≤ 86 400).
    pub duration_s: f64,
    /// Control period h, s (1e-5 ≤ h ≤ 1).
    pub period_s: f64,
    /// Real-time mode: time from a cycle's scheduled wake-up by which its torque must arrive, µs
    /// (1 ≤ deadline ≤ period). Later answers count as misses and the previous torque is held.
    pub deadline_us: u64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self { duration_s: 40.0, period_s: 0.001, deadline_us: 500 }
    }
}

/// Why a `[run]` table was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RunConfigError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {reason}")]
    FileRead {
        /// The path given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The file is not a regular file of at most 1 MiB, or has a top-level table other than the four.
    #[error(transparent)]
    Scenario(#[from] crate::error::ScenarioFileError),
    /// Not valid TOML, or a wrong key or type in `[run]`.
    #[error("scenario file is not valid: {reason}")]
    Parse {
        /// The parser's message.
        reason: String,
    },
    /// A value outside its range.
    #[error("run.{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// The key.
        field: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range.
        allowed: String,
    },
    /// The duration is shorter than one control period: the run would have no cycle.
    #[error(
        "run.duration_s {duration_s} s is shorter than one control period ({period_s} s): allowed at least \
         {period_s} s (at most 86400 s)"
    )]
    ShorterThanPeriod {
        /// The duration found, s.
        duration_s: f64,
        /// The control period, s.
        period_s: f64,
    },
}

#[derive(Deserialize)]
struct ScenarioFile {
    #[serde(default)]
    run: RunConfig,
}

impl RunConfig {
    /// Reads the `[run]` table (defaults if absent) and validates it. A top-level table other
    /// than `[controller]`, `[reference]`, `[plant]` and `[run]` is refused first
    /// ([`RunConfigError::Scenario`]).
    pub fn from_toml_str(text: &str) -> Result<Self, RunConfigError> {
        check_top_level_tables(text)?;
        let file: ScenarioFile = toml::from_str(text).map_err(|e| RunConfigError::Parse { reason: e.to_string() })?;
        file.run.validate()?;
        Ok(file.run)
    }

    /// Reads a scenario file's `[run]` table. The file must be a regular file of at most 1 MiB,
    /// and is refused before reading otherwise ([`RunConfigError::Scenario`]).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, RunConfigError> {
        let path = path.as_ref();
        let text = read_scenario_file(path).map_err(|e| match e {
            ScenarioReadError::Refused(refused) => RunConfigError::Scenario(refused),
            ScenarioReadError::Io(reason) => RunConfigError::FileRead { path: path.display().to_string(), reason },
        })?;
        Self::from_toml_str(&text)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), RunConfigError> {
        if !(self.period_s.is_finite() && (1e-5..=1.0).contains(&self.period_s)) {
            return Err(RunConfigError::OutOfRange {
                field: "period_s",
                value: self.period_s,
                allowed: "1e-5 to 1 s".into(),
            });
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && self.duration_s <= 86_400.0) {
            return Err(RunConfigError::OutOfRange {
                field: "duration_s",
                value: self.duration_s,
                allowed: format!("{} to 86400 s (one control period at least)", self.period_s),
            });
        }
        // A run shorter than half a period rounds to 0 cycles, and one under a period is not a
        // control run either.
        if self.duration_s < self.period_s {
            return Err(RunConfigError::ShorterThanPeriod { duration_s: self.duration_s, period_s: self.period_s });
        }
        let period_us = self.period_s * 1e6;
        if self.deadline_us == 0 || self.deadline_us as f64 > period_us {
            return Err(RunConfigError::OutOfRange {
                field: "deadline_us",
                value: self.deadline_us as f64,
                allowed: format!("1 to the period ({period_us} µs)"),
            });
        }
        Ok(())
    }

    /// Number of control cycles: round(duration / period).
    pub fn cycles(&self) -> u64 {
        (self.duration_s / self.period_s).round() as u64
    }

    /// The period in whole nanoseconds.
    pub fn period_ns(&self) -> u64 {
        (self.period_s * 1e9).round() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_40_s_at_1_khz_with_a_half_period_deadline() {
        let run = RunConfig::from_toml_str("[plant]\nsubsteps = 2\n").unwrap();
        assert_eq!(run, RunConfig::default());
        assert_eq!(run.cycles(), 40_000);
        assert_eq!(run.period_ns(), 1_000_000);
    }

    #[test]
    fn a_deadline_longer_than_the_period_is_refused_with_the_allowed_range() {
        let err = RunConfig::from_toml_str("[run]\ndeadline_us = 1500\n").unwrap_err();
        assert_eq!(err.to_string(), "run.deadline_us = 1500 is out of range: allowed 1 to the period (1000 µs)");
    }

    #[test]
    fn a_duration_shorter_than_one_period_is_refused_with_the_minimum() {
        for short in [0.0004, 1e-9, 0.0009999] {
            let run = RunConfig { duration_s: short, ..RunConfig::default() };
            let err = run.validate().unwrap_err();
            assert_eq!(
                err.to_string(),
                format!(
                    "run.duration_s {short} s is shorter than one control period (0.001 s): allowed at least 0.001 s \
                     (at most 86400 s)"
                )
            );
        }
        let one_period = RunConfig { duration_s: 0.001, ..RunConfig::default() };
        assert_eq!(one_period.validate(), Ok(()));
        assert_eq!(one_period.cycles(), 1);
        let err =
            RunConfig::from_toml_str("[run]\nduration_s = 0.05\nperiod_s = 0.1\ndeadline_us = 500\n").unwrap_err();
        assert!(err.to_string().contains("shorter than one control period (0.1 s): allowed at least 0.1 s"), "{err}");
        let err = RunConfig { duration_s: 0.0, ..RunConfig::default() }.validate().unwrap_err();
        assert!(err.to_string().contains("allowed 0.001 to 86400 s"), "{err}");
    }

    #[test]
    fn a_misspelt_key_is_refused() {
        let err = RunConfig::from_toml_str("[run]\nduraton_s = 3\n").unwrap_err();
        assert!(err.to_string().contains("duraton_s"), "{err}");
    }
}
