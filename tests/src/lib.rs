//! Helpers for the workspace's end-to-end tests: finding the real binaries and scratch folders.
//!
//! The tests themselves live in `tests/tests/`; they spawn the binaries the other crates build,
//! exactly as a user would.

use std::path::{Path, PathBuf};
use std::process::Command;

pub mod doc_routes;

/// The workspace root (the folder holding the top `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ sits in the workspace root").to_path_buf()
}

/// Newest modification time of the workspace's sources (`*/src/**`, manifests, the C header).
fn newest_source_time() -> std::time::SystemTime {
    fn walk(dir: &Path, newest: &mut std::time::SystemTime) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, newest);
            } else if let Ok(modified) = entry.metadata().and_then(|m| m.modified()) {
                *newest = (*newest).max(modified);
            }
        }
    }
    let root = workspace_root();
    let mut newest = std::time::SystemTime::UNIX_EPOCH;
    for krate in
        ["ipc-types", "ipc-types/pair-runtime", "ipc-types/pair-bridge", "controller", "plant", "bench", "bench/paper"]
    {
        walk(&root.join(krate).join("src"), &mut newest);
        walk(&root.join(krate).join("include"), &mut newest);
        if let Ok(modified) = std::fs::metadata(root.join(krate).join("Cargo.toml")).and_then(|m| m.modified()) {
            newest = newest.max(modified);
        }
    }
    newest
}

/// Path of a workspace binary in the same profile as the running test, built first if it is
/// missing or older than the sources.
///
/// `cargo test` builds only the binaries of packages with integration tests and never rebuilds
/// another package's binary for this crate, so a missing or stale one is built here with the same
/// cargo. All of the workspace's binaries are built at once (`cargo build --workspace --bins`):
/// one feature resolution for all of them, where building each package alone would resolve, and
/// compile, the shared dependencies once per package. A fresh binary is used as it is.
pub fn binary(package: &str, name: &str) -> PathBuf {
    static BUILDING: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> → target/<profile>/<name>
    let profile_dir = exe.parent().and_then(Path::parent).expect("test runs from target/<profile>/deps");
    let path = profile_dir.join(name);
    let fresh = || std::fs::metadata(&path).and_then(|m| m.modified()).is_ok_and(|built| built >= newest_source_time());
    if !fresh() {
        let _one_build = BUILDING.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if !fresh() {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let mut cmd = Command::new(cargo);
            cmd.current_dir(workspace_root()).args(["build", "--quiet", "--workspace", "--bins"]);
            if profile_dir.file_name().is_some_and(|p| p == "release") {
                cmd.arg("--release");
            }
            let status = cmd.status().expect("run cargo build");
            assert!(status.success(), "cargo build --workspace --bins failed (wanted {package}'s {name})");
        }
    }
    path
}

