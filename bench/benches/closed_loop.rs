//! The closed loop at 1 kHz against its floor.
//!
//! Run: `cargo bench -p bench --bench closed_loop` (builds the release binaries first).
//! Options after `--`: `--seconds N` (closed-loop duration, default 60), `--floor-seconds N`
//! (ping-pong duration per strategy, default 20).
//!
//! 1. The floor: a raw iceoryx2 ping-pong between two processes with the same payloads
//!    (`SensorSample` out, `TorqueCommand` back), at 1 kHz with absolute sleeps, for each wait
//!    strategy. No control law, no physics: what the transport and the machine cost.
//! 2. The S1 pair through the launcher, real time, for `--seconds`, with the real-time settings
//!    and without them.
//!
//! It prints round-trip percentiles, misses, and each closed-loop p50 as a ratio of the floor of
//! the same wait strategy.

use bench::histogram::{LatencyHistogram, Percentiles, format_ns};
use bench::summary::Summary;
use ipc_types::service::ServiceNames;
use ipc_types::{CONTRACT_VERSION, SensorSample, TorqueCommand};
use pair_runtime::domain::Domain;
use pair_runtime::process::stats::read_json;
use pair_runtime::transport::{ControllerEndpoint, PlantEndpoint};
use pair_runtime::wait::{WaitKind, WaitStrategy};
use pair_runtime::{clock, realtime};
use std::path::{Path, PathBuf};
use std::process::Command;

const PERIOD_NS: u64 = 1_000_000;
const SPIN_US: u64 = 100;

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The pong side: answer every sample until the last one.
fn pong(pair: &str, strategy: WaitStrategy) {
    // Real-time setup before connecting, as the controller process does.
    realtime::apply(&realtime::RtRequest::full(1, 80));
    let names = ServiceNames::new("space_arm_bench", pair).expect("valid names");
    let endpoint = ControllerEndpoint::open_controller(pair, &names, &Domain::iceoryx2_default()).expect("open pong");
    let mut expected = clock::monotonic_ns();
    loop {
        let now = clock::monotonic_ns();
        let Some(s) = endpoint.wait_receive(strategy, expected.max(now), now + 2_000_000_000).expect("receive") else {
            return;
        };
        let receive = clock::monotonic_ns();
        endpoint
            .send(TorqueCommand {
                contract_version: CONTRACT_VERSION,
                status: 0,
                cycle: s.cycle,
                sensor_publish_time_ns: s.publish_time_ns,
                receive_time_ns: receive,
                send_time_ns: clock::monotonic_ns(),
                tau_nm: s.q_rad,
            })
            .expect("send");
        if s.flags & ipc_types::SENSOR_FLAG_LAST_SAMPLE != 0 {
            return;
        }
        expected = s.publish_time_ns + PERIOD_NS;
    }
}

