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
    /// The path is not a regular file (a directory, a FIFO, a device, …); it was not opened.
    #[error(
        "scenario file {path} is {kind}, not a regular file; allowed: a regular file of at most 1048576 bytes (1 MiB)"
    )]
    NotARegularFile {
        /// The path given.
        path: String,
        /// What it is instead, e.g. `a directory`, `a FIFO (named pipe)`, `a character device`.
        kind: &'static str,
    },
    /// The file is larger than the limit of 1 MiB (`scenario_file::MAX_SCENARIO_FILE_BYTES`).
    #[error("scenario file {path} is {size} bytes; allowed: at most {limit} bytes (1 MiB)")]
    TooLarge {
        /// The path given.
        path: String,
        /// The size found, bytes (for a file that grew while being read: the bytes read, one more
        /// than the limit).
        size: u64,
        /// The limit, bytes.
        limit: u64,
    },
    /// A top-level table other than `[controller]`, `[reference]`, `[plant]` and `[run]`.
    #[error(
        "scenario file has an unknown top-level table `[{table}]`; allowed: `[controller]`, `[reference]`, `[plant]`, \
         `[run]`{}",
        did_you_mean(suggestion.as_deref())
    )]
    UnknownTable {
        /// The table's name as written.
        table: String,
        /// The allowed table nearest to it (edit distance ≤ 2), if any.
        suggestion: Option<String>,
    },
    /// A key at the top level, outside every table.
    #[error(
        "scenario file has the key `{key}` outside every table; allowed at the top level: the tables `[controller]`, \
         `[reference]`, `[plant]`, `[run]`"
    )]
    TopLevelKey {
        /// The key as written.
        key: String,
    },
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

/// `; did you mean `[name]`?` for a suggestion, nothing otherwise (the tail of
/// [`ConfigError::UnknownTable`]'s message).
fn did_you_mean(suggestion: Option<&str>) -> String {
    suggestion.map(|s| format!("; did you mean `[{s}]`?")).unwrap_or_default()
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
