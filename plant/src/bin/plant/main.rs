//! The `plant` process of a plant/controller pair: simulates the spacecraft and its arm, owns the
//! clock, publishes joint angles every period and applies the controller's torques.

mod cycle_loop;
mod reporter;
mod timing_log;

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// Command-line options.
#[derive(Parser, Debug, Clone)]
#[command(
    name = "plant",
    version,
    about = "Free-floating space manipulator simulator, the plant of a plant/controller pair"
)]
pub struct Args {
    /// Scenario file ([plant] and [run] tables are read; a relative model path is resolved
    /// against the scenario file's folder).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Pair name: services are <prefix>/<pair>/...
    #[arg(long, default_value = ipc_types::service::DEFAULT_PAIR)]
    pub pair: String,
    /// Service-name prefix.
    #[arg(long, default_value = ipc_types::service::DEFAULT_PREFIX)]
    pub prefix: String,
    /// iceoryx2 domain: empty for iceoryx2's default (/tmp/iceoryx2/), or a name of your own
    /// (root /tmp/iceoryx2-NAME/, file prefix iox2_NAME_), e.g. when another user owns the default
    /// directory. Both processes of a pair must use the same domain.
    #[arg(long, env = "SPACE_ARM_DOMAIN", default_value = "")]
    pub domain: String,
    /// Lockstep: wait for every torque and run as fast as the pair can go (default: real time).
    #[arg(long)]
    pub lockstep: bool,
    /// How to wait for torque commands: busy-poll, event, spin-then-sleep.
    #[arg(long, default_value = "spin-then-sleep")]
    pub wait: String,
    /// Spin window of spin-then-sleep after each publish, µs.
    #[arg(long, default_value_t = 100)]
    pub spin_us: u64,
    /// CPU to pin the loop to.
    #[arg(long, default_value_t = 0)]
    pub cpu: usize,
    /// SCHED_FIFO priority of the loop in real-time mode (1-99).
    #[arg(long, default_value_t = 80)]
    pub priority: u8,
    /// Do not apply real-time settings.
    #[arg(long)]
    pub no_rt: bool,
    /// Override run.duration_s, s.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Override run.deadline_us.
    #[arg(long)]
    pub deadline_us: Option<u64>,
    /// Folder for telemetry.csv, timing.csv and plant_stats.json (nothing is written without it).
    #[arg(long)]
    pub run_dir: Option<PathBuf>,
    /// Print `progress <cycle> <total>` lines on stdout every 100 ms.
    #[arg(long)]
    pub progress: bool,
    /// How long to wait for the controller to connect, s.
    #[arg(long, default_value_t = 30.0)]
    pub connect_timeout_s: f64,
    /// Lockstep: silence after which the controller's node is checked, ms. Real time: the
    /// controller is checked after 5 consecutive misses.
    #[arg(long, default_value_t = 200)]
    pub peer_timeout_ms: u64,
}

fn main() -> ExitCode {
    let args = Args::parse();
    cycle_loop::run(&args)
}
