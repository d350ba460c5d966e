"""A plant of another design, in Python with iceoryx2's own binding, for the closed-loop benchmark.

It plays the plant's side of a pair as a user's Python stack would: it declares the wire
contract's two payloads with ctypes (same ``#[repr(C)]`` layout and iceoryx2 type names as
``ipc-types/src/lib.rs``), opens the pair's services with the pair's settings
(``ipc-types/pair-runtime/src/transport/mod.rs``), and then, on its own absolute 1 ms ticks: publishes
the joint angles, notifies, waits at most 500 µs (polling the subscriber) for the answer to that
cycle, and integrates a damped 6-joint model over the period with numpy (RK4, a few hundred
µs). A cycle whose answer is not in hand 500 µs after its publish is a miss (a late answer still
applies). At the end it prints one JSON line with its counts.

Run: ``python foreign_plant.py --pair NAME [--prefix space_arm] [--seconds 20] [--substeps 3]``,
with the controller (``controller run --pair NAME``) started beside it, before or after.
"""

import argparse
import ctypes
import json
import os
import sys
import time

# Small matrices gain nothing from BLAS threads, which would only compete for the CPUs.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import iceoryx2 as iox2  # noqa: E402
import numpy as np  # noqa: E402

JOINTS = 6
CONTRACT_VERSION = 1
SENSOR_FLAG_LAST_SAMPLE = 1 << 0
PERIOD_NS = 1_000_000
ANSWER_WAIT_NS = 500_000
QUEUE_DEPTH = 4


