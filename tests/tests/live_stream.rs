//! `launch --live udp://HOST:PORT`: while a lockstep S1 run goes on, both processes send their
//! decimated records as JSON datagrams, which a UDP socket here receives and checks one by one.

use std::net::UdpSocket;
use std::process::Command;
use std::time::Duration;
use tests::{binary, scratch_dir, workspace_root};

/// Fields every datagram of each sender carries (a wide record may be split over datagrams with
/// the same timestamp, so they are checked over all datagrams of one timestamp).
const PLANT_FIELDS: [&str; 4] =
    ["plant/state/q[0]", "plant/state/qd[5]", "plant/applied/joint_torque[2]", "timing/round_trip_ns"];
const CONTROLLER_FIELDS: [&str; 4] =
    ["controller/step/q_err[0]", "controller/step/alpha_q[5]", "controller/step/tau[1]", "controller/step/status"];

/// Asks for a receive buffer big enough for a lockstep run's burst.
fn enlarge_receive_buffer(socket: &UdpSocket) {
    use std::os::fd::AsRawFd;
    let bytes: libc::c_int = 8 << 20;
    // SAFETY: a valid socket descriptor and a c_int option value of the size passed.
    unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            (&bytes as *const libc::c_int).cast(),
            size_of::<libc::c_int>() as libc::socklen_t,
        );
    }
}

#[test]
fn every_live_datagram_of_a_lockstep_run_is_json_under_2_kib_with_the_documented_fields() {
    let receiver = UdpSocket::bind("127.0.0.1:0").unwrap();
    enlarge_receive_buffer(&receiver);
    receiver.set_read_timeout(Some(Duration::from_millis(500))).unwrap();
    let url = format!("udp://{}", receiver.local_addr().unwrap());
    binary("plant", "plant");
    binary("controller", "controller");
    let out = scratch_dir("live_stream");
    let launch_out = out.clone();
    let launch = std::thread::spawn(move || {
        Command::new(binary("bench", "launch"))
            .env_remove("CARGO")
            .current_dir(workspace_root())
            .args(["scenarios/s1.toml", "--lockstep", "--duration-s", "10", "--no-progress", "--live", &url])
            .arg("--out")
            .arg(launch_out.join("run"))
            .output()
            .unwrap()
    });
    let mut datagrams = Vec::new();
    let mut buf = [0u8; 65536];
    loop {
        match receiver.recv(&mut buf) {
            Ok(n) => datagrams.push(buf[..n].to_vec()),
            Err(_) if launch.is_finished() => break,
            Err(_) => {}
        }
    }
    let output = launch.join().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");

    let mut by_time: std::collections::BTreeMap<u64, serde_json::Map<String, serde_json::Value>> = Default::default();
    for d in &datagrams {
        assert!(d.len() <= 2048, "a datagram of {} bytes", d.len());
        let value: serde_json::Value = serde_json::from_slice(d).expect("every datagram is JSON");
        let object = value.as_object().expect("a JSON object");
        for (key, v) in object {
            assert!(v.is_number(), "{key} = {v} is not a number (PlotJuggler reads numbers)");
        }
        let t = object["timestamp"].as_f64().expect("a numeric timestamp");
        // 100 Hz of simulated time: every timestamp is a multiple of 10 ms.
        let slot = (t * 100.0).round();
        assert!((t * 100.0 - slot).abs() < 1e-6, "timestamp {t} is not on the 100 Hz grid");
        by_time.entry(slot as u64).or_default().extend(object.clone());
    }
    // 10 s at 100 Hz from each process; a lockstep burst may lose a few on the way.
    let sent: u64 = stderr
        .lines()
        .filter_map(|l| l.split("live stream: ").nth(1))
        .map(|rest| rest.split(' ').next().unwrap().parse::<u64>().unwrap())
        .sum();
    assert!(sent >= 2000, "{stderr}");
    assert!(datagrams.len() as u64 <= sent && datagrams.len() as u64 >= sent * 9 / 10, "{} of {sent}", datagrams.len());
    let complete = by_time
        .values()
        .filter(|fields| PLANT_FIELDS.iter().chain(&CONTROLLER_FIELDS).all(|f| fields.contains_key(*f)))
        .count();
    assert!(complete >= 900, "only {complete} of {} timestamps carry every documented field", by_time.len());

    // One naming: every field of the stream is a series of the run's run.mcap, as PlotJuggler
    // names both (so one layout serves a live run and a recording).
    let mut names: Vec<&String> =
        by_time.values().flat_map(|fields| fields.keys()).filter(|k| *k != "timestamp").collect();
    names.sort();
    names.dedup();
    let run_dir = out.join("run/pair0");
    let names_file = out.join("live_field_names.txt");
    std::fs::write(&names_file, names.iter().map(|n| format!("{n}\n")).collect::<String>()).unwrap();
    let python = tests::python::venv_with(&["mcap>=1.1,<2", "protobuf>=5,<8"]);
    let checked = tests::python::run_ok(
        Command::new(python)
            .current_dir(workspace_root())
            .arg(workspace_root().join("tests/python/check_mcap.py"))
            .arg(&run_dir)
            .arg("--series")
            .arg(&names_file),
        "check_mcap.py --series",
    );
    let line = String::from_utf8_lossy(&checked.stdout);
    assert!(line.contains(&format!("{} live field names found", names.len())), "{line}");
}
