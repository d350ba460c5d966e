//! Stretches of a run in which the arm was not controlled: the torque the plant applied was not
//! a control law's output but zero torque (the controller's safe output for samples it rejected,
//! or the plant's own zero torque while the controller was stalled).
//!
//! A deadline miss holds the previous torque: it stays controlled if that torque was the law's.
//! The cycles before the controller's first answer are the start-up, not a loss of control: the
//! plant holds zero torque until the law has started.

use crate::run_folder::{Columns, NoColumnError};
use ipc_types::status;
use serde::{Deserialize, Serialize};

/// Where a run was not controlled, from its `timing.csv`.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct ControlLoss {
    /// Cycles after the start-up whose applied torque was zero torque instead of a law's output.
    pub cycles: u64,
    /// The same, s of simulated time.
    pub seconds: f64,
    /// Separate stretches of such cycles.
    pub stretches: u64,
    /// Cycles of the longest stretch.
    pub longest_cycles: u64,
    /// Simulated time at which the longest stretch began, s.
    pub longest_from_s: f64,
    /// Simulated time at which it ended (the start of its last cycle's step + one period), s.
    pub longest_to_s: f64,
    /// Of the uncontrolled cycles, those with zero torque because the controller was stalled
    /// (alive but silent past the stall timeout).
    pub stalled_cycles: u64,
    /// Of the uncontrolled cycles, those whose command was the controller's safe output (it
    /// rejected the sample: out of order, not finite, or not yet re-synchronised after a pause).
    pub safe_output_cycles: u64,
}

impl ControlLoss {
    /// Whether control was lost at all.
    pub fn any(&self) -> bool {
        self.cycles > 0
    }
}

impl std::fmt::Display for ControlLoss {
    /// "control lost for 1.503 s: 1503 cycles at zero torque (1001 stalled, 2 rejected samples) in
    /// 1 stretch, the longest from t = 2.497 s to 4.000 s".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "control lost for {:.3} s: {} cycles at zero torque ({} while the controller was stalled, {} answered with its safe output) in {} stretch{}, the longest from t = {:.3} s to {:.3} s",
            self.seconds,
            self.cycles,
            self.stalled_cycles,
            self.safe_output_cycles,
            self.stretches,
            if self.stretches == 1 { "" } else { "es" },
            self.longest_from_s,
            self.longest_to_s
        )
    }
}

/// The control loss of a run from its `timing.csv` columns (`status`, `missed`, `rejected`,
/// `stalled`; `rejected` may be missing, as in an older file), with the control period `period_s`.
/// Cycle k's step starts at t = k·period. The error names a column the file lacks.
pub fn control_loss(timing: &Columns, period_s: f64) -> Result<ControlLoss, NoColumnError> {
    let (cmd_status, missed, stalled) = (timing.column("status")?, timing.column("missed")?, timing.column("stalled")?);
    let rejected = timing.column("rejected").unwrap_or_else(|_| vec![0.0; timing.len()]);
    let mut loss = ControlLoss::default();
    // Whether the torque held from the last applied command was a law's output; `None` until the
    // controller first answered (the start-up).
    let mut law_torque: Option<bool> = None;
    let mut stretch: Option<(usize, u64)> = None;
    let close = |stretch: &mut Option<(usize, u64)>, loss: &mut ControlLoss| {
        if let Some((from, n)) = stretch.take() {
            loss.stretches += 1;
            if n > loss.longest_cycles {
                loss.longest_cycles = n;
                loss.longest_from_s = from as f64 * period_s;
                loss.longest_to_s = (from as u64 + n) as f64 * period_s;
            }
        }
    };
    for k in 0..timing.len() {
        let controlled = if stalled[k] != 0.0 {
            loss.stalled_cycles += 1;
            law_torque = Some(false);
            false
        } else if missed[k] != 0.0 || rejected[k] != 0.0 {
            match law_torque {
                Some(held) => held,
                None => continue,
            }
        } else {
            let law_output = (cmd_status[k] as u32) & status::REJECTED_MASK == 0;
            if !law_output && law_torque.is_some() {
                loss.safe_output_cycles += 1;
            }
            if law_torque.is_none() && !law_output {
                continue;
            }
            law_torque = Some(law_output);
            law_output
        };
        if controlled {
            close(&mut stretch, &mut loss);
        } else {
            loss.cycles += 1;
            stretch = Some(stretch.map_or((k, 1), |(from, n)| (from, n + 1)));
        }
    }
    close(&mut stretch, &mut loss);
    loss.seconds = loss.cycles as f64 * period_s;
    Ok(loss)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A timing table of (status, missed, stalled) rows.
    fn timing(rows: &[(u32, bool, bool)]) -> Columns {
        let mut text = String::from("status,missed,rejected,stalled\n");
        for (s, m, st) in rows {
            text.push_str(&format!("{s},{},0,{}\n", u8::from(*m), u8::from(*st)));
        }
        // Tests run in parallel: every table gets a file of its own.
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("control-loss-{}-{n}.csv", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let columns = Columns::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        columns
    }

    const OK: (u32, bool, bool) = (0, false, false);
    const MISS: (u32, bool, bool) = (status::DEADLINE_MISSED, true, false);
    const STALL: (u32, bool, bool) = (status::DEADLINE_MISSED, true, true);
    const SAFE: (u32, bool, bool) = (status::REJECTED_OUT_OF_ORDER, false, false);

    #[test]
    fn a_run_of_law_outputs_and_held_misses_lost_no_control() {
        let loss = control_loss(&timing(&[MISS, MISS, OK, OK, MISS, OK]), 0.001).unwrap();
        assert!(!loss.any(), "{loss:?}");
        assert_eq!(loss.stretches, 0);
    }

    #[test]
    fn a_stall_and_the_safe_outputs_after_it_are_one_stretch_of_lost_control() {
        let rows = [OK, MISS, STALL, STALL, STALL, SAFE, SAFE, OK, OK];
        let loss = control_loss(&timing(&rows), 0.001).unwrap();
        assert_eq!((loss.cycles, loss.stretches, loss.longest_cycles), (5, 1, 5));
        assert_eq!((loss.stalled_cycles, loss.safe_output_cycles), (3, 2));
        assert!((loss.longest_from_s - 0.002).abs() < 1e-12 && (loss.longest_to_s - 0.007).abs() < 1e-12);
        assert!((loss.seconds - 0.005).abs() < 1e-12);
    }

    #[test]
    fn a_miss_after_a_safe_output_holds_zero_torque_and_stays_uncontrolled() {
        let loss = control_loss(&timing(&[OK, SAFE, MISS, MISS, OK, SAFE]), 0.001).unwrap();
        assert_eq!((loss.cycles, loss.stretches, loss.longest_cycles), (4, 2, 3));
        assert!(loss.to_string().starts_with("control lost for 0.004 s: 4 cycles"), "{loss}");
    }
}
