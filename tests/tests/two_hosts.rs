//! One pair across two "hosts": each side in its own iceoryx2 domain, joined by two `bridge`
//! processes over zenoh on 127.0.0.1, as a user would run them on two machines, over mutual TLS on QUIC
//! with certificates from `bridge certs` (plain TCP only where a test needs a stranger on the
//! link). The records must equal a local pair's byte for byte, a dead bridge must end the plant
//! like a dead controller, a connector without the pair's certificate must be refused, and what
//! a stranger on an insecure link puts that is not a sample of this contract must be counted and
//! dropped.
//!
//! These tests share the machine's two cores, so they run one at a time; none asserts on timing
//! except the bounds on how fast a dead bridge ends the plant.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tests::{binary, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn s1() -> PathBuf {
    workspace_root().join("scenarios/s1.toml")
}

/// A TCP port nobody listens on now (the kernel's pick for 127.0.0.1:0).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A pair name no earlier run of these tests used.
fn pair_name(what: &str) -> String {
    format!("{what}-{}", std::process::id())
}

/// Certificates for `pair` made by `bridge certs` into a fresh folder named after `what`.
fn certs(what: &str, pair: &str) -> PathBuf {
    let dir = scratch_dir(what).join("tls");
    let out = Command::new(binary("pair-bridge", "bridge"))
        .args(["certs", "--pair", pair, "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "bridge certs: {}", String::from_utf8_lossy(&out.stderr));
    dir
}

/// How a test's bridges are linked.
#[derive(Clone)]
enum Link {
    /// Mutual TLS over QUIC with the certificates in this folder (`bridge certs`).
    Tls(PathBuf),
    /// `--insecure-tcp`.
    InsecureTcp,
}

impl Link {
    /// A loopback endpoint of this link's protocol on a free port.
    fn endpoint(&self) -> String {
        let protocol = if matches!(self, Self::Tls(_)) { "quic" } else { "tcp" };
        format!("{protocol}/127.0.0.1:{}", free_port())
    }

    /// The bridge's (or launcher's) options for this link.
    fn args(&self) -> Vec<std::ffi::OsString> {
        match self {
            Self::Tls(dir) => vec!["--tls-dir".into(), dir.clone().into()],
            Self::InsecureTcp => vec!["--insecure-tcp".into()],
        }
    }
}

/// One spawned process: its stderr is collected line by line while it runs.
struct Proc {
    name: String,
    child: Child,
    lines: Arc<Mutex<Vec<String>>>,
    reader: Option<JoinHandle<()>>,
    status: Option<ExitStatus>,
}

impl Proc {
    fn stderr(&self) -> String {
        self.lines.lock().unwrap().join("\n")
    }
}

/// The processes of one test; those still running when it is dropped (a failed assertion) are
/// killed, so that no test leaves processes behind.
#[derive(Default)]
struct Procs(Vec<Proc>);

impl Procs {
    fn spawn(&mut self, name: &str, cmd: &mut Command) {
        self.spawn_with_stdout(name, cmd, Stdio::null());
    }

    fn spawn_with_stdout(&mut self, name: &str, cmd: &mut Command, stdout: impl Into<Stdio>) {
        let mut child = cmd
            .env_remove("SPACE_ARM_DOMAIN")
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("start {name}: {e}"));
        let lines = Arc::new(Mutex::new(Vec::new()));
        let stderr = child.stderr.take().expect("piped");
        let sink = lines.clone();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                sink.lock().unwrap().push(line);
            }
        });
        self.0.push(Proc { name: name.to_owned(), child, lines, reader: Some(reader), status: None });
    }

    fn get(&mut self, name: &str) -> &mut Proc {
        self.0.iter_mut().find(|p| p.name == name).unwrap_or_else(|| panic!("no process {name}"))
    }

    /// Everything every process wrote to stderr so far, for failure messages.
    fn all_stderr(&self) -> String {
        self.0.iter().map(|p| format!("--- {} ---\n{}\n", p.name, p.stderr())).collect()
    }

    /// Whether `name` has exited (collecting its status).
    fn exited(&mut self, name: &str) -> bool {
        let p = self.get(name);
        if p.status.is_none() {
            p.status = p.child.try_wait().unwrap();
        }
        p.status.is_some()
    }

    /// Waits up to `timeout` for `name` to exit; returns its status and its whole stderr.
    fn wait(&mut self, name: &str, timeout: Duration) -> (ExitStatus, String) {
        let started = Instant::now();
        while !self.exited(name) {
            if started.elapsed() > timeout {
                panic!("{name} did not exit within {timeout:?}\n{}", self.all_stderr());
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        let p = self.get(name);
        if let Some(reader) = p.reader.take() {
            reader.join().unwrap();
        }
        (p.status.unwrap(), p.stderr())
    }

    /// Waits for `name` and asserts it exited with `code`; returns its stderr.
    fn expect_exit(&mut self, name: &str, code: i32, timeout: Duration) -> String {
        let (status, stderr) = self.wait(name, timeout);
        assert_eq!(status.code(), Some(code), "{name} exited {status}\n{}", self.all_stderr());
        stderr
    }

    /// Waits up to 60 s until `bridge` says the other side's bridge is there.
    fn wait_until_met(&self, bridge: &str) {
        let started = Instant::now();
        while !self.0.iter().any(|p| p.name == bridge && p.stderr().contains("is there")) {
            assert!(started.elapsed() < Duration::from_secs(60), "the bridges never met\n{}", self.all_stderr());
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// SIGKILL to `name`, waiting for it to be gone.
    fn kill(&mut self, name: &str) {
        let p = self.get(name);
        p.child.kill().unwrap();
        p.status = Some(p.child.wait().unwrap());
    }
}

impl Drop for Procs {
    fn drop(&mut self) {
        for p in &mut self.0 {
            if p.status.is_none() && p.child.try_wait().ok().flatten().is_none() {
                let _ = p.child.kill();
                let _ = p.child.wait();
            }
        }
    }
}

/// The commands of one pair: plant, controller and bridges, with the options every test uses.
struct Pair {
    pair: String,
    lockstep: bool,
    seconds: &'static str,
    link: Link,
}

impl Pair {
    fn plant(&self, domain: &str, dir: &Path) -> Command {
        let mut cmd = Command::new(binary("plant", "plant"));
        cmd.arg("--scenario").arg(s1()).args(["--pair", &self.pair, "--domain", domain, "--no-rt"]);
        cmd.args(["--duration-s", self.seconds]).arg("--out").arg(dir);
        if self.lockstep {
            cmd.arg("--lockstep");
        }
        cmd
    }

    fn controller(&self, domain: &str, dir: &Path) -> Command {
        let mut cmd = Command::new(binary("controller", "controller"));
        cmd.arg("run").arg("--scenario").arg(s1()).args(["--pair", &self.pair, "--domain", domain, "--no-rt"]);
        cmd.arg("--out").arg(dir);
        cmd
    }

    /// `side` is "plant" (listens on `endpoint`) or "controller" (connects to it).
    fn bridge(&self, side: &str, domain: &str, endpoint: &str) -> Command {
        let mut cmd = Command::new(binary("pair-bridge", "bridge"));
        cmd.args(["--side", side, "--pair", &self.pair, "--domain", domain]);
        cmd.args([if side == "plant" { "--listen" } else { "--connect" }, endpoint]);
        cmd.args(self.link.args());
        cmd
    }

    /// Starts both bridges, the controller on host B and the plant on host A.
    fn start_across(&self, procs: &mut Procs, endpoint: &str, host_a: (&str, &Path), host_b: (&str, &Path)) {
        procs.spawn("plant-side bridge", &mut self.bridge("plant", host_a.0, endpoint));
        procs.spawn("controller-side bridge", &mut self.bridge("controller", host_b.0, endpoint));
        procs.spawn("controller", &mut self.controller(host_b.0, host_b.1));
        procs.spawn("plant", &mut self.plant(host_a.0, host_a.1));
    }

    /// A local run of the same pair in one domain, into `dir`: both exit 0.
    fn run_locally(&self, domain: &str, dir: &Path) {
        let mut procs = Procs::default();
        let local = Pair { pair: format!("{}-local", self.pair), link: self.link.clone(), ..*self };
        procs.spawn("controller", &mut local.controller(domain, dir));
        procs.spawn("plant", &mut local.plant(domain, dir));
        procs.expect_exit("plant", 0, Duration::from_secs(300));
        procs.expect_exit("controller", 0, Duration::from_secs(30));
    }
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Asserts that `file` is the same in both folders, byte for byte.
fn assert_same_file(file: &str, local: &Path, remote: &Path) {
    let (a, b) = (read(&local.join(file)), read(&remote.join(file)));
    assert!(a.len() > 1000, "{file} is nearly empty: {} bytes", a.len());
    if a != b {
        let first = a.iter().zip(&b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()));
        let line = a[..first].iter().filter(|c| **c == b'\n').count() + 1;
        panic!(
            "{file} across the bridges differs from the local run's: {} vs {} bytes, first difference on line {line}",
            b.len(),
            a.len()
        );
    }
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&String::from_utf8(read(path)).unwrap()).unwrap()
}

const LONG: Duration = Duration::from_secs(300);

#[test]
fn s1_in_lockstep_across_two_hosts_is_byte_identical_to_the_local_pair() {
    let _guard = serial();
    let (host_a, host_b, local) = (
        scratch_dir("two_hosts_lockstep_a"),
        scratch_dir("two_hosts_lockstep_b"),
        scratch_dir("two_hosts_lockstep_local"),
    );
    let name = pair_name("th-lockstep");
    let pair =
        Pair { link: Link::Tls(certs("two_hosts_lockstep_tls", &name)), pair: name, lockstep: true, seconds: "10" };
    pair.run_locally("th-lockstep-local", &local);

    let endpoint = pair.link.endpoint();
    let mut procs = Procs::default();
    pair.start_across(&mut procs, &endpoint, ("th-lockstep-a", &host_a), ("th-lockstep-b", &host_b));
    procs.expect_exit("plant", 0, LONG);
    procs.expect_exit("controller", 0, Duration::from_secs(30));
    let plant_bridge = procs.expect_exit("plant-side bridge", 0, Duration::from_secs(30));
    let controller_bridge = procs.expect_exit("controller-side bridge", 0, Duration::from_secs(30));
    for (who, stderr) in [("plant side", &plant_bridge), ("controller side", &controller_bridge)] {
        assert!(stderr.contains("refused 0 (size 0, type 0, version 0, stranger 0, order 0)"), "{who}:\n{stderr}");
    }

    assert_same_file("telemetry.csv", &local, &host_a);
    assert_same_file("controller.csv", &local, &host_b);
    assert_eq!(read(&host_a.join("telemetry.csv")).iter().filter(|c| **c == b'\n').count(), 10_001);
}

#[test]
fn a_real_time_run_across_the_bridges_reports_its_misses() {
    let _guard = serial();
    let (host_a, host_b) = (scratch_dir("two_hosts_realtime_a"), scratch_dir("two_hosts_realtime_b"));
    let name = pair_name("th-realtime");
    let pair =
        Pair { link: Link::Tls(certs("two_hosts_realtime_tls", &name)), pair: name, lockstep: false, seconds: "5" };
    let endpoint = pair.link.endpoint();
    let mut procs = Procs::default();
    pair.start_across(&mut procs, &endpoint, ("th-realtime-a", &host_a), ("th-realtime-b", &host_b));
    procs.expect_exit("plant", 0, Duration::from_secs(120));
    procs.expect_exit("controller", 0, Duration::from_secs(30));
    procs.expect_exit("plant-side bridge", 0, Duration::from_secs(30));
    procs.expect_exit("controller-side bridge", 0, Duration::from_secs(30));

    let stats = json(&host_a.join("plant_stats.json"));
    assert_eq!(stats["cycles"], 5000, "{stats:#}");
    assert_eq!(stats["ending"], "Completed", "{stats:#}");
    eprintln!(
        "real time across the bridges (this build's profile): {} deadline misses of 5000 cycles, {} late answers, {} plant overruns",
        stats["deadline_misses"], stats["late_answers"], stats["plant_overruns"]
    );
    assert!(stats["deadline_misses"].as_u64().is_some(), "{stats:#}");
}

/// A real-time 20 s pair across the bridges; `victim` is SIGKILLed at about 2 s. Asserts the
/// plant ends with exit 3 saying its controller is gone, within 5 s of the kill (the time is
/// printed); returns the processes, the others still to be collected.
fn kill_a_bridge(what: &str, victim: &str) -> Procs {
    let (host_a, host_b) = (scratch_dir(&format!("{what}_a")), scratch_dir(&format!("{what}_b")));
    let name = pair_name(what);
    let link = Link::Tls(certs(&format!("{what}_tls"), &name));
    let pair = Pair { link, pair: name, lockstep: false, seconds: "20" };
    let endpoint = pair.link.endpoint();
    let mut procs = Procs::default();
    pair.start_across(&mut procs, &endpoint, (&format!("{what}-a"), &host_a), (&format!("{what}-b"), &host_b));
    // The plant's loop starts once the controller is reachable through both bridges.
    let started = Instant::now();
    while !procs.get("plant-side bridge").stderr().contains("is there") {
        assert!(started.elapsed() < Duration::from_secs(60), "the bridges never met\n{}", procs.all_stderr());
        assert!(!procs.exited("plant"), "the plant ended early\n{}", procs.all_stderr());
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_secs(2));
    assert!(!procs.exited("plant"), "the plant ended before the kill\n{}", procs.all_stderr());
    procs.kill(victim);
    let killed = Instant::now();
    let (status, stderr) = procs.wait("plant", Duration::from_secs(30));
    let took = killed.elapsed();
    eprintln!("{what}: the plant exited {took:?} after the {victim} was killed ({status})");
    assert_eq!(status.code(), Some(3), "plant exited {status}\n{}", procs.all_stderr());
    let Some(gone) = stderr.lines().find(|l| l.contains("controller is gone")) else {
        panic!("the plant did not say its controller is gone:\n{}", procs.all_stderr());
    };
    eprintln!("{what}: {gone}");
    assert!(took < Duration::from_secs(5), "the plant took {took:?} to end after the kill\n{}", procs.all_stderr());
    let stats = json(&host_a.join("plant_stats.json"));
    assert_eq!(stats["ending"], "ControllerGone", "{stats:#}");
    procs
}

#[test]
fn killing_the_plant_side_bridge_ends_the_plant_with_controller_gone() {
    let _guard = serial();
    let mut procs = kill_a_bridge("th-kill-pside", "plant-side bridge");
    // The other host follows: its bridge sees the plant side's token go, then the controller
    // sees its plant gone.
    let bridge = procs.expect_exit("controller-side bridge", 3, Duration::from_secs(30));
    assert!(bridge.contains("is gone"), "{bridge}");
    procs.expect_exit("controller", 3, Duration::from_secs(30));
}

#[test]
fn killing_the_controller_side_bridge_ends_the_plant_with_controller_gone() {
    let _guard = serial();
    let mut procs = kill_a_bridge("th-kill-cside", "controller-side bridge");
    let bridge = procs.expect_exit("plant-side bridge", 3, Duration::from_secs(30));
    let line = bridge.lines().find(|l| l.contains("the Controller side is gone"));
    assert!(line.is_some(), "the plant-side bridge did not say the other side is gone:\n{bridge}");
    procs.expect_exit("controller", 3, Duration::from_secs(30));
}

/// The 80 bytes of a sensor sample as they sit in shared memory (little-endian x86_64 and
/// aarch64: the contract's layout, fields in order, no padding).
fn sensor_bytes(contract_version: u32, flags: u32, cycle: u64) -> Vec<u8> {
    let mut out = Vec::with_capacity(80);
    out.extend(contract_version.to_ne_bytes());
    out.extend(flags.to_ne_bytes());
    out.extend(cycle.to_ne_bytes());
    out.extend((cycle as f64 * 1e-3).to_ne_bytes());
    out.extend(0u64.to_ne_bytes());
    for _ in 0..6 {
        out.extend(0.5f64.to_ne_bytes());
    }
    assert_eq!(out.len(), size_of::<ipc_types::SensorSample>());
    out
}

/// The 88 bytes of a torque command of `tau` N m on every joint, answering `cycle`.
fn torque_bytes(cycle: u64, tau: f64) -> Vec<u8> {
    let mut out = Vec::with_capacity(88);
    out.extend(ipc_types::CONTRACT_VERSION.to_ne_bytes());
    out.extend(0u32.to_ne_bytes());
    out.extend(cycle.to_ne_bytes());
    for _ in 0..3 {
        out.extend(0u64.to_ne_bytes());
    }
    for _ in 0..6 {
        out.extend(tau.to_ne_bytes());
    }
    assert_eq!(out.len(), size_of::<ipc_types::TorqueCommand>());
    out
}

/// The zenoh session id in a bridge's "… is there and bound to this one (zenoh id ZID)" line.
fn own_zid(stderr: &str) -> String {
    let line = stderr.lines().find(|l| l.contains("bound to this one")).unwrap_or_else(|| panic!("{stderr}"));
    line.rsplit("(zenoh id ").next().and_then(|t| t.split(')').next()).expect("a zenoh id").to_owned()
}

#[test]
fn over_insecure_tcp_forged_samples_and_torques_change_nothing_and_are_counted() {
    use zenoh::Wait;
    let _guard = serial();
    let (host_a, host_b, local) =
        (scratch_dir("two_hosts_forged_a"), scratch_dir("two_hosts_forged_b"), scratch_dir("two_hosts_forged_local"));
    // Plain TCP: with mutual TLS the stranger could not connect at all (tested below).
    let pair = Pair { pair: pair_name("th-forged"), lockstep: true, seconds: "30", link: Link::InsecureTcp };
    pair.run_locally("th-forged-local", &local);

    let endpoint = pair.link.endpoint();
    let mut procs = Procs::default();
    pair.start_across(&mut procs, &endpoint, ("th-forged-a", &host_a), ("th-forged-b", &host_b));
    procs.wait_until_met("controller-side bridge");
    std::thread::sleep(Duration::from_secs(2));
    let plant_zid = own_zid(&procs.get("plant-side bridge").stderr());
    let controller_zid = own_zid(&procs.get("controller-side bridge").stderr());

    // A stranger on the link: a zenoh session of its own, connected to the plant-side bridge's
    // listening endpoint. As a client: a zenoh peer does not forward one peer's puts to another,
    // so a stranger in peer mode would reach only the plant-side bridge (which subscribes to
    // torque, not sensor); a client's puts are routed on by the peer it is connected to. It
    // knows the bridges' session ids, as anyone reading `**` on an insecure link does.
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", "\"client\"").unwrap();
    config.insert_json5("connect/endpoints", &format!("[{endpoint:?}]")).unwrap();
    config.insert_json5("listen/endpoints", "[]").unwrap();
    config.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let session = zenoh::open(config).wait().unwrap();
    let base = format!("{}/{}", ipc_types::service::DEFAULT_PREFIX, pair.pair);
    let sensor = ipc_types::SENSOR_SAMPLE_TYPE_NAME.as_bytes();
    let torque = ipc_types::TORQUE_COMMAND_TYPE_NAME.as_bytes();
    let last = ipc_types::SENSOR_FLAG_LAST_SAMPLE;
    let good = sensor_bytes(ipc_types::CONTRACT_VERSION, 0, 5);
    let forged: [(&str, String, Vec<u8>, &[u8]); 9] = [
        // To the controller's side.
        (
            "a last sample on the pair's key",
            format!("{base}/sensor"),
            sensor_bytes(ipc_types::CONTRACT_VERSION, last, 5),
            sensor,
        ),
        (
            "a last sample of another session",
            format!("{base}/sensor/1234abcd"),
            sensor_bytes(ipc_types::CONTRACT_VERSION, last, 5),
            sensor,
        ),
        ("79 bytes", format!("{base}/sensor/{plant_zid}"), good[..79].to_vec(), sensor),
        ("contract version 2", format!("{base}/sensor/{plant_zid}"), sensor_bytes(2, 0, 5), sensor),
        ("a torque's type name", format!("{base}/sensor/{plant_zid}"), good.clone(), torque),
        (
            "a replayed last sample",
            format!("{base}/sensor/{plant_zid}"),
            sensor_bytes(ipc_types::CONTRACT_VERSION, last, 0),
            sensor,
        ),
        // To the plant's side.
        ("77 N m on the pair's key", format!("{base}/torque"), torque_bytes(5, 77.0), torque),
        ("77 N m of another session", format!("{base}/torque/1234abcd"), torque_bytes(5, 77.0), torque),
        (
            "77 N m for a cycle never sent",
            format!("{base}/torque/{controller_zid}"),
            torque_bytes(1 << 40, 77.0),
            torque,
        ),
    ];
    for (what, key, payload, attachment) in forged {
        session
            .put(key.as_str(), payload)
            .attachment(zenoh::bytes::ZBytes::from(attachment.to_vec()))
            .wait()
            .unwrap_or_else(|e| panic!("put {what}: {e}"));
    }
    assert!(!procs.exited("plant"), "the run was over before the forged payloads went out; make it longer");

    procs.expect_exit("plant", 0, LONG);
    procs.expect_exit("controller", 0, Duration::from_secs(30));
    let plant_bridge = procs.expect_exit("plant-side bridge", 0, Duration::from_secs(30));
    let controller_bridge = procs.expect_exit("controller-side bridge", 0, Duration::from_secs(30));
    session.close().wait().unwrap();
    let last_line = |stderr: &str| stderr.lines().last().unwrap_or_default().to_owned();
    assert!(
        last_line(&controller_bridge).contains("refused 6 (size 1, type 1, version 1, stranger 2, order 1)"),
        "{controller_bridge}"
    );
    assert!(
        last_line(&plant_bridge).contains("refused 3 (size 0, type 0, version 0, stranger 2, order 1)"),
        "{plant_bridge}"
    );
    for bridge in [&plant_bridge, &controller_bridge] {
        assert!(bridge.contains("warning: --insecure-tcp"), "an insecure link is warned of:\n{bridge}");
        assert!(bridge.contains("warning: refused a payload not from the bridge this one is bound to"), "{bridge}");
        assert!(bridge.contains("warning: refused a sample out of the pair's cycle order"), "{bridge}");
    }

    let stats = json(&host_b.join("controller_stats.json"));
    assert_eq!(stats["version_mismatches"], 0, "{stats:#}");
    assert_same_file("controller.csv", &local, &host_b);
    assert_same_file("telemetry.csv", &local, &host_a);
}

#[test]
fn a_second_controller_host_for_a_live_pair_is_refused_naming_the_live_one() {
    let _guard = serial();
    let (host_a, host_b, host_c, local) = (
        scratch_dir("two_hosts_second_a"),
        scratch_dir("two_hosts_second_b"),
        scratch_dir("two_hosts_second_c"),
        scratch_dir("two_hosts_second_local"),
    );
    let name = pair_name("th-second");
    let tls = certs("two_hosts_second_tls", &name);
    let pair = Pair { link: Link::Tls(tls.clone()), pair: name.clone(), lockstep: true, seconds: "20" };
    pair.run_locally("th-second-local", &local);
    let endpoint = pair.link.endpoint();
    let mut procs = Procs::default();
    pair.start_across(&mut procs, &endpoint, ("th-second-a", &host_a), ("th-second-b", &host_b));
    procs.wait_until_met("controller-side bridge");
    let live = own_zid(&procs.get("controller-side bridge").stderr());

    // A third "host" with the pair's own controller certificate: `launch --remote-plant`.
    binary("pair-bridge", "bridge");
    let out = host_c.join("run");
    let second = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .args(["--scenario", s1().to_str().unwrap(), "--lockstep", "--no-rt", "--no-progress", "--no-baseline"])
        .args(["--pair", &name, "--domain", "th-second-c", "--remote-plant", &endpoint, "--tls-dir"])
        .arg(&tls)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "the second controller host:\n{stderr}");
    assert!(
        stderr.contains("is taken") && stderr.contains(&live),
        "the refusal names the live bridge {live}:\n{stderr}"
    );
    eprintln!("{}", stderr.lines().find(|l| l.contains("is taken")).unwrap_or_default());
    assert!(!procs.exited("plant"), "the run was over before the second host tried; make it longer");

    procs.expect_exit("plant", 0, LONG);
    procs.expect_exit("controller", 0, Duration::from_secs(30));
    let plant_bridge = procs.expect_exit("plant-side bridge", 0, Duration::from_secs(30));
    procs.expect_exit("controller-side bridge", 0, Duration::from_secs(30));
    assert!(plant_bridge.contains("warning: another Controller-side bridge"), "{plant_bridge}");
    assert!(plant_bridge.lines().last().unwrap_or_default().contains("1 other bridges ignored"), "{plant_bridge}");
    assert_same_file("telemetry.csv", &local, &host_a);
    assert_same_file("controller.csv", &local, &host_b);
}

