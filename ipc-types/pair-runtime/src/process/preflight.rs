//! Checks a pair process makes before anything starts, so that a run that cannot keep its
//! records is refused at once rather than failing at its end: the run folder must be writable,
//! and the record buffers must fit in the memory the machine has available.

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why the run folder was refused ([`check_run_dir_writable`]).
#[derive(Debug, Error)]
pub enum RunDirError {
    /// The folder (or one of its parents) could not be created.
    #[error("run folder {} cannot be created: {source}; give a writable --out", dir.display())]
    CannotCreate {
        /// The run folder.
        dir: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A probe file could not be created in the folder, or removed from it.
    #[error("run folder {} is not writable: {source}; give a writable --out", dir.display())]
    NotWritable {
        /// The run folder.
        dir: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
}

/// Why the record buffers were refused ([`check_buffers_fit`]).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BufferFitError {
    /// The buffers need more memory than the machine has available now.
    #[error(
        "{what}: {:.2} GB of preallocated buffers are needed, but only {:.2} GB of memory is available; \
         shorten the run (--duration-s) or run fewer pairs",
        gigabytes(.needed_bytes),
        gigabytes(.available_bytes)
    )]
    TooLarge {
        /// What the buffers hold, e.g. "the plant's records of 1000 cycles".
        what: String,
        /// Bytes the buffers need.
        needed_bytes: u64,
        /// `MemAvailable`, bytes.
        available_bytes: u64,
    },
}

/// `bytes` in GB (10⁹ bytes), for messages.
fn gigabytes(bytes: &u64) -> f64 {
    *bytes as f64 / 1e9
}

/// Creates `dir` if needed and proves it writable by creating and removing a probe file.
pub fn check_run_dir_writable(dir: &Path) -> Result<(), RunDirError> {
    let not_writable = |source| RunDirError::NotWritable { dir: dir.to_path_buf(), source };
    std::fs::create_dir_all(dir).map_err(|source| RunDirError::CannotCreate { dir: dir.to_path_buf(), source })?;
    let probe = dir.join(format!(".write-check-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(not_writable)?;
    std::fs::remove_file(&probe).map_err(not_writable)
}

/// `MemAvailable` of `/proc/meminfo`, bytes (`None` where it cannot be read).
pub fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kib| kib * 1024)
}

/// Refuses buffers of `needed_bytes` (for `what`) that exceed the memory available now.
pub fn check_buffers_fit(needed_bytes: u64, what: &str) -> Result<(), BufferFitError> {
    buffers_fit(needed_bytes, available_memory_bytes(), what)
}

fn buffers_fit(needed_bytes: u64, available: Option<u64>, what: &str) -> Result<(), BufferFitError> {
    match available {
        Some(available_bytes) if needed_bytes > available_bytes => {
            Err(BufferFitError::TooLarge { what: what.to_owned(), needed_bytes, available_bytes })
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_beyond_the_available_memory_are_refused_with_both_sizes() {
        let err = buffers_fit(37_000_000_000, Some(22_000_000_000), "86400000 cycles").unwrap_err().to_string();
        assert!(
            err.contains("37.00 GB of preallocated buffers are needed")
                && err.contains("only 22.00 GB")
                && err.contains("--duration-s"),
            "{err}"
        );
        assert!(buffers_fit(1_000, Some(22_000_000_000), "x").is_ok());
        assert!(buffers_fit(u64::MAX, None, "x").is_ok(), "unknown memory: not refused");
        assert!(available_memory_bytes().is_some_and(|b| b > 0));
    }

    #[test]
    fn a_run_dir_that_cannot_be_written_is_refused_naming_it() {
        let err = check_run_dir_writable(Path::new("/proc/space-arm-cannot-exist")).unwrap_err().to_string();
        assert!(err.contains("/proc/space-arm-cannot-exist") && err.contains("writable --out"), "{err}");
        let dir = std::env::temp_dir().join(format!("preflight-{}", std::process::id()));
        check_run_dir_writable(&dir).unwrap();
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "the probe is removed");
        std::fs::remove_dir(&dir).unwrap();
    }
}
