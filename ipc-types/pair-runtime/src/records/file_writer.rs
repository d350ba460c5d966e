//! The record writer: a normal-priority thread that turns the records a loop appends to its
//! [`RecordSource`] into a CSV file while the loop runs, so that a crash, a `SIGKILL` or a
//! hang-up loses at most the last [`FLUSH_INTERVAL`] of records and the loop itself makes no
//! system call for them.
//!
//! The file only ever ends at a row boundary: rows are written in whole chunks at the offset
//! where the last good chunk ended, and a failed write (a full disk, an I/O error) is cut back to
//! that offset. The failure is reported on the console the moment it happens, the loop is not
//! disturbed (its records stay in memory), writing is retried every [`RETRY_INTERVAL`] and once
//! more at the end, and the [`RecordFileReport`] says how many rows reached the file.
//!
//! A file may have a [binary twin](super::binary_twin): the same rows as binary numbers, for a
//! launcher that reads them back without parsing text. Each chunk goes to the twin only after it
//! has reached the CSV, so the twin never holds a row the CSV lacks; a twin that cannot be written
//! is removed, and its reader falls back to the CSV.

use super::log::RecordSource;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often the writer takes the new records.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(100);

/// How often a failed write is retried.
pub const RETRY_INTERVAL: Duration = Duration::from_secs(1);

/// Rows formatted into one chunk (one `write` call) at most.
const ROWS_PER_CHUNK: usize = 1024;

/// How a record file ended up: in the stats file of the process that wrote it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordFileReport {
    /// File name inside the run folder.
    pub file: String,
    /// Rows the loop recorded.
    pub rows_recorded: u64,
    /// Rows in the file (the file ends after the last of them).
    pub rows_written: u64,
    /// Why the file is incomplete, if it is.
    pub error: Option<String>,
}

impl RecordFileReport {
    /// Whether every recorded row is in the file.
    pub fn is_complete(&self) -> bool {
        self.error.is_none() && self.rows_written == self.rows_recorded
    }

    /// The rows in `file`, as its report among `reports` (a stats file's `records`) says; `None`
    /// if none of them is `file`'s.
    pub fn rows_written_to(reports: &[RecordFileReport], file: &str) -> Option<u64> {
        reports.iter().find(|r| r.file == file).map(|r| r.rows_written)
    }

    /// One line for a summary: "telemetry.csv: 2344 of 10000 rows written (No space left …)".
    pub fn describe(&self) -> String {
        let reason = self.error.as_deref().map(|e| format!(" ({e})")).unwrap_or_default();
        format!("{}: {} of {} rows written{reason}", self.file, self.rows_written, self.rows_recorded)
    }
}

/// What to write: the file, its header line and how one record becomes one row (a CSV line, or
/// for the controller's `--f64-log`, binary numbers).
pub struct CsvRecordFile<T> {
    /// Path of the file (created, or truncated if it exists).
    pub path: PathBuf,
    /// The header line, with its `\n`.
    pub header: Vec<u8>,
    /// Appends one record's row: a CSV line with its `\n`, or the row's binary numbers.
    pub format_row: fn(&T, &mut Vec<u8>),
    /// The file's binary twin, if one is wanted (`--binary-twins`).
    pub twin: Option<TwinFile<T>>,
}

/// A binary twin of a record file: the same header line, then each row's numbers as
/// [`binary_twin`](super::binary_twin) describes.
pub struct TwinFile<T> {
    /// Path of the twin (its folder is created if missing).
    pub path: PathBuf,
    /// Appends one record's numbers.
    pub format_row: fn(&T, &mut Vec<u8>),
}

/// A running record writer.
pub struct RecordWriter {
    finish: Arc<AtomicBool>,
    thread: JoinHandle<RecordFileReport>,
}

impl RecordWriter {
    /// Creates the file and starts writing `source` into it. `who` prefixes console lines
    /// ("plant pair0"). Fails only if the file cannot be created.
    pub fn start<T: Copy + Send + Sync + 'static>(
        who: String,
        file: CsvRecordFile<T>,
        source: RecordSource<T>,
    ) -> std::io::Result<Self> {
        let handle = File::create(&file.path)?;
        let twin = file.twin.as_ref().and_then(|twin| Twin::create(&who, twin));
        let finish = Arc::new(AtomicBool::new(false));
        let name = file_name(&file.path);
        let thread = {
            let finish = finish.clone();
            std::thread::Builder::new().name(format!("write-{name}")).spawn(move || {
                // Started by the loop's thread, it would inherit its priority and its core.
                crate::realtime::run_in_background();
                Writer::new(who, name, handle, file, twin).run(&source, &finish)
            })?
        };
        Ok(Self { finish, thread })
    }

    /// Writes what is left and stops; blocks until the file is as complete as it can be made.
    pub fn finish(self) -> RecordFileReport {
        self.finish.store(true, Ordering::Release);
        self.thread.thread().unpark();
        self.thread.join().unwrap_or_else(|_| RecordFileReport {
            file: String::from("?"),
            rows_recorded: 0,
            rows_written: 0,
            error: Some("the record writer panicked".into()),
        })
    }
}

fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// The writer thread's state.
struct Writer<T> {
    who: String,
    name: String,
    handle: File,
    file: CsvRecordFile<T>,
    /// Bytes known to be in the file; the next chunk goes at this offset.
    committed_bytes: u64,
    header_written: bool,
    rows_written: usize,
    /// The error of the current failure episode, and when writing was last tried.
    failing: Option<(String, Instant)>,
    chunk: Vec<u8>,
    /// The binary twin, while it can be written.
    twin: Option<Twin<T>>,
}

impl<T: Copy> Writer<T> {
    fn new(who: String, name: String, handle: File, file: CsvRecordFile<T>, twin: Option<Twin<T>>) -> Self {
        Self {
            who,
            name,
            handle,
            file,
            committed_bytes: 0,
            header_written: false,
            rows_written: 0,
            failing: None,
            chunk: Vec::with_capacity(256 * 1024),
            twin,
        }
    }

    fn run(mut self, source: &RecordSource<T>, finish: &AtomicBool) -> RecordFileReport {
        loop {
            let finishing = finish.load(Ordering::Acquire);
            let due = self.failing.as_ref().is_none_or(|(_, at)| finishing || at.elapsed() >= RETRY_INTERVAL);
            if due {
                self.write_new(source.published());
            }
            if finishing {
                break;
            }
            std::thread::park_timeout(FLUSH_INTERVAL);
        }
        let rows_recorded = source.published().len() as u64;
        let report = RecordFileReport {
            file: self.name.clone(),
            rows_recorded,
            rows_written: self.rows_written as u64,
            error: self.failing.map(|(e, _)| e),
        };
        if !report.is_complete() {
            crate::console_line!("{}: error: record file incomplete: {}", self.who, report.describe());
        }
        report
    }

    /// Writes the header (once) and every record not yet in the file, chunk by chunk, until
    /// done or a write fails.
    fn write_new(&mut self, records: &[T]) {
        if !self.header_written {
            self.chunk.clear();
            self.chunk.extend_from_slice(&self.file.header);
            if !self.write_chunk(0) {
                return;
            }
            self.header_written = true;
            self.write_twin(&[]);
        }
        while self.rows_written < records.len() {
            let end = records.len().min(self.rows_written + ROWS_PER_CHUNK);
            self.chunk.clear();
            for record in &records[self.rows_written..end] {
                (self.file.format_row)(record, &mut self.chunk);
            }
            if !self.write_chunk(end - self.rows_written) {
                return;
            }
            self.write_twin(&records[self.rows_written..end]);
            self.rows_written = end;
        }
    }

    /// Appends the chunk of `rows` rows at the committed offset; on failure cuts the file back
    /// to that offset and reports the failure if it is a new one.
    fn write_chunk(&mut self, rows: usize) -> bool {
        match self.handle.write_all_at(&self.chunk, self.committed_bytes) {
            Ok(()) => {
                self.committed_bytes += self.chunk.len() as u64;
                if self.failing.take().is_some() {
                    crate::console_line!(
                        "{}: {}: writing works again; the file is complete up to row {}",
                        self.who,
                        self.name,
                        self.rows_written + rows
                    );
                }
                true
            }
            Err(e) => {
                // A partial write may have extended the file past the last whole row.
                let _ = self.handle.set_len(self.committed_bytes);
                if self.failing.is_none() {
                    crate::console_line!(
                        "{}: error: writing {} failed after row {}: {e}; the loop goes on with its records in memory, the file ends at row {} until writing works again (retried every {} s and at the end)",
                        self.who,
                        self.name,
                        self.rows_written,
                        self.rows_written,
                        RETRY_INTERVAL.as_secs()
                    );
                }
                self.failing = Some((e.to_string(), Instant::now()));
                false
            }
        }
    }

    /// Appends `records`, which have just reached the CSV, to the twin; a twin that cannot be
    /// written is removed (its reader then reads the CSV), with one line saying so.
    fn write_twin(&mut self, records: &[T]) {
        let Some(twin) = &mut self.twin else { return };
        if let Err(e) = twin.append(&self.file.header, records) {
            let _ = std::fs::remove_file(&twin.path);
            crate::console_line!(
                "{}: {}: cannot write its binary twin {} ({e}); the twin is removed, and the launcher reads {} instead",
                self.who,
                self.name,
                twin.path.display(),
                self.name
            );
            self.twin = None;
        }
    }
}

/// A binary twin being written.
struct Twin<T> {
    path: PathBuf,
    handle: File,
    format_row: fn(&T, &mut Vec<u8>),
    /// Bytes in the file; 0 until the header is written.
    committed_bytes: u64,
    chunk: Vec<u8>,
}

