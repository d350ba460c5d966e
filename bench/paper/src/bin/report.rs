//! `report`: runs the paper's scenarios in lockstep through the real plant/controller pair and
//! writes a report folder with `REPORT.md` (the claims of section 4, each with its measured value
//! and whether it holds) and `claims.json`.

use clap::Parser;
use controller::ControllerScenario;
use ipc_types::JOINT_COUNT;
use paper::claims::{RunFacts, evaluate, markdown_table};
use paper::figures::{Figure, FigureRun, draw_all};
use paper::sweep::point_result::PointResult;
use paper::sweep_claims::{S4_RATES, S5_GRID};
use plant::config::PlantConfig;
use plant::model::ArmModel;
use std::collections::BTreeMap;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Every scenario the report knows, in report order, with what the paper shows of it.
const SCENARIOS: [(&str, &str); 6] = [
    ("s1", "set-point, base PD and disturbance on, T = 20 s (Figs 4–10)"),
    ("s2", "S1 without base PD and disturbance (Figs 11–12)"),
    ("s3", "S1 with T = 30 s (Figs 13–14)"),
    ("s4", "time-varying reference, eq. (51), as printed but started on the reference (Figs 15–17)"),
    ("s4_holdable", "S4 with α^T_x = 0.1 rad/s, the closest setting that holds at 1 kHz"),
    ("s5", "traditional PPC, eq. (52) on x only (Figs 18–20)"),
];

/// Command-line options.
#[derive(Parser, Debug)]
#[command(name = "report", version, about = "Reproduce the paper's scenarios and check its claims")]
struct Cli {
    /// Output folder.
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Comma-separated scenario names (default: all of s1, s2, s3, s4, s4_holdable, s5).
    #[arg(long, value_delimiter = ',')]
    scenarios: Vec<String>,
    /// Folder holding the scenario files.
    #[arg(long, default_value = "scenarios")]
    scenario_dir: PathBuf,
    /// Also settle the claims that need sweeps (S5 over a 15 × 15 grid of β × α^∞, S4 as printed
    /// over 1–100 kHz) into <out>/sweeps; several minutes (a sweep resumes if interrupted).
    #[arg(long)]
    sweeps: bool,
    /// Points run at once in the sweeps (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("report: error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<(), Box<dyn Error>> {
    let known: Vec<&str> = SCENARIOS.iter().map(|(n, _)| *n).collect();
    let chosen: Vec<String> =
        if cli.scenarios.is_empty() { known.iter().map(|s| s.to_string()).collect() } else { cli.scenarios.clone() };
    for name in &chosen {
        if !known.contains(&name.as_str()) {
            return Err(format!("unknown scenario {name:?}; allowed: {}", known.join(", ")).into());
        }
    }
    let launch = paper::lockstep::launcher()?;
    std::fs::create_dir_all(&cli.out).map_err(|e| format!("cannot create {}: {e}", cli.out.display()))?;

    let mut runs = BTreeMap::new();
    let mut scenarios = BTreeMap::new();
    let mut models = BTreeMap::new();
    for name in &chosen {
        let scenario = cli.scenario_dir.join(format!("{name}.toml"));
        eprintln!("report: running {} in lockstep", scenario.display());
        let dir = paper::lockstep::run(&launch, &scenario, &cli.out.join("runs").join(name))?;
        runs.insert(name.clone(), RunFacts::read(&dir)?);
        scenarios.insert(name.clone(), ControllerScenario::from_file(&scenario)?);
        models.insert(name.clone(), scenario_model(&scenario)?);
    }

    let figure_runs: Vec<(String, FigureRun)> = chosen
        .iter()
        .map(|n| {
            let run = FigureRun {
                dir: cli.out.join("runs").join(n).join("pair0"),
                facts: &runs[n],
                scenario: &scenarios[n],
                model: &models[n],
            };
            (n.clone(), run)
        })
        .collect();
    let mut figures = draw_all(&cli.out, &figure_runs)?;

