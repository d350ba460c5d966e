//! `run.mcap`, the launcher's MCAP file of a run, read back by independent readers: the Python
//! `mcap` package and Google's `protobuf` (each message decoded with its channel's schema),
//! pip-installed into the virtual environment under the target directory that
//! `embedding_python.rs` uses too. `tests/python/check_mcap.py` compares every message with the
//! CSV files it was made from, and the tool frame composed from `/tf` with the plant's forward
//! kinematics of `telemetry.csv`.
//!
//! These tests share the machine's two cores, so they run one at a time; none asserts on time.

use std::ffi::OsStr;
use std::io::Read;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tests::{binary, python, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The shared venv's Python with the `mcap` and `protobuf` packages.
fn python_with_mcap() -> PathBuf {
    python::venv_with(&["mcap>=1.1,<2", "protobuf>=5,<8"])
}

/// How complete the file to check is.
#[derive(Clone, Copy, PartialEq)]
enum Expect {
    /// Every process and the launcher ended well.
    Whole,
    /// A process was killed; the launcher finished the file.
    Partial,
    /// The launcher was killed: no summary section, metadata or attachments.
    Unfinished,
}

/// Runs `tests/python/check_mcap.py` on `run_dir` (with the tool frame's forward kinematics);
/// returns its one-line report.
fn check_mcap(run_dir: &Path, expect: Expect) -> String {
    let python = python_with_mcap();
    let fk = tool_frame_kinematics(run_dir);
    let mut cmd = Command::new(python);
    cmd.current_dir(workspace_root()).arg(workspace_root().join("tests/python/check_mcap.py")).arg(run_dir);
    cmd.arg("--tool-fk").arg(&fk);
    match expect {
        Expect::Whole => {}
        Expect::Partial => {
            cmd.arg("--partial");
        }
        Expect::Unfinished => {
            cmd.arg("--unfinished");
        }
    }
    let out = python::run_ok(&mut cmd, "check_mcap.py");
    let line = String::from_utf8_lossy(&out.stdout).trim().to_owned();
    assert!(line.starts_with("check_mcap: OK"), "{line}");
    eprintln!("{line}");
    line
}

/// Writes `tool0_fk.csv` beside the run folder: the world position of the tool frame for each
/// `telemetry.csv` row, by the plant's forward kinematics of the row's state; returns its path.
fn tool_frame_kinematics(run_dir: &Path) -> PathBuf {
    use nalgebra::Quaternion;
    use plant::math::{UnitQuaternion, Vector3};
    let model: plant::model::ArmModel<{ ipc_types::JOINT_COUNT }> =
        plant::model::ArmModel::from_urdf_file(workspace_root().join("models/space_arm.urdf")).expect("the URDF loads");
    let tool = model.link_frame("tool0").expect("the URDF has tool0").clone();
    let mut reader = csv::Reader::from_path(run_dir.join("telemetry.csv")).expect("telemetry.csv");
    let header = reader.headers().expect("a header").clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let (t, p, o, q) = (at("t_s"), at("base_px_m"), at("base_qw"), at("q1_rad"));
    let mut out = String::from("t_s,x_m,y_m,z_m\n");
    for record in reader.records() {
        let Ok(record) = record else { break };
        let v = |i: usize| record[i].parse::<f64>().expect("a number");
        let state = plant::state::State {
            base_position: Vector3::new(v(p), v(p + 1), v(p + 2)),
            base_orientation: UnitQuaternion::from_quaternion(Quaternion::new(v(o), v(o + 1), v(o + 2), v(o + 3))),
            q: std::array::from_fn::<f64, { ipc_types::JOINT_COUNT }, _>(|j| v(q + j)).into(),
            ..Default::default()
        };
        let pose = plant::kinematics::body_poses(&model, &state).link(&tool).expect("tool0 is on the arm");
        let w = pose.origin;
        out.push_str(&format!("{},{:?},{:?},{:?}\n", &record[t], w.x, w.y, w.z));
    }
    let path = run_dir.with_file_name(format!("{}-tool0_fk.csv", run_dir.file_name().unwrap().to_string_lossy()));
    std::fs::write(&path, out).expect("write the forward kinematics");
    path
}

/// The launcher, with the process binaries built first; it need not call cargo.
fn launcher() -> Command {
    binary("plant", "plant");
    binary("controller", "controller");
    let mut cmd = Command::new(binary("bench", "launch"));
    cmd.env_remove("CARGO").current_dir(workspace_root());
    cmd
}

/// Runs `launch --lockstep` of the first `seconds` of S1 into `out` with `extra` options, and
/// checks that it succeeded; returns its standard error.
fn lockstep_s1(out: &Path, seconds: &str, extra: &[&str]) -> String {
    let output = launcher()
        .args(["scenarios/s1.toml", "--lockstep", "--duration-s", seconds, "--no-progress"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run the launcher");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "launcher failed:\n{}\n{stderr}", String::from_utf8_lossy(&output.stdout));
    stderr
}

/// Rows of a CSV file of whole rows (its lines after the header).
fn rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.ends_with('\n'), "{}: the last row is cut", path.display());
    text.lines().count() - 1
}

#[test]
fn a_run_that_logs_in_binary_rows_records_its_steps_from_them_exactly() {
    let _guard = serial();
    let out = scratch_dir("mcap_f64_log");
    let stderr = lockstep_s1(&out, "2", &["--f64-log"]);
    let dir = out.join("pair0");
    assert!(dir.join("controller.f64").is_file() && !dir.join("controller.csv").exists(), "{stderr}");
    // check_mcap.py reads controller.f64 itself, with Python's own float decoding.
    let line = check_mcap(&dir, Expect::Whole);
    assert!(line.contains("/controller/step 2000"), "{line}");
    // Exported again from the folder, the steps come from controller.f64 too.
    let again = out.join("again.mcap");
    let info = bench::mcap_export::RunInfo {
        pair: "again".into(),
        scenario: workspace_root().join("scenarios/s1.toml"),
        lockstep: true,
        period_ns: 1_000_000,
        cycles_planned: 2_000,
        controller_log_binary: true,
    };
    let written = bench::mcap_export::export(&dir, &info, &again).expect("export");
    assert_eq!(written.messages["/controller/step"], 2_000, "{:?}", written.notes);
    assert!(written.notes.is_empty(), "{:?}", written.notes);
}

#[test]
fn a_lockstep_s1_run_mcap_holds_every_csv_value_exactly_and_its_summary_metadata_and_histograms() {
    let _guard = serial();
    let out = scratch_dir("mcap_lockstep_s1");
    // S1's first 10 s (the funnels' whole transient and steady state), to keep the Python
    // decoding of every message short.
    let stderr = lockstep_s1(&out, "10", &[]);
    let dir = out.join("pair0");
    assert!(dir.join("run.mcap").is_file(), "no run.mcap:\n{stderr}");
    assert!(!dir.join("run.mcap.partial").exists(), "the temporary file was left behind");
    assert!(dir.join("round_trip.hgrm").is_file());
    assert_eq!(rows(&dir.join("telemetry.csv")), 10_000);

    let line = check_mcap(&dir, Expect::Whole);
    assert!(line.contains("/plant/state 10000") && line.contains("/controller/step 10000"), "{line}");
    assert!(line.contains("/tf 10000") && line.contains("/robot_description 1"), "{line}");
    assert!(line.contains("time base simulated") && line.contains("6 attachment(s)"), "{line}");
    // The recorder and the summary read the records' binary twins, which the launcher removed.
    assert!(!dir.join(pair_runtime::records::binary_twin::DIR).exists(), "the binary twins were left behind");
    assert_summary_is_the_csvs(&dir);

    // The same folder exported again gives the same file, but for the scenario's path (given
    // absolute here, relative to the workspace by the launcher above).
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let scenario = workspace_root().join("scenarios/s1.toml");
    let info = bench::mcap_export::RunInfo {
        pair: summary["pair"].as_str().expect("pair name").to_owned(),
        scenario: scenario.clone(),
        lockstep: true,
        period_ns: 1_000_000,
        cycles_planned: 10_000,
        controller_log_binary: false,
    };
    let again = out.join("again.mcap");
    let started = Instant::now();
    let written = bench::mcap_export::export(&dir, &info, &again).expect("export");
    let took = started.elapsed();
    assert!(written.notes.is_empty(), "{:?}", written.notes);
    assert_eq!(written.messages.values().sum::<u64>(), 50_001, "{:?}", written.messages);
    let first = std::fs::metadata(dir.join("run.mcap")).unwrap().len();
    let extra = (scenario.to_str().unwrap().len() - "scenarios/s1.toml".len()) as u64;
    assert_eq!(written.bytes, first + extra, "exporting the same folder twice gave files of different sizes");
    eprintln!(
        "run.mcap of a 10 s lockstep S1 run: {first} bytes; exported again in {:.2} s (this test's profile)",
        took.as_secs_f64()
    );
}

/// Checks that `summary.json` of the run folder `dir` is the summary made from its CSV files.
fn assert_summary_is_the_csvs(dir: &Path) {
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let scenario = controller::ControllerScenario::from_file(&workspace_root().join("scenarios/s1.toml")).unwrap();
    let pair = written["pair"].as_str().expect("pair name");
    let from_csvs = bench::summary::summarize(dir, &scenario, pair).expect("summarized from the CSVs").summary;
    assert_eq!(written, serde_json::to_value(&from_csvs).unwrap(), "summary.json differs from the CSVs' summary");
}

/// Writes the binary twin of the CSV file `csv` at `twin`, in `u64` numbers or `f64`, of its
/// first `rows` rows.
fn write_twin(csv: &Path, twin: &Path, u64_numbers: bool, rows: usize) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let mut bytes = format!("{}\n", lines.next().expect("a header")).into_bytes();
    for line in lines.take(rows) {
        for cell in line.split(',') {
            if u64_numbers {
                bytes.extend_from_slice(&cell.parse::<u64>().unwrap().to_le_bytes());
            } else {
                bytes.extend_from_slice(&cell.parse::<f64>().unwrap().to_le_bytes());
            }
        }
    }
    std::fs::create_dir_all(twin.parent().unwrap()).unwrap();
    std::fs::write(twin, bytes).unwrap();
}

