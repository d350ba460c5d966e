//! Fuzz target: wire samples made of arbitrary bytes.
//!
//! Every 80 bytes are read as a `SensorSample` (`ptr::read_unaligned`) and handled as the
//! controller process does (`controller/src/bin/controller/run_loop.rs`): another contract version
//! is dropped; otherwise the S1 law, started on a valid first sample, steps on `sim_time_s` and
//! `q_rad`, and the answer is a `TorqueCommand` of this version. The plant's acceptance rule
//! (replicated from `fn acceptable` in `plant/src/bin/plant/cycle_loop.rs`) must accept every
//! answer, and a non-finite sample must be answered with the safe output and `REJECTED_NON_FINITE`.
//! The same bytes, read as 88-byte `TorqueCommand`s, must be accepted by that rule exactly when
//! their version bytes and the torques' exponent bits say so.

#![no_main]

use ipc_types::{CONTRACT_VERSION, SensorSample, TorqueCommand, status};
use libfuzzer_sys::fuzz_target;
use space_arm_fuzz::{SCENARIO_TORQUE_LIMIT_NM, StepChecker, plant_accepts, s1_params, u64_at};

fuzz_target!(|data: &[u8]| {
    let limit = [SCENARIO_TORQUE_LIMIT_NM; 6];
    let reference = controller::Reference::SetPoint { q_rad: [30f64.to_radians(); 6] };
    let law = controller::Ptppc::new(s1_params(limit, 1), reference).expect("valid parameters");
    let mut checker = StepChecker::start(law, limit, 0.0, &[0.0; 6]);
    for chunk in data.chunks_exact(80) {
        let bytes: &[u8; 80] = chunk.try_into().unwrap();
        // SAFETY: 80 readable bytes, `size_of::<SensorSample>()`; unaligned read; every bit pattern is
        // a valid `SensorSample` (u32, u64 and f64 fields only).
        let sample = unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<SensorSample>()) };
        if sample.contract_version != CONTRACT_VERSION {
            continue; // dropped unanswered, as the controller process does
        }
        let out = checker.step(sample.sim_time_s, &sample.q_rad);
        let cmd = TorqueCommand {
            contract_version: CONTRACT_VERSION,
            status: out.status.0,
            cycle: sample.cycle,
            sensor_publish_time_ns: sample.publish_time_ns,
            receive_time_ns: 0,
            send_time_ns: 0,
            tau_nm: out.tau_nm,
        };
        assert!(plant_accepts(&cmd), "the plant would reject the answer {cmd:?} to {sample:?}");
        if !(sample.sim_time_s.is_finite() && sample.q_rad.iter().all(|q| q.is_finite())) {
            assert_eq!(cmd.status, status::REJECTED_NON_FINITE);
        }
    }
    for chunk in data.chunks_exact(88) {
        let bytes: &[u8; 88] = chunk.try_into().unwrap();
        // SAFETY: as above, for the 88 bytes of a `TorqueCommand`.
        let cmd = unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<TorqueCommand>()) };
        let by_bytes = bytes[..4] == CONTRACT_VERSION.to_ne_bytes()
            && (0..6).all(|i| (u64_at(&bytes[40 + 8 * i..]) >> 52) & 0x7ff != 0x7ff);
        assert_eq!(plant_accepts(&cmd), by_bytes, "{cmd:?}");
    }
});
