//! The plant/controller pair at 1 kHz against the floor of its transport, in one run.
//!
//! Run: `cargo bench -p bench --bench closed_loop` (builds the release binaries first). Options
//! after `--`: `--floor-seconds N` (raw floor and each wait strategy, default 20), `--seconds N`
//! (each miss-count configuration, default 60), `--foreign-seconds N` (default 20),
//! `--disable-rt-throttling` (root only: adds busy-poll with SCHED_FIFO and the kernel's RT
//! throttling off for that run, restored after), `--only-foreign` with `--foreign-controller PATH`
//! (section 6 alone, against another controller binary).
//!
//! 1. The floor: iceoryx2 alone, two processes busy-polling, no notification (`raw_floor`).
//! 2. The pair (`launch`, S1, real time) with each wait strategy: round trip, the three hops,
//!    each process's CPU time as a share of the loop's wall time, p50 as a ratio of the floor.
//! 3. The controller's compute in the loop against the same step timed in a tight loop here.
//! 4. Lockstep speed: S1's 40 s through the real pair.
//! 5. Deadline misses per `--seconds` × 1000 cycles for each configuration that could reach zero.
//! 6. Foreign timing: `controller run` against a jittery plant of another design
//!    (`foreign_plant`), default strategy against event waits.
//! 7. The live stream's cost: the pair with `--live` off, on with a receiver, and on with no
//!    receiver, `--floor-seconds` each (`--only-live` runs this section alone).
//! 8. The machine baseline: the launcher's probe against Debian's `cyclictest` (installed when
//!    missing and root), same CPUs, priority and length, `--baseline-seconds N` each (default
//!    10); `--only-baseline` runs this section alone (`baseline`).
//! 9. A Python foreign plant (`python_plant`, `foreign_plant.py`): `controller run` in three
//!    placements, default wait against event waits, `--foreign-seconds` each; `--only-python-plant`
//!    runs this section alone, `--seconds N` each (default 20).

mod baseline;
mod foreign_plant;
mod python_plant;
mod raw_floor;
mod rt_throttling;

use bench::histogram::format_ns;
use bench::step_timing::{s1_like_trajectory, time_steps};
use bench::summary::Summary;
use controller::ControllerScenario;
use pair_runtime::process::stats::read_json;
use std::path::{Path, PathBuf};
use std::process::Command;

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn flag(name: &str) -> bool {
    std::env::args().any(|a| a == name)
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace").to_path_buf()
}

/// Percentile `p` of sorted samples.
fn quantile(sorted: &[u64], p: f64) -> u64 {
    sorted.get(((sorted.len().saturating_sub(1)) as f64 * p) as usize).copied().unwrap_or(0)
}

/// Runs S1 through the launcher with `args`, returns its summary.
fn pair_run(label: &str, args: &[&str]) -> Summary {
    let root = workspace_root();
    let out = root.join("target/bench-runs").join(label);
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(root.join("target/release/launch"))
        .current_dir(&root)
        .arg("scenarios/s1.toml")
        .args(args)
        .args(["--no-progress", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .expect("run the launcher");
    assert!(status.success(), "the launcher failed for {label}");
    read_json(&out.join("pair0/summary.json")).expect("summary")
}

fn latency(s: &Summary, name: &str) -> bench::summary::LatencyPercentiles {
    s.latency_ns[name]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--raw-pong") {
        raw_floor::pong(&args[i + 1]);
        return;
    }
    let floor_seconds = arg("--floor-seconds", 20);
    let seconds = arg("--seconds", 60);
    let foreign_seconds = arg("--foreign-seconds", 20);
    let root = workspace_root();
    if flag("--only-baseline") {
        return baseline::section(arg("--baseline-seconds", 10));
    }
    if flag("--only-foreign") {
        return foreign_timing(&root, foreign_seconds);
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "-p", "plant", "-p", "controller", "-p", "bench", "--bins"])
        .status()
        .expect("cargo build");
    assert!(built.success(), "building the release binaries failed");
    if flag("--only-live") {
        return live_cost(floor_seconds);
    }
    if flag("--only-python-plant") {
        return python_plant::run(&root, arg("--seconds", 20));
    }
    let date = Command::new("date")
        .arg("-u")
        .arg("+%Y-%m-%d %H:%M UTC")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned());
    println!(
        "closed-loop benchmark, {}, {} CPUs",
        date.unwrap_or_default(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );

    let floor_p50 = floor(floor_seconds);
    let default_run = wait_strategies(floor_seconds, floor_p50);
    compute_in_the_loop(&root, &default_run);
    lockstep_speed();
    misses_per_configuration(seconds);
    foreign_timing(&root, foreign_seconds);
    live_cost(floor_seconds);
    baseline::section(arg("--baseline-seconds", 10));
    python_plant::run(&root, foreign_seconds);
}

