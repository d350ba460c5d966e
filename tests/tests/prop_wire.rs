//! Property: wire samples made of arbitrary bytes are handled safely on both sides.
//!
//! `SensorSample` (80 bytes) and `TorqueCommand` (88 bytes) are built from arbitrary buffers with
//! `std::ptr::read_unaligned` (every bit pattern is a valid value: the fields are u32, u64 and
//! f64), or field by field from arbitrary bit patterns. The process loops are binaries, so the
//! parts a library exposes are tested, with the loops' own rules replicated here:
//!
//! * **Controller side** (`controller/src/bin/controller/run_loop.rs`): a sample of another
//!   `contract_version` is dropped unanswered; otherwise the law is started on the first sample
//!   (a refusal is answered with `NOT_STARTED` and ends the run) and stepped on `sim_time_s` and
//!   `q_rad`, and the answer is a `TorqueCommand` of this contract version echoing `cycle` and
//!   `publish_time_ns`. Every answer must pass the plant's acceptance rule, carry finite torques
//!   within the limit, and flag a non-finite sample with `REJECTED_NON_FINITE`; `flags`, `cycle` and
//!   `publish_time_ns` must not change the torque.
//! * **Plant side**: the acceptance rule of `fn acceptable` in `plant/src/bin/plant/cycle_loop.rs`
//!   (private to the binary, so **replicated here** as [`plant_accepts`]: right contract version and
//!   six finite torques) is checked against the same rule computed from the raw bytes (the
//!   version's native-endian bytes, and each torque's exponent bits not all ones). If the binary's
//!   rule changes, change [`plant_accepts`] with it.
//! * **Layout**: a buffer read as a sample has each field at the offset the wire contract gives
//!   (native-endian), and a sample written to bytes and read back is bit-identical (NaN payloads
//!   included).
//!
//! `PROPTEST_CASES` overrides the case count.

use controller::{ControlLaw, ControllerScenario, Ptppc, StepOutput};
use ipc_types::{CONTRACT_VERSION, JOINT_COUNT, SensorSample, TorqueCommand, status};
use proptest::prelude::*;

const S1: &str = include_str!("../../scenarios/s1.toml");
const TORQUE_LIMIT_NM: f64 = 100.0;

/// The plant's acceptance rule for a command, replicated from `fn acceptable` in
/// `plant/src/bin/plant/cycle_loop.rs`: right version and finite torques.
fn plant_accepts(cmd: &TorqueCommand) -> bool {
    cmd.contract_version == CONTRACT_VERSION && cmd.tau_nm.iter().all(|t| t.is_finite())
}

/// A `SensorSample` read from an arbitrary 80-byte buffer.
fn sample_from_bytes(bytes: &[u8; 80]) -> SensorSample {
    const { assert!(size_of::<SensorSample>() == 80) };
    // SAFETY: the buffer holds 80 readable bytes, exactly `size_of::<SensorSample>()`; the read is
    // unaligned; every bit pattern is a valid `SensorSample` (u32, u64 and f64 fields only).
    unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<SensorSample>()) }
}

/// A `TorqueCommand` read from an arbitrary 88-byte buffer.
fn command_from_bytes(bytes: &[u8; 88]) -> TorqueCommand {
    const { assert!(size_of::<TorqueCommand>() == 88) };
    // SAFETY: as in `sample_from_bytes`, for the 88 bytes of a `TorqueCommand`.
    unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<TorqueCommand>()) }
}

/// The bytes of a sample as they sit in shared memory.
fn bytes_of<T: Copy, const N: usize>(value: &T) -> [u8; N] {
    assert_eq!(size_of::<T>(), N);
    let mut out = [0u8; N];
    // SAFETY: `value` is `N` readable bytes (checked above) and `out` is `N` writable bytes; the
    // wire types have no padding (checked against the C header by `wire_contract_layout`).
    unsafe { std::ptr::copy_nonoverlapping((value as *const T).cast::<u8>(), out.as_mut_ptr(), N) };
    out
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_ne_bytes(b[at..at + 4].try_into().unwrap())
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_ne_bytes(b[at..at + 8].try_into().unwrap())
}

/// Whether the f64 stored at `at` is finite, by its exponent bits alone.
fn finite_bits_at(b: &[u8], at: usize) -> bool {
    (u64_at(b, at) >> 52) & 0x7ff != 0x7ff
}

/// An `f64` bit pattern that is often hostile (NaN payloads, ±inf, subnormals, extremes) and
/// otherwise anything.
fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<u64>().prop_map(f64::from_bits),
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::from_bits(0x7ff0_0000_0000_0001)),
            Just(f64::from_bits(0xfff8_dead_beef_0001)),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::from_bits(1)),
            Just(-0.0),
            Just(f64::MAX),
            Just(f64::MIN),
        ],
    ]
}