#[test]
fn two_hosts_given_different_pair_names_are_told_so_not_left_to_a_timeout() {
    let _guard = serial();
    let (ours, theirs) = (pair_name("th-names-a"), pair_name("th-names-b"));
    // Over mutual TLS the certificate names its pair: a bridge given another --pair is refused
    // before it opens the link, naming both names.
    let tls = certs("two_hosts_names_tls", &ours);
    let wrong = Pair { link: Link::Tls(tls), pair: theirs.clone(), lockstep: true, seconds: "5" };
    let started = Instant::now();
    let out = wrong.bridge("controller", "th-names-tls", &wrong.link.endpoint()).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("\"{ours}.controller\"")) && stderr.contains(&format!("\"{theirs}.controller\"")),
        "the refusal names the certificate's pair and this one:\n{stderr}"
    );
    eprintln!("mutual TLS, after {:?}: {}", started.elapsed(), stderr.lines().last().unwrap_or_default());

    // Over insecure TCP both bridges meet on the link but for different pairs: at the connect
    // timeout each names the other's pair instead of "did not appear".
    let endpoint = Link::InsecureTcp.endpoint();
    let side = |pair: &str| Pair { link: Link::InsecureTcp, pair: pair.to_owned(), lockstep: true, seconds: "5" };
    let mut procs = Procs::default();
    let timeout = ["--connect-timeout-s", "3"];
    procs.spawn("plant-side bridge", side(&ours).bridge("plant", "th-names-a", &endpoint).args(timeout));
    procs.spawn("controller-side bridge", side(&theirs).bridge("controller", "th-names-b", &endpoint).args(timeout));
    for (bridge, other) in [("plant-side bridge", &theirs), ("controller-side bridge", &ours)] {
        let stderr = procs.expect_exit(bridge, 2, Duration::from_secs(30));
        assert!(
            stderr.contains("different --pair names") && stderr.contains(&format!("\"{other}\"")),
            "{bridge} names the other host's pair {other}:\n{stderr}"
        );
        eprintln!("insecure TCP, {bridge}: {}", stderr.lines().last().unwrap_or_default());
    }
}

