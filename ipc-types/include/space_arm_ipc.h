/*
 * space_arm_ipc.h - wire contract between the space-manipulator plant and controller processes.
 *
 * Mirrors ipc-types/src/lib.rs (Rust) field for field; the workspace's `tests` crate compiles this
 * header and checks size, alignment and every offset against the Rust types.
 *
 * Units are in the field names: _s seconds, _ns nanoseconds of CLOCK_MONOTONIC, _rad radians,
 * _nm newton metres. All numbers are native-endian (both processes share one machine).
 *
 * Services (iceoryx2), for pair <pair> under prefix <prefix> (default "space_arm", "pair0"):
 *   <prefix>/<pair>/sensor        publish-subscribe, payload SpaceArmSensorSample
 *   <prefix>/<pair>/sensor/event  event, notified after each sensor sample is sent
 *   <prefix>/<pair>/torque        publish-subscribe, payload SpaceArmTorqueCommand
 *   <prefix>/<pair>/torque/event  event, notified after each torque command is sent
 * Register the payloads under the type names below so Rust peers accept the connection.
 */
#ifndef SPACE_ARM_IPC_H
#define SPACE_ARM_IPC_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SPACE_ARM_CONTRACT_VERSION 1u
#define SPACE_ARM_JOINT_COUNT 6

#define SPACE_ARM_SENSOR_SAMPLE_TYPE_NAME "space_arm::SensorSample::v1"
#define SPACE_ARM_TORQUE_COMMAND_TYPE_NAME "space_arm::TorqueCommand::v1"

/* SpaceArmSensorSample.flags */
#define SPACE_ARM_SENSOR_FLAG_LAST_SAMPLE (1u << 0)
#define SPACE_ARM_SENSOR_FLAG_LOCKSTEP (1u << 1)

/* SpaceArmTorqueCommand.status; joint-indexed bits are BASE << joint, joint 0..5 */
#define SPACE_ARM_STATUS_CLAMP_Q_JOINT0 (1u << 0)
#define SPACE_ARM_STATUS_CLAMP_X_JOINT0 (1u << 8)
#define SPACE_ARM_STATUS_CLAMP_Q_MASK (0xffu << 0)
#define SPACE_ARM_STATUS_CLAMP_X_MASK (0xffu << 8)
#define SPACE_ARM_STATUS_REJECTED_NON_FINITE (1u << 16)
#define SPACE_ARM_STATUS_REJECTED_OUT_OF_ORDER (1u << 17)
#define SPACE_ARM_STATUS_TORQUE_SATURATED (1u << 18)
#define SPACE_ARM_STATUS_NOT_STARTED (1u << 19)
#define SPACE_ARM_STATUS_TD_SATURATED (1u << 20)
#define SPACE_ARM_STATUS_DEADLINE_MISSED (1u << 21)

/* Plant -> controller, once per period: joint angles at the start of cycle `cycle`. 80 bytes. */
typedef struct SpaceArmSensorSample {
    uint32_t contract_version; /* SPACE_ARM_CONTRACT_VERSION of the sender */
    uint32_t flags;            /* SPACE_ARM_SENSOR_FLAG_* */
    uint64_t cycle;            /* k, from 0, +1 per period */
    double sim_time_s;         /* t_k = k*h */
    uint64_t publish_time_ns;  /* CLOCK_MONOTONIC at publish */
    double q_rad[SPACE_ARM_JOINT_COUNT]; /* joint angles */
} SpaceArmSensorSample;

/* Controller -> plant, answering one sensor sample. 88 bytes. */
typedef struct SpaceArmTorqueCommand {
    uint32_t contract_version;       /* SPACE_ARM_CONTRACT_VERSION of the sender */
    uint32_t status;                 /* SPACE_ARM_STATUS_* */
    uint64_t cycle;                  /* the sensor cycle answered */
    uint64_t sensor_publish_time_ns; /* echoed SpaceArmSensorSample.publish_time_ns */
    uint64_t receive_time_ns;        /* CLOCK_MONOTONIC when the controller took the sample */
    uint64_t send_time_ns;           /* CLOCK_MONOTONIC just before publishing this command */
    double tau_nm[SPACE_ARM_JOINT_COUNT]; /* joint torques, always finite */
} SpaceArmTorqueCommand;

#if defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
_Static_assert(sizeof(SpaceArmSensorSample) == 80, "SpaceArmSensorSample must be 80 bytes");
_Static_assert(sizeof(SpaceArmTorqueCommand) == 88, "SpaceArmTorqueCommand must be 88 bytes");
#endif

#ifdef __cplusplus
}
#endif

#endif /* SPACE_ARM_IPC_H */
