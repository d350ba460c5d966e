//! The `sweep` command end to end, through the real pair: a 3 × 3 sweep of S5 in lockstep, its
//! rows against single `launch --lockstep` runs of two of its points, an interrupted sweep that
//! resumes without redoing its finished points, and the same sweep planned, run by a plain shell
//! loop and collected.
//!
//! Each point runs 2 s of simulated time (a third, single-valued axis sets `run.duration_s`), so
//! that the debug build's three sweeps of 9 points take seconds; the rows' after-T columns are
//! then NaN and `holds` is `no`, which is the same in every route and is what is compared.

use paper::sweep::point_result::PointResult;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};
use tests::{binary, scratch_dir, workspace_root};

/// The grid: β × α^∞ of S5, 3 × 3, and the run shortened to 2 s.
const SETS: [&str; 3] = [
    "controller.traditional_ppc.decay_rate_per_s=0.1:1:3:log",
    "controller.funnel_x.steady=0.05,0.1,0.2",
    "run.duration_s=2",
];

fn sweep_command(out: &Path) -> Command {
    let mut cmd = Command::new(binary("paper", "sweep"));
    cmd.env_remove("CARGO");
    binary("bench", "launch");
    cmd.current_dir(workspace_root()).arg("scenarios/s5.toml");
    for s in SETS {
        cmd.args(["--set", s]);
    }
    cmd.arg("--out").arg(out).args(["--no-progress", "--jobs", "1"]);
    cmd
}

fn run_ok(cmd: &mut Command, what: &str) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{what} failed ({}):\n{text}", out.status);
    text
}

/// `sweep.csv` without its `run_time_s` column (the loop's wall time, the one column that
/// differs between two runs of a point).
fn without_run_time(path: &Path) -> Vec<Vec<String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(str::to_owned).collect();
    let skip = header.iter().position(|h| h == "run_time_s").expect("a run_time_s column");
    let mut rows = vec![header.clone()];
    for r in reader.records() {
        rows.push(r.unwrap().iter().enumerate().filter(|(i, _)| *i != skip).map(|(_, c)| c.to_owned()).collect());
    }
    rows.iter_mut().for_each(|r| {
        if r.len() == header.len() {
            r.remove(skip);
        }
    });
    rows
}

/// A summary without what depends on timing or on the pair's name.
fn deterministic(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    for key in [
        "pair",
        "latency_ns",
        "loop_wall_s",
        "plant_cpu_fraction",
        "controller_cpu_fraction",
        "plant_realtime",
        "controller_realtime",
        // Its compute maximum is a time measured in the run.
        "miss_causes",
        // Where the processes ran: a sweep's points that share CPUs run unpinned and yield while
        // they wait, a single run pinned spins; what is computed is the same.
        "wait",
    ] {
        assert!(o.remove(key).is_some(), "{} has no {key}", path.display());
    }
    v
}

