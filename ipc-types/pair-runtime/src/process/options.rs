//! Command-line options shared by the plant, the controller and the launcher, flattened into
//! each program's own options with `#[command(flatten)]`.

use crate::domain::{Domain, DomainError};
use crate::live::{LiveArgs, LiveTarget, LiveTargetError};
use crate::wait::{PlacedWait, Placement, WaitKind, WaitStrategy, place};
use clap::Args;
use ipc_types::{ServiceNameError, ServiceNames};
use std::path::PathBuf;
use thiserror::Error;

/// Where the pair's services live: prefix and iceoryx2 domain.
#[derive(Args, Debug, Clone, PartialEq, Eq)]
pub struct ServiceArgs {
    /// Service-name prefix: services are PREFIX/PAIR/...
    #[arg(long, default_value = ipc_types::service::DEFAULT_PREFIX)]
    pub prefix: String,
    /// iceoryx2 domain: empty for iceoryx2's default (/tmp/iceoryx2/), or a name of your own
    /// (root /tmp/iceoryx2-NAME/, file prefix iox2_NAME_), e.g. when another user owns the
    /// default directory. Both processes of a pair must use the same domain.
    #[arg(long, env = "SPACE_ARM_DOMAIN", default_value = "")]
    pub domain: String,
}

impl ServiceArgs {
    /// The validated domain.
    pub fn domain(&self) -> Result<Domain, DomainError> {
        Domain::from_option(Some(&self.domain))
    }
}

/// How both processes wait for their next sample. Either option given makes the strategy
/// explicit, and it is then used as given; with neither, the default adapts to where the process
/// runs ([`crate::wait::place`]).
#[derive(Args, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WaitArgs {
    /// How to wait for the peer's samples [default: spin-then-sleep where this process has a CPU
    /// to itself (pinned, the peer known to be on another CPU, no other loop on this one); elsewhere
    /// event waits in real time, yield-then-sleep in lockstep].
    #[arg(long, value_enum)]
    pub wait: Option<WaitKind>,
    /// Spin window of spin-then-sleep (or yield-then-sleep) around the expected arrival, µs
    /// (0-100000) [default: 100].
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=100_000))]
    pub spin_us: Option<u64>,
}

impl WaitArgs {
    /// The strategy when `--wait` is not given.
    pub const DEFAULT_KIND: WaitKind = WaitKind::SpinThenSleep;
    /// The spin window when `--spin-us` is not given, µs.
    pub const DEFAULT_SPIN_US: u64 = 100;

    /// The strategy these options name (the default where none is given).
    pub fn strategy(&self) -> WaitStrategy {
        WaitStrategy::new(self.kind(), self.spin_us())
    }

    /// The strategy's kind, given or the default.
    pub fn kind(&self) -> WaitKind {
        self.wait.unwrap_or(Self::DEFAULT_KIND)
    }

    /// The spin window, given or the default, µs.
    pub fn spin_us(&self) -> u64 {
        self.spin_us.unwrap_or(Self::DEFAULT_SPIN_US)
    }

    /// Whether `--wait` or `--spin-us` was given: the strategy is then kept wherever the process
    /// runs.
    pub fn given(&self) -> bool {
        self.wait.is_some() || self.spin_us.is_some()
    }
}

/// The scenario file, as every program names it: `--scenario FILE`. The launcher and the sweep
/// also take it as their first argument (`launch scenarios/s5.toml`), the older form.
#[derive(Args, Debug, Clone, Default, PartialEq, Eq)]
pub struct ScenarioArg {
    /// Scenario file (TOML), as the first argument; the same as --scenario.
    #[arg(value_name = "SCENARIO", conflicts_with = "scenario")]
    pub scenario_positional: Option<PathBuf>,
    /// Scenario file (TOML) [launch's default: scenarios/s1.toml].
    #[arg(long = "scenario", value_name = "FILE")]
    pub scenario: Option<PathBuf>,
}

impl ScenarioArg {
    /// The scenario file given, in either form.
    pub fn path(&self) -> Option<&std::path::Path> {
        self.scenario.as_deref().or(self.scenario_positional.as_deref())
    }
}

/// Real-time settings of a pair process's loop, which the launcher passes to both processes.
#[derive(Args, Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealtimeArgs {
    /// SCHED_FIFO priority of the loop (1-99).
    #[arg(long, default_value_t = Self::DEFAULT_PRIORITY, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub priority: u8,
    /// Do not apply real-time settings (memory locking, pinning, SCHED_FIFO).
    #[arg(long)]
    pub no_rt: bool,
    /// Real time without SCHED_FIFO: memory locking and pinning still apply (e.g. for lockstep
    /// runs, which are batch computations rather than real-time ones).
    #[arg(long)]
    pub no_fifo: bool,
}

impl RealtimeArgs {
    /// The loop's SCHED_FIFO priority unless `--priority` says otherwise: above the kernel's
    /// threaded interrupt handlers (50) and below its own real-time threads (99).
    pub const DEFAULT_PRIORITY: u8 = 80;

