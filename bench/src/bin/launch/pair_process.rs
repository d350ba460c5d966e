//! Starting, watching and stopping the processes of one pair: the plant and the controller, or,
//! for a pair across two hosts, this host's process and its bridge.

use super::placement::Placement;
use bench::mcap_export::live::Live;
use bench::mcap_export::{Recording, RunInfo};
use pair_runtime::console_line;
use pair_runtime::live::LiveArgs;
use pair_runtime::process::options::{RealtimeArgs, ServiceArgs, TimeoutArgs, WaitArgs};
use pair_runtime::records::ReservedFile;
use pair_runtime::records::reserved::STATS_FILE_ROOM;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How long the surviving process of a pair may take to notice its peer is gone and write its
/// records before it is terminated.
const GRACE: Duration = Duration::from_secs(10);

/// Which of the pair's processes run on this host.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Hosts {
    /// Both, on this host.
    Local,
    /// The plant here, and a plant-side bridge listening on this zenoh endpoint; the controller
    /// runs on the other host.
    RemoteController(String),
    /// The controller here, and a controller-side bridge connecting to this zenoh endpoint; the
    /// plant runs on the other host.
    RemotePlant(String),
}

impl Hosts {
    /// Whether the plant runs on this host.
    pub fn runs_plant(&self) -> bool {
        !matches!(self, Self::RemotePlant(_))
    }

    /// Whether the controller runs on this host.
    pub fn runs_controller(&self) -> bool {
        !matches!(self, Self::RemoteController(_))
    }

    /// (package, binary) of each process this host runs.
    fn binaries(&self) -> Vec<(&'static str, &'static str)> {
        let mut out = Vec::new();
        if self.runs_plant() {
            out.push(("plant", "plant"));
        }
        if self.runs_controller() {
            out.push(("controller", "controller"));
        }
        if *self != Self::Local {
            out.push(("pair-bridge", "bridge"));
        }
        out
    }
}

/// Paths of the `plant`, `controller` and `bridge` binaries.
pub struct Binaries {
    plant: PathBuf,
    controller: PathBuf,
    bridge: PathBuf,
}

impl Binaries {
    /// The binaries built beside this launcher (same cargo profile), of the processes `hosts`
    /// runs here; see [`bench::sibling_binaries`].
    pub fn next_to_this_executable(hosts: &Hosts) -> Result<Self, bench::sibling_binaries::SiblingError> {
        let paths = bench::sibling_binaries::beside_this_executable(&hosts.binaries())?;
        let dir = paths.first().and_then(|p| p.parent()).map(Path::to_path_buf).unwrap_or_default();
        Ok(Self { plant: dir.join("plant"), controller: dir.join("controller"), bridge: dir.join("bridge") })
    }
}

/// Everything that distinguishes one pair.
#[derive(Debug, Clone)]
pub struct PairOptions {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Pair name (distinct service names).
    pub pair: String,
    /// Service prefix and iceoryx2 domain.
    pub service: ServiceArgs,
    /// Run folder.
    pub run_dir: PathBuf,
    /// Lockstep mode.
    pub lockstep: bool,
    /// The plant writes no `telemetry.csv`.
    pub no_telemetry: bool,
    /// The controller writes `controller.f64` instead of `controller.csv`.
    pub f64_log: bool,
    /// Both processes also write their records' binary twins (`--binary-twins`), which the
    /// summary and run.mcap's recorder read instead of parsing the CSVs.
    pub binary_twins: bool,
    /// Wait strategy of the plant and the controller.
    pub wait: WaitArgs,
    /// Wait strategy of the bridge, for a pair across two hosts.
    pub bridge_wait: WaitArgs,
    /// Real-time settings of both processes (lockstep adds `--no-fifo`).
    pub realtime: RealtimeArgs,
    /// Timeouts of both processes.
    pub timeouts: TimeoutArgs,
    /// CPU of the plant's loop.
    pub plant_cpu: usize,
    /// CPU of the controller's loop.
    pub controller_cpu: usize,
    /// Where every pair's loops go (they share CPUs beyond one pair per two).
    pub placement: Placement,
    /// Duration override.
    pub duration_s: Option<f64>,
    /// Deadline override.
    pub deadline_us: Option<u64>,
    /// Cycles the run will have.
    pub cycles: u64,
    /// The live stream both processes send, if any.
    pub live: LiveArgs,
    /// Which processes run on this host.
    pub hosts: Hosts,
    /// zenoh JSON5 configuration of the bridge (TLS), if any.
    pub zenoh_config: Option<PathBuf>,
    /// The bridge's mutual-TLS folder, for a pair across two hosts.
    pub tls_dir: Option<PathBuf>,
    /// The bridge's link is plain TCP.
    pub insecure_tcp: bool,
}