#[test]
fn a_recording_whose_binary_twins_lack_rows_of_the_csvs_is_written_again_from_the_csvs() {
    use pair_runtime::records::binary_twin;
    let _guard = serial();
    let out = scratch_dir("mcap_short_twin");
    lockstep_s1(&out, "2", &[]);
    let dir = out.join("pair0");
    std::fs::remove_file(dir.join("run.mcap")).unwrap();
    // Twins as a process writes them, but the telemetry's short of its last 24 rows (as after a
    // twin that could not be written): recorded from them, run.mcap would lack those cycles.
    write_twin(&dir.join("telemetry.csv"), &binary_twin::path(&dir, binary_twin::TELEMETRY), false, 1_976);
    write_twin(&dir.join("timing.csv"), &binary_twin::path(&dir, binary_twin::TIMING), true, 2_000);
    write_twin(&dir.join("controller.csv"), &binary_twin::path(&dir, binary_twin::CONTROLLER_LOG), false, 2_000);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let info = bench::mcap_export::RunInfo {
        pair: summary["pair"].as_str().expect("pair name").to_owned(),
        scenario: workspace_root().join("scenarios/s1.toml"),
        lockstep: true,
        period_ns: 1_000_000,
        cycles_planned: 2_000,
        controller_log_binary: false,
    };
    // Both processes have exited: the recorder reads the twins to their ends, then checks them
    // against the rows the stats files say the CSVs hold.
    let recording = bench::mcap_export::Recording::start(&dir, &info, None, true).expect("start");
    let written = recording.finish().expect("finish");
    assert!(written.notes.is_empty(), "{:?}", written.notes);
    assert_eq!(written.messages["/plant/state"], 2_000, "{:?}", written.messages);
    let line = check_mcap(&dir, Expect::Whole);
    assert!(line.contains("/plant/state 2000") && line.contains("/controller/step 2000"), "{line}");
}

