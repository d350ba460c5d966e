//! The controller process's 1 kHz loop, top to bottom: validate → open the pair → preallocate
//! the log and start its writer → lock memory, pin, raise priority (warn and carry on if
//! refused) → loop { wait for a sample → step → send → log } → finish the log and write the
//! stats.
//!
//! Our loop allocates nothing (the logs are preallocated and prefaulted, and writer threads turn
//! them into `controller.csv` and `controller_timing.csv` while the loop runs); iceoryx2 0.10's
//! loan allocates one 48-byte `Rc` per send (`tests/tests/loop_allocations.rs`). It takes no
//! lock shared with another thread, does
//! no I/O but the iceoryx2 send and the event waits, and builds no `String`, not even on its
//! error path (its errors are `Copy` enums).

use crate::answer_timing::{self, AnswerTiming};
use crate::live_fields::ControllerLive;
use crate::{DEFAULT_CPU, RunArgs};
use controller::config::LawParams;
use controller::diagnostics_log::{self, LogRecord};
use controller::{ControlLaw, ControllerScenario, Ptppc, StepOutput, TraditionalPpc};
use ipc_types::{CONTRACT_VERSION, SENSOR_FLAG_LAST_SAMPLE, SENSOR_FLAG_LOCKSTEP, SensorSample, TorqueCommand, status};
use pair_runtime::live::{LiveStream, TimeDecimator};
use pair_runtime::process::error::ProcessError;
use pair_runtime::process::exit::ProcessExit;
use pair_runtime::process::options::ValidatedProcessArgs;
use pair_runtime::process::preflight;
use pair_runtime::process::stats::{ControllerEnding, ControllerStats};
use pair_runtime::realtime::{self, RtRequest};
use pair_runtime::records::reserved::STATS_FILE_ROOM;
use pair_runtime::records::{CsvRecordFile, RecordFileReport, RecordSink, RecordWriter, ReservedFile, record_log};
use pair_runtime::transport::{ControllerEndpoint, OpenError, PeerState, ReceiveError, SendError};
use pair_runtime::{clock, console_line, shutdown};
use thiserror::Error;

