//! `sweep`: runs a scenario through the real plant/controller pair, in lockstep, at every point
//! of a grid over its keys, and writes one `sweep.csv` with every point's results, plus heat
//! maps (two swept keys) or line plots (one).
//!
//! ```sh
//! sweep scenarios/s5.toml --set controller.traditional_ppc.decay_rate_per_s=0.02:2:15:log \
//!     --set controller.funnel_x.steady=0.01:0.5:15:log --out runs/s5-grid
//! sweep scenarios/s5.toml --set … --plan runs/s5-grid     # points and commands.txt only
//! sweep --collect runs/s5-grid                            # after the commands ran elsewhere
//! sweep --finish-point runs/s5-grid p0007                 # what each planned command ends with
//! ```
//! Run again with the same options, an interrupted sweep runs only the points it lacks: it
//! resumes only when the `--set` options, the scenario's content and the model's content match
//! what the folder's `sweep.json` records. The folder's `sweep.lock` is taken before anything in
//! it is written; a second sweep in a live sweep's folder is refused, naming its pid.

use clap::Parser;
use pair_runtime::process::options::ScenarioArg;
use paper::sweep::plan::Plan;
use paper::sweep::point_scenario::BaseScenario;
use paper::sweep::{plots, runner, table};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;

/// A line on stdout; a closed stdout (`sweep … | head`) does not stop the sweep.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// A line on stderr, as [`say`].
macro_rules! esay {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Command-line options.
#[derive(Parser, Debug)]
#[command(
    name = "sweep",
    version,
    about = "Run a scenario over a grid of its keys through the real pair, in lockstep, into one sweep.csv"
)]
struct Cli {
    /// Scenario file (TOML) the points start from.
    #[command(flatten)]
    scenario: ScenarioArg,
    /// A swept key and its values: KEY=a:b:n (linear), KEY=a:b:n:log (log-spaced) or
    /// KEY=v1,v2,… ; KEY is a dotted path the scenario file sets (controller.funnel_x.steady,
    /// run.period_s). Repeat for a grid; the first key varies slowest.
    #[arg(long = "set", value_name = "KEY=SPEC")]
    sets: Vec<String>,
    /// Sweep folder (default runs/sweep-<scenario>); run the same command again to resume.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Points run at once (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Only write the points and commands.txt into this folder, for a batch scheduler.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "collect"])]
    plan: Option<PathBuf>,
    /// Gather the results of a planned sweep whose commands have run into its sweep.csv.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "scenario_positional", "sets", "out", "jobs"])]
    collect: Option<PathBuf>,
    /// The launch binary the commands call (default: the one beside this program); a planned
    /// point is finished by the `sweep` beside it.
    #[arg(long)]
    launcher: Option<PathBuf>,
    /// Finish planned point POINT of the sweep in DIR after its launch (each line of a plan's
    /// commands.txt ends with it): its row of sweep.csv into its run folder's row.csv, its
    /// per-cycle records removed.
    #[arg(
        long,
        num_args = 2,
        value_names = ["DIR", "POINT"],
        conflicts_with_all = ["scenario", "scenario_positional", "sets", "out", "jobs", "plan", "collect", "keep_runs"]
    )]
    finish_point: Option<Vec<PathBuf>>,
    /// Keep every point's per-cycle records (by default a finished point keeps its summary and
    /// stats, and a planned one its row too; the records it was computed from are removed).
    #[arg(long)]
    keep_runs: bool,
    /// Columns of sweep.csv to draw (heat map for two swept keys, line plot for one).
    #[arg(long, value_delimiter = ',', default_value = "holds,q_funnel_usage,peak_tau_nm,saturated_steps_after_1s")]
    plot: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    no_progress: bool,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            esay!("sweep: error: {e}");
            ExitCode::from(2)
        }
    }
}

/// The plan of the sweep the options describe, written into `dir`.
fn plan(cli: &Cli, dir: &std::path::Path) -> Result<Plan, Box<dyn Error>> {
    let path = cli
        .scenario
        .path()
        .map(PathBuf::from)
        .ok_or("give the scenario file the sweep starts from (e.g. scenarios/s5.toml)")?;
    // The options are checked before the scenario is read.
    paper::sweep::plan::grid_of(&cli.sets)?;
    let base = BaseScenario::read(&path)?;
    let launcher = match &cli.launcher {
        Some(l) => l.clone(),
        None => paper::lockstep::launcher()?,
    };
    Ok(Plan::create(dir, &base, &cli.sets, launcher, cli.keep_runs)?)
}

/// Draws the plots of a finished table and prints where they are.
fn draw(plan: &Plan, table_path: &std::path::Path, metrics: &[String]) -> Result<(), Box<dyn Error>> {
    let columns = table::read_columns(table_path)?;
    for file in plots::draw_metrics(&plan.dir, plan.grid(), &columns, metrics)? {
        say!("  plot: {}", file.display());
    }
    Ok(())
}

fn run(cli: Cli) -> Result<ExitCode, Box<dyn Error>> {
    if let Some(jobs) = cli.jobs
        && !(1..=64).contains(&jobs)
    {
        return Err(format!("--jobs {jobs} is out of range: allowed 1 to 64").into());
    }
    if let Some([dir, point]) = cli.finish_point.as_deref() {
        let plan = Plan::open(dir)?;
        runner::finish_point(&plan, &point.to_string_lossy())?;
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(dir) = &cli.collect {
        let plan = Plan::open(dir)?;
        let report = runner::collect(&plan)?;
        say!("sweep: {} of {} points collected into {}", report.found, plan.grid().len(), report.table.display());
        if !report.missing.is_empty() {
            say!("sweep: {} points have no finished run yet: {}", report.missing.len(), report.missing.join(", "));
            return Ok(ExitCode::from(1));
        }
        draw(&plan, &report.table, &cli.plot)?;
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(dir) = &cli.plan {
        let plan = plan(&cli, dir)?;
        say!(
            "sweep: {} points planned in {}; run its commands.txt from that folder (one line per point), then sweep --collect {}",
            plan.grid().len(),
            dir.display(),
            dir.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let stem = cli.scenario.path().and_then(|p| p.file_stem()).and_then(|s| s.to_str()).unwrap_or("scenario");
    let dir = cli.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(format!("sweep-{stem}")));
    let plan = plan(&cli, &dir)?;
    let jobs = cli.jobs.unwrap_or_else(runner::default_jobs);
    let options = runner::RunOptions { jobs, keep_runs: cli.keep_runs, progress: !cli.no_progress };
    let total = plan.grid().len();
    let report = runner::run(&plan, options)?;
    if report.already_done > 0 {
        say!("sweep: resumed: {} of {total} points were already in sweep.csv", report.already_done);
    }
    let minutes = report.wall_s / 60.0;
    say!(
        "sweep: {} points run in {:.1} s with --jobs {jobs} ({:.1} points per minute); sweep.csv: {}",
        report.ran,
        report.wall_s,
        if minutes > 0.0 { report.ran as f64 / minutes } else { 0.0 },
        report.table.display()
    );
    for f in &report.failed {
        say!("sweep: failed: {f}");
    }
    if report.not_run > 0 {
        say!("sweep: interrupted with {} points not run; run the same command again to resume", report.not_run);
        return Ok(ExitCode::from(1));
    }
    if !report.failed.is_empty() {
        say!(
            "sweep: {} points failed; their logs are in {}/runs; run again to retry them",
            report.failed.len(),
            dir.display()
        );
        return Ok(ExitCode::from(1));
    }
    draw(&plan, &report.table, &cli.plot)?;
    Ok(ExitCode::SUCCESS)
}
