//! Helpers for the workspace's end-to-end tests: finding the real binaries and scratch folders.
//!
//! The tests themselves live in `tests/tests/`; they spawn the binaries the other crates build,
//! exactly as a user would.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root (the folder holding the top `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ sits in the workspace root").to_path_buf()
}

/// Path of a workspace binary in the same profile as the running test, brought up to date first.
///
/// `cargo test` builds only the binaries of packages with integration tests, and never rebuilds
/// another package's binary for this crate, so each binary is built here with the same cargo
/// (a no-op when it is fresh), once per test process.
pub fn binary(package: &str, name: &str) -> PathBuf {
    static BUILT: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> → target/<profile>/<name>
    let profile_dir = exe.parent().and_then(Path::parent).expect("test runs from target/<profile>/deps");
    let path = profile_dir.join(name);
    let mut built = BUILT.lock().unwrap_or_else(|p| p.into_inner());
    if !built.iter().any(|b| b == name) {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(workspace_root()).args(["build", "--quiet", "-p", package, "--bin", name]);
        if profile_dir.file_name().is_some_and(|p| p == "release") {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("run cargo build");
        assert!(status.success(), "cargo build -p {package} --bin {name} failed");
        built.push(name.to_owned());
    }
    path
}

/// A fresh, empty scratch folder for one test, under the target directory.
pub fn scratch_dir(test_name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>").join("test-scratch").join(test_name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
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