    let mut claims = evaluate(&runs)?;
    if cli.sweeps {
        let (more_claims, more_figures) = sweep_claims(&cli, &scenarios)?;
        claims.extend(more_claims);
        figures.extend(more_figures);
    }
    let json = serde_json::to_string_pretty(&claims)?;
    let write = |name: &str, text: String| {
        let path = cli.out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    write("claims.json", json + "\n")?;
    write("REPORT.md", report_markdown(&chosen, &runs, &claims, &figures, &cli.out))?;
    for c in &claims {
        println!("{:<5} {}: {}", if c.holds { "holds" } else { "NO" }, c.id, c.measured);
    }
    println!("report written to {}", cli.out.join("REPORT.md").display());
    Ok(())
}

/// The arm a scenario file's `[plant]` table names, loaded as its plant loads it.
fn scenario_model(scenario: &Path) -> Result<ArmModel<JOINT_COUNT>, Box<dyn Error>> {
    let config = PlantConfig::from_toml_file(scenario)?;
    Ok(config.load_model(scenario.parent().unwrap_or(Path::new(".")))?)
}

/// The three claims settled by sweeps, and their figures.
fn sweep_claims(
    cli: &Cli,
    scenarios: &BTreeMap<String, ControllerScenario>,
) -> Result<(Vec<paper::claims::Claim>, Vec<Figure>), Box<dyn Error>> {
    let s1 = scenarios.get("s1").ok_or("--sweeps compares against S1: include s1 in --scenarios")?;
    let s1_result = PointResult::read(&cli.out.join("runs/s1/pair0"), s1)?;
    let jobs = cli.jobs.unwrap_or_else(paper::sweep::runner::default_jobs);
    let sweeps = cli.out.join("sweeps");
    let (s5, s5_columns) =
        paper::sweep_claims::sweep(&cli.scenario_dir.join("s5.toml"), &S5_GRID, &sweeps.join("s5_grid"), jobs)?;
    let (mut claims, mut figures) = paper::sweep_claims::s5_claims(&cli.out, &s5_columns, s5.grid(), &s1_result)?;
    let s4_path = cli.scenario_dir.join("s4.toml");
    let (s4, s4_columns) = paper::sweep_claims::sweep(&s4_path, &S4_RATES, &sweeps.join("s4_rate"), jobs)?;
    let (claim, figure) = paper::sweep_claims::s4_claim(&cli.out, &s4_path, &s4_columns, s4.grid())?;
    claims.push(claim);
    figures.push(figure);
    Ok((claims, figures))
}

fn report_markdown(
    chosen: &[String],
    runs: &BTreeMap<String, RunFacts>,
    claims: &[paper::claims::Claim],
    figures: &[Figure],
    out: &Path,
) -> String {
    let mut md = String::from("# Reproducing the paper's simulations\n\n");
    md.push_str(
        "Generated by `cargo run --release -p paper --bin report`. Every scenario ran in lockstep \
         through the real plant and controller processes over iceoryx2 (1 kHz control period, 40 s \
         simulated). Run folders with every CSV and histogram are under `runs/`.\n\n## Claims of section 4\n\n",
    );
    md.push_str(&markdown_table(claims));
    if claims.iter().any(|c| c.scenarios.contains("swept")) {
        md.push_str(&format!(
            "\nThe swept rows come from `cargo run --release -p paper --bin report -- --sweeps`, which runs (or \
             resumes) two sweeps, each point a lockstep run through the real pair: S5 over `{}` and `{}`, and \
             S4 over `{}` (with `{}`). The same sweeps by hand: `sweep scenarios/s5.toml --set {} --set {}`. \
             Their tables: `sweeps/s5_grid/sweep.csv`, `sweeps/s4_rate/sweep.csv`.\n",
            S5_GRID[0], S5_GRID[1], S4_RATES[0], S4_RATES[1], S5_GRID[0], S5_GRID[1]
        ));
    }
    md.push_str("\n## Scenarios\n\n| scenario | what | law | peak \\|τ\\| (N m) | funnel clamps | last settling (s) |\n|---|---|---|---|---|---|\n");
    for name in chosen {
        let Some(run) = runs.get(name) else { continue };
        let what = SCENARIOS.iter().find(|(n, _)| n == name).map_or("", |(_, w)| *w);
        md.push_str(&format!(
            "| {name} | {what} | {} | {:.3} | {} | {} |\n",
            run.summary.law,
            run.peak_torque(),
            run.summary.funnel_clamps,
            match run.latest_settling() {
                t if t.is_finite() => format!("{t:.3}"),
                _ => "never".into(),
            }
        ));
    }
    md.push_str("\n## Figures\n\n");
    for f in figures {
        md.push_str(&format!("### {}\n\n![{}]({})\n\n", f.caption, f.caption, f.file));
    }
    md.push_str(&format!(
        "\nDeviations from the paper and the choices it leaves open are stated at the top of each scenario \
         file (`scenarios/*.toml`). Report folder: `{}`.\n",
        out.display()
    ));
    md
}
