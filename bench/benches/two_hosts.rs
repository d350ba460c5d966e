//! A plant/controller pair carried across two hosts by the zenoh bridge, against the floor of
//! zenoh itself and against the pair on one host, in one run at 1 kHz.
//!
//! Run: `cargo bench -p bench --bench two_hosts` (builds the release binaries first). Option
//! after `--`: `--seconds N` (each configuration, default 20); `--pair-args "…"` and
//! `--bridge-args "…"`, options for the bridged pair's processes and its bridges (for trying
//! wait strategies; the pair's default is `--wait event`, as `launch --remote-…` starts it);
//! `--insecure-tcp`, both the floor and the bridges over plain TCP instead of the default mutual
//! TLS over QUIC (certificates made by `bridge certs`, as `launch --remote-…` uses them).
//!
//! 1. The floor: raw zenoh ping-pong between two processes (this binary re-executed as the pong
//!    side), on loopback over the same transport as the bridges (mutual TLS over QUIC with the
//!    same certificates, or plain TCP with `--insecure-tcp`), set up as the bridge sets up its
//!    link (`zenoh_floor`).
//! 2. The pair through the two bridges: S1 in real time, the plant and its bridge in one
//!    iceoryx2 domain ("host A"), the controller and its bridge in another ("host B"), the
//!    bridges linked on loopback. Round trip and misses from the plant's records, and the
//!    one-way hops the plant's `timing.csv` holds.
//! 3. The local pair: S1 in real time in one domain, through the launcher.
//!
//! Every configuration gets its own domains, pair name and port, so a run next to another
//! benchmark or an earlier crashed one does not mix with it. The records stay in
//! `target/bench-runs/two_hosts/` (process logs included); the iceoryx2 domains are removed.

// A crate root's modules are looked up beside it, not in a folder of its name.
#[path = "two_hosts/children.rs"]
mod children;
#[path = "two_hosts/zenoh_floor.rs"]
mod zenoh_floor;

use bench::histogram::{LatencyHistogram, format_ns};
use bench::run_folder::Columns;
use bench::summary::{LatencyPercentiles, Summary, latency_histograms};
use children::Children;
use pair_runtime::process::stats::{PlantStats, read_json};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// The goal: the bridged pair's RTT p50 at most this many times the raw zenoh floor's.
const GOAL_RATIO: f64 = 1.3;

/// The value after `name` on the command line, or `default`.
fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The workspace folder (the scenarios and `target/release` are found from it).
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace").to_path_buf()
}

/// The words of the string option `name` on the command line (split at whitespace), or none:
/// extra options for the bridged configuration's processes (`--pair-args "--wait event"`).
fn words(name: &str) -> Vec<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(|v| v.split_whitespace().map(str::to_owned).collect())
        .unwrap_or_default()
}

/// A TCP port free on loopback now: bound to port 0, noted, released.
fn free_port() -> Result<u16, String> {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").map_err(|e| format!("no free port: {e}"))?;
    listener.local_addr().map(|a| a.port()).map_err(|e| e.to_string())
}

/// The iceoryx2 domains this run made, removed (directory and shared-memory files) on drop,
/// after every process that used them has ended.
struct Domains {
    names: Vec<String>,
}

impl Domains {
    /// Domain `two_hosts-<pid>-<suffix>`, noted for removal.
    fn make(&mut self, suffix: &str) -> String {
        let name = format!("two_hosts-{}-{suffix}", std::process::id());
        self.names.push(name.clone());
        name
    }
}

impl Drop for Domains {
    fn drop(&mut self) {
        for name in &self.names {
            let _ = std::fs::remove_dir_all(format!("/tmp/iceoryx2-{name}/"));
            // The trailing '_' keeps `…-a` from matching another domain's files.
            let prefix = format!("iox2_{name}_");
            for entry in std::fs::read_dir("/dev/shm").into_iter().flatten().flatten() {
                if entry.file_name().to_string_lossy().starts_with(&prefix) {
                    let _ = std::fs::remove_file(entry.path());
                }
            }
        }
    }
}

