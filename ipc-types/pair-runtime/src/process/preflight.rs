//! Checks a pair process makes before anything starts, so that a run that cannot keep its
//! records is refused at once rather than failing at its end: the run folder must be writable,
//! and the record buffers must fit in the memory the machine has available.

use std::path::Path;

/// Creates `dir` if needed and proves it writable by creating and removing a probe file.
pub fn check_run_dir_writable(dir: &Path) -> Result<(), String> {
    let fail =
        |what: &str, e: std::io::Error| format!("run folder {} {what}: {e}; give a writable --run-dir", dir.display());
    std::fs::create_dir_all(dir).map_err(|e| fail("cannot be created", e))?;
    let probe = dir.join(format!(".write-check-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| fail("is not writable", e))?;
    std::fs::remove_file(&probe).map_err(|e| fail("is not writable", e))
}

/// `MemAvailable` of `/proc/meminfo`, bytes (`None` where it cannot be read).
pub fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kib| kib * 1024)
}

/// Refuses buffers of `needed_bytes` (for `what`) that exceed the memory available now.
pub fn check_buffers_fit(needed_bytes: u64, what: &str) -> Result<(), String> {
    buffers_fit(needed_bytes, available_memory_bytes(), what)
}

fn buffers_fit(needed_bytes: u64, available: Option<u64>, what: &str) -> Result<(), String> {
    match available {
        Some(available) if needed_bytes > available => Err(format!(
            "{what}: {:.2} GB of preallocated buffers are needed, but only {:.2} GB of memory is \
             available; shorten the run (--duration-s) or run fewer pairs",
            needed_bytes as f64 / 1e9,
            available as f64 / 1e9
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_beyond_the_available_memory_are_refused_with_both_sizes() {
        let err = buffers_fit(37_000_000_000, Some(22_000_000_000), "86400000 cycles").unwrap_err();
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
        let err = check_run_dir_writable(Path::new("/proc/space-arm-cannot-exist")).unwrap_err();
        assert!(err.contains("/proc/space-arm-cannot-exist") && err.contains("writable --run-dir"), "{err}");
        let dir = std::env::temp_dir().join(format!("preflight-{}", std::process::id()));
        check_run_dir_writable(&dir).unwrap();
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "the probe is removed");
        std::fs::remove_dir(&dir).unwrap();
    }
}
