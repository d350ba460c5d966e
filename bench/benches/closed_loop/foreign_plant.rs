//! A plant of someone else's design, for the foreign-timing goal: written on iceoryx2 alone
//! (its own `#[repr(C)]` types under the contract's type names, as a C or Python peer would
//! declare them), publishing on its own 1 kHz ticks with ±200 µs of uniform jitter, notifying
//! after each publish, and waiting 500 µs (polling) for each answer. It counts its own misses.

use iceoryx2::prelude::*;
use ipc_types::JOINT_COUNT;
use std::time::{Duration, Instant};

/// The contract's `SensorSample`, declared independently.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("space_arm::SensorSample::v1")]
#[repr(C)]
struct Sensor {
    contract_version: u32,
    flags: u32,
    cycle: u64,
    sim_time_s: f64,
    publish_time_ns: u64,
    q_rad: [f64; JOINT_COUNT],
}

/// The contract's `TorqueCommand`, declared independently.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("space_arm::TorqueCommand::v1")]
#[repr(C)]
struct Torque {
    contract_version: u32,
    status: u32,
    cycle: u64,
    sensor_publish_time_ns: u64,
    receive_time_ns: u64,
    send_time_ns: u64,
    tau_nm: [f64; JOINT_COUNT],
}

const JITTER_NS: i64 = 200_000;
const WAIT: Duration = Duration::from_micros(500);

fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid, writable timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// A publish-subscribe service with the pair's settings, as the contract's README lists them for
/// peers.
fn pubsub<T: ZeroCopySend + std::fmt::Debug + Copy + 'static>(
    node: &Node<ipc::Service>,
    name: &ServiceName,
) -> iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()> {
    node.service_builder(name)
        .publish_subscribe::<T>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(4)
        .history_size(0)
        .max_publishers(1)
        .max_subscribers(4)
        .max_nodes(8)
        .open_or_create()
        .expect("a service the pair can share")
}

/// What the foreign plant saw.
pub struct ForeignRun {
    /// Cycles published.
    pub cycles: u64,
    /// Cycles with no answer within 500 µs.
    pub misses: u64,
}

/// Runs the foreign plant for `cycles` on the pair `prefix/pair`, with the controller process
/// started by `spawn_controller` once the services exist.
pub fn run(
    prefix: &str,
    pair: &str,
    cycles: u64,
    spawn_controller: impl FnOnce() -> std::process::Child,
) -> ForeignRun {
    set_log_level(LogLevel::Error);
    let node = NodeBuilder::new().create::<ipc::Service>().expect("node");
    let name = |s: &str| ServiceName::new(&format!("{prefix}/{pair}/{s}")).expect("service name");
    let sensor = pubsub::<Sensor>(&node, &name("sensor"));
    let torque = pubsub::<Torque>(&node, &name("torque"));
    let event =
        |s| node.service_builder(&name(s)).event().max_notifiers(4).max_listeners(4).max_nodes(8).open_or_create();
    let sensor_event = event("sensor/event").expect("sensor event");
    let _torque_event = event("torque/event").expect("torque event");
    let publisher = sensor.publisher_builder().create().expect("publisher");
    let notifier = sensor_event.notifier_builder().create().expect("notifier");
    let subscriber = torque.subscriber_builder().buffer_size(4).create().expect("subscriber");
    let mut controller = spawn_controller();
    while torque.dynamic_config().number_of_publishers() == 0 || sensor.dynamic_config().number_of_subscribers() == 0 {
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut rng: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut misses = 0;
    let start = monotonic_ns() + 20_000_000;
    for k in 0..cycles {
        rng = rng.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        let jitter = ((rng >> 33) as i64 % (2 * JITTER_NS + 1)) - JITTER_NS;
        let at = (start + k * 1_000_000).saturating_add_signed(jitter);
        while monotonic_ns() < at.saturating_sub(60_000) {
            std::thread::sleep(Duration::from_micros(20));
        }
        while monotonic_ns() < at {
            std::hint::spin_loop();
        }
        let flags = if k + 1 == cycles { 1 } else { 0 };
        let q_rad = [0.0; JOINT_COUNT];
        let sample = Sensor {
            contract_version: 1,
            flags,
            cycle: k,
            sim_time_s: k as f64 * 1e-3,
            publish_time_ns: monotonic_ns(),
            q_rad,
        };
        publisher.loan_uninit().expect("loan").write_payload(sample).send().expect("send");
        notifier.notify().expect("notify");
        let sent = Instant::now();
        loop {
            match subscriber.receive().expect("receive") {
                Some(answer) if answer.cycle == k => break,
                Some(_) => continue,
                None if sent.elapsed() > WAIT => {
                    misses += 1;
                    break;
                }
                None => std::hint::spin_loop(),
            }
        }
    }
    let _ = controller.wait();
    ForeignRun { cycles, misses }
}
