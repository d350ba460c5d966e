//! `launch`: runs a scenario as plant/controller pairs, each pair two processes over iceoryx2,
//! and writes one run folder per pair with `summary.json`, `telemetry.csv`, `controller.csv`,
//! `timing.csv`, the latency histograms (`*.hgrm`, `histograms.hlog`) and `run.mcap`. With
//! `--remote-controller` / `--remote-plant` it runs one side of a pair across two hosts: this
//! host's process and its `bridge`, and summarises what this side's files give.

mod baseline;
mod export;
mod pair_process;
mod phases;
mod placement;

use bench::summary::{
    Summarized, format_host_side, format_table, summarize, summarize_host_side, write_histograms, write_histograms_of,
};
use clap::Parser;
use controller::ControllerScenario;
use ipc_types::JOINT_COUNT;
use pair_process::{Hosts, PairOptions, RunningPair};
use pair_runtime::live::LiveArgs;
use pair_runtime::process::options::{RealtimeArgs, ScenarioArg, ServiceArgs, TimeoutArgs, WaitArgs};
use pair_runtime::{console_line, shutdown};
use plant::config::PlantConfig;
use plant::run_config::RunConfig;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Command-line options.
#[derive(Parser, Debug)]
#[command(name = "launch", version, about = "Run a scenario as plant/controller process pairs and summarise the run")]
struct Cli {
    /// Scenario file (TOML) [default: scenarios/s1.toml].
    #[command(flatten)]
    scenario: ScenarioArg,
    /// Pairs to run side by side, each with its own service names and run folder (1-16).
    #[arg(long, default_value_t = 1)]
    pairs: usize,
    /// Lockstep: the plant waits for every torque and runs as fast as the pair can go.
    #[arg(long)]
    lockstep: bool,
    /// Output folder [default: runs/<scenario>-<unix time>]; pair i writes to <DIR>/pair<i>.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Override run.duration_s of the scenario, s.
    #[arg(long)]
    duration_s: Option<f64>,
    /// Override run.deadline_us of the scenario.
    #[arg(long)]
    deadline_us: Option<u64>,
    /// Wait strategy of both processes (and of the bridge across two hosts). Across two hosts the
    /// plant and the controller sleep on the event unless --wait or --spin-us is given: see
    /// `pair_wait`.
    #[command(flatten)]
    wait: WaitArgs,
    /// Real-time settings of both processes.
    #[command(flatten)]
    realtime: RealtimeArgs,
    /// Timeouts of both processes.
    #[command(flatten)]
    timeouts: TimeoutArgs,
    /// Service prefix and iceoryx2 domain of every pair.
    #[command(flatten)]
    service: ServiceArgs,
    /// No progress bar.
    #[arg(long)]
    no_progress: bool,
    /// The CPUs the loops are pinned to, e.g. 2,3 (default: every CPU this process may run on).
    /// Pair i's plant goes on the (2i)th CPU listed and its controller on the next; in lockstep,
    /// with fewer than two CPUs a pair, pair i's both loops go on the ith.
    #[arg(long, value_name = "LIST", value_parser = placement::parse_cpu_list)]
    cpus: Option<placement::CpuList>,
    /// Do not write run.mcap (it takes disk for a long run; batch runs may skip it).
    #[arg(long)]
    no_mcap: bool,
    /// The plant writes no telemetry.csv (its state and torques of every cycle): a batch run
    /// that needs only the summary, the controller's records and the timing saves the writing.
    /// Only with --no-mcap, which is made from it.
    #[arg(long, requires = "no_mcap")]
    no_telemetry: bool,
    /// The controller writes its per-step log as controller.f64 instead of controller.csv: the
    /// CSV's header line, then each row's numbers as little-endian f64, the same values. For
    /// batch runs (sweep points): no number of the log is formatted or parsed, by the summary or
    /// by run.mcap's recorder. Not across hosts, not with --foxglove.
    #[arg(long, conflicts_with_all = ["remote_controller", "remote_plant", "foxglove"])]
    f64_log: bool,
    /// Serve run.mcap's channels live to Foxglove (its WebSocket protocol) on HOST:PORT while the
    /// run goes on (default 127.0.0.1:8765; port 0 picks a free one). One local pair; not with
    /// --no-mcap (the recorder feeds it).
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, default_missing_value = bench::mcap_export::live::DEFAULT_ADDRESS,
        conflicts_with_all = ["no_mcap", "remote_controller", "remote_plant"])]
    foxglove: Option<String>,
    /// Messages per second of simulated time on each live Foxglove channel (0 < rate <= the
    /// control rate); run.mcap keeps every cycle.
    #[arg(long, default_value_t = bench::mcap_export::live::DEFAULT_RATE_HZ, value_name = "HZ", requires = "foxglove")]
    foxglove_rate_hz: f64,
    /// Do not measure the machine baseline (the wake-up lateness of a 1 ms timer on the pairs'
    /// CPUs, with their placement and policy) before a real-time run.
    #[arg(long)]
    no_baseline: bool,
    /// Length of the machine baseline, s (0.1-600).
    #[arg(long, default_value_t = 2.0, value_parser = baseline::parse_seconds)]
    baseline_s: f64,
    /// Run nothing: write RUN_DIR/run.mcap from that run folder's files (after --no-mcap, or a
    /// launcher that was killed), with the scenario argument as the scenario the run used
    /// (default scenarios/s1.toml), and --pair naming the pair if summary.json does not.
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = [
        "pairs", "lockstep", "out", "duration_s", "deadline_us", "wait", "spin_us", "no_rt", "no_fifo", "priority", "cpus",
        "peer_timeout_ms", "stall_timeout_ms", "connect_timeout_s",
        "no_mcap", "no_telemetry", "f64_log", "foxglove", "live", "live_rate_hz", "remote_controller", "remote_plant", "zenoh_config",
    ])]
    export_mcap: Option<PathBuf>,
    /// Live stream of both processes' records to a UDP receiver (PlotJuggler's UDP JSON source).
    #[command(flatten)]
    live: LiveArgs,
    /// Two hosts, the plant's: run the plant and a bridge listening on this zenoh endpoint (e.g.
    /// quic/0.0.0.0:7447, with --tls-dir); the controller's host runs `launch --remote-plant`.
    #[arg(long, value_name = "ENDPOINT")]
    remote_controller: Option<String>,
    /// Two hosts, the controller's: run the controller and a bridge connecting to this zenoh
    /// endpoint (the plant's host, e.g. quic/192.0.2.10:7447, with --tls-dir).
    #[arg(long, value_name = "ENDPOINT")]
    remote_plant: Option<String>,
    /// Name of a two-host pair, the same on both hosts (default pair0); only with
    /// --remote-controller or --remote-plant.
    #[arg(long)]
    pair: Option<String>,
    /// zenoh JSON5 configuration of the bridge (timeouts, buffers), with --remote-controller or
    /// --remote-plant; the launcher's options override its endpoints and TLS.
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<PathBuf>,
    /// This host's mutual-TLS files for the bridge, as `bridge certs --out DIR` writes them
    /// (ca.pem and plant.* or controller.*), with --remote-controller or --remote-plant.
    #[arg(long, value_name = "DIR")]
    tls_dir: Option<PathBuf>,
    /// The bridge's link is plain TCP without authentication (tcp/… endpoints): anyone who
    /// reaches the port can join the pair. Recorded in the summary.
    #[arg(long, conflicts_with = "tls_dir")]
    insecure_tcp: bool,
    /// Whether --wait or --spin-us was given (set from the parsed matches, not an option).
    #[arg(skip)]
    wait_given: bool,
}

