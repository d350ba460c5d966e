//! `run.mcap`: one run folder's records as an [MCAP](https://mcap.dev) file, for Foxglove and
//! PlotJuggler.
//!
//! The launcher writes it after the pair's processes have exited, from the files of the run folder,
//! so it is always a finished file (summary section included) and holds exactly what the CSV files
//! hold, also when the run ended by Ctrl-C or by the death of a process.
//!
//! # Channels
//!
//! Every channel has a JSON-schema schema (`jsonschema`) and JSON messages (`json`): PlotJuggler
//! skips channels without a schema, and Foxglove derives its message paths from the schema.
//!
//! | topic | one message per | fields |
//! | --- | --- | --- |
//! | [`TOPIC_PLANT_STATE`] | `telemetry.csv` row | `t`, `base_position.{x,y,z}`, `base_orientation.{w,x,y,z}`, `base_linear_velocity.{x,y,z}`, `base_angular_velocity.{x,y,z}`, `q[0..6]`, `qd[0..6]` |
//! | [`TOPIC_PLANT_APPLIED`] | `telemetry.csv` row | `t`, `joint_torque[0..6]`, `base_torque[0..3]` (x, y, z) |
//! | [`TOPIC_CONTROLLER_STEP`] | `controller.csv` row | `cycle`, `t`, `status`, `q_err`, `x`, `omega`, `alpha_q`, `alpha_x`, `tau` (arrays of 6) |
//! | [`TOPIC_TIMING`] | `timing.csv` row | `cycle`, `round_trip_ns`, `compute_ns`, `sensor_one_way_ns`, `torque_one_way_ns`, `wake_lateness_ns`, `missed`, `rejected`, `stalled`, `status` |
//!
//! Array index `i` is joint `i + 1` of the CSV columns. Numbers are the CSV's numbers: floats are
//! printed in their shortest round-trip form, so a reader gets the very `f64` the CSV holds. A
//! non-finite float (`alpha_q` of the traditional PPC is `+inf`) cannot be JSON and is `null`.
//! The latencies are those of [`crate::summary::latency_samples`]: `null` for the four answer
//! latencies of a missed or rejected cycle, and for `wake_lateness_ns` in lockstep.
//!
//! # Times
//!
//! `log_time` = `publish_time` of every message of cycle k is, in lockstep, the cycle's simulated
//! time t_k = k·h in ns; in real time the cycle's `CLOCK_MONOTONIC` wake-up (`wake_ns` of
//! `timing.csv`; the controller's row of cycle k gets the plant's wake-up of cycle k). The `run`
//! metadata record says which (`time_base`). Messages are written in log-time order, cycle by
//! cycle, so also in order per channel.
//!
//! # Metadata and attachments
//!
//! Metadata records `run` (mode, law, time base, pair, cycles, period, versions), `scenario` (the
//! scenario file's TOML text) and `realtime` (what each process got); attachments: every `*.hgrm`
//! histogram of the run folder.

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use pair_runtime::process::stats::{ControllerStats, PlantStats, read_json};
use serde::Serialize;
use serde_json::json;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// File name of the MCAP file in a run folder.
pub const FILE_NAME: &str = "run.mcap";
/// The plant's state at the start of each cycle (from `telemetry.csv`).
pub const TOPIC_PLANT_STATE: &str = "/plant/state";
/// The generalized forces the plant applied over each cycle (from `telemetry.csv`).
pub const TOPIC_PLANT_APPLIED: &str = "/plant/applied";
/// What the controller saw and computed each step (from `controller.csv`).
pub const TOPIC_CONTROLLER_STEP: &str = "/controller/step";
/// Each cycle's latencies and flags (from `timing.csv`).
pub const TOPIC_TIMING: &str = "/timing";
/// The topics in the order they are written within a cycle.
pub const TOPICS: [&str; 4] = [TOPIC_PLANT_STATE, TOPIC_PLANT_APPLIED, TOPIC_TIMING, TOPIC_CONTROLLER_STEP];

/// Joints of the arm (the wire contract's).
const JOINTS: usize = ipc_types::JOINT_COUNT;

/// What the launcher knows of a run beyond its folder (the stats files may be missing: a process
/// that was killed never finished its own).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunInfo {
    /// Pair name.
    pub pair: String,
    /// The scenario file the pair ran.
    pub scenario: PathBuf,
    /// Whether the plant ran in lockstep (else in real time).
    pub lockstep: bool,
    /// Control period h, whole ns.
    pub period_ns: u64,
    /// Cycles the run was to have.
    pub cycles_planned: u64,
}

/// What was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct McapSummary {
    /// The file.
    pub path: PathBuf,
    /// Messages written per topic (every topic of [`TOPICS`] is listed, 0 included).
    pub messages: BTreeMap<String, u64>,
    /// Names of the attached files.
    pub attachments: Vec<String>,
    /// What was missing or cut in the run folder (also in the `run` metadata record); empty for a
    /// complete run.
    pub notes: Vec<String>,
    /// Size of the file, bytes.
    pub bytes: u64,
}

/// Writes `run.mcap` into the run folder `dir` (see [`export`]).
pub fn write_run_mcap(dir: &Path, info: &RunInfo) -> Result<McapSummary, String> {
    export(dir, info, &dir.join(FILE_NAME))
}

