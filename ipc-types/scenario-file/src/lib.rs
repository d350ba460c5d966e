//! The scenario-file format both pair processes read.
//!
//! A scenario file is one TOML document with at most four top-level tables: `[controller]` and
//! `[reference]` (the controller's), `[plant]` and `[run]` (the plant's). Every reader goes
//! through this crate, so all refuse the same files with the same messages:
//!
//! - [`read_scenario_file`]: regular files only, at most [`MAX_SCENARIO_FILE_BYTES`], read through
//!   a bounded reader (so `/dev/zero`, a FIFO or a file that grows while read never block or
//!   exhaust memory); [`read_bounded_file`] is the same with another limit, for other inputs;
//! - [`check_top_level_tables`]: nothing outside the four tables, with the nearest allowed table
//!   suggested for a misspelt one.
//!
//! The typed parse of each table is the reader's own (`controller::config`, `plant::config`,
//! `plant::run_config`).

use std::io::Read;
use std::path::Path;
use thiserror::Error;

/// Why a scenario file was refused as a whole, before its tables were read. Every reader (the
/// controller's, the plant's and the run's) wraps it, so all give the same messages.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioFileError {
    /// The path is not a regular file (a directory, a FIFO, a device, …); it was not opened.
    #[error(
        "scenario file {path} is {kind}, not a regular file; allowed: a regular file of at most 1048576 bytes (1 MiB)"
    )]
    NotARegularFile {
        /// The path given.
        path: String,
        /// What it is instead, e.g. `a directory`, `a FIFO (named pipe)`, `a character device`.
        kind: &'static str,
    },
    /// The file is larger than [`MAX_SCENARIO_FILE_BYTES`].
    #[error("scenario file {path} is {size} bytes; allowed: at most {limit} bytes (1 MiB)")]
    TooLarge {
        /// The path given.
        path: String,
        /// The size found, bytes (for a file that grew while being read: the bytes read, one more
        /// than the limit).
        size: u64,
        /// The limit, bytes.
        limit: u64,
    },
    /// A top-level table other than `[controller]`, `[reference]`, `[plant]` and `[run]`.
    #[error(
        "scenario file has an unknown top-level table `[{table}]`; allowed: `[controller]`, `[reference]`, `[plant]`, \
         `[run]`{}",
        did_you_mean(suggestion.as_deref())
    )]
    UnknownTable {
        /// The table's name as written.
        table: String,
        /// The allowed table nearest to it (edit distance ≤ 2), if any.
        suggestion: Option<String>,
    },
    /// A key at the top level, outside every table.
    #[error(
        "scenario file has the key `{key}` outside every table; allowed at the top level: the tables `[controller]`, \
         `[reference]`, `[plant]`, `[run]`"
    )]
    TopLevelKey {
        /// The key as written.
        key: String,
    },
}

/// Largest scenario file read, bytes (1 MiB). Scenario files are a few kilobytes.
pub const MAX_SCENARIO_FILE_BYTES: u64 = 1 << 20;

/// The top-level tables a scenario file may have: the controller's, the reference's, the plant's
/// and the run's. Each reader reads its own and refuses any table outside these four.
pub const SCENARIO_TABLES: [&str; 4] = ["controller", "reference", "plant", "run"];

/// Largest edit distance at which an allowed table is suggested for an unknown one.
const SUGGESTION_DISTANCE: usize = 2;

/// `; did you mean `[name]`?` for a suggestion, nothing otherwise (the tail of
/// [`ScenarioFileError::UnknownTable`]'s message).
fn did_you_mean(suggestion: Option<&str>) -> String {
    suggestion.map(|s| format!("; did you mean `[{s}]`?")).unwrap_or_default()
}