/// A sample built field by field: mostly this contract's version and a plausible time and angles,
/// otherwise arbitrary bit patterns.
fn field_sample() -> impl Strategy<Value = SensorSample> {
    (
        prop_oneof![4 => Just(CONTRACT_VERSION), 1 => any::<u32>()],
        any::<u32>(),
        any::<u64>(),
        prop_oneof![3 => 0.0..100.0f64, 1 => hostile_f64()],
        any::<u64>(),
        proptest::array::uniform6(prop_oneof![3 => -1.0..1.5f64, 1 => hostile_f64()]),
    )
        .prop_map(|(contract_version, flags, cycle, sim_time_s, publish_time_ns, q_rad)| SensorSample {
            contract_version,
            flags,
            cycle,
            sim_time_s,
            publish_time_ns,
            q_rad,
        })
}

/// A sample from arbitrary bytes, its version forced to this contract's half the time (so the
/// law sees arbitrary times and angles rather than only dropped samples).
fn byte_sample() -> impl Strategy<Value = SensorSample> {
    (proptest::array::uniform32(any::<u8>()), proptest::array::uniform32(any::<u8>()), any::<[u8; 16]>(), any::<bool>())
        .prop_map(|(a, b, c, force_version)| {
            let mut bytes = [0u8; 80];
            bytes[..32].copy_from_slice(&a);
            bytes[32..64].copy_from_slice(&b);
            bytes[64..].copy_from_slice(&c);
            if force_version {
                bytes[..4].copy_from_slice(&CONTRACT_VERSION.to_ne_bytes());
            }
            sample_from_bytes(&bytes)
        })
}

fn any_sample() -> impl Strategy<Value = SensorSample> {
    prop_oneof![field_sample(), byte_sample()]
}

/// What the controller process does with one sample: `None` if it drops it (another contract
/// version), else the command it sends. `started` follows the law's start.
fn controller_answer(law: &mut impl ControlLaw, started: &mut bool, sample: &SensorSample) -> Option<TorqueCommand> {
    if sample.contract_version != CONTRACT_VERSION {
        return None;
    }
    let output = if *started {
        law.step(sample.sim_time_s, &sample.q_rad)
    } else {
        match law.start(sample.sim_time_s, &sample.q_rad) {
            Ok(out) => {
                *started = true;
                out
            }
            Err(_) => StepOutput::safe(status::NOT_STARTED),
        }
    };
    Some(TorqueCommand {
        contract_version: CONTRACT_VERSION,
        status: output.status.0,
        cycle: sample.cycle,
        sensor_publish_time_ns: sample.publish_time_ns,
        receive_time_ns: 0,
        send_time_ns: 0,
        tau_nm: output.tau_nm,
    })
}

/// S1's law, as the concrete (cloneable) type the scenario file describes.
fn s1_law() -> Ptppc {
    let scenario = ControllerScenario::from_toml_str(S1).expect("S1 is valid");
    Ptppc::new(scenario.controller.ptppc_params(), scenario.reference.to_reference().expect("S1's reference"))
        .expect("S1 builds")
}

