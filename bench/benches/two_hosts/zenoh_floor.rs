//! The floor: a minimal two-process ping-pong on zenoh alone, none of this project's code.
//! Payloads of the contract's sizes (80 bytes out, 88 back), the ping side on absolute 1 ms
//! ticks as the plant is, as `closed_loop/raw_floor.rs` does for iceoryx2. The zenoh setup is the
//! bridge's (`ipc-types/pair-bridge/src/link.rs`): peer mode, explicit endpoints, multicast
//! scouting off, publishers with `express(true)` and `CongestionControl::Block`, FIFO subscribers
//! read with `recv_timeout`, and over `quic/` the same mutual TLS with the same certificates (the
//! ping side with the plant's, the pong side with the controller's). No attachment and no access
//! control: the floor carries the payload alone.

use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

/// 80 bytes, the size of `SensorSample`; word 0 carries the cycle.
const PING_BYTES: usize = 80;
/// 88 bytes, the size of `TorqueCommand`; word 0 echoes the cycle.
const PONG_BYTES: usize = 88;

const PERIOD: Duration = Duration::from_millis(1);
/// The answer must come within this, as the pair's 500 µs deadline.
const DEADLINE: Duration = Duration::from_micros(500);
/// The ping side sleeps until this much before each tick, then spins.
const SPIN_LEAD: Duration = Duration::from_micros(100);

/// Word 0 of the pings that check both directions are matched before the measured cycles.
const HELLO: u64 = u64::MAX - 1;
/// Word 0 of the ping after the measured cycles that tells the pong to leave.
const QUIT: u64 = u64::MAX;

/// Mutual TLS of one side: the folder `bridge certs` wrote, and the side's file stem
/// ("plant" or "controller").
pub type Tls<'a> = Option<(&'a std::path::Path, &'a str)>;

/// A peer-mode session with exactly these endpoints and multicast scouting off, as the bridge's,
/// with mutual TLS where `tls` says.
fn session(listen: &[String], connect: &[String], tls: Tls<'_>) -> zenoh::Session {
    let list = |items: &[String]| {
        let quoted: Vec<String> = items.iter().map(|e| format!("{e:?}")).collect();
        format!("[{}]", quoted.join(","))
    };
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", "\"peer\"").expect("mode");
    config.insert_json5("listen/endpoints", &list(listen)).expect("listen endpoints");
    config.insert_json5("connect/endpoints", &list(connect)).expect("connect endpoints");
    config.insert_json5("scouting/multicast/enabled", "false").expect("scouting");
    if let Some((dir, side)) = tls {
        let file = |name: String| format!("{:?}", dir.join(name).display().to_string());
        for (key, value) in [
            ("root_ca_certificate", file("ca.pem".into())),
            ("listen_certificate", file(format!("{side}.pem"))),
            ("listen_private_key", file(format!("{side}.key"))),
            ("connect_certificate", file(format!("{side}.pem"))),
            ("connect_private_key", file(format!("{side}.key"))),
            ("enable_mtls", "true".into()),
        ] {
            config.insert_json5(&format!("transport/link/tls/{key}"), &value).expect("TLS");
        }
    }
    zenoh::open(config).wait().expect("open the zenoh session")
}

/// A publisher declared as the bridge declares its own.
fn publisher(session: &zenoh::Session, key: String) -> zenoh::pubsub::Publisher<'static> {
    session
        .declare_publisher(key)
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .expect("declare the publisher")
}

/// Word `i` of a payload (0 if it is too short).
fn word(bytes: &[u8], i: usize) -> u64 {
    bytes.get(8 * i..8 * i + 8).map_or(0, |w| u64::from_le_bytes(w.try_into().expect("8 bytes")))
}

/// A payload of `N` bytes with `w0` in word 0.
fn payload<const N: usize>(w0: u64) -> Vec<u8> {
    let mut bytes = vec![0u8; N];
    bytes[..8].copy_from_slice(&w0.to_le_bytes());
    bytes
}

