//! The forwarding loop of one bridge, top to bottom: validate → open the zenoh link → wait for
//! the other side's bridge and bind to it (or leave if it is bound to another: one peer per pair)
//! → open the local role's iceoryx2 endpoint → wait for the local process → loop { local sample →
//! zenoh; zenoh sample → check (peer's key, contract, cycle order) → local, with its notification }
//! until the run ends, the local process leaves, or the other side disappears.
//!
//! The protocol keeps one sample in flight, so the loop waits on the side whose turn it is: on
//! the local process after forwarding the remote's sample, on zenoh after forwarding the local
//! one, and looks at the other in slices of [`SLICE`] so that neither can be starved.

use crate::link::{Binding, Link, LinkError, Side};
use crate::payload::{CycleOrder, Refusal, Versioned};
use crate::security::{self, Security};
use crate::{Args, LinkOptionsError};
use ipc_types::{SENSOR_FLAG_LAST_SAMPLE, SensorSample, ServiceNameError, TorqueCommand};
use pair_runtime::console_line;
use pair_runtime::domain::DomainError;
use pair_runtime::process::exit::ProcessExit;
use pair_runtime::process::stats::{BridgeStats, write_json};
use pair_runtime::transport::{
    ControllerEndpoint, Endpoint, OpenError, PeerState, PlantEndpoint, ReceiveError, SendError,
};
use pair_runtime::{clock, shutdown};
use std::time::{Duration, Instant};

/// How long one wait lasts before the other direction and the peers are looked at.
const SLICE: Duration = Duration::from_micros(200);

/// How often, without local traffic, the local process's node is looked up.
const LOCAL_CHECK: Duration = Duration::from_millis(100);

/// How long the bridge waits for zenoh to close its session once the run is over: zenoh's own
/// close may take 10 s, and the launcher waits 10 s for a bridge after its peer before killing it.
/// Long enough for a close on a loaded machine to finish.
const CLOSE_PATIENCE: Duration = Duration::from_secs(7);

/// Why a bridge failed.
#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    /// The link options were refused before anything started.
    #[error(transparent)]
    Options(#[from] LinkOptionsError),
    /// The pair's service names were refused before anything started.
    #[error(transparent)]
    ServiceName(#[from] ServiceNameError),
    /// The iceoryx2 domain was refused (or this user cannot use it) before anything started.
    #[error(transparent)]
    Domain(#[from] DomainError),
    /// The zenoh link.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The local iceoryx2 endpoint could not be opened.
    #[error(transparent)]
    Open(#[from] OpenError),
    /// Receiving from the local process failed.
    #[error(transparent)]
    Receive(#[from] ReceiveError),
    /// Sending to the local process failed.
    #[error(transparent)]
    Send(#[from] SendError),
    /// The other side's bridge never appeared.
    #[error(
        "the {0:?} side's bridge did not appear within the connect timeout; is it running, and are --listen/--connect right?"
    )]
    NoRemote(Side),
    /// This pair's other-side bridge never appeared, but other pairs' did: the two hosts were
    /// given different `--pair` names (seen over insecure TCP; with mutual TLS the certificate's
    /// name is checked against the pair before the link opens).
    #[error(
        "no {other:?}-side bridge of pair {pair:?} appeared within the connect timeout, but the link carries {other:?}-side bridges of pair {seen}: the two hosts were given different --pair names; give both the same"
    )]
    OtherPair {
        /// This bridge's pair.
        pair: String,
        /// The other side.
        other: Side,
        /// The other pairs seen, quoted and comma-separated.
        seen: String,
    },
    /// The local process never connected.
    #[error("the local process did not connect within the connect timeout")]
    NoLocal,
    /// The other side's bridge is bound to another bridge of this side: one peer per pair.
    #[error(
        "pair {pair:?} is taken: the {other:?} side's bridge (zenoh id {peer}) is bound to another {side:?}-side bridge (zenoh id {live}), and a pair has one peer per side; stop that one first, or give this run another --pair"
    )]
    PairTaken {
        /// The pair's name.
        pair: String,
        /// This bridge's side.
        side: Side,
        /// The other side.
        other: Side,
        /// The other side's session id.
        peer: String,
        /// The live bridge of this side it is bound to.
        live: String,
    },
}