/// A first sample S1 starts on: t = 0, q = 0 (inside both funnels).
fn valid_first_sample() -> SensorSample {
    SensorSample { contract_version: CONTRACT_VERSION, ..SensorSample::default() }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_sample_read_from_bytes_has_every_field_at_its_contract_offset(bytes in any::<[u8; 80]>()) {
        let s = sample_from_bytes(&bytes);
        prop_assert_eq!(s.contract_version, u32_at(&bytes, 0));
        prop_assert_eq!(s.flags, u32_at(&bytes, 4));
        prop_assert_eq!(s.cycle, u64_at(&bytes, 8));
        prop_assert_eq!(s.sim_time_s.to_bits(), u64_at(&bytes, 16));
        prop_assert_eq!(s.publish_time_ns, u64_at(&bytes, 24));
        for i in 0..JOINT_COUNT {
            prop_assert_eq!(s.q_rad[i].to_bits(), u64_at(&bytes, 32 + 8 * i));
        }
        prop_assert_eq!(bytes_of::<_, 80>(&s), bytes, "bytes → sample → bytes");
    }

    #[test]
    fn a_command_read_from_bytes_has_every_field_at_its_contract_offset(bytes in any::<[u8; 88]>()) {
        let c = command_from_bytes(&bytes);
        prop_assert_eq!(c.contract_version, u32_at(&bytes, 0));
        prop_assert_eq!(c.status, u32_at(&bytes, 4));
        prop_assert_eq!(c.cycle, u64_at(&bytes, 8));
        prop_assert_eq!(c.sensor_publish_time_ns, u64_at(&bytes, 16));
        prop_assert_eq!(c.receive_time_ns, u64_at(&bytes, 24));
        prop_assert_eq!(c.send_time_ns, u64_at(&bytes, 32));
        for i in 0..JOINT_COUNT {
            prop_assert_eq!(c.tau_nm[i].to_bits(), u64_at(&bytes, 40 + 8 * i));
        }
        prop_assert_eq!(bytes_of::<_, 88>(&c), bytes, "bytes → command → bytes");
    }

    #[test]
    fn a_sample_built_from_fields_survives_the_trip_through_bytes(s in any_sample()) {
        let back = sample_from_bytes(&bytes_of::<_, 80>(&s));
        prop_assert_eq!(bytes_of::<_, 80>(&back), bytes_of::<_, 80>(&s));
    }

    #[test]
    fn the_plant_accepts_a_command_iff_its_version_and_torques_are_right(
        mut bytes in any::<[u8; 88]>(),
        version in prop_oneof![Just(Some(CONTRACT_VERSION)), Just(None)],
        torques in proptest::option::of(proptest::array::uniform6(hostile_f64())),
    ) {
        // Steer half the buffers to the right version, and write hostile torques into some.
        if let Some(v) = version {
            bytes[..4].copy_from_slice(&v.to_ne_bytes());
        }
        if let Some(tau) = torques {
            for (i, t) in tau.iter().enumerate() {
                bytes[40 + 8 * i..48 + 8 * i].copy_from_slice(&t.to_ne_bytes());
            }
        }
        let cmd = command_from_bytes(&bytes);
        let by_bytes = bytes[..4] == CONTRACT_VERSION.to_ne_bytes() && (0..JOINT_COUNT).all(|i| finite_bits_at(&bytes, 40 + 8 * i));
        prop_assert_eq!(plant_accepts(&cmd), by_bytes, "{:?}", cmd);
        if plant_accepts(&cmd) {
            prop_assert!(cmd.tau_nm.iter().all(|t| t.is_finite()), "an accepted command is applied as it is");
        }
    }

    #[test]
    fn every_answer_to_any_sample_is_one_the_plant_accepts(
        samples in proptest::collection::vec(any_sample(), 1..48),
        start_valid in prop_oneof![4 => Just(true), 1 => Just(false)],
    ) {
        let mut law = s1_law();
        let mut started = false;
        let first = start_valid.then(valid_first_sample);
        for (k, sample) in first.iter().chain(&samples).enumerate() {
            let was_started = started;
            // The same sample with other flags, cycle and publish time: the law's answer must not change.
            let mut twin_law = was_started.then(|| law.clone());
            let Some(cmd) = controller_answer(&mut law, &mut started, sample) else {
                prop_assert_ne!(sample.contract_version, CONTRACT_VERSION);
                continue;
            };
            prop_assert!(plant_accepts(&cmd), "sample {} {:?}: the plant would reject the answer {:?}", k, sample, cmd);
            prop_assert_eq!(cmd.cycle, sample.cycle);
            prop_assert_eq!(cmd.sensor_publish_time_ns, sample.publish_time_ns);
            prop_assert!(cmd.tau_nm.iter().all(|t| t.abs() <= TORQUE_LIMIT_NM), "{:?}", cmd.tau_nm);
            let finite = sample.sim_time_s.is_finite() && sample.q_rad.iter().all(|q| q.is_finite());
            if !finite {
                let expected = if was_started { status::REJECTED_NON_FINITE } else { status::NOT_STARTED };
                prop_assert_eq!(cmd.status, expected, "sample {} {:?}", k, sample);
                prop_assert_eq!(cmd.tau_nm, [0.0; JOINT_COUNT]);
            }
            if cmd.status & status::REJECTED_MASK != 0 {
                prop_assert_eq!(cmd.tau_nm, [0.0; JOINT_COUNT], "a rejection carries the safe output");
            }
            if !was_started && !started {
                // A refused start ends the controller's run (`StartRefused`).
                prop_assert_eq!(cmd.status, status::NOT_STARTED);
                break;
            }
            if let Some(twin) = twin_law.as_mut() {
                let other = SensorSample { flags: !sample.flags, cycle: sample.cycle ^ u64::MAX, publish_time_ns: 7, ..*sample };
                let mut twin_started = true;
                let twin_cmd = controller_answer(twin, &mut twin_started, &other).unwrap();
                prop_assert_eq!(bytes_of::<_, 48>(&twin_cmd.tau_nm), bytes_of::<_, 48>(&cmd.tau_nm));
                prop_assert_eq!(twin_cmd.status, cmd.status);
            }
        }
    }
}
