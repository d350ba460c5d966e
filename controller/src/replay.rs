//! Offline replay: runs a control law over a recorded log of joint angles.
//!
//! Input CSV: header `t,q1,q2,q3,q4,q5,q6` (s, rad), one row per sample in time order; or a run
//! folder's `telemetry.csv` as the plant wrote it, whose `t_s` and `q1_rad`…`q6_rad` columns are
//! read (by name, the others are skipped), so that every recorded run is replay input
//! ([`run_telemetry`] finds it in a run folder). Output CSV: header `t,tau1,…,tau6,status` (s,
//! N m, status bits as a decimal integer, see [`ipc_types::status`]). The first row starts the
//! law (Theorem 1's initial conditions are checked there); every later row is one
//! [`ControlLaw::step`], so a row with a non-finite value or a time not after the previous one
//! yields the safe output and its status bit, exactly as the live controller would answer it.
//!
//! [`replay`] works on any reader and writer. [`replay_file`] is what `controller replay` runs: it
//! never destroys an input. An output that is the input (or any other file named by
//! [`refuse_output_among_inputs`]) is refused before anything is opened for writing, whatever path,
//! symlink or hard link names it. The output is written to a temporary file beside it, and renamed
//! over it only when the whole replay succeeded. On any error no output is left behind, and a
//! file that was already there is left byte-identical.

use crate::law::{ControlLaw, InitialConditionError};
use ipc_types::JOINT_COUNT;
use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The input header the replay expects.
pub const INPUT_HEADER: [&str; 1 + JOINT_COUNT] = ["t", "q1", "q2", "q3", "q4", "q5", "q6"];

/// The columns read from a plant's `telemetry.csv`: the sample's time and joint angles.
pub const TELEMETRY_COLUMNS: [&str; 1 + JOINT_COUNT] =
    ["t_s", "q1_rad", "q2_rad", "q3_rad", "q4_rad", "q5_rad", "q6_rad"];

/// The file a run folder's plant writes, with the joint angles the controller stepped on.
pub const TELEMETRY_FILE: &str = "telemetry.csv";

/// The output header the replay writes.
pub const OUTPUT_HEADER: [&str; 2 + JOINT_COUNT] = ["t", "tau1", "tau2", "tau3", "tau4", "tau5", "tau6", "status"];

/// Why a replay stopped.
#[derive(Debug, Error)]
pub enum ReplayError {
    /// The input's header is neither `t,q1,…,q6` nor a telemetry header with `t_s,q1_rad,…,q6_rad`.
    #[error(
        "input header is {found:?}; expected exactly t,q1,q2,q3,q4,q5,q6 (a replay input) or a plant's telemetry.csv header with the columns t_s,q1_rad,...,q6_rad"
    )]
    Header {
        /// The header found.
        found: Vec<String>,
    },
    /// A row could not be read or has a cell that is not a number.
    #[error("input line {line}: {message}")]
    Row {
        /// 1-based line number in the input file.
        line: u64,
        /// What was wrong.
        message: String,
    },
    /// The input has a header but no sample.
    #[error("input has no samples after its header")]
    Empty,
    /// The first sample violates the law's initial conditions.
    #[error("input line 2 cannot start the controller: {0}")]
    Start(#[from] InitialConditionError),
    /// Writing the output failed.
    #[error("cannot write output: {0}")]
    Write(String),
    /// The output names the same file as an input: replaying would destroy the input.
    #[error(
        "--output {output} is the same file as {role} {input}; refusing to overwrite an input (give another output path)"
    )]
    OutputIsAnInput {
        /// The output path as given.
        output: String,
        /// Which input it is, e.g. `--input`.
        role: String,
        /// The input path as given.
        input: String,
    },
    /// The input file could not be opened.
    #[error("cannot open input {path}: {message}")]
    OpenInput {
        /// The input path as given.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// `--from-run` names a folder without a run's telemetry.
    #[error(
        "--from-run {path}: {problem}; give a pair's run folder (with telemetry.csv) or a launch folder with one pair"
    )]
    NoTelemetry {
        /// The folder as given.
        path: String,
        /// What was found instead.
        problem: String,
    },
    /// The output file could not be created, written or put in place; nothing was left behind.
    #[error("cannot write output {path}: {message}")]
    Output {
        /// The output path as given.
        path: String,
        /// What failed.
        message: String,
    },
}

