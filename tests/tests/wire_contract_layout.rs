//! The Rust wire types and `ipc-types/include/space_arm_ipc.h` agree on size, alignment, every
//! field offset, every constant and the iceoryx2 type names.

use ipc_types::{SensorSample, TorqueCommand, status};
use std::mem::{align_of, offset_of, size_of};
use tests::c_header;

#[test]
fn sensor_sample_layout_matches_the_c_header() {
    let rust = [
        size_of::<SensorSample>(),
        align_of::<SensorSample>(),
        offset_of!(SensorSample, contract_version),
        offset_of!(SensorSample, flags),
        offset_of!(SensorSample, cycle),
        offset_of!(SensorSample, sim_time_s),
        offset_of!(SensorSample, publish_time_ns),
        offset_of!(SensorSample, q_rad),
    ];
    let c = c_header::sensor_layout();
    assert_eq!(rust, c, "[size, align, offsets...] Rust vs C");
    assert_eq!(size_of::<SensorSample>(), 80);
}

#[test]
fn torque_command_layout_matches_the_c_header() {
    let rust = [
        size_of::<TorqueCommand>(),
        align_of::<TorqueCommand>(),
        offset_of!(TorqueCommand, contract_version),
        offset_of!(TorqueCommand, status),
        offset_of!(TorqueCommand, cycle),
        offset_of!(TorqueCommand, sensor_publish_time_ns),
        offset_of!(TorqueCommand, receive_time_ns),
        offset_of!(TorqueCommand, send_time_ns),
        offset_of!(TorqueCommand, tau_nm),
    ];
    let c = c_header::torque_layout();
    assert_eq!(rust, c, "[size, align, offsets...] Rust vs C");
    assert_eq!(size_of::<TorqueCommand>(), 88);
}

#[test]
fn constants_match_the_c_header() {
    let rust = [
        ipc_types::CONTRACT_VERSION,
        ipc_types::JOINT_COUNT as u32,
        ipc_types::SENSOR_FLAG_LAST_SAMPLE,
        ipc_types::SENSOR_FLAG_LOCKSTEP,
        status::CLAMP_Q_JOINT0,
        status::CLAMP_X_JOINT0,
        status::CLAMP_Q_MASK,
        status::CLAMP_X_MASK,
        status::REJECTED_NON_FINITE,
        status::REJECTED_OUT_OF_ORDER,
        status::TORQUE_SATURATED,
        status::NOT_STARTED,
        status::TD_SATURATED,
        status::DEADLINE_MISSED,
        ipc_types::JOINT_COUNT as u32,
    ];
    let c = c_header::constants();
    assert_eq!(rust, c);
}

#[test]
fn type_names_match_the_c_header_and_the_iceoryx2_registration() {
    use iceoryx2::prelude::ZeroCopySend;
    use pair_runtime::wire::Wire;
    let (sensor, torque) = c_header::type_names();
    assert_eq!(sensor, ipc_types::SENSOR_SAMPLE_TYPE_NAME);
    assert_eq!(torque, ipc_types::TORQUE_COMMAND_TYPE_NAME);
    // SAFETY: type_name only returns the attribute's string.
    unsafe {
        assert_eq!(<Wire<SensorSample> as ZeroCopySend>::type_name(), ipc_types::SENSOR_SAMPLE_TYPE_NAME);
        assert_eq!(<Wire<TorqueCommand> as ZeroCopySend>::type_name(), ipc_types::TORQUE_COMMAND_TYPE_NAME);
    }
    assert!(sensor.ends_with(&format!("::v{}", ipc_types::CONTRACT_VERSION)));
}

#[test]
fn the_iceoryx2_payload_wrapper_keeps_the_contract_layout() {
    use pair_runtime::wire::Wire;
    assert_eq!(size_of::<Wire<SensorSample>>(), size_of::<SensorSample>());
    assert_eq!(align_of::<Wire<SensorSample>>(), align_of::<SensorSample>());
    assert_eq!(size_of::<Wire<TorqueCommand>>(), size_of::<TorqueCommand>());
    assert_eq!(align_of::<Wire<TorqueCommand>>(), align_of::<TorqueCommand>());
}
