//! What an iceoryx2 event notification costs the sender, with the listener spinning and with it
//! asleep in the kernel: the figure behind the plant's order "publish, poll briefly for the
//! answer, then notify" (its figures: docs/performance.md, "Where the microseconds go").
//!
//! Run: `cargo bench -p bench --bench notify_cost`. Per case the sender publishes an 80-byte
//! sample and notifies, once per millisecond, 3000 times, timing the publish and the notify apart.

use iceoryx2::prelude::*;
use std::time::{Duration, Instant};

const SENDS: usize = 3000;

/// The listener process: spins on its subscriber, or sleeps on the event, for 10 s.
fn listen(base: &str, sleep: bool) {
    let node = NodeBuilder::new().create::<ipc::Service>().expect("node");
    let name = |s: &str| ServiceName::new(&format!("{base}/{s}")).expect("service name");
    let event = node.service_builder(&name("event")).event().open_or_create().expect("event service");
    let data = node.service_builder(&name("data")).publish_subscribe::<[u64; 10]>().open_or_create().expect("service");
    let listener = event.listener_builder().create().expect("listener");
    let subscriber = data.subscriber_builder().create().expect("subscriber");
    let end = Instant::now() + Duration::from_secs(10);
    while Instant::now() < end {
        if sleep {
            let _ = listener.timed_wait(|_| {}, Duration::from_millis(100));
        } else {
            let _ = std::hint::black_box(subscriber.receive().expect("receive"));
        }
    }
}

fn median_and_p90(mut v: Vec<u64>) -> (u64, u64) {
    v.sort_unstable();
    (v[v.len() / 2], v[v.len() * 9 / 10])
}

fn main() {
    set_log_level(LogLevel::Error);
    let args: Vec<String> = std::env::args().collect();
    if let [_, role, base, mode] = args.as_slice()
        && role == "--listen"
    {
        return listen(base, mode == "sleep");
    }
    let node = NodeBuilder::new().create::<ipc::Service>().expect("node");
    println!("iceoryx2 publish and notify cost to the sender, {SENDS} sends at 1 kHz per case");
    for mode in ["spin", "sleep"] {
        let base = format!("space_arm_bench/notify-{}-{mode}", std::process::id());
        let mut child = std::process::Command::new(std::env::current_exe().expect("self"))
            .args(["--listen", &base, mode])
            .spawn()
            .expect("spawn");
        let name = |s: &str| ServiceName::new(&format!("{base}/{s}")).expect("service name");
        let event = node.service_builder(&name("event")).event().open_or_create().expect("event service");
        let data =
            node.service_builder(&name("data")).publish_subscribe::<[u64; 10]>().open_or_create().expect("service");
        let notifier = event.notifier_builder().create().expect("notifier");
        let publisher = data.publisher_builder().create().expect("publisher");
        std::thread::sleep(Duration::from_millis(500));
        let (mut publish, mut notify) = (Vec::with_capacity(SENDS), Vec::with_capacity(SENDS));
        for _ in 0..SENDS {
            let t0 = Instant::now();
            publisher.loan_uninit().expect("loan").write_payload([0u64; 10]).send().expect("send");
            let t1 = Instant::now();
            notifier.notify().expect("notify");
            publish.push((t1 - t0).as_nanos() as u64);
            notify.push(t1.elapsed().as_nanos() as u64);
            std::thread::sleep(Duration::from_millis(1));
        }
        let ((p50, p90), (n50, n90)) = (median_and_p90(publish), median_and_p90(notify));
        println!("  listener {mode:<5}: publish p50 {p50} ns, p90 {p90} ns; notify p50 {n50} ns, p90 {n90} ns");
        let _ = child.kill();
        let _ = child.wait();
    }
}