/// The one-way hops of a pair's round trip.
struct Hops {
    sensor: LatencyPercentiles,
    compute: LatencyPercentiles,
    torque: LatencyPercentiles,
}

/// One configuration's result.
struct Row {
    rtt: LatencyPercentiles,
    misses: u64,
    cycles: u64,
    hops: Option<Hops>,
    /// Children that did not end cleanly, and other remarks.
    notes: Vec<String>,
}

/// The link of both the floor and the bridged pair: mutual TLS over QUIC with certificates made
/// by `bridge certs`, or with `--insecure-tcp` plain TCP.
struct LinkSetup {
    /// The certificates' folder; `None` for plain TCP.
    tls: Option<PathBuf>,
}

impl LinkSetup {
    fn protocol(&self) -> &'static str {
        if self.tls.is_some() { "quic" } else { "tcp" }
    }

    fn describe(&self) -> &'static str {
        if self.tls.is_some() { "mutual TLS over QUIC" } else { "plain TCP (--insecure-tcp)" }
    }

    /// The bridge's options for this link.
    fn bridge_args(&self) -> Vec<std::ffi::OsString> {
        match &self.tls {
            Some(dir) => vec!["--tls-dir".into(), dir.clone().into()],
            None => vec!["--insecure-tcp".into()],
        }
    }
}

/// The bridged pair's name (its certificates name it).
fn pair_name() -> String {
    format!("two_hosts-{}", std::process::id())
}

/// Configuration 1: the raw zenoh floor.
fn floor(seconds: u64, link: &LinkSetup) -> Result<Row, String> {
    let endpoint = format!("{}/127.0.0.1:{}", link.protocol(), free_port()?);
    let key_base = format!("space_arm_bench/two_hosts-{}", std::process::id());
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut children = Children::default();
    let tls = link.tls.as_deref().map(|dir| (dir, "plant"));
    let (floor, spawned) = zenoh_floor::ping(&endpoint, &key_base, seconds * 1000, tls, || {
        let mut pong = Command::new(&exe);
        // The pong gives up on its own a minute after the ping should have ended.
        pong.args(["--zenoh-pong", &endpoint, &key_base, &(seconds + 60).to_string()]);
        if let Some(dir) = &link.tls {
            pong.arg(dir);
        }
        children.spawn("zenoh pong", pong)
    });
    spawned?;
    let mut notes = children.finish(Duration::from_secs(5));
    let mut h = LatencyHistogram::new();
    floor.round_trips.iter().for_each(|&v| h.record(v));
    if floor.round_trips.is_empty() {
        notes.push("the floor had no answered cycle".into());
    }
    Ok(Row { rtt: h.percentiles().into(), misses: floor.misses, cycles: seconds * 1000, hops: None, notes })
}

