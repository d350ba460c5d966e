//! The live stream: a normal-priority thread that sends a decimated copy of a process's records
//! as JSON datagrams while the run goes on, in the shape PlotJuggler's "UDP server" JSON source
//! reads (one flat object of numeric fields with a `timestamp` field, in seconds).
//!
//! It reads the records the loop has already published to its preallocated log
//! ([`crate::records::RecordSource`], lock-free), so the loop never waits for it, and it sends on
//! a non-blocking UDP socket, so a slow or absent receiver costs nothing but dropped datagrams
//! (counted). A datagram never exceeds [`MAX_DATAGRAM_BYTES`]: a record with more fields is sent
//! as several datagrams with the same timestamp. Non-finite values are left out (JSON has no
//! NaN or infinity).

use std::net::{IpAddr, SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;
use thiserror::Error;

/// The largest datagram sent, bytes.
pub const MAX_DATAGRAM_BYTES: usize = 2048;

/// How often the sender looks for new records.
const POLL_INTERVAL: Duration = Duration::from_millis(10);

/// The highest rate allowed, Hz of simulated time.
pub const MAX_RATE_HZ: f64 = 1000.0;

/// `--live udp://HOST:PORT` and `--live-rate-hz`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct LiveArgs {
    /// Stream a decimated copy of the records while the run goes on, as JSON datagrams
    /// (PlotJuggler's UDP JSON source) to udp://HOST:PORT. Off by default.
    #[arg(long, value_name = "udp://HOST:PORT")]
    pub live: Option<String>,
    /// Records per second of simulated time in the live stream (0 < rate ≤ 1000; at most one
    /// per cycle).
    #[arg(long, default_value_t = 100.0, value_name = "HZ")]
    pub live_rate_hz: f64,
}

impl Default for LiveArgs {
    fn default() -> Self {
        Self { live: None, live_rate_hz: 100.0 }
    }
}

/// Where and how often to stream, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveTarget {
    /// The receiver.
    pub address: SocketAddr,
    /// Records per second of simulated time.
    pub rate_hz: f64,
}

impl LiveArgs {
    /// The target, or `None` when the stream is off; an error says what was wrong and what is
    /// allowed.
    pub fn validate(&self) -> Result<Option<LiveTarget>, LiveTargetError> {
        let Some(url) = &self.live else { return Ok(None) };
        if !(self.live_rate_hz > 0.0 && self.live_rate_hz <= MAX_RATE_HZ) {
            return Err(LiveTargetError::RateOutOfRange { rate_hz: self.live_rate_hz });
        }
        let host_port = url.strip_prefix("udp://").ok_or_else(|| LiveTargetError::NotUdp { url: url.clone() })?;
        let address = host_port
            .to_socket_addrs()
            .map_err(|source| LiveTargetError::Unresolved {
                url: url.clone(),
                host_port: host_port.to_owned(),
                source,
            })?
            .next()
            .ok_or_else(|| LiveTargetError::NoAddress { url: url.clone(), host_port: host_port.to_owned() })?;
        check_unicast(address).map_err(|reason| LiveTargetError::NotOneReceiver { url: url.clone(), reason })?;
        Ok(Some(LiveTarget { address, rate_hz: self.live_rate_hz }))
    }
}

/// What a live target may be, for error messages.
const ALLOWED_TARGET: &str =
    "allowed udp://HOST:PORT with HOST one receiver's (unicast) address and PORT 1 to 65535, e.g. udp://127.0.0.1:9870";

/// Why `--live` or `--live-rate-hz` was refused ([`LiveArgs::validate`]).
#[derive(Debug, Error)]
pub enum LiveTargetError {
    /// `--live-rate-hz` is not in (0, [`MAX_RATE_HZ`]].
    #[error("--live-rate-hz {rate_hz} is out of range: allowed 0 < rate <= {MAX_RATE_HZ}")]
    RateOutOfRange {
        /// The rate given, Hz.
        rate_hz: f64,
    },
    /// `--live` does not start with `udp://`.
    #[error("--live {url:?} is not a UDP address: allowed udp://HOST:PORT, e.g. udp://127.0.0.1:9870")]
    NotUdp {
        /// The target given.
        url: String,
    },
    /// `HOST:PORT` could not be resolved.
    #[error("--live {url:?}: cannot resolve {host_port:?}: {source}; allowed udp://HOST:PORT")]
    Unresolved {
        /// The target given.
        url: String,
        /// Its `HOST:PORT` part.
        host_port: String,
        /// The resolver's reason.
        #[source]
        source: std::io::Error,
    },
    /// `HOST:PORT` resolved to no address.
    #[error("--live {url:?}: {host_port:?} resolves to no address")]
    NoAddress {
        /// The target given.
        url: String,
        /// Its `HOST:PORT` part.
        host_port: String,
    },
    /// The address is not one receiver the stream can reach.
    #[error("--live {url:?}: {reason}; {ALLOWED_TARGET}")]
    NotOneReceiver {
        /// The target given.
        url: String,
        /// What the address is instead.
        #[source]
        reason: NotOneReceiver,
    },
}