/// What a replay did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReplaySummary {
    /// Samples processed (output rows written).
    pub samples: u64,
    /// Rows answered with the safe output.
    pub rejected: u64,
    /// Rows on which at least one funnel clamped.
    pub clamped: u64,
}

fn write_err(e: impl std::fmt::Display) -> ReplayError {
    ReplayError::Write(e.to_string())
}

/// Replays `input` through `law`, writing one output row per input row. On an error `output` may
/// hold the rows written so far; [`replay_file`] keeps such a partial output from being left behind.
pub fn replay(law: &mut dyn ControlLaw, input: impl Read, output: impl Write) -> Result<ReplaySummary, ReplayError> {
    let mut reader = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(input);
    let header = reader.headers().map_err(|e| ReplayError::Row { line: 1, message: e.to_string() })?.clone();
    let columns = input_columns(&header)
        .ok_or_else(|| ReplayError::Header { found: header.iter().map(str::to_owned).collect() })?;
    let width = header.len();
    let mut writer = csv::Writer::from_writer(output);
    writer.write_record(OUTPUT_HEADER).map_err(write_err)?;

    let mut summary = ReplaySummary::default();
    let mut record = csv::StringRecord::new();
    let mut row = [0.0f64; 1 + JOINT_COUNT];
    let mut cells: [String; 2 + JOINT_COUNT] = std::array::from_fn(|_| String::new());
    loop {
        let line = reader.position().line();
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(ReplayError::Row { line, message: e.to_string() }),
        }
        if record.len() != width {
            return Err(ReplayError::Row {
                line,
                message: format!("has {} cells; expected {width}, as many as the header", record.len()),
            });
        }
        for (i, &column) in columns.iter().enumerate() {
            let cell = &record[column];
            row[i] = cell.parse().map_err(|_| ReplayError::Row {
                line,
                message: format!("{} = {cell:?} is not a number", &header[column]),
            })?;
        }
        let t = row[0];
        let q: [f64; JOINT_COUNT] = std::array::from_fn(|i| row[i + 1]);
        let out = if summary.samples == 0 { law.start(t, &q)? } else { law.step(t, &q) };
        summary.samples += 1;
        summary.rejected += u64::from(out.status.is_rejected());
        summary.clamped +=
            u64::from(out.status.0 & (ipc_types::status::CLAMP_Q_MASK | ipc_types::status::CLAMP_X_MASK) != 0);

        use std::fmt::Write as _;
        for c in cells.iter_mut() {
            c.clear();
        }
        let _ = write!(cells[0], "{t}");
        for i in 0..JOINT_COUNT {
            let _ = write!(cells[i + 1], "{}", out.tau_nm[i]);
        }
        let _ = write!(cells[1 + JOINT_COUNT], "{}", out.status.0);
        writer.write_record(&cells).map_err(write_err)?;
    }
    writer.flush().map_err(write_err)?;
    if summary.samples == 0 {
        return Err(ReplayError::Empty);
    }
    Ok(summary)
}

/// Where `t` and `q1`…`q6` are in a row with `header`: a replay input's seven columns in order, or
/// a telemetry file's `t_s` and `q*_rad` wherever they are. `None` for any other header.
fn input_columns(header: &csv::StringRecord) -> Option<[usize; 1 + JOINT_COUNT]> {
    if header.iter().eq(INPUT_HEADER) {
        return Some(std::array::from_fn(|i| i));
    }
    let position = |name: &str| header.iter().position(|h| h == name);
    let found: Vec<usize> = TELEMETRY_COLUMNS.iter().filter_map(|name| position(name)).collect();
    found.try_into().ok()
}

