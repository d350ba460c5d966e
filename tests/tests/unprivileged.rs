//! The main job for a user who is not root: default limits (`ulimit -l` 8 MiB, `ulimit -r` 0), no
//! CAP_IPC_LOCK or CAP_SYS_NICE, and an iceoryx2 directory that another user created.
//!
//! CI runs as root, so these tests take the privileges away from the processes they spawn
//! (`tests::unprivileged`). They share the machine's two cores, so they run one at a time; none
//! asserts on time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use tests::unprivileged::{as_nobody, is_root, with_default_user_limits};
use tests::{binary, scratch_dir, workspace_root};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The launcher with the process binaries beside it.
fn launcher() -> PathBuf {
    binary("plant", "plant");
    binary("controller", "controller");
    binary("bench", "launch")
}

/// A launcher command for S1 writing to `out`, with `args`.
fn launch(launcher: &Path, args: &[&str], out: &Path) -> Command {
    let mut cmd = Command::new(launcher);
    cmd.env_remove("CARGO")
        .env_remove("SPACE_ARM_DOMAIN")
        .current_dir(workspace_root())
        .arg(workspace_root().join("scenarios/s1.toml"))
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--no-progress");
    cmd
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn assert_ran(output: &Output) {
    assert!(
        output.status.success(),
        "launcher failed ({}):\nstdout:\n{}\nstderr:\n{}",
        output.status,
        text(&output.stdout),
        text(&output.stderr)
    );
}

/// The lines of `stderr` that are real-time warnings of `process` (`plant` or `controller`).
fn rt_warnings<'a>(stderr: &'a str, process: &str) -> Vec<&'a str> {
    stderr
        .lines()
        .filter(|l| l.starts_with(&format!("{process} ")) && l.contains("warning: real-time settings refused"))
        .collect()
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

#[test]
fn lockstep_under_default_user_limits_runs_and_matches_a_privileged_run_byte_for_byte() {
    let _guard = serial();
    let launcher = launcher();
    let out = scratch_dir("unprivileged_lockstep");
    let privileged = launch(&launcher, &["--lockstep"], &out.join("privileged")).output().unwrap();
    assert_ran(&privileged);
    let limited =
        with_default_user_limits(&mut launch(&launcher, &["--lockstep"], &out.join("limited"))).output().unwrap();
    assert_ran(&limited);

    // One warning line per process, naming the refused memory lock with the limit and the fix.
    let stderr = text(&limited.stderr);
    for process in ["plant", "controller"] {
        let warnings = rt_warnings(&stderr, process);
        assert_eq!(warnings.len(), 1, "{process}: one warning line expected:\n{stderr}");
        assert!(warnings[0].contains("memory locking (the process maps"), "{}", warnings[0]);
        assert!(warnings[0].contains("RLIMIT_MEMLOCK allows 8192 KiB") && warnings[0].contains("ulimit -l"));
    }
    assert!(!stderr.contains("memory allocation of"), "no allocation may fail:\n{stderr}");
    assert!(text(&limited.stdout).contains("40000 of 40000 cycles"), "{}", text(&limited.stdout));

    for file in ["telemetry.csv", "controller.csv"] {
        assert!(
            read(&out.join("privileged/pair0"), file) == read(&out.join("limited/pair0"), file),
            "{file} differs between the privileged and the limited lockstep run"
        );
    }
}

#[test]
fn a_realtime_run_under_default_user_limits_reaches_its_summary_with_one_warning_per_process() {
    let _guard = serial();
    let launcher = launcher();
    let out = scratch_dir("unprivileged_realtime");
    let output = with_default_user_limits(&mut launch(&launcher, &["--duration-s", "2"], &out)).output().unwrap();
    assert_ran(&output);
    let stderr = text(&output.stderr);
    for process in ["plant", "controller"] {
        let warnings = rt_warnings(&stderr, process);
        assert_eq!(warnings.len(), 1, "{process}: one warning line expected:\n{stderr}");
        assert!(
            warnings[0].contains("SCHED_FIFO (") && warnings[0].contains("RLIMIT_RTPRIO allows 0"),
            "{}",
            warnings[0]
        );
        assert!(warnings[0].contains("memory locking ("), "{}", warnings[0]);
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&out.join("pair0"), "summary.json")).expect("summary.json parses");
    assert_eq!(summary["cycles"], 2000, "{summary:#}");
    assert_eq!(summary["plant_ending"], "Completed");
    assert!(text(&output.stdout).contains("round trip"), "the summary table is printed");
}

