//! Service-name scheme: `<prefix>/<pair>/sensor`, `<prefix>/<pair>/torque` and their event
//! services `<prefix>/<pair>/sensor/event`, `<prefix>/<pair>/torque/event`.
//!
//! A pair is one plant and one controller. Distinct pair names let several pairs run side by side
//! on one machine; the prefix separates applications.

use std::fmt;

/// Default prefix of every service name.
pub const DEFAULT_PREFIX: &str = "space_arm";

/// Default pair name, used when a single pair runs.
pub const DEFAULT_PAIR: &str = "pair0";

/// The four iceoryx2 service names of one plant/controller pair.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceNames {
    /// Publish-subscribe service carrying [`SensorSample`](crate::SensorSample).
    pub sensor: String,
    /// Event service notified after each sensor sample is sent.
    pub sensor_event: String,
    /// Publish-subscribe service carrying [`TorqueCommand`](crate::TorqueCommand).
    pub torque: String,
    /// Event service notified after each torque command is sent.
    pub torque_event: String,
}

/// Why a prefix or pair name was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServiceNameError {
    /// The prefix or pair name was empty.
    Empty {
        /// `"prefix"` or `"pair"`.
        part: &'static str,
    },
    /// The name contained a character outside `[A-Za-z0-9_.-]` (the prefix may also contain `/`).
    InvalidCharacter {
        /// `"prefix"` or `"pair"`.
        part: &'static str,
        /// The name as given.
        value: String,
        /// The first offending character.
        character: char,
    },
}

impl fmt::Display for ServiceNameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty { part } => write!(f, "the service {part} name is empty; give at least one character"),
            Self::InvalidCharacter { part, value, character } => write!(
                f,
                "the service {part} name {value:?} contains {character:?}; allowed are letters, digits, '_', '.', '-'{}",
                if *part == "prefix" { " and '/'" } else { "" }
            ),
        }
    }
}

impl std::error::Error for ServiceNameError {}

fn check(part: &'static str, value: &str, allow_slash: bool) -> Result<(), ServiceNameError> {
    if value.is_empty() {
        return Err(ServiceNameError::Empty { part });
    }
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-') || (allow_slash && c == '/');
    match value.chars().find(|c| !allowed(*c)) {
        Some(character) => Err(ServiceNameError::InvalidCharacter { part, value: value.to_owned(), character }),
        None => Ok(()),
    }
}

impl ServiceNames {
    /// Builds the names for pair `pair` under `prefix`, e.g. `space_arm/pair0/sensor`.
    pub fn new(prefix: &str, pair: &str) -> Result<Self, ServiceNameError> {
        check("prefix", prefix, true)?;
        check("pair", pair, false)?;
        let base = format!("{prefix}/{pair}");
        Ok(Self {
            sensor: format!("{base}/sensor"),
            sensor_event: format!("{base}/sensor/event"),
            torque: format!("{base}/torque"),
            torque_event: format!("{base}/torque/event"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_documented_scheme() {
        let names = ServiceNames::new("space_arm", "pair3").unwrap();
        assert_eq!(names.sensor, "space_arm/pair3/sensor");
        assert_eq!(names.sensor_event, "space_arm/pair3/sensor/event");
        assert_eq!(names.torque, "space_arm/pair3/torque");
        assert_eq!(names.torque_event, "space_arm/pair3/torque/event");
    }

    #[test]
    fn a_pair_name_with_a_slash_is_refused_with_the_offending_character() {
        let err = ServiceNames::new("space_arm", "a/b").unwrap_err();
        assert_eq!(err, ServiceNameError::InvalidCharacter { part: "pair", value: "a/b".into(), character: '/' });
        assert!(err.to_string().contains("allowed are letters"));
    }

    #[test]
    fn an_empty_prefix_is_refused() {
        assert_eq!(ServiceNames::new("", "p").unwrap_err(), ServiceNameError::Empty { part: "prefix" });
    }
}