/// Writes the records of the run folder `dir` as MCAP to `out`.
///
/// Missing or cut records are not an error: a channel whose file is missing has no messages, a
/// file is read up to its first incomplete or unreadable row, and each such case is named in
/// [`McapSummary::notes`]. The error is for a file that cannot be written. The file is written
/// under a temporary name and renamed when finished, so `out` never holds a half-written file.
pub fn export(dir: &Path, info: &RunInfo, out: &Path) -> Result<McapSummary, String> {
    let partial = out.with_extension("mcap.partial");
    let result = export_to(dir, info, &partial).and_then(|summary| {
        std::fs::rename(&partial, out)
            .map_err(|e| format!("cannot rename {} to {}: {e}", partial.display(), out.display()))?;
        Ok(McapSummary { path: out.to_owned(), ..summary })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result
}

/// The channels, as indexes into [`TOPICS`].
#[derive(Debug, Clone, Copy)]
enum Topic {
    State = 0,
    Applied = 1,
    Timing = 2,
    Step = 3,
}

/// The open MCAP writer and its channels.
struct Out {
    writer: Writer<BufWriter<File>>,
    channel_ids: [u16; 4],
    sequence: [u32; 4],
    counts: [u64; 4],
    /// One message's JSON, reused.
    buf: Vec<u8>,
}

fn mcap_error(path: &Path) -> impl Fn(mcap::McapError) -> String + '_ {
    move |e| format!("cannot write {}: {e}", path.display())
}

impl Out {
    fn create(path: &Path) -> Result<Self, String> {
        let file = File::create(path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        // Chunked (the default), zstd-compressed: a lockstep S1 run's 160 000 JSON messages take
        // 83.7 MB uncompressed and 28.7 MB with zstd (measured), and every MCAP reader (Foxglove,
        // PlotJuggler, the `mcap` CLI and Python package) reads zstd chunks.
        let options = WriteOptions::new().compression(Some(mcap::Compression::Zstd)).library(format!(
            "bench {} ({})",
            env!("CARGO_PKG_VERSION"),
            mcap::LIBRARY_IDENTIFIER
        ));
        let mut writer = Writer::with_options(BufWriter::new(file), options).map_err(mcap_error(path))?;
        let mut channel_ids = [0; 4];
        for (i, (topic, name, schema, source)) in schemas().into_iter().enumerate() {
            let schema_id =
                writer.add_schema(name, "jsonschema", schema.to_string().as_bytes()).map_err(mcap_error(path))?;
            let metadata = BTreeMap::from([("source".to_owned(), source.to_owned())]);
            channel_ids[i] = writer.add_channel(schema_id, topic, "json", &metadata).map_err(mcap_error(path))?;
        }
        Ok(Self { writer, channel_ids, sequence: [0; 4], counts: [0; 4], buf: Vec::with_capacity(1024) })
    }

    fn put<M: Serialize>(&mut self, topic: Topic, log_time: u64, message: &M) -> Result<(), String> {
        let i = topic as usize;
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message).map_err(|e| format!("cannot encode a message: {e}"))?;
        let header = MessageHeader {
            channel_id: self.channel_ids[i],
            sequence: self.sequence[i],
            log_time,
            publish_time: log_time,
        };
        self.writer.write_to_known_channel(&header, &self.buf).map_err(|e| format!("cannot write a message: {e}"))?;
        self.sequence[i] = self.sequence[i].wrapping_add(1);
        self.counts[i] += 1;
        Ok(())
    }
}

fn export_to(dir: &Path, info: &RunInfo, path: &Path) -> Result<McapSummary, String> {
    let mut notes = Vec::new();
    let mut out = Out::create(path)?;

    let telemetry_columns: Vec<&str> = plant::telemetry::CSV_HEADER.split(',').collect();
    let controller_header = controller::diagnostics_log::csv_header(JOINTS);
    let controller_columns: Vec<&str> = controller_header.split(',').collect();
    let mut telemetry = Rows::<f64>::open(dir, "telemetry.csv", &telemetry_columns, &[], &mut notes);
    let mut timing = Rows::<u64>::open(dir, "timing.csv", &TIMING_COLUMNS, &TIMING_OPTIONAL, &mut notes);
    let mut steps = Rows::<f64>::open(dir, "controller.csv", &controller_columns, &[], &mut notes);

    let mut clock = Clock::new(info, timing.row().is_some(), &mut notes);
    // Merge the three files cycle by cycle: each is in cycle order, and the telemetry row index
    // is its cycle (one row per cycle from 0, written after the cycle's timing row).
    loop {
        let telemetry_cycle = telemetry.row().map(|_| telemetry.count - 1);
        let timing_cycle = timing.row().map(|r| r[T_CYCLE]);
        let step_cycle = match steps.row().map(|r| r[0]) {
            Some(c) if c >= 0.0 && c.fract() == 0.0 && c < 2f64.powi(53) => Some(c as u64),
            Some(c) => {
                notes.push(format!(
                    "controller.csv line {}: cycle {c} is not a cycle number; the rows from there on are left out",
                    steps.line_no
                ));
                steps.stop();
                None
            }
            None => None,
        };
        let Some(k) = [telemetry_cycle, timing_cycle, step_cycle].into_iter().flatten().min() else { break };
        let log_time = clock.log_time(k, timing.row().map(|r| (r[T_CYCLE], r[T_WAKE])));
        if telemetry_cycle == Some(k) {
            let r = telemetry.row().expect("a current row");
            out.put(Topic::State, log_time, &PlantState::from_row(r))?;
            out.put(Topic::Applied, log_time, &PlantApplied::from_row(r))?;
            telemetry.advance(&mut notes);
        }
        if timing_cycle == Some(k) {
            out.put(Topic::Timing, log_time, &CycleTiming::from_row(timing.row().expect("a current row")))?;
            timing.advance(&mut notes);
        }
        if step_cycle == Some(k) {
            out.put(Topic::Step, log_time, &ControllerStep::from_row(steps.row().expect("a current row")))?;
            steps.advance(&mut notes);
        }
    }
    clock.note(&mut notes);

    // Metadata, after the messages so that the counts are known.
    let plant_stats = read_json::<PlantStats>(&dir.join("plant_stats.json"));
    let controller_stats = read_json::<ControllerStats>(&dir.join("controller_stats.json"));
    let scenario_text = std::fs::read_to_string(&info.scenario).unwrap_or_else(|e| {
        notes.push(format!("scenario {}: cannot read ({e})", info.scenario.display()));
        String::new()
    });
    // `Topic` discriminants are indexes into TOPICS.
    let messages: BTreeMap<String, u64> = TOPICS.iter().map(|t| (*t).to_owned()).zip(out.counts).collect();
    let unknown = |e: &String| format!("unknown ({e})");
    let law = match &controller_stats {
        Ok(c) => c.law.clone(),
        Err(e) => match scenario_law(&scenario_text) {
            Some(law) => format!("{law} (from the scenario; controller_stats.json: {e})"),
            None => unknown(e),
        },
    };
    let mut run = BTreeMap::from([
        ("pair".to_owned(), info.pair.clone()),
        ("mode".to_owned(), if info.lockstep { "lockstep" } else { "realtime" }.to_owned()),
        ("law".to_owned(), law),
        ("time_base".to_owned(), clock.base.name().to_owned()),
        ("time_base_description".to_owned(), clock.base.description().to_owned()),
        ("period_ns".to_owned(), info.period_ns.to_string()),
        ("period_s".to_owned(), (info.period_ns as f64 / 1e9).to_string()),
        ("cycles_planned".to_owned(), info.cycles_planned.to_string()),
        ("cycles".to_owned(), plant_stats.as_ref().map_or_else(unknown, |p| p.cycles.to_string())),
        ("plant_ending".to_owned(), plant_stats.as_ref().map_or_else(unknown, |p| p.ending.to_string())),
        ("controller_ending".to_owned(), controller_stats.as_ref().map_or_else(unknown, |c| c.ending.to_string())),
        ("bench_version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ("mcap_library".to_owned(), mcap::LIBRARY_IDENTIFIER.to_owned()),
        ("mcap_crate_version".to_owned(), mcap_crate_version().to_owned()),
        ("contract_version".to_owned(), ipc_types::CONTRACT_VERSION.to_string()),
        ("log_time_extrapolated_cycles".to_owned(), clock.extrapolated.to_string()),
        ("notes".to_owned(), notes.join("; ")),
    ]);
    run.extend(messages.iter().map(|(topic, n)| (format!("messages {topic}"), n.to_string())));
    let scenario =
        BTreeMap::from([("path".to_owned(), info.scenario.display().to_string()), ("toml".to_owned(), scenario_text)]);
    let realtime = BTreeMap::from([
        ("plant".to_owned(), plant_stats.as_ref().map_or_else(unknown, |p| p.realtime.clone())),
        ("plant_wait".to_owned(), plant_stats.as_ref().map_or_else(unknown, |p| p.wait.clone())),
        ("controller".to_owned(), controller_stats.as_ref().map_or_else(unknown, |c| c.realtime.clone())),
        ("controller_wait".to_owned(), controller_stats.as_ref().map_or_else(unknown, |c| c.wait.clone())),
    ]);
    for (name, metadata) in [("run", run), ("scenario", scenario), ("realtime", realtime)] {
        out.writer.write_metadata(&Metadata { name: name.to_owned(), metadata }).map_err(mcap_error(path))?;
    }

    // The histograms, as the text files they are.
    let mut attachments = Vec::new();
    let end_time = clock.last.unwrap_or(0);
    for hgrm in hgrm_files(dir) {
        let name = hgrm.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let data = match std::fs::read(&hgrm) {
            Ok(data) => data,
            Err(e) => {
                notes.push(format!("{name}: cannot read ({e}); not attached"));
                continue;
            }
        };
        let create_time = std::fs::metadata(&hgrm)
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
        let attachment = Attachment {
            log_time: end_time,
            create_time,
            name: name.clone(),
            media_type: "text/plain".to_owned(),
            data: Cow::Owned(data),
        };
        out.writer.attach(&attachment).map_err(mcap_error(path))?;
        attachments.push(name);
    }

    out.writer.finish().map_err(mcap_error(path))?;
    let file =
        out.writer.into_inner().into_inner().map_err(|e| format!("cannot write {}: {}", path.display(), e.error()))?;
    let bytes = file.metadata().map(|m| m.len()).unwrap_or(0);
    Ok(McapSummary { path: path.to_owned(), messages, attachments, notes, bytes })
}

/// `0.26.0` of `mcap-rust/0.26.0`.
fn mcap_crate_version() -> &'static str {
    mcap::LIBRARY_IDENTIFIER.rsplit('/').next().unwrap_or(mcap::LIBRARY_IDENTIFIER)
}

/// `controller.law` of the scenario's TOML text.
fn scenario_law(text: &str) -> Option<String> {
    let value: toml::Table = text.parse().ok()?;
    value.get("controller")?.get("law")?.as_str().map(str::to_owned)
}

/// The run folder's `*.hgrm` files, by name.
fn hgrm_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "hgrm") && p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

