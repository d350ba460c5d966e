//! Section 9, a Python foreign plant (`--only-python-plant` runs it alone): `controller run`
//! against `foreign_plant.py` (iceoryx2's own Python binding, its own absolute 1 ms ticks, a few
//! hundred µs of numpy work per tick, at most 500 µs of waiting for each answer), in the three
//! placements of issue 21's table, each with the default wait, `--wait event` and, for reference,
//! `--wait busy-poll`. The goal: the default never worse than event waits, wherever it runs
//! (default misses ≤ 1.2 × event misses + 10 in each placement).

use pair_runtime::process::stats::read_json;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Where the controller runs.
#[derive(Clone, Copy)]
enum Placement {
    /// `--no-rt`: nothing pinned, normal scheduling.
    NotPinned,
    /// Pinned (its default CPU 1), no SCHED_FIFO: an ordinary account's limits, under `capsh`.
    Unprivileged,
    /// Pinned, SCHED_FIFO 80, memory locked: root.
    Root,
}

impl Placement {
    fn label(self) -> &'static str {
        match self {
            Self::NotPinned => "not pinned (--no-rt)",
            Self::Unprivileged => "pinned, no SCHED_FIFO (no privileges)",
            Self::Root => "pinned, SCHED_FIFO (root)",
        }
    }

    /// The controller's command in this placement.
    fn command(self, controller: &Path, args: &[String]) -> Command {
        match self {
            Self::NotPinned => {
                let mut cmd = Command::new(controller);
                cmd.args(args).arg("--no-rt");
                cmd
            }
            Self::Root => {
                let mut cmd = Command::new(controller);
                cmd.args(args);
                cmd
            }
            // As `.ci/run` runs its unprivileged pass: no CAP_IPC_LOCK or CAP_SYS_NICE and Debian's
            // default limits. The program and its arguments pass through as "$0" "$@", unquoted.
            Self::Unprivileged => {
                let mut cmd = Command::new("capsh");
                cmd.args(["--drop=cap_ipc_lock,cap_sys_nice", "--", "-c"])
                    .arg(r#"ulimit -l 8192; ulimit -r 0; exec "$0" "$@""#)
                    .arg(controller)
                    .args(args);
                cmd
            }
        }
    }
}

/// What one configuration measured.
struct Outcome {
    misses: u64,
    cycles: u64,
    answer_p50_us: f64,
    answer_p99_us: f64,
    work_p50_us: f64,
    /// The controller's wait as its stats file reports it (adapted or as given).
    wait: String,
}

/// The iceoryx2 version the workspace builds (the Python binding must match it).
fn iceoryx2_version(root: &Path) -> String {
    let lock = std::fs::read_to_string(root.join("Cargo.lock")).expect("Cargo.lock");
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line == r#"name = "iceoryx2""# {
            let version = lines.next().and_then(|l| l.strip_prefix("version = \"")).and_then(|v| v.strip_suffix('"'));
            return version.expect("a version line after iceoryx2's name in Cargo.lock").to_owned();
        }
    }
    panic!("iceoryx2 is not in Cargo.lock");
}

/// The Python of a virtual environment under target/ with iceoryx2's binding (the crate's
/// version) and numpy, made on first use.
fn python(root: &Path, iceoryx2: &str) -> PathBuf {
    let venv = root.join("target/python-plant-venv");
    let python = venv.join("bin/python");
    if !python.exists() {
        let made = Command::new("python3").args(["-m", "venv"]).arg(&venv).status().expect("python3 -m venv");
        assert!(made.success(), "python3 -m venv {} failed", venv.display());
    }
    let installed = Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
        .arg(format!("iceoryx2=={iceoryx2}"))
        .arg("numpy")
        .status()
        .expect("pip install");
    assert!(installed.success(), "pip install iceoryx2=={iceoryx2} numpy failed");
    python
}

