//! The zenoh side of a bridge: a peer-mode session with explicit endpoints (multicast scouting
//! off unless asked for), one publisher and one subscriber for the pair's two directions, and a
//! liveliness token per side so that each bridge sees the other appear and disappear.
//!
//! One peer per pair: every key ends in the zenoh session id of the bridge that declares it, and
//! a bridge binds to the first other-side bridge it sees. It then takes samples only under that
//! bridge's keys, and says whom it is bound to with a `bound/…` token, so that a second bridge of
//! the same side sees that the pair is taken and leaves ([`Link::binding`]). Key expressions,
//! under `<key-prefix>/<pair>/`: `sensor/<plant zid>`, `torque/<controller zid>`,
//! `alive/<side>/<zid>`, `bound/<side>/<the peer's zid>`.

use crate::payload::{Refusal, Versioned, from_bytes, to_bytes};
use crate::security::{self, Security};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::{Sample, SampleKind};

/// The longest key after `<key-prefix>/<pair>/`: the controller's liveliness token, ending in a
/// zenoh session id (at most 32 hexadecimal digits).
const LONGEST_KEY_TAIL: &str = "alive/controller/0123456789abcdef0123456789abcdef";

/// zenoh's longest key expression on the wire, bytes: its length is a `u16`
/// (`zenoh_protocol::core::ExprLen`), so a longer key cannot be declared to the other side.
pub const ZENOH_MAX_KEY_LEN: usize = u16::MAX as usize;

/// Longest `--key-prefix`: 65 367 bytes, so that the longest key,
/// `<key-prefix>/<pair>/alive/controller/<zid>` with a pair name of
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

/// Who the other side is: the first other-side bridge seen, kept for the run.
#[derive(Default)]
struct Peer {
    /// The bound peer's zenoh session id.
    zid: OnceLock<String>,
    /// Whether the bound peer's liveliness token is there.
    alive: AtomicBool,
    /// Session ids of other bridges of the other side that appeared while bound (ignored).
    others: Mutex<Vec<String>>,
    /// How many entries `others` has, read without the lock.
    other_count: AtomicU64,
    /// Whom the other side says it is bound to (its `bound/…` token).
    binds: OnceLock<String>,
    /// Pair names of other-side bridges of other pairs seen on the link (insecure TCP only: with
    /// mutual TLS the certificate names the pair and is checked before the link opens).
    other_pairs: Mutex<Vec<String>>,
}

/// Where this bridge stands with the other side ([`Link::binding`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Binding {
    /// No other-side bridge seen yet, or it has not yet said whom it is bound to.
    Waiting,
    /// The other side is bound to this bridge: the pair is ours.
    Bound,
    /// The other side is bound to another bridge of this side: the pair is taken.
    Taken {
        /// The other side's session id.
        peer: String,
        /// The session id of the bridge it is bound to.
        live: String,
    },
}

/// An open link: the session, this side's publisher and the other side's subscriber.
pub struct Link {
    session: zenoh::Session,
    _token: zenoh::liveliness::LivelinessToken,
    bound_token: OnceLock<zenoh::liveliness::LivelinessToken>,
    _watches: Vec<Subscriber<()>>,
    publisher: Publisher<'static>,
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
    side: Side,
    key_base: String,
    zid: String,
    peer: Arc<Peer>,
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|e| format!("{e:?}")).collect();
    format!("[{}]", quoted.join(","))
}

/// Watches the other side's liveliness tokens of every pair under `key_prefix` and records the
/// pair names other than `pair` in `peer.other_pairs`.
fn other_pairs_watch(
    session: &zenoh::Session,
    side: Side,
    key_prefix: &str,
    pair: &str,
    peer: &Arc<Peer>,
) -> Result<Subscriber<()>, LinkError> {
    let (peer, own, prefix) = (peer.clone(), pair.to_owned(), format!("{key_prefix}/"));
    session
        .liveliness()
        .declare_subscriber(format!("{key_prefix}/*/alive/{}/*", side.other().word()))
        .history(true)
        .callback(move |sample: Sample| {
            let key = sample.key_expr().as_str();
            let Some(their) = key.strip_prefix(&prefix).and_then(|rest| rest.split('/').next()) else { return };
            if sample.kind() == SampleKind::Put && their != own {
                let mut pairs = peer.other_pairs.lock().unwrap_or_else(|p| p.into_inner());
                if !pairs.iter().any(|p| p == their) {
                    pairs.push(their.to_owned());
                    pairs.sort();
                }
            }
        })
        .wait()
        .map_err(|e| LinkError::Zenoh(e.to_string()))
}