/// The plant's and the controller's wait strategy. Across two hosts a round trip takes far longer
/// than a spin window, which there only takes a core from the bridge and zenoh, whose threads
/// carry the sample: the bridged round trip is measurably closer to the raw zenoh floor when
/// both sleep on the event (docs/performance.md, "Two hosts"; docs/two-hosts.md). So, across
/// hosts and unless the user chose, both sleep on the event; the bridge keeps the default, since
/// its answers come at once.
fn pair_wait(cli: &Cli, hosts: &Hosts) -> WaitArgs {
    if *hosts == Hosts::Local || cli.wait_given {
        cli.wait
    } else {
        WaitArgs { wait: Some(pair_runtime::wait::WaitKind::Event), ..cli.wait }
    }
}

/// `launch`'s exit code for a run whose processes all ended well but in which the arm was not
/// controlled for a stretch (the summary's `control_lost`).
const CONTROL_LOST_EXIT: u8 = 4;

fn main() -> ExitCode {
    let matches = <Cli as clap::CommandFactory>::command().get_matches();
    let mut cli = match <Cli as clap::FromArgMatches>::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let wait_given = ["wait", "spin_us"]
        .iter()
        .any(|id| matches.value_source(id).is_some_and(|s| s != clap::parser::ValueSource::DefaultValue));
    cli.wait_given = wait_given;
    match run(cli) {
        Ok(code) => code,
        Err(message) => {
            console_line!("launch: error: {message}");
            ExitCode::from(2)
        }
    }
}

