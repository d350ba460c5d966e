//! Reading a record file while its process still writes it: the record writer threads append
//! whole rows every 100 ms, so the recorder reads what is there, waits a little at the end of the
//! file, and reads on until the process that writes it has exited (then the file is final).

use std::fs::File;
use std::io::Read;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How long the reader waits at the end of a file before it looks again.
const POLL_INTERVAL: Duration = Duration::from_millis(5);

/// Whether the process that writes some record files has exited, set by the launcher.
#[derive(Debug, Clone, Default)]
pub struct WriterExited(Arc<AtomicBool>);

impl WriterExited {
    /// Says the process has exited: its files will not grow any more.
    pub fn set(&self) {
        self.0.store(true, Ordering::Release);
    }

    fn get(&self) -> bool {
        self.0.load(Ordering::Acquire)
    }
}

/// A record file read as it grows; the end of the file is the end once its writer exited.
pub(super) struct Follow {
    path: PathBuf,
    file: Option<File>,
    exited: WriterExited,
}

impl Follow {
    /// Follows `path`, which may not exist yet (its process may not have created it).
    pub(super) fn new(path: PathBuf, exited: WriterExited) -> Self {
        Self { path, file: None, exited }
    }
}

impl Read for Follow {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        loop {
            // Read the flag before the file: bytes written before the exit are then seen.
            let exited = self.exited.get();
            if self.file.is_none() {
                match File::open(&self.path) {
                    Ok(file) => self.file = Some(file),
                    Err(e) if exited => return Err(e),
                    Err(_) => {}
                }
            }
            if let Some(file) = &mut self.file {
                let n = file.read(buf)?;
                if n > 0 || exited {
                    return Ok(n);
                }
            }
            std::thread::sleep(POLL_INTERVAL);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{BufRead, BufReader, Write};

    #[test]
    fn a_follower_reads_rows_appended_after_it_started_and_ends_once_the_writer_exited() {
        let path = std::env::temp_dir().join(format!("follow-{}.csv", std::process::id()));
        let _ = std::fs::remove_file(&path);
        let exited = WriterExited::default();
        let reader = std::thread::spawn({
            let (path, exited) = (path.clone(), exited.clone());
            move || BufReader::new(Follow::new(path, exited)).lines().map(Result::unwrap).collect::<Vec<_>>()
        });
        // The file does not exist yet when the follower starts; rows come in three writes.
        std::thread::sleep(Duration::from_millis(30));
        let mut file = File::create(&path).unwrap();
        for chunk in ["a,b\n1,2\n", "3,4\n", "5,6\n"] {
            file.write_all(chunk.as_bytes()).unwrap();
            std::thread::sleep(Duration::from_millis(20));
        }
        exited.set();
        assert_eq!(reader.join().unwrap(), ["a,b", "1,2", "3,4", "5,6"]);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_file_never_created_by_a_writer_that_exited_is_not_found() {
        let exited = WriterExited::default();
        exited.set();
        let mut follow = Follow::new(std::env::temp_dir().join("follow-never-created.csv"), exited);
        let err = follow.read(&mut [0; 8]).unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::NotFound);
    }
}
