//! Where a launch's wall time went, from its start to its exit: the line a batch user reads to
//! see what is the loop and what is not (docs/performance.md, "Lockstep end to end").

use std::fmt;
use std::time::{Duration, Instant};

/// The launcher's phases, measured on its own clock as they end.
#[derive(Debug)]
pub struct Phases {
    started: Instant,
    /// Validation, planning, the machine baseline and the processes' spawning.
    start: Duration,
    /// From the processes' spawning until every one has exited.
    pairs: Duration,
    /// The slowest pair's loop, as its plant measured it (`loop_wall_s`), s.
    loop_s: Option<f64>,
    /// Reading the records into the summaries, the histograms and the tables.
    summaries: Duration,
    /// Waiting for `run.mcap`'s recorder to finish its file.
    mcap: Duration,
    /// When the last phase ended.
    last: Instant,
}

impl Phases {
    /// Starts the clock.
    pub fn start() -> Self {
        let now = Instant::now();
        Self {
            started: now,
            start: Duration::ZERO,
            pairs: Duration::ZERO,
            loop_s: None,
            summaries: Duration::ZERO,
            mcap: Duration::ZERO,
            last: now,
        }
    }

    fn lap(&mut self) -> Duration {
        let now = Instant::now();
        let lap = now - self.last;
        self.last = now;
        lap
    }

    /// The processes have been spawned.
    pub fn spawned(&mut self) {
        self.start = self.lap();
    }

    /// Every process has exited.
    pub fn exited(&mut self) {
        self.pairs = self.lap();
    }

    /// A pair's summary is made; `loop_s` is its loop's wall time, if it is known.
    pub fn summarized(&mut self, loop_s: Option<f64>) {
        let lap = self.lap();
        self.summaries += lap;
        if let Some(s) = loop_s {
            self.loop_s = Some(self.loop_s.map_or(s, |l| l.max(s)));
        }
    }

    /// A pair's `run.mcap` is finished (or there was none).
    pub fn recorded(&mut self) {
        let lap = self.lap();
        self.mcap += lap;
    }
}

impl fmt::Display for Phases {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = |d: Duration| d.as_secs_f64();
        write!(
            f,
            "{:.3} s from start to exit: start {:.3} s · pair(s) {:.3} s",
            s(self.last - self.started),
            s(self.start),
            s(self.pairs)
        )?;
        if let Some(loop_s) = self.loop_s {
            write!(
                f,
                " (loop {loop_s:.3} s, the processes' start and records {:.3} s)",
                (s(self.pairs) - loop_s).max(0.0)
            )?;
        }
        write!(f, " · summary {:.3} s · run.mcap {:.3} s", s(self.summaries), s(self.mcap))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_phases_add_up_to_the_total_and_the_loop_is_the_slowest_pairs() {
        let mut p = Phases::start();
        p.spawned();
        std::thread::sleep(Duration::from_millis(20));
        p.exited();
        p.summarized(Some(0.004));
        p.summarized(Some(0.010));
        p.summarized(None);
        p.recorded();
        assert_eq!(p.loop_s, Some(0.010));
        assert!(p.pairs >= Duration::from_millis(20));
        let parts = p.start + p.pairs + p.summaries + p.mcap;
        assert_eq!(parts, p.last - p.started);
        let line = p.to_string();
        assert!(line.contains("(loop 0.010 s, the processes' start and records"), "{line}");
        assert!(line.contains("· summary ") && line.ends_with(" s"), "{line}");
    }
}
