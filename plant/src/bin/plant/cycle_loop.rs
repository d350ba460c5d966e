//! The plant process's 1 kHz loop, top to bottom: validate → open the pair → preallocate the
//! records → lock memory, pin, raise priority (warn and carry on if refused) → wait for the
//! controller → loop { sleep to
//! the absolute wake-up → publish q_k → wait for τ_k until the deadline (else hold τ_{k−1}, count
//! the miss) → integrate [t_k, t_k+1] → record } → write the records.
//!
//! Simulated time is t_k = k·h in both modes, and a real-time run with no misses applies exactly
//! the torques a lockstep run applies, so the two trajectories are identical bit for bit.
//! The loop allocates nothing (records go to preallocated, prefaulted buffers), shares only
//! relaxed atomics with the reporter thread, and does no I/O but the iceoryx2 calls.

use crate::Args;
use crate::reporter::{self, LoopSignals};
use crate::timing_log::{self, CycleTiming};
use ipc_types::domain::Domain;
use ipc_types::realtime::{self, RtRequest};
use ipc_types::service::ServiceNames;
use ipc_types::transport::{PeerState, PlantEndpoint, WaitStrategy};
use ipc_types::{CONTRACT_VERSION, SensorSample, TorqueCommand, clock, shutdown, status};
use plant::Plant;
use plant::config::PlantConfig;
use plant::run_config::RunConfig;
use plant::telemetry::TelemetryRecord;
use std::io::Write;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// Consecutive real-time misses after which the controller's node is looked up.
const MISSES_BEFORE_PEER_CHECK: u32 = 5;

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ending {
    /// All cycles ran.
    Completed,
    /// SIGINT or SIGTERM.
    Interrupted,
    /// The controller's node died or left.
    ControllerGone,
    /// The controller refused to start (initial condition outside its funnels).
    ControllerRefusedStart,
}

/// Counters of one run, for `plant_stats.json`.
#[derive(Debug, Default)]
struct RunStats {
    cycles: u64,
    deadline_misses: u64,
    plant_overruns: u64,
    late_answers: u64,
    rejected_commands: u64,
    funnel_clamp_cycles: u64,
    safe_output_cycles: u64,
}

/// Everything the loop needs, set up and validated before it starts.
struct Setup {
    run: RunConfig,
    plant: Plant<6>,
    endpoint: PlantEndpoint,
    strategy: WaitStrategy,
    lockstep: bool,
    rt_description: String,
}

/// `plant`: returns the exit code (0 completed or interrupted, 1 transport or I/O failure,
/// 2 invalid configuration, 3 controller gone or refused to start).
pub fn run(args: &Args) -> ExitCode {
    match run_inner(args) {
        Ok(Ending::Completed | Ending::Interrupted) => ExitCode::SUCCESS,
        Ok(Ending::ControllerGone | Ending::ControllerRefusedStart) => ExitCode::from(3),
        Err((code, message)) => {
            ipc_types::console_line!("plant {}: error: {message}", args.pair);
            ExitCode::from(code)
        }
    }
}

fn setup(args: &Args) -> Result<Setup, (u8, String)> {
    // 1. Validate everything before anything starts.
    let strategy = WaitStrategy::parse(&args.wait, args.spin_us).map_err(|e| (2, e))?;
    let mut run = RunConfig::from_toml_file(&args.scenario).map_err(|e| (2, e.to_string()))?;
    if let Some(d) = args.duration_s {
        run.duration_s = d;
    }
    if let Some(d) = args.deadline_us {
        run.deadline_us = d;
    }
    run.validate().map_err(|e| (2, format!("{e} (from the command line)")))?;
    let config = PlantConfig::from_toml_file(&args.scenario).map_err(|e| (2, e.to_string()))?;
    let scenario_dir = args.scenario.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
    let model = config.load_model::<6>(&scenario_dir).map_err(|e| (2, e.to_string()))?;
    let plant = Plant::new(model, &config).map_err(|e| (2, e.to_string()))?;
    let names = ServiceNames::new(&args.prefix, &args.pair).map_err(|e| (2, e.to_string()))?;
    let domain = Domain::from_option(Some(&args.domain)).map_err(|e| (2, e.to_string()))?;
    domain.check_access().map_err(|e| (2, e.to_string()))?;
    shutdown::install_handler();

    // 2. Open the pair.
    let endpoint = PlantEndpoint::open_plant(&args.pair, &names, &domain).map_err(|e| (1, e.to_string()))?;
    Ok(Setup { run, plant, endpoint, strategy, lockstep: args.lockstep, rt_description: String::new() })
}

/// Real-time setup, once the records are preallocated and the ports are open, so that locking
/// memory covers everything the loop touches. Lockstep is a batch computation, not a real-time
/// one: a SCHED_FIFO thread computing flat out would starve the machine, so it keeps normal
/// priority. One warning line if anything is refused.
fn apply_realtime(args: &Args, s: &mut Setup) {
    let request = RtRequest::for_loop(!args.no_rt, !args.lockstep, args.cpu, args.priority);
    let rt = realtime::apply(&request);
    if let Some(warning) = rt.warning() {
        ipc_types::console_line!("plant {}: {warning}", args.pair);
    }
    s.rt_description = rt.to_string();
}