/// The pids of the pair's processes (`plant`, `controller run`) writing into `run_dir`, found by
/// their command lines, with their names.
fn pair_pids(run_dir: &Path) -> Vec<(&'static str, i32)> {
    let wanted = run_dir.as_os_str().as_encoded_bytes();
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir("/proc") else { return found };
    for entry in entries.flatten() {
        let Some(pid) = entry.file_name().to_str().and_then(|s| s.parse::<i32>().ok()) else { continue };
        let Ok(cmdline) = std::fs::read(entry.path().join("cmdline")) else { continue };
        let args: Vec<&[u8]> = cmdline.split(|b| *b == 0).collect();
        if !args.contains(&wanted) {
            continue;
        }
        let program = args.first().map(|a| Path::new(OsStr::from_bytes(a)));
        if program.is_some_and(|p| p.ends_with("controller")) && args.get(1) == Some(&&b"run"[..]) {
            found.push(("controller", pid));
        } else if program.is_some_and(|p| p.ends_with("plant")) {
            found.push(("plant", pid));
        }
    }
    found
}

/// The pid of the `controller run` process writing into `run_dir`.
fn controller_pid(run_dir: &Path) -> Option<i32> {
    pair_pids(run_dir).into_iter().find(|(name, _)| *name == "controller").map(|(_, pid)| pid)
}

