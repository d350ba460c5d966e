//! `sweep.lock`: one sweep at a time in a folder.
//!
//! The lock is taken before anything in the folder is written (the plan, the points, the
//! table) and is inherited by every launcher, plant and controller the sweep starts, so it
//! stays taken until the last of them has ended. Its holder writes its pid and start time into
//! the file, so a second sweep can tell a live sweep (refused at once, naming its pid) from the
//! runs of a killed one that are still ending (waited for).

use std::io::{Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How long a sweep waits for the runs of a killed sweep to end before refusing the folder.
pub const LOCK_WAIT: Duration = Duration::from_secs(20);

/// Why a sweep folder's lock could not be taken or handed on.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// The sweep folder could not be created.
    #[error("cannot create the sweep folder {}: {source}", dir.display())]
    CreateFolder {
        /// The sweep folder.
        dir: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// `sweep.lock` could not be opened (or created).
    #[error("cannot open the lock file {}: {source}", path.display())]
    Open {
        /// `sweep.lock`.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A sweep that is still running holds the folder.
    #[error(
        "{} is in use by the sweep with pid {pid}, which is still running; wait for it to end, or give another folder",
        dir.display()
    )]
    InUse {
        /// The sweep folder.
        dir: PathBuf,
        /// The running sweep's pid.
        pid: u32,
    },
    /// The runs of a sweep that ended still hold the folder after the wait.
    #[error(
        "{} is in use by the runs of another sweep that have not ended after {waited_s} s; wait for them or give another folder",
        dir.display()
    )]
    RunsStillEnding {
        /// The sweep folder.
        dir: PathBuf,
        /// How long was waited, s.
        waited_s: u64,
    },
    /// This sweep's pid and start time could not be written into `sweep.lock`.
    #[error("cannot record this sweep in {}: {source}", path.display())]
    Record {
        /// `sweep.lock`.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The lock could not be made inheritable by the processes the sweep starts.
    #[error("cannot let the sweep's runs inherit {}: {source}", path.display())]
    Inherit {
        /// `sweep.lock`.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

/// The taken lock of a sweep folder; released when dropped (and the last child that inherited
/// it has ended).
#[derive(Debug)]
pub struct FolderLock {
    file: std::fs::File,
    path: PathBuf,
}

/// The start time of process `pid` in clock ticks since boot (field 22 of `/proc/<pid>/stat`),
/// or `None` if there is no such process.
fn process_start(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count from its end.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// The sweep that wrote `sweep.lock`, if it is still alive: its pid.
fn live_holder(file: &mut std::fs::File) -> Option<u32> {
    let mut text = String::new();
    file.rewind().ok()?;
    // The file is ours (a pid and a number); read no more than a line's worth of it.
    Read::by_ref(file).take(64).read_to_string(&mut text).ok()?;
    let mut words = text.split_whitespace();
    let pid: u32 = words.next()?.parse().ok()?;
    let start: u64 = words.next()?.parse().ok()?;
    // Same pid and same start time: the very process, not a later one that reused the pid.
    (process_start(pid) == Some(start)).then_some(pid)
}

impl FolderLock {
    /// Takes `dir/sweep.lock`, creating `dir` if needed. A lock held by a live sweep is refused
    /// at once, naming its pid; one held only by the runs of a sweep that was killed is waited
    /// for, up to `wait`.
    pub fn take(dir: &Path, wait: Duration) -> Result<Self, LockError> {
        std::fs::create_dir_all(dir).map_err(|source| LockError::CreateFolder { dir: dir.to_path_buf(), source })?;
        let path = dir.join("sweep.lock");
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|source| LockError::Open { path: path.clone(), source })?;
        let fd = file.as_raw_fd();
        let until = Instant::now() + wait;
        let mut said = false;
        // SAFETY: flock(2) on a descriptor this function owns.
        while unsafe { libc::flock(fd, libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            if let Some(pid) = live_holder(&mut file) {
                return Err(LockError::InUse { dir: dir.to_path_buf(), pid });
            }
            if Instant::now() >= until {
                return Err(LockError::RunsStillEnding { dir: dir.to_path_buf(), waited_s: wait.as_secs() });
            }
            if !said {
                let _ = writeln!(
                    std::io::stderr(),
                    "sweep: {} is in use by the runs of a sweep that ended; waiting up to {} s for them",
                    dir.display(),
                    wait.as_secs()
                );
                said = true;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let me = std::process::id();
        let start = process_start(me).unwrap_or(0);
        let record = |file: &mut std::fs::File| -> std::io::Result<()> {
            file.set_len(0)?;
            file.rewind()?;
            writeln!(file, "{me} {start}")?;
            file.flush()
        };
        record(&mut file).map_err(|source| LockError::Record { path: path.clone(), source })?;
        Ok(Self { file, path })
    }

    /// Lets the processes the sweep starts inherit the lock (it is closed on exec otherwise),
    /// so that it stays taken while any of them runs.
    pub fn inherit(&self) -> Result<(), LockError> {
        let fd = self.file.as_raw_fd();
        // SAFETY: fcntl(2) on a descriptor this lock owns.
        let ok = unsafe {
            let flags = libc::fcntl(fd, libc::F_GETFD);
            flags >= 0 && libc::fcntl(fd, libc::F_SETFD, flags & !libc::FD_CLOEXEC) == 0
        };
        if ok {
            Ok(())
        } else {
            Err(LockError::Inherit { path: self.path.clone(), source: std::io::Error::last_os_error() })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_a_stale_record_is_not() {
        let me = std::process::id();
        let start = process_start(me).expect("/proc/self/stat");
        let dir = std::env::temp_dir().join(format!("sweep-lock-unit-{me}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sweep.lock");
        let open = || std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path);
        std::fs::write(&path, format!("{me} {start}\n")).unwrap();
        assert_eq!(live_holder(&mut open().unwrap()), Some(me));
        // The same pid with another start time is a process that reused the pid.
        std::fs::write(&path, format!("{me} {}\n", start + 1)).unwrap();
        assert_eq!(live_holder(&mut open().unwrap()), None);
        std::fs::write(&path, "").unwrap();
        assert_eq!(live_holder(&mut open().unwrap()), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
