//! The zenoh side of a bridge: a peer-mode session with explicit endpoints (multicast scouting
//! off unless asked for), one publisher and one subscriber for the pair's two directions, and a
//! liveliness token per side so that each bridge sees the other appear and disappear. Key
//! expressions: `<key-prefix>/<pair>/sensor`, `…/torque`, `…/alive/plant`, `…/alive/controller`.

use crate::payload::{Refusal, Versioned, from_bytes, to_bytes};
use crate::security::{self, Security};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::{Sample, SampleKind};

/// The longest key after `<key-prefix>/<pair>/`: the controller's liveliness token.
const LONGEST_KEY_TAIL: &str = "alive/controller";

/// zenoh's longest key expression on the wire, bytes: its length is a `u16`
/// (`zenoh_protocol::core::ExprLen`), so a longer key cannot be declared to the other side.
pub const ZENOH_MAX_KEY_LEN: usize = u16::MAX as usize;

/// Longest `--key-prefix`: 65 400 bytes, so that the longest key,
/// `<key-prefix>/<pair>/alive/controller` with a pair name of
/// [`MAX_PAIR_LEN`](ipc_types::service::MAX_PAIR_LEN) characters, fits [`ZENOH_MAX_KEY_LEN`].
pub const MAX_KEY_PREFIX_LEN: usize =
    ZENOH_MAX_KEY_LEN - 1 - ipc_types::service::MAX_PAIR_LEN - 1 - LONGEST_KEY_TAIL.len();

/// Characters a key prefix may not contain: zenoh's wildcards (`*`, `$*`) would make the keys
/// match other pairs' traffic, and `#`, `?` are forbidden in key expressions.
const RESERVED_KEY_CHARACTERS: [char; 4] = ['*', '$', '?', '#'];

/// What a key prefix may be, for error messages.
const KEY_PREFIX_ALLOWED: &str = "allowed: non-empty chunks separated by single '/' (no leading or trailing '/'), \
                                  without '*', '$', '?', '#' and not starting with '@', e.g. space_arm or lab/arm";

/// Why `--key-prefix` was refused ([`check_key_prefix`]); each message says what is allowed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyPrefixError {
    /// The prefix is empty.
    #[error("--key-prefix is empty; {KEY_PREFIX_ALLOWED}")]
    Empty,
    /// The prefix is longer than [`MAX_KEY_PREFIX_LEN`] bytes.
    #[error(
        "--key-prefix has {bytes} bytes; allowed at most {MAX_KEY_PREFIX_LEN} (zenoh keys hold at most \
         {ZENOH_MAX_KEY_LEN} bytes, and PREFIX/PAIR/{LONGEST_KEY_TAIL} must fit)"
    )]
    TooLong {
        /// The prefix's length, bytes.
        bytes: usize,
    },
    /// The prefix contains one of `*`, `$`, `?`, `#`.
    #[error("--key-prefix {prefix:?} contains {character:?}; {KEY_PREFIX_ALLOWED}")]
    ReservedCharacter {
        /// The prefix given.
        prefix: String,
        /// The first reserved character in it.
        character: char,
    },
    /// A leading, trailing or double `/`.
    #[error("--key-prefix {prefix:?} has an empty chunk (a leading, trailing or double '/'); {KEY_PREFIX_ALLOWED}")]
    EmptyChunk {
        /// The prefix given.
        prefix: String,
    },
    /// A chunk starts with `@` (zenoh's verbatim chunks, such as its admin space `@/…`).
    #[error("--key-prefix {prefix:?} has the chunk {chunk:?}, which zenoh reserves ('@'); {KEY_PREFIX_ALLOWED}")]
    VerbatimChunk {
        /// The prefix given.
        prefix: String,
        /// The chunk starting with `@`.
        chunk: String,
    },
    /// zenoh's own parser refused the longest key the prefix makes.
    #[error("--key-prefix {prefix:?} makes keys zenoh refuses ({reason}); {KEY_PREFIX_ALLOWED}")]
    RefusedByZenoh {
        /// The prefix given.
        prefix: String,
        /// zenoh's reason (its errors are boxed trait objects, kept as their message).
        reason: String,
    },
}

/// Checks `--key-prefix` against zenoh's key-expression rules as the bridge uses it (one
/// concrete key, no wildcards): non-empty `/`-separated chunks (no leading, trailing or double
/// `/`), none of `*`, `$`, `?`, `#`, no chunk starting with `@` (zenoh's verbatim chunks, such
/// as its admin space `@/…`), at most [`MAX_KEY_PREFIX_LEN`] bytes. The error says what was
/// wrong and what is allowed.
pub fn check_key_prefix(prefix: &str) -> Result<(), KeyPrefixError> {
    if prefix.is_empty() {
        return Err(KeyPrefixError::Empty);
    }
    if prefix.len() > MAX_KEY_PREFIX_LEN {
        return Err(KeyPrefixError::TooLong { bytes: prefix.len() });
    }
    if let Some(character) = prefix.chars().find(|c| RESERVED_KEY_CHARACTERS.contains(c)) {
        return Err(KeyPrefixError::ReservedCharacter { prefix: prefix.to_owned(), character });
    }
    if prefix.split('/').any(str::is_empty) {
        return Err(KeyPrefixError::EmptyChunk { prefix: prefix.to_owned() });
    }
    if let Some(chunk) = prefix.split('/').find(|chunk| chunk.starts_with('@')) {
        return Err(KeyPrefixError::VerbatimChunk { prefix: prefix.to_owned(), chunk: chunk.to_owned() });
    }
    // zenoh's own parser has the last word (the rules above are a subset of its own).
    let longest = format!("{prefix}/{}/{LONGEST_KEY_TAIL}", "p".repeat(ipc_types::service::MAX_PAIR_LEN));
    zenoh::key_expr::KeyExpr::try_from(longest.as_str())
        .map_err(|e| KeyPrefixError::RefusedByZenoh { prefix: prefix.to_owned(), reason: e.to_string() })?;
    Ok(())
}