impl PairOptions {
    /// The options both processes of the pair take (`ProcessArgs`), pinned to `cpu`, with the
    /// peer pinned to `peer_cpu`.
    fn add_process_args(&self, cmd: &mut Command, cpu: usize, peer_cpu: usize) {
        cmd.arg("--scenario")
            .arg(&self.scenario)
            .args(["--pair", &self.pair, "--prefix", &self.service.prefix, "--domain", &self.service.domain])
            .args(["--cpu", &cpu.to_string()])
            .arg("--out")
            .arg(&self.run_dir)
            .args(self.timeouts.to_args());
        add_wait_args(cmd, &self.wait);
        // Where the rest of the pair's loops are, for the default wait's placement.
        if self.hosts == Hosts::Local {
            let others = self.placement.loops_on(cpu).saturating_sub(1 + usize::from(peer_cpu == cpu));
            cmd.args(["--peer-cpu", &peer_cpu.to_string(), "--other-loops-on-cpu", &others.to_string()]);
        }
        if let Some(url) = &self.live.live {
            cmd.args(["--live", url, "--live-rate-hz", &self.live.live_rate_hz.to_string()]);
        }
    }

    /// The bridge of a two-host pair, if this host runs one.
    fn bridge_command(&self, binaries: &Binaries) -> Option<Command> {
        let (side, flag, endpoint) = match &self.hosts {
            Hosts::Local => return None,
            Hosts::RemoteController(endpoint) => ("plant", "--listen", endpoint),
            Hosts::RemotePlant(endpoint) => ("controller", "--connect", endpoint),
        };
        let mut cmd = Command::new(&binaries.bridge);
        cmd.args(["--side", side, "--pair", &self.pair, "--prefix", &self.service.prefix])
            .args(["--domain", &self.service.domain])
            .args([flag, endpoint]);
        add_wait_args(&mut cmd, &self.bridge_wait);
        if let Some(config) = &self.zenoh_config {
            cmd.arg("--zenoh-config").arg(config);
        }
        if let Some(dir) = &self.tls_dir {
            cmd.arg("--tls-dir").arg(dir);
        }
        if self.insecure_tcp {
            cmd.arg("--insecure-tcp");
        }
        Some(cmd)
    }

    /// Runs this pair's bridge with `--check` (every option and file validated, nothing opened)
    /// before anything starts, so that a wrong endpoint, TLS file or zenoh configuration is
    /// named at once and leaves no run folder behind. Nothing to check for a local pair.
    pub fn check_bridge(&self, binaries: &Binaries) -> Result<(), String> {
        let Some(mut cmd) = self.bridge_command(binaries) else { return Ok(()) };
        let output =
            cmd.arg("--check").stdin(Stdio::null()).output().map_err(|e| format!("cannot run the bridge: {e}"))?;
        if output.status.success() {
            return Ok(());
        }
        // The bridge's own line already says "bridge PAIR (SIDE side): error: …".
        let stderr = String::from_utf8_lossy(&output.stderr);
        Err(stderr.lines().filter(|l| !l.trim().is_empty()).collect::<Vec<_>>().join("; "))
    }
}

/// `--wait` and `--spin-us` as far as `wait` gives them: an option left out stays the process's
/// default, which adapts to where it runs.
fn add_wait_args(cmd: &mut Command, wait: &WaitArgs) {
    if let Some(kind) = wait.wait {
        let name = clap::ValueEnum::to_possible_value(&kind).expect("every strategy has a name");
        cmd.args(["--wait", name.get_name()]);
    }
    if let Some(spin_us) = wait.spin_us {
        cmd.args(["--spin-us", &spin_us.to_string()]);
    }
}