// ---------------------------------------------------------------------------------------------
// Time base.

/// Which clock the log times are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TimeBase {
    /// t_k = k·h, ns.
    Simulated,
    /// The plant's `CLOCK_MONOTONIC` wake-up of the cycle, ns.
    Monotonic,
}

impl TimeBase {
    fn name(self) -> &'static str {
        match self {
            Self::Simulated => "simulated",
            Self::Monotonic => "clock_monotonic",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Self::Simulated => {
                "log_time = publish_time = the cycle's simulated time t_k = k*h in ns (cycle k of timing.csv and controller.csv, row k of telemetry.csv)"
            }
            Self::Monotonic => {
                "log_time = publish_time = the plant's CLOCK_MONOTONIC wake-up of the cycle in ns (wake_ns of timing.csv; the controller's row of cycle k gets the plant's wake-up of cycle k)"
            }
        }
    }
}

/// Log times of the cycles.
struct Clock {
    base: TimeBase,
    period_ns: u64,
    /// The latest cycle with a wake-up, and that wake-up.
    anchor: Option<(u64, u64)>,
    /// The last log time given.
    last: Option<u64>,
    /// Cycles whose wake-up was not in `timing.csv` (estimated from the nearest one, k·h apart).
    extrapolated: u64,
    /// Cycles that came out of order and were given the previous log time.
    held: u64,
}

