//! What can go wrong at each step of the transport, one enum per operation. iceoryx2's own
//! errors are kept as the source; nothing here allocates on the send and receive paths.

use crate::domain::DomainError;
use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::listener::ListenerCreateError;
use iceoryx2::port::notifier::{NotifierCreateError, NotifierNotifyError};
use iceoryx2::port::publisher::PublisherCreateError;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::port::{LoanError, ReceiveError as Iox2ReceiveError, SendError as Iox2SendError};
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;
use thiserror::Error;

/// Why an endpoint could not be opened. Not on the 1 kHz path: variants carry the names.
#[derive(Debug, Error)]
pub enum OpenError {
    /// The domain's directories belong to another user.
    #[error(transparent)]
    Domain(#[from] DomainError),
    /// A node, service or port name is not valid for iceoryx2.
    #[error("{what} {name:?} is not a valid iceoryx2 name")]
    InvalidName {
        /// `node name` or `service name`.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A live process already plays this role of the pair (a second copy started by mistake?).
    #[error(
        "pair role {node} is already played by a live process (pid {pid}); stop it first, or give this \
         one another --pair"
    )]
    RoleTaken {
        /// The role's node name, e.g. `plant.pair0`.
        node: String,
        /// That process's id.
        pid: u32,
    },
    /// The pair's publish-subscribe service admits more than one publisher (someone else created
    /// it), so the pair would not be exclusive.
    #[error(
        "service {service} admits {allowed} publishers, but a pair admits exactly 1: it was created by \
         another program; stop it, or use another --pair or --domain"
    )]
    NotExclusive {
        /// The service name.
        service: String,
        /// Its publisher limit.
        allowed: usize,
    },
    /// The service's one publisher is taken: another process publishes into this pair.
    #[error(
        "service {service} already has its one publisher: another process publishes into this pair (a \
         second copy, or a stranger); stop it, or use another --pair"
    )]
    PublisherTaken {
        /// The service name.
        service: String,
    },
    /// Creating the node failed.
    #[error("cannot create node {node}: {source:?}")]
    Node {
        /// The node name.
        node: String,
        /// iceoryx2's reason.
        #[source]
        source: NodeCreationFailure,
    },
    /// Opening or creating a publish-subscribe service failed (e.g. a peer registered another
    /// payload type or layout under the same name).
    #[error("cannot open or create service {service}: {source:?}")]
    PubSubService {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: PublishSubscribeOpenOrCreateError,
    },
    /// Opening or creating an event service failed.
    #[error("cannot open or create event service {service}: {source:?}")]
    EventService {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: EventOpenOrCreateError,
    },
    /// Creating the subscriber failed.
    #[error("cannot create the subscriber of {service}: {source:?}")]
    Subscriber {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: SubscriberCreateError,
    },
    /// Creating the publisher failed (e.g. the service's publisher limit is reached).
    #[error("cannot create the publisher of {service}: {source:?}")]
    Publisher {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: PublisherCreateError,
    },
    /// Creating the listener failed.
    #[error("cannot create the listener of {service}: {source:?}")]
    Listener {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: ListenerCreateError,
    },
    /// Creating the notifier failed.
    #[error("cannot create the notifier of {service}: {source:?}")]
    Notifier {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: NotifierCreateError,
    },
}

impl OpenError {
    /// Whether the opening was refused for a reason the user can fix before starting (a domain
    /// this user cannot use, a role or publisher already taken, a service open to more), rather
    /// than a failure of the transport.
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            Self::Domain(_) | Self::RoleTaken { .. } | Self::NotExclusive { .. } | Self::PublisherTaken { .. }
        )
    }
}

/// Why a sample could not be sent. Allocation-free: every variant is `Copy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum SendError {
    /// No shared-memory slot could be loaned.
    #[error("cannot loan a sample: {0:?}")]
    Loan(#[source] LoanError),
    /// The loaned sample could not be delivered.
    #[error("cannot send: {0:?}")]
    Deliver(#[source] Iox2SendError),
    /// The peer's listener could not be notified.
    #[error("cannot notify the peer: {0:?}")]
    Notify(#[source] NotifierNotifyError),
}

/// Why receiving or waiting failed. Allocation-free.
#[derive(Debug, Error)]
pub enum ReceiveError {
    /// The subscriber could not take a sample.
    #[error("cannot receive: {0:?}")]
    Take(#[source] Iox2ReceiveError),
    /// Waiting on the event's file descriptor failed.
    #[error("cannot wait for the peer's event: {0}")]
    Poll(#[source] std::io::Error),
}
