//! `step_budget`: the most instructions one control step takes, per law and joint count, with the
//! input that reached it, counted by callgrind call by call (`bench::step_budget`); optionally
//! checked against the committed figures, converted to time on this machine, and set beside the
//! measured maximum of many steps.
//!
//! Run from the workspace root: `cargo run --release -p bench --bin step_budget -- --scenarios
//! --time` (docs/step-budget.md has the figures and what each costs).

use bench::histogram::format_ns;
use bench::step_budget::cases::{Case, recorded_case, synthetic_cases};
use bench::step_budget::{Budget, LawAndJoints, WorstCall, count_inside, count_under_callgrind, worst_calls};
use clap::Parser;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Command-line options.
#[derive(Parser, Debug)]
#[command(
    name = "step_budget",
    version,
    about = "Count the instructions of every start and step call over edge, property-generated and recorded inputs (under callgrind), and report each law's worst"
)]
struct Cli {
    /// Also count the calls of S1-S5 as recorded by a lockstep run of each (made now, with the
    /// `launch` beside this binary).
    #[arg(long)]
    scenarios: bool,
    /// Fail (exit 1) when a worst count grows more than 5 % over this file's figures.
    #[arg(long, value_name = "FILE")]
    check: Option<PathBuf>,
    /// Write the worst counts to this file (the figures --check compares with).
    #[arg(long, value_name = "FILE")]
    write: Option<PathBuf>,
    /// Time each worst call natively, warm and cold, to convert its count into time here.
    #[arg(long)]
    time: bool,
    /// Also list each edge case's most expensive call, for every law with 6 joints: what each
    /// data-dependent branch costs.
    #[arg(long)]
    per_case: bool,
    /// Then measure the maximum of this many S1 steps (PTPPC, 6 joints) in a tight loop, pinned
    /// to the last CPU, beside the bound (e.g. 100000000).
    #[arg(long, value_name = "STEPS")]
    measure_max: Option<u64>,
    /// Where the lockstep runs and callgrind's output go [default: a folder under the system's
    /// temporary directory].
    #[arg(long, value_name = "DIR")]
    work_dir: Option<PathBuf>,
    /// (Internal) run the calls to be counted: this is the process valgrind runs.
    #[arg(long, hide = true)]
    inside: bool,
    /// (Internal) a recorded case, NAME=SCENARIO=TELEMETRY.
    #[arg(long, hide = true, value_name = "NAME=SCENARIO=TELEMETRY")]
    recorded: Vec<String>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("step_budget: {e}");
            ExitCode::from(2)
        }
    }
}

/// The cases, in the same order in both processes: the recorded ones, then the synthetic.
fn build_cases(recorded: &[String]) -> Result<Vec<Box<dyn Case>>, String> {
    let mut cases = Vec::new();
    for spec in recorded {
        let parts: Vec<&str> = spec.splitn(3, '=').collect();
        let [name, scenario, telemetry] = parts[..] else {
            return Err(format!("--recorded {spec:?}: expected NAME=SCENARIO=TELEMETRY"));
        };
        cases.push(recorded_case(name, Path::new(scenario), Path::new(telemetry)).map_err(|e| e.to_string())?);
    }
    cases.extend(synthetic_cases(true));
    Ok(cases)
}

