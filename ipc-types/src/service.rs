//! Service-name scheme: `<prefix>/<pair>/sensor`, `<prefix>/<pair>/torque` and their event
//! services `<prefix>/<pair>/sensor/event`, `<prefix>/<pair>/torque/event`.
//!
//! A pair is one plant and one controller. Distinct pair names let several pairs run side by side
//! on one machine; the prefix separates applications.
//!
//! The limits are iceoryx2's: a pair name of at most [`MAX_PAIR_LEN`] characters (its node names),
//! and a prefix and pair name of at most [`MAX_PREFIX_AND_PAIR_LEN`] together (its service names).

use std::fmt;

/// Default prefix of every service name.
pub const DEFAULT_PREFIX: &str = "space_arm";

/// Default pair name, used when a single pair runs.
pub const DEFAULT_PAIR: &str = "pair0";

/// iceoryx2 0.10's longest service name, bytes (`iceoryx2::constants::MAX_SERVICE_NAME_LENGTH`).
pub const ICEORYX2_MAX_SERVICE_NAME_LEN: usize = 255;

/// iceoryx2 0.10's longest node name, bytes (`iceoryx2::constants::MAX_NODE_NAME_LENGTH`).
pub const ICEORYX2_MAX_NODE_NAME_LEN: usize = 128;

/// The longer of the two node names' heads: a pair's processes are the nodes `plant.<pair>` and
/// `controller.<pair>` (bridges take the name of the role they stand in for).
pub const LONGEST_NODE_NAME_HEAD: &str = "controller.";

/// The longest tail after `<prefix>/<pair>` in the pair's service names.
pub const LONGEST_SERVICE_TAIL: &str = "/sensor/event";

/// Longest pair name: 117 characters, so that `controller.<pair>` fits
/// [`ICEORYX2_MAX_NODE_NAME_LEN`].
pub const MAX_PAIR_LEN: usize = ICEORYX2_MAX_NODE_NAME_LEN - LONGEST_NODE_NAME_HEAD.len();

/// Longest `<prefix>` + `<pair>`, bytes together: 241, so that the longest service name
/// `<prefix>/<pair>/sensor/event` fits [`ICEORYX2_MAX_SERVICE_NAME_LEN`]. (iceoryx2 hashes
/// service names into its file names, so their length costs no path room.)
pub const MAX_PREFIX_AND_PAIR_LEN: usize = ICEORYX2_MAX_SERVICE_NAME_LEN - 1 - LONGEST_SERVICE_TAIL.len();

/// Longest prefix: 240 characters, with a one-character pair name (see
/// [`MAX_PREFIX_AND_PAIR_LEN`]).
pub const MAX_PREFIX_LEN: usize = MAX_PREFIX_AND_PAIR_LEN - 1;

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
    /// The pair name is longer than [`MAX_PAIR_LEN`].
    PairTooLong {
        /// The name as given.
        value: String,
    },
    /// The prefix and the pair name together are longer than [`MAX_PREFIX_AND_PAIR_LEN`].
    ServiceNameTooLong {
        /// The longest service name they make, `<prefix>/<pair>/sensor/event`.
        name: String,
        /// The prefix's length, bytes.
        prefix_len: usize,
        /// The pair name's length, bytes.
        pair_len: usize,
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
            Self::PairTooLong { value } => write!(
                f,
                "the service pair name {value:?} has {} characters; allowed at most {MAX_PAIR_LEN} (iceoryx2 node \
                 names such as {LONGEST_NODE_NAME_HEAD}PAIR hold at most {ICEORYX2_MAX_NODE_NAME_LEN} bytes)",
                value.len()
            ),
            Self::ServiceNameTooLong { name, prefix_len, pair_len } => write!(
                f,
                "the service name {name:?} has {} bytes; iceoryx2 allows at most {ICEORYX2_MAX_SERVICE_NAME_LEN}: the \
                 prefix ({prefix_len}) and the pair name ({pair_len}) may have at most {MAX_PREFIX_AND_PAIR_LEN} \
                 characters together",
                name.len()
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
        // Both are ASCII by now, so lengths in bytes are lengths in characters.
        if pair.len() > MAX_PAIR_LEN {
            return Err(ServiceNameError::PairTooLong { value: pair.to_owned() });
        }
        let base = format!("{prefix}/{pair}");
        if prefix.len() + pair.len() > MAX_PREFIX_AND_PAIR_LEN {
            return Err(ServiceNameError::ServiceNameTooLong {
                name: format!("{base}{LONGEST_SERVICE_TAIL}"),
                prefix_len: prefix.len(),
                pair_len: pair.len(),
            });
        }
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
    fn the_longest_names_fill_iceoryx2_s_node_and_service_names_exactly_and_one_more_is_refused() {
        assert_eq!((MAX_PAIR_LEN, MAX_PREFIX_AND_PAIR_LEN, MAX_PREFIX_LEN), (117, 241, 240));
        let pair = "p".repeat(MAX_PAIR_LEN);
        let prefix = "x".repeat(MAX_PREFIX_AND_PAIR_LEN - MAX_PAIR_LEN);
        let names = ServiceNames::new(&prefix, &pair).unwrap();
        assert_eq!(names.sensor_event.len(), ICEORYX2_MAX_SERVICE_NAME_LEN);
        assert!(names.torque_event.len() <= ICEORYX2_MAX_SERVICE_NAME_LEN);
        assert_eq!(format!("{LONGEST_NODE_NAME_HEAD}{pair}").len(), ICEORYX2_MAX_NODE_NAME_LEN);

        let err = ServiceNames::new("space_arm", &"p".repeat(MAX_PAIR_LEN + 1)).unwrap_err();
        assert!(matches!(err, ServiceNameError::PairTooLong { .. }), "{err:?}");
        assert!(err.to_string().contains("has 118 characters; allowed at most 117"), "{err}");

        let err = ServiceNames::new(&format!("{prefix}x"), &pair).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("has 256 bytes; iceoryx2 allows at most 255"), "{text}");
        assert!(text.contains("prefix (125) and the pair name (117) may have at most 241"), "{text}");
        assert!(ServiceNames::new(&"x".repeat(MAX_PREFIX_LEN), "p").is_ok());
        assert!(ServiceNames::new(&"x".repeat(MAX_PREFIX_LEN + 1), "p").is_err());
    }

    #[test]
    fn an_empty_prefix_is_refused() {
        assert_eq!(ServiceNames::new("", "p").unwrap_err(), ServiceNameError::Empty { part: "prefix" });
    }
}