/// The telemetry file of the run folder `dir`: `dir/telemetry.csv` for a pair's folder, or the one
/// pair's file in a launch folder (`dir/pair0/telemetry.csv`). A launch folder of several pairs
/// is refused, naming them, since the replay needs one pair's samples.
pub fn run_telemetry(dir: &Path) -> Result<PathBuf, ReplayError> {
    let refuse = |problem: String| ReplayError::NoTelemetry { path: dir.display().to_string(), problem };
    if !dir.is_dir() {
        return Err(refuse("not a folder".to_owned()));
    }
    let direct = dir.join(TELEMETRY_FILE);
    if direct.is_file() {
        return Ok(direct);
    }
    let entries = std::fs::read_dir(dir).map_err(|e| refuse(format!("cannot list it ({e})")))?;
    let mut pairs: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().join(TELEMETRY_FILE).is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    pairs.sort();
    match pairs.as_slice() {
        [one] => Ok(dir.join(one).join(TELEMETRY_FILE)),
        [] => Err(refuse(format!("no {TELEMETRY_FILE} in it or in a folder of it"))),
        many => Err(refuse(format!("it holds {} pairs ({}); give one of their folders", many.len(), many.join(", ")))),
    }
}

/// Refuses an `output` that is the same file as one of `inputs` (`(role, path)` pairs, e.g.
/// `("--input", path)`), so that writing it cannot destroy an input.
///
/// Two paths name the same file when their canonical forms are equal (symlinks and `..` resolved;
/// for an output that does not exist yet, its folder's canonical form and its name), or, when both
/// exist, when they have the same device and inode (hard links). An input that cannot be found is
/// not compared: opening it will fail with its own message.
pub fn refuse_output_among_inputs(output: &Path, inputs: &[(&str, &Path)]) -> Result<(), ReplayError> {
    let output_canonical = canonical_path(output);
    let output_meta = std::fs::metadata(output).ok();
    for &(role, input) in inputs {
        let same_path = matches!(
            (&output_canonical, std::fs::canonicalize(input)),
            (Some(out), Ok(inp)) if *out == inp
        );
        let same_inode = match (&output_meta, std::fs::metadata(input)) {
            (Some(out), Ok(inp)) => same_device_and_inode(out, &inp),
            _ => false,
        };
        if same_path || same_inode {
            return Err(ReplayError::OutputIsAnInput {
                output: output.display().to_string(),
                role: role.to_owned(),
                input: input.display().to_string(),
            });
        }
    }
    Ok(())
}

/// The canonical form of `path`; for a path that does not exist, its folder's canonical form
/// joined with its name.
fn canonical_path(path: &Path) -> Option<PathBuf> {
    if let Ok(canonical) = std::fs::canonicalize(path) {
        return Some(canonical);
    }
    let name = path.file_name()?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(parent).ok()?.join(name))
}

