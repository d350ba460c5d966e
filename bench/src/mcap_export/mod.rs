//! `run.mcap`: one run's records as an [MCAP](https://mcap.dev) file written with the Foxglove SDK,
//! for Foxglove (3D view of the arm and plots) and PlotJuggler, and the same channels live.
//!
//! The launcher records it **while the run goes on** ([`Recording`]): a normal-priority thread
//! reads the rows the processes' record writer threads append to the run folder's CSV files
//! (every 100 ms, `follow.rs`), or to their binary twins where the processes write them
//! ([`pair_runtime::records::binary_twin`], which the launcher asks for), and logs each as it
//! comes, so the file is finished moments after the loop is. One file holds both processes'
//! records, so it is written by the one process that sees both (the launcher), from what their
//! writer threads stream. `launch --export-mcap` writes
//! the same file afterwards from a finished run folder ([`write_run_mcap`]). Either way it holds
//! exactly what the CSV files hold, also when the run ended by Ctrl-C or by the death of a process.
//!
//! # Channels
//!
//! Every message is protobuf, encoded by the SDK (`#[derive(Encode)]`, whose schema is a
//! `FileDescriptorSet`; `/tf` is Foxglove's well-known `foxglove.FrameTransforms`). Foxglove and
//! PlotJuggler both open protobuf MCAP channels; an f64 is its 8 bytes, so a reader gets the very
//! value of the CSV, `+inf` included (`alpha_q` of the traditional PPC). A latency a cycle does not
//! have is an absent proto3 `optional` field, not a 0.
//!
//! | topic | one message per | fields |
//! | --- | --- | --- |
//! | [`TOPIC_PLANT_STATE`] | `telemetry.csv` row | `t`, `base_position.{x,y,z}`, `base_orientation.{w,x,y,z}`, `base_linear_velocity.{x,y,z}`, `base_angular_velocity.{x,y,z}`, `q[0..6]`, `qd[0..6]` |
//! | [`TOPIC_PLANT_APPLIED`] | `telemetry.csv` row | `t`, `joint_torque[0..6]`, `base_torque[0..3]` (x, y, z) |
//! | [`TOPIC_CONTROLLER_STEP`] | `controller.csv` row (`controller.f64`'s, [`RunInfo::controller_log_binary`]) | `cycle`, `t`, `status`, `q_err`, `x`, `omega`, `alpha_q`, `alpha_x`, `tau` (arrays of 6) |
//! | [`TOPIC_TIMING`] | `timing.csv` row | `cycle`, optional `round_trip_ns`, `compute_ns`, `sensor_one_way_ns`, `torque_one_way_ns`, `wake_lateness_ns`; `missed`, `rejected`, `stalled`, `status` |
//! | [`TOPIC_TF`] | `telemetry.csv` row | `transforms`: `world` → base, each joint's parent → child link, each fixed frame (`tool0`) |
//! | [`TOPIC_ROBOT_DESCRIPTION`] | run (the first cycle) | `data`: the URDF text |
//!
//! Array index `i` is joint `i + 1` of the CSV columns (6 = [`ipc_types::JOINT_COUNT`] joints).
//! The latencies are those of [`crate::summary::latency_samples`]: absent for the four answer
//! latencies of a missed or rejected cycle, and for `wake_lateness_ns` in lockstep. The `/tf`
//! transforms come from the plant's own kinematics ([`plant::kinematics`]) of the row's state.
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
//! scenario file's TOML text) and `realtime` (what each process got); attachments: the URDF and
//! every `*.hgrm` histogram of the run folder.
//!
//! # Where each part is written
//!
//! The writer and its channels are in `writer`, the live server in `live`; each channel's message
//! in a file of its own (`plant_state`, `plant_applied`, `controller_step`, `timing`, `frames`),
//! read from the CSV files row by row (`csv_rows`, `follow`) and stamped by the log-time clock
//! (`clock`); the metadata records in `metadata`, the attachments in `attachments`. The size of
//! the file and the time it takes are in `docs/performance.md` ("MCAP size and write time"); how
//! to read it in `docs/records-and-viewers.md`.

mod attachments;
mod clock;
mod controller_step;
mod csv_rows;
mod follow;
mod frames;
pub mod live;
mod metadata;
mod plant_applied;
mod plant_state;
mod timing;
mod writer;