class SensorSample(ctypes.Structure):
    """The contract's ``SensorSample`` (80 bytes, alignment 8)."""

    _fields_ = [
        ("contract_version", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("cycle", ctypes.c_uint64),
        ("sim_time_s", ctypes.c_double),
        ("publish_time_ns", ctypes.c_uint64),
        ("q_rad", ctypes.c_double * JOINTS),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side registers."""
        return "space_arm::SensorSample::v1"


class TorqueCommand(ctypes.Structure):
    """The contract's ``TorqueCommand`` (88 bytes, alignment 8)."""

    _fields_ = [
        ("contract_version", ctypes.c_uint32),
        ("status", ctypes.c_uint32),
        ("cycle", ctypes.c_uint64),
        ("sensor_publish_time_ns", ctypes.c_uint64),
        ("receive_time_ns", ctypes.c_uint64),
        ("send_time_ns", ctypes.c_uint64),
        ("tau_nm", ctypes.c_double * JOINTS),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side registers."""
        return "space_arm::TorqueCommand::v1"


assert ctypes.sizeof(SensorSample) == 80 and ctypes.sizeof(TorqueCommand) == 88


class DampedArm:
    """A damped 6-joint arm: M(q) q'' = tau - D q' - K q, integrated with RK4.

    M(q) = M0 + 0.2 c c^T with c = cos q (symmetric positive definite, configuration dependent),
    D and K diagonal; units SI (kg m^2, N m s/rad, N m/rad). Each RK4 stage solves M(q) q'' = f.
    """

    def __init__(self, substeps: int) -> None:
        self.q = np.linspace(-0.3, 0.3, JOINTS)
        self.qd = np.zeros(JOINTS)
        self.m0 = np.diag(np.linspace(2.0, 0.5, JOINTS)) + 0.05 * np.ones((JOINTS, JOINTS))
        self.d = np.linspace(4.0, 1.0, JOINTS)
        self.k = np.linspace(20.0, 5.0, JOINTS)
        self.substeps = substeps

    def _accel(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        c = np.cos(q)
        return np.linalg.solve(self.m0 + 0.2 * np.outer(c, c), tau - self.d * qd - self.k * q)

    def step(self, tau: np.ndarray, dt_s: float) -> None:
        """Integrates one period of ``dt_s`` under the constant torque ``tau``."""
        h = dt_s / self.substeps
        q, qd = self.q, self.qd
        for _ in range(self.substeps):
            k1q, k1v = qd, self._accel(q, qd, tau)
            k2q, k2v = qd + 0.5 * h * k1v, self._accel(q + 0.5 * h * k1q, qd + 0.5 * h * k1v, tau)
            k3q, k3v = qd + 0.5 * h * k2v, self._accel(q + 0.5 * h * k2q, qd + 0.5 * h * k2v, tau)
            k4q, k4v = qd + h * k3v, self._accel(q + h * k3q, qd + h * k3v, tau)
            q = q + h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
            qd = qd + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        self.q, self.qd = q, qd


def percentile(values: list, p: float) -> float:
    """Percentile ``p`` (0-1) of ``values``, 0 when empty."""
    if not values:
        return 0.0
    ordered = sorted(values)
    return float(ordered[min(len(ordered) - 1, int(p * (len(ordered) - 1)))])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pair", required=True, help="pair name: services PREFIX/PAIR/...")
    parser.add_argument("--prefix", default="space_arm", help="service-name prefix")
    parser.add_argument("--seconds", type=float, default=20.0, help="run length, s (1 ms ticks)")
    parser.add_argument(
        "--substeps", type=int, default=3, help="RK4 substeps per tick (about 80-120 µs of numpy each)"
    )
    parser.add_argument("--connect-timeout-s", type=float, default=30.0, help="wait for the controller, s")
    args = parser.parse_args()
    if not 0 < args.seconds <= 3600:
        parser.error(f"--seconds {args.seconds} is out of range: allowed more than 0 up to 3600")
    if not 1 <= args.substeps <= 8:
        parser.error(f"--substeps {args.substeps} is out of range: allowed 1 to 8 (the 500 µs wait must fit)")

    iox2.set_log_level(iox2.LogLevel.Error)
    node = iox2.NodeBuilder.new().name(iox2.NodeName.new(f"plant.{args.pair}")).create(iox2.ServiceType.Ipc)
    base = f"{args.prefix}/{args.pair}"

    def pubsub(name: str, payload: type) -> "iox2.PortFactoryPublishSubscribe":
        return (
            node.service_builder(iox2.ServiceName.new(f"{base}/{name}"))
            .publish_subscribe(payload)
            .enable_safe_overflow(True)
            .subscriber_max_buffer_size(QUEUE_DEPTH)
            .history_size(0)
            .max_publishers(1)
            .max_subscribers(4)
            .max_nodes(8)
            .open_or_create()
        )

    def event(name: str) -> "iox2.PortFactoryEvent":
        return (
            node.service_builder(iox2.ServiceName.new(f"{base}/{name}"))
            .event()
            .max_notifiers(4)
            .max_listeners(4)
            .max_nodes(8)
            .open_or_create()
        )

    sensor = pubsub("sensor", SensorSample)
    torque = pubsub("torque", TorqueCommand)
    publisher = sensor.publisher_builder().create()
    subscriber = torque.subscriber_builder().buffer_size(QUEUE_DEPTH).create()
    notifier = event("sensor/event").notifier_builder().create()
    # The controller notifies this event after each answer; the port is opened as the Rust plant
    # opens it, though the wait below polls (see there).
    _listener = event("torque/event").listener_builder().create()

    arm = DampedArm(args.substeps)

    deadline = time.monotonic_ns() + int(args.connect_timeout_s * 1e9)
    while torque.dynamic_config.number_of_publishers == 0 or sensor.dynamic_config.number_of_subscribers == 0:
        if time.monotonic_ns() > deadline:
            print(json.dumps({"error": f"no controller connected within {args.connect_timeout_s} s"}), flush=True)
            return 3
        time.sleep(0.001)

    cycles = int(args.seconds * 1000)
    tau = np.zeros(JOINTS)
    misses = late = answered = overruns = rejected = 0
    answer_us, work_us = [], []
    start = time.monotonic_ns() + 20 * PERIOD_NS
    for k in range(cycles):
        at = start + k * PERIOD_NS
        now = time.monotonic_ns()
        if now < at:
            time.sleep((at - now) / 1e9)
        elif now - at > PERIOD_NS:
            # Woke more than a period late: drop the ticks missed and keep the phase, as a plant on
            # absolute ticks does, rather than publishing late for the rest of the run.
            overruns += 1
            start += (now - at) // PERIOD_NS * PERIOD_NS
        sample = SensorSample(
            contract_version=CONTRACT_VERSION,
            flags=SENSOR_FLAG_LAST_SAMPLE if k + 1 == cycles else 0,
            cycle=k,
            sim_time_s=k * PERIOD_NS / 1e9,
            publish_time_ns=time.monotonic_ns(),
            q_rad=(ctypes.c_double * JOINTS)(*arm.q),
        )
        publisher.loan_uninit().write_payload(sample).send()
        notifier.notify()
        published = sample.publish_time_ns
        # Poll for the answer: `Listener.timed_wait` rounds a sub-millisecond timeout up to whole
        # jiffies (milliseconds; docs/real-time.md, "Two iceoryx2 details"), so sleeping on the
        # torque event would overrun the tick whenever the answer is not there first.
        got = None
        while got is None and time.monotonic_ns() - published <= ANSWER_WAIT_NS:
            received = subscriber.receive()
            if received is not None:
                cmd = received.payload().contents
                if cmd.cycle == k:
                    got = (cmd.contract_version, cmd.status, list(cmd.tau_nm))
        waited_ns = time.monotonic_ns() - published
        if got is None or waited_ns > ANSWER_WAIT_NS:
            # Not in hand within 500 µs, whenever it was sent: the plant's deadline has passed.
            misses += 1
        if got is not None:
            answered += 1
            late += waited_ns > ANSWER_WAIT_NS
            answer_us.append(waited_ns / 1e3)
            version, _status, torques = got
            if version == CONTRACT_VERSION and np.all(np.isfinite(torques)):
                # Hold the previous torque on a refused command, as the real plant does.
                tau = np.clip(np.array(torques), -50.0, 50.0)
            else:
                rejected += 1
        worked = time.perf_counter_ns()
        arm.step(tau, PERIOD_NS / 1e9)
        work_us.append((time.perf_counter_ns() - worked) / 1e3)

    print(
        json.dumps(
            {
                "cycles": cycles,
                "misses": misses,
                "answered": answered,
                "late_answers": late,
                "plant_overruns": overruns,
                "rejected_commands": rejected,
                "answer_us_p50": percentile(answer_us, 0.5),
                "answer_us_p99": percentile(answer_us, 0.99),
                "work_us_p50": percentile(work_us, 0.5),
                "rk4_substeps": arm.substeps,
                "final_q_finite": bool(np.all(np.isfinite(arm.q))),
            }
        ),
        flush=True,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