impl Clock {
    fn new(info: &RunInfo, have_timing: bool, notes: &mut Vec<String>) -> Self {
        let base = if info.lockstep {
            TimeBase::Simulated
        } else if have_timing {
            TimeBase::Monotonic
        } else {
            notes.push("real time without timing.csv rows: log times are simulated times k*h".to_owned());
            TimeBase::Simulated
        };
        Self { base, period_ns: info.period_ns, anchor: None, last: None, extrapolated: 0, held: 0 }
    }

    /// Log time of cycle `k`; `timing` is the current `timing.csv` row's (cycle, wake_ns).
    fn log_time(&mut self, k: u64, timing: Option<(u64, u64)>) -> u64 {
        let h = self.period_ns;
        let t = match self.base {
            TimeBase::Simulated => k.saturating_mul(h),
            TimeBase::Monotonic => match timing {
                Some((cycle, wake)) if cycle == k => {
                    self.anchor = Some((k, wake));
                    wake
                }
                peeked => {
                    self.extrapolated += 1;
                    match self.anchor.or(peeked) {
                        Some((c, wake)) if k >= c => wake.saturating_add((k - c).saturating_mul(h)),
                        Some((c, wake)) => wake.saturating_sub((c - k).saturating_mul(h)),
                        None => k.saturating_mul(h),
                    }
                }
            },
        };
        // Log times never go back: a reader may rely on the order.
        let t = match self.last {
            Some(last) if t < last => {
                self.held += 1;
                last
            }
            _ => t,
        };
        self.last = Some(t);
        t
    }