impl BridgeError {
    /// The exit code.
    pub fn exit(&self) -> ProcessExit {
        match self {
            Self::Options(_)
            | Self::ServiceName(_)
            | Self::Domain(_)
            | Self::PairTaken { .. }
            | Self::OtherPair { .. } => ProcessExit::InvalidInput,
            // A configuration zenoh itself refused (a TLS file it cannot use) is invalid input too.
            Self::Link(LinkError::Config(_)) => ProcessExit::InvalidInput,
            Self::Open(e) if e.is_refusal() => ProcessExit::InvalidInput,
            Self::NoRemote(_) | Self::NoLocal => ProcessExit::PeerGone,
            _ => ProcessExit::RuntimeFailure,
        }
    }
}

/// Why the other side's bridge did not come: different `--pair` names when other pairs' bridges
/// were seen on the link, else nobody there.
fn no_remote(link: &Link, args: &Args) -> BridgeError {
    let other = args.side().other();
    let seen = link.other_pairs_seen();
    if seen.is_empty() {
        return BridgeError::NoRemote(other);
    }
    let seen = seen.iter().map(|p| format!("{p:?}")).collect::<Vec<_>>().join(", ");
    BridgeError::OtherPair { pair: args.pair.clone(), other, seen }
}

/// Counters of one bridge's run.
#[derive(Debug, Default)]
struct Counts {
    to_remote: u64,
    to_local: u64,
    refused_size: u64,
    refused_type: u64,
    refused_version: u64,
    refused_stranger: u64,
    refused_order: u64,
}

impl Counts {
    /// Counts a refusal; returns whether it is the first of its kind.
    fn refuse(&mut self, why: Refusal) -> bool {
        let count = match why {
            Refusal::Size => &mut self.refused_size,
            Refusal::TypeName => &mut self.refused_type,
            Refusal::Version => &mut self.refused_version,
            Refusal::Stranger => &mut self.refused_stranger,
            Refusal::Order => &mut self.refused_order,
        };
        *count += 1;
        *count == 1
    }

    fn refused(&self) -> u64 {
        self.refused_size + self.refused_type + self.refused_version + self.refused_stranger + self.refused_order
    }
}

/// The bridge: the exit code of a run that ended as runs end, or the error.
pub fn run(args: &Args) -> Result<ProcessExit, BridgeError> {
    let options = args.link_options()?;
    let names = ipc_types::ServiceNames::new(&args.service.prefix, &args.pair)?;
    let domain = args.service.domain()?;
    domain.check_access()?;
    let who = format!("bridge {} ({:?} side)", args.pair, args.side());
    let security = match &options.security {
        Security::MutualTls(files) => format!(
            "mutual TLS (CA {}, certificate {}; the peer must be {})",
            files.ca.display(),
            files.cert.display(),
            security::common_name(&args.pair, args.side().other())
        ),
        Security::InsecureTcp => "plain TCP".to_owned(),
    };
    if args.check {
        console_line!("{who}: options and files are valid; the link would be {security}");
        return Ok(ProcessExit::Ok);
    }
    if options.security == Security::InsecureTcp {
        console_line!(
            "{who}: warning: --insecure-tcp: the link is plain TCP without authentication; anyone who can reach the port can read the pair's samples and join it"
        );
    }
    if let Some(endpoint) = options.listen.iter().chain(&options.connect).find(|e| security::is_tls_over_tcp(e)) {
        console_line!("{who}: warning: {endpoint}: {}", security::TLS_OVER_TCP_WARNING);
    }
    shutdown::install_handler();

    let link = Link::open(args.side(), &args.key_prefix, &args.pair, &options)?;
    // A refusal or a failure before the run leaves through zenoh's own close, which delivers
    // what is still queued (the other side counts a refused bridge by its liveliness token).
    let exit = bind_and_forward(&link, args, &names, &domain, who.clone())?;
    if !link.close_within(CLOSE_PATIENCE) {
        console_line!(
            "{who}: note: zenoh had not closed its session {} s after the run; leaving without waiting (the sockets close with the process)",
            CLOSE_PATIENCE.as_secs()
        );
    }
    Ok(exit)
}