/// Configuration 2: S1 through two bridges, each "host" its own iceoryx2 domain.
fn bridged(root: &Path, runs: &Path, seconds: u64, domains: &mut Domains, link: &LinkSetup) -> Result<Row, String> {
    let bin = root.join("target/release");
    let pair = pair_name();
    let (host_a, host_b) = (domains.make("a"), domains.make("b"));
    let port = free_port()?;
    let dir = runs.join("bridged");
    let (plant_dir, controller_dir) = (dir.join("plant"), dir.join("controller"));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    // Each process's stdout and stderr into `<name>.log` beside the records.
    let command = |program: &str, name: &str, args: &[&str]| -> Result<Command, String> {
        let log = std::fs::File::create(dir.join(format!("{name}.log"))).map_err(|e| e.to_string())?;
        let mut c = Command::new(bin.join(program));
        c.current_dir(root).args(args).stdin(Stdio::null());
        c.stdout(log.try_clone().map_err(|e| e.to_string())?).stderr(log);
        Ok(c)
    };
    // Host A's bridge listens, host B's connects: the link of the manual run.
    let endpoint = format!("{}/127.0.0.1:{port}", link.protocol());
    let duration = seconds.to_string();
    let mut children = Children::default();
    let bridge_a = ["--side", "plant", "--pair", &pair, "--domain", &host_a, "--listen", &endpoint];
    // As `launch --remote-…` starts them: the plant and the controller sleep on the event.
    let pair_args = match words("--pair-args") {
        given if given.is_empty() => vec!["--wait".to_owned(), "event".to_owned()],
        given => given,
    };
    let bridge_args = words("--bridge-args");
    let mut bridge = command("bridge", "bridge-plant", &bridge_a)?;
    bridge.args(link.bridge_args()).args(&bridge_args);
    children.spawn("bridge (plant side)", bridge)?;
    let bridge_b = ["--side", "controller", "--pair", &pair, "--domain", &host_b, "--connect", &endpoint];
    let mut bridge = command("bridge", "bridge-controller", &bridge_b)?;
    bridge.args(link.bridge_args()).args(&bridge_args);
    children.spawn("bridge (controller side)", bridge)?;
    let scenario = "scenarios/s1.toml";
    let mut controller =
        command("controller", "controller", &["run", "--scenario", scenario, "--pair", &pair, "--domain", &host_b])?;
    controller.arg("--out").arg(&controller_dir).args(&pair_args);
    children.spawn("controller", controller)?;
    let mut plant = command(
        "plant",
        "plant",
        &["--scenario", scenario, "--pair", &pair, "--domain", &host_a, "--duration-s", &duration],
    )?;
    plant.arg("--out").arg(&plant_dir).args(&pair_args);
    children.spawn("plant", plant)?;

    // Start-up (the bridges find each other, the pair connects) plus the run, with room to spare.
    let status = children.wait("plant", Duration::from_secs(seconds + 90));
    // The controller and both bridges leave on their own once the last sample is answered.
    let notes = children.finish(Duration::from_secs(15));
    match status {
        Some(s) if s.success() => {}
        other => {
            return Err(format!(
                "the plant {} (logs in {}; {})",
                other.map_or("did not end in time".to_owned(), |s| format!("ended with {s}")),
                dir.display(),
                notes.join("; ")
            ));
        }
    }
    let stats: PlantStats = read_json(&plant_dir.join("plant_stats.json")).map_err(|e| e.to_string())?;
    let timing = Columns::read(&plant_dir.join("timing.csv")).map_err(|e| e.to_string())?;
    let hist = latency_histograms(&timing).map_err(|e| e.to_string())?;
    let p = |name: &str| -> LatencyPercentiles { hist[name].percentiles().into() };
    Ok(Row {
        rtt: p("round_trip"),
        misses: stats.deadline_misses,
        cycles: stats.cycles,
        hops: Some(Hops { sensor: p("sensor_one_way"), compute: p("compute"), torque: p("torque_one_way") }),
        notes,
    })
}