use clock::Clock;
use controller_step::ControllerStep;
use csv_rows::Rows;
pub use follow::WriterExited;
pub use frames::WORLD_FRAME;
use frames::{RobotDescription, RunModel};
use live::Live;
use pair_runtime::records::binary_twin;
use plant_applied::PlantApplied;
use plant_state::PlantState;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use timing::{CycleTiming, T_CYCLE, T_WAKE, TIMING_COLUMNS, TIMING_OPTIONAL};
use writer::Out;

/// File name of the MCAP file in a run folder.
pub const FILE_NAME: &str = "run.mcap";
/// The plant's state at the start of each cycle (from `telemetry.csv`).
pub const TOPIC_PLANT_STATE: &str = "/plant/state";
/// The generalized forces the plant applied over each cycle (from `telemetry.csv`).
pub const TOPIC_PLANT_APPLIED: &str = "/plant/applied";
/// What the controller saw and computed each step (from `controller.csv` or `controller.f64`).
pub const TOPIC_CONTROLLER_STEP: &str = "/controller/step";
/// Each cycle's latencies and flags (from `timing.csv`).
pub const TOPIC_TIMING: &str = "/timing";
/// Where every URDF link is, each cycle (`foxglove.FrameTransforms`).
pub const TOPIC_TF: &str = "/tf";
/// The URDF of the arm, once (Foxglove's 3D panel loads the arm from it).
pub const TOPIC_ROBOT_DESCRIPTION: &str = "/robot_description";
/// The topics, in the order of `writer::Topic`.
pub const TOPICS: [&str; 6] =
    [TOPIC_PLANT_STATE, TOPIC_PLANT_APPLIED, TOPIC_TIMING, TOPIC_CONTROLLER_STEP, TOPIC_TF, TOPIC_ROBOT_DESCRIPTION];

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
    /// Whether the controller logged its steps in binary rows (`controller.f64`, `launch
    /// --f64-log`) rather than as `controller.csv`.
    pub controller_log_binary: bool,
}

impl RunInfo {
    /// The controller's log in the run folder: `controller.f64` or `controller.csv`.
    pub fn controller_log(&self) -> &'static str {
        if self.controller_log_binary {
            controller::diagnostics_log::F64_ROWS_NAME
        } else {
            controller::diagnostics_log::CSV_NAME
        }
    }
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