#[test]
fn launch_runs_a_two_host_pair_with_remote_controller_and_remote_plant() {
    let _guard = serial();
    let (out_a, out_b, local) =
        (scratch_dir("two_hosts_launch_a"), scratch_dir("two_hosts_launch_b"), scratch_dir("two_hosts_launch_local"));
    let name = pair_name("th-launch");
    let reference =
        Pair { link: Link::Tls(certs("two_hosts_launch_tls", &name)), pair: name, lockstep: true, seconds: "5" };
    reference.run_locally("th-launch-local", &local);
    // Built for this test run, so that the launchers need not call cargo.
    binary("pair-bridge", "bridge");
    let launch = binary("bench", "launch");

    let endpoint = reference.link.endpoint();
    let mut procs = Procs::default();
    for (name, domain, option, out) in [
        ("plant-side launcher", "th-launch-a", "--remote-controller", &out_a),
        ("controller-side launcher", "th-launch-b", "--remote-plant", &out_b),
    ] {
        let stdout = std::fs::File::create(out.with_extension("stdout")).unwrap();
        let mut cmd = Command::new(&launch);
        cmd.env_remove("CARGO").current_dir(workspace_root()).arg(s1());
        cmd.args(["--lockstep", "--duration-s", "5", "--no-rt", "--no-progress", "--pair", &reference.pair]);
        cmd.args(["--domain", domain, option, &endpoint]).args(reference.link.args()).arg("--out").arg(out);
        procs.spawn_with_stdout(name, &mut cmd, stdout);
    }
    procs.expect_exit("plant-side launcher", 0, LONG);
    procs.expect_exit("controller-side launcher", 0, Duration::from_secs(60));

    let (dir_a, dir_b) = (out_a.join("pair0"), out_b.join("pair0"));
    assert_same_file("telemetry.csv", &local, &dir_a);
    assert_same_file("controller.csv", &local, &dir_b);
    // Each host summarises its own side, and writes no run.mcap (it needs both sides' files).
    let plant_side = json(&dir_a.join("summary.json"));
    assert_eq!(plant_side["side"], "plant", "{plant_side:#}");
    assert_eq!(plant_side["plant"]["cycles"], 5000, "{plant_side:#}");
    assert_eq!(plant_side["plant"]["plant_ending"], "Completed", "{plant_side:#}");
    assert_eq!(plant_side["plant"]["latency_ns"]["round_trip"]["count"], 5000, "{plant_side:#}");
    assert_eq!(plant_side["link"], "mutual TLS", "{plant_side:#}");
    let controller_side = json(&dir_b.join("summary.json"));
    assert_eq!(controller_side["side"], "controller", "{controller_side:#}");
    assert_eq!(controller_side["controller"]["controller_ending"], "LastSample", "{controller_side:#}");
    assert!(controller_side["controller"]["steps"].as_u64().unwrap() >= 5000, "{controller_side:#}");
    // Across hosts, with no --wait given, the pair sleeps on the event (a spin window would take
    // a core from the bridge).
    assert_eq!(json(&dir_a.join("plant_stats.json"))["wait"], "event");
    assert_eq!(json(&dir_b.join("controller_stats.json"))["wait"], "event");
    let stdout_a = std::fs::read_to_string(out_a.with_extension("stdout")).unwrap();
    let stdout_b = std::fs::read_to_string(out_b.with_extension("stdout")).unwrap();
    assert!(stdout_a.contains("plant side of a two-host pair") && stdout_a.contains("round trip"), "{stdout_a}");
    assert!(stdout_b.contains("controller side of a two-host pair"), "{stdout_b}");
    for (dir, stdout) in [(&dir_a, &stdout_a), (&dir_b, &stdout_b)] {
        assert!(stdout.contains("run.mcap: not written"), "{stdout}");
        assert!(!dir.join("run.mcap").exists());
    }
    assert!(dir_a.join("round_trip.hgrm").exists(), "the plant side writes the histograms");
    // Each side's bridge counted what it carried, and no stranger reached it.
    for (summary, stdout, carried) in [(&plant_side, &stdout_a, "to_remote"), (&controller_side, &stdout_b, "to_local")]
    {
        assert_eq!(summary["bridge"][carried], 5000, "{summary:#}");
        assert_eq!(summary["bridge"]["refused_stranger"], 0, "{summary:#}");
        assert!(stdout.contains("strangers on the link: none"), "{stdout}");
    }
}

