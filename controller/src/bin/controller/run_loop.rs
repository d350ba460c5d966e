//! The controller process's 1 kHz loop, top to bottom: validate → open the pair → preallocate
//! the log and start its writer → lock memory, pin, raise priority (warn and carry on if
//! refused) → loop { wait for a sample → take the newest → step → send → log } → finish the log
//! and write the stats. The loop is [`ControlLoop`], one method per step.
//!
//! Our loop allocates nothing (the logs are preallocated and prefaulted, and writer threads turn
//! them into `controller.csv` and `controller_timing.csv` while the loop runs); iceoryx2 0.10's
//! loan allocates one 48-byte `Rc` per send (`tests/tests/loop_allocations.rs`). It takes no
//! lock shared with another thread, does no I/O but the iceoryx2 send and the event waits, and
//! builds no `String`, not even on its error path (its errors are `Copy` enums).

use crate::answer_timing::{self, AnswerTiming};
use crate::live_fields::ControllerLive;
use crate::{DEFAULT_CPU, RunArgs};
use controller::config::LawParams;
use controller::diagnostics_log::{self, LogRecord};
use controller::{ControlLaw, ControllerScenario, Ptppc, StepOutput, TraditionalPpc};
use ipc_types::{
    CONTRACT_VERSION, JOINT_COUNT, SENSOR_FLAG_LAST_SAMPLE, SENSOR_FLAG_LOCKSTEP, SensorSample, TorqueCommand, status,
};
use pair_runtime::live::{LiveStream, TimeDecimator};
use pair_runtime::process::error::ProcessError;
use pair_runtime::process::exit::ProcessExit;
use pair_runtime::process::options::ValidatedProcessArgs;
use pair_runtime::process::preflight;
use pair_runtime::process::stats::{ControllerEnding, ControllerStats};
use pair_runtime::realtime::{self, RtRequest};
use pair_runtime::records::reserved::STATS_FILE_ROOM;
use pair_runtime::records::{
    CsvRecordFile, RecordFileReport, RecordSink, RecordSource, RecordWriter, ReservedFile, TwinFile, binary_twin,
    record_log,
};
use pair_runtime::transport::{ControllerEndpoint, OpenError, PeerState, ReceiveError, SendError};
use pair_runtime::wait::PlacedWait;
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

/// The writers of `controller.csv` and `controller_timing.csv` and the stats file's reserved
/// room (with a run folder).
type RecordFiles = (Vec<RecordWriter>, ReservedFile);

fn run_law<L: ControlLaw + Clone>(
    args: &RunArgs,
    options: &ValidatedProcessArgs,
    mut law: L,
) -> Result<ControllerEnding, RunError> {
    let pair = &args.process.pair;
    check_records_keepable(args)?;
    shutdown::install_handler();

    // 2. Preallocate the log, touching every page so the loop never page-faults on it. Before
    //    the pair is opened: the plant times the first answer from the moment the controller
    //    appears, and a long run's log can take longer to touch than the stall timeout.
    let (mut log, log_source) = record_log(args.log_capacity, LogRecord::default());
    let (mut timing, timing_source) = record_log(args.log_capacity, AnswerTiming::default());

    // 3. Open the pair: a second controller is refused here, before it creates any file. Then,
    //    with a run folder, start the log's writer and reserve the stats file's room.
    let endpoint = ControllerEndpoint::open_controller(pair, &options.names, &options.domain)?;
    let live = match options.live {
        Some(target) => {
            let source = ControllerLive { log: log_source.clone(), decimator: TimeDecimator::new(target.rate_hz) };
            Some(LiveStream::start(source, target).map_err(ProcessError::from)?)
        }
        None => None,
    };
    let files = start_record_files(args, log_source, timing_source)?;

    // 4. Real-time setup, last, so that locking memory covers everything the loop touches.
    let (rt, wait) = apply_realtime(args, options, law.name());
    let options = &ValidatedProcessArgs { strategy: wait.effective, ..options.clone() };

    // 5. The loop.
    let mut stats = RunStats::default();
    let loop_clock = clock::LoopClock::start();
    let result = ControlLoop::new(pair, options, &endpoint, &mut law, &mut log, &mut timing, &mut stats).run();
    (stats.loop_wall_s, stats.loop_cpu_s) = loop_clock.elapsed_s();
    // A failure mid-run still leaves every step before it on disk, with stats that say so (the
    // error itself is printed last, by `run`).
    let ending = *result.as_ref().unwrap_or(&ControllerEnding::Failed);

    // 6. Report and write what was recorded.
    report_counts(args, &law, &stats, ending);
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
        let summary = controller_stats(&law, &log, &stats, ending, rt, &wait.summary(), records);
        stats_file.write_json(&summary).map_err(|source| ProcessError::Write { dir: dir.clone(), source })?;
    }
    Ok(result?)
}