fn run_inner(args: &Args) -> Result<Ending, (u8, String)> {
    let mut s = setup(args)?;
    let cycles = s.run.cycles();
    let blank = TelemetryRecord::<6> {
        t: 0.0,
        base_position: [0.0; 3],
        base_orientation_wxyz: [0.0; 4],
        base_linear_velocity: [0.0; 3],
        base_angular_velocity: [0.0; 3],
        q: [0.0; 6],
        qd: [0.0; 6],
        joint_torque: [0.0; 6],
        base_torque: [0.0; 3],
    };
    let mut telemetry = preallocated(cycles as usize, blank);
    let mut timing = preallocated(cycles as usize, CycleTiming::default());
    apply_realtime(args, &mut s);

    // 3. Wait for the controller to connect.
    let connect_deadline = clock::monotonic_ns() + (args.connect_timeout_s * 1e9) as u64;
    while !s.endpoint.peer_connected() {
        if shutdown::requested() {
            return Ok(Ending::Interrupted);
        }
        if clock::monotonic_ns() > connect_deadline {
            return Err((3, format!("no controller connected within {} s", args.connect_timeout_s)));
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    ipc_types::console_line!(
        "plant {}: {} mode, {} cycles of {} ms, deadline {} µs, wait {}, {}",
        args.pair,
        if s.lockstep { "lockstep" } else { "real-time" },
        cycles,
        s.run.period_s * 1e3,
        s.run.deadline_us,
        s.strategy,
        s.rt_description
    );

    let signals = Arc::new(LoopSignals::default());
    let reporter = reporter::spawn(args.pair.clone(), cycles, args.progress, signals.clone());
    let mut stats = RunStats::default();
    let ending = cycle_loop(args, &mut s, cycles, &signals, &mut telemetry, &mut timing, &mut stats)?;
    signals.finished.store(true, Ordering::Relaxed);
    let _ = reporter.join();

    // 4. Report and write what was recorded.
    ipc_types::console_line!(
        "plant {}: {:?} after {} cycles, {} deadline misses, {} plant overruns, {} late answers, {} rejected commands",
        args.pair,
        ending,
        stats.cycles,
        stats.deadline_misses,
        stats.plant_overruns,
        stats.late_answers,
        stats.rejected_commands
    );
    if let Some(dir) = &args.run_dir {
        write_outputs(dir, &s, &telemetry, &timing, &stats, ending)
            .map_err(|e| (1, format!("cannot write to {}: {e}", dir.display())))?;
    }
    Ok(ending)
}

/// A vector with room for `n` records whose pages are already touched.
fn preallocated<T: Clone>(n: usize, blank: T) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    v.resize(n, blank);
    v.clear();
    v
}

/// Whether a command may be applied: right version and finite torques.
fn acceptable(cmd: &TorqueCommand) -> bool {
    cmd.contract_version == CONTRACT_VERSION && cmd.tau_nm.iter().all(|t| t.is_finite())
}

#[allow(clippy::too_many_arguments)]
fn cycle_loop(
    args: &Args,
    s: &mut Setup,
    cycles: u64,
    signals: &LoopSignals,
    telemetry: &mut Vec<TelemetryRecord<6>>,
    timing: &mut Vec<CycleTiming>,
    stats: &mut RunStats,
) -> Result<Ending, (u8, String)> {
    let h = s.run.period_s;
    let period_ns = s.run.period_ns();
    let deadline_ns = s.run.deadline_us * 1000;
    let peer_timeout_ns = args.peer_timeout_ms * 1_000_000;
    let flags_mode = if s.lockstep { ipc_types::SENSOR_FLAG_LOCKSTEP } else { 0 };
    let mut wake = clock::WakeLatency::default();
    let mut torque = [0.0f64; 6];
    let mut consecutive_misses = 0u32;
    // The first wake-up is one period from now, leaving the controller time to get ready.
    let start_ns = clock::monotonic_ns() + period_ns;

    for k in 0..cycles {
        // Wake up at the cycle's absolute time (real time) or at once (lockstep).
        let scheduled_ns = if s.lockstep { 0 } else { start_ns + k * period_ns };
        if !s.lockstep {
            // A timer wake-up of a halted vCPU costs tens of µs; with a spinning strategy the
            // loop wakes that much early and spins the rest of the way to the exact time.
            wake.sleep_then_spin_until_ns(scheduled_ns, s.strategy.wake_lead_ns());
        }
        if shutdown::requested() {
            return Ok(Ending::Interrupted);
        }
        let wake_ns = clock::monotonic_ns();

        // Publish q_k.
        let t_k = k as f64 * h;
        let last = if k + 1 == cycles { ipc_types::SENSOR_FLAG_LAST_SAMPLE } else { 0 };
        let publish_ns = clock::monotonic_ns();
        let sample = SensorSample {
            contract_version: CONTRACT_VERSION,
            flags: flags_mode | last,
            cycle: k,
            sim_time_s: t_k,
            publish_time_ns: publish_ns,
            q_rad: s.plant.joint_angles(),
        };
        s.endpoint.send(sample).map_err(|e| (1, e.to_string()))?;

        // Wait for τ_k until the deadline; answers to earlier cycles are late and dropped. The
        // deadline runs from the scheduled wake-up, or from the actual one if the plant itself
        // woke late (a plant overrun, counted apart): the controller always gets its budget.
        if !s.lockstep && wake_ns > scheduled_ns + deadline_ns {
            stats.plant_overruns += 1;
        }
        let deadline_at = scheduled_ns.max(wake_ns) + deadline_ns;
        let answer = loop {
            let until = if s.lockstep { clock::monotonic_ns() + peer_timeout_ns } else { deadline_at };
            match s.endpoint.wait_receive(s.strategy, publish_ns, until).map_err(|e| (1, e.to_string()))? {
                Some(cmd) if cmd.cycle == k => break Some(cmd),
                Some(_) => stats.late_answers += 1,
                None if shutdown::requested() => return Ok(Ending::Interrupted),
                None if !s.lockstep => break None,
                None => {
                    if s.endpoint.peer_state() != PeerState::Alive {
                        ipc_types::console_line!(
                            "plant {}: controller is gone (no answer to cycle {k}); stopping",
                            args.pair
                        );
                        s.endpoint.clean_up_dead_nodes();
                        return Ok(Ending::ControllerGone);
                    }
                }
            }
        };
        let torque_receive_ns = clock::monotonic_ns();

        // Apply τ_k, or hold τ_{k−1} on a miss or an unusable command.
        let mut record = CycleTiming { cycle: k, scheduled_ns, wake_ns, publish_ns, ..CycleTiming::default() };
        match answer {
            Some(cmd) if acceptable(&cmd) => {
                if cmd.status & status::NOT_STARTED != 0 {
                    ipc_types::console_line!("plant {}: the controller refused to start; stopping", args.pair);
                    return Ok(Ending::ControllerRefusedStart);
                }
                torque = cmd.tau_nm;
                consecutive_misses = 0;
                stats.funnel_clamp_cycles += u64::from(cmd.status & (status::CLAMP_Q_MASK | status::CLAMP_X_MASK) != 0);
                stats.safe_output_cycles += u64::from(cmd.status & status::REJECTED_MASK != 0);
                record.controller_receive_ns = cmd.receive_time_ns;
                record.controller_send_ns = cmd.send_time_ns;
                record.torque_receive_ns = torque_receive_ns;
                record.status = cmd.status;
            }
            other => {
                if other.is_some() {
                    stats.rejected_commands += 1;
                } else {
                    stats.deadline_misses += 1;
                    signals.note_miss(k);
                }
                consecutive_misses += 1;
                record.missed = true;
                record.status = status::DEADLINE_MISSED;
                if consecutive_misses >= MISSES_BEFORE_PEER_CHECK && s.endpoint.peer_state() != PeerState::Alive {
                    ipc_types::console_line!(
                        "plant {}: controller is gone ({consecutive_misses} cycles unanswered); stopping",
                        args.pair
                    );
                    s.endpoint.clean_up_dead_nodes();
                    timing.push(record);
                    return Ok(Ending::ControllerGone);
                }
            }
        }
        timing.push(record);

        // Integrate [t_k, t_k + h] with τ held.
        let step = s.plant.step(&torque, t_k, h).map_err(|e| (1, format!("plant step at cycle {k}: {e}")))?;
        telemetry.push(step);
        stats.cycles = k + 1;
        signals.cycles_done.store(k + 1, Ordering::Relaxed);
    }
    Ok(Ending::Completed)
}

fn write_outputs(
    dir: &std::path::Path,
    s: &Setup,
    telemetry: &[TelemetryRecord<6>],
    timing: &[CycleTiming],
    stats: &RunStats,
    ending: Ending,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut out = std::io::BufWriter::new(std::fs::File::create(dir.join("telemetry.csv"))?);
    TelemetryRecord::<6>::write_csv_header(&mut out)?;
    for r in telemetry {
        r.write_csv_row(&mut out)?;
    }
    out.flush()?;
    let mut out = std::io::BufWriter::new(std::fs::File::create(dir.join("timing.csv"))?);
    timing_log::write_csv(timing, &mut out)?;
    out.flush()?;
    let json = serde_json::json!({
        "ending": format!("{ending:?}"),
        "mode": if s.lockstep { "lockstep" } else { "realtime" },
        "cycles": stats.cycles,
        "cycles_planned": s.run.cycles(),
        "period_s": s.run.period_s,
        "deadline_us": s.run.deadline_us,
        "deadline_misses": stats.deadline_misses,
        "plant_overruns": stats.plant_overruns,
        "late_answers": stats.late_answers,
        "rejected_commands": stats.rejected_commands,
        "funnel_clamp_cycles": stats.funnel_clamp_cycles,
        "safe_output_cycles": stats.safe_output_cycles,
        "wait": s.strategy.name(),
        "realtime": s.rt_description,
    });
    std::fs::write(dir.join("plant_stats.json"), serde_json::to_string_pretty(&json)? + "\n")
}