/// Runs what the command line asks: validate it all, plan the pairs, start them, wait for them,
/// then summarise each and write its files.
fn run(cli: Cli) -> Result<ExitCode, String> {
    if let Some(dir) = &cli.export_mcap {
        return export::export_mcap(dir, cli.scenario.path(), cli.pair.as_deref());
    }
    let mut phases = phases::Phases::start();
    let checked = validate(&cli)?;
    shutdown::install_handler();
    let options = plan(&cli, &checked)?;
    for pair in &options {
        pair.check_bridge(&checked.binaries)?;
    }
    let progress = indicatif::MultiProgress::new();
    if cli.no_progress {
        progress.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let (mut pairs, baseline_written) = start(&cli, &checked, options, &progress)?;
    phases.spawned();
    wait_for(&mut pairs);
    phases.exited();
    progress.clear().ok();
    let code = finish(&cli, &checked, pairs, baseline_written, &mut phases);
    if checked.hosts == Hosts::Local {
        print_line(&format!("  wall: {phases}"));
    }
    Ok(code)
}

/// What [`validate`] checked and read before anything starts.
struct Checked {
    scenario_path: PathBuf,
    /// The scenario file's name without extension, which names the pairs and the default folder.
    stem: String,
    controller_scenario: ControllerScenario,
    /// The run settings, with the command line's overrides.
    run_config: RunConfig,
    hosts: Hosts,
    /// The launcher's output folder (pair i writes to `<out>/pair<i>`).
    out: PathBuf,
    /// The iceoryx2 domain, as the console line names it.
    domain: String,
    binaries: pair_process::Binaries,
    /// `--foxglove`, validated.
    foxglove: Option<bench::mcap_export::live::LiveServer>,
    /// Where the loops go, with `--cpus` checked.
    placement: placement::Placement,
}

/// Checks the scenario, the overrides and options, the output folder and the binaries: a run
/// that would fail does so here, before any process starts.
fn validate(cli: &Cli) -> Result<Checked, String> {
    let scenario_path = cli.scenario.path().map_or_else(|| PathBuf::from("scenarios/s1.toml"), PathBuf::from);
    if !scenario_path.exists() {
        return Err(format!(
            "scenario file {} not found; give one with --scenario FILE or as the first argument (see scenarios/)",
            scenario_path.display()
        ));
    }
    let controller_scenario = ControllerScenario::from_file(&scenario_path).map_err(|e| e.to_string())?;
    let plant_config = PlantConfig::from_toml_file(&scenario_path).map_err(|e| e.to_string())?;
    let scenario_dir = scenario_path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
    plant_config.load_model::<JOINT_COUNT>(&scenario_dir).map_err(|e| e.to_string())?;
    let mut run_config = RunConfig::from_toml_file(&scenario_path).map_err(|e| e.to_string())?;
    if let Some(d) = cli.duration_s {
        run_config.duration_s = d;
    }
    if let Some(d) = cli.deadline_us {
        run_config.deadline_us = d;
    }
    run_config.validate().map_err(|e| format!("{e} (from the command line)"))?;
    cli.live.validate().map_err(|e| e.to_string())?;
    cli.timeouts.validate().map_err(|e| e.to_string())?;
    if !(1..=16).contains(&cli.pairs) {
        return Err(format!("--pairs {} is out of range: allowed 1 to 16", cli.pairs));
    }
    let hosts = hosts(cli)?;
    let stem = scenario_path.file_stem().and_then(|s| s.to_str()).unwrap_or("run").to_owned();
    let out = cli.out.clone().unwrap_or_else(|| {
        let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        PathBuf::from("runs").join(format!("{stem}-{secs}"))
    });
    let domain = cli.service.domain().map_err(|e| e.to_string())?;
    domain.check_access().map_err(|e| e.to_string())?;
    // A run folder is never reused silently: an earlier run's files would mix with this one's.
    if std::fs::read_dir(&out).is_ok_and(|mut entries| entries.next().is_some()) {
        return Err(format!(
            "run folder {} already holds files (an earlier run?); give another --out or remove it",
            out.display()
        ));
    }
    let binaries = pair_process::Binaries::next_to_this_executable(&hosts).map_err(|e| e.to_string())?;
    let foxglove = match &cli.foxglove {
        Some(_) if cli.pairs > 1 => {
            return Err(format!("--foxglove serves one pair; --pairs {} asks for more", cli.pairs));
        }
        Some(address) => Some(
            bench::mcap_export::live::LiveServer::parse(address, cli.foxglove_rate_hz, run_config.period_ns())
                .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    let placement = placement::Placement::new(
        cli.cpus.as_ref().map(|c| c.0.as_slice()),
        &pair_runtime::realtime::allowed_cpus(),
        cli.pairs,
        cli.lockstep,
    )
    .map_err(|e| e.to_string())?;
    Ok(Checked {
        placement,
        foxglove,
        scenario_path,
        stem,
        controller_scenario,
        run_config,
        hosts,
        out,
        domain: domain.to_string(),
        binaries,
    })
}

/// The options of every pair, placed as `checked.placement` says; every pair's names are checked before the
/// first pair starts (a scenario named at the length limit gives pair 10 a longer name than pair
/// 0). Warns of a placement that shares CPUs between loops.
fn plan(cli: &Cli, checked: &Checked) -> Result<Vec<PairOptions>, String> {
    let hosts = &checked.hosts;
    if let Some(warning) = oversubscription_warning(cli.pairs, checked.placement.cpu_count(), hosts, cli) {
        console_line!("launch: warning: {warning}");
    }
    let pair_name = |i: usize| match &cli.pair {
        Some(name) => name.clone(),
        None if *hosts != Hosts::Local => ipc_types::service::DEFAULT_PAIR.to_owned(),
        None => format!("{}-{}-{i}", sanitize(&checked.stem), std::process::id()),
    };
    for i in 0..cli.pairs {
        ipc_types::ServiceNames::new(&cli.service.prefix, &pair_name(i))
            .map_err(|e| format!("pair {}: {e} (the pair is named after the scenario file)", pair_name(i)))?;
    }
    Ok((0..cli.pairs)
        .map(|i| (i, checked.placement.loop_cpus(i)))
        .map(|(i, (plant_cpu, controller_cpu))| PairOptions {
            scenario: checked.scenario_path.clone(),
            pair: pair_name(i),
            service: cli.service.clone(),
            run_dir: checked.out.join(format!("pair{i}")),
            lockstep: cli.lockstep,
            no_telemetry: cli.no_telemetry,
            f64_log: cli.f64_log,
            // Across hosts the launcher does not read the records back (each side's summary is
            // its own).
            binary_twins: *hosts == Hosts::Local,
            wait: pair_wait(cli, hosts),
            bridge_wait: cli.wait,
            realtime: cli.realtime,
            timeouts: cli.timeouts,
            plant_cpu,
            controller_cpu,
            placement: checked.placement.clone(),
            duration_s: cli.duration_s,
            deadline_us: cli.deadline_us,
            cycles: checked.run_config.cycles(),
            live: cli.live.clone(),
            hosts: hosts.clone(),
            zenoh_config: cli.zenoh_config.clone(),
            tls_dir: cli.tls_dir.clone(),
            insecure_tcp: cli.insecure_tcp,
        })
        .collect())
}

/// Measures the machine baseline, starts every pair and writes the baseline into their folders;
/// returns the pairs and whether the baseline was written.
fn start(
    cli: &Cli,
    checked: &Checked,
    options: Vec<PairOptions>,
    progress: &indicatif::MultiProgress,
) -> Result<(Vec<RunningPair>, bool), String> {
    let machine_baseline = baseline::measure_before_start(cli, &checked.hosts, &checked.placement)?;
    // Bound before any process starts: a taken port stops the run before it begins.
    let mut live = match &checked.foxglove {
        Some(server) => {
            let live = server.start().map_err(|e| e.to_string())?;
            console_line!(
                "launch: Foxglove live on ws://{}:{} (Foxglove: Open connection, Foxglove WebSocket; one message per channel every {} cycle(s))",
                server.host,
                live.port(),
                server.every_cycles
            );
            Some(live)
        }
        None => None,
    };
    let pairs = options
        .into_iter()
        .map(|options| {
            let mut pair = RunningPair::start(&checked.binaries, options, progress)?;
            if !cli.no_mcap && checked.hosts == Hosts::Local {
                pair.record(&run_info(cli, checked, &pair.options.pair), live.take())?;
            }
            Ok(pair)
        })
        .collect::<Result<Vec<_>, String>>()?;
    let baseline_written = baseline::write_after_start(machine_baseline.as_ref(), &pairs);
    console_line!(
        "launch: {} pair(s) of {} ({} s simulated, {} mode, iceoryx2 domain {}), writing to {}",
        cli.pairs,
        checked.scenario_path.display(),
        checked.run_config.duration_s,
        if cli.lockstep { "lockstep" } else { "real-time" },
        checked.domain,
        checked.out.display()
    );
    match &checked.hosts {
        Hosts::Local => {}
        Hosts::RemoteController(endpoint) => console_line!(
            "launch: plant side of two-host pair {}: the plant and a bridge listening on {endpoint} run here; the controller runs on the other host (launch --remote-plant)",
            pairs[0].options.pair
        ),
        Hosts::RemotePlant(endpoint) => console_line!(
            "launch: controller side of two-host pair {}: the controller and a bridge connecting to {endpoint} run here; the plant runs on the other host (launch --remote-controller)",
            pairs[0].options.pair
        ),
    }
    Ok((pairs, baseline_written))
}

/// What run.mcap's recorder knows of pair `pair` beyond its folder.
fn run_info(cli: &Cli, checked: &Checked, pair: &str) -> bench::mcap_export::RunInfo {
    bench::mcap_export::RunInfo {
        pair: pair.to_owned(),
        scenario: checked.scenario_path.clone(),
        lockstep: cli.lockstep,
        period_ns: checked.run_config.period_ns(),
        cycles_planned: checked.run_config.cycles(),
        controller_log_binary: cli.f64_log,
    }
}

/// Waits for every process; on Ctrl-C passes the signal on and keeps waiting, so that they write
/// what they recorded.
fn wait_for(pairs: &mut [RunningPair]) {
    let mut forwarded = false;
    while pairs.iter_mut().any(|p| !p.poll()) {
        if shutdown::requested() && !forwarded {
            pairs.iter().for_each(RunningPair::interrupt);
            forwarded = true;
        }
        // Short: the summary and run.mcap's last rows wait on the exit being seen.
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Summarises each pair and writes its files; returns the launcher's exit code.
fn finish(
    cli: &Cli,
    checked: &Checked,
    pairs: Vec<RunningPair>,
    baseline_written: bool,
    phases: &mut phases::Phases,
) -> ExitCode {
    let mut all_ok = baseline_written;
    let mut control_lost = false;
    let mut refused = false;
    for pair in pairs {
        if pair.bridge_refused() {
            // Nothing crossed, so there is nothing to summarise.
            refused = true;
            console_line!(
                "launch: pair {}: the bridge refused the pair (its line above says why); nothing crossed",
                pair.options.pair
            );
            continue;
        }
        all_ok &= pair.exit_ok();
        if checked.hosts != Hosts::Local {
            all_ok &= summarize_one_side(pair, &checked.hosts, checked.run_config.duration_s);
            continue;
        }
        let (dir, name) = (pair.options.run_dir.clone(), pair.options.pair.clone());
        let mut pair = pair;
        let recording = pair.take_recording();
        let (ok, lost, loop_s) = summarize_local(cli, checked, pair);
        phases.summarized(loop_s);
        all_ok &= ok;
        control_lost |= lost;
        // Also without a summary (a process was killed): run.mcap then holds what the CSVs hold.
        if let Some(recording) = recording
            && let Err(e) = recording.finish()
        {
            all_ok = false;
            console_line!("launch: pair {name}: cannot write run.mcap: {e}");
        }
        pair_process::remove_binary_twins(&dir, &name);
        phases.recorded();
        print_line(&format!("  run folder: {}", dir.display()));
    }
    if refused {
        ExitCode::from(2)
    } else if !all_ok || shutdown::requested() {
        ExitCode::from(1)
    } else if control_lost {
        // Every process ran to its end, but the arm went without control for a stretch.
        ExitCode::from(CONTROL_LOST_EXIT)
    } else {
        ExitCode::SUCCESS
    }
}

/// Prints the table of a local pair, then writes its files (on a full disk the histograms may
/// fail; summary.json has its room reserved since the pair started). Returns whether all went
/// well, whether the arm went without control for a stretch, and the loop's wall time, s.
fn summarize_local(cli: &Cli, checked: &Checked, pair: RunningPair) -> (bool, bool, Option<f64>) {
    let (dir, name) = (pair.options.run_dir.clone(), pair.options.pair.clone());
    let Summarized { summary, histograms } = match summarize(&dir, &checked.controller_scenario, &name) {
        Ok(summarized) => summarized,
        Err(e) => {
            console_line!("launch: pair {name}: no summary: {e}");
            return (false, false, None);
        }
    };
    print_line(&format_table(&summary));
    let mut ok = summary.incomplete_records.is_empty();
    if let Err(e) = pair.summary_file.write_json(&summary) {
        ok = false;
        console_line!("launch: pair {name}: cannot write {}/summary.json: {e}", dir.display());
    }
    if let Err(e) = write_histograms_of(&dir, &histograms, checked.run_config.duration_s) {
        ok = false;
        console_line!("launch: pair {name}: histograms: {e}");
    }
    if !cli.lockstep
        && let Err(e) = bench::summary::write_misses(&dir, checked.run_config.deadline_us * 1000)
    {
        ok = false;
        console_line!("launch: pair {name}: misses.csv: {e}");
    } else if !cli.lockstep {
        match bench::latency_plot::write_latency_png(&dir) {
            Ok(png) => print_line(&format!("  latency plot: {}", png.display())),
            Err(e) => {
                ok = false;
                console_line!("launch: pair {name}: cannot draw latency.png: {e}");
            }
        }
    }
    (ok, summary.control_lost.any(), Some(summary.loop_wall_s))
}

/// The warning for a placement that puts two loops on one CPU (each pair pins its plant to CPU
/// 2i and its controller to CPU 2i + 1, modulo the CPUs there are), or `None` when every loop has
/// a CPU of its own or nothing is pinned.
fn oversubscription_warning(pairs: usize, cpus: usize, hosts: &Hosts, cli: &Cli) -> Option<String> {
    let loops = if *hosts == Hosts::Local { 2 * pairs } else { 1 };
    // Lockstep has no deadline to miss: loops that share CPUs yield them to each other
    // (`wait::placement`), and the run only takes longer.
    if cli.realtime.no_rt || cli.lockstep || loops <= cpus {
        return None;
    }
    let policy =
        if cli.realtime.no_fifo { "they take turns on each CPU" } else { "at SCHED_FIFO they preempt each other" };
    Some(format!(
        "{pairs} pair(s) run {loops} loops, but this machine offers {cpus} CPU(s): loops share CPUs ({policy}), so deadline misses will come from the placement, not the pair; for clean timing run at most {} pair(s) here",
        (cpus / 2).max(1)
    ))
}

/// Which processes run here, from --remote-controller / --remote-plant, checked with --pair,
/// --pairs and --zenoh-config.
fn hosts(cli: &Cli) -> Result<Hosts, String> {
    let hosts = match (&cli.remote_controller, &cli.remote_plant) {
        (Some(_), Some(_)) => {
            return Err("--remote-controller and --remote-plant exclude each other: give --remote-controller on the plant's host and --remote-plant on the controller's".into());
        }
        (Some(endpoint), None) => Hosts::RemoteController(endpoint.trim().to_owned()),
        (None, Some(endpoint)) => Hosts::RemotePlant(endpoint.trim().to_owned()),
        (None, None) => Hosts::Local,
    };
    if let Hosts::RemoteController(endpoint) | Hosts::RemotePlant(endpoint) = &hosts {
        if endpoint.is_empty() {
            return Err("the zenoh endpoint is empty: give e.g. --remote-controller quic/0.0.0.0:7447 on the plant's host and --remote-plant quic/PLANT_HOST:7447 on the controller's, each with --tls-dir".into());
        }
        if cli.pairs != 1 {
            return Err(format!("--pairs {}: a pair across two hosts is one pair (--pairs 1)", cli.pairs));
        }
        let pair = cli.pair.as_deref().unwrap_or(ipc_types::service::DEFAULT_PAIR);
        ipc_types::ServiceNames::new(&cli.service.prefix, pair).map_err(|e| format!("--pair {pair}: {e}"))?;
    } else {
        if cli.pair.is_some() {
            return Err("--pair names a pair across two hosts: give it with --remote-controller or --remote-plant (local pairs are named after the scenario)".into());
        }
        if cli.zenoh_config.is_some() || cli.tls_dir.is_some() || cli.insecure_tcp {
            return Err("--zenoh-config, --tls-dir and --insecure-tcp configure the bridge of a pair across two hosts: give them with --remote-controller or --remote-plant".into());
        }
    }
    Ok(hosts)
}

/// Prints, and writes as `summary.json`, what this host's side of a two-host pair gives (the
/// plant's also writes the histograms); run.mcap needs both sides' files and is not written.
/// Returns whether all went well.
fn summarize_one_side(pair: RunningPair, hosts: &Hosts, duration_s: f64) -> bool {
    let dir = pair.options.run_dir.clone();
    let name = pair.options.pair.clone();
    let plant_here = hosts.runs_plant();
    let mut ok = true;
    let link = if pair.options.insecure_tcp { bench::summary::INSECURE_LINK } else { bench::summary::MUTUAL_TLS_LINK };
    match summarize_host_side(&dir, &name, plant_here, link) {
        Ok(side) => {
            print_line(&format_host_side(&side));
            ok &= side.incomplete_records.is_empty();
            if let Err(e) = pair.summary_file.write_json(&side) {
                ok = false;
                console_line!("launch: pair {name}: cannot write {}/summary.json: {e}", dir.display());
            }
            if plant_here && let Err(e) = write_histograms(&dir, duration_s) {
                ok = false;
                console_line!("launch: pair {name}: histograms: {e}");
            }
        }
        Err(e) => {
            ok = false;
            console_line!("launch: pair {name}: no summary: {e}");
        }
    }
    print_line("  run.mcap: not written (it needs the files of both hosts)");
    print_line(&format!("  run folder: {}", dir.display()));
    ok
}

/// Writes a line to stdout, ignoring a closed stdout (the terminal hung up): the records and
/// `summary.json` are already written, and `println!` would panic.
fn print_line(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{text}");
}

/// Keeps letters, digits, '-', '_' and '.', for use in a service name.
fn sanitize(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') { c } else { '_' }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oversubscription_is_warned_of_in_real_time_only() {
        let cli = |args: &[&str]| Cli::parse_from(["launch"].iter().chain(args));
        let warning = oversubscription_warning(2, 2, &Hosts::Local, &cli(&["--pairs", "2"])).expect("a warning");
        assert!(warning.starts_with("2 pair(s) run 4 loops, but this machine offers 2 CPU(s)"), "{warning}");
        assert!(warning.contains("at SCHED_FIFO they preempt each other"), "{warning}");
        let no_fifo = oversubscription_warning(2, 2, &Hosts::Local, &cli(&["--pairs", "2", "--no-fifo"]));
        assert!(no_fifo.is_some_and(|w| w.contains("they take turns on each CPU")));
        for args in [&["--pairs", "2", "--lockstep"][..], &["--pairs", "2", "--no-rt"]] {
            assert_eq!(oversubscription_warning(2, 2, &Hosts::Local, &cli(args)), None, "{args:?}");
        }
        assert_eq!(oversubscription_warning(1, 2, &Hosts::Local, &cli(&[])), None);
    }
}
