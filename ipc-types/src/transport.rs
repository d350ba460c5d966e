//! The iceoryx2 side of a plant/controller pair: one node per process, a publish-subscribe
//! service per direction, each paired with an event service notified after every send, and the
//! wait strategies that decide how a process waits for its next sample.
//!
//! Both sides build the services with the same settings ([`open_pubsub`], [`open_event`]), so
//! either may start first. The node's signal handling is off: [`crate::shutdown`] owns SIGINT.

use crate::domain::{Domain, DomainError};
use crate::service::ServiceNames;
use crate::{SensorSample, TorqueCommand, clock, shutdown};
use iceoryx2::node::NodeView;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::PortFactory as _;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use std::fmt;

/// The iceoryx2 service flavour used: inter-process, single-threaded ports.
pub type Svc = ipc::Service;

/// Samples a subscriber can queue. The protocol keeps one sample in flight, so more than one
/// queued means the reader fell behind; safe overflow drops the oldest rather than blocking the
/// writer, and the reader notices the gap in cycle numbers.
pub const QUEUE_DEPTH: usize = 4;

/// How a process waits for its next sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitStrategy {
    /// Spin on the subscriber until data or the deadline: lowest latency, one core at 100 %.
    BusyPoll,
    /// Sleep in the kernel on the event service until notified: no CPU, but each wake-up of a
    /// halted vCPU costs tens of µs.
    Event,
    /// Sleep on the event until `spin_ns` before the sample is expected, spin until `spin_ns`
    /// after, then sleep on the event again: near busy-poll latency at a fraction of its CPU.
    SpinThenSleep {
        /// Half-width of the spin window around the expected arrival, ns.
        spin_ns: u64,
    },
}

impl WaitStrategy {
    /// Parses `busy-poll`, `event` or `spin-then-sleep` (with `spin_us` for the latter).
    pub fn parse(name: &str, spin_us: u64) -> Result<Self, String> {
        match name {
            "busy-poll" => Ok(Self::BusyPoll),
            "event" => Ok(Self::Event),
            "spin-then-sleep" => Ok(Self::SpinThenSleep { spin_ns: spin_us * 1000 }),
            other => Err(format!("unknown wait strategy {other:?}; allowed: busy-poll, event, spin-then-sleep")),
        }
    }

    /// How long before a scheduled wake-up the clock owner should stop sleeping and spin the rest
    /// of the way: a timer wake-up of a halted vCPU costs tens of µs, which a spinning strategy
    /// would otherwise add to every publish. Zero for `Event`, which never spins.
    pub fn wake_lead_ns(&self) -> u64 {
        match self {
            Self::Event => 0,
            Self::BusyPoll => 100_000,
            Self::SpinThenSleep { spin_ns } => *spin_ns,
        }
    }

    /// The name [`parse`](Self::parse) accepts.
    pub fn name(&self) -> &'static str {
        match self {
            Self::BusyPoll => "busy-poll",
            Self::Event => "event",
            Self::SpinThenSleep { .. } => "spin-then-sleep",
        }
    }
}

impl fmt::Display for WaitStrategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SpinThenSleep { spin_ns } => write!(f, "spin-then-sleep ({} µs window)", spin_ns / 1000),
            other => f.write_str(other.name()),
        }
    }
}

/// Which end of the pair a process is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Publishes sensor samples, subscribes to torques.
    Plant,
    /// Publishes torques, subscribes to sensor samples.
    Controller,
}

impl Role {
    /// The other end.
    pub fn peer(self) -> Self {
        match self {
            Self::Plant => Self::Controller,
            Self::Controller => Self::Plant,
        }
    }

    /// Node name of this role for `pair`: `plant.<pair>` or `controller.<pair>`.
    pub fn node_name(self, pair: &str) -> String {
        match self {
            Self::Plant => format!("plant.{pair}"),
            Self::Controller => format!("controller.{pair}"),
        }
    }
}