/// Waits for the other side's bridge, binds to it and forwards until the run ends.
fn bind_and_forward(
    link: &Link,
    args: &Args,
    names: &ipc_types::ServiceNames,
    domain: &pair_runtime::domain::Domain,
    who: String,
) -> Result<ProcessExit, BridgeError> {
    let timeout = Duration::from_secs_f64(args.connect_timeout_s);
    let started = Instant::now();
    while !link.remote_alive() {
        if shutdown::requested() {
            return Ok(ProcessExit::Ok);
        }
        if started.elapsed() > timeout {
            return Err(no_remote(link, args));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    // One peer per pair: both bridges say whom they are bound to before anything crosses.
    loop {
        match link.binding()? {
            Binding::Bound => break,
            Binding::Taken { peer, live } => {
                let (side, other) = (args.side(), args.side().other());
                return Err(BridgeError::PairTaken { pair: args.pair.clone(), side, other, peer, live });
            }
            Binding::Waiting if shutdown::requested() => return Ok(ProcessExit::Ok),
            Binding::Waiting if started.elapsed() > timeout => return Err(no_remote(link, args)),
            Binding::Waiting => std::thread::sleep(Duration::from_millis(5)),
        }
    }
    console_line!(
        "{who}: the {:?} side's bridge (zenoh id {}) is there and bound to this one (zenoh id {}); opening the local services",
        args.side().other(),
        link.peer_zid().unwrap_or("?"),
        link.zid()
    );
    // Only now does the local process see its peer: a plant must not start its clock before the
    // controller is reachable.
    match args.side() {
        Side::Plant => {
            let endpoint = ControllerEndpoint::open_controller(&args.pair, names, domain)?;
            Forwarder::new(who, &endpoint, link, args).run(timeout)
        }
        Side::Controller => {
            let endpoint = PlantEndpoint::open_plant(&args.pair, names, domain)?;
            Forwarder::new(who, &endpoint, link, args).run(timeout)
        }
    }
}

/// Whether a sample ends the run (the plant's last sample).
trait EndsRun {
    fn ends_run(&self) -> bool;
}

impl EndsRun for SensorSample {
    fn ends_run(&self) -> bool {
        self.flags & SENSOR_FLAG_LAST_SAMPLE != 0
    }
}

impl EndsRun for TorqueCommand {
    fn ends_run(&self) -> bool {
        false
    }
}

/// Which way a sample crossed the bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Direction {
    ToRemote,
    ToLocal,
}

/// Whether the plant's last sample has crossed, and its answer after it.
#[derive(Debug, Default)]
struct LastSample {
    crossed: Option<Direction>,
    answered: bool,
}

impl LastSample {
    fn crossed(&mut self, direction: Direction, ends_run: bool) {
        match self.crossed {
            Some(d) if d != direction => self.answered = true,
            None if ends_run => self.crossed = Some(direction),
            _ => {}
        }
    }
}

/// One bridge's loop state.
struct Forwarder<'a, E> {
    who: String,
    endpoint: &'a E,
    link: &'a Link,
    args: &'a Args,
    counts: Counts,
    order: CycleOrder,
    ignored_peers: u64,
}

