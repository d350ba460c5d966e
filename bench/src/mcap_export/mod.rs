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
//! Array index `i` is joint `i + 1` of the CSV columns (6 = [`ipc_types::JOINT_COUNT`] joints).
//! Numbers are the CSV's numbers: floats are printed in their shortest round-trip form, so a
//! reader gets the very `f64` the CSV holds. A non-finite float (`alpha_q` of the traditional PPC
//! is `+inf`) cannot be JSON and is `null`. The latencies are those of
//! [`crate::summary::latency_samples`]: `null` for the four answer latencies of a missed or
//! rejected cycle, and for `wake_lateness_ns` in lockstep.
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
//!
//! # Where each part is written
//!
//! The writer and its channels are in `writer`, their JSON schemas in `schemas`; each channel's
//! message in a file of its own (`plant_state`, `plant_applied`, `controller_step`, `timing`),
//! read from the CSV files row by row (`csv_rows`) and stamped by the log-time clock (`clock`);
//! the metadata records in `metadata`, the histograms in `attachments`. The size of the file and
//! the time it takes are in `docs/performance.md` ("MCAP size and write time"); how to read it in
//! `docs/records-and-viewers.md`.

mod attachments;
mod clock;
mod controller_step;
mod csv_rows;
mod metadata;
mod plant_applied;
mod plant_state;
mod schemas;
mod timing;
mod writer;

use clock::Clock;
use controller_step::ControllerStep;
use csv_rows::Rows;
use plant_applied::PlantApplied;
use plant_state::PlantState;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use timing::{CycleTiming, T_CYCLE, T_WAKE, TIMING_COLUMNS, TIMING_OPTIONAL};
use writer::{Out, Topic};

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
        /// What the MCAP writer said.
        #[source]
        source: mcap::McapError,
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
    /// A message could not be encoded as JSON.
    #[error("cannot encode a {topic} message as JSON: {source}")]
    Encode {
        /// The message's topic.
        topic: &'static str,
        /// What the encoder said.
        #[source]
        source: serde_json::Error,
    },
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

/// Writes `run.mcap` into the run folder `dir` (see [`export`]).
pub fn write_run_mcap(dir: &Path, info: &RunInfo) -> Result<McapSummary, ExportError> {
    export(dir, info, &dir.join(FILE_NAME))
}

/// Writes the records of the run folder `dir` as MCAP to `out`.
///
/// Missing or cut records are not an error: a channel whose file is missing has no messages, a
/// file is read up to its first incomplete or unreadable row, and each such case is named in
/// [`McapSummary::notes`]. The error is for a file that cannot be written. The file is written
/// under a temporary name and renamed when finished, so `out` never holds a half-written file.
pub fn export(dir: &Path, info: &RunInfo, out: &Path) -> Result<McapSummary, ExportError> {
    let partial = out.with_extension("mcap.partial");
    let result = export_to(dir, info, &partial).and_then(|summary| {
        std::fs::rename(&partial, out).map_err(|source| ExportError::Rename {
            from: partial.clone(),
            to: out.to_owned(),
            source,
        })?;
        Ok(McapSummary { path: out.to_owned(), ..summary })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result
}

/// Writes the whole file to `path`: the messages, then the metadata (the counts are known by
/// then), then the histograms, then the summary section.
fn export_to(dir: &Path, info: &RunInfo, path: &Path) -> Result<McapSummary, ExportError> {
    let mut notes = Vec::new();
    let mut out = Out::create(path)?;
    let clock = write_messages(dir, info, &mut out, &mut notes)?;
    // `Topic` discriminants are indexes into TOPICS.
    let messages: BTreeMap<String, u64> = TOPICS.iter().map(|t| (*t).to_owned()).zip(out.counts).collect();
    metadata::write(&mut out, dir, info, &clock, &messages, &mut notes)?;
    let attachments = attachments::attach_histograms(&mut out, dir, clock.last.unwrap_or(0), &mut notes)?;
    let bytes = out.finish()?;
    Ok(McapSummary { path: path.to_owned(), messages, attachments, notes, bytes })
}

/// Writes every channel's messages, merging the three CSV files cycle by cycle; returns the clock
/// that stamped them (its time base and last log time are for the metadata and attachments).
fn write_messages(dir: &Path, info: &RunInfo, out: &mut Out, notes: &mut Vec<String>) -> Result<Clock, ExportError> {
    let telemetry_columns: Vec<&str> = plant::telemetry::CSV_HEADER.split(',').collect();
    let controller_header = controller::diagnostics_log::csv_header(JOINTS);
    let controller_columns: Vec<&str> = controller_header.split(',').collect();
    let mut telemetry = Rows::<f64>::open(dir, "telemetry.csv", &telemetry_columns, &[], notes);
    let mut timing = Rows::<u64>::open(dir, "timing.csv", &TIMING_COLUMNS, &TIMING_OPTIONAL, notes);
    let mut steps = Rows::<f64>::open(dir, "controller.csv", &controller_columns, &[], notes);

    let mut clock = Clock::new(info, timing.row().is_some(), notes);
    // Each file is in cycle order, and the telemetry row index is its cycle (one row per cycle
    // from 0, written after the cycle's timing row).
    loop {
        let telemetry_cycle = telemetry.row().map(|_| telemetry.count - 1);
        let timing_cycle = timing.row().map(|r| r[T_CYCLE]);
        let step_cycle = controller_step::cycle_of(&mut steps, notes);
        let Some(k) = [telemetry_cycle, timing_cycle, step_cycle].into_iter().flatten().min() else { break };
        let log_time = clock.log_time(k, timing.row().map(|r| (r[T_CYCLE], r[T_WAKE])));
        if telemetry_cycle == Some(k) {
            let r = telemetry.row().expect("a current row");
            out.put(Topic::State, log_time, &PlantState::from_row(r))?;
            out.put(Topic::Applied, log_time, &PlantApplied::from_row(r))?;
            telemetry.advance(notes);
        }
        if timing_cycle == Some(k) {
            out.put(Topic::Timing, log_time, &CycleTiming::from_row(timing.row().expect("a current row")))?;
            timing.advance(notes);
        }
        if step_cycle == Some(k) {
            out.put(Topic::Step, log_time, &ControllerStep::from_row(steps.row().expect("a current row")))?;
            steps.advance(notes);
        }
    }
    clock.note(notes);
    Ok(clock)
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
        assert!(matches!(err, ExportError::Create { .. }), "{err}");
        assert!(err.to_string().contains("cannot create"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