    /// The same options as command-line arguments, for a child process.
    pub fn to_args(&self) -> Vec<String> {
        let mut args = vec!["--priority".to_owned(), self.priority.to_string()];
        if self.no_rt {
            args.push("--no-rt".into());
        }
        if self.no_fifo {
            args.push("--no-fifo".into());
        }
        args
    }
}

/// How long a pair process waits for its peer, and when the peer's silence counts; the launcher
/// passes them to both processes.
#[derive(Args, Debug, Clone, Copy, PartialEq)]
pub struct TimeoutArgs {
    /// Silence after which the peer's node is checked, ms (1-60000).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=60_000))]
    pub peer_timeout_ms: u64,
    /// Silence after which a peer that is alive but does not answer is reported as stalled, ms
    /// (1-600000). The plant then applies zero torque in real time, and ends a lockstep run.
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u64).range(1..=600_000))]
    pub stall_timeout_ms: u64,
    /// How long to wait for the peer to connect, s (0-3600).
    #[arg(long, default_value_t = 30.0)]
    pub connect_timeout_s: f64,
}

impl TimeoutArgs {
    /// Checks what clap's parsers cannot: the connect timeout's range.
    pub fn validate(&self) -> Result<(), OptionsError> {
        if !(0.0..=3600.0).contains(&self.connect_timeout_s) {
            return Err(OptionsError::ConnectTimeout(self.connect_timeout_s));
        }
        Ok(())
    }

    /// The same options as command-line arguments, for a child process.
    pub fn to_args(&self) -> [String; 6] {
        [
            "--peer-timeout-ms".into(),
            self.peer_timeout_ms.to_string(),
            "--stall-timeout-ms".into(),
            self.stall_timeout_ms.to_string(),
            "--connect-timeout-s".into(),
            self.connect_timeout_s.to_string(),
        ]
    }
}

/// Options every pair process takes.
#[derive(Args, Debug, Clone)]
pub struct ProcessArgs {
    /// Scenario file (TOML).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Pair name: services are PREFIX/PAIR/...
    #[arg(long, default_value = ipc_types::service::DEFAULT_PAIR)]
    pub pair: String,
    /// Service prefix and domain.
    #[command(flatten)]
    pub service: ServiceArgs,
    /// Wait strategy.
    #[command(flatten)]
    pub wait: WaitArgs,
    /// CPU to pin the loop to (default: 0 for the plant, 1 for the controller).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// CPU the peer's loop is pinned to, if known (the launcher gives it): the default wait spins
    /// only when the peer is known to run on another CPU.
    #[arg(long)]
    pub peer_cpu: Option<usize>,
    /// Loops of other pairs pinned to this process's CPU (the launcher gives it): the default wait
    /// does not spin beside them.
    #[arg(long, default_value_t = 0)]
    pub other_loops_on_cpu: usize,
    /// Real-time settings of the loop.
    #[command(flatten)]
    pub realtime: RealtimeArgs,
    /// Folder for the process's records (nothing is written without it); `--run-dir` is the
    /// older name of the same option.
    #[arg(long = "out", alias = "run-dir", value_name = "DIR")]
    pub run_dir: Option<PathBuf>,
    /// Also write each CSV record file's rows as binary numbers into `DIR/.binary-rows/`
    /// (`pair_runtime::records::binary_twin`), for a launcher that reads them back without
    /// parsing text and then removes them.
    #[arg(long, requires = "run_dir")]
    pub binary_twins: bool,
    /// How long to wait for the peer, and when its silence counts.
    #[command(flatten)]
    pub timeouts: TimeoutArgs,
    /// The live stream of this process's records (off unless `--live` is given).
    #[command(flatten)]
    pub live: LiveArgs,
}