impl<'a, In, Out> Forwarder<'a, Endpoint<In, Out>>
where
    In: Versioned + EndsRun,
    Out: Versioned + EndsRun,
{
    fn new(who: String, endpoint: &'a Endpoint<In, Out>, link: &'a Link, args: &'a Args) -> Self {
        Self { who, endpoint, link, args, counts: Counts::default(), order: CycleOrder::default(), ignored_peers: 0 }
    }

    /// Forwards `In` from the local process to the other side and `Out` back, until the end.
    fn run(mut self, timeout: Duration) -> Result<ProcessExit, BridgeError> {
        let connect_deadline = Instant::now() + timeout;
        while !self.endpoint.peer_connected() {
            if shutdown::requested() {
                return Ok(ProcessExit::Ok);
            }
            if Instant::now() > connect_deadline {
                return Err(BridgeError::NoLocal);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        // Spin-then-sleep by default, as for the pair's processes: waiting on the event alone was
        // measured worse across hosts, since each event wake-up of a halted vCPU costs more
        // (`docs/performance.md`, "Two hosts").
        let strategy = self.args.wait.strategy();
        // Whose turn: after a local sample went out, the other side's answer is due.
        let mut awaiting_remote = false;
        // The run ends with the plant's last sample and its answer: once both have crossed, the
        // end of either peer is the end of the run, not a failure.
        let mut last = LastSample::default();
        let mut last_local = Instant::now();
        loop {
            // Local → remote.
            let now = clock::monotonic_ns();
            let slice_ns = SLICE.as_nanos() as u64;
            let local = if awaiting_remote {
                self.endpoint.try_receive()?
            } else {
                self.endpoint.wait_receive(strategy, now, now + slice_ns)?
            };
            if let Some(sample) = local {
                self.link.send(&sample)?;
                self.order.sent(sample.cycle());
                self.counts.to_remote += 1;
                awaiting_remote = true;
                last_local = Instant::now();
                last.crossed(Direction::ToRemote, sample.ends_run());
            }
            // Remote → local.
            let wait = if awaiting_remote { SLICE } else { Duration::ZERO };
            let received = self.link.receive::<Out>(wait).map(|payload| {
                payload.and_then(|sample| self.order.take(sample.cycle(), Out::ANSWER).map(|()| sample))
            });
            match received {
                Some(Ok(sample)) => {
                    self.endpoint.send(sample)?;
                    self.counts.to_local += 1;
                    awaiting_remote = false;
                    last.crossed(Direction::ToLocal, sample.ends_run());
                }
                Some(Err(why)) if self.counts.refuse(why) => {
                    console_line!(
                        "{}: warning: refused {} ({why:?}; taken are {} bytes of {} with contract version {}, from the bound peer {}, in cycle order); dropping such payloads and counting them",
                        self.who,
                        why.describe(),
                        size_of::<Out>(),
                        Out::TYPE_NAME,
                        ipc_types::CONTRACT_VERSION,
                        self.link.peer_zid().unwrap_or("?")
                    );
                }
                Some(Err(_)) | None => {}
            }
            self.warn_of_ignored_peers();
            // The ends.
            if shutdown::requested() {
                return Ok(self.report(ProcessExit::Ok));
            }
            if !self.link.remote_alive() {
                if last.answered {
                    return Ok(self.report(ProcessExit::Ok));
                }
                console_line!(
                    "{}: the {:?} side is gone (its bridge left or the link was cut); leaving so that the local process sees its peer gone",
                    self.who,
                    self.args.side().other()
                );
                return Ok(self.report(ProcessExit::PeerGone));
            }
            if last_local.elapsed() > LOCAL_CHECK {
                last_local = Instant::now();
                if self.endpoint.peer_state() != PeerState::Alive {
                    self.endpoint.clean_up_dead_nodes();
                    if last.answered {
                        return Ok(self.report(ProcessExit::Ok));
                    }
                    console_line!("{}: the local process is gone before the end of the run; leaving", self.who);
                    return Ok(self.report(ProcessExit::PeerGone));
                }
            }
        }
    }

    /// One warning line for each other-side bridge that appeared while this one was bound.
    fn warn_of_ignored_peers(&mut self) {
        let count = self.link.ignored_peer_count();
        if count > self.ignored_peers {
            self.ignored_peers = count;
            let newest = self.link.newest_ignored_peer();
            console_line!(
                "{}: warning: another {:?}-side bridge (zenoh id {}) appeared for this pair; ignored: the pair's peer is {}",
                self.who,
                self.args.side().other(),
                newest.as_deref().unwrap_or("?"),
                self.link.peer_zid().unwrap_or("?")
            );
        }
    }

    fn report(&self, exit: ProcessExit) -> ProcessExit {
        let c = &self.counts;
        console_line!(
            "{}: {} samples to the other side, {} to the local process, refused {} (size {}, type {}, version {}, stranger {}, order {}), {} other bridges ignored",
            self.who,
            c.to_remote,
            c.to_local,
            c.refused(),
            c.refused_size,
            c.refused_type,
            c.refused_version,
            c.refused_stranger,
            c.refused_order,
            self.ignored_peers
        );
        let Some(path) = &self.args.stats_out else { return exit };
        let stats = BridgeStats {
            side: self.args.side().word().to_owned(),
            peer: self.link.peer_zid().map(str::to_owned),
            to_remote: c.to_remote,
            to_local: c.to_local,
            refused_size: c.refused_size,
            refused_type: c.refused_type,
            refused_version: c.refused_version,
            refused_stranger: c.refused_stranger,
            refused_order: c.refused_order,
            ignored_bridges: self.link.ignored_peers(),
        };
        match write_json(path, &stats) {
            Ok(()) => exit,
            Err(e) => {
                console_line!("{}: error: cannot write {}: {e}", self.who, path.display());
                ProcessExit::RuntimeFailure
            }
        }
    }
}