/// Why the transport failed. Context is in the message; the variant says which step.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TransportError {
    /// Creating the node, a service or a port failed.
    Setup {
        /// What was being created, e.g. `service space_arm/pair0/sensor`.
        what: String,
        /// iceoryx2's reason.
        detail: String,
    },
    /// Loaning, sending or notifying failed.
    Send(String),
    /// Receiving or waiting failed.
    Receive(String),
    /// The iceoryx2 domain's directories cannot be used by this user.
    Domain(DomainError),
}

impl fmt::Display for TransportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Setup { what, detail } => write!(f, "cannot create {what}: {detail}"),
            Self::Send(d) => write!(f, "cannot send: {d}"),
            Self::Receive(d) => write!(f, "cannot receive: {d}"),
            Self::Domain(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for TransportError {}

fn setup_err(what: impl Into<String>) -> impl FnOnce(String) -> TransportError {
    let what = what.into();
    move |detail| TransportError::Setup { what, detail }
}

/// Whether the process at the other end is there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerState {
    /// Its node is alive.
    Alive,
    /// Its node exists but its process died (killed, crashed).
    Dead,
    /// No node of that name: not started yet, or exited and cleaned up.
    Absent,
}

/// Opens (or creates) the publish-subscribe service `name` for payload `T` with the pair's
/// settings.
pub fn open_pubsub<T: ZeroCopySend + fmt::Debug + Copy + 'static>(
    node: &Node<Svc>,
    name: &str,
) -> Result<PortFactory<Svc, T, ()>, TransportError> {
    let service_name: ServiceName =
        name.try_into().map_err(|e| setup_err(format!("service name {name}"))(format!("{e:?}")))?;
    node.service_builder(&service_name)
        .publish_subscribe::<T>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(QUEUE_DEPTH)
        .history_size(0)
        .max_publishers(2)
        .max_subscribers(4)
        .max_nodes(8)
        .open_or_create()
        .map_err(|e| setup_err(format!("service {name}"))(format!("{e:?}")))
}