/// Waits for `child` at most `limit`; kills it and fails if it takes longer.
fn wait_at_most(child: &mut Child, limit: Duration, what: &str) -> std::process::ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not end within {} s", limit.as_secs());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Starts the launcher on 10 s of S1 in real time (without real-time settings) into `out`, its
/// standard output and error going to `output`.
fn ten_second_run(out: &Path, output: fn() -> Stdio) -> Child {
    launcher()
        .arg(workspace_root().join("scenarios/s1.toml"))
        .args(["--duration-s", "10", "--no-rt", "--no-progress", "--out"])
        .arg(out)
        .stdout(output())
        .stderr(output())
        .spawn()
        .expect("start the launcher")
}

/// Waits until `run_dir/telemetry.csv` has more than `lines` lines, failing if the launcher ends
/// first or it takes over 60 s.
fn wait_for_telemetry(run_dir: &Path, lines: usize, launch: &mut Child) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !std::fs::read_to_string(run_dir.join("telemetry.csv")).is_ok_and(|t| t.lines().count() > lines) {
        assert!(Instant::now() < deadline, "the pair did not get going within 60 s");
        assert!(launch.try_wait().unwrap().is_none(), "the launcher ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_real_time_run_whose_controller_is_killed_still_gets_a_finished_run_mcap_of_what_the_csvs_hold() {
    let _guard = serial();
    let out = scratch_dir("mcap_controller_killed");
    let run_dir = out.join("pair0");
    let mut launch = ten_second_run(&out, Stdio::piped);
    let mut stdout = launch.stdout.take().unwrap();
    let mut stderr = launch.stderr.take().unwrap();
    let stdout = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let stderr = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });

    // About 2 s in: the plant has written a second of telemetry, and the controller is found.
    wait_for_telemetry(&run_dir, 1000, &mut launch);
    let pid = controller_pid(&run_dir).expect("the controller runs");
    std::thread::sleep(Duration::from_secs(1));
    // SAFETY: kill has no memory preconditions; the pid is the controller's, found just now.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGKILL) }, 0, "cannot kill the controller");

    let status = wait_at_most(&mut launch, Duration::from_secs(120), "the launcher");
    let (stdout, stderr) = (stdout.join().unwrap(), stderr.join().unwrap());
    let said = format!("stdout:\n{stdout}\nstderr:\n{stderr}");
    assert_eq!(status.code(), Some(1), "a killed controller is not a success\n{said}");
    assert!(!stderr.contains("cannot write run.mcap"), "{said}");
    assert!(run_dir.join("run.mcap").is_file(), "no run.mcap\n{said}");
    // It was killed: its stats file was never finished, and it logged only part of the run.
    let err = pair_runtime::process::stats::read_json::<pair_runtime::process::stats::ControllerStats>(
        &run_dir.join("controller_stats.json"),
    )
    .unwrap_err();
    assert!(err.to_string().contains("never finished"), "{err}");
    let telemetry = rows(&run_dir.join("telemetry.csv"));
    let logged = rows(&run_dir.join("controller.csv"));
    assert!(logged > 0 && logged < 10_000, "controller.csv has {logged} rows");

    // The Python reader: summary section present, one message per CSV row, values equal.
    let line = check_mcap(&run_dir, Expect::Partial);
    assert!(line.contains(&format!("/plant/state {telemetry},")), "telemetry.csv has {telemetry} rows: {line}");
    assert!(line.contains(&format!("/controller/step {logged},")), "controller.csv has {logged} rows: {line}");
    assert!(line.contains("time base clock_monotonic"), "{line}");
}

