//! `launch --foxglove`: the recording's channels served live over Foxglove's WebSocket protocol by
//! the SDK's server, decimated to a rate the user sets, so the same layout opens a recording and a
//! live run (the channels, schemas and message paths are the recording's).
//!
//! The server is fed by the recorder thread (normal priority, in the launcher) as it writes
//! `run.mcap`, so neither loop ever waits for a viewer: the SDK queues each client's messages and
//! drops the oldest for a client that does not keep up.

use super::writer::{Channels, Message};
use foxglove::{Context, WebSocketServer, WebSocketServerHandle};
use std::sync::Arc;

/// The address served when `--foxglove` is given without one.
pub const DEFAULT_ADDRESS: &str = "127.0.0.1:8765";

/// The default rate of the live channels, messages per second of simulated time.
pub const DEFAULT_RATE_HZ: f64 = 50.0;

/// Where and how often to serve, validated ([`LiveServer::parse`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LiveServer {
    /// Host to bind.
    pub host: String,
    /// Port to bind (0: any free one; the console line says which).
    pub port: u16,
    /// Every this many cycles, one message per channel (from the rate and the period).
    pub every_cycles: u64,
}

/// Why `--foxglove` cannot be served.
#[derive(Debug, thiserror::Error)]
pub enum LiveServerError {
    /// The address is not HOST:PORT.
    #[error("--foxglove {0:?}: give HOST:PORT (e.g. {DEFAULT_ADDRESS}; port 0 picks a free one)")]
    Address(String),
    /// The rate is outside (0, 1/period].
    #[error("--foxglove-rate-hz {rate}: allowed is 0 < rate <= {max} (one message per cycle at most)")]
    Rate {
        /// The rate given.
        rate: f64,
        /// The control rate, the highest allowed.
        max: f64,
    },
    /// The server could not start (the port is taken, or the host is not this machine's).
    #[error("--foxglove {host}:{port}: cannot serve: {source}")]
    Start {
        /// Host asked for.
        host: String,
        /// Port asked for.
        port: u16,
        /// What the SDK said.
        #[source]
        source: foxglove::FoxgloveError,
    },
}

impl LiveServer {
    /// Validates `address` (HOST:PORT) and `rate_hz` for a run of period `period_ns`.
    pub fn parse(address: &str, rate_hz: f64, period_ns: u64) -> Result<Self, LiveServerError> {
        let (host, port) = address.rsplit_once(':').ok_or_else(|| LiveServerError::Address(address.to_owned()))?;
        let port: u16 = port.parse().map_err(|_| LiveServerError::Address(address.to_owned()))?;
        let host = host.trim_start_matches('[').trim_end_matches(']');
        if host.is_empty() {
            return Err(LiveServerError::Address(address.to_owned()));
        }
        let max = 1e9 / period_ns.max(1) as f64;
        if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= max) {
            return Err(LiveServerError::Rate { rate: rate_hz, max });
        }
        let every_cycles = ((max / rate_hz).round() as u64).max(1);
        Ok(Self { host: host.to_owned(), port, every_cycles })
    }

    /// Binds and starts the server (before any process starts, so a taken port stops the run
    /// before it begins).
    pub fn start(&self) -> Result<Live, LiveServerError> {
        let context = Context::new();
        let server = WebSocketServer::new()
            .name("space-arm launch")
            .context(&context)
            .bind(self.host.clone(), self.port)
            .start_blocking()
            .map_err(|source| LiveServerError::Start { host: self.host.clone(), port: self.port, source })?;
        // A live run logs as CSV: `launch --f64-log` is for batch runs, not with `--foxglove`.
        let channels = Channels::new(&context, controller::diagnostics_log::CSV_NAME);
        Ok(Live { _context: context, channels, server, every_cycles: self.every_cycles })
    }
}

/// A running live server and its channels.
pub struct Live {
    _context: Arc<Context>,
    channels: Channels,
    server: WebSocketServerHandle,
    every_cycles: u64,
}

impl Live {
    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.server.port()
    }

    /// Sends `message` of cycle `cycle` if that cycle is one the rate keeps.
    pub(super) fn put<M: Message>(&mut self, log_time: u64, cycle: u64, message: &M) {
        if cycle.is_multiple_of(self.every_cycles) {
            self.channels.log(log_time, message);
        }
    }

    /// Stops the server (its clients see the connection close).
    pub(super) fn stop(self) {
        self.server.stop().wait_blocking();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_address_and_a_rate_are_validated_and_the_rate_becomes_a_cycle_stride() {
        let server = LiveServer::parse("127.0.0.1:8765", 50.0, 1_000_000).expect("valid");
        assert_eq!((server.host.as_str(), server.port, server.every_cycles), ("127.0.0.1", 8765, 20));
        assert_eq!(LiveServer::parse("[::1]:0", 1000.0, 1_000_000).expect("valid").every_cycles, 1);
        for bad in ["8765", "localhost", ":8765", "host:port", "host:70000"] {
            let err = LiveServer::parse(bad, 50.0, 1_000_000).unwrap_err();
            assert!(err.to_string().contains("give HOST:PORT"), "{bad}: {err}");
        }
        for rate in [0.0, -1.0, 1000.5, f64::NAN] {
            let err = LiveServer::parse("127.0.0.1:1", rate, 1_000_000).unwrap_err();
            assert!(err.to_string().contains("0 < rate <= 1000"), "{rate}: {err}");
        }
    }
}