/// The records must be keepable: a writable run folder and a log that fits in memory.
fn check_records_keepable(args: &RunArgs) -> Result<(), ProcessError> {
    if let Some(dir) = &args.process.run_dir {
        preflight::check_run_dir_writable(dir)?;
    }
    let log_bytes =
        (args.log_capacity as u64).saturating_mul((size_of::<LogRecord>() + size_of::<AnswerTiming>()) as u64);
    preflight::check_buffers_fit(log_bytes, &format!("the controller's log of {} steps", args.log_capacity))?;
    Ok(())
}

/// With a run folder, starts the writers of `controller.csv` (or `controller.f64`) and
/// `controller_timing.csv` and reserves the stats file's room (so it can be written even if the
/// disk fills up).
fn start_record_files(
    args: &RunArgs,
    log_source: RecordSource<LogRecord>,
    timing_source: RecordSource<AnswerTiming>,
) -> Result<Option<RecordFiles>, ProcessError> {
    let Some(dir) = &args.process.run_dir else { return Ok(None) };
    let pair = &args.process.pair;
    let write_error = |source| ProcessError::Write { dir: dir.clone(), source };
    let (name, format_row): (_, fn(&LogRecord, &mut Vec<u8>)) = if args.f64_log {
        (diagnostics_log::F64_ROWS_NAME, |r, out| r.write_f64_row(out))
    } else {
        // Writing into a Vec cannot fail.
        (diagnostics_log::CSV_NAME, |r, out| drop(r.write_csv_row(out)))
    };
    // A log in binary rows is its own twin.
    let twin = (args.process.binary_twins && !args.f64_log).then(|| TwinFile {
        path: binary_twin::path(dir, binary_twin::CONTROLLER_LOG),
        format_row: LogRecord::write_f64_row,
    });
    let file = CsvRecordFile {
        path: dir.join(name),
        header: format!("{}\n", diagnostics_log::csv_header(JOINT_COUNT)).into_bytes(),
        format_row,
        twin,
    };
    let stats = ReservedFile::create(&dir.join("controller_stats.json"), STATS_FILE_ROOM).map_err(write_error)?;
    let timing_file = CsvRecordFile {
        path: dir.join("controller_timing.csv"),
        header: format!("{}\n", answer_timing::CSV_HEADER).into_bytes(),
        format_row: answer_timing::write_csv_row,
        twin: None,
    };
    let writers = vec![
        RecordWriter::start(format!("controller {pair}"), file, log_source).map_err(write_error)?,
        RecordWriter::start(format!("controller {pair}"), timing_file, timing_source).map_err(write_error)?,
    ];
    Ok(Some((writers, stats)))
}