/// The pid of `parent`'s child process whose command name is `name` (a process the launcher
/// started for the test), waiting up to 10 s for it to appear.
pub fn child_named(parent: u32, name: &str) -> libc::pid_t {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while std::time::Instant::now() < deadline {
        let children = std::fs::read_to_string(format!("/proc/{parent}/task/{parent}/children")).unwrap_or_default();
        for pid in children.split_whitespace() {
            if std::fs::read_to_string(format!("/proc/{pid}/comm")).is_ok_and(|c| c.trim() == name) {
                return pid.parse().expect("a pid");
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    panic!("no child process {name} of {parent}");
}

/// A fresh, empty scratch folder for one test, under the target directory.
pub fn scratch_dir(test_name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>").join("test-scratch").join(test_name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// A lockstep run of S1's first `seconds` by the real pair, launched into the folder `out` (its
/// pair's files in `out/pair0/`): the replay input of the embedding and replay tests.
pub fn lockstep_s1_run(out: &Path, seconds: &str) {
    binary("plant", "plant");
    binary("controller", "controller");
    let run = Command::new(binary("bench", "launch"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .args(["scenarios/s1.toml", "--lockstep", "--no-progress", "--duration-s", seconds, "--out"])
        .arg(out)
        .output()
        .expect("run the launcher");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
}

/// Every cell of a replay output (`t,tau1..tau6,status`, as `controller replay` and the C example
/// write it) as f64 bit patterns, one row per sample.
pub fn replay_output_bits(path: &Path) -> Vec<Vec<u64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,tau1,tau2,tau3,tau4,tau5,tau6,status"), "{}", path.display());
    lines.map(|l| l.split(',').map(|c| c.parse::<f64>().unwrap().to_bits()).collect()).collect()
}

/// The C compiler's view of `space_arm_ipc.h`, compiled from `tests/c/layout_probe.c`.
pub mod c_header {
    use std::ffi::{CStr, c_char, c_uint};

    unsafe extern "C" {
        static space_arm_probe_sensor_layout: [usize; 8];
        static space_arm_probe_torque_layout: [usize; 9];
        static space_arm_probe_constants: [c_uint; 15];
        static space_arm_probe_sensor_type_name: [c_char; 28];
        static space_arm_probe_torque_type_name: [c_char; 29];
    }

    /// `[size, align, offset of each field in declaration order]` of `SpaceArmSensorSample`.
    pub fn sensor_layout() -> [usize; 8] {
        // SAFETY: an immutable, compile-time initialised C array of 8 size_t.
        unsafe { space_arm_probe_sensor_layout }
    }

    /// `[size, align, offset of each field in declaration order]` of `SpaceArmTorqueCommand`.
    pub fn torque_layout() -> [usize; 9] {
        // SAFETY: an immutable, compile-time initialised C array of 9 size_t.
        unsafe { space_arm_probe_torque_layout }
    }

    /// The header's constants, in the order `layout_probe.c` lists them.
    pub fn constants() -> [u32; 15] {
        // SAFETY: an immutable, compile-time initialised C array of 15 unsigned int.
        unsafe { space_arm_probe_constants }
    }

    /// The header's (sensor, torque) iceoryx2 type names.
    pub fn type_names() -> (String, String) {
        // SAFETY: NUL-terminated immutable char arrays defined by the probe.
        unsafe {
            (
                CStr::from_ptr(space_arm_probe_sensor_type_name.as_ptr()).to_string_lossy().into_owned(),
                CStr::from_ptr(space_arm_probe_torque_type_name.as_ptr()).to_string_lossy().into_owned(),
            )
        }
    }
}

/// Running a spawned process as an ordinary user would, for the tests of what happens without
/// privileges (CI runs as root, so the tests take the privileges away themselves).
pub mod unprivileged {
    use std::os::unix::process::CommandExt;
    use std::process::Command;

    /// Debian's default `RLIMIT_MEMLOCK` for a user session: 8 MiB.
    pub const DEFAULT_MEMLOCK_BYTES: u64 = 8 * 1024 * 1024;
    /// uid and gid of `nobody` / `nogroup` on Debian.
    pub const NOBODY: u32 = 65534;
    /// `linux/capability.h`: CAP_IPC_LOCK and CAP_SYS_NICE.
    const DROPPED_CAPABILITIES: [libc::c_ulong; 2] = [14, 23];

    /// Whether this test process runs as root.
    pub fn is_root() -> bool {
        // SAFETY: geteuid has no preconditions.
        unsafe { libc::geteuid() == 0 }
    }

    /// Makes `cmd` start with an ordinary user's real-time limits: `RLIMIT_MEMLOCK` 8 MiB,
    /// `RLIMIT_RTPRIO` 0, and, when run as root, without CAP_IPC_LOCK and CAP_SYS_NICE (dropped
    /// from the bounding set, so neither the process nor its children get them back at exec).
    /// The same as `capsh --drop=cap_ipc_lock,cap_sys_nice -- -c 'ulimit -l 8192; ulimit -r 0; …'`.
    pub fn with_default_user_limits(cmd: &mut Command) -> &mut Command {
        let root = is_root();
        // SAFETY: the closure calls only async-signal-safe functions (setrlimit, prctl) between
        // fork and exec, and allocates nothing.
        unsafe {
            cmd.pre_exec(move || {
                let memlock = libc::rlimit { rlim_cur: DEFAULT_MEMLOCK_BYTES, rlim_max: DEFAULT_MEMLOCK_BYTES };
                let rtprio = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
                if libc::setrlimit(libc::RLIMIT_MEMLOCK, &memlock) != 0
                    || libc::setrlimit(libc::RLIMIT_RTPRIO, &rtprio) != 0
                {
                    return Err(std::io::Error::last_os_error());
                }
                if root {
                    for cap in DROPPED_CAPABILITIES {
                        if libc::prctl(libc::PR_CAPBSET_DROP, cap, 0, 0, 0) != 0 {
                            return Err(std::io::Error::last_os_error());
                        }
                    }
                }
                Ok(())
            })
        }
    }

    /// Makes `cmd` run as user `nobody` (needs root), with the default user limits.
    pub fn as_nobody(cmd: &mut Command) -> &mut Command {
        with_default_user_limits(cmd);
        // SAFETY: setgroups, setgid and setuid are async-signal-safe; nothing is allocated.
        unsafe {
            cmd.pre_exec(|| {
                if libc::setgroups(0, std::ptr::null()) != 0 || libc::setgid(NOBODY) != 0 || libc::setuid(NOBODY) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            })
        }
        .env("HOME", "/nonexistent")
    }
}

/// The Python side of the tests: one virtual environment under the target directory, shared by
/// every test that runs Python (the package's pytest, the MCAP reader).
pub mod python {
    use std::path::{Path, PathBuf};
    use std::process::{Command, Output};

    /// Runs `cmd`, failing the test with its output if it does not succeed.
    pub fn run_ok(cmd: &mut Command, what: &str) -> Output {
        let out = cmd.output().unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
        assert!(
            out.status.success(),
            "{what} failed:\nstdout:\n{}\nstderr:\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        out
    }

    /// The virtual environment's Python (`target/python-venv`, made with `python3 -m venv` on
    /// first use), with `packages` pip-installed from PyPI.
    pub fn venv_with(packages: &[&str]) -> PathBuf {
        let exe = std::env::current_exe().expect("test executable path");
        let venv = exe.parent().and_then(Path::parent).and_then(Path::parent).expect("target/").join("python-venv");
        let python = venv.join("bin/python");
        if !python.exists() {
            run_ok(Command::new("python3").args(["-m", "venv"]).arg(&venv), "python3 -m venv");
        }
        run_ok(
            Command::new(&python)
                .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
                .args(packages),
            &format!("pip install {}", packages.join(" ")),
        );
        python
    }
}