/// Why [`read_bounded_file`] refused or failed.
#[derive(Debug)]
pub enum BoundedReadError {
    /// The operating system's error (missing file, permissions, …) or text that is not UTF-8.
    Io(String),
    /// Not a regular file: what it is instead.
    NotARegularFile(&'static str),
    /// Larger than the limit: the size found (metadata, or bytes read when it grew).
    TooLarge(u64),
}

/// Reads a text file of at most `limit` bytes.
///
/// Refused before it is opened unless it is a regular file (so `/dev/zero`, a FIFO or a folder
/// never block or exhaust memory) of at most `limit` bytes. It is read through a reader bounded to
/// one byte more than the limit, so a file that grows after the check is refused too, and memory
/// never exceeds the limit.
///
/// The plant's scenario readers use it with [`MAX_SCENARIO_FILE_BYTES`], the URDF loader with
/// its own limit; other crates (the sweep) read scenario files with it so that every reader of
/// a scenario refuses the same files.
///
/// # Errors
///
/// [`BoundedReadError::NotARegularFile`] or [`BoundedReadError::TooLarge`] when refused,
/// [`BoundedReadError::Io`] when the file cannot be read or is not UTF-8.
pub fn read_bounded_file(path: &Path, limit: u64) -> Result<String, BoundedReadError> {
    let io = |e: std::io::Error| BoundedReadError::Io(e.to_string());
    let check = |meta: &std::fs::Metadata| {
        if !meta.is_file() {
            Err(BoundedReadError::NotARegularFile(file_kind(&meta.file_type())))
        } else if meta.len() > limit {
            Err(BoundedReadError::TooLarge(meta.len()))
        } else {
            Ok(())
        }
    };
    check(&std::fs::metadata(path).map_err(io)?)?;
    let file = std::fs::File::open(path).map_err(io)?;
    // The path may have been replaced between the check and the open: check what was opened.
    check(&file.metadata().map_err(io)?)?;
    let bytes = read_bounded(file, limit)?;
    String::from_utf8(bytes).map_err(|e| BoundedReadError::Io(format!("not UTF-8 text: {}", e.utf8_error())))
}

/// Reads at most `limit` bytes; more is [`BoundedReadError::TooLarge`] after reading `limit + 1`.
fn read_bounded(reader: impl Read, limit: u64) -> Result<Vec<u8>, BoundedReadError> {
    let mut bytes = Vec::new();
    reader.take(limit + 1).read_to_end(&mut bytes).map_err(|e| BoundedReadError::Io(e.to_string()))?;
    if bytes.len() as u64 > limit { Err(BoundedReadError::TooLarge(bytes.len() as u64)) } else { Ok(bytes) }
}

/// Why [`read_scenario_file`] failed.
#[derive(Debug)]
pub enum ScenarioReadError {
    /// Refused before reading: not a regular file, or too large.
    Refused(ScenarioFileError),
    /// The operating system's reason (or "not UTF-8 text"), for the reader's own message.
    Io(String),
}

/// Reads a scenario file: a regular file of at most [`MAX_SCENARIO_FILE_BYTES`].
pub fn read_scenario_file(path: &Path) -> Result<String, ScenarioReadError> {
    let shown = path.display().to_string();
    read_bounded_file(path, MAX_SCENARIO_FILE_BYTES).map_err(|e| match e {
        BoundedReadError::Io(reason) => ScenarioReadError::Io(reason),
        BoundedReadError::NotARegularFile(kind) => {
            ScenarioReadError::Refused(ScenarioFileError::NotARegularFile { path: shown, kind })
        }
        BoundedReadError::TooLarge(size) => ScenarioReadError::Refused(ScenarioFileError::TooLarge {
            path: shown,
            size,
            limit: MAX_SCENARIO_FILE_BYTES,
        }),
    })
}

/// What a path that is not a regular file is, for messages.
pub fn file_kind(file_type: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() { "a directory" } else { "not a regular file" }
}

/// Refuses a top-level table or key outside [`SCENARIO_TABLES`], naming it, listing the allowed
/// tables and suggesting the nearest one (edit distance ≤ 2).
///
/// Text that is not valid TOML passes: the typed parse that follows reports it with its line and
/// column.
pub fn check_top_level_tables(text: &str) -> Result<(), ScenarioFileError> {
    let Ok(document) = toml::from_str::<toml::Table>(text) else {
        return Ok(());
    };
    for (name, value) in &document {
        if SCENARIO_TABLES.contains(&name.as_str()) {
            continue;
        }
        // `[name]`, or `[[name]]` (an array of tables).
        let is_table = match value {
            toml::Value::Table(_) => true,
            toml::Value::Array(items) => !items.is_empty() && items.iter().all(toml::Value::is_table),
            _ => false,
        };
        return Err(if is_table {
            ScenarioFileError::UnknownTable { table: name.clone(), suggestion: nearest_table(name).map(str::to_owned) }
        } else {
            ScenarioFileError::TopLevelKey { key: name.clone() }
        });
    }
    Ok(())
}

/// The allowed table nearest to `name` by edit distance, if within [`SUGGESTION_DISTANCE`]
/// (ties: the first in [`SCENARIO_TABLES`]). Case is ignored.
fn nearest_table(name: &str) -> Option<&'static str> {
    let name = name.to_lowercase();
    SCENARIO_TABLES
        .iter()
        .map(|table| (edit_distance(&name, table), *table))
        .filter(|(distance, _)| *distance <= SUGGESTION_DISTANCE)
        .min_by_key(|(distance, _)| *distance)
        .map(|(_, table)| table)
}

/// Levenshtein distance (insertions, deletions, substitutions) between two strings, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        current[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reader_that_never_ends_is_cut_one_byte_past_the_limit() {
        // A file that keeps growing while it is read cannot make the reader hold more than this.
        match read_bounded(std::io::repeat(b'#'), 1000) {
            Err(BoundedReadError::TooLarge(read)) => assert_eq!(read, 1001),
            other => panic!("{other:?}"),
        }
        assert_eq!(read_bounded(&b"[run]\n"[..], 6).unwrap(), b"[run]\n");
    }

    #[test]
    fn arrays_of_tables_are_tables_and_other_top_level_values_are_keys() {
        assert!(matches!(check_top_level_tables("[[rn]]\na = 1\n"), Err(ScenarioFileError::UnknownTable { .. })));
        assert!(matches!(check_top_level_tables("ports = [1, 2]\n"), Err(ScenarioFileError::TopLevelKey { .. })));
        assert!(matches!(check_top_level_tables("run = { duration_s = 1.0 }\n"), Ok(())));
        // Not TOML: left to the typed parse, which names the line.
        assert!(matches!(check_top_level_tables("[rn\n"), Ok(())));
    }

    #[test]
    fn the_nearest_table_is_within_two_edits() {
        assert_eq!(edit_distance("rn", "run"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(nearest_table("rn"), Some("run"));
        assert_eq!(nearest_table("Plants"), Some("plant"));
        assert_eq!(nearest_table("controler"), Some("controller"));
        assert_eq!(nearest_table("refrence"), Some("reference"));
        assert_eq!(nearest_table("telemetry"), None);
        assert_eq!(nearest_table(""), None);
    }
}