/// Copies the launcher, the process binaries, the scenarios and the model into a folder every
/// user can read, so `nobody` can run them wherever the checkout lives.
fn world_readable_install(dir: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    for (package, name) in [("plant", "plant"), ("controller", "controller"), ("bench", "launch")] {
        std::fs::copy(binary(package, name), bin.join(name)).unwrap();
    }
    for folder in ["scenarios", "models"] {
        std::fs::create_dir_all(dir.join(folder)).unwrap();
        for entry in std::fs::read_dir(workspace_root().join(folder)).unwrap().flatten() {
            std::fs::copy(entry.path(), dir.join(folder).join(entry.file_name())).unwrap();
        }
    }
    chmod_recursive(dir, 0o755);
    bin.join("launch")
}

fn chmod_recursive(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode));
    if path.is_dir() {
        for entry in std::fs::read_dir(path).unwrap().flatten() {
            chmod_recursive(&entry.path(), mode);
        }
    }
}

/// A command running `launch` as `nobody` from the world-readable copy, writing to `out`.
fn launch_as_nobody(install: &Path, launcher: &Path, args: &[&str], out: &Path) -> Command {
    let mut cmd = Command::new(launcher);
    cmd.env_remove("CARGO")
        .env_remove("SPACE_ARM_DOMAIN")
        .current_dir(install)
        .arg("scenarios/s1.toml")
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--no-progress");
    as_nobody(&mut cmd);
    cmd
}

#[test]
fn a_directory_owned_by_another_user_is_named_with_the_fix_and_a_domain_of_ones_own_runs() {
    if !is_root() {
        eprintln!("skipped: needs root to create a directory that another user owns and to run as nobody");
        return;
    }
    let _guard = serial();
    let scratch = scratch_dir("unprivileged_nobody");
    let install = scratch.join("install");
    let launcher = world_readable_install(&install);
    let runs = scratch.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    chmod_recursive(&runs, 0o777);
    let id = std::process::id();

    // A domain whose directory root created, as iceoryx2 creates it (rwxr-x---).
    let foreign = format!("foreign-{id}");
    let foreign_root = PathBuf::from(format!("/tmp/iceoryx2-{foreign}/"));
    std::fs::create_dir_all(&foreign_root).unwrap();
    chmod_recursive(&foreign_root, 0o750);
    let refused = launch_as_nobody(&install, &launcher, &["--lockstep", "--domain", &foreign], &runs.join("refused"))
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&foreign_root);
    let stderr = text(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "refused before anything starts:\n{stderr}");
    assert!(
        stderr.contains(&format!(
            "iceoryx2's directory {} (of domain \"{foreign}\") belongs to user root (uid 0) (mode 0750)",
            foreign_root.display()
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains("this user (uid 65534) cannot write to it") && stderr.contains("`--domain NAME`"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().filter(|l| !l.trim().is_empty()).count(), 1, "one line:\n{stderr}");
    assert!(!runs.join("refused/pair0/plant_stats.json").exists(), "no process was started");

    // The fix the message names: a domain of one's own. Same records as root's run.
    let own = format!("own-{id}");
    let ran = launch_as_nobody(
        &install,
        &launcher,
        &["--lockstep", "--duration-s", "5", "--domain", &own],
        &runs.join("own"),
    )
    .output()
    .unwrap();
    let _ = std::fs::remove_dir_all(format!("/tmp/iceoryx2-{own}/"));
    assert_ran(&ran);
    let by_root = launch(&binary("bench", "launch"), &["--lockstep", "--duration-s", "5"], &scratch.join("root"))
        .output()
        .unwrap();
    assert_ran(&by_root);
    for file in ["telemetry.csv", "controller.csv"] {
        assert!(
            read(&runs.join("own/pair0"), file) == read(&scratch.join("root/pair0"), file),
            "{file} differs between nobody's run in its own domain and root's run"
        );
    }
}
