//! The `controller` command: the controller process of a plant/controller pair (`run`), and
//! offline replay of recorded joint-angle logs (`replay`).

mod run_loop;

use clap::{Args, Parser, Subcommand};
use controller::ControllerScenario;
use ipc_types::transport::WaitStrategy;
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

/// Options of `controller run`.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Scenario file with [controller] and [reference] tables.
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
    /// How to wait for sensor samples: busy-poll, event, spin-then-sleep.
    #[arg(long, default_value = "spin-then-sleep")]
    pub wait: String,
    /// Spin window of spin-then-sleep around the expected arrival, µs.
    #[arg(long, default_value_t = 100)]
    pub spin_us: u64,
    /// CPU to pin the loop to.
    #[arg(long, default_value_t = 1)]
    pub cpu: usize,
    /// SCHED_FIFO priority of the loop (1-99).
    #[arg(long, default_value_t = 80)]
    pub priority: u8,
    /// Do not apply real-time settings (memory locking, pinning, SCHED_FIFO).
    #[arg(long)]
    pub no_rt: bool,
    /// Keep normal scheduling (lock memory and pin only), e.g. for lockstep runs, which are
    /// batch computations rather than real-time ones.
    #[arg(long)]
    pub no_fifo: bool,
    /// Folder for controller.csv and controller_stats.json (nothing is written without it).
    #[arg(long)]
    pub run_dir: Option<PathBuf>,
    /// Steps the log holds (allocated up front; later steps are counted, not logged).
    #[arg(long, default_value_t = 60_000)]
    pub log_capacity: usize,
    /// Silence after which the plant's node is checked and, if it is gone, the run ends, ms.
    #[arg(long, default_value_t = 200)]
    pub peer_timeout_ms: u64,
    /// How long to wait for the first sample before giving up, s.
    #[arg(long, default_value_t = 30.0)]
    pub connect_timeout_s: f64,
}

impl RunArgs {
    /// The wait strategy named by `--wait` and `--spin-us`.
    pub fn wait_strategy(&self) -> Result<WaitStrategy, String> {
        WaitStrategy::parse(&self.wait, self.spin_us)
    }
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
    ipc_types::console_line!(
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
        Command::Replay { config, input, output } => match run_replay(config, input, output) {
            Ok(()) => ExitCode::SUCCESS,
            Err(message) => {
                ipc_types::console_line!("error: {message}");
                ExitCode::from(2)
            }
        },
        Command::Run(args) => run_loop::run(args),
    }
}