/// The last chunk of `key` (the session id of the bridge that declared it).
fn last_chunk(key: &str) -> &str {
    key.rsplit('/').next().unwrap_or_default()
}

impl Link {
    /// Opens the session for `side` of `pair` and declares its publisher (this side's direction),
    /// subscriber (the other's) and liveliness token.
    pub fn open(side: Side, key_prefix: &str, pair: &str, options: &LinkOptions) -> Result<Self, LinkError> {
        let session = open_session(side, key_prefix, pair, options)?;
        let zenoh_error = |e: zenoh::Error| LinkError::Zenoh(e.to_string());
        let zid = session.zid().to_string();
        let key_base = format!("{key_prefix}/{pair}");
        let (outgoing, incoming) = match side {
            Side::Plant => ("sensor", "torque"),
            Side::Controller => ("torque", "sensor"),
        };
        // Express: sent at once rather than batched; Block: never dropped by zenoh itself.
        let publisher = session
            .declare_publisher(format!("{key_base}/{outgoing}/{zid}"))
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(zenoh_error)?;
        // Everything under the direction's key, so that what others put there is seen, refused and
        // counted rather than never heard of.
        let subscriber = session.declare_subscriber(format!("{key_base}/{incoming}/**")).wait().map_err(zenoh_error)?;
        let token = session
            .liveliness()
            .declare_token(format!("{key_base}/alive/{}/{zid}", side.word()))
            .wait()
            .map_err(zenoh_error)?;
        let peer = Arc::new(Peer::default());
        let alive_watch = {
            let peer = peer.clone();
            session
                .liveliness()
                .declare_subscriber(format!("{key_base}/alive/{}/*", side.other().word()))
                .history(true)
                .callback(move |sample: Sample| {
                    let who = last_chunk(sample.key_expr().as_str()).to_owned();
                    let put = sample.kind() == SampleKind::Put;
                    if put && peer.zid.get().is_none() {
                        let _ = peer.zid.set(who.clone());
                    }
                    if peer.zid.get() == Some(&who) {
                        peer.alive.store(put, Ordering::Release);
                    } else if put {
                        let mut others = peer.others.lock().unwrap_or_else(|p| p.into_inner());
                        others.push(who);
                        peer.other_count.store(others.len() as u64, Ordering::Release);
                    }
                })
                .wait()
                .map_err(zenoh_error)?
        };
        let bound_watch = {
            let peer = peer.clone();
            session
                .liveliness()
                .declare_subscriber(format!("{key_base}/bound/{}/*", side.other().word()))
                .history(true)
                .callback(move |sample: Sample| {
                    if sample.kind() == SampleKind::Put {
                        let _ = peer.binds.set(last_chunk(sample.key_expr().as_str()).to_owned());
                    }
                })
                .wait()
                .map_err(zenoh_error)?
        };
        let mut watches = vec![alive_watch, bound_watch];
        if options.security == Security::InsecureTcp {
            watches.push(other_pairs_watch(&session, side, key_prefix, pair, &peer)?);
        }
        Ok(Self {
            session,
            _token: token,
            bound_token: OnceLock::new(),
            _watches: watches,
            publisher,
            subscriber,
            side,
            key_base,
            zid,
            peer,
        })
    }

    /// Closes the session, waiting at most `patience`; `false` if zenoh had not finished by then.
    ///
    /// zenoh's own close waits up to 10 s for its transports, and over QUIC it has been seen to
    /// use all of them when the other side's bridge had already left. Called when the run is
    /// over: the sockets close with the process, so the bridge leaves rather than make the
    /// launcher wait (and kill it).
    pub fn close_within(self, patience: Duration) -> bool {
        let (done, closed) = std::sync::mpsc::channel();
        let closing = std::thread::Builder::new().name("zenoh-close".into()).spawn(move || {
            // Dropping the last handle of the session is zenoh's close.
            drop(self);
            let _ = done.send(());
        });
        closing.is_ok() && closed.recv_timeout(patience).is_ok()
    }

    /// This bridge's zenoh session id.
    pub fn zid(&self) -> &str {
        &self.zid
    }

    /// The session id of the other side's bridge this one is bound to, once seen.
    pub fn peer_zid(&self) -> Option<&str> {
        self.peer.zid.get().map(String::as_str)
    }

