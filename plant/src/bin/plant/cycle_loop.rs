//! The plant process's 1 kHz loop, top to bottom: validate → open the pair → preallocate the
//! records and start their writers → lock memory, pin, raise priority (warn and carry on if
//! refused) → wait for the controller → loop { wake up at the absolute time → publish q_k →
//! await τ_k until the deadline → apply it (or hold τ_{k−1}) → integrate [t_k, t_k+1] → record }
//! → finish the records and write the stats.
//!
//! Simulated time is t_k = k·h in both modes, and a real-time run with no misses applies exactly
//! the torques a lockstep run applies, so the two trajectories are identical bit for bit.
//! Our loop allocates nothing (records go to preallocated, prefaulted logs that writer threads
//! turn into CSV files while it runs; iceoryx2 0.10's loan allocates one 48-byte `Rc` per send,
//! `tests/tests/loop_allocations.rs`), shares only atomics with the reporter and the writers,
//! does no I/O but the iceoryx2 calls, and builds no `String`, not even on its error path.

use crate::live_fields::PlantLive;
use crate::reporter::{self, LoopSignals};
use crate::timing_log::{self, CycleTiming, PendingRows};
use crate::{Args, DEFAULT_CPU};
use ipc_types::{
    CONTRACT_VERSION, JOINT_COUNT, SENSOR_FLAG_LAST_SAMPLE, SENSOR_FLAG_LOCKSTEP, SensorSample, TorqueCommand, status,
};
use pair_runtime::live::{LiveStream, LiveTarget, TimeDecimator};
use pair_runtime::process::error::ProcessError;
use pair_runtime::process::exit::ProcessExit;
use pair_runtime::process::options::ValidatedProcessArgs;
use pair_runtime::process::preflight;
use pair_runtime::process::stats::{Mode, PlantEnding, PlantStats};
use pair_runtime::realtime::{self, RtRequest};
use pair_runtime::records::reserved::STATS_FILE_ROOM;
use pair_runtime::records::{
    CsvRecordFile, RecordFileReport, RecordSink, RecordWriter, ReservedFile, TwinFile, binary_twin, record_log,
};
use pair_runtime::transport::{OpenError, PeerState, PlantEndpoint, ReceiveError, SendError, Stranger, StrangerWatch};
use pair_runtime::wait::{PlacedWait, WaitStrategy};
use pair_runtime::{clock, console_line, shutdown};
use plant::Plant;
use plant::config::PlantConfig;
use plant::error::PlantStepError;
use plant::run_config::RunConfig;
use plant::telemetry::TelemetryRecord;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use thiserror::Error;

/// How long after publishing the plant polls for an answer before it notifies the sample's
/// event (see [`CycleLoop::await_answer`]), ns.
const NOTIFY_AFTER_NS: u64 = 10_000;

/// Consecutive real-time misses after which the controller's node is looked up.
const MISSES_BEFORE_PEER_CHECK: u32 = 5;

/// While misses go on, the controller's node is looked up again every this many cycles: the
/// look-up lists a directory, too much work for every cycle of a long stall.
const MISSES_BETWEEN_PEER_CHECKS: u32 = 100;

