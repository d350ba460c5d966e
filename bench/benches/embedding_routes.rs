//! Per-step cost of the controller through each way in: the Rust call, the C ABI (called from
//! Rust and from a C program), and the Python package. Every route steps the same law (S1's
//! scenario file) over the same S1-like trajectory (q = q_r (1 − e^(−t/3)) at 1 kHz, 40 000
//! steps a run) and is timed in batches of 1000 consecutive steps, so the clock's own cost
//! (tens of ns) is spread over 1000 calls and is the same for every route; the cost of a step is
//! the batch time / 1000. The Rust call is the floor the others are compared with.
//!
//! Run: `cargo bench -p bench --bench embedding_routes`. The C route compiles
//! `controller/c-api/examples/c/step_cost.c` with `cc -O2` against the release static library;
//! the Python route runs `controller/python/bench_step.py` with `python3` if the package is
//! installed (`pip install ./controller/python`) and says so otherwise.

use bench::step_timing::{H, STEPS_PER_RUN, s1_like_trajectory};
use controller::ControllerScenario;
use ipc_types::JOINT_COUNT;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const BATCH: usize = 1000;
const RUNS: usize = 25;

/// Per-step costs of one route, ns: median and 99th percentile of the batch means, and the mean.
struct Cost {
    p50: f64,
    /// `None` where the route's script reports no 99th percentile (Python).
    p99: Option<f64>,
    mean: f64,
}

fn cost_of(mut batch_ns: Vec<f64>) -> Cost {
    batch_ns.sort_by(f64::total_cmp);
    let mean = batch_ns.iter().sum::<f64>() / batch_ns.len() as f64;
    Cost { p50: batch_ns[batch_ns.len() / 2], p99: Some(batch_ns[batch_ns.len() * 99 / 100]), mean }
}

/// Times `step(state, k)` for k = 1‥STEPS_PER_RUN in batches after `restart(state)`, RUNS times,
/// after one run untimed: the first route measured otherwise paid the warm-up (a p50 of 586 ns
/// against 431 ns in the runs after it, on 2026-12-22).
fn time_batches<S>(state: &mut S, restart: impl Fn(&mut S), step: impl Fn(&mut S, usize)) -> Cost {
    restart(state);
    (1..STEPS_PER_RUN).for_each(|k| step(state, k));
    let mut batches = Vec::new();
    for _ in 0..RUNS {
        restart(state);
        let mut k0 = 1;
        while k0 + BATCH <= STEPS_PER_RUN {
            let start = Instant::now();
            for k in k0..k0 + BATCH {
                step(state, k);
            }
            batches.push(start.elapsed().as_nanos() as f64 / BATCH as f64);
            k0 += BATCH;
        }
    }
    cost_of(batches)
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace").to_owned()
}

/// The C program's costs, or why there are none.
fn c_program(scenario: &Path) -> Result<Cost, String> {
    let root = workspace_root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "--quiet", "-p", "space-arm-controller-c", "--lib"])
        .status()
        .map_err(|e| e.to_string())?;
    if !built.success() {
        return Err("building the C ABI library failed".into());
    }
    let out_dir = std::env::temp_dir().join(format!("embedding-routes-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
    let program = out_dir.join("step_cost");
    let cc = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Werror"])
        .arg(format!("-I{}", root.join("ipc-types/include").display()))
        .arg(format!("-I{}", root.join("controller/c-api/include").display()))
        .arg(root.join("controller/c-api/examples/c/step_cost.c"))
        .arg(root.join("target/release/libspace_arm_controller.a"))
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&program)
        .output()
        .map_err(|e| format!("cannot run cc: {e}"))?;
    if !cc.status.success() {
        return Err(format!("cc failed: {}", String::from_utf8_lossy(&cc.stderr)));
    }
    let run = Command::new(&program).arg(scenario).arg(RUNS.to_string()).output().map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&run.stdout).into_owned();
    let field = |key: &str| -> Result<f64, String> {
        text.split_whitespace()
            .find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| format!("no {key} in the C program's output: {text}"))
    };
    Ok(Cost { p50: field("p50_ns")?, p99: Some(field("p99_ns")?), mean: field("mean_ns")? })
}