/// The pong process: connects to `endpoint`, answers every ping under `key_base` with its cycle
/// until the quit ping, the ping process's end, or `give_up`.
pub fn pong(endpoint: &str, key_base: &str, give_up: Duration, tls: Tls<'_>) {
    let parent = std::os::unix::process::parent_id();
    let session = session(&[], &[endpoint.to_owned()], tls);
    let publisher = publisher(&session, format!("{key_base}/pong"));
    let subscriber = session.declare_subscriber(format!("{key_base}/ping")).wait().expect("declare the subscriber");
    let give_up = Instant::now() + give_up;
    while Instant::now() < give_up && std::os::unix::process::parent_id() == parent {
        let Some(sample) = subscriber.recv_timeout(Duration::from_millis(100)).ok().flatten() else {
            continue;
        };
        let cycle = word(&sample.payload().to_bytes(), 0);
        if cycle == QUIT {
            break;
        }
        publisher.put(payload::<PONG_BYTES>(cycle)).wait().expect("answer");
    }
    let _ = session.close().wait();
}

/// The measured side of the floor.
pub struct Floor {
    /// Round trips of the answered cycles, ns.
    pub round_trips: Vec<u64>,
    /// Cycles without an answer within [`DEADLINE`].
    pub misses: u64,
}

/// The ping process side: listens on `endpoint`, starts the pong with `spawn_pong`, then sends
/// `cycles` pings at 1 kHz and times each answer.
pub fn ping<C>(
    endpoint: &str,
    key_base: &str,
    cycles: u64,
    tls: Tls<'_>,
    spawn_pong: impl FnOnce() -> C,
) -> (Floor, C) {
    let session = session(&[endpoint.to_owned()], &[], tls);
    let publisher = publisher(&session, format!("{key_base}/ping"));
    let subscriber = session.declare_subscriber(format!("{key_base}/pong")).wait().expect("declare the subscriber");
    let child = spawn_pong();
    // Both directions are matched once a hello is answered; until then puts go nowhere.
    let started = Instant::now();
    'hello: loop {
        assert!(started.elapsed() < Duration::from_secs(30), "the zenoh pong never answered");
        publisher.put(payload::<PING_BYTES>(HELLO)).wait().expect("hello");
        let waited = Instant::now();
        while waited.elapsed() < Duration::from_millis(20) {
            if let Some(sample) = subscriber.recv_timeout(Duration::from_millis(20)).ok().flatten()
                && word(&sample.payload().to_bytes(), 0) == HELLO
            {
                break 'hello;
            }
        }
    }
    // Let late hello answers arrive and drop them before the first tick.
    std::thread::sleep(Duration::from_millis(50));
    while subscriber.try_recv().ok().flatten().is_some() {}

    let mut floor = Floor { round_trips: Vec::with_capacity(cycles as usize), misses: 0 };
    let start = Instant::now() + 10 * PERIOD;
    for k in 0..cycles {
        let tick = start + PERIOD * k as u32;
        if let Some(nap) = tick.checked_duration_since(Instant::now() + SPIN_LEAD) {
            std::thread::sleep(nap);
        }
        while Instant::now() < tick {
            std::hint::spin_loop();
        }
        let out = payload::<PING_BYTES>(k);
        let sent = Instant::now();
        publisher.put(out).wait().expect("ping");
        loop {
            let Some(left) = DEADLINE.checked_sub(sent.elapsed()) else {
                floor.misses += 1;
                break;
            };
            // A late answer of an earlier cycle is skipped, as raw_floor does.
            if let Some(sample) = subscriber.recv_timeout(left).ok().flatten()
                && word(&sample.payload().to_bytes(), 0) == k
            {
                floor.round_trips.push(sent.elapsed().as_nanos() as u64);
                break;
            }
        }
    }
    publisher.put(payload::<PING_BYTES>(QUIT)).wait().expect("quit");
    // The quit ping must leave before the session closes.
    std::thread::sleep(Duration::from_millis(100));
    let _ = session.close().wait();
    (floor, child)
}
