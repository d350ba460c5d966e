//! Compute time of one control step, PTPPC+TD and traditional PPC, over ≥ 10⁶ calls each.
//!
//! Run: `cargo bench -p bench --bench controller_step`. The timing thread is pinned to the last
//! CPU it may run on, as the pair's controller loop is (unpinned, its migrations fill the tail;
//! it says so where pinning is refused). Each call is timed with two
//! `Instant::now()` reads (the clock's own cost is measured and printed beside the results), and
//! the samples go into an HDR histogram. Input: an S1-like approach of every joint to its
//! set-point (q = q_r (1 − e^(−t/3))), which stays inside both funnels, replayed in 40 s runs.

use bench::histogram::{LatencyHistogram, Percentiles, format_ns};
use bench::step_timing::{pin_to_last_cpu, s1_like_trajectory, time_steps};
use controller::ControllerScenario;
use std::hint::black_box;
use std::time::Instant;

const CALLS: usize = 1_000_000;

fn clock_overhead() -> Percentiles {
    let mut hist = LatencyHistogram::new();
    for _ in 0..CALLS {
        let start = Instant::now();
        hist.record(black_box(start).elapsed().as_nanos() as u64);
    }
    hist.percentiles()
}

fn row(name: &str, p: &Percentiles) {
    println!(
        "{name:<22} {:>9} {:>9} {:>9} {:>9} {:>9}",
        p.count,
        format_ns(p.p50),
        format_ns(p.p99),
        format_ns(p.p9999),
        format_ns(p.max)
    );
}

fn main() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/s1.toml");
    let text = std::fs::read_to_string(root).expect("read scenarios/s1.toml");
    let mut ptppc = ControllerScenario::from_toml_str(&text).expect("valid S1").build().expect("build");
    let ppc_text = text
        .replace("law = \"ptppc\"", "law = \"traditional_ppc\"")
        .replace("[controller.td]", "[controller.traditional_ppc]\ndecay_rate_per_s = 0.25\n\n[controller.td]");
    let mut ppc = ControllerScenario::from_toml_str(&ppc_text).expect("valid PPC").build().expect("build");
    let q = s1_like_trajectory();

    let pinned = pin_to_last_cpu();
    let clock = clock_overhead();
    let (p_ptppc, c1) = time_steps(ptppc.as_mut(), &q, CALLS);
    let (p_ppc, c2) = time_steps(ppc.as_mut(), &q, CALLS);
    assert_eq!(c1 + c2, 0, "the benchmark trajectory must stay inside the funnels");

    let placement = match pinned {
        Some(cpu) => format!("pinned to cpu {cpu}"),
        None => "unpinned: pinning was refused".to_string(),
    };
    println!("controller step compute time ({CALLS} calls each, timer overhead included, {placement})");
    println!("{:<22} {:>9} {:>9} {:>9} {:>9} {:>9}", "", "calls", "p50", "p99", "p99.99", "max");
    row("PTPPC + TD", &p_ptppc);
    row("traditional PPC + TD", &p_ppc);
    row("timer overhead alone", &clock);
    println!(
        "goal: PTPPC+TD p99 <= 400 ns -> {} (p99 = {} ns = {:.2} x goal)",
        if p_ptppc.p99 <= 400 { "met" } else { "NOT met" },
        p_ptppc.p99,
        p_ptppc.p99 as f64 / 400.0
    );
}
