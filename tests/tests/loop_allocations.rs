//! What the 1 kHz loops allocate, attributed by call stack (not counted against time): gdb is
//! attached to a running real-time plant and controller, stops at the first 200 allocation calls
//! (`malloc`, `calloc`, `realloc`) made on each process's main thread, where the loop runs, and
//! every one of them must come from one of two documented places:
//!
//! * iceoryx2 0.10's `Publisher::loan_uninit`, which puts each sample's shared state in a new
//!   `Rc` (48 bytes, `iceoryx2::port::details::chunk_mut_shared_state`): one allocation per
//!   send, served by glibc from its per-thread cache. No public send path of iceoryx2 0.10 avoids
//!   it;
//! * `Endpoint::peer_state`, the look-up of the peer's node after a silence (it lists iceoryx2's
//!   node directory), which the loops make only when answers stop coming.
//!
//! Any other allocation on the loop's thread is ours, and fails the test with its stack. Skipped,
//! saying so, where gdb is not installed (`.ci/run` installs it).

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;
use tests::{binary, scratch_dir, workspace_root};

/// Allocation calls examined per process.
const HITS: usize = 200;

/// The places a loop's allocation may come from (a frame of its stack names one of them).
const ALLOWED: [&str; 2] = ["iceoryx2::port::publisher::Publisher", "pair_runtime::transport::Endpoint::peer_state"];

/// The gdb script: stop at main-thread allocations, print each one's stack, detach after `HITS`.
fn script(dir: &Path) -> std::path::PathBuf {
    let mut text = String::from("set pagination off\nset $hits = 0\n");
    for function in ["malloc", "calloc", "realloc"] {
        text.push_str(&format!(
            "break {function} if $_thread == 1\ncommands\nsilent\nset $hits = $hits + 1\nprintf \"ALLOCATION %d\\n\", $hits\nbt 40\nif $hits >= {HITS}\n  delete\n  detach\n  quit\nend\ncontinue\nend\n"
        ));
    }
    text.push_str("continue\n");
    let path = dir.join("allocations.gdb");
    std::fs::write(&path, text).unwrap();
    path
}

/// The stacks of the first `HITS` main-thread allocations of process `pid`.
fn allocation_stacks(script: &Path, pid: u32) -> Vec<String> {
    let output = Command::new("gdb")
        .args(["-batch", "-p", &pid.to_string(), "-x"])
        .arg(script)
        .stdin(Stdio::null())
        .output()
        .expect("run gdb");
    let text = String::from_utf8_lossy(&output.stdout);
    let mut stacks: Vec<String> = Vec::new();
    for line in text.lines() {
        if line.starts_with("ALLOCATION ") {
            stacks.push(String::new());
        } else if line.starts_with('#')
            && let Some(stack) = stacks.last_mut()
        {
            stack.push_str(line);
            stack.push('\n');
        }
    }
    stacks
}

fn spawn(cmd: &mut Command) -> Child {
    cmd.stdout(Stdio::null()).stderr(Stdio::null()).spawn().expect("start the process")
}

#[test]
fn each_loop_allocates_only_in_iceoryx2_s_loan_and_the_peer_look_up() {
    if Command::new("gdb").arg("--version").stdout(Stdio::null()).status().is_err() {
        eprintln!("skipped: gdb is not installed (apt-get install gdb); the loops' allocations were not examined");
        return;
    }
    let dir = scratch_dir("loop_allocations");
    let script = script(&dir);
    let scenario = workspace_root().join("scenarios/s1.toml");
    let scenario = scenario.to_str().unwrap();
    let pair = format!("alloc-{}", std::process::id());
    let (plant_bin, controller_bin) = (binary("plant", "plant"), binary("controller", "controller"));
    let mut controller =
        spawn(Command::new(controller_bin).args(["run", "--scenario", scenario, "--pair", &pair, "--no-rt"]));
    let mut plant =
        spawn(Command::new(plant_bin).args(["--scenario", scenario, "--pair", &pair, "--duration-s", "60", "--no-rt"]));
    // Well into the loop: the set-up's allocations are behind.
    std::thread::sleep(Duration::from_secs(2));
    let stacks = [
        ("controller", allocation_stacks(&script, controller.id())),
        ("plant", allocation_stacks(&script, plant.id())),
    ];
    for child in [&mut plant, &mut controller] {
        let _ = child.kill();
        let _ = child.wait();
    }
    for (who, stacks) in stacks {
        assert_eq!(stacks.len(), HITS, "gdb saw {} of {HITS} allocations of the {who}'s loop", stacks.len());
        if let Some(foreign) = stacks.iter().find(|s| !ALLOWED.iter().any(|place| s.contains(place))) {
            panic!("the {who}'s loop allocated outside iceoryx2's loan and the peer look-up:\n{foreign}");
        }
        let from_loans = stacks.iter().filter(|s| s.contains(ALLOWED[0])).count();
        eprintln!("{who}: {from_loans} of {HITS} allocations in iceoryx2's loan, the rest in the peer look-up");
    }
}
