//! The controller process's 1 kHz loop, top to bottom: validate → preallocate the log → open the
//! pair → lock memory, pin, raise priority (warn and carry on if refused) → loop { wait for a
//! sample → step → send } → write the log.
//!
//! The loop allocates nothing (the log is preallocated and prefaulted), takes no lock shared
//! with another thread, and does no I/O but the iceoryx2 send and the event waits.

use crate::RunArgs;
use controller::diagnostics_log::{self, LogRecord};
use controller::{ControlLaw, ControllerScenario, StepOutput};
use ipc_types::domain::Domain;
use ipc_types::realtime::{self, RtRequest};
use ipc_types::service::ServiceNames;
use ipc_types::transport::{ControllerEndpoint, PeerState};
use ipc_types::{
    CONTRACT_VERSION, SENSOR_FLAG_LAST_SAMPLE, SENSOR_FLAG_LOCKSTEP, SensorSample, TorqueCommand, clock, shutdown,
    status,
};
use std::io::Write;
use std::process::ExitCode;

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ending {
    /// The plant flagged its last sample and it was answered.
    LastSample,
    /// SIGINT or SIGTERM.
    Interrupted,
    /// The plant's node died or left without a last sample.
    PlantGone,
    /// No first sample within the connect timeout.
    NeverConnected,
    /// The first sample violated the law's initial conditions.
    StartRefused,
}

/// Counters of one run, written to `controller_stats.json`.
#[derive(Debug, Default)]
struct RunStats {
    answered: u64,
    skipped_samples: u64,
    version_mismatches: u64,
    log_dropped: u64,
}

/// `controller run`: returns the process exit code (0 ended normally, 1 transport failure,
/// 2 invalid configuration or initial condition, 3 plant gone).
pub fn run(args: &RunArgs) -> ExitCode {
    match run_inner(args) {
        Ok(Ending::LastSample | Ending::Interrupted) => ExitCode::SUCCESS,
        Ok(Ending::StartRefused) => ExitCode::from(2),
        Ok(Ending::PlantGone | Ending::NeverConnected) => ExitCode::from(3),
        Err((code, message)) => {
            ipc_types::console_line!("controller: error: {message}");
            ExitCode::from(code)
        }
    }
}

fn run_inner(args: &RunArgs) -> Result<Ending, (u8, String)> {
    // 1. Validate everything before anything starts.
    let strategy = args.wait_strategy().map_err(|e| (2, e))?;
    let scenario = ControllerScenario::from_file(&args.scenario).map_err(|e| (2, e.to_string()))?;
    let mut law = scenario.build().map_err(|e| (2, e.to_string()))?;
    let names = ServiceNames::new(&args.prefix, &args.pair).map_err(|e| (2, e.to_string()))?;
    let domain = Domain::from_option(Some(&args.domain)).map_err(|e| (2, e.to_string()))?;
    domain.check_access().map_err(|e| (2, e.to_string()))?;
    shutdown::install_handler();

    // 2. Preallocate the log, touching every page so the loop never page-faults on it.
    let mut log: Vec<LogRecord> = Vec::with_capacity(args.log_capacity);
    log.resize(args.log_capacity, LogRecord::default());
    log.clear();

    // 3. Open the pair.
    let endpoint = ControllerEndpoint::open_controller(&args.pair, &names, &domain).map_err(|e| (1, e.to_string()))?;

    // 4. Real-time setup, last, so that locking memory covers everything the loop touches: one
    //    warning if anything is refused.
    let request = RtRequest::for_loop(!args.no_rt, !args.no_fifo, args.cpu, args.priority);
    let rt = realtime::apply(&request);
    if let Some(warning) = rt.warning() {
        ipc_types::console_line!("controller {}: {warning}", args.pair);
    }
    ipc_types::console_line!(
        "controller {}: {} law, wait {strategy}, {rt}, services {} and {}",
        args.pair,
        law.name(),
        names.sensor,
        names.torque
    );

    // 5. The loop.
    let mut stats = RunStats::default();
    let ending = control_loop(args, &endpoint, law.as_mut(), strategy, &mut log, &mut stats)?;

    // 6. Report and write what was recorded.
    let counters = law.counters();
    ipc_types::console_line!(
        "controller {}: {:?} after {} answers ({} steps, {} funnel clamps, {} rejected samples, {} skipped)",
        args.pair,
        ending,
        stats.answered,
        counters.steps,
        counters.funnel_clamps(),
        counters.rejected_non_finite + counters.rejected_out_of_order,
        stats.skipped_samples
    );
    if stats.log_dropped > 0 {
        ipc_types::console_line!(
            "controller {}: warning: the log held {} steps; {} later steps were answered but not logged (raise --log-capacity)",
            args.pair,
            args.log_capacity,
            stats.log_dropped
        );
    }
    if let Some(dir) = &args.run_dir {
        write_outputs(dir, law.as_ref(), &log, &stats, ending, &rt.to_string(), strategy.name())
            .map_err(|e| (1, format!("cannot write to {}: {e}", dir.display())))?;
    }
    Ok(ending)
}

