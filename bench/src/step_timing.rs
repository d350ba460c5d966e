//! Timing the control step in a tight loop: the reference the closed-loop benchmark compares the
//! real-time loop's compute time with, and what `controller_step` reports.

use crate::histogram::{LatencyHistogram, Percentiles};
use controller::ControlLaw;
use ipc_types::JOINT_COUNT;
use std::hint::black_box;
use std::time::Instant;

/// Samples per simulated run of the trajectory.
pub const STEPS_PER_RUN: usize = 40_000;
/// Control period, s.
pub const H: f64 = 1e-3;

/// An S1-like approach of every joint to its set-point, q = q_r (1 − e^(−t/3)): it stays inside
/// both funnels, so every step takes the full path.
pub fn s1_like_trajectory() -> Vec<[f64; JOINT_COUNT]> {
    let target = [30.0f64, 30.0, 30.0, 10.0, 30.0, 15.0].map(f64::to_radians);
    (0..STEPS_PER_RUN).map(|k| target.map(|qr| qr * (1.0 - (-(k as f64 * H) / 3.0).exp()))).collect()
}

/// Times `calls` steps of `law` over `q` (restarting at its end), each by two `Instant::now()`
/// reads; returns the percentiles and how many steps reported a funnel clamp.
pub fn time_steps(law: &mut dyn ControlLaw, q: &[[f64; JOINT_COUNT]], calls: usize) -> (Percentiles, u64) {
    let mut hist = LatencyHistogram::new();
    let mut clamps = 0;
    let mut done = 0;
    while done < calls {
        law.reset();
        law.start(0.0, &q[0]).expect("the trajectory starts inside the funnels");
        for (k, qk) in q.iter().enumerate().skip(1) {
            let t = k as f64 * H;
            let start = Instant::now();
            let out = black_box(law.step(black_box(t), black_box(qk)));
            hist.record(start.elapsed().as_nanos() as u64);
            clamps +=
                u64::from(out.status.0 & (controller::status::CLAMP_Q_MASK | controller::status::CLAMP_X_MASK) != 0);
            done += 1;
            if done == calls {
                break;
            }
        }
    }
    (hist.percentiles(), clamps)
}

/// Pins the calling thread to the last CPU it may run on, as the pair's controller loop is pinned
/// (an unpinned thread migrates, and the migrations land in the timing's tail); returns the CPU,
/// or `None` where pinning was refused.
pub fn pin_to_last_cpu() -> Option<usize> {
    use pair_runtime::realtime::{RtRequest, allowed_cpus, apply};
    let cpu = allowed_cpus().last().copied().unwrap_or(0);
    let request = RtRequest { cpu: Some(cpu), ..RtRequest::none() };
    matches!(apply(&request).pinning, Some(Ok(_))).then_some(cpu)
}