/// Removes the binary twins of the run folder `run_dir` once the summary and `run.mcap` have
/// read them: they repeat the CSVs' numbers. Twins that stay (they cannot be removed) are said; a
/// file of that name that is not a folder is not the processes' and is left alone.
pub fn remove_binary_twins(run_dir: &Path, pair: &str) {
    let twins = run_dir.join(pair_runtime::records::binary_twin::DIR);
    if !std::fs::symlink_metadata(&twins).is_ok_and(|m| m.is_dir()) {
        return;
    }
    match std::fs::remove_dir_all(&twins) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            console_line!(
                "launch: pair {pair}: cannot remove {} ({e}); it repeats the CSVs' rows and may be deleted",
                twins.display()
            );
        }
        _ => {}
    }
}

/// One process of a running pair.
struct Member {
    name: &'static str,
    child: Child,
    status: Option<ExitStatus>,
    /// SIGKILL was sent: a killed process can take a while to be reaped (tearing down a large
    /// locked log), and the polls in between must not kill and report it again.
    killed: bool,
}

impl Member {
    /// Starts `cmd` as the pair's `name` and adds it to `members`.
    fn spawn<'a>(members: &'a mut Vec<Self>, name: &'static str, cmd: &mut Command) -> Result<&'a mut Child, String> {
        let child = cmd.spawn().map_err(|e| format!("cannot start the {name}: {e}"))?;
        members.push(Self { name, child, status: None, killed: false });
        Ok(&mut members.last_mut().expect("just pushed").child)
    }
}

/// One running pair.
pub struct RunningPair {
    /// Its options.
    pub options: PairOptions,
    /// `summary.json`, its room taken at the start so that a full disk cannot keep it unwritten.
    pub summary_file: ReservedFile,
    members: Vec<Member>,
    first_exit: Option<Instant>,
    interrupted_after_refusal: bool,
    /// `run.mcap`, written while the pair runs (none across two hosts or with `--no-mcap`).
    recording: Option<Recording>,
}