/// Waits for, answers and logs samples until the plant's last sample, Ctrl-C, or the plant's
/// disappearance.
fn control_loop(
    args: &RunArgs,
    endpoint: &ControllerEndpoint,
    law: &mut dyn ControlLaw,
    strategy: ipc_types::transport::WaitStrategy,
    log: &mut Vec<LogRecord>,
    stats: &mut RunStats,
) -> Result<Ending, (u8, String)> {
    let peer_timeout_ns = args.peer_timeout_ms * 1_000_000;
    let connect_deadline = clock::monotonic_ns() + (args.connect_timeout_s * 1e9) as u64;
    let mut started = false;
    let mut last_arrival_ns = clock::monotonic_ns();
    let mut expected_ns = last_arrival_ns;
    let mut last_sim_time_s = f64::NAN;
    loop {
        // Wait for a sample (or a slice of silence long enough to check on the plant).
        let now = clock::monotonic_ns();
        let received = endpoint
            .wait_receive(strategy, expected_ns.max(now), now + peer_timeout_ns)
            .map_err(|e| (1, e.to_string()))?;
        let Some(mut sample) = received else {
            if shutdown::requested() {
                return Ok(Ending::Interrupted);
            }
            if !started {
                if clock::monotonic_ns() > connect_deadline {
                    ipc_types::console_line!(
                        "controller {}: no sensor sample within {} s; giving up",
                        args.pair,
                        args.connect_timeout_s
                    );
                    return Ok(Ending::NeverConnected);
                }
                continue;
            }
            match endpoint.peer_state() {
                PeerState::Alive => continue,
                state => {
                    ipc_types::console_line!(
                        "controller {}: plant is {} ({} ms without a sample); stopping",
                        args.pair,
                        if state == PeerState::Dead { "dead" } else { "gone" },
                        (clock::monotonic_ns() - last_arrival_ns) / 1_000_000
                    );
                    endpoint.clean_up_dead_nodes();
                    return Ok(Ending::PlantGone);
                }
            }
        };
        let receive_ns = clock::monotonic_ns();
        // Fell behind: answer only the newest sample; the TD handles the longer interval.
        while let Some(newer) = endpoint.try_receive().map_err(|e| (1, e.to_string()))? {
            stats.skipped_samples += 1;
            sample = newer;
        }
        if sample.contract_version != CONTRACT_VERSION {
            stats.version_mismatches += 1;
            return Err((
                2,
                format!(
                    "plant speaks contract version {}, this controller {CONTRACT_VERSION}",
                    sample.contract_version
                ),
            ));
        }

        // Step the law.
        let output = if started {
            law.step(sample.sim_time_s, &sample.q_rad)
        } else {
            match law.start(sample.sim_time_s, &sample.q_rad) {
                Ok(out) => {
                    started = true;
                    out
                }
                Err(e) => {
                    ipc_types::console_line!("controller {}: error: cannot start on the first sample: {e}", args.pair);
                    let _ = endpoint.send(command(&sample, receive_ns, StepOutput::safe(status::NOT_STARTED)));
                    return Ok(Ending::StartRefused);
                }
            }
        };

        // Answer.
        endpoint.send(command(&sample, receive_ns, output)).map_err(|e| (1, e.to_string()))?;
        stats.answered += 1;
        if log.len() < log.capacity() {
            log.push(LogRecord { cycle: sample.cycle, diagnostics: *law.diagnostics(), output });
        } else {
            stats.log_dropped += 1;
        }
        if sample.flags & SENSOR_FLAG_LAST_SAMPLE != 0 {
            return Ok(Ending::LastSample);
        }
        // In real time the next sample is published one period after this one was (the period
        // is read off the samples' simulated times). Predicting from the publish stamp, not from
        // our own receive time, keeps a late wake-up from shifting every later spin window. In
        // lockstep the next sample comes as soon as the plant has integrated.
        let period_ns = ((sample.sim_time_s - last_sim_time_s) * 1e9).clamp(0.0, 1e9) as u64;
        last_arrival_ns = receive_ns;
        last_sim_time_s = sample.sim_time_s;
        expected_ns =
            if sample.flags & SENSOR_FLAG_LOCKSTEP != 0 { receive_ns } else { sample.publish_time_ns + period_ns };
    }
}

/// The torque command answering `sample`, stamped just before sending.
#[inline]
fn command(sample: &SensorSample, receive_ns: u64, output: StepOutput) -> TorqueCommand {
    TorqueCommand {
        contract_version: CONTRACT_VERSION,
        status: output.status.0,
        cycle: sample.cycle,
        sensor_publish_time_ns: sample.publish_time_ns,
        receive_time_ns: receive_ns,
        send_time_ns: clock::monotonic_ns(),
        tau_nm: output.tau_nm,
    }
}

fn write_outputs(
    dir: &std::path::Path,
    law: &dyn ControlLaw,
    log: &[LogRecord],
    stats: &RunStats,
    ending: Ending,
    rt: &str,
    wait: &str,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut csv = std::io::BufWriter::new(std::fs::File::create(dir.join("controller.csv"))?);
    diagnostics_log::write_csv(log, &mut csv)?;
    csv.flush()?;
    let counters = law.counters();
    let d = law.diagnostics();
    let json = serde_json::json!({
        "law": law.name(),
        "ending": format!("{ending:?}"),
        "answered": stats.answered,
        "logged": log.len(),
        "log_dropped": stats.log_dropped,
        "skipped_samples": stats.skipped_samples,
        "steps": counters.steps,
        "q_clamps": counters.q_clamps,
        "x_clamps": counters.x_clamps,
        "rejected_non_finite": counters.rejected_non_finite,
        "rejected_out_of_order": counters.rejected_out_of_order,
        "saturated_steps": counters.saturated,
        "delta": d.delta,
        "q_branch_non_negative": d.q_branch_non_negative,
        "x_branch_non_negative": d.x_branch_non_negative,
        "realtime": rt,
        "wait": wait,
    });
    std::fs::write(dir.join("controller_stats.json"), serde_json::to_string_pretty(&json)? + "\n")
}