/// A zenoh client session to `endpoint` with these TLS settings (path, value) on top of the
/// client defaults; `Err` when the session cannot be opened (the link refused it).
fn open_client(endpoint: &str, tls: &[(&str, String)]) -> Result<zenoh::Session, String> {
    use zenoh::Wait;
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", "\"client\"").unwrap();
    config.insert_json5("connect/endpoints", &format!("[{endpoint:?}]")).unwrap();
    config.insert_json5("listen/endpoints", "[]").unwrap();
    config.insert_json5("scouting/multicast/enabled", "false").unwrap();
    for (key, value) in tls {
        config.insert_json5(key, value).unwrap_or_else(|e| panic!("{key}: {e}"));
    }
    zenoh::open(config).wait().map_err(|e| e.to_string())
}

/// `path` as a JSON5 string.
fn quoted(path: &Path) -> String {
    format!("{:?}", path.display().to_string())
}

#[test]
fn over_mutual_tls_a_connector_without_the_pairs_certificate_is_refused_and_reads_nothing() {
    use zenoh::Wait;
    let _guard = serial();
    let (host_a, host_b, local) =
        (scratch_dir("two_hosts_mtls_a"), scratch_dir("two_hosts_mtls_b"), scratch_dir("two_hosts_mtls_local"));
    let name = pair_name("th-mtls");
    let tls = certs("two_hosts_mtls_tls", &name);
    let stranger_tls = certs("two_hosts_mtls_other_ca", &name);
    let pair = Pair { link: Link::Tls(tls.clone()), pair: name, lockstep: true, seconds: "20" };
    pair.run_locally("th-mtls-local", &local);
    let endpoint = pair.link.endpoint();
    let mut procs = Procs::default();
    pair.start_across(&mut procs, &endpoint, ("th-mtls-a", &host_a), ("th-mtls-b", &host_b));
    procs.wait_until_met("controller-side bridge");

    let trusts_the_ca = ("transport/link/tls/root_ca_certificate", quoted(&tls.join("ca.pem")));
    // 1. TLS that trusts the pair's CA but shows no certificate of its own.
    let no_certificate = open_client(&endpoint, std::slice::from_ref(&trusts_the_ca));
    // 2. A certificate of the pair's name from another CA.
    let other_ca = open_client(
        &endpoint,
        &[
            trusts_the_ca.clone(),
            ("transport/link/tls/enable_mtls", "true".into()),
            ("transport/link/tls/connect_certificate", quoted(&stranger_tls.join("controller.pem"))),
            ("transport/link/tls/connect_private_key", quoted(&stranger_tls.join("controller.key"))),
        ],
    );
    // 3. Plain TCP to the link's port.
    let plain = open_client(&endpoint.replacen("quic/", "tcp/", 1), &[]);
    // 4. A subscriber on `**` that tries all of the above: it must hear nothing of the pair.
    let heard = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let mut listeners = Vec::new();
    for session in [&no_certificate, &other_ca, &plain].into_iter().flatten() {
        let heard = heard.clone();
        let subscriber = session
            .declare_subscriber("**")
            .callback(move |_| {
                heard.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            })
            .wait()
            .unwrap();
        listeners.push(subscriber);
    }
    std::thread::sleep(Duration::from_secs(2));
    assert!(!procs.exited("plant"), "the run was over before the strangers tried; make it longer");
    assert_eq!(heard.load(std::sync::atomic::Ordering::Relaxed), 0, "a stranger heard the pair's samples");
    for (what, session) in [("no certificate", &no_certificate), ("another CA", &other_ca), ("plain TCP", &plain)] {
        assert!(session.is_err(), "a connector with {what} was admitted to the pair's mutual-TLS link");
    }
    drop(listeners);

    procs.expect_exit("plant", 0, LONG);
    procs.expect_exit("controller", 0, Duration::from_secs(30));
    procs.expect_exit("plant-side bridge", 0, Duration::from_secs(30));
    procs.expect_exit("controller-side bridge", 0, Duration::from_secs(30));
    assert_same_file("telemetry.csv", &local, &host_a);
    assert_same_file("controller.csv", &local, &host_b);
}