/// Why a resolved live address is not one receiver the stream can reach.
#[derive(Debug, Error)]
pub enum NotOneReceiver {
    /// Port 0: no receiver listens there, so every datagram is refused.
    #[error("port 0 of {0} is no receiver's port")]
    PortZero(IpAddr),
    /// A multicast address (the sender sets no multicast route).
    #[error("{0} is a multicast address")]
    Multicast(IpAddr),
    /// The unspecified address (`0.0.0.0`, `::`).
    #[error("{0} names no host")]
    Unspecified(IpAddr),
    /// The limited broadcast address `255.255.255.255` (the sender has no `SO_BROADCAST`).
    #[error("{0} is the broadcast address")]
    Broadcast(IpAddr),
    /// A subnet's broadcast address: the kernel refused to connect to it (`EACCES`).
    #[error("{ip} is a broadcast address ({source})")]
    SubnetBroadcast {
        /// The address.
        ip: IpAddr,
        /// The kernel's refusal.
        #[source]
        source: std::io::Error,
    },
    /// No UDP socket to the address could be opened.
    #[error("cannot open a UDP socket to {address}: {source}")]
    NoSocket {
        /// The address.
        address: SocketAddr,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

/// Whether `address` is one receiver the processes' sender can reach: not port 0 (no receiver
/// listens there: every datagram is refused), not a broadcast, multicast or unspecified address
/// (the sender has no `SO_BROADCAST` and sets no multicast route, so both processes would fail
/// to open their stream after the launcher had started them).
fn check_unicast(address: SocketAddr) -> Result<(), NotOneReceiver> {
    let ip = address.ip();
    if address.port() == 0 {
        return Err(NotOneReceiver::PortZero(ip));
    }
    if ip.is_multicast() {
        return Err(NotOneReceiver::Multicast(ip));
    }
    if ip.is_unspecified() {
        return Err(NotOneReceiver::Unspecified(ip));
    }
    if let IpAddr::V4(v4) = ip
        && v4.is_broadcast()
    {
        return Err(NotOneReceiver::Broadcast(ip));
    }
    // A subnet's broadcast address (e.g. 192.168.1.255) is known only to the routing table: the
    // kernel refuses to connect a socket without SO_BROADCAST to it (EACCES). The same socket
    // the stream would open, so every other reason it would fail is caught here too.
    connected_socket(address).map(drop).map_err(|source| match source.kind() {
        std::io::ErrorKind::PermissionDenied => NotOneReceiver::SubnetBroadcast { ip, source },
        _ => NotOneReceiver::NoSocket { address, source },
    })
}

/// A UDP socket bound to an ephemeral port and connected to `address` (no datagram is sent).
fn connected_socket(address: SocketAddr) -> std::io::Result<UdpSocket> {
    let local: SocketAddr = if address.is_ipv4() { ([0, 0, 0, 0], 0).into() } else { ([0u16; 8], 0).into() };
    let socket = UdpSocket::bind(local)?;
    socket.connect(address)?;
    Ok(socket)
}

/// Records a live stream can send: the number published so far, and the fields of those the
/// stream's decimation keeps.
pub trait LiveSource: Send + 'static {
    /// Records published so far (they never change afterwards).
    fn published(&self) -> usize;
    /// `None` if record `index` is decimated away; otherwise its timestamp, s, with its fields
    /// given to `field` one `(name, value)` at a time. Names are plain JSON keys (no quoting
    /// needed).
    fn fields(&self, index: usize, field: &mut dyn FnMut(&str, f64)) -> Option<f64>;
}

/// What a live stream did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LiveReport {
    /// Datagrams sent.
    pub sent: u64,
    /// Datagrams the socket refused (no receiver, a full buffer).
    pub failed: u64,
}

/// Why a live stream could not start ([`LiveStream::start`]).
#[derive(Debug, Error)]
#[error("--live {address}: cannot open a UDP socket: {source}")]
pub struct LiveStartError {
    /// The target.
    pub address: SocketAddr,
    /// Why the socket (or the sender thread) could not be made.
    #[source]
    pub source: std::io::Error,
}

/// A running live stream.
pub struct LiveStream {
    finish: Arc<AtomicBool>,
    thread: JoinHandle<LiveReport>,
}