impl RunningPair {
    /// Starts the bridge if any, the controller, then the plant, those of them that run on this
    /// host (either order works: all open-or-create).
    pub fn start(
        binaries: &Binaries,
        options: PairOptions,
        progress: &indicatif::MultiProgress,
    ) -> Result<Self, String> {
        // The processes would refuse these names only after the launcher had started them.
        ipc_types::ServiceNames::new(&options.service.prefix, &options.pair)
            .map_err(|e| format!("pair {}: {e}", options.pair))?;
        std::fs::create_dir_all(&options.run_dir)
            .map_err(|e| format!("cannot create run folder {}: {e}", options.run_dir.display()))?;
        let summary_path = options.run_dir.join("summary.json");
        let summary_file = ReservedFile::create(&summary_path, STATS_FILE_ROOM)
            .map_err(|e| format!("cannot write {}: {e}", summary_path.display()))?;
        let mut controller = Command::new(&binaries.controller);
        controller.arg("run");
        options.add_process_args(&mut controller, options.controller_cpu, options.plant_cpu);
        controller.args(["--log-capacity", &(options.cycles + 16).to_string()]);
        if options.f64_log {
            controller.arg("--f64-log");
        }
        let mut plant = Command::new(&binaries.plant);
        options.add_process_args(&mut plant, options.plant_cpu, options.controller_cpu);
        plant.arg("--progress").stdout(Stdio::piped());
        if options.no_telemetry {
            plant.arg("--no-telemetry");
        }
        if options.binary_twins {
            plant.arg("--binary-twins");
            controller.arg("--binary-twins");
        }
        if options.lockstep {
            // The controller cannot tell lockstep at start; its default wait depends on it.
            plant.arg("--lockstep");
            controller.arg("--lockstep");
        }
        // Lockstep is a batch computation: no SCHED_FIFO, whatever was asked.
        let realtime = RealtimeArgs { no_fifo: options.realtime.no_fifo || options.lockstep, ..options.realtime };
        plant.args(realtime.to_args());
        controller.args(realtime.to_args());
        if let Some(d) = options.duration_s {
            plant.args(["--duration-s", &d.to_string()]);
        }
        if let Some(d) = options.deadline_us {
            plant.args(["--deadline-us", &d.to_string()]);
        }
        let mut members = Vec::new();
        if let Some(mut bridge) = options.bridge_command(binaries) {
            // Only the real run writes its counts (the check runs before the run folder exists).
            bridge.arg("--stats-out").arg(options.run_dir.join("bridge_stats.json"));
            Member::spawn(&mut members, "bridge", &mut bridge)?;
        }
        if options.hosts.runs_controller() {
            Member::spawn(&mut members, "controller", &mut controller)?;
        }
        if !options.hosts.runs_plant() {
            return Ok(Self {
                options,
                summary_file,
                members,
                first_exit: None,
                interrupted_after_refusal: false,
                recording: None,
            });
        }
        let plant = Member::spawn(&mut members, "plant", &mut plant)?;

        let bar = progress.add(indicatif::ProgressBar::new(options.cycles));
        bar.set_style(
            indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} cycles ({eta} left)")
                .expect("static template")
                .progress_chars("=> "),
        );
        bar.set_prefix(options.pair.clone());
        let stdout = plant.stdout.take().expect("piped");
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(stdout).lines().map_while(Result::ok) {
                if let Some(Ok(done)) = line.strip_prefix("progress ").and_then(|r| r.split(' ').next()).map(str::parse)
                {
                    bar.set_position(done);
                }
            }
            bar.finish_and_clear();
        });
        Ok(Self { options, summary_file, members, first_exit: None, interrupted_after_refusal: false, recording: None })
    }

    /// Starts writing `run.mcap` while the pair runs (and serving it live with `live`).
    pub fn record(&mut self, info: &RunInfo, live: Option<Live>) -> Result<(), String> {
        let recording = Recording::start(&self.options.run_dir, info, live, self.options.binary_twins)
            .map_err(|e| format!("pair {}: cannot record run.mcap: {e}", self.options.pair))?;
        self.recording = Some(recording);
        Ok(())
    }

    /// The recording of `run.mcap`, to finish once the run folder's other files are written.
    pub fn take_recording(&mut self) -> Option<Recording> {
        self.recording.take()
    }

    /// Collects exits; terminates a survivor that outlives its peer by more than the grace
    /// period. Returns whether both have exited.
    pub fn poll(&mut self) -> bool {
        for m in &mut self.members {
            if m.status.is_none() {
                m.status = m.child.try_wait().ok().flatten();
                // Its record files are final: the recorder may read to their ends.
                if m.status.is_some()
                    && let Some(recording) = &self.recording
                {
                    match m.name {
                        "plant" => recording.plant_exited(),
                        "controller" => recording.controller_exited(),
                        _ => {}
                    }
                }
            }
        }
        if self.members.iter().any(|m| m.status.is_some()) && self.first_exit.is_none() {
            self.first_exit = Some(Instant::now());
        }
        if self.members.iter().all(|m| m.status.is_some()) {
            return true;
        }
        // A bridge that refused the pair (exit 2: it is taken, or the link's options) leaves the
        // local process nothing to wait for: it is interrupted at once rather than after GRACE.
        if self.bridge_refused() && !self.interrupted_after_refusal {
            self.interrupted_after_refusal = true;
            self.interrupt();
        }
        if self.first_exit.is_some_and(|t| t.elapsed() > GRACE) {
            for m in self.members.iter_mut().filter(|m| m.status.is_none() && !m.killed) {
                m.killed = true;
                console_line!(
                    "launch: pair {}: the {} did not stop {} s after its peer; killing it",
                    self.options.pair,
                    m.name,
                    GRACE.as_secs()
                );
                let _ = m.child.kill();
            }
        }
        false
    }

    /// Sends SIGINT to every process of the pair (a Ctrl-C that reached only the launcher).
    pub fn interrupt(&self) {
        for m in &self.members {
            // SAFETY: kill with a child's pid and SIGINT has no memory-safety preconditions.
            unsafe { libc::kill(m.child.id() as libc::pid_t, libc::SIGINT) };
        }
    }

    /// Whether this host's bridge exited with the invalid-input code (2): it refused the pair
    /// (taken by another bridge of this side, or options the other side refused).
    pub fn bridge_refused(&self) -> bool {
        self.members.iter().any(|m| m.name == "bridge" && m.status.is_some_and(|s| s.code() == Some(2)))
    }

    /// Whether every process of the pair on this host exited with status 0.
    pub fn exit_ok(&self) -> bool {
        self.members.iter().all(|m| m.status.is_some_and(|s| s.success()))
    }
}
