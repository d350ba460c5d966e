/* Reports the C layout of the wire contract for the Rust layout test. */
#include <stdalign.h>
#include <stddef.h>
#include "space_arm_ipc.h"

/* size, align, then the offset of every field in declaration order. */
const size_t space_arm_probe_sensor_layout[8] = {
    sizeof(SpaceArmSensorSample),
    alignof(SpaceArmSensorSample),
    offsetof(SpaceArmSensorSample, contract_version),
    offsetof(SpaceArmSensorSample, flags),
    offsetof(SpaceArmSensorSample, cycle),
    offsetof(SpaceArmSensorSample, sim_time_s),
    offsetof(SpaceArmSensorSample, publish_time_ns),
    offsetof(SpaceArmSensorSample, q_rad),
};

const size_t space_arm_probe_torque_layout[9] = {
    sizeof(SpaceArmTorqueCommand),
    alignof(SpaceArmTorqueCommand),
    offsetof(SpaceArmTorqueCommand, contract_version),
    offsetof(SpaceArmTorqueCommand, status),
    offsetof(SpaceArmTorqueCommand, cycle),
    offsetof(SpaceArmTorqueCommand, sensor_publish_time_ns),
    offsetof(SpaceArmTorqueCommand, receive_time_ns),
    offsetof(SpaceArmTorqueCommand, send_time_ns),
    offsetof(SpaceArmTorqueCommand, tau_nm),
};

/* Constants, in the order the Rust test lists them. */
const unsigned int space_arm_probe_constants[15] = {
    SPACE_ARM_CONTRACT_VERSION,
    SPACE_ARM_JOINT_COUNT,
    SPACE_ARM_SENSOR_FLAG_LAST_SAMPLE,
    SPACE_ARM_SENSOR_FLAG_LOCKSTEP,
    SPACE_ARM_STATUS_CLAMP_Q_JOINT0,
    SPACE_ARM_STATUS_CLAMP_X_JOINT0,
    SPACE_ARM_STATUS_CLAMP_Q_MASK,
    SPACE_ARM_STATUS_CLAMP_X_MASK,
    SPACE_ARM_STATUS_REJECTED_NON_FINITE,
    SPACE_ARM_STATUS_REJECTED_OUT_OF_ORDER,
    SPACE_ARM_STATUS_TORQUE_SATURATED,
    SPACE_ARM_STATUS_NOT_STARTED,
    SPACE_ARM_STATUS_TD_SATURATED,
    SPACE_ARM_STATUS_DEADLINE_MISSED,
    sizeof(((SpaceArmTorqueCommand *)0)->tau_nm) / sizeof(double),
};

const char space_arm_probe_sensor_type_name[] = SPACE_ARM_SENSOR_SAMPLE_TYPE_NAME;
const char space_arm_probe_torque_type_name[] = SPACE_ARM_TORQUE_COMMAND_TYPE_NAME;