impl LiveStream {
    /// Starts sending the records `source` keeps to `target`. Fails only if no socket (or no
    /// sender thread) can be made, with an error naming the target.
    pub fn start(source: impl LiveSource, target: LiveTarget) -> Result<Self, LiveStartError> {
        let fail = |source| LiveStartError { address: target.address, source };
        let socket = connected_socket(target.address).map_err(fail)?;
        socket.set_nonblocking(true).map_err(fail)?;
        let finish = Arc::new(AtomicBool::new(false));
        let thread = {
            let finish = finish.clone();
            std::thread::Builder::new()
                .name("live-stream".into())
                .spawn(move || {
                    crate::realtime::run_in_background();
                    send_loop(&source, &socket, &finish)
                })
                .map_err(fail)?
        };
        Ok(Self { finish, thread })
    }

    /// Sends what is left and stops.
    pub fn finish(self) -> LiveReport {
        self.finish.store(true, Ordering::Release);
        self.thread.thread().unpark();
        self.thread.join().unwrap_or_default()
    }
}

/// Keeps one record per 1/`rate_hz` of simulated time: the first whose time reaches the next
/// multiple of 1/rate. The plant and the controller keep the same cycles this way without
/// knowing the period (a tolerance of 1e-6 of a slot absorbs the rounding of k·h).
#[derive(Debug)]
pub struct TimeDecimator {
    rate_hz: f64,
    last_slot: std::cell::Cell<Option<i64>>,
}

impl TimeDecimator {
    /// One record per 1/`rate_hz` s.
    pub fn new(rate_hz: f64) -> Self {
        Self { rate_hz, last_slot: std::cell::Cell::new(None) }
    }

    /// Whether the record at time `t_s` (records come in time order) is kept.
    pub fn keep(&self, t_s: f64) -> bool {
        let slot = (t_s * self.rate_hz + 1e-6).floor() as i64;
        if self.last_slot.get().is_some_and(|last| slot <= last) {
            return false;
        }
        self.last_slot.set(Some(slot));
        true
    }
}

fn send_loop(source: &impl LiveSource, socket: &UdpSocket, finish: &AtomicBool) -> LiveReport {
    let mut report = LiveReport::default();
    let mut next = 0;
    let mut datagram = String::with_capacity(MAX_DATAGRAM_BYTES);
    loop {
        let finishing = finish.load(Ordering::Acquire);
        let published = source.published();
        while next < published {
            send_record(source, next, socket, &mut datagram, &mut report);
            next += 1;
        }
        if finishing {
            return report;
        }
        std::thread::park_timeout(POLL_INTERVAL);
    }
}

/// Sends record `index` as one datagram, or several when its fields do not fit in one.
fn send_record(
    source: &impl LiveSource,
    index: usize,
    socket: &UdpSocket,
    datagram: &mut String,
    report: &mut LiveReport,
) {
    use std::fmt::Write;
    let mut fields: Vec<(String, f64)> = Vec::new();
    let kept = source.fields(index, &mut |name, value| {
        if value.is_finite() {
            fields.push((name.to_owned(), value));
        }
    });
    let Some(timestamp) = kept else { return };
    let send = |text: &str, report: &mut LiveReport| match socket.send(text.as_bytes()) {
        Ok(_) => report.sent += 1,
        Err(_) => report.failed += 1,
    };
    let open = |datagram: &mut String| {
        datagram.clear();
        datagram.push_str("{\"timestamp\":");
        push_number(datagram, timestamp);
    };
    open(datagram);
    let mut field = String::new();
    for (name, value) in fields {
        field.clear();
        let _ = write!(field, ",\"{name}\":");
        push_number(&mut field, value);
        if datagram.len() + field.len() + 1 > MAX_DATAGRAM_BYTES {
            datagram.push('}');
            send(datagram, report);
            open(datagram);
        }
        datagram.push_str(&field);
    }
    datagram.push('}');
    send(datagram, report);
}

