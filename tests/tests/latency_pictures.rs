//! Pictures of latency: every real-time run draws `latency.png` (the HdrHistogram percentile
//! distribution of its latencies), and `compare` draws several runs on one such plot with a table.
//!
//! The runs share the machine's two cores, so they run one at a time (a process-wide lock);
//! nothing here asserts on time.

use bench::latency_plot::PICTURE_SIZE;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use tests::{binary, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Runs a short S1 with `args` into `out`, making sure the process binaries exist first.
fn launch(args: &[&str], out: &Path) -> Output {
    binary("plant", "plant");
    binary("controller", "controller");
    let output = Command::new(binary("bench", "launch"))
        // The binaries are already built for this test run; the launcher need not call cargo.
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .args(["--duration-s", "2", "--no-mcap", "--no-progress"])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run the launcher");
    assert!(
        output.status.success(),
        "launcher failed:\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn compare(args: &[&Path], extra: &[&str]) -> Output {
    Command::new(binary("bench", "compare")).args(args).args(extra).output().expect("run compare")
}

/// Decodes the whole PNG at `path` (every chunk's CRC and the image data) and returns its size.
fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(file).read_info().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut pixels = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut pixels).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // A blank picture would decode too: the curves and text must have put some non-white pixels.
    assert!(pixels[..frame.buffer_size()].iter().any(|b| *b < 200), "{} is blank", path.display());
    (frame.width, frame.height)
}

#[test]
fn every_real_time_run_draws_latency_png_and_compare_draws_three_wait_strategies_with_a_row_each() {
    let _guard = serial();
    let runs: Vec<(&str, PathBuf, Vec<&str>)> = vec![
        ("default", scratch_dir("latency_pictures_default"), vec![]),
        ("busy-poll", scratch_dir("latency_pictures_busy_poll"), vec!["--wait", "busy-poll"]),
        ("event", scratch_dir("latency_pictures_event"), vec!["--wait", "event"]),
    ];
    for (wait, out, args) in &runs {
        let mut args = args.clone();
        args.push("--no-baseline");
        let output = launch(&args, out);
        let png = out.join("pair0/latency.png");
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(stdout.contains(&format!("latency plot: {}", png.display())), "{wait}: {stdout}");
        assert_eq!(png_size(&png), PICTURE_SIZE, "{wait}");
    }

    // One launcher folder (its pair0 is used, and compare says so) and two pair folders.
    let picture = scratch_dir("latency_pictures_compare").join("three.png");
    let dirs = [runs[0].1.clone(), runs[1].1.join("pair0"), runs[2].1.join("pair0")];
    let dir_refs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    let output = compare(&dir_refs, &["--out", picture.to_str().unwrap()]);
    let (stdout, stderr) = (String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "compare failed:\nstdout:\n{stdout}\nstderr:\n{stderr}");
    assert!(stderr.contains("is a launcher folder: using its pair0"), "{stderr}");
    assert_eq!(png_size(&picture), PICTURE_SIZE);
    let lines: Vec<&str> = stdout.lines().collect();
    let header = lines.iter().position(|l| l.starts_with("run ")).unwrap_or_else(|| panic!("no table: {stdout}"));
    assert!(lines[header].contains("rt p99.9") && lines[header].contains("misses by cause"), "{stdout}");
    let rows: Vec<&str> = lines[header + 1..].iter().take_while(|l| !l.starts_with("picture:")).copied().collect();
    assert_eq!(rows.len(), 3, "one row per run:\n{stdout}");
    assert!(rows[1].contains("busy-poll") && rows[2].contains("event"), "rows in argument order:\n{stdout}");
    assert!(rows.iter().all(|r| r.contains("µs") && r.contains("plant: ")), "{stdout}");
}

#[test]
fn a_lockstep_run_draws_no_latency_png() {
    let _guard = serial();
    let out = scratch_dir("latency_pictures_lockstep");
    let output = launch(&["--lockstep"], &out);
    // The histograms are there: the picture is left out for lockstep, not lost to an error.
    assert!(out.join("pair0/round_trip.hgrm").is_file());
    assert!(!out.join("pair0/latency.png").exists());
    assert!(!String::from_utf8_lossy(&output.stdout).contains("latency plot:"));
}

#[test]
fn compare_refuses_a_folder_that_is_not_a_run_folder_with_status_2() {
    let dir = scratch_dir("latency_pictures_not_a_run");
    std::fs::write(dir.join("notes.txt"), "not a run").unwrap();
    let picture = dir.join("never.png");
    let output = compare(&[&dir], &["--out", picture.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("is not a run folder") && stderr.contains("pair0"), "{stderr}");
    assert!(!picture.exists(), "nothing is drawn for a refused folder");
}