/// The ping side: one sample per period, histogram of the round trip; returns (rtt, misses).
fn ping(strategy: WaitStrategy, seconds: u64) -> (Percentiles, u64) {
    let pair = format!("pingpong-{}-{}", std::process::id(), strategy.name());
    let names = ServiceNames::new("space_arm_bench", &pair).expect("valid names");
    let endpoint = PlantEndpoint::open_plant(&pair, &names, &Domain::iceoryx2_default()).expect("open ping");
    let mut child = Command::new(std::env::current_exe().expect("self"))
        .args(["--pong", &pair, strategy.name()])
        .spawn()
        .expect("spawn pong");
    while !endpoint.peer_connected() {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    realtime::apply(&realtime::RtRequest::full(0, 80));
    let cycles = seconds * 1000;
    let mut rtt = LatencyHistogram::new();
    let mut misses = 0;
    let start = clock::monotonic_ns() + 10 * PERIOD_NS;
    let mut wake = clock::WakeLatency::default();
    for k in 0..cycles {
        let scheduled = start + k * PERIOD_NS;
        // Wake-up as the plant does it.
        wake.sleep_then_spin_until_ns(scheduled, strategy.wake_lead_ns());
        let publish = clock::monotonic_ns();
        let flags = if k + 1 == cycles { ipc_types::SENSOR_FLAG_LAST_SAMPLE } else { 0 };
        endpoint
            .send(SensorSample {
                contract_version: CONTRACT_VERSION,
                flags,
                cycle: k,
                sim_time_s: 0.0,
                publish_time_ns: publish,
                q_rad: [0.0; 6],
            })
            .expect("send");
        loop {
            match endpoint.wait_receive(strategy, publish, scheduled + PERIOD_NS / 2).expect("receive") {
                Some(cmd) if cmd.cycle == k => {
                    rtt.record(clock::monotonic_ns() - publish);
                    break;
                }
                Some(_) => continue,
                None => {
                    misses += 1;
                    break;
                }
            }
        }
    }
    let _ = child.wait();
    (rtt.percentiles(), misses)
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace").to_path_buf()
}

/// Runs S1 through the launcher; returns the summary's round trip and misses.
fn closed_loop(seconds: u64, rt: bool) -> (Percentiles, u64, String) {
    let root = workspace_root();
    let out = root.join("target").join("bench-runs").join(if rt { "closed-loop-rt" } else { "closed-loop-no-rt" });
    let _ = std::fs::remove_dir_all(&out);
    let mut cmd = Command::new(root.join("target/release/launch"));
    cmd.current_dir(&root)
        .arg("scenarios/s1.toml")
        .args(["--duration-s", &seconds.to_string(), "--deadline-us", "1000", "--no-progress"])
        .arg("--out")
        .arg(&out);
    if !rt {
        cmd.arg("--no-rt");
    }
    let status = cmd.status().expect("run the launcher");
    assert!(status.success(), "the launcher failed");
    let summary: Summary = read_json(&out.join("pair0/summary.json")).expect("summary");
    let rt_p = summary.latency_ns["round_trip"];
    let p = Percentiles { count: rt_p.count, p50: rt_p.p50, p99: rt_p.p99, p999: rt_p.p999, p9999: 0, max: rt_p.max };
    (p, summary.deadline_misses, summary.plant_realtime)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--pong") {
        let kind = <WaitKind as clap::ValueEnum>::from_str(&args[i + 2], false).expect("strategy");
        let strategy = WaitStrategy::new(kind, SPIN_US);
        pong(&args[i + 1], strategy);
        return;
    }
    let seconds = arg("--seconds", 60);
    let floor_seconds = arg("--floor-seconds", 20);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(cargo)
        .current_dir(workspace_root())
        .args(["build", "--release", "-p", "plant", "-p", "controller", "-p", "bench", "--bins"])
        .status()
        .expect("cargo build");
    assert!(built.success(), "building the release binaries failed");

    println!("raw iceoryx2 ping-pong at 1 kHz, {floor_seconds} s per strategy (SensorSample out, TorqueCommand back)");
    let mut floors = Vec::new();
    for strategy in
        [WaitStrategy::BusyPoll, WaitStrategy::Event, WaitStrategy::SpinThenSleep { spin_ns: SPIN_US * 1000 }]
    {
        let (p, misses) = ping(strategy, floor_seconds);
        println!(
            "  {:<32} RTT p50 {:>9}  p99 {:>9}  p99.9 {:>9}  max {:>9}  misses {misses}",
            strategy.to_string(),
            format_ns(p.p50),
            format_ns(p.p99),
            format_ns(p.p999),
            format_ns(p.max)
        );
        floors.push((strategy, p));
    }
    let floor = floors.iter().find(|(s, _)| s.name() == "spin-then-sleep").map(|(_, p)| *p).expect("measured");
    if seconds == 0 {
        return;
    }

    println!(
        "S1 closed loop through the launcher, real time, {seconds} s each, 1 ms deadline, wait spin-then-sleep ({SPIN_US} µs)"
    );
    for rt in [true, false] {
        let (p, misses, settings) = closed_loop(seconds, rt);
        println!(
            "  {:<14} RTT p50 {:>9}  p99 {:>9}  p99.9 {:>9}  max {:>9}  misses {misses} of {}  p50/floor {:.2}  ({settings})",
            if rt { "with RT" } else { "without RT" },
            format_ns(p.p50),
            format_ns(p.p99),
            format_ns(p.p999),
            format_ns(p.max),
            p.count + misses,
            p.p50 as f64 / floor.p50.max(1) as f64
        );
    }
}
