//! Records that survive what goes wrong: a killed plant, a full disk. The real binaries run; the
//! records are written while the loop runs by a writer thread, so what a failure leaves behind is
//! checked here file by file.
//!
//! These tests share the machine's two cores, so they run one at a time; none asserts on time.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;
use tests::{binary, scratch_dir, unprivileged, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn s1() -> PathBuf {
    workspace_root().join("scenarios/s1.toml")
}

/// Starts a real-time pair of `seconds` writing into `dir`.
fn spawn_pair(pair: &str, seconds: &str, dir: &Path) -> (Child, Child) {
    let scenario = s1();
    let common = ["--scenario", scenario.to_str().unwrap(), "--pair", pair, "--no-rt", "--out"];
    let controller = Command::new(binary("controller", "controller"))
        .arg("run")
        .args(common)
        .arg(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let plant = Command::new(binary("plant", "plant"))
        .args(common)
        .arg(dir)
        .args(["--duration-s", seconds])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (plant, controller)
}

/// Checks that `path` is a CSV file of whole rows, each with as many numeric cells as its
/// header; returns the number of rows.
fn whole_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{}: the last row is cut", path.display());
    let mut lines = text.lines();
    let columns = lines.next().expect("a header").split(',').count();
    let mut rows = 0;
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), columns, "{} row {}: {line}", path.display(), i + 1);
        for cell in cells {
            cell.parse::<f64>()
                .unwrap_or_else(|_| panic!("{} row {}: {cell:?} is not a number", path.display(), i + 1));
        }
        rows += 1;
    }
    rows
}

#[test]
fn killing_the_plant_at_3_s_of_a_10_s_run_leaves_at_least_2_s_of_telemetry_that_parses() {
    let _guard = serial();
    let dir = scratch_dir("plant_killed_at_3_s");
    let (mut plant, controller) = spawn_pair(&format!("killed-{}", std::process::id()), "10", &dir);
    std::thread::sleep(Duration::from_secs(3));
    plant.kill().unwrap();
    plant.wait().unwrap();
    let controller = controller.wait_with_output().unwrap();

    let telemetry = whole_rows(&dir.join("telemetry.csv"));
    let timing = whole_rows(&dir.join("timing.csv"));
    assert!(telemetry >= 2000, "only {telemetry} cycles of telemetry survived a SIGKILL at 3 s");
    assert!(timing >= 2000, "only {timing} cycles of timing survived");
    // Each row is one cycle in order: t = k·h.
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap();
    for (k, line) in text.lines().skip(1).enumerate() {
        let t: f64 = line.split(',').next().unwrap().parse().unwrap();
        assert_eq!(t, k as f64 * 1e-3, "row {k} is not cycle {k}");
    }
    // The stats file says the plant never finished, rather than failing to parse.
    let err = pair_runtime::process::stats::read_json::<pair_runtime::process::stats::PlantStats>(
        &dir.join("plant_stats.json"),
    )
    .unwrap_err();
    assert!(err.to_string().contains("its process never finished it"), "{err}");
    // The controller saw its plant die and wrote everything it had logged.
    assert_eq!(controller.status.code(), Some(3), "{}", String::from_utf8_lossy(&controller.stderr));
    let stats: pair_runtime::process::stats::ControllerStats =
        pair_runtime::process::stats::read_json(&dir.join("controller_stats.json")).unwrap();
    assert_eq!(whole_rows(&dir.join("controller.csv")) as u64, stats.logged);
    assert!(stats.records.iter().all(|r| r.is_complete()), "{:?}", stats.records);
}

