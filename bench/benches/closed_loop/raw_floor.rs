//! The floor: a minimal two-process ping-pong on iceoryx2 alone, none of this project's code.
//! Payloads of the contract's sizes (80 bytes out, 88 back), both sides busy-polling their
//! subscriber, no event notification, the ping side on absolute 1 ms ticks as the plant is.

use iceoryx2::prelude::*;
use std::time::{Duration, Instant};

/// 80 bytes, the size of `SensorSample`; word 0 carries the cycle.
type Ping = [u64; 10];
/// 88 bytes, the size of `TorqueCommand`; word 0 echoes the cycle.
type Pong = [u64; 11];

const PERIOD: Duration = Duration::from_millis(1);
/// The answer must come within this, as the pair's 500 µs deadline.
const DEADLINE: Duration = Duration::from_micros(500);
/// The ping side sleeps until this much before each tick, then spins.
const SPIN_LEAD: Duration = Duration::from_micros(100);

fn services(
    node: &Node<ipc::Service>,
    base: &str,
) -> (
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Ping, ()>,
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Pong, ()>,
) {
    let open = |suffix: &str| ServiceName::new(&format!("{base}/{suffix}")).expect("valid service name");
    let ping = node.service_builder(&open("ping")).publish_subscribe::<Ping>().open_or_create().expect("ping service");
    let pong = node.service_builder(&open("pong")).publish_subscribe::<Pong>().open_or_create().expect("pong service");
    (ping, pong)
}

/// The pong process: answers every ping with its cycle until the last (`u64::MAX` in word 1).
pub fn pong(base: &str) {
    set_log_level(LogLevel::Error);
    let node = NodeBuilder::new().create::<ipc::Service>().expect("node");
    let (ping, pong) = services(&node, base);
    let subscriber = ping.subscriber_builder().create().expect("subscriber");
    let publisher = pong.publisher_builder().create().expect("publisher");
    let give_up = Instant::now() + Duration::from_secs(600);
    while Instant::now() < give_up {
        if let Some(sample) = subscriber.receive().expect("receive") {
            let mut answer = [0u64; 11];
            answer[0] = sample[0];
            publisher.loan_uninit().expect("loan").write_payload(answer).send().expect("send");
            if sample[1] == u64::MAX {
                return;
            }
        }
        std::hint::spin_loop();
    }
}

/// The ping process side: `cycles` pings at 1 kHz against a pong started with `spawn_pong`;
/// returns the round trips (ns) of the answered cycles and the count of misses.
pub fn ping(base: &str, cycles: u64, spawn_pong: impl FnOnce() -> std::process::Child) -> (Vec<u64>, u64) {
    set_log_level(LogLevel::Error);
    let node = NodeBuilder::new().create::<ipc::Service>().expect("node");
    let (ping, pong) = services(&node, base);
    let publisher = ping.publisher_builder().create().expect("publisher");
    let subscriber = pong.subscriber_builder().create().expect("subscriber");
    let mut child = spawn_pong();
    while ping.dynamic_config().number_of_subscribers() == 0 || pong.dynamic_config().number_of_publishers() == 0 {
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut round_trips = Vec::with_capacity(cycles as usize);
    let mut misses = 0;
    let start = Instant::now() + 10 * PERIOD;
    for k in 0..cycles {
        let tick = start + PERIOD * k as u32;
        if let Some(nap) = tick.checked_duration_since(Instant::now() + SPIN_LEAD) {
            std::thread::sleep(nap);
        }
        while Instant::now() < tick {
            std::hint::spin_loop();
        }
        let mut payload = [0u64; 10];
        payload[0] = k;
        payload[1] = if k + 1 == cycles { u64::MAX } else { 0 };
        let sent = Instant::now();
        publisher.loan_uninit().expect("loan").write_payload(payload).send().expect("send");
        loop {
            if let Some(answer) = subscriber.receive().expect("receive") {
                if answer[0] == k {
                    round_trips.push(sent.elapsed().as_nanos() as u64);
                    break;
                }
                continue;
            }
            if sent.elapsed() > DEADLINE {
                misses += 1;
                break;
            }
            std::hint::spin_loop();
        }
    }
    let _ = child.wait();
    (round_trips, misses)
}