impl<T> Twin<T> {
    /// Creates the twin (and its folder); `None`, with one line saying so, if it cannot be.
    fn create(who: &str, twin: &TwinFile<T>) -> Option<Self> {
        let created = match twin.path.parent() {
            Some(dir) => std::fs::create_dir_all(dir).and_then(|()| File::create(&twin.path)),
            None => File::create(&twin.path),
        };
        match created {
            Ok(handle) => Some(Self {
                path: twin.path.clone(),
                handle,
                format_row: twin.format_row,
                committed_bytes: 0,
                chunk: Vec::with_capacity(128 * 1024),
            }),
            Err(e) => {
                crate::console_line!(
                    "{who}: cannot create the binary twin {} ({e}); the launcher reads the CSV instead",
                    twin.path.display()
                );
                None
            }
        }
    }

    /// Appends `records`' rows, after the header the first time.
    fn append(&mut self, header: &[u8], records: &[T]) -> std::io::Result<()> {
        self.chunk.clear();
        if self.committed_bytes == 0 {
            self.chunk.extend_from_slice(header);
        }
        for record in records {
            (self.format_row)(record, &mut self.chunk);
        }
        self.handle.write_all_at(&self.chunk, self.committed_bytes)?;
        self.committed_bytes += self.chunk.len() as u64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::log::record_log;

    fn format(v: &u64, out: &mut Vec<u8>) {
        out.extend_from_slice(format!("{v}\n").as_bytes());
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("record-writer-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn rows_reach_the_file_while_the_loop_runs_and_all_of_them_at_the_end() {
        let dir = scratch("incremental");
        let (mut sink, source) = record_log(10_000, 0u64);
        let file = CsvRecordFile { path: dir.join("n.csv"), header: b"n\n".to_vec(), format_row: format, twin: None };
        let writer = RecordWriter::start("test".into(), file, source).unwrap();
        for i in 0..5_000 {
            sink.push(i);
        }
        // The writer takes new records every FLUSH_INTERVAL, without being asked.
        let deadline = Instant::now() + Duration::from_secs(20);
        while std::fs::read_to_string(dir.join("n.csv")).unwrap().lines().count() < 5_001 {
            assert!(Instant::now() < deadline, "rows did not reach the file while the loop ran");
            std::thread::sleep(Duration::from_millis(20));
        }
        for i in 5_000..7_000 {
            sink.push(i);
        }
        let report = writer.finish();
        assert!(report.is_complete(), "{report:?}");
        assert_eq!(report.rows_written, 7_000);
        let text = std::fs::read_to_string(dir.join("n.csv")).unwrap();
        let expected: String =
            std::iter::once("n".to_owned()).chain((0..7_000).map(|i| i.to_string())).collect::<Vec<_>>().join("\n")
                + "\n";
        assert_eq!(text, expected);
    }

    fn as_binary(v: &u64, out: &mut Vec<u8>) {
        out.extend_from_slice(&v.to_le_bytes());
    }

    #[test]
    fn a_twin_holds_its_files_rows_as_numbers_and_one_that_cannot_be_created_is_left_out() {
        let dir = scratch("twin");
        std::fs::write(dir.join("blocked"), b"").unwrap();
        for (twin_path, expect_twin) in
            [(dir.join(".twins").join("n.u64"), true), (dir.join("blocked").join("n.u64"), false)]
        {
            let (mut sink, source) = record_log(3_000, 0u64);
            let twin = TwinFile { path: twin_path.clone(), format_row: as_binary };
            let file = CsvRecordFile {
                path: dir.join("n.csv"),
                header: b"n\n".to_vec(),
                format_row: format,
                twin: Some(twin),
            };
            let writer = RecordWriter::start("test".into(), file, source).unwrap();
            (0..3_000).for_each(|i| assert!(sink.push(i * 7)));
            let report = writer.finish();
            assert!(report.is_complete(), "the CSV does not depend on its twin: {report:?}");
            let text = std::fs::read_to_string(dir.join("n.csv")).unwrap();
            assert_eq!(text.lines().count(), 3_001);
            if expect_twin {
                let mut expected = b"n\n".to_vec();
                (0..3_000u64).for_each(|i| expected.extend_from_slice(&(i * 7).to_le_bytes()));
                assert!(
                    std::fs::read(&twin_path).unwrap() == expected,
                    "the twin is the header, then the rows' numbers"
                );
            } else {
                assert!(!twin_path.exists());
            }
        }
    }

    #[test]
    fn a_file_that_cannot_be_written_is_reported_incomplete_with_the_reason() {
        // /dev/full accepts the open and fails every write with ENOSPC, as a full disk does.
        let (mut sink, source) = record_log(10, 0u64);
        let file =
            CsvRecordFile { path: PathBuf::from("/dev/full"), header: b"n\n".to_vec(), format_row: format, twin: None };
        let writer = RecordWriter::start("test".into(), file, source).unwrap();
        for i in 0..10 {
            assert!(sink.push(i), "the loop is not disturbed");
        }
        let report = writer.finish();
        assert!(!report.is_complete());
        assert_eq!((report.rows_recorded, report.rows_written), (10, 0));
        let line = report.describe();
        assert!(line.starts_with("full: 0 of 10 rows written (No space left on device"), "{line}");
    }
}