/// Why the shared options were refused.
#[derive(Debug, Error)]
pub enum OptionsError {
    /// A service name part is not allowed.
    #[error(transparent)]
    ServiceName(#[from] ServiceNameError),
    /// The domain name is not allowed, or its directory belongs to another user.
    #[error(transparent)]
    Domain(#[from] DomainError),
    /// `--connect-timeout-s` is not a finite number in range.
    #[error("--connect-timeout-s {0} is out of range: allowed 0 to 3600 s")]
    ConnectTimeout(f64),
    /// `--live` or `--live-rate-hz` is not allowed.
    #[error(transparent)]
    Live(#[from] LiveTargetError),
}

/// The shared options, validated.
#[derive(Debug, Clone)]
pub struct ValidatedProcessArgs {
    /// The four service names of the pair.
    pub names: ServiceNames,
    /// The iceoryx2 domain, checked to be usable by this user.
    pub domain: Domain,
    /// The wait strategy: as given, or the default until [`Self::place_wait`] adapts it.
    pub strategy: WaitStrategy,
    /// Whether the strategy was given on the command line (it is then kept as given).
    pub wait_given: bool,
    /// The peer's CPU, if the launcher said.
    pub peer_cpu: Option<usize>,
    /// Other pairs' loops on this process's CPU, as the launcher said.
    pub other_loops_on_cpu: usize,
    /// Connect timeout, ns.
    pub connect_timeout_ns: u64,
    /// Peer timeout, ns.
    pub peer_timeout_ns: u64,
    /// Stall timeout, ns.
    pub stall_timeout_ns: u64,
    /// Where to stream the records live, if anywhere.
    pub live: Option<LiveTarget>,
}

impl ProcessArgs {
    /// Validates the names, the domain (and that this user may use its directories) and the
    /// timeouts.
    pub fn validate(&self) -> Result<ValidatedProcessArgs, OptionsError> {
        let names = ServiceNames::new(&self.service.prefix, &self.pair)?;
        let domain = self.service.domain()?;
        domain.check_access()?;
        self.timeouts.validate()?;
        Ok(ValidatedProcessArgs {
            names,
            domain,
            strategy: self.wait.strategy(),
            wait_given: self.wait.given(),
            peer_cpu: self.peer_cpu,
            other_loops_on_cpu: self.other_loops_on_cpu,
            connect_timeout_ns: (self.timeouts.connect_timeout_s * 1e9) as u64,
            peer_timeout_ns: self.timeouts.peer_timeout_ms * 1_000_000,
            stall_timeout_ns: self.timeouts.stall_timeout_ms * 1_000_000,
            live: self.live.validate()?,
        })
    }
}

impl ValidatedProcessArgs {
    /// The wait for where this process runs: observes the placement (call it after
    /// [`crate::realtime::apply`], which may pin the thread) and adapts the default strategy to
    /// it ([`crate::wait::place`]); `lockstep` is the plant's mode (a lockstep pair keeps its
    /// spin). The caller runs its loop with the result's `effective` strategy.
    pub fn place_wait(&self, lockstep: bool) -> PlacedWait {
        let placement = Placement::observe(self.peer_cpu, self.other_loops_on_cpu, lockstep);
        place(self.strategy, self.wait_given, &placement)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        process: ProcessArgs,
    }

    #[test]
    fn defaults_parse_and_validate() {
        let cli = Cli::try_parse_from(["x", "--scenario", "s.toml"]).unwrap();
        let v = cli.process.validate().unwrap();
        assert_eq!(v.names.sensor, "space_arm/pair0/sensor");
        assert_eq!(v.strategy, WaitStrategy::SpinThenSleep { spin_ns: 100_000 });
        assert!(!v.wait_given);
        assert_eq!((v.peer_cpu, v.other_loops_on_cpu), (None, 0));
        assert_eq!(v.peer_timeout_ns, 200_000_000);
    }

    #[test]
    fn an_unknown_wait_strategy_is_refused_with_the_allowed_ones() {
        let err = Cli::try_parse_from(["x", "--scenario", "s", "--wait", "nap"]).err().unwrap().to_string();
        assert!(err.contains("busy-poll") && err.contains("event") && err.contains("spin-then-sleep"), "{err}");
    }

    #[test]
    fn either_wait_option_given_makes_the_strategy_explicit_even_at_its_default_value() {
        let parse = |extra: &[&str]| {
            let mut words = vec!["x", "--scenario", "s"];
            words.extend_from_slice(extra);
            Cli::try_parse_from(words).unwrap().process.validate().unwrap()
        };
        for given in [&["--wait", "spin-then-sleep"][..], &["--spin-us", "100"], &["--wait", "event"]] {
            assert!(parse(given).wait_given, "{given:?}");
        }
        let v = parse(&["--spin-us", "20", "--peer-cpu", "0", "--other-loops-on-cpu", "1"]);
        assert_eq!(v.strategy, WaitStrategy::SpinThenSleep { spin_ns: 20_000 });
        assert_eq!((v.peer_cpu, v.other_loops_on_cpu), (Some(0), 1));
    }

    #[test]
    fn out_of_range_numbers_are_refused_before_anything_starts() {
        assert!(Cli::try_parse_from(["x", "--scenario", "s", "--priority", "0"]).is_err());
        assert!(Cli::try_parse_from(["x", "--scenario", "s", "--peer-timeout-ms", "0"]).is_err());
        assert!(Cli::try_parse_from(["x", "--scenario", "s", "--spin-us", "100001"]).is_err());
        assert!(Cli::try_parse_from(["x", "--scenario", "s", "--peer-cpu", "-1"]).is_err());
        for bad in ["-1", "NaN", "1e9"] {
            let cli = Cli::try_parse_from(["x", "--scenario", "s", &format!("--connect-timeout-s={bad}")]).unwrap();
            let err = cli.process.validate().unwrap_err();
            assert!(err.to_string().contains("allowed 0 to 3600 s"), "{err}");
        }
    }
}
