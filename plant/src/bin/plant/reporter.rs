//! The loop's voice: a normal-priority thread that reads atomics the loop updates and does all
//! the printing, so the 1 kHz loop itself never blocks on I/O. Once a second it also looks for
//! strangers on the pair's services ([`StrangerWatch`]) and warns of each one it sees.
//!
//! Deadline misses are reported the way ros2_control reports overruns: at most one line a
//! second, with the last missed cycle and the count since the previous line. With `--progress`
//! it also prints `progress <cycle> <total>` on stdout every 100 ms for the launcher.

use pair_runtime::transport::{Stranger, StrangerWatch};
use std::io::Write;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often the reporter looks at the loop's counters (and prints progress).
const TICK: Duration = Duration::from_millis(100);

/// Counters shared between the loop (writer) and the reporter (reader).
#[derive(Debug, Default)]
pub struct LoopSignals {
    /// Cycles completed.
    pub cycles_done: AtomicU64,
    /// Deadline misses so far.
    pub misses: AtomicU64,
    /// Cycle of the latest miss.
    pub last_miss_cycle: AtomicU64,
    /// Of the misses, those in cycles on which the plant itself woke later than the deadline.
    pub misses_plant_late: AtomicU64,
    /// Set when the loop has ended.
    pub finished: AtomicBool,
    /// Set by the loop when the controller stalled (alive, silent past the stall timeout).
    pub stall_began: AtomicBool,
    /// Set by the loop when a stalled controller answered again.
    pub stall_ended: AtomicBool,
    /// Cycles whose applied command was the controller's safe output (zero torque for a sample
    /// it rejected), and the latest such cycle.
    pub safe_outputs: AtomicU64,
    /// Cycle of the latest safe output.
    pub last_safe_output_cycle: AtomicU64,
}

impl LoopSignals {
    /// Records a miss at `cycle`, on which the plant itself woke late if `plant_late`.
    /// Real-time safe: relaxed atomic stores.
    #[inline]
    pub fn note_miss(&self, cycle: u64, plant_late: bool) {
        self.last_miss_cycle.store(cycle, Ordering::Relaxed);
        self.misses.fetch_add(1, Ordering::Relaxed);
        if plant_late {
            self.misses_plant_late.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Records that the command applied at `cycle` was the controller's safe output. Real-time
    /// safe: two relaxed atomic stores.
    #[inline]
    pub fn note_safe_output(&self, cycle: u64) {
        self.last_safe_output_cycle.store(cycle, Ordering::Relaxed);
        self.safe_outputs.fetch_add(1, Ordering::Relaxed);
    }
}

/// Waits 100 ms, or less once the loop has ended and unparked this thread: the plant waits for
/// its reporter before it writes its stats and exits, and a whole tick would be up to 100 ms
/// that every run waits for nothing.
fn wait_for_tick_or_end(signals: &LoopSignals) {
    let tick_ends = Instant::now() + TICK;
    while !signals.finished.load(Ordering::Relaxed) {
        let now = Instant::now();
        if now >= tick_ends {
            return;
        }
        // Woken early by `unpark` at the loop's end (or spuriously: the loop re-checks).
        std::thread::park_timeout(tick_ends - now);
    }
}

/// Starts the reporter thread for pair `pair`; it returns the strangers it saw. Unpark its
/// thread once `signals.finished` is set, so that it ends without finishing its tick.
pub fn spawn(
    pair: String,
    total_cycles: u64,
    progress: bool,
    signals: Arc<LoopSignals>,
    mut watch: StrangerWatch,
) -> JoinHandle<Vec<Stranger>> {
    std::thread::Builder::new()
        .name("plant-reporter".into())
        .spawn(move || {
            // Started by the loop thread, it would inherit its SCHED_FIFO priority.
            pair_runtime::realtime::run_in_background();
            let mut reported_misses = 0;
            let mut reported_plant_late = 0;
            let mut reported_safe_outputs = 0;
            let mut ticks = 0u64;
            loop {
                let finished = signals.finished.load(Ordering::Relaxed);
                if progress {
                    let done = signals.cycles_done.load(Ordering::Relaxed);
                    let mut out = std::io::stdout().lock();
                    let _ = writeln!(out, "progress {done} {total_cycles}");
                    let _ = out.flush();
                }
                if signals.stall_began.swap(false, Ordering::Relaxed) {
                    pair_runtime::console_line!(
                        "plant {pair}: controller stalled: its process is alive but has not answered past the stall timeout; applying zero torque until it answers"
                    );
                }
                if signals.stall_ended.swap(false, Ordering::Relaxed) {
                    pair_runtime::console_line!("plant {pair}: the stalled controller answers again; applying its torques");
                }
                if ticks.is_multiple_of(10) || finished {
                    for stranger in watch.scan() {
                        pair_runtime::console_line!(
                            "plant {pair}: warning: a process that is not this pair's opened its services: {stranger}; it cannot publish into them (one publisher per direction), but it can read the samples"
                        );
                    }
                    let misses = signals.misses.load(Ordering::Relaxed);
                    if misses > reported_misses {
                        // The plant knows its own lateness; the controller's side of each miss
                        // is in its records, and the launcher's summary names every cause.
                        let plant_late = signals.misses_plant_late.load(Ordering::Relaxed);
                        let own = if plant_late > reported_plant_late {
                            format!("; in {} of them the plant itself woke late", plant_late - reported_plant_late)
                        } else {
                            String::new()
                        };
                        pair_runtime::console_line!(
                            "plant {pair}: no torque by the deadline at cycle {} ({} misses since the last report, {misses} in all{own}; the summary names each one's cause)",
                            signals.last_miss_cycle.load(Ordering::Relaxed),
                            misses - reported_misses
                        );
                        reported_misses = misses;
                        reported_plant_late = plant_late;
                    }
                    let safe_outputs = signals.safe_outputs.load(Ordering::Relaxed);
                    if safe_outputs > reported_safe_outputs {
                        pair_runtime::console_line!(
                            "plant {pair}: warning: the controller answered with its safe output (zero torque: it rejected the sample), last at cycle {} ({} cycles since the last report, {safe_outputs} in all); the arm is not controlled in those cycles",
                            signals.last_safe_output_cycle.load(Ordering::Relaxed),
                            safe_outputs - reported_safe_outputs
                        );
                        reported_safe_outputs = safe_outputs;
                    }
                }
                if finished {
                    return watch.seen().to_vec();
                }
                ticks += 1;
                wait_for_tick_or_end(&signals);
            }
        })
        .expect("spawn the reporter thread")
}