/// The Python package's costs per method, or why there are none.
fn python(scenario: &Path) -> Result<Vec<(String, Cost)>, String> {
    let script = workspace_root().join("controller/python/bench_step.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg("--json")
        .arg("--scenario")
        .arg(scenario)
        .output()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{} failed (is the package installed? pip install ./controller/python): {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("")
        ));
    }
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())?;
    ["step", "step_into"]
        .iter()
        .map(|method| {
            let r = &report["results"][method];
            let number = |key: &str| r[key].as_f64().ok_or_else(|| format!("no results.{method}.{key} in {report}"));
            Ok((format!("Python {method}"), Cost { p50: number("p50_ns")?, p99: None, mean: number("mean_ns")? }))
        })
        .collect()
}

fn main() {
    let scenario = workspace_root().join("scenarios/s1.toml");
    let text = std::fs::read_to_string(&scenario).expect("read scenarios/s1.toml");
    let q = s1_like_trajectory();

    // Rust: the law as a library user holds it.
    let mut law = ControllerScenario::from_toml_str(&text).expect("valid S1").build().expect("build");
    let rust = time_batches(
        &mut law,
        |law| {
            law.reset();
            law.start(0.0, &q[0]).expect("inside the funnels");
        },
        |law, k| {
            black_box(law.step(black_box(k as f64 * H), black_box(&q[k])));
        },
    );

    // The C ABI's function, called from Rust: the same machine code a C caller runs.
    let toml = std::ffi::CString::new(text.clone()).expect("no NUL in the scenario");
    let mut handle = std::ptr::null_mut();
    // SAFETY: valid NUL-terminated text and out pointer; no error buffer.
    let created = unsafe {
        space_arm_controller::space_arm_controller_from_toml(toml.as_ptr(), &mut handle, std::ptr::null_mut(), 0)
    };
    assert_eq!(created, space_arm_controller::SpaceArmResult::Ok);
    let mut tau = [0.0; JOINT_COUNT];
    let abi = time_batches(
        &mut tau,
        // SAFETY: a live handle and buffers of JOINT_COUNT doubles.
        |tau| unsafe {
            space_arm_controller::space_arm_controller_reset(handle);
            let mut status = 0;
            space_arm_controller::space_arm_controller_start(
                handle,
                0.0,
                q[0].as_ptr(),
                JOINT_COUNT,
                tau.as_mut_ptr(),
                JOINT_COUNT,
                &mut status,
                std::ptr::null_mut(),
                0,
            );
        },
        // SAFETY: as above.
        |tau, k| unsafe {
            black_box(space_arm_controller::space_arm_controller_step(
                handle,
                k as f64 * H,
                q[k].as_ptr(),
                JOINT_COUNT,
                tau.as_mut_ptr(),
                JOINT_COUNT,
            ));
        },
    );
    // SAFETY: the handle is live and destroyed once.
    unsafe { space_arm_controller::space_arm_controller_destroy(handle) };

    println!("controller step cost by route ({RUNS} runs × 39 batches of {BATCH} steps; ns per step)");
    println!("{:<34} {:>9} {:>9} {:>9} {:>10}", "route", "p50", "p99", "mean", "p50/Rust");
    let row = |name: &str, c: &Cost| {
        let p99 = c.p99.map_or_else(|| "–".to_owned(), |p| format!("{p:.1}"));
        println!("{name:<34} {:>9.1} {p99:>9} {:>9.1} {:>9.2}×", c.p50, c.mean, c.p50 / rust.p50);
    };
    row("Rust ControlLaw::step (floor)", &rust);
    row("C ABI step, called from Rust", &abi);
    match c_program(&scenario) {
        Ok(c) => row("C ABI step, from a C program", &c),
        Err(e) => println!("{:<34} not measured: {e}", "C ABI step, from a C program"),
    }
    match python(&scenario) {
        Ok(rows) => rows.iter().for_each(|(name, c)| row(name, c)),
        Err(e) => println!("{:<34} not measured: {e}", "Python"),
    }
}