/// Section 1, the floor: raw iceoryx2 ping-pong for `seconds`; returns its RTT p50, ns.
fn floor(seconds: u64) -> u64 {
    let base = format!("space_arm_bench/raw-{}", std::process::id());
    let (mut floor, floor_misses) = raw_floor::ping(&base, seconds * 1000, || {
        Command::new(std::env::current_exe().expect("self")).args(["--raw-pong", &base]).spawn().expect("spawn pong")
    });
    floor.sort_unstable();
    let floor_p50 = quantile(&floor, 0.5);
    println!("\n1. floor: raw iceoryx2 ping-pong, busy-poll, no notification, 80/88-byte payloads, 1 kHz, {seconds} s");
    println!(
        "   RTT p50 {}  p99 {}  p99.9 {}  max {}  misses {floor_misses} of {}",
        format_ns(floor_p50),
        format_ns(quantile(&floor, 0.99)),
        format_ns(quantile(&floor, 0.999)),
        format_ns(quantile(&floor, 1.0)),
        seconds * 1000
    );
    floor_p50
}

/// Section 2, the pair with each wait strategy for `seconds`, against the floor's p50; returns
/// the default strategy's run.
fn wait_strategies(seconds: u64, floor_p50: u64) -> Summary {
    println!("\n2. the pair (S1, real time, SCHED_FIFO where permitted, 500 µs deadline), {seconds} s per strategy");
    println!(
        "   {:<16} {:>9} {:>9} {:>9} {:>7}  {:>9} {:>9} {:>9}  {:>6} {:>6}  {:>6}",
        "wait", "RTT p50", "p99", "p99.9", "misses", "sensor", "compute", "torque", "CPU pl", "CPU ct", "/floor"
    );
    let duration = seconds.to_string();
    let mut default_run = None;
    for wait in ["spin-then-sleep", "busy-poll", "event"] {
        let s = pair_run(&format!("strategy-{wait}"), &["--duration-s", &duration, "--wait", wait]);
        let rtt = latency(&s, "round_trip");
        println!(
            "   {wait:<16} {:>9} {:>9} {:>9} {:>7}  {:>9} {:>9} {:>9}  {:>5.0}% {:>5.0}%  {:>6.2}",
            format_ns(rtt.p50),
            format_ns(rtt.p99),
            format_ns(rtt.p999),
            s.deadline_misses,
            format_ns(latency(&s, "sensor_one_way").p50),
            format_ns(latency(&s, "compute").p50),
            format_ns(latency(&s, "torque_one_way").p50),
            100.0 * s.plant_cpu_fraction,
            100.0 * s.controller_cpu_fraction,
            rtt.p50 as f64 / floor_p50.max(1) as f64
        );
        if wait == "spin-then-sleep" {
            default_run = Some(s);
        }
    }
    let default_run = default_run.expect("measured");
    let ratio = latency(&default_run, "round_trip").p50 as f64 / floor_p50.max(1) as f64;
    let cpu = default_run.plant_cpu_fraction.max(default_run.controller_cpu_fraction);
    println!(
        "   goal 1: default RTT p50 <= 1.5x floor and CPU <= 25 %: {} ({ratio:.2}x, CPU {:.0} %)",
        if ratio <= 1.5 && cpu <= 0.25 { "met" } else { "NOT met" },
        100.0 * cpu
    );
    default_run
}

/// Section 3, the compute of `default_run`'s loop against the same step in a tight loop here.
fn compute_in_the_loop(root: &Path, default_run: &Summary) {
    let text = std::fs::read_to_string(root.join("scenarios/s1.toml")).expect("s1");
    let mut law = ControllerScenario::from_toml_str(&text).expect("S1").build().expect("law");
    let (tight, _) = time_steps(law.as_mut(), &s1_like_trajectory(), 200_000);
    let in_loop = latency(default_run, "compute").p50;
    let ratio = in_loop as f64 / tight.p50.max(1) as f64;
    println!(
        "\n3. compute: in the real-time loop p50 {} against the step in a tight loop p50 {} (this run)",
        format_ns(in_loop),
        format_ns(tight.p50)
    );
    println!("   goal 2: <= 1.5x: {} ({ratio:.2}x)", if ratio <= 1.5 { "met" } else { "NOT met" });
}

/// Section 4, lockstep speed: S1's 40 s through the real pair.
fn lockstep_speed() {
    let started = std::time::Instant::now();
    let s = pair_run("lockstep", &["--lockstep"]);
    let end_to_end = started.elapsed().as_secs_f64();
    let simulated = s.cycles as f64 * s.period_s;
    println!(
        "\n4. lockstep S1 ({simulated} s simulated): loop {:.3} s = {:.0}x real time; launch end to end (start, loop, records, summary) {end_to_end:.3} s = {:.0}x",
        s.loop_wall_s,
        simulated / s.loop_wall_s,
        simulated / end_to_end
    );
    println!(
        "   goal 3: loop >= 100x real time: {}",
        if simulated / s.loop_wall_s >= 100.0 { "met" } else { "NOT met" }
    );
}