/// A JSON number in the shortest form that reads back as the same `f64`, with an exponent far
/// from 1 so that no number is long.
fn push_number(out: &mut String, v: f64) {
    use std::fmt::Write;
    let a = v.abs();
    let _ = if v == 0.0 || (1e-4..1e15).contains(&a) { write!(out, "{v}") } else { write!(out, "{v:e}") };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `published` records of `width` fields each, every `every`-th kept.
    struct Counting {
        published: usize,
        width: usize,
        every: usize,
    }

    impl LiveSource for Counting {
        fn published(&self) -> usize {
            self.published
        }
        fn fields(&self, index: usize, field: &mut dyn FnMut(&str, f64)) -> Option<f64> {
            if !index.is_multiple_of(self.every) {
                return None;
            }
            for i in 0..self.width {
                field(&format!("field_{i}"), 1000.0 + index as f64 + 1e-9 * i as f64);
            }
            field("not_a_number", f64::NAN);
            Some(index as f64 * 1e-3)
        }
    }

    #[test]
    fn every_datagram_is_json_under_the_limit_with_a_timestamp_and_wide_records_are_split() {
        let receiver = UdpSocket::bind("127.0.0.1:0").unwrap();
        receiver.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let target = LiveTarget { address: receiver.local_addr().unwrap(), rate_hz: 100.0 };
        // 100 fields of ~30 bytes: each record needs two datagrams.
        let stream = LiveStream::start(Counting { published: 50, width: 100, every: 10 }, target).unwrap();
        let report = stream.finish();
        assert_eq!(report, LiveReport { sent: 10, failed: 0 }, "records 0, 10, 20, 30, 40, two datagrams each");
        let mut buf = [0u8; 4096];
        let mut fields_seen = 0;
        for _ in 0..report.sent {
            let n = receiver.recv(&mut buf).unwrap();
            assert!(n <= MAX_DATAGRAM_BYTES, "{n} bytes");
            let text = std::str::from_utf8(&buf[..n]).unwrap();
            assert!(text.starts_with("{\"timestamp\":") && text.ends_with('}'), "{text}");
            assert!(!text.contains("not_a_number"), "non-finite values are left out");
            fields_seen += text.matches("\"field_").count();
        }
        assert_eq!(fields_seen, 5 * 100);
    }

    #[test]
    fn bad_targets_are_refused_saying_what_is_allowed() {
        let args = |live: &str, rate: f64| LiveArgs { live: Some(live.into()), live_rate_hz: rate };
        let refusal = |live: &str, rate: f64| args(live, rate).validate().unwrap_err().to_string();
        assert!(refusal("tcp://127.0.0.1:1", 100.0).contains("allowed udp://HOST:PORT"));
        assert!(refusal("udp://127.0.0.1:9870", 0.0).contains("allowed 0 < rate <= 1000"));
        assert!(args("udp://no-such-host.invalid:1", 10.0).validate().is_err());
        assert!(matches!(LiveArgs::default().validate(), Ok(None)));
    }

    #[test]
    fn live_targets_that_are_no_single_receiver_are_refused_saying_what_is_allowed() {
        let refusal =
            |live: &str| LiveArgs { live: Some(live.into()), live_rate_hz: 100.0 }.validate().unwrap_err().to_string();
        for (live, why) in [
            ("udp://127.0.0.1:0", "port 0 of 127.0.0.1"),
            ("udp://[::1]:0", "port 0 of ::1"),
            ("udp://255.255.255.255:9870", "255.255.255.255 is the broadcast address"),
            ("udp://239.1.2.3:9870", "239.1.2.3 is a multicast address"),
            ("udp://224.0.0.1:9870", "is a multicast address"),
            ("udp://[ff02::1]:9870", "ff02::1 is a multicast address"),
            ("udp://0.0.0.0:9870", "0.0.0.0 names no host"),
            ("udp://[::]:9870", ":: names no host"),
        ] {
            let err = refusal(live);
            assert!(
                err.contains(why) && err.contains("allowed udp://HOST:PORT with HOST one receiver's"),
                "{live}: {err}"
            );
        }
        let ok = LiveArgs { live: Some("udp://127.0.0.1:9870".into()), live_rate_hz: 100.0 }.validate().unwrap();
        assert_eq!(ok.map(|t| t.address), Some("127.0.0.1:9870".parse().unwrap()));
    }

    #[test]
    fn time_decimation_keeps_every_tenth_millisecond_cycle_at_100_hz_and_every_cycle_above_the_loop_rate() {
        let d = TimeDecimator::new(100.0);
        let kept: Vec<u64> = (0..1000u64).filter(|&k| d.keep(k as f64 * 1e-3)).collect();
        assert_eq!(kept, (0..100).map(|m| 10 * m).collect::<Vec<_>>());
        let d = TimeDecimator::new(1000.0);
        assert_eq!((0..50u64).filter(|&k| d.keep(k as f64 * 1e-2)).count(), 50);
    }

    #[test]
    fn an_absent_receiver_costs_only_failed_datagrams() {
        // Nothing listens on this port: sends are refused or vanish, and nothing blocks.
        let target = LiveTarget { address: "127.0.0.1:9".parse().unwrap(), rate_hz: 100.0 };
        let report = LiveStream::start(Counting { published: 1000, width: 5, every: 1 }, target).unwrap().finish();
        assert_eq!(report.sent + report.failed, 1000);
    }
}