    fn note(&self, notes: &mut Vec<String>) {
        if self.extrapolated > 0 {
            notes.push(format!(
                "{} cycle(s) without a timing.csv row: their log times are the nearest wake-up ± whole periods",
                self.extrapolated
            ));
        }
        if self.held > 0 {
            notes.push(format!("{} cycle(s) out of order: given the previous log time", self.held));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Reading the CSV files row by row.

/// `timing.csv` columns read, and their indexes in a row.
const TIMING_COLUMNS: [&str; 11] = [
    "cycle",
    "scheduled_ns",
    "wake_ns",
    "publish_ns",
    "controller_receive_ns",
    "controller_send_ns",
    "torque_receive_ns",
    "status",
    "missed",
    "rejected",
    "stalled",
];
/// Columns an older `timing.csv` may lack (read as 0, as [`crate::summary::latency_samples`] does).
const TIMING_OPTIONAL: [&str; 2] = ["rejected", "stalled"];
const T_CYCLE: usize = 0;
const T_SCHEDULED: usize = 1;
const T_WAKE: usize = 2;
const T_PUBLISH: usize = 3;
const T_C_RECEIVE: usize = 4;
const T_C_SEND: usize = 5;
const T_T_RECEIVE: usize = 6;
const T_STATUS: usize = 7;
const T_MISSED: usize = 8;
const T_REJECTED: usize = 9;
const T_STALLED: usize = 10;

/// One CSV file, read a row at a time: only the current row is in memory.
struct Rows<T> {
    file: &'static str,
    /// `None` once the file ended, or could not be read further.
    reader: Option<BufReader<File>>,
    line: String,
    /// Line number of the current row (the header is line 1).
    line_no: u64,
    /// Cells per row (the header's).
    width: usize,
    /// Index in the row of each wanted column; `None` for a missing optional one (read as 0).
    picks: Vec<Option<usize>>,
    /// The wanted columns of the current row.
    values: Vec<T>,
    current: bool,
    /// Rows read so far, the current one included.
    count: u64,
}

impl<T: FromStr + Copy + Default> Rows<T> {
    /// Opens `dir/file` and reads its first row. A missing file or column is noted, and the file
    /// then has no rows.
    fn open(dir: &Path, file: &'static str, wanted: &[&str], optional: &[&str], notes: &mut Vec<String>) -> Self {
        let mut rows = Self {
            file,
            reader: None,
            line: String::new(),
            line_no: 1,
            width: 0,
            picks: Vec::new(),
            values: vec![T::default(); wanted.len()],
            current: false,
            count: 0,
        };
        let mut reader = match File::open(dir.join(file)) {
            Ok(f) => BufReader::new(f),
            Err(e) => {
                notes.push(format!("{file}: cannot open ({e}); its channel has no messages"));
                return rows;
            }
        };
        let mut header = String::new();
        match reader.read_line(&mut header) {
            Ok(_) if header.ends_with('\n') => {}
            Ok(_) => {
                notes.push(format!("{file}: no header line; its channel has no messages"));
                return rows;
            }
            Err(e) => {
                notes.push(format!("{file}: cannot read ({e}); its channel has no messages"));
                return rows;
            }
        }
        let names: Vec<&str> = header.trim_end_matches(['\n', '\r']).split(',').collect();
        for name in wanted {
            let at = names.iter().position(|n| n == name);
            if at.is_none() && !optional.contains(name) {
                notes.push(format!("{file}: no column {name:?}; its channel has no messages"));
                return rows;
            }
            rows.picks.push(at);
        }
        rows.width = names.len();
        rows.reader = Some(reader);
        rows.advance(notes);
        rows
    }

    /// The current row's wanted values, in the order asked for.
    fn row(&self) -> Option<&[T]> {
        self.current.then_some(self.values.as_slice())
    }

    /// Stops reading: there are no more rows.
    fn stop(&mut self) {
        self.reader = None;
        self.current = false;
    }

    /// Reads the next row; `false` at the end of the file or at its first row that is cut or does
    /// not parse (noted: the file holds no more rows that can be trusted).
    fn advance(&mut self, notes: &mut Vec<String>) -> bool {
        self.current = false;
        let Some(reader) = &mut self.reader else { return false };
        self.line.clear();
        let file = self.file;
        match reader.read_line(&mut self.line) {
            Ok(0) => {
                self.stop();
                return false;
            }
            Ok(_) => self.line_no += 1,
            Err(e) => {
                notes.push(format!("{file}: cannot read after line {} ({e}); the rest is left out", self.line_no));
                self.stop();
                return false;
            }
        }
        let n = self.line_no;
        // A record file ends at a row boundary; a line without its end was cut while written.
        if !self.line.ends_with('\n') {
            notes.push(format!("{file} line {n}: cut (no line end); left out"));
            self.stop();
            return false;
        }
        let cells: Vec<&str> = self.line.trim_end_matches(['\n', '\r']).split(',').collect();
        if cells.len() != self.width {
            notes.push(format!(
                "{file} line {n}: {} cells, the header has {}; the rows from there on are left out",
                cells.len(),
                self.width
            ));
            self.stop();
            return false;
        }
        for (value, pick) in self.values.iter_mut().zip(&self.picks) {
            *value = match pick {
                None => T::default(),
                Some(i) => match cells[*i].parse() {
                    Ok(v) => v,
                    Err(_) => {
                        notes.push(format!(
                            "{file} line {n}: {:?} is not a number; the rows from there on are left out",
                            cells[*i]
                        ));
                        self.stop();
                        return false;
                    }
                },
            };
        }
        self.current = true;
        self.count += 1;
        true
    }
}

// ---------------------------------------------------------------------------------------------
// The messages. serde_json writes an f64 in its shortest round-trip form and a non-finite one as
// `null`.

/// A 3-vector.
#[derive(Debug, Serialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

impl Xyz {
    fn new(v: &[f64]) -> Self {
        Self { x: v[0], y: v[1], z: v[2] }
    }
}

/// A unit quaternion, scalar first as in the CSV.
#[derive(Debug, Serialize)]
struct Wxyz {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

/// [`TOPIC_PLANT_STATE`].
#[derive(Debug, Serialize)]
struct PlantState<'a> {
    t: f64,
    base_position: Xyz,
    base_orientation: Wxyz,
    base_linear_velocity: Xyz,
    base_angular_velocity: Xyz,
    q: &'a [f64],
    qd: &'a [f64],
}

// Offsets in a telemetry row (the order of `plant::telemetry::CSV_HEADER`).
const P_T: usize = 0;
const P_POSITION: usize = 1;
const P_ORIENTATION: usize = 4;
const P_LINEAR: usize = 8;
const P_ANGULAR: usize = 11;
const P_Q: usize = 14;
const P_QD: usize = P_Q + JOINTS;
const P_TAU: usize = P_QD + JOINTS;
const P_BASE_TAU: usize = P_TAU + JOINTS;

impl<'a> PlantState<'a> {
    fn from_row(r: &'a [f64]) -> Self {
        let o = &r[P_ORIENTATION..];
        Self {
            t: r[P_T],
            base_position: Xyz::new(&r[P_POSITION..]),
            base_orientation: Wxyz { w: o[0], x: o[1], y: o[2], z: o[3] },
            base_linear_velocity: Xyz::new(&r[P_LINEAR..]),
            base_angular_velocity: Xyz::new(&r[P_ANGULAR..]),
            q: &r[P_Q..P_Q + JOINTS],
            qd: &r[P_QD..P_QD + JOINTS],
        }
    }
}

/// [`TOPIC_PLANT_APPLIED`].
#[derive(Debug, Serialize)]
struct PlantApplied<'a> {
    t: f64,
    joint_torque: &'a [f64],
    base_torque: &'a [f64],
}

impl<'a> PlantApplied<'a> {
    fn from_row(r: &'a [f64]) -> Self {
        Self { t: r[P_T], joint_torque: &r[P_TAU..P_TAU + JOINTS], base_torque: &r[P_BASE_TAU..P_BASE_TAU + 3] }
    }
}

/// [`TOPIC_CONTROLLER_STEP`].
#[derive(Debug, Serialize)]
struct ControllerStep<'a> {
    cycle: u64,
    t: f64,
    status: u64,
    q_err: &'a [f64],
    x: &'a [f64],
    omega: &'a [f64],
    alpha_q: &'a [f64],
    alpha_x: &'a [f64],
    tau: &'a [f64],
}

impl<'a> ControllerStep<'a> {
    /// From a row of `cycle,t_s,status` and six groups of [`JOINTS`] (the CSV's order).
    fn from_row(r: &'a [f64]) -> Self {
        let group = |g: usize| &r[3 + g * JOINTS..3 + (g + 1) * JOINTS];
        Self {
            cycle: r[0] as u64,
            t: r[1],
            // A u32 of bits: exact in an f64.
            status: if r[2] >= 0.0 { r[2] as u64 } else { 0 },
            q_err: group(0),
            x: group(1),
            omega: group(2),
            alpha_q: group(3),
            alpha_x: group(4),
            tau: group(5),
        }
    }
}

/// [`TOPIC_TIMING`].
#[derive(Debug, Serialize)]
struct CycleTiming {
    cycle: u64,
    round_trip_ns: Option<u64>,
    compute_ns: Option<u64>,
    sensor_one_way_ns: Option<u64>,
    torque_one_way_ns: Option<u64>,
    wake_lateness_ns: Option<u64>,
    missed: bool,
    rejected: bool,
    stalled: bool,
    status: u64,
}

impl CycleTiming {
    /// The latencies as [`crate::summary::latency_samples`] takes them (it subtracts in `f64`,
    /// which is exact below 2^53 ns, 104 days of uptime; this subtracts the integers).
    fn from_row(r: &[u64]) -> Self {
        let diff = |a: usize, b: usize| r[a].saturating_sub(r[b]);
        // A rejected command's stamps are not trusted (it may be of another layout).
        let answered = r[T_MISSED] == 0 && r[T_REJECTED] == 0;
        let answer = |v: u64| answered.then_some(v);
        Self {
            cycle: r[T_CYCLE],
            round_trip_ns: answer(diff(T_T_RECEIVE, T_PUBLISH)),
            compute_ns: answer(diff(T_C_SEND, T_C_RECEIVE)),
            sensor_one_way_ns: answer(diff(T_C_RECEIVE, T_PUBLISH)),
            torque_one_way_ns: answer(diff(T_T_RECEIVE, T_C_SEND)),
            wake_lateness_ns: (r[T_SCHEDULED] > 0).then(|| diff(T_WAKE, T_SCHEDULED)),
            missed: r[T_MISSED] != 0,
            rejected: r[T_REJECTED] != 0,
            stalled: r[T_STALLED] != 0,
            status: r[T_STATUS],
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Schemas. Foxglove's JSON-schema reader takes `"type"` as one string per property (a list such as
// `["number", "null"]` is refused), so a float that may be `null` is typed "number" and says so.

const NULL_NOTE: &str = "null where the CSV holds a non-finite value (inf or NaN), which JSON cannot hold.";

fn number(description: &str) -> serde_json::Value {
    json!({ "type": "number", "description": format!("{description}; {NULL_NOTE}") })
}

fn integer(description: &str) -> serde_json::Value {
    json!({ "type": "integer", "description": description })
}

fn vector(names: [&str; 3], description: &str) -> serde_json::Value {
    let mut properties = serde_json::Map::new();
    for name in names {
        properties.insert(name.to_owned(), json!({ "type": "number" }));
    }
    json!({ "type": "object", "description": format!("{description}; {NULL_NOTE}"), "properties": properties })
}

fn joints(description: &str) -> serde_json::Value {
    json!({
        "type": "array",
        "description": format!("{description}; index i is joint i+1; {NULL_NOTE}"),
        "items": { "type": "number" },
        "minItems": JOINTS,
        "maxItems": JOINTS,
    })
}

fn object(title: &str, description: &str, properties: serde_json::Value) -> serde_json::Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
    })
}

/// (topic, schema name, schema, source file) of each channel, in [`TOPICS`] order.
fn schemas() -> [(&'static str, &'static str, serde_json::Value, &'static str); 4] {
    let state = object(
        "space_arm.PlantState",
        "The plant's state at the start of cycle k (one telemetry.csv row); t = k*h.",
        json!({
            "t": number("step start time, s (t_s)"),
            "base_position": vector(["x", "y", "z"], "base frame origin in world coordinates, m"),
            "base_orientation": {
                "type": "object",
                "description": format!("base-to-world unit quaternion; {NULL_NOTE}"),
                "properties": {
                    "w": { "type": "number" }, "x": { "type": "number" },
                    "y": { "type": "number" }, "z": { "type": "number" }
                }
            },
            "base_linear_velocity": vector(["x", "y", "z"], "base origin's linear velocity in base coordinates, m/s"),
            "base_angular_velocity": vector(["x", "y", "z"], "base angular velocity in base coordinates, rad/s"),
            "q": joints("joint angles, rad"),
            "qd": joints("joint rates, rad/s"),
        }),
    );
    let applied = object(
        "space_arm.PlantApplied",
        "The mean generalized force the plant applied over [t, t+h] (one telemetry.csv row).",
        json!({
            "t": number("step start time, s (t_s)"),
            "joint_torque": joints("total joint torque: controller torque + disturbance, N m"),
            "base_torque": {
                "type": "array",
                "description": format!("total torque on the base, [x, y, z] in base coordinates: attitude PD + disturbance, N m; {NULL_NOTE}"),
                "items": { "type": "number" },
                "minItems": 3,
                "maxItems": 3
            },
        }),
    );
    let step = object(
        "space_arm.ControllerStep",
        "What the controller saw and computed for one sample (one controller.csv row).",
        json!({
            "cycle": integer("cycle index k of the answered sample"),
            "t": number("sample time, s (t_s)"),
            "status": integer("status bits of the command (ipc_types::status)"),
            "q_err": joints("tracking error q~ = q - q_ref, rad (q_err_i)"),
            "x": joints("transformed velocity error x, rad/s (x_i)"),
            "omega": joints("tracking-differentiator velocity estimate, rad/s (omega_i)"),
            "alpha_q": joints("q funnel half-width alpha_q, rad (alpha_q_i); null (inf in the CSV) for a law without a q funnel"),
            "alpha_x": joints("x funnel half-width alpha_x, rad/s (alpha_x_i)"),
            "tau": joints("commanded joint torque, N m (tau_i)"),
        }),
    );
    let latency = |what: &str| json!({ "type": "integer", "description": format!("{what}, ns; null on a missed or rejected cycle") });
    let flag = |what: &str| json!({ "type": "boolean", "description": what });
    let timing = object(
        "space_arm.CycleTiming",
        "One cycle's latencies and flags (one timing.csv row), as the launcher's histograms take them.",
        json!({
            "cycle": integer("cycle index k"),
            "round_trip_ns": latency("plant took the command - sensor sample published"),
            "compute_ns": latency("controller sent the command - controller took the sample"),
            "sensor_one_way_ns": latency("controller took the sample - sensor sample published"),
            "torque_one_way_ns": latency("plant took the command - controller sent it"),
            "wake_lateness_ns": { "type": "integer", "description": "actual - scheduled wake-up, ns; null in lockstep (no schedule)" },
            "missed": flag("no command by the deadline: the previous torque was held"),
            "rejected": flag("a command came in time but could not be applied: the previous torque was held"),
            "stalled": flag("zero torque applied: the controller was alive but silent past the stall timeout"),
            "status": integer("status bits of the applied command, DEADLINE_MISSED when none came"),
        }),
    );
    [
        (TOPIC_PLANT_STATE, "space_arm.PlantState", state, "telemetry.csv"),
        (TOPIC_PLANT_APPLIED, "space_arm.PlantApplied", applied, "telemetry.csv"),
        (TOPIC_TIMING, "space_arm.CycleTiming", timing, "timing.csv"),
        (TOPIC_CONTROLLER_STEP, "space_arm.ControllerStep", step, "controller.csv"),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_numbers_round_trip_and_non_finite_ones_are_null() {
        let values = [0.1, -0.0, 1e-300, 5e-324, 123456.789, f64::MAX, 2f64.sqrt(), f64::INFINITY, f64::NAN];
        let text = serde_json::to_string(&values.as_slice()).unwrap();
        let back: Vec<Option<f64>> = serde_json::from_str(&text).unwrap();
        for (v, b) in values.iter().zip(back) {
            match b {
                Some(b) => assert_eq!(b.to_bits(), v.to_bits(), "{text}"),
                None => assert!(!v.is_finite(), "{text}"),
            }
        }
    }

    #[test]
    fn every_schema_property_has_one_type_string_as_foxglove_requires() {
        fn check(schema: &serde_json::Value, at: &str) {
            assert!(schema["type"].is_string(), "{at}: {schema}");
            if let Some(properties) = schema.get("properties").and_then(|p| p.as_object()) {
                for (name, p) in properties {
                    check(p, &format!("{at}.{name}"));
                }
            }
            if let Some(items) = schema.get("items") {
                check(items, &format!("{at}[]"));
            }
        }
        for (topic, _, schema, _) in schemas() {
            assert_eq!(schema["type"], "object");
            check(&schema, topic);
        }
    }

    #[test]
    fn latencies_are_those_of_the_summary_and_null_when_not_answered() {
        // cycle, scheduled, wake, publish, c_recv, c_send, t_recv, status, missed, rejected, stalled
        let answered = CycleTiming::from_row(&[3, 100, 110, 120, 150, 190, 230, 0, 0, 0, 0]);
        assert_eq!(answered.wake_lateness_ns, Some(10));
        assert_eq!(answered.sensor_one_way_ns, Some(30));
        assert_eq!(answered.compute_ns, Some(40));
        assert_eq!(answered.torque_one_way_ns, Some(40));
        assert_eq!(answered.round_trip_ns, Some(110));
        let missed = CycleTiming::from_row(&[4, 0, 110, 120, 0, 0, 0, 1, 1, 0, 0]);
        assert_eq!(missed.wake_lateness_ns, None, "lockstep has no schedule");
        assert_eq!((missed.round_trip_ns, missed.compute_ns, missed.missed), (None, None, true));
    }

    fn info(dir: &Path) -> RunInfo {
        RunInfo {
            pair: "p".into(),
            scenario: dir.join("missing.toml"),
            lockstep: false,
            period_ns: 1_000_000,
            cycles_planned: 3,
        }
    }

    #[test]
    fn a_run_folder_with_only_the_plants_records_gives_the_plant_channels_and_notes_the_rest() {
        let dir = std::env::temp_dir().join(format!("mcap-partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let zeros = vec!["0"; 34].join(",");
        std::fs::write(
            dir.join("telemetry.csv"),
            format!("{}\n0,{zeros}\n0.001,{zeros}\n0.002,{zeros}\n", plant::telemetry::CSV_HEADER),
        )
        .unwrap();
        // Two timing rows: the third cycle's log time is extrapolated one period on.
        std::fs::write(
            dir.join("timing.csv"),
            format!(
                "{}\n0,500,510,520,0,0,0,2097152,1,0,0\n1,1500,1505,1520,0,0,0,2097152,1,0,0\n",
                TIMING_COLUMNS.join(",")
            ),
        )
        .unwrap();
        let summary = write_run_mcap(&dir, &info(&dir)).expect("written");
        assert_eq!(summary.messages[TOPIC_PLANT_STATE], 3);
        assert_eq!(summary.messages[TOPIC_TIMING], 2);
        assert_eq!(summary.messages[TOPIC_CONTROLLER_STEP], 0);
        let notes = summary.notes.join("\n");
        assert!(notes.contains("controller.csv: cannot open"), "{notes}");
        assert!(notes.contains("1 cycle(s) without a timing.csv row"), "{notes}");
        assert!(notes.contains("missing.toml: cannot read"), "{notes}");
        let bytes = std::fs::read(dir.join(FILE_NAME)).unwrap();
        assert!(bytes.starts_with(b"\x89MCAP0\r\n") && bytes.ends_with(b"\x89MCAP0\r\n"), "not a finished MCAP file");
        assert!(!dir.join("run.mcap.partial").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_empty_folder_gives_an_empty_finished_file_and_an_unwritable_one_an_error() {
        let dir = std::env::temp_dir().join(format!("mcap-empty-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let summary = write_run_mcap(&dir, &info(&dir)).expect("written");
        assert!(summary.messages.values().all(|n| *n == 0), "{summary:?}");
        assert!(summary.notes.iter().any(|n| n.contains("telemetry.csv: cannot open")), "{:?}", summary.notes);
        let err = write_run_mcap(&dir.join("no-such-folder"), &info(&dir)).unwrap_err();
        assert!(err.contains("cannot create"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_cut_last_row_and_a_bad_row_end_a_file_with_a_note() {
        let dir = std::env::temp_dir().join(format!("mcap-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.csv"), "n,m\n1,2\n3,4\n5,").unwrap();
        std::fs::write(dir.join("b.csv"), "n,m\n1,2\n3,x\n5,6\n").unwrap();
        let mut notes = Vec::new();
        for (file, rows) in [("a.csv", 2), ("b.csv", 1)] {
            let mut r = Rows::<f64>::open(&dir, file, &["m"], &[], &mut notes);
            let mut n = 0;
            while r.row().is_some() {
                n += 1;
                r.advance(&mut notes);
            }
            assert_eq!(n, rows, "{file}");
        }
        assert!(notes[0].contains("a.csv line 4: cut"), "{notes:?}");
        assert!(notes[1].contains("b.csv line 3: \"x\" is not a number"), "{notes:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