#[test]
fn launch_across_hosts_refuses_bad_links_before_anything_starts_naming_the_problem() {
    let _guard = serial();
    binary("pair-bridge", "bridge");
    let launch = binary("bench", "launch");
    let dir = scratch_dir("two_hosts_preflight");
    let tls = certs("two_hosts_preflight_tls", "pair0");
    let no_key = dir.join("no_key");
    std::fs::create_dir_all(&no_key).unwrap();
    for file in ["ca.pem", "plant.pem"] {
        std::fs::copy(tls.join(file), no_key.join(file)).unwrap();
    }
    let bad_json5 = dir.join("bad.json5");
    std::fs::write(&bad_json5, "{ mode: ").unwrap();
    let fifo = dir.join("fifo");
    let c_path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: `c_path` is a NUL-terminated path that lives across the call.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    let tls_dir = tls.to_str().unwrap();
    let cases: [(&str, Vec<&str>, &str); 9] = [
        ("no TLS options", vec!["quic/127.0.0.1:7447"], "--tls-dir DIR"),
        ("plain TCP", vec!["tcp/127.0.0.1:7447", "--tls-dir", tls_dir], "--insecure-tcp"),
        ("tcp/nonsense", vec!["tcp/nonsense", "--insecure-tcp"], "PROTOCOL/HOST:PORT"),
        ("udp", vec!["udp/127.0.0.1:7447", "--insecure-tcp"], "does not carry"),
        ("missing key file", vec!["quic/127.0.0.1:7447", "--tls-dir", no_key.to_str().unwrap()], "plant.key"),
        (
            "missing config",
            vec!["quic/127.0.0.1:7447", "--tls-dir", tls_dir, "--zenoh-config", "/nonexistent.json5"],
            "/nonexistent.json5",
        ),
        (
            "invalid JSON5",
            vec!["quic/127.0.0.1:7447", "--tls-dir", tls_dir, "--zenoh-config", bad_json5.to_str().unwrap()],
            "bad.json5",
        ),
        (
            "/dev/zero",
            vec!["quic/127.0.0.1:7447", "--tls-dir", tls_dir, "--zenoh-config", "/dev/zero"],
            "not a regular file",
        ),
        ("a FIFO", vec!["quic/127.0.0.1:7447", "--tls-dir", tls_dir, "--zenoh-config", fifo.to_str().unwrap()], "FIFO"),
    ];
    for (i, (what, args, says)) in cases.into_iter().enumerate() {
        let out_dir = dir.join(format!("run{i}"));
        let started = Instant::now();
        let out = Command::new(&launch)
            .env_remove("CARGO")
            .current_dir(workspace_root())
            .args(["--lockstep", "--no-rt", "--no-progress", "--no-baseline", "--remote-controller"])
            .args(&args)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let took = started.elapsed();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
        assert!(stderr.contains(says), "{what}: the message does not say {says:?}:\n{stderr}");
        assert!(!out_dir.exists(), "{what}: a run folder was left behind");
        eprintln!("{what}: exit 2 after {took:?}: {}", stderr.lines().last().unwrap_or_default());
        assert!(took < Duration::from_secs(5), "{what}: took {took:?}");
    }
}
