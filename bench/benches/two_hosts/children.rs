//! The benchmark's child processes: each started with the kernel told to send it SIGTERM when
//! the benchmark dies (so none outlives a killed run), and killed on drop if still running.

use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

/// Children started by the benchmark, by name; the ones still running are killed on drop.
#[derive(Default)]
pub struct Children {
    running: Vec<(String, Child)>,
}

impl Children {
    /// Starts `command` as child `name`.
    pub fn spawn(&mut self, name: &str, mut command: Command) -> Result<(), String> {
        bench::child_process::end_with_parent(&mut command);
        let child = command.spawn().map_err(|e| format!("cannot start {name}: {e}"))?;
        self.running.push((name.to_owned(), child));
        Ok(())
    }

    /// Waits up to `timeout` for child `name` to exit; `None` if it is still running (or unknown).
    pub fn wait(&mut self, name: &str, timeout: Duration) -> Option<ExitStatus> {
        let child = &mut self.running.iter_mut().find(|(n, _)| n == name)?.1;
        let until = Instant::now() + timeout;
        loop {
            match child.try_wait() {
                Ok(Some(status)) => return Some(status),
                Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(20)),
                _ => return None,
            }
        }
    }

    /// Waits up to `timeout` for every child, then kills the rest; one line per child that did
    /// not end with success.
    pub fn finish(mut self, timeout: Duration) -> Vec<String> {
        let until = Instant::now() + timeout;
        let names: Vec<String> = self.running.iter().map(|(n, _)| n.clone()).collect();
        let mut problems = Vec::new();
        for name in names {
            match self.wait(&name, until.saturating_duration_since(Instant::now())) {
                Some(status) if status.success() => {}
                Some(status) => problems.push(format!("{name} ended with {status}")),
                None => problems.push(format!("{name} was still running after {timeout:?}; killed")),
            }
        }
        problems
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        for (_, child) in &mut self.running {
            if matches!(child.try_wait(), Ok(None)) {
                let _ = child.kill();
                let _ = child.wait();
            }
        }
    }
}
