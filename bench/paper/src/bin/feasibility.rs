//! `feasibility`: for a scenario and a control rate, finds by lockstep simulation through the real
//! pair the smallest steady funnel widths α^T_x and α^T_q that the sampled loop still holds, and
//! prints beside them what the sampled-data rule predicts from the model's joint inertias.
//!
//! Rule (derived in docs/model-and-limits.md#sampled-data-limit): near steady state the law damps x
//! with a gain c ≈ k (4/(1+δ))²/α_x², and a loop sampled every h seconds stays stable only while
//! c·h/I < 2, so α_x ≳ √(k (4/(1+δ))² h / (2 I)) per joint, with I the joint's diagonal of the mass
//! matrix D(q0) (armature included). The rule is necessary, not sufficient: the velocity the law sees
//! comes through the tracking differentiator, whose lag makes the measured limit tighter (same doc).
//! "Holds" means: every joint's q̃ and x inside their funnels at every step, no funnel clamp, no
//! torque at its limit (a loop chattering against the actuator limit is not holding), and both
//! inside their steady-state regions from T on.

use bench::summary::Summary;
use clap::Parser;
use controller::ControllerScenario;
use pair_runtime::process::stats::{ControllerStats, read_json};
use paper::{lockstep, sampled_data_rule};
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Command-line options.
#[derive(Parser, Debug)]
#[command(name = "feasibility", version, about = "Smallest funnel widths a sampled loop holds, against the c·h/I rule")]
struct Cli {
    /// Scenario file (default scenarios/s1.toml).
    scenario: Option<PathBuf>,
    /// Control rate, Hz (default: the scenario's 1/run.period_s).
    #[arg(long)]
    rate_hz: Option<f64>,
    /// Relative precision of the search (the answer is within this factor of the true limit).
    #[arg(long, default_value_t = 0.05)]
    precision: f64,
    /// Work folder for the trial runs.
    #[arg(long, default_value = "target/feasibility")]
    work: PathBuf,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("feasibility: error: {e}");
            ExitCode::from(2)
        }
    }
}

/// The scenario text with one value replaced, and the model path made absolute.
fn variant(
    base: &toml::Table,
    scenario_dir: &Path,
    period_s: f64,
    set: &[(&str, &str, f64)],
) -> Result<String, String> {
    let mut t = base.clone();
    for (table, key, value) in set {
        let mut node = &mut t;
        for part in table.split('.') {
            node = node
                .entry(part.to_owned())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| format!("{table} is not a table"))?;
        }
        node.insert((*key).to_owned(), toml::Value::Float(*value));
    }
    let plant = t.entry("plant").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let model = plant.get("model").and_then(|m| m.as_str()).unwrap_or("models/space_arm.urdf").to_owned();
    let absolute = scenario_dir.join(model).canonicalize().map_err(|e| format!("model path: {e}"))?;
    plant.as_table_mut().expect("table").insert("model".into(), toml::Value::String(absolute.display().to_string()));
    let run = t.entry("run").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    run.as_table_mut().ok_or("run is not a table")?.insert("period_s".into(), toml::Value::Float(period_s));
    toml::to_string(&t).map_err(|e| e.to_string())
}

