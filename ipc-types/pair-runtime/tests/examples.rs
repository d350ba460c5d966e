//! The runtime's examples run and print what they claim.

use std::path::PathBuf;
use std::process::Command;

/// `target/<profile>/examples/<name>`, built by `cargo test` for this package.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe.parent().and_then(|deps| deps.parent()).expect("target/<profile>/deps");
    let path = profile_dir.join("examples").join(name);
    if !path.exists() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut build = Command::new(cargo);
        build.args(["build", "--quiet", "-p", "pair-runtime", "--example", name]);
        if profile_dir.file_name().is_some_and(|p| p == "release") {
            build.arg("--release");
        }
        assert!(build.status().expect("run cargo").success(), "building the example {name} failed");
    }
    path
}

#[test]
fn ping_pong_exchanges_every_sample_between_two_processes() {
    let output = Command::new(example("ping_pong")).output().expect("run the ping_pong example");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "ping_pong failed:\n{stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.contains("ping: 200 of 200 samples answered"), "{stdout}");
    assert!(!stdout.contains("unexpected answer"), "{stdout}");
}
