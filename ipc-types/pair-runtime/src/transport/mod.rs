//! The iceoryx2 side of a plant/controller pair: one node per process, a publish-subscribe
//! service per direction, each paired with an event service notified after every send, and the
//! wait strategies that decide how a process waits for its next sample.
//!
//! Both sides build the services with the same settings ([`open_pubsub`], [`open_event`]), so
//! either may start first. The node's signal handling is off: [`crate::shutdown`] owns SIGINT.

mod error;
mod strangers;

pub use error::{OpenError, ReceiveError, SendError};
pub use strangers::{Stranger, StrangerWatch};

use crate::domain::Domain;
use crate::wait::{WaitAction, WaitStrategy, next_action};
use crate::wire::Wire;
use crate::{clock, shutdown};
use iceoryx2::node::NodeView;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::PortFactory as _;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use ipc_types::{SensorSample, ServiceNames, TorqueCommand, WirePayload};

/// The iceoryx2 service flavour used: inter-process, single-threaded ports.
pub type Svc = ipc::Service;

/// Samples a subscriber can queue. The protocol keeps one sample in flight, so more than one
/// queued means the reader fell behind; safe overflow drops the oldest rather than blocking the
/// writer, and the reader notices the gap in cycle numbers.
pub const QUEUE_DEPTH: usize = 4;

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
pub fn open_pubsub<T: WirePayload>(node: &Node<Svc>, name: &str) -> Result<PortFactory<Svc, Wire<T>, ()>, OpenError> {
    let service_name = service_name(name)?;
    node.service_builder(&service_name)
        .publish_subscribe::<Wire<T>>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(QUEUE_DEPTH)
        .history_size(0)
        .max_publishers(1)
        .max_subscribers(4)
        .max_nodes(8)
        .open_or_create()
        .map_err(|source| OpenError::PubSubService { service: name.to_owned(), source })
        .and_then(|service| {
            // One publisher per direction is what makes a pair exclusive: a second plant or
            // controller, or a stranger, cannot publish into it. A service someone else created
            // with room for more is refused rather than shared.
            let allowed = service.static_config().max_publishers();
            if allowed == 1 { Ok(service) } else { Err(OpenError::NotExclusive { service: name.to_owned(), allowed }) }
        })
}

fn service_name(name: &str) -> Result<ServiceName, OpenError> {
    name.try_into().map_err(|_| OpenError::InvalidName { what: "service name", name: name.to_owned() })
}

