//! Fuzz target: the PTPPC step on arbitrary `f64` input.
//!
//! Bytes 0–2 choose the torque limit, the TD sub-steps and the reference; the law starts on a valid
//! first sample (t0 = 0, on its reference). Then every 57 bytes are one sample: a mode byte and
//! seven 8-byte values (t, q1..q6). Bit 0 of the mode makes t the raw bit pattern, else
//! t_prev + (value as i64) · 1e-2 / 2^63 (forward, repeated or back); bit i (1–6) makes q_i the raw
//! bit pattern, else q_ref,i + (value as i64) · 1.5 / 2^63. Every answer is checked against the
//! model (`StepChecker`): finite torques within the limit, the exact safe output for a non-finite or
//! out-of-order sample, and a rejected sample changing nothing.

#![no_main]

use controller::{Ptppc, Reference};
use libfuzzer_sys::fuzz_target;
use space_arm_fuzz::{StepChecker, f64_at, s1_params, u64_at};

const SAMPLE_BYTES: usize = 1 + 7 * 8;

fuzz_target!(|data: &[u8]| {
    if data.len() < 3 {
        return;
    }
    let (config, samples) = data.split_at(3);
    let limit = [match config[0] % 4 {
        0 => 100.0,
        1 => 1e-9,
        2 => 1e300,
        _ => 0.01 + f64::from(config[0]),
    }; 6];
    let substeps = 1 + u32::from(config[1] % 3);
    let reference = if config[2] % 2 == 0 {
        Reference::SetPoint { q_rad: [0.5, -0.3, 0.2, 0.1, -0.5, 0.25] }
    } else {
        Reference::paper_eq51()
    };
    let law = Ptppc::new(s1_params(limit, substeps), reference).expect("valid parameters");
    let (q0, _) = reference.at(0.0);
    let mut checker = StepChecker::start(law, limit, 0.0, &q0);
    for chunk in samples.chunks(SAMPLE_BYTES) {
        let mode = chunk[0];
        let value = |i: usize| -> &[u8] { chunk.get(1 + 8 * i..).map_or(&[], |rest| &rest[..rest.len().min(8)]) };
        let scaled = |i: usize, scale: f64| (u64_at(value(i)) as i64) as f64 * (scale / 9.223_372_036_854_776e18);
        let t_prev = checker.t_prev();
        let t = if mode & 1 != 0 { f64_at(value(0)) } else { t_prev + scaled(0, 1e-2) };
        let (q_ref, _) = reference.at(if t.is_finite() { t } else { t_prev });
        let q: [f64; 6] = std::array::from_fn(|j| {
            if mode & (2 << j) != 0 { f64_at(value(j + 1)) } else { q_ref[j] + scaled(j + 1, 1.5) }
        });
        checker.step(t, &q);
    }
});