#[test]
fn a_launcher_killed_mid_run_leaves_a_run_mcap_readable_up_to_the_kill() {
    let _guard = serial();
    let out = scratch_dir("mcap_launcher_killed");
    let run_dir = out.join("pair0");
    let mut launch = ten_second_run(&out, Stdio::null);
    // About 3 s in, the recorder has written several chunks.
    wait_for_telemetry(&run_dir, 3000, &mut launch);
    let pids = pair_pids(&run_dir);
    assert_eq!(pids.len(), 2, "the pair's processes: {pids:?}");
    launch.kill().expect("SIGKILL the launcher");
    launch.wait().unwrap();
    // Its processes are told to stop when it dies (PR_SET_PDEATHSIG): wait for them to be gone.
    let deadline = Instant::now() + Duration::from_secs(60);
    while !pair_pids(&run_dir).is_empty() {
        assert!(Instant::now() < deadline, "the pair outlived its launcher by 60 s");
        std::thread::sleep(Duration::from_millis(50));
    }

    let line = check_mcap(&run_dir, Expect::Unfinished);
    let states: u64 = line
        .split("/plant/state ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no /plant/state count: {line}"));
    assert!(states >= 1000, "the recording holds only {states} cycles of the 3000 before the kill: {line}");
}

/// Runs S1 with `options`, serving it live on 127.0.0.1:`port`, into `out`.
fn serving_foxglove(options: &[&str], port: u16, out: &Path) -> std::process::Output {
    launcher()
        .arg("scenarios/s1.toml")
        .args(options)
        .args(["--no-progress", "--foxglove", &format!("127.0.0.1:{port}"), "--out"])
        .arg(out)
        .output()
        .expect("run the launcher")
}

#[test]
fn a_foxglove_websocket_client_decodes_the_live_tf_and_state_of_a_five_second_run() {
    let _guard = serial();
    let out = scratch_dir("foxglove_live");
    let run_dir = out.join("pair0");
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let python = python::venv_with(&["websockets>=12,<16", "protobuf>=5,<8"]);
    // 50 Hz of a 1 kHz run: every 20th cycle. The client retries until the server is up.
    let client = Command::new(python)
        .arg(workspace_root().join("tests/python/foxglove_live_client.py"))
        .arg(port.to_string())
        .arg(&run_dir)
        .args(["20", "0.001"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the WebSocket client");
    let run = serving_foxglove(&["--duration-s", "5", "--no-rt"], port, &out);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "launcher failed:\n{stderr}");
    assert!(stderr.contains(&format!("Foxglove live on ws://127.0.0.1:{port}")), "{stderr}");
    let client = client.wait_with_output().expect("the client ends when the server closes");
    let said = String::from_utf8_lossy(&client.stdout).trim().to_owned();
    assert!(client.status.success(), "client: {said}\n{}", String::from_utf8_lossy(&client.stderr));
    let report: serde_json::Value = serde_json::from_str(&said).expect("the client's JSON line");
    let cycles = report["cycles"].as_u64().expect("cycles");
    let expected = cycles.div_ceil(20);
    for topic in ["/tf", "/plant/state"] {
        let decoded = report["decoded"][topic].as_u64().unwrap_or(0);
        assert!(
            decoded * 10 >= expected * 9,
            "{topic}: {decoded} of the {expected} messages of a {cycles}-cycle run decoded (at least 90 % wanted): {said}"
        );
    }
    eprintln!("live: {said}");
}

#[test]
fn a_taken_foxglove_port_stops_the_run_before_any_process_starts() {
    let _guard = serial();
    let out = scratch_dir("foxglove_port_taken");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let run = serving_foxglove(&["--lockstep", "--duration-s", "1"], port, &out);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&format!("--foxglove 127.0.0.1:{port}: cannot serve")), "{stderr}");
    assert!(!out.join("pair0/telemetry.csv").exists(), "a process ran although the port was taken");
    // And what --foxglove does not go with is refused before anything starts.
    let refused = launcher()
        .args(["scenarios/s1.toml", "--lockstep", "--no-mcap", "--foxglove", "--out"])
        .arg(out.join("no-mcap"))
        .output()
        .expect("run the launcher");
    assert_eq!(refused.status.code(), Some(2), "{}", String::from_utf8_lossy(&refused.stderr));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--no-mcap"));
    drop(taken);
}