/// Runs the Python plant and the controller (`wait`: extra controller options) for `seconds`.
fn run_one(root: &Path, python: &Path, placement: Placement, wait: &[&str], pair: &str, seconds: u64) -> Outcome {
    let out = root.join("target/bench-runs").join(pair);
    let _ = std::fs::remove_dir_all(&out);
    let mut args: Vec<String> = vec!["run".into(), "--scenario".into()];
    args.push(root.join("scenarios/s1.toml").to_string_lossy().into_owned());
    args.extend(["--pair", pair, "--log-capacity", &(seconds * 1000 + 16).to_string()].map(String::from));
    args.extend(wait.iter().map(|w| (*w).to_owned()));
    args.push("--out".into());
    args.push(out.to_string_lossy().into_owned());
    let mut controller = placement
        .command(&root.join("target/release/controller"), &args)
        .env_remove("SPACE_ARM_DOMAIN")
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn the controller");
    let plant = Command::new(python)
        .arg(root.join("bench/benches/closed_loop/foreign_plant.py"))
        .args(["--pair", pair, "--seconds", &seconds.to_string()])
        .stderr(Stdio::inherit())
        .output()
        .expect("run the Python plant");
    let _ = controller.wait();
    let report = String::from_utf8_lossy(&plant.stdout);
    let line: serde_json::Value = report
        .lines()
        .rfind(|l| !l.trim().is_empty())
        .and_then(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| panic!("the Python plant printed no JSON line: {report}"));
    assert!(plant.status.success() && line.get("error").is_none(), "the Python plant failed: {line}");
    let stats: serde_json::Value = read_json(&out.join("controller_stats.json")).expect("controller stats");
    Outcome {
        misses: line["misses"].as_u64().expect("misses"),
        cycles: line["cycles"].as_u64().expect("cycles"),
        answer_p50_us: line["answer_us_p50"].as_f64().unwrap_or(f64::NAN),
        answer_p99_us: line["answer_us_p99"].as_f64().unwrap_or(f64::NAN),
        work_p50_us: line["work_us_p50"].as_f64().unwrap_or(f64::NAN),
        wait: stats["wait"].as_str().unwrap_or("?").to_owned(),
    }
}

/// Section 9: every placement with the default wait, event waits and busy-poll, `seconds` each.
pub fn run(root: &Path, seconds: u64) {
    let iceoryx2 = iceoryx2_version(root);
    let python = python(root, &iceoryx2);
    // SAFETY: geteuid has no preconditions.
    let root_user = unsafe { libc::geteuid() } == 0;
    println!(
        "\n9. Python foreign plant: {} run against foreign_plant.py (iceoryx2 {iceoryx2} Python binding, own 1 ms ticks, numpy RK4 between ticks, 500 µs wait, unpinned), {seconds} s each",
        root.join("target/release/controller").display()
    );
    println!(
        "   {:<38} {:<10} {:>7} {:>7}  {:>9} {:>9} {:>9}  controller's wait",
        "controller placement", "wait", "misses", "of", "answer50", "answer99", "numpy50"
    );
    let mut verdicts = Vec::new();
    for (i, placement) in [Placement::NotPinned, Placement::Unprivileged, Placement::Root].into_iter().enumerate() {
        if !root_user && !matches!(placement, Placement::NotPinned) {
            // capsh needs root to drop capabilities, and SCHED_FIFO needs them: without root the
            // unprivileged placement is the plain run, and the root one cannot be measured.
            println!("   {:<38} skipped: needs root (capsh, SCHED_FIFO)", placement.label());
            continue;
        }
        let mut misses = [0u64; 2];
        for (j, (label, wait)) in
            [("default", &[][..]), ("event", &["--wait", "event"][..]), ("busy-poll", &["--wait", "busy-poll"][..])]
                .into_iter()
                .enumerate()
        {
            let pair = format!("py-{}-{i}{j}", std::process::id());
            let o = run_one(root, &python, placement, wait, &pair, seconds);
            println!(
                "   {:<38} {label:<10} {:>7} {:>7}  {:>7.0}µs {:>7.0}µs {:>7.0}µs  {}",
                placement.label(),
                o.misses,
                o.cycles,
                o.answer_p50_us,
                o.answer_p99_us,
                o.work_p50_us,
                o.wait
            );
            if j < 2 {
                misses[j] = o.misses;
            }
        }
        let [default, event] = misses;
        let bound = 1.2 * event as f64 + 10.0;
        verdicts.push(format!(
            "{}: {}",
            placement.label(),
            if default as f64 <= bound {
                format!("met ({default} <= {bound:.0})")
            } else {
                format!("NOT met ({default} > {bound:.0})")
            }
        ));
    }
    println!("   goal: default misses <= 1.2 x event misses + 10 in each placement:");
    for v in verdicts {
        println!("     {v}");
    }
}