/// Opens (or creates) the event service `name` with the pair's settings.
pub fn open_event(
    node: &Node<Svc>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, OpenError> {
    let service_name = service_name(name)?;
    node.service_builder(&service_name)
        .event()
        .max_notifiers(4)
        .max_listeners(4)
        .max_nodes(8)
        .open_or_create()
        .map_err(|source| OpenError::EventService { service: name.to_owned(), source })
}

/// The longest stretch a wait was kept from running: see [`Endpoint::last_wait_stall_ns`].
#[derive(Debug, Clone, Copy)]
struct StallMeter {
    /// The last time the wait was seen running, ns.
    last_ns: u64,
    /// The longest gap so far, ns.
    longest_ns: u64,
}

impl StallMeter {
    fn start(now_ns: u64) -> Self {
        Self { last_ns: now_ns, longest_ns: 0 }
    }

    /// The wait ran at `now_ns`: the time since it last ran was a stall.
    #[inline]
    fn running_at(&mut self, now_ns: u64) {
        self.longest_ns = self.longest_ns.max(now_ns.saturating_sub(self.last_ns));
        self.last_ns = now_ns;
    }

    /// A sleep planned until `until_ns` returned at `woke_ns`: the time asleep is not a stall,
    /// the wake-up past its time is.
    #[inline]
    fn slept_until(&mut self, until_ns: u64, woke_ns: u64) {
        self.longest_ns = self.longest_ns.max(woke_ns.saturating_sub(until_ns.max(self.last_ns)));
        self.last_ns = woke_ns;
    }
}

/// One process's end of a pair: receives `In`, sends `Out`.
pub struct Endpoint<In: WirePayload, Out: WirePayload> {
    role: Role,
    peer_node_name: String,
    node: Node<Svc>,
    inbox_service: PortFactory<Svc, Wire<In>, ()>,
    outbox_service: PortFactory<Svc, Wire<Out>, ()>,
    subscriber: Subscriber<Svc, Wire<In>, ()>,
    listener: Listener<Svc>,
    publisher: Publisher<Svc, Wire<Out>, ()>,
    notifier: Notifier<Svc>,
    /// How late sleeps on the event wake up when no event comes (spin-then-sleep starts its
    /// spin that much earlier).
    wake_latency: std::cell::Cell<clock::WakeLatency>,
    /// The longest time the last wait was kept from running, ns ([`Endpoint::last_wait_stall_ns`]).
    last_wait_stall_ns: std::cell::Cell<u64>,
    /// A shared-memory slot loaned ahead of the next send ([`Endpoint::prepare_send`]).
    prepared: std::cell::Cell<Option<OutboxSlot<Out>>>,
}

/// The process id of a live node named `name`, if there is one.
fn live_node_pid(config: &iceoryx2::config::Config, name: &str) -> Option<u32> {
    let mut pid = None;
    let _ = Node::<Svc>::list(config, |node| {
        if let NodeState::Alive(view) = &node
            && view.details().as_ref().is_some_and(|d| d.name().as_str() == name)
        {
            pid = Some(view.id().pid::<Svc>().map_or(0, |p| p.value() as u32));
            return CallbackProgression::Stop;
        }
        CallbackProgression::Continue
    });
    pid
}

/// A loaned, not yet written shared-memory slot for a sample of type `T`.
type OutboxSlot<T> = iceoryx2::sample_mut_uninit::SampleMutUninit<Svc, std::mem::MaybeUninit<Wire<T>>, ()>;

/// The plant's end: receives torques, sends sensor samples.
pub type PlantEndpoint = Endpoint<TorqueCommand, SensorSample>;
/// The controller's end: receives sensor samples, sends torques.
pub type ControllerEndpoint = Endpoint<SensorSample, TorqueCommand>;

impl<In: WirePayload, Out: WirePayload> Endpoint<In, Out> {
    fn open_role(role: Role, pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, OpenError> {
        domain.check_access()?;
        let node_name_text = role.node_name(pair);
        let node_name = NodeName::new(&node_name_text)
            .map_err(|_| OpenError::InvalidName { what: "node name", name: node_name_text.clone() })?;
        let config = domain.config();
        if let Some(pid) = live_node_pid(&config, &node_name_text) {
            return Err(OpenError::RoleTaken { node: node_name_text, pid });
        }
        let node = NodeBuilder::new()
            .config(&config)
            .name(&node_name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Svc>()
            .map_err(|source| OpenError::Node { node: node_name_text.clone(), source })?;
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
            .map_err(|source| OpenError::Subscriber { service: inbox.clone(), source })?;
        let publisher = outbox_service.publisher_builder().create().map_err(|source| match source {
            iceoryx2::port::publisher::PublisherCreateError::ExceedsMaxSupportedPublishers => {
                OpenError::PublisherTaken { service: outbox.clone() }
            }
            source => OpenError::Publisher { service: outbox.clone(), source },
        })?;
        let listener = open_event(&node, inbox_event)?
            .listener_builder()
            .create()
            .map_err(|source| OpenError::Listener { service: inbox_event.clone(), source })?;
        let notifier = open_event(&node, outbox_event)?
            .notifier_builder()
            .create()
            .map_err(|source| OpenError::Notifier { service: outbox_event.clone(), source })?;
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
            last_wait_stall_ns: std::cell::Cell::new(0),
            prepared: std::cell::Cell::new(None),
        })
    }

    /// This end's role.
    pub fn role(&self) -> Role {
        self.role
    }

    /// Publishes `value`, then notifies the peer's listener (the contract: every send is followed
    /// by a notification, for peers that sleep on the event). The data is visible to a polling
    /// peer before the notification is made, so a spinning peer never waits for it.
    /// Real-time safe: a shared-memory write (no allocation) and one event notification.
    #[inline]
    pub fn send(&self, value: Out) -> Result<(), SendError> {
        self.publish(value)?;
        self.notifier.notify().map_err(SendError::Notify)?;
        Ok(())
    }

    /// Makes `value` visible to the peer's subscriber, in the slot [`prepare_send`] loaned if
    /// there is one. Without the notification that [`send`] adds: for callers that notify later.
    ///
    /// [`prepare_send`]: Self::prepare_send
    /// [`send`]: Self::send
    #[inline]
    pub fn publish(&self, value: Out) -> Result<(), SendError> {
        let slot = match self.prepared.take() {
            Some(slot) => slot,
            None => self.publisher.loan_uninit().map_err(SendError::Loan)?,
        };
        slot.write_payload(Wire(value)).send().map_err(SendError::Deliver)?;
        Ok(())
    }

    /// Notifies the peer's listener of a sample [`publish`](Self::publish) made visible.
    #[inline]
    pub fn notify(&self) -> Result<(), SendError> {
        self.notifier.notify().map(|_| ()).map_err(SendError::Notify)
    }

    /// Loans the shared-memory slot of the next send now, while there is time to spare (before a
    /// sample is due), so that the send itself only writes and publishes. Idempotent.
    #[inline]
    pub fn prepare_send(&self) -> Result<(), SendError> {
        let slot = match self.prepared.take() {
            Some(slot) => slot,
            None => self.publisher.loan_uninit().map_err(SendError::Loan)?,
        };
        self.prepared.set(Some(slot));
        Ok(())
    }

    /// Takes the oldest queued sample, if any, copying it out of shared memory.
    #[inline]
    pub fn try_receive(&self) -> Result<Option<In>, ReceiveError> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => Ok(Some(sample.0)),
            Ok(None) => Ok(None),
            Err(e) => Err(ReceiveError::Take(e)),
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
    fn sleep_on_event(&self, until_ns: u64) -> Result<(), ReceiveError> {
        // Notifications are drained here, before sleeping, not after each receive: the drain is a
        // syscall and has no place between a sample's arrival and its use. A sample whose
        // notification the drain just took is caught by the check that follows.
        self.drain_events();
        if self.subscriber.has_samples().unwrap_or(true) {
            return Ok(());
        }
        let now = clock::monotonic_ns();
        if until_ns > now {
            let wait = until_ns - now;
            let timeout = libc::timespec {
                tv_sec: (wait / 1_000_000_000) as libc::time_t,
                tv_nsec: (wait % 1_000_000_000) as libc::c_long,
            };
            // SAFETY: `native_handle`'s rules: the descriptor is neither closed nor kept past this
            // one `ppoll` below, and `self.listener`, which owns it, outlives that call.
            let fd = unsafe { self.listener.file_descriptor().native_handle() };
            let mut pollfd = libc::pollfd { fd, events: libc::POLLIN, revents: 0 };
            // SAFETY: `&mut pollfd` is one live, writable pollfd (count 1), `&timeout` a live
            // timespec ppoll only reads, and the null signal mask means "keep the current one".
            let rc = unsafe { libc::ppoll(&mut pollfd, 1, &timeout, std::ptr::null()) };
            if rc < 0 {
                let error = std::io::Error::last_os_error();
                if error.raw_os_error() != Some(libc::EINTR) {
                    return Err(ReceiveError::Poll(error));
                }
            }
        }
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
    ) -> Result<Option<In>, ReceiveError> {
        self.wait_receive_then(strategy, expected_ns, deadline_ns, || {})
    }

    /// [`wait_receive`](Self::wait_receive), calling `on_spin` once when the wait starts to spin
    /// (the sample is due soon): the place to warm the caches the answer will need and to
    /// [`prepare_send`](Self::prepare_send), off the path from the sample's arrival to its use.
    pub fn wait_receive_then(
        &self,
        strategy: WaitStrategy,
        expected_ns: u64,
        deadline_ns: u64,
        mut on_spin: impl FnMut(),
    ) -> Result<Option<In>, ReceiveError> {
        let mut spinning = false;
        // How long the wait was kept from running while it should have run, as
        // `hwlatdetect`/`jitterdebugger` measure it: the gap between two clock reads of the spin
        // (a preemption or a stopped vCPU), or a sleep's wake-up past its time.
        let mut stall = StallMeter::start(clock::monotonic_ns());
        loop {
            if let Some(v) = self.try_receive()? {
                self.last_wait_stall_ns.set(stall.longest_ns);
                return Ok(Some(v));
            }
            if shutdown::requested() {
                self.last_wait_stall_ns.set(stall.longest_ns);
                return Ok(None);
            }
            let mut wake = self.wake_latency.get();
            let now = clock::monotonic_ns();
            stall.running_at(now);
            match next_action(strategy, now, expected_ns, deadline_ns, wake.estimate_ns()) {
                WaitAction::GiveUp => {
                    self.last_wait_stall_ns.set(stall.longest_ns);
                    return Ok(None);
                }
                poll @ (WaitAction::Spin | WaitAction::Yield) => {
                    if !spinning {
                        spinning = true;
                        on_spin();
                    }
                    if poll == WaitAction::Yield {
                        // SAFETY: sched_yield has no preconditions; it cannot fail on Linux.
                        unsafe { libc::sched_yield() };
                    } else {
                        std::hint::spin_loop();
                    }
                }
                WaitAction::SleepUntil { until_ns, before_spin_window } => {
                    self.sleep_on_event(until_ns)?;
                    let woke_ns = clock::monotonic_ns();
                    stall.slept_until(until_ns, woke_ns);
                    if before_spin_window {
                        // Woken early by an event counts as no oversleep.
                        wake.observe(until_ns, woke_ns);
                        self.wake_latency.set(wake);
                    }
                }
            }
        }
    }

    /// The longest time the last [`wait_receive`](Self::wait_receive) was kept from running
    /// while it should have been running, ns: the largest gap between two consecutive clock reads
    /// while it spun, or a sleep's wake-up past its planned time (a sleep woken by the event
    /// counts as no stall). Tells "the machine stopped us for 4 ms" from "we were slow".
    pub fn last_wait_stall_ns(&self) -> u64 {
        self.last_wait_stall_ns.get()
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
    pub fn open_plant(pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, OpenError> {
        Self::open_role(Role::Plant, pair, names, domain)
    }
}

impl ControllerEndpoint {
    /// Opens the controller's end of pair `pair` in `domain`.
    pub fn open_controller(pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, OpenError> {
        Self::open_role(Role::Controller, pair, names, domain)
    }
}

#[cfg(test)]
mod stall_meter_tests {
    use super::StallMeter;

    #[test]
    fn a_gap_between_spins_is_a_stall_and_a_planned_sleep_is_not() {
        let mut m = StallMeter::start(1_000);
        m.running_at(1_200);
        m.running_at(1_300);
        assert_eq!(m.longest_ns, 200);
        // Asleep from 1 300 until 50 000 as planned, woken at 50 100: 100 ns late.
        m.slept_until(50_000, 50_100);
        assert_eq!(m.longest_ns, 200);
        // Stopped for 4 ms between two spins.
        m.running_at(50_200);
        m.running_at(4_050_200);
        assert_eq!(m.longest_ns, 4_000_000);
        // A sleep that woke 9 ms past its time.
        m.slept_until(5_000_000, 14_000_000);
        assert_eq!(m.longest_ns, 9_000_000);
        // Woken early by the event: no stall.
        let mut m = StallMeter::start(0);
        m.slept_until(1_000_000, 10_000);
        assert_eq!(m.longest_ns, 0);
    }
}