/// Locks memory, pins and raises the priority (one warning if anything is refused), then places
/// the wait; prints what the run got. Returns the real-time settings obtained, described, and
/// the wait.
fn apply_realtime(args: &RunArgs, options: &ValidatedProcessArgs, law_name: &str) -> (String, PlacedWait) {
    let pair = &args.process.pair;
    let cpu = args.process.cpu.unwrap_or(DEFAULT_CPU);
    let request = RtRequest::for_loop(
        !args.process.realtime.no_rt,
        !args.process.realtime.no_fifo,
        cpu,
        args.process.realtime.priority,
    );
    let rt = realtime::apply(&request);
    if let Some(warning) = rt.warning() {
        console_line!("controller {pair}: {warning}");
    }
    // The default wait spins only where this process has a CPU to itself; elsewhere it sleeps on
    // the event in real time and yields its polls in lockstep (`wait::placement`).
    let wait = options.place_wait(args.lockstep);
    console_line!(
        "controller {pair}: {law_name} law, wait {wait}, {rt}, services {} and {}",
        options.names.sensor,
        options.names.torque
    );
    (rt.to_string(), wait)
}

/// Prints how the run ended and what it counted.
fn report_counts<L: ControlLaw>(args: &RunArgs, law: &L, stats: &RunStats, ending: ControllerEnding) {
    let pair = &args.process.pair;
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
}

/// A sample taken from the queue: the newest one, with what was passed over to reach it.
#[derive(Clone, Copy)]
struct Taken {
    sample: SensorSample,
    /// Older samples still queued, passed over for this one.
    skipped: u64,
    /// Cycles since the last answered sample that never arrived (the queue dropped them).
    lost: u64,
    /// When the sample counted as taken (`CLOCK_MONOTONIC` ns).
    receive_ns: u64,
    /// The longest time the wait for it was kept from running, ns.
    wait_stall_ns: u64,
}

/// One run of the control loop: the state that lives from sample to sample. [`Self::run`] reads
/// top to bottom: wait for a sample → take the newest → step the law → answer and log → expect
/// the next one.
struct ControlLoop<'a, L> {
    pair: &'a str,
    options: &'a ValidatedProcessArgs,
    endpoint: &'a ControllerEndpoint,
    law: &'a mut L,
    log: &'a mut RecordSink<LogRecord>,
    timing: &'a mut RecordSink<AnswerTiming>,
    stats: &'a mut RunStats,
    /// A copy of the law, stepped once while the wait spins just before a sample is due: it runs
    /// the step's code on the law's data, so the real step finds both in the caches (after a
    /// sleep they are cold, and the step takes several times as long).
    rehearsal: L,
    /// When a plant that never sent a sample is given up on (`CLOCK_MONOTONIC` ns).
    connect_deadline_ns: u64,
    /// Whether the law has started (on the first sample).
    started: bool,
    /// When the last answered sample was taken (`CLOCK_MONOTONIC` ns).
    last_arrival_ns: u64,
    /// When the next sample is expected (`CLOCK_MONOTONIC` ns): where the wait's spin is centred.
    expected_ns: u64,
    /// Simulated time of the last answered sample, s.
    last_sim_time_s: f64,
    /// Joint angles of the last answered sample, rad (what the rehearsal steps on).
    last_q: [f64; JOINT_COUNT],
    /// Cycle of the last answered sample.
    last_cycle: Option<u64>,
    /// Whether the plant's current silence was already reported as a stall.
    plant_stall_reported: bool,
    /// The samples' period, s, read off their simulated times.
    period_s: f64,
}

impl<'a, L: ControlLaw + Clone> ControlLoop<'a, L> {
    fn new(
        pair: &'a str,
        options: &'a ValidatedProcessArgs,
        endpoint: &'a ControllerEndpoint,
        law: &'a mut L,
        log: &'a mut RecordSink<LogRecord>,
        timing: &'a mut RecordSink<AnswerTiming>,
        stats: &'a mut RunStats,
    ) -> Self {
        let now = clock::monotonic_ns();
        Self {
            pair,
            options,
            endpoint,
            rehearsal: law.clone(),
            law,
            log,
            timing,
            stats,
            connect_deadline_ns: now + options.connect_timeout_ns,
            started: false,
            last_arrival_ns: now,
            expected_ns: now,
            last_sim_time_s: f64::NAN,
            last_q: [0.0; JOINT_COUNT],
            last_cycle: None,
            plant_stall_reported: false,
            period_s: 0.0,
        }
    }