/// A tmpfs of `size` mounted on `dir` for the life of the value (root only).
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> Result<Self, String> {
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .map_err(|e| e.to_string())?;
        if out.status.success() { Ok(Self(dir.to_owned())) } else { Err(String::from_utf8_lossy(&out.stderr).into()) }
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_is_reported_when_it_happens_the_loop_finishes_and_the_summary_names_the_incomplete_records() {
    let _guard = serial();
    if !unprivileged::is_root() {
        eprintln!("skipped: mounting a small tmpfs needs root");
        return;
    }
    let mount_point = scratch_dir("full_disk");
    let _disk = match SmallDisk::mount(&mount_point, "2m") {
        Ok(disk) => disk,
        Err(e) => {
            eprintln!("skipped: cannot mount a tmpfs here: {e}");
            return;
        }
    };
    binary("plant", "plant");
    binary("controller", "controller");
    let out = mount_point.join("run");
    // Real time, 5 s: 2 MiB fills after about one second of records.
    let mut launch = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(s1())
        .args(["--duration-s", "5", "--no-rt", "--no-progress", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = launch.stdout.take().unwrap();
    let stdout = std::thread::spawn(move || std::io::read_to_string(stdout).unwrap());
    let stderr: Vec<String> = BufReader::new(launch.stderr.take().unwrap()).lines().map_while(Result::ok).collect();
    let status = launch.wait().unwrap();
    let stdout = stdout.join().unwrap();
    let all_stderr = stderr.join("\n");

    // Reported the moment it happened: the writer's line comes before the plant's last line.
    let failed_at = stderr.iter().position(|l| l.contains("error: writing") && l.contains("No space left on device"));
    let finished_at = stderr.iter().position(|l| l.contains("Completed after 5000 cycles"));
    let (Some(failed_at), Some(finished_at)) = (failed_at, finished_at) else {
        panic!("no report of the full disk, or the loop did not finish its cycles:\n{all_stderr}");
    };
    assert!(failed_at < finished_at, "the full disk was reported only at the end:\n{all_stderr}");
    assert!(stderr[failed_at].contains("the loop goes on"), "{}", stderr[failed_at]);
    // The summary says which records are incomplete, and the run is not called a success.
    assert!(stdout.contains("5000 of 5000 cycles"), "{stdout}");
    assert!(stdout.contains("records incomplete: ") && stdout.contains("rows written (No space left"), "{stdout}");
    assert_eq!(status.code(), Some(1), "{stdout}\n{all_stderr}");
    // The stats files had their room reserved, so they are complete and name the short files.
    let plant: pair_runtime::process::stats::PlantStats =
        pair_runtime::process::stats::read_json(&out.join("pair0/plant_stats.json")).unwrap();
    assert_eq!(plant.cycles, 5000);
    let short: Vec<_> = plant.records.iter().filter(|r| !r.is_complete()).collect();
    assert!(!short.is_empty(), "{:?}", plant.records);
    // Each short file ends at a whole row, and holds exactly the rows its report says.
    for report in short {
        let rows = whole_rows(&out.join("pair0").join(&report.file));
        assert_eq!(rows as u64, report.rows_written, "{report:?}");
        assert!(report.rows_written < report.rows_recorded, "{report:?}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("pair0/summary.json")).unwrap()).unwrap();
    assert!(!summary["incomplete_records"].as_array().unwrap().is_empty(), "{summary:#}");
}

#[test]
fn a_plant_error_mid_run_keeps_the_records_before_it_and_the_summary_says_failed() {
    let _guard = serial();
    // A base of 0.05 kg m² under the largest attitude gains allowed (1e5) is a stiff system that
    // RK4 at 1 ms cannot integrate: the state goes non-finite after a few cycles.
    let dir = scratch_dir("plant_error_mid_run");
    let urdf = std::fs::read_to_string(workspace_root().join("models/space_arm.urdf")).unwrap();
    let base = r#"<inertia ixx="30.0" ixy="0" ixz="0" iyy="30.0" iyz="0" izz="30.0"/>"#;
    assert!(urdf.contains(base));
    std::fs::write(
        dir.join("arm.urdf"),
        urdf.replace(base, r#"<inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>"#),
    )
    .unwrap();
    let s1 = std::fs::read_to_string(s1()).unwrap();
    let model_line = s1.lines().find(|l| l.starts_with("model = ")).unwrap();
    let scenario = s1.replace(model_line, "model = \"arm.urdf\"\nbase_kp_nm_per_rad = 1e5\nbase_kd_nms_per_rad = 1e5");
    std::fs::write(dir.join("stiff.toml"), scenario).unwrap();
    binary("plant", "plant");
    binary("controller", "controller");
    let out = dir.join("run");
    let output = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .arg(dir.join("stiff.toml"))
        .args(["--lockstep", "--duration-s", "5", "--no-progress", "--no-mcap", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert_eq!(output.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stderr.contains("produced a non-finite state"), "{stderr}");
    let plant: pair_runtime::process::stats::PlantStats =
        pair_runtime::process::stats::read_json(&out.join("pair0/plant_stats.json")).unwrap();
    assert_eq!(plant.ending, pair_runtime::process::stats::PlantEnding::Failed);
    assert!(plant.cycles > 0 && plant.cycles < 5000, "{plant:?}");
    // Every cycle before the failure is on disk, and the summary says how the run ended.
    assert_eq!(whole_rows(&out.join("pair0/telemetry.csv")) as u64, plant.cycles);
    assert!(
        stdout.contains(&format!("{} of 5000 cycles", plant.cycles)) && stdout.contains("plant Failed"),
        "{stdout}"
    );
}
