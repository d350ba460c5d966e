//! Records that survive what goes wrong: the loop appends to a preallocated [`log`] without a
//! system call, a [`file_writer`] thread writes the new records to the run folder every 100 ms
//! (so a crash loses at most that much, and a full disk is reported at once without stopping
//! the loop), and the stats file's room is [`reserved`] when the run starts, so the file that
//! says which records are incomplete can still be written. A launcher may ask for each file's
//! [`binary_twin`] too, to read the rows back without parsing text.

pub mod binary_twin;
pub mod file_writer;
pub mod log;
pub mod reserved;

pub use file_writer::{CsvRecordFile, RecordFileReport, RecordWriter, TwinFile};
pub use log::{RecordSink, RecordSource, record_log};
pub use reserved::ReservedFile;