    /// Waits for, answers and logs samples until the plant's last sample, Ctrl-C, or the plant's
    /// disappearance.
    fn run(mut self) -> Result<ControllerEnding, LoopError> {
        loop {
            let Some(sample) = self.wait_for_sample()? else {
                match self.after_silence() {
                    Some(ending) => return Ok(ending),
                    None => continue,
                }
            };
            let taken = self.take_newest(sample)?;
            // A sample of another contract version cannot be read safely: drop it, count it,
            // and answer nothing (the plant sees a miss).
            if taken.sample.contract_version != CONTRACT_VERSION {
                self.stats.version_mismatches += 1;
                continue;
            }
            let output = match self.step(&taken) {
                Ok(output) => output,
                Err(ending) => return Ok(ending),
            };
            self.answer(&taken, output)?;
            if taken.sample.flags & SENSOR_FLAG_LAST_SAMPLE != 0 {
                return Ok(ControllerEnding::LastSample);
            }
            self.expect_next(&taken);
        }
    }

    /// Waits for a sample, or a slice of silence long enough to check on the plant (`None`).
    /// While the wait spins just before the sample is due, it loans the answer's slot and
    /// rehearses the step.
    fn wait_for_sample(&mut self) -> Result<Option<SensorSample>, LoopError> {
        let endpoint = self.endpoint;
        let now = clock::monotonic_ns();
        let deadline = now + self.options.peer_timeout_ns;
        let (started, law, rehearsal, last_q) = (self.started, &*self.law, &mut self.rehearsal, &self.last_q);
        let next_sim_time_s = self.last_sim_time_s + self.period_s;
        let received =
            endpoint.wait_receive_then(self.options.strategy, self.expected_ns.max(now), deadline, || {
                let _ = endpoint.prepare_send();
                if started {
                    rehearsal.clone_from(law);
                    std::hint::black_box(rehearsal.step(next_sim_time_s, last_q));
                }
            })?;
        Ok(received)
    }

    /// After a slice of silence: `Some(ending)` when the run is over (Ctrl-C, no plant in
    /// time, the plant gone), `None` to wait again (reporting a plant that is alive but silent
    /// for longer than the stall timeout, once).
    fn after_silence(&mut self) -> Option<ControllerEnding> {
        let pair = self.pair;
        if shutdown::requested() {
            return Some(ControllerEnding::Interrupted);
        }
        if !self.started {
            if clock::monotonic_ns() > self.connect_deadline_ns {
                console_line!(
                    "controller {pair}: no sensor sample within {} s; giving up",
                    self.options.connect_timeout_ns as f64 / 1e9
                );
                return Some(ControllerEnding::NeverConnected);
            }
            return None;
        }
        match self.endpoint.peer_state() {
            PeerState::Alive => {
                let silent_ns = clock::monotonic_ns() - self.last_arrival_ns;
                if !self.plant_stall_reported && silent_ns >= self.options.stall_timeout_ns {
                    self.plant_stall_reported = true;
                    console_line!(
                        "controller {pair}: plant stalled: its process is alive but has sent no sample for {} ms; waiting for it",
                        silent_ns / 1_000_000
                    );
                }
                None
            }
            state => {
                console_line!(
                    "controller {pair}: plant is {} ({} ms without a sample); stopping",
                    if state == PeerState::Dead { "dead" } else { "gone" },
                    (clock::monotonic_ns() - self.last_arrival_ns) / 1_000_000
                );
                self.endpoint.clean_up_dead_nodes();
                Some(ControllerEnding::PlantGone)
            }
        }
    }

