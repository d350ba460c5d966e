//! A configuration value given either once for all six joints or as an array of six.

use ipc_types::JOINT_COUNT;
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use std::fmt;

/// Six per-joint numbers; in TOML either `k = 3.0` (all joints) or `k = [3, 25, 6, 8, 25, 5]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerJoint(pub [f64; JOINT_COUNT]);

impl PerJoint {
    /// The same value for every joint.
    pub const fn all(v: f64) -> Self {
        Self([v; JOINT_COUNT])
    }
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PerJointVisitor;

        impl<'de> Visitor<'de> for PerJointVisitor {
            type Value = PerJoint;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number (for all six joints) or an array of exactly 6 numbers")
            }

            fn visit_f64<E: de::Error>(self, v: f64) -> Result<PerJoint, E> {
                Ok(PerJoint::all(v))
            }

            fn visit_i64<E: de::Error>(self, v: i64) -> Result<PerJoint, E> {
                Ok(PerJoint::all(v as f64))
            }

            fn visit_u64<E: de::Error>(self, v: u64) -> Result<PerJoint, E> {
                Ok(PerJoint::all(v as f64))
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<PerJoint, A::Error> {
                let mut out = [0.0; JOINT_COUNT];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element::<f64>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &"an array of exactly 6 numbers"))?;
                }
                if seq.next_element::<f64>()?.is_some() {
                    return Err(de::Error::invalid_length(JOINT_COUNT + 1, &"an array of exactly 6 numbers"));
                }
                Ok(PerJoint(out))
            }
        }

        deserializer.deserialize_any(PerJointVisitor)
    }
}