/// Section 5, deadline misses per `seconds` × 1000 cycles for each configuration that could
/// reach zero (with `--disable-rt-throttling`, also busy-poll at SCHED_FIFO without throttling).
fn misses_per_configuration(seconds: u64) {
    let cycles = seconds * 1000;
    println!("\n5. deadline misses per {cycles} cycles (1 ms period, 500 µs deadline)");
    let d = seconds.to_string();
    let mut configs: Vec<(&str, Vec<&str>)> = vec![
        ("spin-then-sleep, SCHED_FIFO", vec!["--duration-s", &d]),
        ("spin-then-sleep, no FIFO", vec!["--duration-s", &d, "--no-fifo"]),
        ("busy-poll, no FIFO", vec!["--duration-s", &d, "--wait", "busy-poll", "--no-fifo"]),
    ];
    let throttling = flag("--disable-rt-throttling");
    if throttling {
        configs.push(("busy-poll, SCHED_FIFO, RT throttling off", vec!["--duration-s", &d, "--wait", "busy-poll"]));
    }
    for (i, (label, args)) in configs.iter().enumerate() {
        let _guard = if throttling && i == 3 {
            match rt_throttling::disable() {
                Ok(g) => Some(g),
                Err(e) => {
                    println!("   {label:<42} skipped: {e}");
                    continue;
                }
            }
        } else {
            None
        };
        let s = pair_run(&format!("misses-{i}"), args);
        println!(
            "   {label:<42} misses {:>5} of {}  plant overruns {:>4}  RTT p50 {:>9} p99.9 {:>9}  CPU {:.0} % / {:.0} %",
            s.deadline_misses,
            s.cycles,
            s.plant_overruns,
            format_ns(latency(&s, "round_trip").p50),
            format_ns(latency(&s, "round_trip").p999),
            100.0 * s.plant_cpu_fraction,
            100.0 * s.controller_cpu_fraction
        );
    }
}

/// Section 7: RTT and misses with the live stream off, on (a receiver reading every datagram)
/// and on with no receiver at all, twice each, interleaved so the host's drift hits all three.
fn live_cost(seconds: u64) {
    println!(
        "
7. live stream (--live udp://127.0.0.1:PORT, 100 Hz): S1 real time, {seconds} s per run"
    );
    println!("   {:<28} {:>9} {:>9} {:>9} {:>9} {:>7}", "live", "RTT p50", "p99", "p99.9", "max", "misses");
    let receiver = std::net::UdpSocket::bind("127.0.0.1:0").expect("a UDP socket");
    let port = receiver.local_addr().expect("bound").port();
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        while receiver.recv(&mut buf).is_ok() {}
    });
    // A port nothing listens on: bind one, note it, close it.
    let absent = std::net::UdpSocket::bind("127.0.0.1:0").expect("a UDP socket").local_addr().expect("bound").port();
    let d = seconds.to_string();
    let (with_receiver, without) = (format!("udp://127.0.0.1:{port}"), format!("udp://127.0.0.1:{absent}"));
    for round in 0..2 {
        for (label, live) in
            [("off", None), ("on, receiver reading", Some(&with_receiver)), ("on, no receiver", Some(&without))]
        {
            let mut args = vec!["--duration-s", &d];
            if let Some(url) = live {
                args.extend(["--live", url]);
            }
            let s = pair_run(&format!("live-{round}-{}", label.replace([' ', ','], "_")), &args);
            let rtt = latency(&s, "round_trip");
            println!(
                "   {label:<28} {:>9} {:>9} {:>9} {:>9} {:>7}",
                format_ns(rtt.p50),
                format_ns(rtt.p99),
                format_ns(rtt.p999),
                format_ns(rtt.max),
                s.deadline_misses
            );
        }
    }
}

/// Section 6, foreign timing: `controller run` (or the binary `--foreign-controller PATH` names,
/// e.g. an older build, for a before/after comparison) against the jittery foreign plant.
fn foreign_timing(root: &Path, foreign_seconds: u64) {
    let args: Vec<String> = std::env::args().collect();
    let controller = args
        .iter()
        .position(|a| a == "--foreign-controller")
        .and_then(|i| args.get(i + 1))
        .map_or_else(|| root.join("target/release/controller"), PathBuf::from);
    println!(
        "\n6. foreign timing: {} run against a jittery plant (±200 µs, 500 µs wait), {foreign_seconds} s each",
        controller.display()
    );
    let scenario = root.join("scenarios/s1.toml");
    for wait in ["spin-then-sleep", "event"] {
        let pair = format!("foreign-{}-{wait}", std::process::id());
        let out = root.join("target/bench-runs").join(&pair);
        let _ = std::fs::remove_dir_all(&out);
        let run = foreign_plant::run("space_arm", &pair, foreign_seconds * 1000, || {
            Command::new(&controller)
                .arg("run")
                .arg("--scenario")
                .arg(&scenario)
                .args(["--pair", &pair, "--wait", wait, "--log-capacity", "100000", "--out"])
                .arg(&out)
                .stderr(std::process::Stdio::null())
                .spawn()
                .expect("spawn the controller")
        });
        // Read loosely: an older controller's stats file has other fields.
        let stats: serde_json::Value = read_json(&out.join("controller_stats.json")).expect("controller stats");
        println!(
            "   {wait:<16} misses {:>5} of {}  skipped samples {:>4}  answered {}",
            run.misses, run.cycles, stats["skipped_samples"], stats["answered"]
        );
    }
}