    /// Fell behind: answers only the newest sample; the TD handles the longer interval. The
    /// sample counts as taken once it is known to be the newest, so the receive stamp follows
    /// this check and `compute` (send stamp − receive stamp) is the law's work alone.
    fn take_newest(&mut self, mut sample: SensorSample) -> Result<Taken, LoopError> {
        let mut skipped = 0;
        while let Some(newer) = self.endpoint.try_receive()? {
            skipped += 1;
            sample = newer;
        }
        self.stats.skipped_samples += skipped;
        // Cycles between the last answered sample and this one that were neither answered nor
        // skipped here never arrived: the queue overflowed (safe overflow drops the oldest).
        let lost = self.last_cycle.map_or(0, |last| sample.cycle.saturating_sub(last + 1).saturating_sub(skipped));
        self.stats.lost_samples += lost;
        let receive_ns = clock::monotonic_ns();
        let wait_stall_ns = self.endpoint.last_wait_stall_ns();
        Ok(Taken { sample, skipped, lost, receive_ns, wait_stall_ns })
    }

    /// Steps the law on the sample, starting it on the first. `Err(ending)` ends the run: the
    /// law refused to start (the plant is told so with the safe output).
    fn step(&mut self, taken: &Taken) -> Result<StepOutput, ControllerEnding> {
        let sample = &taken.sample;
        if self.started {
            return Ok(self.law.step(sample.sim_time_s, &sample.q_rad));
        }
        match self.law.start(sample.sim_time_s, &sample.q_rad) {
            Ok(output) => {
                self.started = true;
                Ok(output)
            }
            Err(e) => {
                console_line!("controller {}: error: cannot start on the first sample: {e}", self.pair);
                let _ = self.endpoint.send(command(sample, taken.receive_ns, StepOutput::safe(status::NOT_STARTED)));
                Err(ControllerEnding::StartRefused)
            }
        }
    }

    /// Sends the torque answering the sample, then logs the step and its timing.
    fn answer(&mut self, taken: &Taken, output: StepOutput) -> Result<(), LoopError> {
        let answer = command(&taken.sample, taken.receive_ns, output);
        self.endpoint.send(answer)?;
        self.stats.answered += 1;
        // The timing log has the law's log's capacity; when that is full, both stop (counted
        // as `log_dropped`).
        self.timing.push(AnswerTiming {
            cycle: taken.sample.cycle,
            receive_ns: taken.receive_ns,
            send_ns: answer.send_time_ns,
            skipped_before: taken.skipped.min(u64::from(u32::MAX)) as u32,
            lost_before: taken.lost.min(u64::from(u32::MAX)) as u32,
            wait_stall_ns: taken.wait_stall_ns,
        });
        if !self.log.push(LogRecord { cycle: taken.sample.cycle, diagnostics: *self.law.diagnostics(), output }) {
            self.stats.log_dropped += 1;
        }
        Ok(())
    }

    /// Remembers the answered sample and when the next one is due. In real time it is published
    /// one period after this one was (the period is read off the samples' simulated times).
    /// Predicting from the publish stamp, not from our own receive time, keeps a late wake-up
    /// from shifting every later spin window. In lockstep the next sample comes as soon as the
    /// plant has integrated.
    fn expect_next(&mut self, taken: &Taken) {
        let sample = &taken.sample;
        self.period_s = (sample.sim_time_s - self.last_sim_time_s).clamp(1e-9, 1.0);
        let period_ns = (self.period_s * 1e9) as u64;
        self.last_arrival_ns = taken.receive_ns;
        self.plant_stall_reported = false;
        self.last_sim_time_s = sample.sim_time_s;
        self.last_q = sample.q_rad;
        self.last_cycle = Some(sample.cycle);
        self.expected_ns = if sample.flags & SENSOR_FLAG_LOCKSTEP != 0 {
            taken.receive_ns
        } else {
            sample.publish_time_ns + period_ns
        };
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
