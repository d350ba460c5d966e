//! The contract's samples as zenoh payloads: the `#[repr(C)]` bytes as they are, with the type
//! name as the attachment. A payload is accepted only from the bound peer's key, with the right
//! size, type name and contract version, and in the pair's cycle order; anything else is counted
//! and dropped, never handed to the local process.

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
    /// It was not put under the key of the bridge this one is bound to.
    Stranger,
    /// Its cycle is out of the pair's order: a sample not after the last one, or an answer to a
    /// sample that was never sent or was already answered.
    Order,
}

impl Refusal {
    /// What a refused payload of this kind was, for the bridge's warning line.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Size => "a payload of the wrong size",
            Self::TypeName => "a payload without this contract's type name",
            Self::Version => "a sample of another contract version",
            Self::Stranger => "a payload not from the bridge this one is bound to (another session's key)",
            Self::Order => "a sample out of the pair's cycle order (a replay, or an answer to no sample sent)",
        }
    }
}

/// A contract sample that knows its version and cycle fields.
pub trait Versioned: WirePayload {
    /// Whether this is the controller's answer to a sample (a torque command).
    const ANSWER: bool;
    /// The sample's `contract_version`.
    fn contract_version(&self) -> u32;
    /// The plant's cycle the sample belongs to.
    fn cycle(&self) -> u64;
}

impl Versioned for SensorSample {
    const ANSWER: bool = false;
    fn contract_version(&self) -> u32 {
        self.contract_version
    }
    fn cycle(&self) -> u64 {
        self.cycle
    }
}

impl Versioned for TorqueCommand {
    const ANSWER: bool = true;
    fn contract_version(&self) -> u32 {
        self.contract_version
    }
    fn cycle(&self) -> u64 {
        self.cycle
    }
}

/// The pair's cycle order as one bridge sees it: the newest cycle it sent to the other side and
/// the newest it took from it.
#[derive(Debug, Default, Clone, Copy)]
pub struct CycleOrder {
    sent: Option<u64>,
    taken: Option<u64>,
}

impl CycleOrder {
    /// Notes a sample of `cycle` sent to the other side.
    pub fn sent(&mut self, cycle: u64) {
        self.sent = Some(self.sent.map_or(cycle, |s| s.max(cycle)));
    }

    /// Takes a sample of `cycle` from the other side if it is in order: after the last one taken
    /// and, for an answer, not after the newest sample sent. A plant's samples only go forward;
    /// a controller answers each sample at most once, and only a sample it was sent.
    pub fn take(&mut self, cycle: u64, answer: bool) -> Result<(), Refusal> {
        let after_last = self.taken.is_none_or(|t| cycle > t);
        let answers_a_sent_sample = !answer || self.sent.is_some_and(|s| cycle <= s);
        if !(after_last && answers_a_sent_sample) {
            return Err(Refusal::Order);
        }
        self.taken = Some(cycle);
        Ok(())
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

    #[test]
    fn samples_go_forward_and_answers_answer_a_sent_sample_once() {
        let mut controller_side = CycleOrder::default();
        assert_eq!(controller_side.take(0, false), Ok(()));
        assert_eq!(controller_side.take(3, false), Ok(()), "skipped cycles are fine");
        assert_eq!(controller_side.take(3, false), Err(Refusal::Order), "a replay");
        assert_eq!(controller_side.take(1, false), Err(Refusal::Order), "an older sample");

        let mut plant_side = CycleOrder::default();
        assert_eq!(plant_side.take(0, true), Err(Refusal::Order), "no sample was sent yet");
        plant_side.sent(0);
        plant_side.sent(1);
        assert_eq!(plant_side.take(2, true), Err(Refusal::Order), "an answer ahead of the samples");
        assert_eq!(plant_side.take(0, true), Ok(()), "a late answer");
        assert_eq!(plant_side.take(0, true), Err(Refusal::Order), "answered already");
        assert_eq!(plant_side.take(1, true), Ok(()));
        assert_eq!(plant_side.take(u64::MAX, true), Err(Refusal::Order));
    }
}
