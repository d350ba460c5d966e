//! The `controller` command: offline replay of recorded joint-angle logs.

use clap::{Parser, Subcommand};
use controller::ControllerScenario;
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
    /// Run the controller over a recorded CSV of joint angles (t,q1..q6) and write t,tau1..tau6,status.
    Replay {
        /// Scenario file with [controller] and [reference] tables.
        #[arg(long)]
        config: PathBuf,
        /// Input CSV: header t,q1,q2,q3,q4,q5,q6 (s, rad), one row per control period.
        #[arg(long)]
        input: PathBuf,
        /// Output CSV: header t,tau1,...,tau6,status (s, N m, status bits).
        #[arg(long)]
        output: PathBuf,
    },
}

fn run_replay(config: &Path, input: &Path, output: &Path) -> Result<(), String> {
    let scenario = ControllerScenario::from_file(config).map_err(|e| e.to_string())?;
    let mut law = scenario.build().map_err(|e| e.to_string())?;
    let reader = std::fs::File::open(input).map_err(|e| format!("cannot open input {}: {e}", input.display()))?;
    let writer =
        std::fs::File::create(output).map_err(|e| format!("cannot create output {}: {e}", output.display()))?;
    let summary =
        controller::replay::replay(law.as_mut(), std::io::BufReader::new(reader), std::io::BufWriter::new(writer))
            .map_err(|e| e.to_string())?;
    eprintln!(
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
    let result = match &cli.command {
        Command::Replay { config, input, output } => run_replay(config, input, output),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}