/// Why `run.mcap` could not be written. What the run folder lacks is never one of these: it is a
/// note of [`McapSummary::notes`].
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The file could not be created (its folder is missing or not writable).
    #[error("cannot create {}: {source} (the folder must exist and be writable)", path.display())]
    Create {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed: a record could not be written to the file.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the SDK's MCAP writer said.
        #[source]
        source: foxglove::FoxgloveError,
    },
    /// The file's last bytes could not be written out.
    #[error("cannot write {}: {source}", path.display())]
    Flush {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The recorder thread could not be started, or it panicked.
    #[error("the run.mcap recorder thread: {0}")]
    Thread(String),
    /// The finished file could not be given its name.
    #[error("cannot rename {} to {}: {source}", from.display(), to.display())]
    Rename {
        /// The finished file, under its temporary name.
        from: PathBuf,
        /// The name it was to get.
        to: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
}

/// Writes `run.mcap` into the run folder `dir` from its finished files (see [`export`]).
pub fn write_run_mcap(dir: &Path, info: &RunInfo) -> Result<McapSummary, ExportError> {
    export(dir, info, &dir.join(FILE_NAME))
}

/// Writes the records of the finished run folder `dir` as MCAP to `out`.
///
/// Missing or cut records are not an error: a channel whose file is missing has no messages, a
/// file is read up to its first incomplete or unreadable row, and each such case is named in
/// [`McapSummary::notes`]. The error is for a file that cannot be written. The file is written
/// under a temporary name and renamed when finished, so `out` never holds a half-written file.
pub fn export(dir: &Path, info: &RunInfo, out: &Path) -> Result<McapSummary, ExportError> {
    let partial = partial_path(out);
    let result = Out::create(&partial, None, info.controller_log()).and_then(|mut file| {
        let mut notes = Vec::new();
        let mut model = RunModel::load(&info.scenario, &mut notes);
        let read = write_messages(dir, info, &mut file, model.as_mut(), Source::Finished, &mut notes);
        let streamed =
            Streamed { out: file, clock: read.clock, notes, model, rows_left_out: read.rows_left_out, twin_rows: None };
        finish_file(streamed, dir, info, &partial, out)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result
}

/// Where a file is written before it is finished and given its name.
fn partial_path(out: &Path) -> PathBuf {
    out.with_extension("mcap.partial")
}

/// The processes whose files a recording follows.
#[derive(Clone, Default)]
struct Writers {
    /// Writes `telemetry.csv` and `timing.csv`.
    plant: WriterExited,
    /// Writes the controller's log.
    controller: WriterExited,
}

/// What the recorder thread hands back: the file with its messages written.
struct Streamed {
    out: Out,
    clock: Clock,
    notes: Vec<String>,
    model: Option<RunModel>,
    /// Whether a record file was left at a row that was cut or did not parse.
    rows_left_out: bool,
    /// The rows read from each binary twin, where the recorder followed the twins.
    twin_rows: Option<TwinRows>,
}

/// Rows the recorder read from the binary twins, to be checked against the rows the processes'
/// stats say their CSVs hold.
struct TwinRows {
    telemetry: u64,
    timing: u64,
    /// `None` where the controller's log is `controller.f64` itself (`--f64-log`).
    controller_log: Option<u64>,
}

impl TwinRows {
    /// Whether every twin held every row of its CSV (per the stats files of `dir`); `false` if a
    /// stats file cannot be read (its process was killed).
    fn match_the_csvs(&self, dir: &Path) -> bool {
        use pair_runtime::process::stats::{ControllerStats, PlantStats, read_json};
        use pair_runtime::records::RecordFileReport;
        // A file a process did not write (`--no-telemetry`) has no rows, nor has its twin.
        let rows_of =
            |reports: &[RecordFileReport], file: &str| RecordFileReport::rows_written_to(reports, file).unwrap_or(0);
        let (Ok(plant), Ok(controller)) = (
            read_json::<PlantStats>(&dir.join("plant_stats.json")),
            read_json::<ControllerStats>(&dir.join("controller_stats.json")),
        ) else {
            return false;
        };
        rows_of(&plant.records, "telemetry.csv") == self.telemetry
            && rows_of(&plant.records, "timing.csv") == self.timing
            && self
                .controller_log
                .is_none_or(|n| rows_of(&controller.records, controller::diagnostics_log::CSV_NAME) == n)
    }
}

/// `run.mcap` being written while the run goes on: a thread follows the run folder's record
/// files as the processes' writer threads append to them, and logs every row as it arrives
/// (to the live server too, with `--foxglove`). [`Recording::finish`], once both processes have
/// exited, adds the metadata and attachments and closes the file.
pub struct Recording {
    thread: std::thread::JoinHandle<Streamed>,
    /// Told when each process has exited.
    writers: Writers,
    dir: PathBuf,
    info: RunInfo,
}

impl Recording {
    /// Creates `dir/run.mcap` and starts following `dir`'s record files (which the processes
    /// may not have created yet). `live` also serves the channels live. With `binary_twins` (the
    /// processes were given `--binary-twins`) it follows the files' binary twins instead of
    /// parsing the CSVs ([`pair_runtime::records::binary_twin`]); [`Recording::finish`] checks
    /// that they held every row of the CSVs.
    ///
    /// The file has its name from the start, as a recorder's does: a launcher killed mid-run
    /// leaves a `run.mcap` that holds every chunk written before the kill (without the summary
    /// section, which readers rebuild by reading it through).
    pub fn start(dir: &Path, info: &RunInfo, live: Option<Live>, binary_twins: bool) -> Result<Self, ExportError> {
        let mut out = Out::create(&dir.join(FILE_NAME), live, info.controller_log())?;
        let writers = Writers::default();
        let (thread_dir, thread_info, thread_writers) = (dir.to_owned(), info.clone(), writers.clone());
        let thread = std::thread::Builder::new()
            .name("record-run.mcap".into())
            .spawn(move || {
                let mut notes = Vec::new();
                let mut model = RunModel::load(&thread_info.scenario, &mut notes);
                let read = write_messages(
                    &thread_dir,
                    &thread_info,
                    &mut out,
                    model.as_mut(),
                    Source::Growing { writers: &thread_writers, twins: binary_twins },
                    &mut notes,
                );
                Streamed {
                    out,
                    clock: read.clock,
                    notes,
                    model,
                    rows_left_out: read.rows_left_out,
                    twin_rows: read.twin_rows,
                }
            })
            .map_err(|e| ExportError::Thread(format!("cannot start: {e}")))?;
        Ok(Self { thread, writers, dir: dir.to_owned(), info: info.clone() })
    }

    /// Says the plant has exited: `telemetry.csv` and `timing.csv` are final.
    pub fn plant_exited(&self) {
        self.writers.plant.set();
    }

    /// Says the controller has exited: `controller.csv` is final.
    pub fn controller_exited(&self) {
        self.writers.controller.set();
    }

    /// Waits for the last rows (both processes must have exited, or be taken as such), writes
    /// the metadata and the attachments (the histograms, which the launcher writes after the
    /// run) and closes the file under its name.
    ///
    /// A streamed file whose rows hit a cut or unreadable line (a record writer's failed write
    /// is cut back and written again, which a follower cannot see) is written again from the
    /// finished files, so `run.mcap` always holds exactly what the CSV files hold; so is a file
    /// whose binary twins held fewer rows than the CSVs (a twin that could not be written).
    pub fn finish(self) -> Result<McapSummary, ExportError> {
        self.plant_exited();
        self.controller_exited();
        let streamed = self.thread.join().map_err(|_| ExportError::Thread("it panicked".into()))?;
        let out = self.dir.join(FILE_NAME);
        let twins_short = streamed.twin_rows.as_ref().is_some_and(|rows| !rows.match_the_csvs(&self.dir));
        if streamed.rows_left_out || twins_short {
            drop(streamed.out.finish());
            return export(&self.dir, &self.info, &out);
        }
        finish_file(streamed, &self.dir, &self.info, &out, &out)
    }
}

/// Writes the metadata (the counts are known by then), the URDF and the histograms, then the
/// summary section, and gives the file written as `partial` its name `out` (the same path for a
/// recording).
fn finish_file(
    streamed: Streamed,
    dir: &Path,
    info: &RunInfo,
    partial: &Path,
    out: &Path,
) -> Result<McapSummary, ExportError> {
    let Streamed { out: mut file, clock, mut notes, model, .. } = streamed;
    clock.note(&mut notes);
    // `Topic` discriminants are indexes into TOPICS.
    let messages: BTreeMap<String, u64> = TOPICS.iter().map(|t| (*t).to_owned()).zip(file.counts).collect();
    metadata::write(&mut file, dir, info, &clock, &messages, &mut notes)?;
    let last = clock.last.unwrap_or(0);
    let mut attachments = Vec::new();
    if let Some(model) = &model {
        attachments.push(attachments::attach_urdf(&mut file, &model.urdf_path, &model.urdf, last)?);
    }
    attachments.extend(attachments::attach_histograms(&mut file, dir, last, &mut notes)?);
    let bytes = file.finish()?;
    if partial != out {
        std::fs::rename(partial, out).map_err(|source| ExportError::Rename {
            from: partial.to_owned(),
            to: out.to_owned(),
            source,
        })?;
    }
    Ok(McapSummary { path: out.to_owned(), messages, attachments, notes, bytes })
}

/// Where [`write_messages`] reads the rows from.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// The CSV files of a finished run folder, as they are.
    Finished,
    /// Files that grow until their processes have exited (`writers` says when): the CSVs or,
    /// with `twins`, their binary twins.
    Growing { writers: &'a Writers, twins: bool },
}

/// What [`write_messages`] read.
struct Read {
    /// The clock that stamped the messages (its time base and last log time are for the
    /// metadata and attachments).
    clock: Clock,
    /// Whether a file was left at a row that was cut or did not parse.
    rows_left_out: bool,
    /// The rows read from each twin, where the source was the twins.
    twin_rows: Option<TwinRows>,
}

/// Writes every channel's messages, merging the three record files of `source` cycle by cycle.
fn write_messages(
    dir: &Path,
    info: &RunInfo,
    out: &mut Out,
    model: Option<&mut RunModel>,
    source: Source,
    notes: &mut Vec<String>,
) -> Read {
    let telemetry_columns: Vec<&str> = plant::telemetry::CSV_HEADER.split(',').collect();
    let controller_header = controller::diagnostics_log::csv_header(JOINTS);
    let controller_columns: Vec<&str> = controller_header.split(',').collect();
    let (writers, twins) = match source {
        Source::Finished => (None, false),
        Source::Growing { writers, twins } => (Some(writers), twins),
    };
    let (plant, controller) = (writers.map(|w| &w.plant), writers.map(|w| &w.controller));
    let twin_dir = dir.join(binary_twin::DIR);
    let (plant_dir, telemetry_file, timing_file) = if twins {
        (twin_dir.as_path(), binary_twin::TELEMETRY, binary_twin::TIMING)
    } else {
        (dir, "telemetry.csv", "timing.csv")
    };
    // A log in binary rows is its own twin.
    let log_twin = twins && !info.controller_log_binary;
    let (log_dir, log_file) =
        if log_twin { (twin_dir.as_path(), binary_twin::CONTROLLER_LOG) } else { (dir, info.controller_log()) };
    let mut telemetry = Rows::<f64>::open(plant_dir, telemetry_file, &telemetry_columns, &[], plant, notes);
    let mut timing = Rows::<u64>::open(plant_dir, timing_file, &TIMING_COLUMNS, &TIMING_OPTIONAL, plant, notes);
    let mut steps = Rows::<f64>::open(log_dir, log_file, &controller_columns, &[], controller, notes);

    let mut clock = Clock::new(info, timing.row().is_some(), notes);
    let description = model.as_ref().map(|m| RobotDescription { data: m.urdf.clone() });
    let mut model = model;
    // The URDF again on the live channel once a second, for a viewer that connects late.
    let description_every = (1_000_000_000 / info.period_ns.max(1)).max(1);
    let mut described = false;
    // Each file is in cycle order, and the telemetry row index is its cycle (one row per cycle
    // from 0, written after the cycle's timing row).
    loop {
        let telemetry_cycle = telemetry.row().map(|_| telemetry.count - 1);
        let timing_cycle = timing.row().map(|r| r[T_CYCLE]);
        let step_cycle = controller_step::cycle_of(&mut steps, notes);
        let Some(k) = [telemetry_cycle, timing_cycle, step_cycle].into_iter().flatten().min() else { break };
        let log_time = clock.log_time(k, timing.row().map(|r| (r[T_CYCLE], r[T_WAKE])));
        if let Some(description) = &description {
            if !described {
                described = true;
                out.put(log_time, k, description);
            } else if k.is_multiple_of(description_every) {
                out.live_only(log_time, description);
            }
        }
        if telemetry_cycle == Some(k) {
            let r = telemetry.row().expect("a current row");
            out.put(log_time, k, &PlantState::from_row(r));
            out.put(log_time, k, &PlantApplied::from_row(r));
            if let Some(model) = model.as_deref_mut() {
                out.put(log_time, k, model.tree.transforms(r, log_time));
            }
            telemetry.advance(notes);
        }
        if timing_cycle == Some(k) {
            out.put(log_time, k, &CycleTiming::from_row(timing.row().expect("a current row")));
            timing.advance(notes);
        }
        if step_cycle == Some(k) {
            out.put(log_time, k, &ControllerStep::from_row(steps.row().expect("a current row")));
            steps.advance(notes);
        }
    }
    let twin_rows = twins.then(|| TwinRows {
        telemetry: telemetry.count,
        timing: timing.count,
        controller_log: log_twin.then_some(steps.count),
    });
    Read { clock, rows_left_out: telemetry.left_rows_out || timing.left_rows_out || steps.left_rows_out, twin_rows }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(dir: &Path) -> RunInfo {
        RunInfo {
            pair: "p".into(),
            scenario: dir.join("missing.toml"),
            lockstep: false,
            period_ns: 1_000_000,
            cycles_planned: 3,
            controller_log_binary: false,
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
        assert!(matches!(err, ExportError::Create { .. }), "{err}");
        assert!(err.to_string().contains("cannot create"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