/// Why the plant failed.
#[derive(Debug, Error)]
enum RunError {
    /// Outside the loop: refused input, the endpoint, the records.
    #[error(transparent)]
    Process(#[from] ProcessError),
    /// No controller connected in time.
    #[error("no controller connected within {seconds} s")]
    NeverConnected {
        /// The connect timeout, s.
        seconds: f64,
    },
    /// The loop failed.
    #[error(transparent)]
    Loop(#[from] LoopError),
}

impl RunError {
    fn exit(&self) -> ProcessExit {
        match self {
            Self::Process(e) => e.exit(),
            Self::NeverConnected { .. } => ProcessExit::PeerGone,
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
    /// Publishing the sensor sample failed.
    #[error(transparent)]
    Send(#[from] SendError),
    /// Receiving or waiting failed.
    #[error(transparent)]
    Receive(#[from] ReceiveError),
    /// The simulation refused or failed a step.
    #[error("plant step at cycle {cycle}: {source}")]
    Step {
        /// The cycle.
        cycle: u64,
        /// Why.
        #[source]
        source: PlantStepError,
    },
}

/// Counters of one run.
#[derive(Debug, Default)]
struct RunStats {
    cycles: u64,
    deadline_misses: u64,
    startup_cycles: u64,
    plant_overruns: u64,
    late_answers: u64,
    rejected_commands: u64,
    funnel_clamp_cycles: u64,
    safe_output_cycles: u64,
    stalled_cycles: u64,
    loop_wall_s: f64,
    loop_cpu_s: f64,
}

/// Everything the loop needs, set up and validated before it starts.
struct Setup {
    options: ValidatedProcessArgs,
    run: RunConfig,
    plant: Plant<JOINT_COUNT>,
    endpoint: PlantEndpoint,
    lockstep: bool,
    rt_description: String,
    /// The wait asked for and the one in effect (`options.strategy`), once placed.
    wait: PlacedWait,
}

/// Where the run's records go while it runs.
struct Records {
    telemetry: RecordSink<TelemetryRecord<JOINT_COUNT>>,
    timing: RecordSink<CycleTiming>,
    /// The writers and the stats file's reserved room (with a run folder).
    files: Option<(Vec<RecordWriter>, ReservedFile)>,
    /// The live stream (with `--live`).
    live: Option<LiveStream>,
}

/// `plant`: the process exit code (see [`ProcessExit`]).
pub fn run(args: &Args) -> ProcessExit {
    match run_inner(args) {
        Ok(PlantEnding::Completed | PlantEnding::Interrupted) => ProcessExit::Ok,
        Ok(PlantEnding::ControllerGone | PlantEnding::ControllerRefusedStart | PlantEnding::ControllerStalled) => {
            ProcessExit::PeerGone
        }
        Ok(PlantEnding::Failed) => ProcessExit::RuntimeFailure,
        Err(error) => {
            console_line!("plant {}: error: {error}", args.process.pair);
            error.exit()
        }
    }
}

fn setup(args: &Args) -> Result<Setup, RunError> {
    let invalid = |e: &dyn std::fmt::Display| RunError::from(ProcessError::invalid(e));
    // 1. Validate everything before anything starts.
    let options = args.process.validate().map_err(|e| invalid(&e))?;
    let scenario = &args.process.scenario;
    let mut run = RunConfig::from_toml_file(scenario).map_err(|e| invalid(&e))?;
    if let Some(d) = args.duration_s {
        run.duration_s = d;
    }
    if let Some(d) = args.deadline_us {
        run.deadline_us = d;
    }
    run.validate().map_err(|e| ProcessError::invalid(format!("{e} (from the command line)")))?;
    let config = PlantConfig::from_toml_file(scenario).map_err(|e| invalid(&e))?;
    let scenario_dir = scenario.parent().map(Path::to_path_buf).unwrap_or_default();
    let model = config.load_model::<JOINT_COUNT>(&scenario_dir).map_err(|e| invalid(&e))?;
    let plant = Plant::new(model, &config).map_err(|e| invalid(&e))?;
    // The records must be keepable: a writable folder and buffers that fit in memory.
    if let Some(dir) = &args.process.run_dir {
        preflight::check_run_dir_writable(dir).map_err(ProcessError::from)?;
    }
    let record_bytes = (size_of::<TelemetryRecord<JOINT_COUNT>>() + size_of::<CycleTiming>()) as u64;
    preflight::check_buffers_fit(
        run.cycles().saturating_mul(record_bytes),
        &format!("the plant's records of {} cycles", run.cycles()),
    )
    .map_err(ProcessError::from)?;
    shutdown::install_handler();

    // 2. Open the pair.
    let endpoint = PlantEndpoint::open_plant(&args.process.pair, &options.names, &options.domain)?;
    let wait = PlacedWait::kept(options.strategy);
    Ok(Setup { options, run, plant, endpoint, lockstep: args.lockstep, rt_description: String::new(), wait })
}

/// Preallocates the records of `cycles` cycles and, with a run folder, starts their writers
/// and reserves the stats file's room (so it can be written even if the disk fills up).
fn start_records(args: &Args, cycles: u64, live: Option<LiveTarget>) -> Result<Records, ProcessError> {
    let blank = TelemetryRecord::<JOINT_COUNT> {
        t: 0.0,
        base_position: [0.0; 3],
        base_orientation_wxyz: [0.0; 4],
        base_linear_velocity: [0.0; 3],
        base_angular_velocity: [0.0; 3],
        q: [0.0; JOINT_COUNT],
        qd: [0.0; JOINT_COUNT],
        joint_torque: [0.0; JOINT_COUNT],
        base_torque: [0.0; 3],
    };
    let (telemetry, telemetry_source) = record_log(cycles as usize, blank);
    let (timing, timing_source) = record_log(cycles as usize, CycleTiming::default());
    let live = match live {
        Some(target) => {
            let source = PlantLive {
                telemetry: telemetry_source.clone(),
                timing: timing_source.clone(),
                decimator: TimeDecimator::new(target.rate_hz),
            };
            Some(LiveStream::start(source, target)?)
        }
        None => None,
    };
    let Some(dir) = &args.process.run_dir else { return Ok(Records { telemetry, timing, files: None, live }) };
    let write_error = |source| ProcessError::Write { dir: dir.clone(), source };
    let who = format!("plant {}", args.process.pair);
    let mut header = Vec::new();
    TelemetryRecord::<JOINT_COUNT>::write_csv_header(&mut header).map_err(write_error)?;
    let twin_path = |name| args.process.binary_twins.then(|| binary_twin::path(dir, name));
    let telemetry_file = CsvRecordFile {
        path: dir.join("telemetry.csv"),
        header,
        format_row: |r: &TelemetryRecord<JOINT_COUNT>, out: &mut Vec<u8>| {
            // Writing into a Vec cannot fail.
            let _ = r.write_csv_row(out);
        },
        twin: twin_path(binary_twin::TELEMETRY)
            .map(|path| TwinFile { path, format_row: TelemetryRecord::<JOINT_COUNT>::write_f64_row }),
    };
    let timing_file = CsvRecordFile {
        path: dir.join("timing.csv"),
        header: format!("{}\n", timing_log::CSV_HEADER).into_bytes(),
        format_row: timing_log::write_csv_row,
        twin: twin_path(binary_twin::TIMING).map(|path| TwinFile { path, format_row: timing_log::write_u64_row }),
    };
    let stats = ReservedFile::create(&dir.join("plant_stats.json"), STATS_FILE_ROOM).map_err(write_error)?;
    let mut writers = Vec::with_capacity(2);
    // Without a writer the loop still fills the preallocated log (the live stream reads it).
    if !args.no_telemetry {
        writers.push(RecordWriter::start(who.clone(), telemetry_file, telemetry_source).map_err(write_error)?);
    }
    writers.push(RecordWriter::start(who, timing_file, timing_source).map_err(write_error)?);
    Ok(Records { telemetry, timing, files: Some((writers, stats)), live })
}

/// Real-time setup, once the records are preallocated and the ports are open, so that locking
/// memory covers everything the loop touches. Lockstep is a batch computation, not a real-time
/// one: a SCHED_FIFO thread computing flat out would starve the machine, so it keeps normal
/// priority. One warning line if anything is refused.
fn apply_realtime(args: &Args, s: &mut Setup) {
    let cpu = args.process.cpu.unwrap_or(DEFAULT_CPU);
    let request = RtRequest::for_loop(
        !args.process.realtime.no_rt,
        !args.lockstep && !args.process.realtime.no_fifo,
        cpu,
        args.process.realtime.priority,
    );
    let rt = realtime::apply(&request);
    if let Some(warning) = rt.warning() {
        console_line!("plant {}: {warning}", args.process.pair);
    }
    s.rt_description = rt.to_string();
    // The default wait spins only where this process has a CPU to itself; elsewhere it sleeps on
    // the event in real time and yields its polls in lockstep (`wait::placement`).
    s.wait = s.options.place_wait(args.lockstep);
    s.options.strategy = s.wait.effective;
}

fn run_inner(args: &Args) -> Result<PlantEnding, RunError> {
    let pair = &args.process.pair;
    let mut s = setup(args)?;
    let cycles = s.run.cycles();
    let mut records = start_records(args, cycles, s.options.live)?;
    apply_realtime(args, &mut s);

    // 3. Wait for the controller to connect.
    let connect_deadline = clock::monotonic_ns() + s.options.connect_timeout_ns;
    while !s.endpoint.peer_connected() {
        if shutdown::requested() {
            return Ok(PlantEnding::Interrupted);
        }
        if clock::monotonic_ns() > connect_deadline {
            return Err(RunError::NeverConnected { seconds: args.process.timeouts.connect_timeout_s });
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    console_line!(
        "plant {pair}: {} mode, {cycles} cycles of {} ms, deadline {} µs, wait {}, {}",
        if s.lockstep { "lockstep" } else { "real-time" },
        s.run.period_s * 1e3,
        s.run.deadline_us,
        s.wait,
        s.rt_description
    );

    let signals = Arc::new(LoopSignals::default());
    let watch = StrangerWatch::new(pair, &s.options.names, &s.options.domain)?;
    let reporter = reporter::spawn(pair.clone(), cycles, args.progress, signals.clone(), watch);
    let mut stats = RunStats::default();
    let loop_clock = pair_runtime::clock::LoopClock::start();
    let result =
        CycleLoop::new(pair, &mut s, &signals, &mut records.telemetry, &mut records.timing, &mut stats).run(cycles);
    (stats.loop_wall_s, stats.loop_cpu_s) = loop_clock.elapsed_s();
    signals.finished.store(true, Ordering::Relaxed);
    // Ends the reporter's tick now rather than up to 100 ms later (`unpark` publishes the store).
    reporter.thread().unpark();
    let strangers = reporter.join().unwrap_or_default();
    // A failure mid-run still leaves every cycle before it on disk, with stats that say so
    // (the error itself is printed last, by `run`).
    let ending = *result.as_ref().unwrap_or(&PlantEnding::Failed);

    // 4. Report, finish the records and write the stats.
    console_line!(
        "plant {pair}: {ending:?} after {} cycles, {} deadline misses, {} plant overruns, {} late answers, {} rejected commands",
        stats.cycles,
        stats.deadline_misses,
        stats.plant_overruns,
        stats.late_answers,
        stats.rejected_commands
    );
    if let Some(live) = records.live {
        let report = live.finish();
        console_line!(
            "plant {pair}: live stream: {} datagrams sent, {} refused by the socket",
            report.sent,
            report.failed
        );
    }
    if let (Some(dir), Some((writers, stats_file))) = (&args.process.run_dir, records.files) {
        let reports: Vec<RecordFileReport> = writers.into_iter().map(RecordWriter::finish).collect();
        stats_file
            .write_json(&plant_stats(&s, &stats, ending, reports, strangers))
            .map_err(|source| ProcessError::Write { dir: dir.clone(), source })?;
    }
    Ok(result?)
}

/// Whether a command may be applied: right version and finite torques.
fn acceptable(cmd: &TorqueCommand) -> bool {
    cmd.contract_version == CONTRACT_VERSION && cmd.tau_nm.iter().all(|t| t.is_finite())
}

/// What [`CycleLoop::await_answer`] got.
enum Answer {
    /// The command answering this cycle, and when the plant took it (`CLOCK_MONOTONIC` ns).
    Command(TorqueCommand, u64),
    /// None by the deadline (real time).
    Missed,
}

/// One run of the cycle loop: the state that lives from cycle to cycle.
struct CycleLoop<'a> {
    pair: &'a str,
    s: &'a mut Setup,
    signals: &'a LoopSignals,
    telemetry: &'a mut RecordSink<TelemetryRecord<JOINT_COUNT>>,
    timing: &'a mut RecordSink<CycleTiming>,
    stats: &'a mut RunStats,
    /// The torque applied over the current step (held on a miss or a rejection).
    torque: [f64; JOINT_COUNT],
    consecutive_misses: u32,
    /// When the current run of unanswered cycles began (`CLOCK_MONOTONIC` ns).
    unanswered_since_ns: Option<u64>,
    /// Whether the controller is alive but has not answered for longer than the stall timeout.
    stalled: bool,
    /// Whether any answer came yet (in time or late): misses before the first are the start-up,
    /// not deadline misses.
    answered_once: bool,
    /// The longest time this cycle's wait for its answer was kept from running, ns.
    answer_stall_ns: u64,
    /// The last cycles' timing rows, held back so that a late answer can join its cycle's row.
    pending: PendingRows,
    wake: clock::WakeLatency,
}

impl<'a> CycleLoop<'a> {
    fn new(
        pair: &'a str,
        s: &'a mut Setup,
        signals: &'a LoopSignals,
        telemetry: &'a mut RecordSink<TelemetryRecord<JOINT_COUNT>>,
        timing: &'a mut RecordSink<CycleTiming>,
        stats: &'a mut RunStats,
    ) -> Self {
        Self {
            pair,
            s,
            signals,
            telemetry,
            timing,
            stats,
            torque: [0.0; JOINT_COUNT],
            consecutive_misses: 0,
            unanswered_since_ns: None,
            stalled: false,
            answered_once: false,
            answer_stall_ns: 0,
            pending: PendingRows::new(),
            wake: clock::WakeLatency::default(),
        }
    }

    fn run(mut self, cycles: u64) -> Result<PlantEnding, LoopError> {
        let result = self.run_cycles(cycles);
        // However the loop ended, the rows held for late answers go to the log.
        for row in self.pending.drain() {
            self.timing.push(row);
        }
        result
    }

    fn run_cycles(&mut self, cycles: u64) -> Result<PlantEnding, LoopError> {
        let period_ns = self.s.run.period_ns();
        // The first wake-up is one period from now, leaving the controller time to get ready.
        let start_ns = clock::monotonic_ns() + period_ns;
        for k in 0..cycles {
            // Wake up at the cycle's absolute time (real time) or at once (lockstep).
            let scheduled_ns = if self.s.lockstep { 0 } else { start_ns + k * period_ns };
            self.wake_up(scheduled_ns)?;
            if shutdown::requested() {
                return Ok(PlantEnding::Interrupted);
            }
            let wake_ns = clock::monotonic_ns();
            let publish_ns = self.publish(k, k + 1 == cycles)?;
            let mut record = CycleTiming { cycle: k, scheduled_ns, wake_ns, publish_ns, ..CycleTiming::default() };
            let answer = match self.await_answer(k, scheduled_ns, wake_ns, publish_ns)? {
                Ok(answer) => answer,
                Err(ending) => return Ok(ending),
            };
            if let Err(ending) = self.apply(k, answer, &mut record) {
                return Ok(ending);
            }
            self.integrate(k)?;
            self.stats.cycles = k + 1;
            self.signals.cycles_done.store(k + 1, Ordering::Relaxed);
        }
        Ok(PlantEnding::Completed)
    }

    /// Sleeps to `scheduled_ns` (real time). A timer wake-up of a halted vCPU costs tens of µs;
    /// with a spinning strategy the loop wakes that much early and spins the rest of the way.
    /// The sensor sample's shared-memory slot is loaned between the sleep and the spin, so the
    /// publish itself only writes it.
    fn wake_up(&mut self, scheduled_ns: u64) -> Result<(), LoopError> {
        let endpoint = &self.s.endpoint;
        let mut prepared = Ok(());
        if self.s.lockstep {
            prepared = endpoint.prepare_send();
        } else {
            let lead = self.s.options.strategy.wake_lead_ns();
            self.wake.sleep_then_spin_until_ns_then(scheduled_ns, lead, || prepared = endpoint.prepare_send());
        }
        Ok(prepared?)
    }

    /// Publishes q_k; returns the publish time stamp.
    /// The notification follows in [`await_answer`](Self::await_answer).
    fn publish(&mut self, k: u64, last: bool) -> Result<u64, LoopError> {
        let mode = if self.s.lockstep { SENSOR_FLAG_LOCKSTEP } else { 0 };
        let publish_ns = clock::monotonic_ns();
        self.s.endpoint.publish(SensorSample {
            contract_version: CONTRACT_VERSION,
            flags: mode | if last { SENSOR_FLAG_LAST_SAMPLE } else { 0 },
            cycle: k,
            sim_time_s: k as f64 * self.s.run.period_s,
            publish_time_ns: publish_ns,
            q_rad: self.s.plant.joint_angles(),
        })?;
        Ok(publish_ns)
    }

    /// Waits for τ_k until the deadline; answers to earlier cycles are late and dropped. The
    /// deadline runs from the scheduled wake-up, or from the actual one if the plant itself woke
    /// late (a plant overrun, counted apart): the controller always gets its budget. In lockstep
    /// it waits as long as the controller is alive. `Err(ending)` ends the run.
    fn await_answer(
        &mut self,
        k: u64,
        scheduled_ns: u64,
        wake_ns: u64,
        publish_ns: u64,
    ) -> Result<Result<Answer, PlantEnding>, LoopError> {
        let lockstep = self.s.lockstep;
        let deadline_ns = self.s.run.deadline_us * 1000;
        if !lockstep && wake_ns > scheduled_ns + deadline_ns {
            self.stats.plant_overruns += 1;
        }
        let deadline_at = scheduled_ns.max(wake_ns) + deadline_ns;
        // The sample's notification, for a controller that sleeps on the event, is made after a
        // short poll for the answer of one that spins: a notification to a sleeping listener
        // costs the sender a wake-up, many times what one to a spinning listener costs
        // (`docs/performance.md`, "Where the microseconds go"), too long to sit between the
        // publish and a fast answer. A sleeping controller is woken at most NOTIFY_AFTER_NS late.
        // A loop whose polls yield (lockstep on a shared CPU) yields in this poll too.
        let poll =
            if self.s.options.strategy.yields() { WaitStrategy::BusyPoll.yielding() } else { WaitStrategy::BusyPoll };
        let early = self.s.endpoint.wait_receive(poll, publish_ns, publish_ns + NOTIFY_AFTER_NS)?;
        let early_ns = clock::monotonic_ns();
        self.answer_stall_ns = self.s.endpoint.last_wait_stall_ns();
        self.s.endpoint.notify()?;
        match early {
            Some(cmd) if cmd.cycle == k => return Ok(Ok(Answer::Command(cmd, early_ns))),
            Some(late) => self.late_answer(&late, early_ns),
            None => {}
        }
        loop {
            let until = if lockstep { clock::monotonic_ns() + self.s.options.peer_timeout_ns } else { deadline_at };
            let received = self.s.endpoint.wait_receive(self.s.options.strategy, publish_ns, until)?;
            self.answer_stall_ns = self.answer_stall_ns.max(self.s.endpoint.last_wait_stall_ns());
            match received {
                Some(cmd) if cmd.cycle == k => return Ok(Ok(Answer::Command(cmd, clock::monotonic_ns()))),
                Some(late) => self.late_answer(&late, clock::monotonic_ns()),
                None if shutdown::requested() => return Ok(Err(PlantEnding::Interrupted)),
                None if !lockstep => return Ok(Ok(Answer::Missed)),
                None => {
                    if self.s.endpoint.peer_state() != PeerState::Alive {
                        console_line!("plant {}: controller is gone (no answer to cycle {k}); stopping", self.pair);
                        self.s.endpoint.clean_up_dead_nodes();
                        return Ok(Err(PlantEnding::ControllerGone));
                    }
                    let waited_ns = clock::monotonic_ns() - publish_ns;
                    if waited_ns >= self.s.options.stall_timeout_ns {
                        console_line!(
                            "plant {}: controller stalled: its process is alive but has not answered cycle {k} for {} ms; stopping",
                            self.pair,
                            waited_ns / 1_000_000
                        );
                        return Ok(Err(PlantEnding::ControllerStalled));
                    }
                }
            }
        }
    }

    /// An answer to an earlier cycle, taken at `taken_ns`: counted, and its stamps kept in its
    /// cycle's row while that row is held.
    fn late_answer(&mut self, cmd: &TorqueCommand, taken_ns: u64) {
        // The controller is up: the start-up ends with its first answer, late or not.
        self.answered_once = true;
        self.stats.late_answers += 1;
        self.pending.add_late_answer(cmd.cycle, cmd.receive_time_ns, cmd.send_time_ns, taken_ns);
    }

    /// Hands the cycle's row to the window of held rows; the row that leaves it goes to the log.
    fn keep_row(&mut self, record: CycleTiming) {
        if let Some(row) = self.pending.hold(record) {
            // The log holds every planned cycle, so a push cannot be refused.
            self.timing.push(row);
        }
    }

    /// Applies τ_k, or holds τ_{k−1} on a miss or an unusable command, and records the cycle's
    /// stamps. `Err(ending)` ends the run.
    fn apply(&mut self, k: u64, answer: Answer, record: &mut CycleTiming) -> Result<(), PlantEnding> {
        record.answer_wait_stall_ns = self.answer_stall_ns;
        if matches!(answer, Answer::Command(..)) {
            self.answered_once = true;
        }
        match answer {
            Answer::Command(cmd, torque_receive_ns) if acceptable(&cmd) => {
                if cmd.status & status::NOT_STARTED != 0 {
                    console_line!("plant {}: the controller refused to start; stopping", self.pair);
                    return Err(PlantEnding::ControllerRefusedStart);
                }
                self.torque = cmd.tau_nm;
                self.consecutive_misses = 0;
                self.unanswered_since_ns = None;
                if self.stalled {
                    self.stalled = false;
                    self.signals.stall_ended.store(true, Ordering::Relaxed);
                }
                let clamped = cmd.status & (status::CLAMP_Q_MASK | status::CLAMP_X_MASK) != 0;
                self.stats.funnel_clamp_cycles += u64::from(clamped);
                if cmd.status & status::REJECTED_MASK != 0 {
                    self.stats.safe_output_cycles += 1;
                    self.signals.note_safe_output(k);
                }
                record.controller_receive_ns = cmd.receive_time_ns;
                record.controller_send_ns = cmd.send_time_ns;
                record.torque_receive_ns = torque_receive_ns;
                record.status = cmd.status;
            }
            held => {
                match held {
                    // It came in time but cannot be applied: a rejection, not a miss.
                    Answer::Command(cmd, _) => {
                        self.stats.rejected_commands += 1;
                        record.rejected = true;
                        record.status = cmd.status;
                    }
                    Answer::Missed => {
                        record.missed = true;
                        record.status = status::DEADLINE_MISSED;
                        if self.answered_once {
                            self.stats.deadline_misses += 1;
                            self.signals
                                .note_miss(k, record.wake_ns > record.scheduled_ns + self.s.run.deadline_us * 1000);
                        } else {
                            // The controller has not answered yet: the start-up, not a miss.
                            self.stats.startup_cycles += 1;
                            record.startup = true;
                        }
                    }
                }
                self.consecutive_misses += 1;
                let since = *self.unanswered_since_ns.get_or_insert(record.wake_ns);
                // Alive but silent for longer than the stall timeout (frozen, e.g. SIGSTOP): a
                // held torque would keep accelerating the arm, so apply zero torque (no energy
                // injected, the contract's safe output) until the controller answers again.
                if !self.stalled && record.wake_ns.saturating_sub(since) >= self.s.options.stall_timeout_ns {
                    self.stalled = true;
                    self.signals.stall_began.store(true, Ordering::Relaxed);
                }
                if self.stalled {
                    self.torque = [0.0; JOINT_COUNT];
                    self.stats.stalled_cycles += 1;
                    record.stalled = true;
                }
                let check_peer = self.consecutive_misses >= MISSES_BEFORE_PEER_CHECK
                    && (self.consecutive_misses - MISSES_BEFORE_PEER_CHECK).is_multiple_of(MISSES_BETWEEN_PEER_CHECKS);
                if check_peer && self.s.endpoint.peer_state() != PeerState::Alive {
                    console_line!(
                        "plant {}: controller is gone ({} cycles unanswered); stopping",
                        self.pair,
                        self.consecutive_misses
                    );
                    self.s.endpoint.clean_up_dead_nodes();
                    self.keep_row(*record);
                    return Err(PlantEnding::ControllerGone);
                }
            }
        }
        self.keep_row(*record);
        Ok(())
    }

    /// Integrates [t_k, t_k + h] with the torque held, and records the telemetry.
    fn integrate(&mut self, k: u64) -> Result<(), LoopError> {
        let h = self.s.run.period_s;
        let step =
            self.s.plant.step(&self.torque, k as f64 * h, h).map_err(|source| LoopError::Step { cycle: k, source })?;
        // The logs hold every planned cycle, so a push cannot be refused.
        self.telemetry.push(step);
        Ok(())
    }
}

fn plant_stats(
    s: &Setup,
    stats: &RunStats,
    ending: PlantEnding,
    records: Vec<RecordFileReport>,
    strangers: Vec<Stranger>,
) -> PlantStats {
    PlantStats {
        ending,
        mode: if s.lockstep { Mode::Lockstep } else { Mode::Realtime },
        cycles: stats.cycles,
        cycles_planned: s.run.cycles(),
        period_s: s.run.period_s,
        deadline_us: s.run.deadline_us,
        deadline_misses: stats.deadline_misses,
        startup_cycles: stats.startup_cycles,
        plant_overruns: stats.plant_overruns,
        late_answers: stats.late_answers,
        rejected_commands: stats.rejected_commands,
        funnel_clamp_cycles: stats.funnel_clamp_cycles,
        safe_output_cycles: stats.safe_output_cycles,
        stalled_cycles: stats.stalled_cycles,
        wait: s.wait.summary(),
        realtime: s.rt_description.clone(),
        loop_wall_s: stats.loop_wall_s,
        loop_cpu_s: stats.loop_cpu_s,
        records,
        strangers,
    }
}
