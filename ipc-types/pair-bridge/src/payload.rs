//! The contract's samples as zenoh payloads: the `#[repr(C)]` bytes as they are, with the type
//! name as the attachment. A payload is accepted only with the right size, type name and
//! contract version; anything else is counted and dropped, never handed to the local process.

use ipc_types::{CONTRACT_VERSION, SensorSample, TorqueCommand, WirePayload};

/// Why a payload was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Its size is not the type's.
    Size,
    /// Its attachment is missing or names another type.
    TypeName,
    /// Its contract version is not this build's.
    Version,
}

/// A contract sample that knows its version field.
pub trait Versioned: WirePayload {
    /// The sample's `contract_version`.
    fn contract_version(&self) -> u32;
}

impl Versioned for SensorSample {
    fn contract_version(&self) -> u32 {
        self.contract_version
    }
}

impl Versioned for TorqueCommand {
    fn contract_version(&self) -> u32 {
        self.contract_version
    }
}

/// The bytes of `sample`, as they sit in shared memory.
pub fn to_bytes<T: WirePayload>(sample: &T) -> Vec<u8> {
    // SAFETY: a `WirePayload` is `#[repr(C)]` plain numbers (the contract's safety requirement),
    // so all `size_of::<T>()` bytes behind the reference are initialized and readable.
    unsafe { std::slice::from_raw_parts((sample as *const T).cast::<u8>(), size_of::<T>()) }.to_vec()
}

/// The sample `bytes` carry, if they are one of this contract: `type_name` is the attachment.
pub fn from_bytes<T: Versioned>(bytes: &[u8], type_name: Option<&[u8]>) -> Result<T, Refusal> {
    if bytes.len() != size_of::<T>() {
        return Err(Refusal::Size);
    }
    if type_name != Some(T::TYPE_NAME.as_bytes()) {
        return Err(Refusal::TypeName);
    }
    // SAFETY: exactly `size_of::<T>()` readable bytes; every bit pattern is a valid `T` (numbers
    // only), and the read does not assume alignment.
    let sample = unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<T>()) };
    if sample.contract_version() != CONTRACT_VERSION {
        return Err(Refusal::Version);
    }
    Ok(sample)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_crosses_as_its_own_bytes_and_anything_else_is_refused_by_reason() {
        let sample =
            SensorSample { contract_version: CONTRACT_VERSION, cycle: 7, sim_time_s: 0.007, ..Default::default() };
        let bytes = to_bytes(&sample);
        assert_eq!(bytes.len(), 80);
        let name = Some(SensorSample::TYPE_NAME.as_bytes());
        assert_eq!(from_bytes::<SensorSample>(&bytes, name), Ok(sample));
        assert_eq!(from_bytes::<SensorSample>(&bytes[..79], name), Err(Refusal::Size));
        assert_eq!(from_bytes::<SensorSample>(&bytes, None), Err(Refusal::TypeName));
        assert_eq!(
            from_bytes::<SensorSample>(&bytes, Some(TorqueCommand::TYPE_NAME.as_bytes())),
            Err(Refusal::TypeName)
        );
        let mut v2 = sample;
        v2.contract_version = 2;
        assert_eq!(from_bytes::<SensorSample>(&to_bytes(&v2), name), Err(Refusal::Version));
        assert_eq!(from_bytes::<TorqueCommand>(&bytes, name), Err(Refusal::Size), "a sensor sample is no command");
    }
}