    /// The pairs of the other-side bridges of other pairs seen on the link, sorted (insecure TCP
    /// only): when this pair's peer never comes, the likely cause is that the hosts were given
    /// different `--pair` names.
    pub fn other_pairs_seen(&self) -> Vec<String> {
        self.peer.other_pairs.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    /// Whether the other side's bridge (the one this bridge is bound to) is there now.
    pub fn remote_alive(&self) -> bool {
        self.peer.alive.load(Ordering::Acquire)
    }

    /// Where this bridge stands with the other side. Once the other side's bridge is there, this
    /// bridge says that it is bound to it (a `bound/…` token), and then waits for the other side
    /// to say the same of it; if the other side names another bridge, the pair is taken.
    pub fn binding(&self) -> Result<Binding, LinkError> {
        let Some(peer) = self.peer.zid.get() else { return Ok(Binding::Waiting) };
        if self.bound_token.get().is_none() {
            let key = format!("{}/bound/{}/{peer}", self.key_base, self.side.word());
            let token =
                self.session.liveliness().declare_token(key).wait().map_err(|e| LinkError::Zenoh(e.to_string()))?;
            let _ = self.bound_token.set(token);
        }
        Ok(match self.peer.binds.get() {
            None => Binding::Waiting,
            Some(live) if *live == self.zid => Binding::Bound,
            Some(live) => Binding::Taken { peer: peer.clone(), live: live.clone() },
        })
    }

    /// How many other bridges of the other side have appeared while this one was bound (each
    /// ignored). Lock-free: the forwarding loop asks every slice.
    pub fn ignored_peer_count(&self) -> u64 {
        self.peer.other_count.load(Ordering::Acquire)
    }

    /// The session id of the newest ignored other-side bridge, if any.
    pub fn newest_ignored_peer(&self) -> Option<String> {
        self.peer.others.lock().unwrap_or_else(|p| p.into_inner()).last().cloned()
    }

    /// The session ids of every ignored other-side bridge, in the order they appeared.
    pub fn ignored_peers(&self) -> Vec<String> {
        self.peer.others.lock().unwrap_or_else(|p| p.into_inner()).clone()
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
    /// for one that was refused (including one put under any key but the bound peer's).
    pub fn receive<T: Versioned>(&self, timeout: Duration) -> Option<Result<T, Refusal>> {
        let sample = if timeout.is_zero() {
            self.subscriber.try_recv().ok().flatten()?
        } else {
            self.subscriber.recv_timeout(timeout).ok().flatten()?
        };
        let key = sample.key_expr().as_str();
        let from_peer = self.peer.zid.get().is_some_and(|peer| {
            key.len() == self.key_base.len() + 1 + incoming_word(self.side).len() + 1 + peer.len()
                && last_chunk(key) == peer
        });
        if !from_peer {
            return Some(Err(Refusal::Stranger));
        }
        let payload = sample.payload().to_bytes();
        let attachment = sample.attachment().map(|a| a.to_bytes());
        Some(from_bytes::<T>(&payload, attachment.as_deref()))
    }
}

/// The key word of the direction `side` receives.
fn incoming_word(side: Side) -> &'static str {
    match side {
        Side::Plant => "torque",
        Side::Controller => "sensor",
    }
}

/// The zenoh session of `side`: the base configuration (or the bridge's lease), peer mode, the
/// endpoints, scouting and the security's entries.
fn open_session(side: Side, key_prefix: &str, pair: &str, options: &LinkOptions) -> Result<zenoh::Session, LinkError> {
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
    zenoh::open(config).wait().map_err(|e| LinkError::Zenoh(e.to_string()))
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
        assert_eq!(MAX_KEY_PREFIX_LEN, 65_367);
        let longest = "k".repeat(MAX_KEY_PREFIX_LEN);
        assert_eq!(check_key_prefix(&longest), Ok(()));
        let key = format!("{longest}/{}/{LONGEST_KEY_TAIL}", "p".repeat(MAX_PAIR_LEN));
        assert_eq!(key.len(), ZENOH_MAX_KEY_LEN);
        let err = check_key_prefix(&format!("{longest}k")).unwrap_err().to_string();
        assert!(err.contains("65368 bytes; allowed at most 65367"), "{err}");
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
        // Plain TCP, so that the test needs no certificates; the bridge itself never defaults to it.
        let insecure = |listen: Vec<String>, connect: Vec<String>| LinkOptions {
            listen,
            connect,
            scouting: false,
            base_config: None,
            security: Security::InsecureTcp,
        };
        let listen = insecure(vec![endpoint.clone()], Vec::new());
        let connect = insecure(Vec::new(), vec![endpoint]);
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