#[test]
fn a_run_without_mcap_can_be_exported_afterwards() {
    let _guard = serial();
    let out = scratch_dir("mcap_exported_afterwards");
    lockstep_s1(&out, "2", &["--no-mcap"]);
    let dir = out.join("pair0");
    assert!(!dir.join("run.mcap").exists(), "--no-mcap wrote run.mcap");

    let export = launcher().arg("--export-mcap").arg(&dir).output().expect("run launch --export-mcap");
    let stderr = String::from_utf8_lossy(&export.stderr);
    assert_eq!(export.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("wrote") && stderr.contains("lockstep mode"), "{stderr}");
    assert!(!dir.join("run.mcap.partial").exists(), "the temporary file was left behind");
    let line = check_mcap(&dir, Expect::Whole);
    assert!(line.contains("/plant/state 2000") && line.contains("/controller/step 2000"), "{line}");
    assert!(line.contains("time base simulated") && line.contains("6 attachment(s)"), "{line}");

    // The pair's name comes from summary.json, as the launcher would have written it.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let pair = summary["pair"].as_str().expect("pair name");
    assert!(stderr.contains(&format!("pair {pair},")), "{stderr}");

    // A second export would replace the first: refused, and the file is left as it was.
    let before = std::fs::read(dir.join("run.mcap")).unwrap();
    let again = launcher().arg("--export-mcap").arg(&dir).output().expect("run launch --export-mcap");
    let again_err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{again_err}");
    assert!(again_err.contains("already exists; remove it"), "{again_err}");
    assert_eq!(std::fs::read(dir.join("run.mcap")).unwrap(), before);

    // Another law than the run's: refused, naming both.
    std::fs::remove_file(dir.join("run.mcap")).unwrap();
    let wrong = launcher().arg("--export-mcap").arg(&dir).arg("scenarios/s5.toml").output().expect("run launch");
    let wrong_err = String::from_utf8_lossy(&wrong.stderr);
    assert_eq!(wrong.status.code(), Some(2), "{wrong_err}");
    assert!(wrong_err.contains("traditional_ppc") && wrong_err.contains("ran ptppc"), "{wrong_err}");
    assert!(!dir.join("run.mcap").exists(), "a refused export wrote run.mcap");
}

#[test]
fn exporting_a_folder_that_is_not_a_run_folder_is_refused_with_exit_2() {
    let _guard = serial();
    let out = scratch_dir("mcap_export_refused");
    let missing = out.join("no-such-run");
    let refused = launcher().arg("--export-mcap").arg(&missing).output().expect("run launch --export-mcap");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no-such-run") && stderr.contains("No such file or directory"), "{stderr}");

    // A folder without the plant's records names what is missing, and nothing is written.
    let empty = out.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("controller.csv"), "cycle\n").unwrap();
    let refused = launcher().arg("--export-mcap").arg(&empty).output().expect("run launch --export-mcap");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("telemetry.csv, timing.csv, plant_stats.json missing"), "{stderr}");
    assert!(!empty.join("run.mcap").exists());

    // The options of a run do not go with it.
    let mixed = launcher().arg("--export-mcap").arg(&empty).arg("--lockstep").output().expect("run launch");
    assert_eq!(mixed.status.code(), Some(2), "{}", String::from_utf8_lossy(&mixed.stderr));
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("cannot be used with"));
}