/// Why `controller run` failed.
#[derive(Debug, Error)]
enum RunError {
    /// Outside the loop: refused input, the endpoint, the records.
    #[error(transparent)]
    Process(#[from] ProcessError),
    /// The loop's transport failed.
    #[error(transparent)]
    Loop(#[from] LoopError),
}

impl RunError {
    fn exit(&self) -> ProcessExit {
        match self {
            Self::Process(e) => e.exit(),
            Self::Loop(_) => ProcessExit::RuntimeFailure,
        }
    }
}

impl From<OpenError> for RunError {
    fn from(e: OpenError) -> Self {
        Self::Process(e.into())
    }
}

/// What can fail inside the loop: allocation-free.
#[derive(Debug, Error)]
enum LoopError {
    /// Receiving or waiting failed.
    #[error(transparent)]
    Receive(#[from] ReceiveError),
    /// Sending the torque failed.
    #[error(transparent)]
    Send(#[from] SendError),
}

/// Counters of one run.
#[derive(Debug, Default)]
struct RunStats {
    answered: u64,
    skipped_samples: u64,
    lost_samples: u64,
    version_mismatches: u64,
    log_dropped: u64,
    loop_wall_s: f64,
    loop_cpu_s: f64,
}

/// `controller run`: the process exit code (see [`ProcessExit`]).
pub fn run(args: &RunArgs) -> ProcessExit {
    match run_inner(args) {
        Ok(ControllerEnding::LastSample | ControllerEnding::Interrupted) => ProcessExit::Ok,
        Ok(ControllerEnding::StartRefused) => ProcessExit::InvalidInput,
        Ok(ControllerEnding::PlantGone | ControllerEnding::NeverConnected) => ProcessExit::PeerGone,
        Ok(ControllerEnding::Failed) => ProcessExit::RuntimeFailure,
        Err(error) => {
            console_line!("controller {}: error: {error}", args.process.pair);
            error.exit()
        }
    }
}

fn run_inner(args: &RunArgs) -> Result<ControllerEnding, RunError> {
    // 1. Validate everything before anything starts.
    let options = args.process.validate().map_err(ProcessError::invalid)?;
    let scenario = ControllerScenario::from_file(&args.process.scenario).map_err(ProcessError::invalid)?;
    let invalid = |e: controller::ConfigError| RunError::from(ProcessError::invalid(e));
    let reference = scenario.reference.to_reference().map_err(invalid)?;
    // The loop is generic over the law's concrete type, so that it can keep a copy to warm up.
    match scenario.controller.law_params().map_err(invalid)? {
        LawParams::Ptppc(p) => run_law(args, &options, Ptppc::new(p, reference).map_err(invalid)?),
        LawParams::TraditionalPpc(p) => run_law(args, &options, TraditionalPpc::new(p, reference).map_err(invalid)?),
    }
}

fn run_law<L: ControlLaw + Clone>(
    args: &RunArgs,
    options: &ValidatedProcessArgs,
    mut law: L,
) -> Result<ControllerEnding, RunError> {
    let pair = &args.process.pair;
    // The records must be keepable: a writable folder and a log that fits in memory.
    if let Some(dir) = &args.process.run_dir {
        preflight::check_run_dir_writable(dir).map_err(ProcessError::Invalid)?;
    }
    let log_bytes =
        (args.log_capacity as u64).saturating_mul((size_of::<LogRecord>() + size_of::<AnswerTiming>()) as u64);
    preflight::check_buffers_fit(log_bytes, &format!("the controller's log of {} steps", args.log_capacity))
        .map_err(ProcessError::Invalid)?;
    shutdown::install_handler();

    // 2. Preallocate the log, touching every page so the loop never page-faults on it. Before
    //    the pair is opened: the plant times the first answer from the moment the controller
    //    appears, and a long run's log takes longer to touch than the stall timeout (4 M steps
    //    at 100 kHz, about 2 GB: over 600 ms, measured).
    let (mut log, log_source) = record_log(args.log_capacity, LogRecord::default());
    let (mut timing, timing_source) = record_log(args.log_capacity, AnswerTiming::default());

    // 3. Open the pair: a second controller is refused here, before it creates any file. Then,
    //    with a run folder, start the log's writer and reserve the stats file's room.
    let endpoint = ControllerEndpoint::open_controller(pair, &options.names, &options.domain)?;
    let live = match options.live {
        Some(target) => {
            let source = ControllerLive { log: log_source.clone(), decimator: TimeDecimator::new(target.rate_hz) };
            Some(LiveStream::start(source, target).map_err(ProcessError::Invalid)?)
        }
        None => None,
    };
    let files = match &args.process.run_dir {
        Some(dir) => {
            let write_error = |source| ProcessError::Write { dir: dir.clone(), source };
            let file = CsvRecordFile {
                path: dir.join("controller.csv"),
                header: format!("{}\n", diagnostics_log::csv_header(6)).into_bytes(),
                format_row: |r: &LogRecord, out: &mut Vec<u8>| {
                    // Writing into a Vec cannot fail.
                    let _ = r.write_csv_row(out);
                },
            };
            let stats =
                ReservedFile::create(&dir.join("controller_stats.json"), STATS_FILE_ROOM).map_err(write_error)?;
            let timing_file = CsvRecordFile {
                path: dir.join("controller_timing.csv"),
                header: format!("{}\n", answer_timing::CSV_HEADER).into_bytes(),
                format_row: answer_timing::write_csv_row,
            };
            let writers = vec![
                RecordWriter::start(format!("controller {pair}"), file, log_source).map_err(write_error)?,
                RecordWriter::start(format!("controller {pair}"), timing_file, timing_source).map_err(write_error)?,
            ];
            Some((writers, stats))
        }
        None => None,
    };

    // 4. Real-time setup, last, so that locking memory covers everything the loop touches: one
    //    warning if anything is refused.
    let cpu = args.process.cpu.unwrap_or(DEFAULT_CPU);
    let request = RtRequest::for_loop(!args.process.no_rt, !args.no_fifo, cpu, args.process.priority);
    let rt = realtime::apply(&request);
    if let Some(warning) = rt.warning() {
        console_line!("controller {pair}: {warning}");
    }
    // The default wait spins only where this process has a CPU to itself (`wait::placement`).
    let wait = options.place_wait(false);
    let options = &ValidatedProcessArgs { strategy: wait.effective, ..options.clone() };
    console_line!(
        "controller {pair}: {} law, wait {wait}, {rt}, services {} and {}",
        law.name(),
        options.names.sensor,
        options.names.torque
    );

    // 5. The loop.
    let mut stats = RunStats::default();
    let loop_clock = clock::LoopClock::start();
    let result = control_loop(pair, options, &endpoint, &mut law, (&mut log, &mut timing), &mut stats);
    (stats.loop_wall_s, stats.loop_cpu_s) = loop_clock.elapsed_s();
    // A failure mid-run still leaves every step before it on disk, with stats that say so (the
    // error itself is printed last, by `run`).
    let ending = *result.as_ref().unwrap_or(&ControllerEnding::Failed);

    // 6. Report and write what was recorded.
    let counters = law.counters();
    console_line!(
        "controller {pair}: {ending:?} after {} answers ({} steps, {} funnel clamps, {} rejected samples, {} re-synchronisations after a pause, {} skipped, {} lost, {} of another contract version)",
        stats.answered,
        counters.steps,
        counters.funnel_clamps(),
        counters.rejected_non_finite + counters.rejected_out_of_order,
        counters.resyncs,
        stats.skipped_samples,
        stats.lost_samples,
        stats.version_mismatches
    );
    if stats.log_dropped > 0 {
        console_line!(
            "controller {pair}: warning: the log held {} steps; {} later steps were answered but not logged (raise --log-capacity)",
            args.log_capacity,
            stats.log_dropped
        );
    }
    if let Some(live) = live {
        let report = live.finish();
        console_line!(
            "controller {pair}: live stream: {} datagrams sent, {} refused by the socket",
            report.sent,
            report.failed
        );
    }
    if let (Some(dir), Some((writers, stats_file))) = (&args.process.run_dir, files) {
        let records = writers.into_iter().map(RecordWriter::finish).collect();
        let summary = controller_stats(&law, &log, &stats, ending, rt.to_string(), &wait.summary(), records);
        stats_file.write_json(&summary).map_err(|source| ProcessError::Write { dir: dir.clone(), source })?;
    }
    Ok(result?)
}

/// Waits for, answers and logs samples until the plant's last sample, Ctrl-C, or the plant's
/// disappearance.
fn control_loop<L: ControlLaw + Clone>(
    pair: &str,
    options: &ValidatedProcessArgs,
    endpoint: &ControllerEndpoint,
    law: &mut L,
    (log, timing): (&mut RecordSink<LogRecord>, &mut RecordSink<AnswerTiming>),
    stats: &mut RunStats,
) -> Result<ControllerEnding, LoopError> {
    let connect_deadline = clock::monotonic_ns() + options.connect_timeout_ns;
    let mut started = false;
    let mut last_arrival_ns = clock::monotonic_ns();
    let mut expected_ns = last_arrival_ns;
    let mut last_sim_time_s = f64::NAN;
    let mut last_q = [0.0; 6];
    let mut last_cycle: Option<u64> = None;
    let mut plant_stall_reported = false;
    let mut period_s = 0.0;
    // A copy of the law, stepped once while the wait spins just before a sample is due: it runs
    // the step's code on the law's data, so the real step finds both in the caches (after a sleep
    // they are cold, and the step takes several times as long).
    let mut rehearsal = law.clone();
    loop {
        // Wait for a sample (or a slice of silence long enough to check on the plant).
        let now = clock::monotonic_ns();
        let deadline = now + options.peer_timeout_ns;
        let received = endpoint.wait_receive_then(options.strategy, expected_ns.max(now), deadline, || {
            let _ = endpoint.prepare_send();
            if started {
                rehearsal.clone_from(law);
                std::hint::black_box(rehearsal.step(last_sim_time_s + period_s, &last_q));
            }
        })?;
        let Some(mut sample) = received else {
            if shutdown::requested() {
                return Ok(ControllerEnding::Interrupted);
            }
            if !started {
                if clock::monotonic_ns() > connect_deadline {
                    console_line!(
                        "controller {pair}: no sensor sample within {} s; giving up",
                        options.connect_timeout_ns as f64 / 1e9
                    );
                    return Ok(ControllerEnding::NeverConnected);
                }
                continue;
            }
            match endpoint.peer_state() {
                PeerState::Alive => {
                    let silent_ns = clock::monotonic_ns() - last_arrival_ns;
                    if !plant_stall_reported && silent_ns >= options.stall_timeout_ns {
                        plant_stall_reported = true;
                        console_line!(
                            "controller {pair}: plant stalled: its process is alive but has sent no sample for {} ms; waiting for it",
                            silent_ns / 1_000_000
                        );
                    }
                    continue;
                }
                state => {
                    console_line!(
                        "controller {pair}: plant is {} ({} ms without a sample); stopping",
                        if state == PeerState::Dead { "dead" } else { "gone" },
                        (clock::monotonic_ns() - last_arrival_ns) / 1_000_000
                    );
                    endpoint.clean_up_dead_nodes();
                    return Ok(ControllerEnding::PlantGone);
                }
            }
        };
        // Fell behind: answer only the newest sample; the TD handles the longer interval. The
        // sample counts as taken once it is known to be the newest, so the receive stamp
        // follows this check and `compute` (send stamp − receive stamp) is the law's work alone.
        let mut skipped_now = 0;
        while let Some(newer) = endpoint.try_receive()? {
            skipped_now += 1;
            sample = newer;
        }
        stats.skipped_samples += skipped_now;
        // Cycles between the last answered sample and this one that were neither answered nor
        // skipped here never arrived: the queue overflowed (safe overflow drops the oldest).
        let lost_now = last_cycle.map_or(0, |last| sample.cycle.saturating_sub(last + 1).saturating_sub(skipped_now));
        stats.lost_samples += lost_now;
        let receive_ns = clock::monotonic_ns();
        let wait_stall_ns = endpoint.last_wait_stall_ns();
        // A sample of another contract version cannot be read safely: drop it, count it, and
        // answer nothing (the plant sees a miss).
        if sample.contract_version != CONTRACT_VERSION {
            stats.version_mismatches += 1;
            continue;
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
                    console_line!("controller {pair}: error: cannot start on the first sample: {e}");
                    let _ = endpoint.send(command(&sample, receive_ns, StepOutput::safe(status::NOT_STARTED)));
                    return Ok(ControllerEnding::StartRefused);
                }
            }
        };

        // Answer.
        let answer = command(&sample, receive_ns, output);
        endpoint.send(answer)?;
        stats.answered += 1;
        // The timing log has the law's log's capacity; when that is full, both stop (counted
        // as `log_dropped`).
        timing.push(AnswerTiming {
            cycle: sample.cycle,
            receive_ns,
            send_ns: answer.send_time_ns,
            skipped_before: skipped_now.min(u64::from(u32::MAX)) as u32,
            lost_before: lost_now.min(u64::from(u32::MAX)) as u32,
            wait_stall_ns,
        });
        if !log.push(LogRecord { cycle: sample.cycle, diagnostics: *law.diagnostics(), output }) {
            stats.log_dropped += 1;
        }
        if sample.flags & SENSOR_FLAG_LAST_SAMPLE != 0 {
            return Ok(ControllerEnding::LastSample);
        }
        // In real time the next sample is published one period after this one was (the period
        // is read off the samples' simulated times). Predicting from the publish stamp, not from
        // our own receive time, keeps a late wake-up from shifting every later spin window. In
        // lockstep the next sample comes as soon as the plant has integrated.
        period_s = (sample.sim_time_s - last_sim_time_s).clamp(1e-9, 1.0);
        let period_ns = (period_s * 1e9) as u64;
        last_arrival_ns = receive_ns;
        plant_stall_reported = false;
        last_sim_time_s = sample.sim_time_s;
        last_q = sample.q_rad;
        last_cycle = Some(sample.cycle);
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

fn controller_stats<L: ControlLaw>(
    law: &L,
    log: &RecordSink<LogRecord>,
    stats: &RunStats,
    ending: ControllerEnding,
    realtime: String,
    wait: &str,
    records: Vec<RecordFileReport>,
) -> ControllerStats {
    let counters = law.counters();
    let d = law.diagnostics();
    ControllerStats {
        law: law.name().to_owned(),
        ending,
        answered: stats.answered,
        logged: log.len() as u64,
        log_dropped: stats.log_dropped,
        skipped_samples: stats.skipped_samples,
        lost_samples: stats.lost_samples,
        version_mismatches: stats.version_mismatches,
        steps: counters.steps,
        q_clamps: counters.q_clamps.to_vec(),
        x_clamps: counters.x_clamps.to_vec(),
        rejected_non_finite: counters.rejected_non_finite,
        rejected_out_of_order: counters.rejected_out_of_order,
        resyncs: counters.resyncs,
        saturated_steps: counters.saturated,
        delta: d.delta,
        q_branch_non_negative: d.q_branch_non_negative.to_vec(),
        x_branch_non_negative: d.x_branch_non_negative.to_vec(),
        realtime,
        wait: wait.to_owned(),
        loop_wall_s: stats.loop_wall_s,
        loop_cpu_s: stats.loop_cpu_s,
        records,
    }
}