/// Which side of the pair this bridge stands in for, on its host.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Side {
    /// On the plant's host: stands in for the controller there.
    Plant,
    /// On the controller's host: stands in for the plant there.
    Controller,
}

impl Side {
    /// The key word of this side's liveliness token and certificate name.
    pub(crate) fn word(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Controller => "controller",
        }
    }

    /// The other side.
    pub fn other(self) -> Self {
        match self {
            Self::Plant => Self::Controller,
            Self::Controller => Self::Plant,
        }
    }
}

/// How to reach the other host.
#[derive(Debug, Clone)]
pub struct LinkOptions {
    /// Endpoints to listen on (`quic/0.0.0.0:7447`, `tcp/…`).
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// Multicast scouting on (off by default: the link goes where it is told).
    pub scouting: bool,
    /// The zenoh configuration read from `--zenoh-config` (timeouts, buffers, …), if any; the
    /// options here override its mode, endpoints, scouting and security.
    pub base_config: Option<zenoh::Config>,
    /// Mutual TLS or plain TCP.
    pub security: Security,
}

impl Default for LinkOptions {
    /// No endpoint, over plain TCP (tests only: the bridge's default is mutual TLS).
    fn default() -> Self {
        Self {
            listen: Vec::new(),
            connect: Vec::new(),
            scouting: false,
            base_config: None,
            security: Security::InsecureTcp,
        }
    }
}

/// Why the link could not be made.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The configuration was refused.
    #[error("zenoh configuration: {0}")]
    Config(String),
    /// The session or a declaration failed.
    #[error("zenoh: {0}")]
    Zenoh(String),
}

/// An open link: the session, this side's publisher and the other side's subscriber.
pub struct Link {
    _session: zenoh::Session,
    _token: zenoh::liveliness::LivelinessToken,
    _watch: Subscriber<()>,
    publisher: Publisher<'static>,
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
    remote_alive: Arc<AtomicBool>,
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|e| format!("{e:?}")).collect();
    format!("[{}]", quoted.join(","))
}

impl Link {
    /// Opens the session for `side` of `pair` and declares its publisher (this side's direction),
    /// subscriber (the other's) and liveliness token.
    pub fn open(side: Side, key_prefix: &str, pair: &str, options: &LinkOptions) -> Result<Self, LinkError> {
        let config_error = |e: &dyn std::fmt::Display| LinkError::Config(e.to_string());
        let mut config = match &options.base_config {
            Some(config) => config.clone(),
            None => {
                // zenoh's default lease (10 s) is how long a silently cut link goes unnoticed:
                // far too long for a 1 kHz loop. 1 s, with 4 keep-alives per lease, so that a
                // stopped remote bridge is seen within about a lease (`docs/two-hosts.md`,
                // "Faults"). A configuration file keeps its own values.
                let mut config = zenoh::Config::default();
                config.insert_json5("transport/link/tx/lease", "1000").map_err(|e| config_error(&e))?;
                config.insert_json5("transport/link/tx/keep_alive", "4").map_err(|e| config_error(&e))?;
                config
            }
        };
        config.insert_json5("mode", "\"peer\"").map_err(|e| config_error(&e))?;
        config.insert_json5("listen/endpoints", &json_list(&options.listen)).map_err(|e| config_error(&e))?;
        config.insert_json5("connect/endpoints", &json_list(&options.connect)).map_err(|e| config_error(&e))?;
        let scouting = if options.scouting { "true" } else { "false" };
        config.insert_json5("scouting/multicast/enabled", scouting).map_err(|e| config_error(&e))?;
        for (key, value) in security::zenoh_entries(&options.security, side, key_prefix, pair) {
            config.insert_json5(key, &value).map_err(|e| config_error(&e))?;
        }
        let zenoh_error = |e: zenoh::Error| LinkError::Zenoh(e.to_string());
        let session = zenoh::open(config).wait().map_err(zenoh_error)?;
        let key = |what: &str| format!("{key_prefix}/{pair}/{what}");
        let (outgoing, incoming) = match side {
            Side::Plant => ("sensor", "torque"),
            Side::Controller => ("torque", "sensor"),
        };
        // Express: sent at once rather than batched; Block: never dropped by zenoh itself.
        let publisher = session
            .declare_publisher(key(outgoing))
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(zenoh_error)?;
        let subscriber = session.declare_subscriber(key(incoming)).wait().map_err(zenoh_error)?;
        let token =
            session.liveliness().declare_token(key(&format!("alive/{}", side.word()))).wait().map_err(zenoh_error)?;
        let remote_alive = Arc::new(AtomicBool::new(false));
        let watch = {
            let alive = remote_alive.clone();
            session
                .liveliness()
                .declare_subscriber(key(&format!("alive/{}", side.other().word())))
                .history(true)
                .callback(move |sample: Sample| {
                    alive.store(sample.kind() == SampleKind::Put, Ordering::Release);
                })
                .wait()
                .map_err(zenoh_error)?
        };
        Ok(Self { _session: session, _token: token, _watch: watch, publisher, subscriber, remote_alive })
    }

