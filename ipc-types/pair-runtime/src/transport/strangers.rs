//! Watching for strangers: processes that are not the pair's plant or controller but have
//! opened the pair's services (to read its samples, or to try to publish into them).
//!
//! One publisher per direction already keeps a stranger from publishing (see
//! [`super::open_pubsub`]): its samples are never answered and its commands never applied. This
//! watch makes the attempt visible: it lists the nodes registered at the pair's services and
//! names every one that is neither `plant.<pair>` nor `controller.<pair>`. It reads service
//! and node files, so it runs on a helper thread, never on the 1 kHz path. A stranger that
//! opens and leaves between two looks is not seen.

use super::{OpenError, Role, Svc};
use crate::domain::Domain;
use iceoryx2::node::{NodeState, NodeView};
use iceoryx2::prelude::*;
use ipc_types::ServiceNames;
use serde::{Deserialize, Serialize};

/// A process seen on the pair's services that is not one of the pair.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stranger {
    /// Its process id (0 if iceoryx2 could not tell).
    pub pid: u32,
    /// Its iceoryx2 node name ("" for an unnamed node).
    pub node: String,
    /// Every pair service it was seen on, over all looks (a stranger that opens its
    /// services one by one may be first seen between two of them).
    pub services: Vec<String>,
}

impl std::fmt::Display for Stranger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "pid {} (node \"{}\") on {}", self.pid, self.node, self.services.join(", "))
    }
}

/// Looks at who is registered at a pair's services.
pub struct StrangerWatch {
    config: iceoryx2::config::Config,
    services: Vec<(String, ServiceName, MessagingPattern)>,
    pair_nodes: [String; 2],
    seen: Vec<Stranger>,
}

impl StrangerWatch {
    /// A watch over pair `pair`'s four services in `domain`.
    pub fn new(pair: &str, names: &ServiceNames, domain: &Domain) -> Result<Self, OpenError> {
        let name = |n: &String| {
            ServiceName::new(n).map_err(|_| OpenError::InvalidName { what: "service name", name: n.clone() })
        };
        let mut services = Vec::new();
        for n in [&names.sensor, &names.torque] {
            services.push((n.clone(), name(n)?, MessagingPattern::PublishSubscribe));
        }
        for n in [&names.sensor_event, &names.torque_event] {
            services.push((n.clone(), name(n)?, MessagingPattern::Event));
        }
        Ok(Self {
            config: domain.config(),
            services,
            pair_nodes: [Role::Plant.node_name(pair), Role::Controller.node_name(pair)],
            seen: Vec::new(),
        })
    }

    /// Looks once; returns the strangers seen for the first time (by process and node name)
    /// and adds the services a known stranger opened since to its entry in [`Self::seen`].
    pub fn scan(&mut self) -> Vec<Stranger> {
        let mut now: Vec<Stranger> = Vec::new();
        for (label, service, pattern) in &self.services {
            let Ok(Some(details)) = Svc::details(service, &self.config, *pattern) else { continue };
            for node in details.dynamic_details.iter().flat_map(|d| &d.nodes) {
                let NodeState::Alive(view) = node else { continue };
                let name = view.details().as_ref().map(|d| d.name().as_str().to_owned()).unwrap_or_default();
                if self.pair_nodes.contains(&name) {
                    continue;
                }
                let pid = view.id().pid::<Svc>().map_or(0, |p| p.value() as u32);
                match now.iter_mut().find(|s| s.pid == pid && s.node == name) {
                    Some(s) => s.services.push(label.clone()),
                    None => now.push(Stranger { pid, node: name, services: vec![label.clone()] }),
                }
            }
        }
        let mut first_seen = Vec::new();
        for stranger in now {
            match self.seen.iter_mut().find(|old| old.pid == stranger.pid && old.node == stranger.node) {
                Some(old) => {
                    for service in stranger.services {
                        if !old.services.contains(&service) {
                            old.services.push(service);
                        }
                    }
                }
                None => first_seen.push(stranger),
            }
        }
        self.seen.extend(first_seen.iter().cloned());
        first_seen
    }

    /// Every stranger seen so far.
    pub fn seen(&self) -> &[Stranger] {
        &self.seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::Wire;

    /// A stranger first seen on one service and later on another keeps one entry with both.
    #[test]
    fn a_stranger_seen_between_two_opens_is_recorded_on_both_services() {
        let pair = format!("stranger-watch-{}", std::process::id());
        let names = ServiceNames::new("space_arm", &pair).unwrap();
        let domain = Domain::iceoryx2_default();
        let mut watch = StrangerWatch::new(&pair, &names, &domain).unwrap();
        let node = NodeBuilder::new().config(&domain.config()).create::<Svc>().unwrap();
        let open = |n: &str| {
            node.service_builder(&ServiceName::new(n).unwrap())
                .publish_subscribe::<Wire<ipc_types::SensorSample>>()
                .open_or_create()
                .unwrap()
        };
        let _sensor = open(&names.sensor);
        let first = watch.scan();
        assert_eq!(first.len(), 1, "{first:?}");
        assert_eq!(first[0].services, vec![names.sensor.clone()]);
        let _torque = open(&names.torque);
        assert!(watch.scan().is_empty(), "a known stranger is not reported twice");
        assert_eq!(watch.seen().len(), 1);
        assert_eq!(watch.seen()[0].services, vec![names.sensor.clone(), names.torque.clone()]);
        assert_eq!(watch.seen()[0].pid, std::process::id());
    }
}