/// Opens (or creates) the event service `name` with the pair's settings.
pub fn open_event(
    node: &Node<Svc>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, TransportError> {
    let service_name: ServiceName =
        name.try_into().map_err(|e| setup_err(format!("service name {name}"))(format!("{e:?}")))?;
    node.service_builder(&service_name)
        .event()
        .max_notifiers(4)
        .max_listeners(4)
        .max_nodes(8)
        .open_or_create()
        .map_err(|e| setup_err(format!("event service {name}"))(format!("{e:?}")))
}

/// One process's end of a pair: receives `In`, sends `Out`.
pub struct Endpoint<In: ZeroCopySend + fmt::Debug + Copy + 'static, Out: ZeroCopySend + fmt::Debug + Copy + 'static> {
    role: Role,
    peer_node_name: String,
    node: Node<Svc>,
    inbox_service: PortFactory<Svc, In, ()>,
    outbox_service: PortFactory<Svc, Out, ()>,
    subscriber: Subscriber<Svc, In, ()>,
    listener: Listener<Svc>,
    publisher: Publisher<Svc, Out, ()>,
    notifier: Notifier<Svc>,
    /// How late sleeps on the event wake up when no event comes (spin-then-sleep starts its
    /// spin that much earlier).
    wake_latency: std::cell::Cell<clock::WakeLatency>,
}

/// The plant's end: receives torques, sends sensor samples.
pub type PlantEndpoint = Endpoint<TorqueCommand, SensorSample>;
/// The controller's end: receives sensor samples, sends torques.
pub type ControllerEndpoint = Endpoint<SensorSample, TorqueCommand>;

impl<In: ZeroCopySend + fmt::Debug + Copy + 'static, Out: ZeroCopySend + fmt::Debug + Copy + 'static>
    Endpoint<In, Out>
{
    fn open_role(role: Role, pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, TransportError> {
        domain.check_access().map_err(TransportError::Domain)?;
        let node_name_text = role.node_name(pair);
        let node_name = NodeName::new(&node_name_text)
            .map_err(|e| setup_err(format!("node name {node_name_text}"))(format!("{e:?}")))?;
        let node = NodeBuilder::new()
            .config(&domain.config())
            .name(&node_name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Svc>()
            .map_err(|e| setup_err(format!("node {node_name_text}"))(format!("{e:?}")))?;
        let (inbox, inbox_event, outbox, outbox_event) = match role {
            Role::Plant => (&names.torque, &names.torque_event, &names.sensor, &names.sensor_event),
            Role::Controller => (&names.sensor, &names.sensor_event, &names.torque, &names.torque_event),
        };
        let inbox_service = open_pubsub::<In>(&node, inbox)?;
        let outbox_service = open_pubsub::<Out>(&node, outbox)?;
        let subscriber = inbox_service
            .subscriber_builder()
            .buffer_size(QUEUE_DEPTH)
            .create()
            .map_err(|e| setup_err(format!("subscriber of {inbox}"))(format!("{e:?}")))?;
        let publisher = outbox_service
            .publisher_builder()
            .create()
            .map_err(|e| setup_err(format!("publisher of {outbox}"))(format!("{e:?}")))?;
        let listener = open_event(&node, inbox_event)?
            .listener_builder()
            .create()
            .map_err(|e| setup_err(format!("listener of {inbox_event}"))(format!("{e:?}")))?;
        let notifier = open_event(&node, outbox_event)?
            .notifier_builder()
            .create()
            .map_err(|e| setup_err(format!("notifier of {outbox_event}"))(format!("{e:?}")))?;
        Ok(Self {
            role,
            peer_node_name: role.peer().node_name(pair),
            node,
            inbox_service,
            outbox_service,
            subscriber,
            listener,
            publisher,
            notifier,
            wake_latency: std::cell::Cell::new(clock::WakeLatency::default()),
        })
    }

    /// This end's role.
    pub fn role(&self) -> Role {
        self.role
    }

    /// Publishes `value` and notifies the peer's listener. Real-time safe: shared-memory loan
    /// and send (no allocation), one event notification.
    #[inline]
    pub fn send(&self, value: Out) -> Result<(), TransportError> {
        let sample = self.publisher.loan_uninit().map_err(|e| TransportError::Send(format!("loan: {e:?}")))?;
        sample.write_payload(value).send().map_err(|e| TransportError::Send(format!("{e:?}")))?;
        self.notifier.notify().map_err(|e| TransportError::Send(format!("notify: {e:?}")))?;
        Ok(())
    }

    /// Takes the oldest queued sample, if any, copying it out of shared memory.
    #[inline]
    pub fn try_receive(&self) -> Result<Option<In>, TransportError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => Ok(Some(*sample)),
            Ok(None) => Ok(None),
            Err(e) => Err(TransportError::Receive(format!("{e:?}"))),
        }
    }

    /// Drops pending event notifications (they are only wake-up hints; the data is in the
    /// subscriber queue).
    #[inline]
    fn drain_events(&self) {
        let _ = self.listener.try_wait(|_| {});
    }

    /// Sleeps on the event service until notified or `until_ns`, then drains the notifications.
    ///
    /// Not `Listener::timed_wait`: that sets `SO_RCVTIMEO`, which the kernel rounds to whole
    /// jiffies (4 ms at HZ = 250), so a 0.9 ms wait can last 4 ms. `ppoll` on the listener's file
    /// descriptor takes a high-resolution timeout and wakes on the same notification.
    #[inline]
    fn sleep_on_event(&self, until_ns: u64) -> Result<(), TransportError> {
        let now = clock::monotonic_ns();
        if until_ns > now {
            let wait = until_ns - now;
            let timeout = libc::timespec {
                tv_sec: (wait / 1_000_000_000) as libc::time_t,
                tv_nsec: (wait % 1_000_000_000) as libc::c_long,
            };
            // SAFETY: the descriptor belongs to `self.listener`, which outlives the call.
            let fd = unsafe { self.listener.file_descriptor().native_handle() };
            let mut pollfd = libc::pollfd { fd, events: libc::POLLIN, revents: 0 };
            // SAFETY: one valid pollfd, a valid timespec, no signal mask.
            let rc = unsafe { libc::ppoll(&mut pollfd, 1, &timeout, std::ptr::null()) };
            if rc < 0 && std::io::Error::last_os_error().raw_os_error() != Some(libc::EINTR) {
                return Err(TransportError::Receive(format!("ppoll: {}", std::io::Error::last_os_error())));
            }
        }
        self.drain_events();
        Ok(())
    }

    /// Waits for the next sample with `strategy` until `deadline_ns` (`CLOCK_MONOTONIC`).
    /// `expected_ns` is when the sample should arrive (spin-then-sleep centres its spin window
    /// there; pass "now" when it is due at once). Returns `None` at the deadline or on Ctrl-C.
    ///
    /// Real-time safe: no allocation; the only syscalls are the event waits.
    pub fn wait_receive(
        &self,
        strategy: WaitStrategy,
        expected_ns: u64,
        deadline_ns: u64,
    ) -> Result<Option<In>, TransportError> {
        loop {
            if let Some(v) = self.try_receive()? {
                self.drain_events();
                return Ok(Some(v));
            }
            let now = clock::monotonic_ns();
            if now >= deadline_ns || shutdown::requested() {
                return Ok(None);
            }
            match strategy {
                WaitStrategy::BusyPoll => std::hint::spin_loop(),
                // Sleep in slices of at most 50 ms so Ctrl-C is noticed.
                WaitStrategy::Event => self.sleep_on_event(deadline_ns.min(now + 50_000_000))?,
                WaitStrategy::SpinThenSleep { spin_ns } => {
                    let mut wake = self.wake_latency.get();
                    let spin_from = expected_ns.saturating_sub(spin_ns + wake.estimate_ns());
                    let spin_until = expected_ns.saturating_add(spin_ns);
                    if now < spin_from {
                        let target = spin_from.min(deadline_ns).min(now + 50_000_000);
                        self.sleep_on_event(target)?;
                        // Woken early by an event counts as no oversleep.
                        wake.observe(target, clock::monotonic_ns());
                        self.wake_latency.set(wake);
                    } else if now < spin_until {
                        std::hint::spin_loop();
                    } else {
                        self.sleep_on_event(deadline_ns.min(now + 50_000_000))?;
                    }
                }
            }
        }
    }

    /// Whether the peer has its ports on both services (publisher on our inbox, subscriber on
    /// our outbox).
    pub fn peer_connected(&self) -> bool {
        self.inbox_service.dynamic_config().number_of_publishers() >= 1
            && self.outbox_service.dynamic_config().number_of_subscribers() >= 1
    }

    /// Looks up the peer's node. Not for the 1 kHz path: it lists the node directory.
    pub fn peer_state(&self) -> PeerState {
        let mut state = PeerState::Absent;
        let _ = Node::<Svc>::list(self.node.config(), |node| {
            let name_matches = |details: &Option<iceoryx2::node::NodeDetails>| {
                details.as_ref().is_some_and(|d| d.name().as_str() == self.peer_node_name)
            };
            match &node {
                NodeState::Alive(view) if name_matches(view.details()) => {
                    state = PeerState::Alive;
                    return CallbackProgression::Stop;
                }
                NodeState::Dead(view) if name_matches(view.details()) => state = PeerState::Dead,
                _ => {}
            }
            CallbackProgression::Continue
        });
        state
    }

    /// Removes what dead nodes left behind (so a restarted pair starts clean).
    pub fn clean_up_dead_nodes(&self) {
        let _ = self.node.try_cleanup_dead_nodes();
    }
}

impl PlantEndpoint {
    /// Opens the plant's end of pair `pair` in `domain`.
    pub fn open_plant(pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, TransportError> {
        Self::open_role(Role::Plant, pair, names, domain)
    }
}

impl ControllerEndpoint {
    /// Opens the controller's end of pair `pair` in `domain`.
    pub fn open_controller(pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, TransportError> {
        Self::open_role(Role::Controller, pair, names, domain)
    }
}
