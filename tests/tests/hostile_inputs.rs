//! Inputs a hostile tester tried (issue 20): names at and one past the limits iceoryx2 and zenoh
//! set, runs shorter than a period, a hang-up under `nohup`, and live addresses that are no
//! single receiver. Every name the validators accept runs a pair; every one they refuse is
//! refused with exit code 2 before anything starts.
//!
//! The tests that run a pair share the machine's two cores, so they run one at a time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tests::{binary, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn s1() -> PathBuf {
    workspace_root().join("scenarios/s1.toml")
}

/// The launcher, with its process binaries built, run from the workspace root with `args`, its
/// run folder `out` and no progress bar.
fn launcher(args: &[&str], out: &Path) -> Command {
    binary("plant", "plant");
    binary("controller", "controller");
    let mut cmd = Command::new(binary("bench", "launch"));
    // The binaries are already built for this test run; the launcher need not call cargo.
    cmd.env_remove("CARGO")
        .env_remove("SPACE_ARM_DOMAIN")
        .current_dir(workspace_root())
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--no-progress");
    cmd
}

fn text(output: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// A domain name of exactly `len` characters of this test process's own (so that no other
/// run's directory is touched), and its iceoryx2 root directory, removed first.
fn own_domain(len: usize) -> (String, PathBuf) {
    let tag = format!("h{}", std::process::id());
    assert!(tag.len() <= len);
    let name = format!("{tag}{}", "x".repeat(len - tag.len()));
    let root = PathBuf::from(format!("/tmp/iceoryx2-{name}"));
    let _ = std::fs::remove_dir_all(&root);
    (name, root)
}

/// Asserts that the launcher refused its input with exit code 2, saying `expected`, before it
/// started anything (no run folder).
fn assert_refused_before_start(output: &Output, out: &Path, expected: &str) {
    let all = text(output);
    assert_eq!(output.status.code(), Some(2), "{all}");
    assert!(String::from_utf8_lossy(&output.stderr).contains(expected), "expected {expected:?} in\n{all}");
    assert!(!out.exists(), "nothing may start, yet {} was created\n{all}", out.display());
    assert!(!String::from_utf8_lossy(&output.stdout).contains("pair(s) of"), "{all}");
}

#[test]
fn the_longest_accepted_domain_runs_a_lockstep_pair() {
    let _guard = serial();
    let (domain, root) = own_domain(pair_runtime::domain::MAX_DOMAIN_LEN);
    let out = scratch_dir("longest_domain").join("run");
    let output =
        launcher(&["--lockstep", "--duration-s", "0.1", "--no-mcap", "--domain", &domain], &out).output().unwrap();
    let _ = std::fs::remove_dir_all(&root);
    assert!(output.status.success(), "{}", text(&output));
    let s = json(&out.join("pair0/summary.json"));
    assert_eq!((s["plant_ending"].as_str(), s["cycles"].as_u64()), (Some("Completed"), Some(100)), "{s:#}");
}

#[test]
fn a_domain_one_character_too_long_is_refused_before_start() {
    // 26 to 35 characters once failed in both processes, 40 and more panicked in iceoryx2.
    for len in [pair_runtime::domain::MAX_DOMAIN_LEN + 1, 26, 40, 64] {
        let (domain, root) = own_domain(len);
        let out = scratch_dir("domain_too_long").join("run");
        let output =
            launcher(&["--lockstep", "--duration-s", "0.1", "--no-mcap", "--domain", &domain], &out).output().unwrap();
        assert_refused_before_start(&output, &out, "use 1 to 21 letters, digits, '_' or '-'");
        assert!(String::from_utf8_lossy(&output.stderr).contains(&format!("({len} characters is too long")));
        assert!(!root.exists(), "iceoryx2's directory {} was created", root.display());
    }
}

#[test]
fn the_longest_accepted_pair_and_prefix_run_a_lockstep_pair() {
    use ipc_types::service::{MAX_PAIR_LEN, MAX_PREFIX_AND_PAIR_LEN};
    let _guard = serial();
    // The pair name fills iceoryx2's node name and, with the prefix, its service name; the
    // domain is at its limit as well.
    let pair = format!("{}{}", std::process::id(), "p".repeat(MAX_PAIR_LEN - std::process::id().to_string().len()));
    let prefix = "x".repeat(MAX_PREFIX_AND_PAIR_LEN - MAX_PAIR_LEN);
    assert_eq!(format!("controller.{pair}").len(), iceoryx2::constants::MAX_NODE_NAME_LENGTH);
    assert_eq!(format!("{prefix}/{pair}/sensor/event").len(), iceoryx2::constants::MAX_SERVICE_NAME_LENGTH);
    let (domain, root) = own_domain(pair_runtime::domain::MAX_DOMAIN_LEN);
    let dir = scratch_dir("longest_pair");
    let names = ["--pair", pair.as_str(), "--prefix", prefix.as_str(), "--domain", domain.as_str(), "--no-rt"];
    let controller = Command::new(binary("controller", "controller"))
        .args(["run", "--scenario", s1().to_str().unwrap()])
        .args(names)
        // `--run-dir`, the older name of `--out`, stays accepted.
        .arg("--run-dir")
        .arg(dir.join("controller"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let plant = Command::new(binary("plant", "plant"))
        .args(["--scenario", s1().to_str().unwrap(), "--lockstep", "--duration-s", "0.1"])
        .args(names)
        .arg("--run-dir")
        .arg(dir.join("plant"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let plant = plant.wait_with_output().unwrap();
    let controller = controller.wait_with_output().unwrap();
    let _ = std::fs::remove_dir_all(&root);
    assert!(plant.status.success(), "plant: {}", text(&plant));
    assert!(controller.status.success(), "controller: {}", text(&controller));
    let stats = json(&dir.join("plant/plant_stats.json"));
    assert_eq!(stats["cycles"].as_u64(), Some(100), "{stats:#}");
}

#[test]
fn a_pair_name_one_character_too_long_is_refused_before_start() {
    use ipc_types::service::{MAX_PAIR_LEN, MAX_PREFIX_AND_PAIR_LEN};
    let long_pair = "p".repeat(MAX_PAIR_LEN + 1);
    let out = scratch_dir("pair_too_long").join("run");
    // A pair across two hosts is the launcher's only --pair; the check comes before any process.
    let output = launcher(&["--remote-controller", "tcp/127.0.0.1:7447", "--pair", &long_pair], &out).output().unwrap();
    assert_refused_before_start(&output, &out, "has 118 characters; allowed at most 117");
    // The longest pair name with a prefix one character too long for the service names.
    let pair = "p".repeat(MAX_PAIR_LEN);
    let prefix = "x".repeat(MAX_PREFIX_AND_PAIR_LEN - MAX_PAIR_LEN + 1);
    let output = launcher(&["--remote-controller", "tcp/127.0.0.1:7447", "--pair", &pair, "--prefix", &prefix], &out)
        .output()
        .unwrap();
    assert_refused_before_start(&output, &out, "has 256 bytes; iceoryx2 allows at most 255");
    // The processes themselves refuse it as well (exit 2), before waiting for a peer.
    let started = Instant::now();
    let plant = Command::new(binary("plant", "plant"))
        .args(["--scenario", s1().to_str().unwrap(), "--pair", &long_pair, "--connect-timeout-s", "30"])
        .output()
        .unwrap();
    assert_eq!(plant.status.code(), Some(2), "{}", text(&plant));
    assert!(String::from_utf8_lossy(&plant.stderr).contains("allowed at most 117"), "{}", text(&plant));
    assert!(started.elapsed() < Duration::from_secs(20), "refused at once");
}

#[test]
fn a_key_prefix_with_wildcards_is_refused_before_the_bridge_starts() {
    let bridge = binary("pair-bridge", "bridge");
    for bad in ["**", "a/*", "a//b", "@/x", "a#b"] {
        let output = Command::new(&bridge)
            .env_remove("SPACE_ARM_DOMAIN")
            .args(["--side", "plant", "--listen", "tcp/127.0.0.1:0", "--connect-timeout-s", "1", "--key-prefix", bad])
            .output()
            .unwrap();
        let all = text(&output);
        assert_eq!(output.status.code(), Some(2), "{bad:?}: {all}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains("--key-prefix") && stderr.contains("allowed: non-empty chunks"), "{bad:?}: {all}");
        assert!(!stderr.contains("other side"), "it must not have waited for the other bridge: {all}");
    }
}

#[test]
fn a_run_shorter_than_one_period_is_refused() {
    // Half a period rounded to 0 cycles: the controller then waited 10 s to be killed, exit 1.
    for short in ["0.0004", "1e-9", "0.0009"] {
        let out = scratch_dir("shorter_than_a_period").join("run");
        let started = Instant::now();
        let output = launcher(&["--lockstep", "--duration-s", short], &out).output().unwrap();
        assert_refused_before_start(
            &output,
            &out,
            &format!(
                "run.duration_s {} s is shorter than one control period (0.001 s): allowed at least 0.001 s",
                short.parse::<f64>().unwrap()
            ),
        );
        assert!(started.elapsed() < Duration::from_secs(5), "refused at once");
    }
    // The plant alone refuses it too.
    let plant = Command::new(binary("plant", "plant"))
        .args(["--scenario", s1().to_str().unwrap(), "--duration-s", "0.0004"])
        .output()
        .unwrap();
    assert_eq!(plant.status.code(), Some(2), "{}", text(&plant));
    assert!(String::from_utf8_lossy(&plant.stderr).contains("shorter than one control period"), "{}", text(&plant));
}

#[test]
fn nohup_protects_a_run_from_sighup() {
    use std::os::unix::process::CommandExt;
    let _guard = serial();
    let out = scratch_dir("nohup").join("run");
    let mut cmd = launcher(&["--duration-s", "3", "--no-mcap", "--no-rt"], &out);
    // What nohup does: SIGHUP ignored, then exec; a process group of its own, as a job's.
    // SAFETY: the closure only calls signal(2), which is async-signal-safe.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGHUP, libc::SIG_IGN);
            Ok(())
        });
    }
    let child = cmd.process_group(0).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_secs(1));
    // A hang-up of the terminal reaches the whole job: the launcher and its pair.
    // SAFETY: kill with a negative pid signals the child's process group; no memory is involved.
    unsafe { libc::kill(-(child.id() as libc::pid_t), libc::SIGHUP) };
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success(), "{}", text(&output));
    let s = json(&out.join("pair0/summary.json"));
    assert_eq!(s["plant_ending"], "Completed", "{s:#}");
    assert_eq!(s["cycles"], 3000, "{s:#}");
}

#[test]
fn cpus_the_launcher_may_not_use_or_named_twice_are_refused_before_start() {
    let out = scratch_dir("cpus_refused").join("run");
    let output = launcher(&["--lockstep", "--duration-s", "0.05", "--cpus", "0,4095"], &out).output().unwrap();
    assert_refused_before_start(&output, &out, "--cpus names cpu 4095, which this process may not run on: allowed");
    let output = launcher(&["--lockstep", "--duration-s", "0.05", "--cpus", "0,0"], &out).output().unwrap();
    assert_refused_before_start(&output, &out, "cpu 0 is named twice: name each CPU once");
}

#[test]
fn a_lockstep_pair_given_one_cpu_runs_both_loops_there() {
    let _serial = serial();
    let out = scratch_dir("cpus_one").join("run");
    let output = launcher(&["--lockstep", "--duration-s", "0.2", "--no-mcap", "--cpus", "0"], &out).output().unwrap();
    let all = text(&output);
    assert!(output.status.success(), "{all}");
    for process in ["plant", "controller"] {
        let line =
            all.lines().find(|l| l.starts_with(process) && l.contains("pinning")).unwrap_or_else(|| panic!("{all}"));
        assert!(line.contains("pinning cpu 0,"), "{line}");
    }
}

#[test]
fn a_run_without_telemetry_writes_every_other_record_and_without_no_mcap_is_refused() {
    let _serial = serial();
    let out = scratch_dir("no_telemetry").join("run");
    let output = launcher(&["--lockstep", "--duration-s", "0.2", "--no-telemetry"], &out).output().unwrap();
    // run.mcap is made from telemetry.csv.
    assert_refused_before_start(&output, &out, "--no-mcap");
    let output =
        launcher(&["--lockstep", "--duration-s", "0.2", "--no-mcap", "--no-telemetry"], &out).output().unwrap();
    let all = text(&output);
    assert!(output.status.success(), "{all}");
    let dir = out.join("pair0");
    assert!(!dir.join("telemetry.csv").exists(), "{all}");
    for file in ["timing.csv", "controller.csv", "summary.json"] {
        assert!(dir.join(file).is_file(), "{file} missing\n{all}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["cycles"], 200, "{summary:#}");
    assert_eq!(summary["incomplete_records"], serde_json::json!([]), "{summary:#}");
}

#[test]
fn a_run_with_its_log_in_binary_rows_is_summarized_as_its_csv_run_and_live_viewing_is_refused() {
    let _serial = serial();
    let out = scratch_dir("f64_log").join("run");
    let output = launcher(&["--lockstep", "--duration-s", "0.3", "--f64-log", "--foxglove", "127.0.0.1:0"], &out)
        .output()
        .unwrap();
    // The live channels are for a viewer's run, which logs as CSV.
    assert_refused_before_start(&output, &out, "--foxglove");
    let summary_of = |extra: &[&str], out: &Path| {
        let mut args = vec!["--lockstep", "--duration-s", "0.3", "--no-mcap"];
        args.extend_from_slice(extra);
        let output = launcher(&args, out).output().unwrap();
        let all = text(&output);
        assert!(output.status.success(), "{all}");
        let path = out.join("pair0/summary.json");
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        (summary, all)
    };
    let (binary, all) = summary_of(&["--f64-log"], &out);
    let dir = out.join("pair0");
    assert!(!dir.join("controller.csv").exists(), "{all}");
    assert!(dir.join("controller.f64").is_file(), "{all}");
    let csv_out = scratch_dir("f64_log_csv").join("run");
    let (csv, _) = summary_of(&[], &csv_out);
    assert!(csv_out.join("pair0/controller.csv").is_file());
    assert_eq!(binary["law_steps"], 300, "{binary:#}");
    for key in ["law_steps", "joints", "control_lost", "after_t_note", "incomplete_records"] {
        assert_eq!(binary[key], csv[key], "{key}");
    }
}

#[test]
fn a_live_address_with_port_zero_is_refused() {
    for live in ["udp://127.0.0.1:0", "udp://localhost:0"] {
        let out = scratch_dir("live_port_zero").join("run");
        let output = launcher(&["--lockstep", "--duration-s", "0.05", "--live", live], &out).output().unwrap();
        assert_refused_before_start(&output, &out, "is no receiver's port");
        assert!(String::from_utf8_lossy(&output.stderr).contains("PORT 1 to 65535"), "{}", text(&output));
    }
}

/// The IPv4 broadcast addresses of this host's interfaces that are up (e.g. 192.168.1.255).
fn subnet_broadcast_addresses() -> Vec<std::net::Ipv4Addr> {
    let mut found = Vec::new();
    let mut list: *mut libc::ifaddrs = std::ptr::null_mut();
    // SAFETY: getifaddrs fills `list`, which is walked read-only and freed once.
    unsafe {
        if libc::getifaddrs(&mut list) != 0 {
            return found;
        }
        let mut entry = list;
        while !entry.is_null() {
            let ifa = &*entry;
            let broadcast = ifa.ifa_ifu;
            let up_with_broadcast = (libc::IFF_UP | libc::IFF_BROADCAST) as libc::c_uint;
            if ifa.ifa_flags & up_with_broadcast == up_with_broadcast
                && !broadcast.is_null()
                && i32::from((*broadcast).sa_family) == libc::AF_INET
            {
                let sin = &*broadcast.cast::<libc::sockaddr_in>();
                found.push(std::net::Ipv4Addr::from(u32::from_be(sin.sin_addr.s_addr)));
            }
            entry = ifa.ifa_next;
        }
        libc::freeifaddrs(list);
    }
    found
}

#[test]
fn a_broadcast_or_multicast_live_address_is_refused_before_start() {
    let mut cases = vec![
        ("udp://255.255.255.255:9870".to_owned(), "is the broadcast address"),
        ("udp://239.1.2.3:9870".to_owned(), "is a multicast address"),
        ("udp://[ff02::1]:9870".to_owned(), "is a multicast address"),
        ("udp://0.0.0.0:9870".to_owned(), "names no host"),
    ];
    cases.extend(
        subnet_broadcast_addresses().into_iter().map(|ip| (format!("udp://{ip}:9870"), "is a broadcast address")),
    );
    for (live, why) in &cases {
        let out = scratch_dir("live_broadcast").join("run");
        let output = launcher(&["--lockstep", "--duration-s", "0.05", "--live", live], &out).output().unwrap();
        assert_refused_before_start(&output, &out, why);
    }
}
