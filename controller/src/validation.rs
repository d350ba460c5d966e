//! Why parameters are refused ([`ConfigError`]) and the range rules every check is made of.
//!
//! Typed parameters ([`crate::params`]) and scenario files (`config`, feature `scenario`) share
//! these rules and messages. A message names the value by its scenario-file key, e.g.
//! `controller.funnel_q.initial[3]` (joint index 1-based), which is also the path of the field in
//! the typed parameter structs (`PtppcParams::funnel_q.initial[2]`).

use thiserror::Error;

/// Why a configuration was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// The file could not be read (scenario files only).
    #[error("cannot read scenario file {path}: {message}")]
    Read {
        /// The path given.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not valid TOML or does not match the expected tables and types (scenario
    /// files only).
    #[error("scenario file is not valid: {message}")]
    Parse {
        /// The parser's message, with line and column.
        message: String,
    },
    /// The file is not a regular file of at most 1 MiB, or has a top-level table other than
    /// the four (the scenario-file format's own checks, shared with the plant's readers).
    #[cfg(feature = "scenario")]
    #[error(transparent)]
    Scenario(#[from] scenario_file::ScenarioFileError),
    /// A number lies outside its allowed range.
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// The key, e.g. `controller.funnel_q.initial[3]` (joint index 1-based).
        field: String,
        /// The value found.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// ξ does not exceed the largest decay rate of the q funnels (Theorem 1: ξ > max H_q).
    #[error(
        "controller.xi = {xi} must exceed max_t H_q(t) = {required:.6} 1/s (Theorem 1), computed from \
         funnel_q, settling_time_s and gamma"
    )]
    XiTooSmall {
        /// The ξ given, 1/s.
        xi: f64,
        /// max H_q, 1/s.
        required: f64,
    },
    /// A key needed by the chosen options is missing, or two keys exclude each other.
    #[error("{field}: {reason}")]
    Inconsistent {
        /// The key concerned.
        field: String,
        /// What is needed instead.
        reason: String,
    },
}

/// Checks that `value` lies in the open interval (lo, hi).
pub(crate) fn open_interval(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if value > lo && value < hi {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field: field.into(), value, allowed: format!("{lo} < value < {hi}") })
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(field: &str, value: f64) -> Result<(), ConfigError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field: field.into(), value, allowed: "a finite number > 0".into() })
    }
}

/// Checks that every joint's value is finite and > 0.
pub(crate) fn positive_each(field: &str, values: &[f64]) -> Result<(), ConfigError> {
    for (i, &v) in values.iter().enumerate() {
        positive(&format!("{field}[{}]", i + 1), v)?;
    }
    Ok(())
}

/// Checks that every joint's value is finite.
pub(crate) fn finite_each(field: &str, values: &[f64]) -> Result<(), ConfigError> {
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(ConfigError::OutOfRange {
                field: format!("{field}[{}]", i + 1),
                value: v,
                allowed: "a finite number".into(),
            });
        }
    }
    Ok(())
}