/// Lockstep runs of S1-S5 into `dir`, as `--recorded` specifications.
fn record_scenarios(dir: &Path) -> Result<Vec<String>, String> {
    let launch = bench::sibling_binaries::beside_this_executable(&[("bench", "launch")]).map_err(|e| e.to_string())?;
    let mut specs = Vec::new();
    for n in 1..=5 {
        let scenario = PathBuf::from(format!("scenarios/s{n}.toml"));
        if !scenario.exists() {
            return Err(format!("{} not found: run step_budget from the workspace root", scenario.display()));
        }
        let out = dir.join(format!("s{n}"));
        let _ = std::fs::remove_dir_all(&out);
        eprintln!("step_budget: recording S{n} (launch --lockstep --no-mcap)");
        let status = std::process::Command::new(&launch[0])
            .arg(&scenario)
            .args(["--lockstep", "--no-mcap", "--no-progress", "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .status()
            .map_err(|e| format!("cannot run {}: {e}", launch[0].display()))?;
        if !status.success() {
            return Err(format!("launch of {} ended with {status}", scenario.display()));
        }
        let telemetry = out.join("pair0/telemetry.csv");
        specs.push(format!("S{n} recorded={}={}", scenario.display(), telemetry.display()));
    }
    Ok(specs)
}

fn run(cli: &Cli) -> Result<ExitCode, String> {
    if cli.inside {
        if !bench::callgrind::running_on_valgrind() {
            return Err("--inside is the process valgrind runs; run step_budget without it".into());
        }
        count_inside(&build_cases(&cli.recorded)?);
        return Ok(ExitCode::SUCCESS);
    }
    let work = cli
        .work_dir
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join(format!("step_budget-{}", std::process::id())));
    std::fs::create_dir_all(&work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let recorded = if cli.scenarios { record_scenarios(&work)? } else { Vec::new() };
    let cases = build_cases(&recorded)?;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let mut args = vec!["--inside".to_owned()];
    for spec in &recorded {
        args.extend(["--recorded".to_owned(), spec.clone()]);
    }
    let calls: usize = cases.iter().map(|c| c.calls()).sum();
    eprintln!("step_budget: counting {calls} calls of {} cases under callgrind", cases.len());
    let counts = count_under_callgrind(&exe, &args, &work.join("callgrind.out"), &cases).map_err(|e| e.to_string())?;
    let worst = worst_calls(&cases, &counts);
    print_worst(&cases, &worst);
    if cli.scenarios {
        print_recorded(&cases, &counts, recorded.len());
    }
    if cli.per_case {
        print_per_case(&cases, &counts);
    }
    if let Some(path) = &cli.write {
        let text = serde_json::to_string_pretty(&Budget::of(&worst)).expect("a budget serialises") + "\n";
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        println!("written: {}", path.display());
    }
    if cli.time {
        print_times(&cases, &worst);
    }
    if let Some(steps) = cli.measure_max {
        measure_max(steps)?;
    }
    if cli.work_dir.is_none() {
        let _ = std::fs::remove_dir_all(&work);
    }
    match &cli.check {
        Some(path) => check(path, &worst),
        None => Ok(ExitCode::SUCCESS),
    }
}

fn print_worst(cases: &[Box<dyn Case>], worst: &BTreeMap<LawAndJoints, WorstCall>) {
    println!("worst instructions per call (start or step), counted by callgrind, one call at a time");
    println!("{:<16} {:>6} {:>8} {:>8} {:>8}  reached by", "law", "joints", "calls", "median", "max");
    for ((law, joints), w) in worst {
        println!(
            "{:<16} {joints:>6} {:>8} {:>8} {:>8}  {}",
            law.as_str(),
            w.calls,
            w.median,
            w.instructions,
            cases[w.case].describe_call(w.call)
        );
    }
}

/// Each recorded run's own worst and median call.
fn print_recorded(cases: &[Box<dyn Case>], counts: &[u64], recorded: usize) {
    println!("\nrecorded runs (their law, 6 joints)");
    let mut offset = 0;
    for case in &cases[..recorded] {
        let mut own: Vec<u64> = counts[offset..offset + case.calls()].to_vec();
        let (at, max) = own
            .iter()
            .enumerate()
            .max_by_key(|(i, c)| (**c, std::cmp::Reverse(*i)))
            .map(|(i, c)| (i, *c))
            .unwrap_or((0, 0));
        own.sort_unstable();
        println!(
            "  {:<14} {:<16} {:>6} calls, median {:>5}, max {:>5} at {}",
            case.name(),
            case.law().as_str(),
            own.len(),
            own[own.len() / 2],
            max,
            case.describe_call(at)
        );
        offset += case.calls();
    }
}

/// Each edge case's most expensive call, for 6 joints (the property-generated and recorded
/// cases are left out: they are many, and their worst is in the table above).
fn print_per_case(cases: &[Box<dyn Case>], counts: &[u64]) {
    println!("\nedge cases, 6 joints: every call's count (call 0 is start), or the most expensive call of a long case");
    println!("{:<16} {:<44} case", "law", "instructions");
    let mut offset = 0;
    for case in cases {
        let own = &counts[offset..offset + case.calls()];
        offset += case.calls();
        if case.joints() != 6 || case.name().starts_with("property-generated") || case.name().contains("recorded") {
            continue;
        }
        let counts = if own.len() <= 6 {
            own.iter().map(ToString::to_string).collect::<Vec<_>>().join(" ")
        } else {
            let (at, max) = own.iter().enumerate().fold((0, 0), |best, (i, &c)| if c > best.1 { (i, c) } else { best });
            format!("max {max} at call {at} of {}", own.len())
        };
        println!("{:<16} {counts:<44} {}", case.law().as_str(), case.name());
    }
}

fn print_times(cases: &[Box<dyn Case>], worst: &BTreeMap<LawAndJoints, WorstCall>) {
    let ghz = bench::step_budget::timing::nominal_ghz();
    println!(
        "\nthe worst calls timed natively (clock read subtracted), warm: 2001 runs with the case run up to the call; cold: 301 runs with 64 MiB written just before it; nominal clock {}",
        ghz.map_or("unknown".to_owned(), |g| format!("{g:.2} GHz"))
    );
    println!(
        "{:<16} {:>6} {:>8} {:>10} {:>10} {:>10} {:>9} {:>9}",
        "law", "joints", "instr", "warm", "cold", "cold max", "IPC warm", "IPC cold"
    );
    for ((law, joints), w) in worst {
        let t = bench::step_budget::timing::time_call(cases[w.case].as_ref(), w.call, 2001, 301);
        let ipc = |ns: f64| ghz.map_or("-".to_owned(), |g| format!("{:.2}", w.instructions as f64 / (ns * g)));
        println!(
            "{:<16} {joints:>6} {:>8} {:>7.0} ns {:>7.0} ns {:>7.0} ns {:>9} {:>9}",
            law.as_str(),
            w.instructions,
            t.warm_median_ns,
            t.cold_median_ns,
            t.cold_max_ns,
            ipc(t.warm_median_ns),
            ipc(t.cold_median_ns)
        );
    }
}

/// The maximum of `steps` S1 steps in a tight loop, pinned to the last CPU.
fn measure_max(steps: u64) -> Result<(), String> {
    let text = std::fs::read_to_string("scenarios/s1.toml").map_err(|e| format!("scenarios/s1.toml: {e}"))?;
    let mut law = controller::ControllerScenario::from_toml_str(&text)
        .and_then(|s| s.build())
        .map_err(|e| format!("scenarios/s1.toml: {e}"))?;
    let pinned = bench::step_timing::pin_to_last_cpu();
    let q = bench::step_timing::s1_like_trajectory();
    eprintln!("step_budget: timing {steps} steps of S1's law");
    let (p, clamps) = bench::step_timing::time_steps(law.as_mut(), &q, steps as usize);
    println!(
        "\n{steps} steps of S1's law (PTPPC, 6 joints) in a tight loop{}, each timed by two clock reads: p50 {} p99 {} p99.99 {} max {} ({clamps} clamps)",
        match pinned {
            Some(cpu) => format!(", pinned to cpu {cpu}"),
            None => ", unpinned".into(),
        },
        format_ns(p.p50),
        format_ns(p.p99),
        format_ns(p.p9999),
        format_ns(p.max)
    );
    Ok(())
}

fn check(path: &Path, worst: &BTreeMap<LawAndJoints, WorstCall>) -> Result<ExitCode, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let budget: Budget = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let exceeded = budget.exceeded(worst);
    if exceeded.is_empty() {
        println!("check: every worst count is within 5 % of {}", path.display());
        return Ok(ExitCode::SUCCESS);
    }
    for line in &exceeded {
        println!("check: {line}");
    }
    println!("check: the worst path grew; if that is intended, write the new figures with --write {}", path.display());
    Ok(ExitCode::from(1))
}