/// Configuration 3: S1 as one local pair in one domain, through the launcher.
fn local(root: &Path, runs: &Path, seconds: u64, domains: &mut Domains) -> Result<Row, String> {
    let out = runs.join("local");
    let domain = domains.make("local");
    let mut launch = Command::new(root.join("target/release/launch"));
    launch.current_dir(root).arg("scenarios/s1.toml");
    launch.args(["--duration-s", &seconds.to_string(), "--no-progress", "--no-mcap", "--domain", &domain, "--out"]);
    launch.arg(&out).stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::null());
    let mut children = Children::default();
    children.spawn("launch", launch)?;
    let notes = children.finish(Duration::from_secs(seconds + 90));
    if !notes.is_empty() {
        return Err(notes.join("; "));
    }
    let s: Summary = read_json(&out.join("pair0/summary.json")).map_err(|e| e.to_string())?;
    let p = |name: &str| s.latency_ns[name];
    Ok(Row {
        rtt: p("round_trip"),
        misses: s.deadline_misses,
        cycles: s.cycles,
        hops: Some(Hops { sensor: p("sensor_one_way"), compute: p("compute"), torque: p("torque_one_way") }),
        notes: Vec::new(),
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--zenoh-pong") {
        let give_up = args.get(i + 3).and_then(|s| s.parse().ok()).unwrap_or(600);
        let tls = args.get(i + 4).map(|dir| (Path::new(dir), "controller"));
        zenoh_floor::pong(&args[i + 1], &args[i + 2], Duration::from_secs(give_up), tls);
        return;
    }
    let seconds = arg("--seconds", 20).max(1);
    let root = workspace_root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "-p", "plant", "-p", "controller", "-p", "bench", "-p", "pair-bridge", "--bins"])
        .status()
        .expect("cargo build");
    assert!(built.success(), "building the release binaries failed");
    let runs = root.join("target/bench-runs/two_hosts");
    let _ = std::fs::remove_dir_all(&runs);
    std::fs::create_dir_all(&runs).expect("the runs folder");
    let mut domains = Domains { names: Vec::new() };
    let link = if args.iter().any(|a| a == "--insecure-tcp") {
        LinkSetup { tls: None }
    } else {
        let dir = runs.join("tls");
        let made = Command::new(root.join("target/release/bridge"))
            .args(["certs", "--pair", &pair_name(), "--out"])
            .arg(&dir)
            .status()
            .expect("run bridge certs");
        assert!(made.success(), "bridge certs failed");
        LinkSetup { tls: Some(dir) }
    };
    println!(
        "two-hosts benchmark: S1 at 1 kHz, 500 µs deadline, {seconds} s per configuration, {} CPUs, link {} (floor and bridges alike)",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        link.describe()
    );

    let configurations: [(&str, Result<Row, String>); 3] = [
        ("raw zenoh ping-pong (floor)", floor(seconds, &link)),
        ("pair through two bridges", bridged(&root, &runs, seconds, &mut domains, &link)),
        ("local pair (one domain)", local(&root, &runs, seconds, &mut domains)),
    ];

    let floor_p50 = match &configurations[0].1 {
        Ok(row) if row.rtt.count > 0 => Some(row.rtt.p50),
        _ => None,
    };
    let ratio = |p50: u64| floor_p50.map(|f| p50 as f64 / f.max(1) as f64);
    println!(
        "\n{:<30} {:>9} {:>9} {:>9} {:>9} {:>15} {:>10}",
        "configuration", "RTT p50", "p99", "p99.9", "max", "misses", "p50/floor"
    );
    for (label, result) in &configurations {
        match result {
            Ok(row) => println!(
                "{label:<30} {:>9} {:>9} {:>9} {:>9} {:>15} {:>10}",
                format_ns(row.rtt.p50),
                format_ns(row.rtt.p99),
                format_ns(row.rtt.p999),
                format_ns(row.rtt.max),
                format!("{} of {}", row.misses, row.cycles),
                ratio(row.rtt.p50).map_or("–".to_owned(), |r| format!("{r:.2}"))
            ),
            Err(e) => println!("{label:<30} failed: {e}"),
        }
    }
    println!("\none-way hops from the plant's timing.csv (p50 / p99)");
    println!("{:<30} {:>21} {:>21} {:>21}", "configuration", "sensor one way", "compute", "torque one way");
    for (label, result) in &configurations {
        if let Ok(Row { hops: Some(h), .. }) = result {
            let both = |p: &LatencyPercentiles| format!("{} / {}", format_ns(p.p50), format_ns(p.p99));
            println!("{label:<30} {:>21} {:>21} {:>21}", both(&h.sensor), both(&h.compute), both(&h.torque));
        }
    }
    for (label, result) in &configurations {
        if let Ok(row) = result {
            row.notes.iter().for_each(|n| println!("note ({label}): {n}"));
        }
    }
    match (&configurations[1].1, floor_p50) {
        (Ok(row), Some(_)) => {
            let r = ratio(row.rtt.p50).unwrap_or(f64::INFINITY);
            println!(
                "\ngoal: bridge RTT p50 <= {GOAL_RATIO}x the raw zenoh floor: {} ({r:.2}x)",
                if r <= GOAL_RATIO { "met" } else { "NOT met" }
            );
        }
        _ => println!("\ngoal: bridge RTT p50 <= {GOAL_RATIO}x the raw zenoh floor: NOT measured (a run failed)"),
    }
    println!("records and process logs: {}", runs.display());
}