/// Whether the loop held with these settings.
fn holds(launcher: &Path, work: &Path, name: &str, text: &str) -> Result<bool, Box<dyn Error>> {
    std::fs::create_dir_all(work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let file = work.join(format!("{name}.toml"));
    std::fs::write(&file, text).map_err(|e| format!("cannot write {}: {e}", file.display()))?;
    let dir = lockstep::run(launcher, &file, &work.join(name))?;
    let s: Summary = read_json(&dir.join("summary.json"))?;
    let controller: ControllerStats = read_json(&dir.join("controller_stats.json"))?;
    Ok(s.funnel_clamps == 0
        && controller.saturated_steps == 0
        && s.joints.iter().all(|j| {
            [
                j.q_inside_funnel_always,
                j.x_inside_funnel_always,
                j.q_inside_steady_region_after_t,
                j.x_inside_steady_region_after_t,
            ]
            .iter()
            .all(|held| *held == Some(true))
        }))
}

/// Smallest value that holds, by bisection on a log scale to `precision`: from `start` it walks
/// down by factors of 4 until a value fails (or up by factors of 2, to at most `ceiling`, until one
/// holds), then bisects between the last failing and first holding values.
fn smallest_holding(
    start: f64,
    ceiling: f64,
    precision: f64,
    mut try_value: impl FnMut(f64) -> Result<bool, Box<dyn Error>>,
) -> Result<Option<f64>, Box<dyn Error>> {
    let (mut lo, mut hi);
    if try_value(start)? {
        (lo, hi) = (start, start);
        loop {
            lo /= 4.0;
            if lo < start * 1e-6 {
                return Ok(Some(lo));
            }
            if !try_value(lo)? {
                break;
            }
            hi = lo;
        }
    } else {
        (lo, hi) = (start, start);
        loop {
            hi *= 2.0;
            if hi >= ceiling {
                return Ok(None);
            }
            if try_value(hi)? {
                break;
            }
            lo = hi;
        }
    }
    while hi / lo > 1.0 + precision {
        let mid = (lo * hi).sqrt();
        if try_value(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

fn run(cli: Cli) -> Result<(), Box<dyn Error>> {
    let path = cli.scenario.clone().unwrap_or_else(|| PathBuf::from("scenarios/s1.toml"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let scenario = ControllerScenario::from_toml_str(&text)?;
    let run_config = plant::run_config::RunConfig::from_toml_str(&text)?;
    let rate = cli.rate_hz.unwrap_or(1.0 / run_config.period_s);
    if !(rate.is_finite() && (1.0..=100_000.0).contains(&rate)) {
        return Err(format!("--rate-hz {rate} is out of range: allowed 1 to 100000").into());
    }
    if !(cli.precision > 0.0 && cli.precision < 1.0) {
        return Err(format!("--precision {} is out of range: allowed 0 < p < 1", cli.precision).into());
    }
    let h = 1.0 / rate;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let base: toml::Table = text.parse().map_err(|e| format!("{}: {e}", path.display()))?;
    let launcher = lockstep::launcher()?;
    let c = &scenario.controller;

    // The rule's prediction from the model's joint inertias at the initial angles.
    let joints = sampled_data_rule::joint_inertias_and_gains(&text, &dir)?;
    let mut predicted_x: f64 = 0.0;
    println!("scenario {} at {rate} Hz (h = {h} s)", path.display());
    println!("  joint  I (kg m²)    k   rule: α^T_x ≥ √(k(4/(1+δ))²h/(2I))");
    for (j, (inertia, k)) in joints.iter().enumerate() {
        let a = sampled_data_rule::smallest_alpha_x(*inertia, *k, c.delta, h);
        predicted_x = predicted_x.max(a);
        println!("  {:>5}  {inertia:>9.4}  {k:>4}   {a:.4} rad/s", j + 1);
    }

    let work = cli.work.join(path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario"));
    let mut trial = 0;
    let x_ceiling = c.funnel_x.initial.0.iter().copied().fold(f64::INFINITY, f64::min);
    let q_ceiling = c.funnel_q.initial.0.iter().copied().fold(f64::INFINITY, f64::min);
    let x_min =
        smallest_holding(c.funnel_x.steady.0.iter().copied().fold(0.0, f64::max), x_ceiling, cli.precision, |v| {
            trial += 1;
            let t = variant(&base, &dir, h, &[("controller.funnel_x", "steady", v)])?;
            let ok = holds(&launcher, &work, &format!("x{trial}"), &t)?;
            eprintln!("  trial α^T_x = {v:.5}: {}", if ok { "holds" } else { "fails" });
            Ok(ok)
        })?;
    // A narrower q funnel decays faster, raising max H_q; below some α^T_q Theorem 1's ξ > max H_q
    // refuses the configuration before anything runs. That bound is reported separately.
    let mut refused_by_xi = None;
    let q_min =
        smallest_holding(c.funnel_q.steady.0.iter().copied().fold(0.0, f64::max), q_ceiling, cli.precision, |v| {
            trial += 1;
            let t = variant(&base, &dir, h, &[("controller.funnel_q", "steady", v)])?;
            if let Err(e) = ControllerScenario::from_toml_str(&t) {
                eprintln!("  trial α^T_q = {v:.6}: refused ({e})");
                refused_by_xi = Some(refused_by_xi.map_or(v, |r: f64| r.max(v)));
                return Ok(false);
            }
            let ok = holds(&launcher, &work, &format!("q{trial}"), &t)?;
            eprintln!("  trial α^T_q = {v:.6}: {}", if ok { "holds" } else { "fails" });
            Ok(ok)
        })?;
    match x_min {
        Some(v) => println!(
            "smallest α^T_x that holds: {v:.4} rad/s (within {:.0} %); the c·h/I rule predicts {predicted_x:.4} rad/s (ratio {:.2})",
            cli.precision * 100.0,
            v / predicted_x
        ),
        None => {
            println!("the scenario's own α^T_x does not hold at {rate} Hz; the rule predicts ≥ {predicted_x:.4} rad/s")
        }
    }
    match q_min {
        Some(v) => println!(
            "smallest α^T_q that holds (α^T_x as in the scenario): {v:.6} rad{}; the c·h/I rule bounds x only (q̃ is held through x = ξq̃ + ω̃)",
            match refused_by_xi {
                Some(r) => format!(", limited by Theorem 1: at {r:.6} rad and below, max H_q exceeds ξ = {}", c.xi),
                None => String::new(),
            }
        ),
        None => println!("no α^T_q below α⁰_q holds at {rate} Hz"),
    }
    println!("({trial} lockstep runs through the plant/controller pair; trial runs under {})", work.display());
    Ok(())
}