fn mtime(path: &Path) -> SystemTime {
    std::fs::metadata(path).and_then(|m| m.modified()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_3x3_sweep_matches_single_lockstep_runs_of_its_points() {
    let dir = scratch_dir("sweep_direct");
    let text = run_ok(&mut sweep_command(&dir), "the sweep");
    assert!(text.contains("9 points run"), "{text}");
    let rows = without_run_time(&dir.join("sweep.csv"));
    assert_eq!(rows.len(), 10, "a header and 9 rows");
    let names: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(names, ["p0001", "p0002", "p0003", "p0004", "p0005", "p0006", "p0007", "p0008", "p0009"]);
    // The point values, first key slowest.
    assert_eq!((rows[1][1].as_str(), rows[1][2].as_str()), ("0.1", "0.05"));
    assert_eq!((rows[9][1].as_str(), rows[9][2].as_str()), ("1", "0.2"));
    assert!(dir.join("heatmap_holds.png").exists(), "two swept keys give heat maps");
    // A finished point keeps its summary and stats, not its per-cycle records.
    let mut kept: Vec<String> = std::fs::read_dir(dir.join("runs/p0001/pair0"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    kept.sort();
    assert_eq!(kept, ["controller_stats.json", "plant_stats.json", "summary.json"]);
    // With --jobs 1 and two CPUs or more, the point has two CPUs of its own and is pinned there.
    if std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2 {
        let log = std::fs::read_to_string(dir.join("runs/p0001.log")).unwrap();
        for process in ["plant", "controller"] {
            let line = log
                .lines()
                .find(|l| l.starts_with(process) && l.contains("pinning"))
                .unwrap_or_else(|| panic!("{log}"));
            assert!(line.contains("pinning cpu "), "{line}");
        }
    }
    // 2 s runs end before T: nothing is known after T, and the table says so.
    let after_t = rows[0].iter().position(|h| h == "worst_q_err_after_t").unwrap();
    assert!(rows[1..].iter().all(|r| r[after_t] == "NaN" && r[4] == "no"), "{rows:?}");

    for point in ["p0001", "p0009"] {
        let single = scratch_dir(&format!("sweep_single_{point}"));
        let mut launch = Command::new(binary("bench", "launch"));
        launch.env_remove("CARGO");
        launch.current_dir(&dir).arg(format!("points/{point}.toml")).args(["--lockstep", "--no-progress", "--out"]);
        run_ok(launch.arg(&single), "a single lockstep run");
        assert_eq!(
            deterministic(&single.join("pair0/summary.json")),
            deterministic(&dir.join(format!("runs/{point}/pair0/summary.json"))),
            "{point}: the sweep's summary and the single run's"
        );
        // The row computed from the single run is the sweep's row.
        let scenario = controller::ControllerScenario::from_file(&dir.join(format!("points/{point}.toml"))).unwrap();
        let mut cells = PointResult::read(&single.join("pair0"), &scenario).unwrap().cells();
        let run_time = paper::sweep::point_result::RESULT_COLUMNS.iter().position(|c| *c == "run_time_s").unwrap();
        cells.remove(run_time);
        let row = rows.iter().find(|r| r[0] == point).unwrap();
        assert_eq!(&row[1 + SETS.len()..], &cells[..], "{point}: sweep.csv against the single run");
    }
}

#[test]
fn a_killed_sweep_resumes_without_redoing_finished_points() {
    let reference = scratch_dir("sweep_resume_reference");
    run_ok(&mut sweep_command(&reference), "the reference sweep");
    let dir = scratch_dir("sweep_resume");
    let mut child = sweep_command(&dir).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    // Killed (SIGKILL, nothing to clean up) once at least two points are on record.
    let table = dir.join("sweep.csv");
    let started = Instant::now();
    loop {
        let rows = std::fs::read_to_string(&table).map_or(0, |t| t.lines().count().saturating_sub(1));
        if rows >= 2 {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended before it could be killed");
        assert!(started.elapsed() < Duration::from_secs(300), "no two points finished in 5 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done: Vec<String> = std::fs::read_to_string(&table)
        .unwrap()
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next().map(str::to_owned))
        .collect();
    assert!(done.len() >= 2 && done.len() < 9, "{done:?}");
    let before: Vec<(String, SystemTime)> =
        done.iter().map(|p| (p.clone(), mtime(&dir.join(format!("runs/{p}/pair0/summary.json"))))).collect();

    let text = run_ok(&mut sweep_command(&dir), "the resumed sweep");
    assert!(text.contains(&format!("resumed: {} of 9 points were already in sweep.csv", done.len())), "{text}");
    assert!(text.contains(&format!("{} points run", 9 - done.len())), "{text}");
    for (point, t) in before {
        assert_eq!(mtime(&dir.join(format!("runs/{point}/pair0/summary.json"))), t, "{point} was run again");
    }
    assert_eq!(without_run_time(&table), without_run_time(&reference.join("sweep.csv")));
}

/// `sweep` of the test grid from the workspace root with `extra` options, for `--plan`.
fn plan_command(extra: &[&str]) -> Command {
    let mut plan = Command::new(binary("paper", "sweep"));
    plan.env_remove("CARGO");
    plan.current_dir(workspace_root()).arg("scenarios/s5.toml").args(extra);
    SETS.iter().for_each(|s| {
        plan.args(["--set", s]);
    });
    plan
}

#[test]
fn plan_a_shell_loop_and_collect_give_the_direct_sweeps_table() {
    let direct = scratch_dir("sweep_plan_direct");
    run_ok(&mut sweep_command(&direct), "the direct sweep");
    let planned = scratch_dir("sweep_plan");
    std::fs::remove_dir_all(&planned).unwrap();
    run_ok(plan_command(&[]).arg("--plan").arg(&planned), "sweep --plan");
    let commands = std::fs::read_to_string(planned.join("commands.txt")).unwrap();
    assert_eq!(commands.lines().count(), 9, "{commands}");
    // A point whose records are dropped writes no telemetry.csv in the first place, and its
    // controller's log in binary rows.
    assert!(commands.lines().all(|l| l.contains(" --no-telemetry --f64-log ")), "{commands}");
    // A plain shell loop, from the sweep's folder, as a batch scheduler would run the lines.
    let mut shell = Command::new("sh");
    shell.env_remove("CARGO");
    shell
        .current_dir(&planned)
        .args(["-c", "while IFS= read -r line; do sh -c \"$line\" || exit 1; done < commands.txt"]);
    run_ok(&mut shell, "the commands");
    // Each line finished its point as the direct sweep does: its row kept, its records dropped.
    for point in ["p0001", "p0009"] {
        let run = planned.join("runs").join(point);
        assert!(run.join("row.csv").is_file(), "{point} left no row.csv");
        assert!(run.join("pair0/summary.json").is_file(), "{point} lost its summary");
        for record in ["telemetry.csv", "controller.csv", "controller.f64", "timing.csv", "controller_timing.csv"] {
            assert!(!run.join("pair0").join(record).exists(), "{point} kept {record}");
        }
    }
    let mut collect = Command::new(binary("paper", "sweep"));
    collect.env_remove("CARGO");
    let text = run_ok(collect.arg("--collect").arg(&planned), "sweep --collect");
    assert!(text.contains("9 of 9 points collected"), "{text}");
    assert_eq!(without_run_time(&planned.join("sweep.csv")), without_run_time(&direct.join("sweep.csv")));

    // A point of another name is refused, naming the plan's points.
    let mut wrong = Command::new(binary("paper", "sweep"));
    let out = wrong.env_remove("CARGO").arg("--finish-point").arg(&planned).arg("p0010").output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("has no point \"p0010\": its points are p0001 to p0009"), "{stderr}");

    // With --keep-runs the lines only launch, and --collect computes the rows from the records.
    let kept = scratch_dir("sweep_plan_kept");
    std::fs::remove_dir_all(&kept).unwrap();
    run_ok(plan_command(&["--keep-runs"]).arg("--plan").arg(&kept), "sweep --plan --keep-runs");
    let commands = std::fs::read_to_string(kept.join("commands.txt")).unwrap();
    assert!(!commands.contains("--finish-point"), "{commands}");
    let first = commands.lines().next().unwrap().to_owned();
    let mut one = Command::new("sh");
    run_ok(one.env_remove("CARGO").current_dir(&kept).args(["-c", &first]), "one kept line");
    assert!(kept.join("runs/p0001/pair0/controller.csv").is_file());
    assert!(!commands.contains("--no-telemetry"), "kept runs keep every record: {commands}");
    assert!(!commands.contains("--f64-log"), "kept runs keep controller.csv: {commands}");
    assert!(kept.join("runs/p0001/pair0/telemetry.csv").is_file());
    let mut collect = Command::new(binary("paper", "sweep"));
    let out = collect.env_remove("CARGO").arg("--collect").arg(&kept).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("1 of 9 points collected"), "{text}");
    let rows = without_run_time(&kept.join("sweep.csv"));
    assert_eq!(rows[1], without_run_time(&direct.join("sweep.csv"))[1]);
}

#[test]
fn bad_sweeps_are_refused_before_any_point_runs() {
    let dir = scratch_dir("sweep_refused");
    let refused = |sets: &[&str], expect: &str| {
        let out_dir: PathBuf = dir.join(expect.replace(' ', "_"));
        let mut cmd = Command::new(binary("paper", "sweep"));
        cmd.env_remove("CARGO");
        cmd.current_dir(workspace_root()).arg("scenarios/s5.toml");
        sets.iter().for_each(|s| {
            cmd.args(["--set", s]);
        });
        let out = cmd.arg("--out").arg(&out_dir).arg("--no-progress").output().unwrap();
        let text = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{sets:?}: {text}");
        assert!(text.contains(expect), "{sets:?}: {text}");
        assert!(!out_dir.join("runs").exists(), "{sets:?}: nothing may run");
    };
    refused(&["controller.funnel_x.stedy=0.1,0.2"], "does not set this key");
    refused(&["controller.funnel_x.steady=0:1:0"], "allowed 1 to 1000");
    refused(&["run.period_s=1e-7,1e-3"], "is refused");
    refused(&["controller.law=1"], "only numbers");
    refused(&[], "nothing to sweep");
}

/// A copy of S5 in `dir` named `name`, its model the file `model` (absolute), with `edit`
/// (`(from, to)`) applied to its text.
fn scenario_copy(dir: &Path, name: &str, model: &Path, edit: Option<(&str, &str)>) -> PathBuf {
    let mut text = std::fs::read_to_string(workspace_root().join("scenarios/s5.toml")).unwrap();
    let relative = "model = \"../models/space_arm.urdf\"";
    assert!(text.contains(relative), "S5 names its model as {relative}");
    text = text.replace(relative, &format!("model = {:?}", model.display().to_string()));
    if let Some((from, to)) = edit {
        assert!(text.contains(from), "S5 has {from:?}");
        text = text.replace(from, to);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `sweep SCENARIO --set … --out OUT --no-progress --jobs 1`, from the workspace root.
fn sweep_of(scenario: &Path, sets: &[&str], out: &Path) -> Command {
    let mut cmd = Command::new(binary("paper", "sweep"));
    cmd.env_remove("CARGO");
    binary("bench", "launch");
    cmd.current_dir(workspace_root()).arg(scenario);
    sets.iter().for_each(|s| {
        cmd.args(["--set", s]);
    });
    cmd.arg("--out").arg(out).args(["--no-progress", "--jobs", "1"]);
    cmd
}

/// Every file under `dir` but the run folders and `sweep.csv` (what only the running sweep
/// writes as its points finish), with its bytes and modification time.
fn plan_files(dir: &Path) -> Vec<(PathBuf, Vec<u8>, SystemTime)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap().flatten() {
            let path = entry.path();
            if path == dir.join("runs") || path == dir.join("sweep.csv") {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push((path.clone(), std::fs::read(&path).unwrap(), mtime(&path)));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_second_sweep_on_a_folder_is_refused_before_it_writes() {
    let dir = scratch_dir("sweep_concurrent");
    let model = workspace_root().join("models/space_arm.urdf");
    let a = scenario_copy(&dir, "A.toml", &model, None);
    let b = scenario_copy(&dir, "B.toml", &model, Some(("xi = 0.6 ", "xi = 0.65 ")));
    let out = dir.join("sweep");
    // Enough points that the first sweep is still running when the second starts.
    let sets = ["controller.funnel_x.steady=0.05,0.1,0.15,0.2,0.25,0.3", "run.duration_s=3"];
    let mut first = sweep_of(&a, &sets, &out).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let started = Instant::now();
    // Its plan is written and its lock records it.
    while !(out.join("sweep.json").exists() && out.join("commands.txt").exists())
        || std::fs::read_to_string(out.join("sweep.lock")).map_or(true, |t| !t.ends_with('\n'))
    {
        assert!(first.try_wait().unwrap().is_none(), "the first sweep ended before its plan was seen");
        assert!(started.elapsed() < Duration::from_secs(60), "the first sweep wrote no plan in 60 s");
        std::thread::sleep(Duration::from_millis(10));
    }
    let before = plan_files(&out);
    let second = sweep_of(&b, &sets, &out).output().unwrap();
    let still_running = first.try_wait().unwrap().is_none();
    // Interrupted as Ctrl-C would (its launchers get the signal and their points are left out).
    // SAFETY: kill(2) on our own child's pid, not yet reaped.
    unsafe { libc::kill(first.id() as libc::pid_t, libc::SIGINT) };
    first.wait().unwrap();
    let text = String::from_utf8_lossy(&second.stderr).to_string();
    assert!(still_running, "the first sweep ended before the second was refused; the test needs more points");
    assert_eq!(second.status.code(), Some(2), "{text}");
    assert!(text.contains(&format!("in use by the sweep with pid {}", first.id())), "{text}");
    assert!(String::from_utf8_lossy(&second.stdout).trim().is_empty(), "the second sweep reported runs");
    assert_eq!(plan_files(&out), before, "the second sweep changed the first one's plan");
    let json = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    assert!(json.contains("A.toml") && !json.contains("B.toml"), "{json}");
}

#[test]
fn a_resume_with_another_scenario_or_model_is_refused() {
    let dir = scratch_dir("sweep_resume_other_scenario");
    let model = dir.join("arm.urdf");
    std::fs::copy(workspace_root().join("models/space_arm.urdf"), &model).unwrap();
    let a = scenario_copy(&dir, "A.toml", &model, None);
    let b = scenario_copy(&dir, "B.toml", &model, Some(("xi = 0.6 ", "xi = 0.65 ")));
    let out = dir.join("sweep");
    let sets = ["controller.funnel_x.steady=0.1", "run.duration_s=0.5"];
    run_ok(&mut sweep_of(&a, &sets, &out), "the first sweep");
    let table = std::fs::read(out.join("sweep.csv")).unwrap();
    let refused = |cmd: &mut Command, expect: &[&str]| {
        let done = cmd.output().unwrap();
        let text = String::from_utf8_lossy(&done.stderr).to_string();
        assert_eq!(done.status.code(), Some(2), "{text}");
        expect.iter().for_each(|e| assert!(text.contains(e), "{e:?} not in: {text}"));
        assert_eq!(std::fs::read(out.join("sweep.csv")).unwrap(), table, "the refused sweep changed sweep.csv");
    };
    refused(&mut sweep_of(&b, &sets, &out), &["made from scenario", "A.toml", "B.toml", "differs"]);
    // The same content under another name is the same sweep.
    let c = dir.join("C.toml");
    std::fs::copy(&a, &c).unwrap();
    let text = run_ok(&mut sweep_of(&c, &sets, &out), "the same scenario under another name");
    assert!(text.contains("resumed: 1 of 1 points"), "{text}");
    // The model edited (a comment only) since: another model.
    let mut urdf = std::fs::read_to_string(&model).unwrap();
    urdf.push_str("<!-- edited -->\n");
    std::fs::write(&model, urdf).unwrap();
    refused(&mut sweep_of(&a, &sets, &out), &["made with model", "arm.urdf", "differs"]);
    // The sweep.json of the last sweep that ran there (C.toml, A's content), with its hashes.
    let json = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    assert!(
        json.contains("C.toml") && !json.contains("B.toml") && json.contains("\"scenario_hash\": \"fnv1a64:"),
        "{json}"
    );
}

#[test]
fn a_scenario_that_is_dev_zero_or_a_fifo_is_refused_at_once() {
    let dir = scratch_dir("sweep_unbounded_scenario");
    let fifo = dir.join("scenario.fifo");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) on a NUL-terminated path that outlives the call.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo {}", fifo.display());
    for (scenario, kind) in [(Path::new("/dev/zero"), "a character device"), (fifo.as_path(), "a FIFO")] {
        let out = dir.join(format!("out-{}", scenario.file_name().unwrap().to_string_lossy()));
        let started = Instant::now();
        let mut child = sweep_of(scenario, &["controller.xi=0.6,0.7"], &out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Before the fix /dev/zero was read until memory ran out and the FIFO blocked forever.
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if started.elapsed() > Duration::from_secs(5) {
                child.kill().unwrap();
                child.wait().unwrap();
                panic!("{}: the sweep was still reading after 5 s", scenario.display());
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let mut text = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut text).unwrap();
        assert_eq!(status.code(), Some(2), "{text}");
        assert!(text.contains(&format!("is {kind}")) && text.contains("not a regular file"), "{text}");
        assert!(text.contains("at most 1048576 bytes"), "{text}");
        assert!(!out.exists(), "{}: the refused sweep made its folder", scenario.display());
    }
}

#[test]
fn a_relative_launcher_is_written_absolute_and_runs_from_the_plan_folder() {
    let dir = scratch_dir("sweep_relative_launcher");
    let launch = binary("bench", "launch");
    let bin_dir = launch.parent().unwrap();
    let scenario = scenario_copy(&dir, "s.toml", &workspace_root().join("models/space_arm.urdf"), None);
    let sets = ["controller.funnel_x.steady=0.1", "run.duration_s=0.5"];
    // From the binaries' folder, the launcher given relative to it.
    let sweep_here = |mode: &str, out: &Path, launcher: &str| {
        let mut cmd = Command::new(binary("paper", "sweep"));
        cmd.env_remove("CARGO");
        cmd.current_dir(bin_dir).arg(&scenario);
        sets.iter().for_each(|s| {
            cmd.args(["--set", s]);
        });
        cmd.arg(mode).arg(out).args(["--launcher", launcher]);
        cmd
    };
    let planned = dir.join("plan");
    run_ok(&mut sweep_here("--plan", &planned, "./launch"), "sweep --plan --launcher ./launch");
    let commands = std::fs::read_to_string(planned.join("commands.txt")).unwrap();
    let first_word = commands.split_whitespace().next().unwrap();
    assert_eq!(Path::new(first_word), launch.canonicalize().unwrap(), "{commands}");
    let mut shell = Command::new("sh");
    shell.env_remove("CARGO");
    run_ok(shell.current_dir(&planned).arg("commands.txt"), "sh commands.txt from the plan's folder");
    assert!(planned.join("runs/p0001/pair0/summary.json").exists(), "the planned point did not run");
    // The direct sweep runs its points from its folder too.
    let direct = dir.join("direct");
    let text = run_ok(&mut sweep_here("--out", &direct, "./launch"), "sweep --out --launcher ./launch");
    assert!(text.contains("1 points run"), "{text}");
    // A launcher that is not there is refused before anything is written.
    let missing = dir.join("missing");
    let done = sweep_here("--plan", &missing, "./no-such-launch").output().unwrap();
    let text = String::from_utf8_lossy(&done.stderr).to_string();
    assert_eq!(done.status.code(), Some(2), "{text}");
    assert!(text.contains("the launcher ./no-such-launch cannot be found"), "{text}");
    assert!(!missing.exists(), "the refused sweep made its folder");
}
