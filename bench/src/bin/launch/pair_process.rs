//! Starting, watching and stopping the two processes of one pair.

use pair_runtime::console_line;
use pair_runtime::live::LiveArgs;
use pair_runtime::process::options::{ServiceArgs, WaitArgs};
use pair_runtime::records::ReservedFile;
use pair_runtime::records::reserved::STATS_FILE_ROOM;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How long the surviving process of a pair may take to notice its peer is gone and write its
/// records before it is terminated.
const GRACE: Duration = Duration::from_secs(10);

/// Paths of the `plant` and `controller` binaries.
pub struct Binaries {
    plant: PathBuf,
    controller: PathBuf,
}

impl Binaries {
    /// The binaries built beside this launcher (same cargo profile). When started by `cargo run`
    /// they are first brought up to date with the same cargo, so an edit to the controller or
    /// the plant is never run stale.
    pub fn next_to_this_executable() -> Result<Self, String> {
        let exe = std::env::current_exe().map_err(|e| format!("cannot locate the launcher: {e}"))?;
        let dir = exe.parent().unwrap_or(Path::new("."));
        if let Some(cargo) = std::env::var_os("CARGO") {
            let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap_or(Path::new("."));
            let mut build = Command::new(cargo);
            build.current_dir(workspace).args(["build", "--quiet", "-p", "plant", "-p", "controller", "--bins"]);
            if dir.file_name().is_some_and(|p| p == "release") {
                build.arg("--release");
            }
            let status = build.status().map_err(|e| format!("cannot run cargo to build the processes: {e}"))?;
            if !status.success() {
                return Err("building the plant and controller binaries failed (see above)".into());
            }
        }
        let find = |name: &str| {
            let path = dir.join(name);
            if path.exists() {
                Ok(path)
            } else {
                Err(format!(
                    "cannot find the {name} binary at {}; build the workspace first (cargo build --release --workspace)",
                    path.display()
                ))
            }
        };
        Ok(Self { plant: find("plant")?, controller: find("controller")? })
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
    /// Wait strategy.
    pub wait: WaitArgs,
    /// Real-time settings off.
    pub no_rt: bool,
    /// SCHED_FIFO off.
    pub no_fifo: bool,
    /// CPU of the plant's loop.
    pub plant_cpu: usize,
    /// CPU of the controller's loop.
    pub controller_cpu: usize,
    /// Duration override.
    pub duration_s: Option<f64>,
    /// Deadline override.
    pub deadline_us: Option<u64>,
    /// Cycles the run will have.
    pub cycles: u64,
    /// The live stream both processes send, if any.
    pub live: LiveArgs,
}

impl PairOptions {
    /// The options both processes of the pair take (`ProcessArgs`), pinned to `cpu`.
    fn add_process_args(&self, cmd: &mut Command, cpu: usize) {
        let wait = clap::ValueEnum::to_possible_value(&self.wait.wait).expect("every strategy has a name");
        cmd.arg("--scenario")
            .arg(&self.scenario)
            .args(["--pair", &self.pair, "--prefix", &self.service.prefix, "--domain", &self.service.domain])
            .args(["--wait", wait.get_name(), "--spin-us", &self.wait.spin_us.to_string()])
            .args(["--cpu", &cpu.to_string()])
            .arg("--run-dir")
            .arg(&self.run_dir);
        if let Some(url) = &self.live.live {
            cmd.args(["--live", url, "--live-rate-hz", &self.live.live_rate_hz.to_string()]);
        }
    }
}

/// One running pair.
pub struct RunningPair {
    /// Its options.
    pub options: PairOptions,
    /// `summary.json`, its room taken at the start so that a full disk cannot keep it unwritten.
    pub summary_file: ReservedFile,
    plant: Child,
    controller: Child,
    plant_status: Option<ExitStatus>,
    controller_status: Option<ExitStatus>,
    first_exit: Option<Instant>,
}

impl RunningPair {
    /// Starts the controller, then the plant (either order works: both open-or-create).
    pub fn start(
        binaries: &Binaries,
        options: PairOptions,
        progress: &indicatif::MultiProgress,
    ) -> Result<Self, String> {
        std::fs::create_dir_all(&options.run_dir)
            .map_err(|e| format!("cannot create run folder {}: {e}", options.run_dir.display()))?;
        let summary_path = options.run_dir.join("summary.json");
        let summary_file = ReservedFile::create(&summary_path, STATS_FILE_ROOM)
            .map_err(|e| format!("cannot write {}: {e}", summary_path.display()))?;
        let mut controller = Command::new(&binaries.controller);
        controller.arg("run");
        options.add_process_args(&mut controller, options.controller_cpu);
        controller.args(["--log-capacity", &(options.cycles + 16).to_string()]);
        let mut plant = Command::new(&binaries.plant);
        options.add_process_args(&mut plant, options.plant_cpu);
        plant.arg("--progress").stdout(Stdio::piped());
        if options.lockstep {
            plant.arg("--lockstep");
        }
        if options.lockstep || options.no_fifo {
            plant.arg("--no-fifo");
            controller.arg("--no-fifo");
        }
        if options.no_rt {
            plant.arg("--no-rt");
            controller.arg("--no-rt");
        }
        if let Some(d) = options.duration_s {
            plant.args(["--duration-s", &d.to_string()]);
        }
        if let Some(d) = options.deadline_us {
            plant.args(["--deadline-us", &d.to_string()]);
        }
        let controller = controller.spawn().map_err(|e| format!("cannot start the controller: {e}"))?;
        let mut plant = plant.spawn().map_err(|e| format!("cannot start the plant: {e}"))?;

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
        Ok(Self {
            options,
            summary_file,
            plant,
            controller,
            plant_status: None,
            controller_status: None,
            first_exit: None,
        })
    }

    /// Collects exits; terminates a survivor that outlives its peer by more than the grace
    /// period. Returns whether both have exited.
    pub fn poll(&mut self) -> bool {
        if self.plant_status.is_none() {
            self.plant_status = self.plant.try_wait().ok().flatten();
        }
        if self.controller_status.is_none() {
            self.controller_status = self.controller.try_wait().ok().flatten();
        }
        let exited = [self.plant_status.is_some(), self.controller_status.is_some()];
        if exited.iter().any(|e| *e) && self.first_exit.is_none() {
            self.first_exit = Some(Instant::now());
        }
        if exited.iter().all(|e| *e) {
            return true;
        }
        if self.first_exit.is_some_and(|t| t.elapsed() > GRACE) {
            for (child, done, name) in
                [(&mut self.plant, exited[0], "plant"), (&mut self.controller, exited[1], "controller")]
            {
                if !done {
                    console_line!(
                        "launch: pair {}: the {name} did not stop {} s after its peer; killing it",
                        self.options.pair,
                        GRACE.as_secs()
                    );
                    let _ = child.kill();
                }
            }
        }
        false
    }

    /// Sends SIGINT to both processes (a Ctrl-C that reached only the launcher).
    pub fn interrupt(&self) {
        for pid in [self.plant.id(), self.controller.id()] {
            // SAFETY: kill with a child's pid and SIGINT has no memory-safety preconditions.
            unsafe { libc::kill(pid as libc::pid_t, libc::SIGINT) };
        }
    }

    /// Whether (plant, controller) exited with status 0.
    pub fn exit_ok(&self) -> (bool, bool) {
        (self.plant_status.is_some_and(|s| s.success()), self.controller_status.is_some_and(|s| s.success()))
    }
}
