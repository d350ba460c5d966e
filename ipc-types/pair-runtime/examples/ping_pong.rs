//! The runtime's endpoint alone: two processes exchange the contract's samples over iceoryx2.
//!
//! `cargo run -p pair-runtime --example ping_pong` starts a copy of itself as the controller end
//! (`pong`), then plays the plant (`ping`): it sends 200 `SensorSample`s, waits for the
//! `TorqueCommand` answering each (τ = −q), and prints how many were answered and the median
//! round trip.

use ipc_types::{CONTRACT_VERSION, SENSOR_FLAG_LAST_SAMPLE, SensorSample, ServiceNames, TorqueCommand};
use pair_runtime::clock::monotonic_ns;
use pair_runtime::domain::Domain;
use pair_runtime::transport::{ControllerEndpoint, PlantEndpoint};
use pair_runtime::wait::WaitStrategy;
use std::time::Duration;

const SAMPLES: u64 = 200;
const SECOND_NS: u64 = 1_000_000_000;
type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if let [_, role, pair] = args.as_slice()
        && role == "pong"
    {
        return pong(pair);
    }
    let pair = format!("ping-pong-{}", std::process::id());
    let names = ServiceNames::new("space_arm_example", &pair)?;
    let ping = PlantEndpoint::open_plant(&pair, &names, &Domain::iceoryx2_default())?;
    let mut pong = std::process::Command::new(std::env::current_exe()?).args(["pong", &pair]).spawn()?;
    while !ping.peer_connected() {
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut round_trips = Vec::new();
    for cycle in 0..SAMPLES {
        let flags = if cycle + 1 == SAMPLES { SENSOR_FLAG_LAST_SAMPLE } else { 0 };
        let (sent, q_rad) = (monotonic_ns(), [cycle as f64 * 1e-3; 6]);
        let contract_version = CONTRACT_VERSION;
        ping.send(SensorSample { contract_version, flags, cycle, publish_time_ns: sent, q_rad, ..Default::default() })?;
        match ping.wait_receive(WaitStrategy::Event, sent, sent + SECOND_NS)? {
            Some(a) if a.cycle == cycle && a.tau_nm == q_rad.map(|q| -q) => round_trips.push(monotonic_ns() - sent),
            other => println!("cycle {cycle}: unexpected answer {other:?}"),
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    pong.wait()?;
    round_trips.sort_unstable();
    let p50_us = round_trips.get(round_trips.len() / 2).map_or(f64::NAN, |ns| *ns as f64 / 1e3);
    println!("ping: {} of {SAMPLES} samples answered, round trip p50 {p50_us:.1} µs", round_trips.len());
    Ok(())
}

/// The controller end: answers every sample with τ = −q until the last one.
fn pong(pair: &str) -> Result<()> {
    let names = ServiceNames::new("space_arm_example", pair)?;
    let endpoint = ControllerEndpoint::open_controller(pair, &names, &Domain::iceoryx2_default())?;
    loop {
        let now = monotonic_ns();
        let Some(sample) = endpoint.wait_receive(WaitStrategy::Event, now, now + 10 * SECOND_NS)? else {
            return Err("pong: no sample for 10 s".into());
        };
        endpoint.send(TorqueCommand {
            contract_version: CONTRACT_VERSION,
            cycle: sample.cycle,
            sensor_publish_time_ns: sample.publish_time_ns,
            tau_nm: sample.q_rad.map(|q| -q),
            ..Default::default()
        })?;
        if sample.flags & SENSOR_FLAG_LAST_SAMPLE != 0 {
            return Ok(());
        }
    }
}