#[cfg(unix)]
fn same_device_and_inode(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

#[cfg(not(unix))]
fn same_device_and_inode(_: &std::fs::Metadata, _: &std::fs::Metadata) -> bool {
    false
}

/// A temporary output file, removed when dropped unless `committed` (renamed into place).
struct TempOutput {
    path: PathBuf,
    committed: bool,
}

impl Drop for TempOutput {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Where the output goes, and how.
enum OutputTarget {
    /// A regular file (existing or new): written through a temporary file renamed over `final_path`.
    Replace {
        /// The path renamed over: the output, or the file an existing symlink points to.
        final_path: PathBuf,
        /// Permissions of the file being replaced, given to its replacement.
        permissions: Option<std::fs::Permissions>,
    },
    /// An existing file that is neither regular nor a folder (`/dev/null`, a FIFO): written
    /// directly, as there is no file to leave behind or to keep.
    Stream,
}

/// Why an output path cannot be written ([`output_target`]); the message follows the path in
/// [`ReplayError::Output`].
#[derive(Debug, Error)]
enum OutputTargetError {
    /// The output is an existing folder.
    #[error("it is a folder; allowed: a regular file or a new path")]
    Folder,
    /// The existing file's real path could not be resolved.
    #[error("{0}")]
    Unresolved(std::io::Error),
    /// The path ends in `..` or is a root: it names no file.
    #[error("it does not name a file")]
    NoFileName,
}

/// How `output` is written: through a temporary file renamed over it, or directly.
fn output_target(output: &Path) -> Result<OutputTarget, OutputTargetError> {
    match std::fs::metadata(output) {
        Ok(meta) if meta.is_dir() => Err(OutputTargetError::Folder),
        Ok(meta) if meta.is_file() => Ok(OutputTarget::Replace {
            // An existing symlink keeps pointing at the file it names, which is replaced.
            final_path: std::fs::canonicalize(output).map_err(OutputTargetError::Unresolved)?,
            permissions: Some(meta.permissions()),
        }),
        Ok(_) => Ok(OutputTarget::Stream),
        Err(_) => {
            if output.file_name().is_none() {
                return Err(OutputTargetError::NoFileName);
            }
            Ok(OutputTarget::Replace { final_path: output.to_path_buf(), permissions: None })
        }
    }
}

/// Creates a new temporary file beside `final_path`, named after it.
fn create_temp_beside(final_path: &Path) -> std::io::Result<(File, TempOutput)> {
    let name = final_path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = match final_path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut attempt = 0u32;
    loop {
        let path = dir.join(format!(".{name}.replay-{}-{attempt}.tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(file) => return Ok((file, TempOutput { path, committed: false })),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => attempt += 1,
            Err(e) => return Err(e),
        }
    }
}

/// Replays the CSV file `input` through `law` into the CSV file `output`, never destroying an
/// input: see the [module documentation](self).
///
/// `output` must not be `input` ([`ReplayError::OutputIsAnInput`]); call
/// [`refuse_output_among_inputs`] first for other files the output must not be (e.g. the scenario
/// file). An existing symlink as `output` keeps pointing at the file it names, which is replaced;
/// an existing output that is neither a regular file nor a folder (`/dev/null`, a FIFO) is written
/// directly.
pub fn replay_file(law: &mut dyn ControlLaw, input: &Path, output: &Path) -> Result<ReplaySummary, ReplayError> {
    refuse_output_among_inputs(output, &[("--input", input)])?;
    let output_error = |message: String| ReplayError::Output { path: output.display().to_string(), message };
    let target = output_target(output).map_err(|e| output_error(e.to_string()))?;
    let reader = File::open(input)
        .map_err(|e| ReplayError::OpenInput { path: input.display().to_string(), message: e.to_string() })?;
    let reader = BufReader::new(reader);
    let (final_path, permissions) = match target {
        OutputTarget::Stream => {
            let file = OpenOptions::new().write(true).open(output).map_err(|e| output_error(e.to_string()))?;
            let mut writer = BufWriter::new(file);
            let summary = replay(law, reader, &mut writer).map_err(|e| name_output(e, output))?;
            writer.flush().map_err(|e| output_error(e.to_string()))?;
            return Ok(summary);
        }
        OutputTarget::Replace { final_path, permissions } => (final_path, permissions),
    };
    let (file, mut temp) = create_temp_beside(&final_path).map_err(|e| output_error(e.to_string()))?;
    if let Some(permissions) = permissions {
        file.set_permissions(permissions).map_err(|e| output_error(e.to_string()))?;
    }
    let mut writer = BufWriter::new(file);
    let summary = replay(law, reader, &mut writer).map_err(|e| name_output(e, output))?;
    let file = writer.into_inner().map_err(|e| output_error(e.error().to_string()))?;
    file.sync_all().map_err(|e| output_error(e.to_string()))?;
    drop(file);
    std::fs::rename(&temp.path, &final_path).map_err(|e| output_error(e.to_string()))?;
    temp.committed = true;
    Ok(summary)
}

/// Names the output's path in a write error.
fn name_output(e: ReplayError, output: &Path) -> ReplayError {
    match e {
        ReplayError::Write(message) => ReplayError::Output { path: output.display().to_string(), message },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(names: &str) -> csv::StringRecord {
        csv::StringRecord::from(names.split(',').collect::<Vec<_>>())
    }

    #[test]
    fn a_replay_input_and_a_telemetry_header_are_read_and_any_other_is_not() {
        assert_eq!(input_columns(&header("t,q1,q2,q3,q4,q5,q6")), Some([0, 1, 2, 3, 4, 5, 6]));
        // The plant's columns, by name, wherever they are and whatever is around them.
        let telemetry = header("base_px_m,t_s,q1_rad,tau1_nm,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,qd1_radps");
        assert_eq!(input_columns(&telemetry), Some([1, 2, 4, 5, 6, 7, 8]));
        for refused in ["t,q1,q2,q3,q4,q5", "q1,t,q2,q3,q4,q5,q6", "t_s,q1_rad,q2_rad,q4_rad,q5_rad,q6_rad", ""] {
            assert_eq!(input_columns(&header(refused)), None, "{refused}");
        }
    }
}
