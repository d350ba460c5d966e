//! The `plant` process of a plant/controller pair: simulates the spacecraft and its arm, owns the
//! clock, publishes joint angles every period and applies the controller's torques.

mod cycle_loop;
mod live_fields;
mod reporter;
mod timing_log;

use clap::Parser;
use pair_runtime::process::options::ProcessArgs;
use std::process::ExitCode;

/// CPU the plant's loop is pinned to unless `--cpu` says otherwise.
pub const DEFAULT_CPU: usize = 0;

/// Command-line options.
#[derive(Parser, Debug, Clone)]
#[command(
    name = "plant",
    version,
    about = "Free-floating space manipulator simulator, the plant of a plant/controller pair"
)]
pub struct Args {
    /// Options every pair process takes. The scenario's [plant] and [run] tables are read; a
    /// relative model path is resolved against the scenario file's folder. In real time the
    /// controller is checked after 5 consecutive misses, in lockstep after the peer timeout.
    #[command(flatten)]
    pub process: ProcessArgs,
    /// Lockstep: wait for every torque and run as fast as the pair can go (default: real time).
    #[arg(long)]
    pub lockstep: bool,
    /// Override run.duration_s, s.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Override run.deadline_us.
    #[arg(long)]
    pub deadline_us: Option<u64>,
    /// Print `progress <cycle> <total>` lines on stdout every 100 ms.
    #[arg(long)]
    pub progress: bool,
    /// Write no telemetry.csv (the state and torques of every cycle), only timing.csv and the
    /// stats: for batch runs whose results come from the controller's records and the timing,
    /// such as sweep points. The live stream still carries the state.
    #[arg(long)]
    pub no_telemetry: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    cycle_loop::run(&args).into()
}