    /// Whether the other side's bridge is there now.
    pub fn remote_alive(&self) -> bool {
        self.remote_alive.load(Ordering::Acquire)
    }

    /// Sends `sample` to the other side: its bytes, with its type name attached.
    pub fn send<T: Versioned>(&self, sample: &T) -> Result<(), LinkError> {
        use zenoh::bytes::ZBytes;
        self.publisher
            .put(to_bytes(sample))
            .attachment(ZBytes::from(T::TYPE_NAME.as_bytes()))
            .wait()
            .map_err(|e| LinkError::Zenoh(e.to_string()))
    }

    /// The next payload from the other side within `timeout`: `None` if none came, `Some(Err)`
    /// for one that was refused.
    pub fn receive<T: Versioned>(&self, timeout: Duration) -> Option<Result<T, Refusal>> {
        let sample = if timeout.is_zero() {
            self.subscriber.try_recv().ok().flatten()?
        } else {
            self.subscriber.recv_timeout(timeout).ok().flatten()?
        };
        let payload = sample.payload().to_bytes();
        let attachment = sample.attachment().map(|a| a.to_bytes());
        Some(from_bytes::<T>(&payload, attachment.as_deref()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipc_types::SensorSample;
    use ipc_types::service::MAX_PAIR_LEN;

    #[test]
    fn key_prefixes_zenoh_would_refuse_or_read_as_wildcards_are_refused_saying_what_is_allowed() {
        for bad in ["**", "*", "a/*", "a/$*b", "a$", "a?b", "a#b", "/a", "a/", "a//b", "", "@/admin", "a/@b"] {
            let err = check_key_prefix(bad).unwrap_err().to_string();
            assert!(err.contains("allowed"), "{bad:?}: {err}");
        }
        for good in ["space_arm", "lab/arm-1", "a@b", "x.y/z_w"] {
            assert_eq!(check_key_prefix(good), Ok(()), "{good:?}");
        }
    }

    #[test]
    fn the_longest_key_prefix_fills_a_zenoh_key_and_one_more_byte_is_refused() {
        assert_eq!(MAX_KEY_PREFIX_LEN, 65_400);
        let longest = "k".repeat(MAX_KEY_PREFIX_LEN);
        assert_eq!(check_key_prefix(&longest), Ok(()));
        let key = format!("{longest}/{}/{LONGEST_KEY_TAIL}", "p".repeat(MAX_PAIR_LEN));
        assert_eq!(key.len(), ZENOH_MAX_KEY_LEN);
        let err = check_key_prefix(&format!("{longest}k")).unwrap_err().to_string();
        assert!(err.contains("65401 bytes; allowed at most 65400"), "{err}");
    }

    /// A free TCP port on the loopback (free when asked; the test uses it at once).
    fn free_port() -> u16 {
        std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
    }

    #[test]
    fn two_links_with_the_longest_key_prefix_and_pair_name_see_each_other_and_carry_a_sample() {
        let prefix = "k".repeat(MAX_KEY_PREFIX_LEN);
        let pair = "p".repeat(MAX_PAIR_LEN);
        let endpoint = format!("tcp/127.0.0.1:{}", free_port());
        let listen = LinkOptions { listen: vec![endpoint.clone()], ..LinkOptions::default() };
        let connect = LinkOptions { connect: vec![endpoint], ..LinkOptions::default() };
        let plant_side = Link::open(Side::Plant, &prefix, &pair, &listen).unwrap();
        let controller_side = Link::open(Side::Controller, &prefix, &pair, &connect).unwrap();
        let started = std::time::Instant::now();
        while !(plant_side.remote_alive() && controller_side.remote_alive()) {
            assert!(started.elapsed() < Duration::from_secs(20), "the liveliness tokens were never seen");
            std::thread::sleep(Duration::from_millis(10));
        }
        let sample =
            SensorSample { contract_version: ipc_types::CONTRACT_VERSION, cycle: 7, ..SensorSample::default() };
        // The subscriber may be declared to the other side a moment after the token: resend.
        let received = (0..200).find_map(|_| {
            plant_side.send(&sample).unwrap();
            controller_side.receive::<SensorSample>(Duration::from_millis(50))
        });
        assert_eq!(received.expect("no sample came through").unwrap().cycle, 7);
    }
}
