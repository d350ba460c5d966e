//! The `controller` command: the controller process of a plant/controller pair (`run`), and
//! offline replay of recorded joint-angle logs (`replay`).

mod answer_timing;
mod live_fields;
mod run_loop;

use clap::{Args, Parser, Subcommand};
use controller::ControllerScenario;
use controller::replay;
use pair_runtime::console_line;
use pair_runtime::process::exit::ProcessExit;
use pair_runtime::process::options::ProcessArgs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "controller", version, about = "PTPPC/TD controller for a 6-DoF space manipulator")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run as the controller process of a pair: receive sensor samples over iceoryx2, answer each
    /// with a torque command.
    Run(RunArgs),
    /// Run the controller over recorded joint angles (a CSV t,q1..q6, or a run folder's
    /// telemetry) and write t,tau1..tau6,status.
    #[command(group(clap::ArgGroup::new("samples").required(true).args(["input", "from_run"])))]
    Replay {
        /// Scenario file with [controller] and [reference] tables (`--config` is the older name).
        #[arg(long = "scenario", alias = "config", value_name = "FILE")]
        config: PathBuf,
        /// Input CSV: header t,q1,q2,q3,q4,q5,q6 (s, rad), one row per control period; or a
        /// plant's telemetry.csv (its t_s and q1_rad..q6_rad columns are read).
        #[arg(long)]
        input: Option<PathBuf>,
        /// A run folder (a pair's, or a launch folder of one pair): replays the joint angles its
        /// plant recorded in telemetry.csv.
        #[arg(long, value_name = "RUN_DIR")]
        from_run: Option<PathBuf>,
        /// Output CSV: header t,tau1,...,tau6,status (s, N m, status bits).
        #[arg(long)]
        output: PathBuf,
    },
}

/// Options of `controller run`.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Options every pair process takes.
    #[command(flatten)]
    pub process: ProcessArgs,
    /// Steps the log holds, allocated up front (the default is 60 s at 1 kHz; `launch` sizes it to
    /// the run). Later steps are answered and counted but not logged, with a warning at the end.
    #[arg(long, default_value_t = 60_000)]
    pub log_capacity: usize,
    /// The plant runs in lockstep (`launch --lockstep` says so): the default wait then polls as a
    /// lockstep pair should where it runs (`wait::placement`); nothing else changes.
    #[arg(long)]
    pub lockstep: bool,
    /// Write the per-step log as `controller.f64` (the CSV header line, then each row's numbers
    /// as little-endian f64) instead of `controller.csv`: for batch runs whose log is read back
    /// once and dropped (`launch --f64-log`, which sweep points use).
    #[arg(long)]
    pub f64_log: bool,
}

/// CPU the controller's loop is pinned to unless `--cpu` says otherwise.
pub const DEFAULT_CPU: usize = 1;

/// The file to replay: `--input`, or the telemetry of the `--from-run` folder (clap requires one).
fn replay_input(input: &Option<PathBuf>, from_run: &Option<PathBuf>) -> Result<PathBuf, String> {
    match (input, from_run) {
        (Some(input), _) => Ok(input.clone()),
        (None, Some(dir)) => replay::run_telemetry(dir).map_err(|e| e.to_string()),
        (None, None) => Err("give --input FILE or --from-run RUN_DIR".to_owned()),
    }
}

fn run_replay(config: &Path, input: &Path, output: &Path) -> Result<(), String> {
    let scenario = ControllerScenario::from_file(config).map_err(|e| e.to_string())?;
    let mut law = scenario.build().map_err(|e| e.to_string())?;
    // Nothing is opened for writing before the output is known to be neither input; the output
    // then appears only if the whole replay succeeds (see `controller::replay::replay_file`).
    replay::refuse_output_among_inputs(output, &[("--config", config), ("--input", input)])
        .map_err(|e| e.to_string())?;
    let summary = replay::replay_file(law.as_mut(), input, output).map_err(|e| e.to_string())?;
    console_line!(
        "replayed {} samples through {} ({} rejected, {} with a funnel clamp) into {}",
        summary.samples,
        law.name(),
        summary.rejected,
        summary.clamped,
        output.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match &cli.command {
        Command::Replay { config, input, from_run, output } => {
            match replay_input(input, from_run).and_then(|input| run_replay(config, &input, output)) {
                Ok(()) => ProcessExit::Ok.into(),
                Err(message) => {
                    console_line!("error: {message}");
                    ProcessExit::InvalidInput.into()
                }
            }
        }
        Command::Run(args) => run_loop::run(args).into(),
    }
}
