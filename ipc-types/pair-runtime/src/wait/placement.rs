//! Where a process runs decides whether its default wait may spin.
//!
//! A spin window only pays when the spinning thread has a CPU to itself. Unpinned, or sharing
//! its CPU with the peer or another pair's loop, the spin takes the CPU that the peer (or that
//! loop) needs to publish and compute: against a Python plant of another design, the default
//! window missed several times as often as event waits (issue 21; `docs/performance.md`). So the
//! default strategy adapts, once at start, to what the process observed of its
//! placement ([`Placement::observe`]); a strategy given on the command line is kept as given.
//! The choice ([`place`]) is a pure function of the observation, tested here.

use super::WaitStrategy;
use std::fmt;

/// What a process observed of where it runs, after its real-time setup.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Placement {
    /// The one CPU the thread's affinity mask allows, if it allows exactly one: pinned by the
    /// real-time setup (`--cpu`) or by whoever started the process (`taskset`, a container).
    pub pinned_cpu: Option<usize>,
    /// CPUs the thread's affinity mask allows.
    pub allowed_cpus: usize,
    /// CPUs online.
    pub online_cpus: usize,
    /// The CPU the peer's loop is pinned to, if the launcher said (`--peer-cpu`).
    pub peer_cpu: Option<usize>,
    /// Loops of other pairs the launcher pinned to this process's CPU (`--other-loops-on-cpu`).
    pub other_loops_on_cpu: usize,
    /// A lockstep run: the pair alternates and has no deadline, so a spin on a shared CPU yields
    /// it at each poll rather than giving way to event waits ([`place`]).
    pub lockstep: bool,
}

impl Placement {
    /// Observes the calling thread's affinity mask and the CPUs online; the rest is what the
    /// launcher said (`peer_cpu`, `other_loops_on_cpu`) and the run's mode (`lockstep`). Call it
    /// after [`crate::realtime::apply`], which may pin the thread.
    pub fn observe(peer_cpu: Option<usize>, other_loops_on_cpu: usize, lockstep: bool) -> Self {
        // SAFETY: a zeroed cpu_set_t is a valid empty set; pid 0 is the calling thread and the
        // size passed is the set's size; CPU_ISSET reads within the set.
        let allowed: Vec<usize> = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            if libc::sched_getaffinity(0, size_of::<libc::cpu_set_t>(), &mut set) == 0 {
                (0..libc::CPU_SETSIZE as usize).filter(|&cpu| libc::CPU_ISSET(cpu, &set)).collect()
            } else {
                Vec::new()
            }
        };
        // SAFETY: sysconf has no memory-safety preconditions.
        let online = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) }.max(1) as usize;
        Self {
            pinned_cpu: (allowed.len() == 1).then(|| allowed[0]),
            // A mask that cannot be read is taken as "every CPU": not pinned.
            allowed_cpus: if allowed.is_empty() { online } else { allowed.len() },
            online_cpus: online,
            peer_cpu,
            other_loops_on_cpu,
            lockstep,
        }
    }
}

/// Why the default's spin was dropped: for event waits in real time, for yielding polls in
/// lockstep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpinDropped {
    /// The thread may run on several CPUs, so no CPU is its own.
    NotPinned {
        /// CPUs its affinity mask allows.
        allowed_cpus: usize,
    },
    /// The machine has one CPU: the peer runs on it too.
    OneCpu,
    /// Nobody said where the peer runs (`--peer-cpu`): on a machine this size it may be scheduled
    /// on this CPU, where a spin (at SCHED_FIFO, a spin it cannot preempt) delays it.
    PeerCpuUnknown,
    /// The peer's loop is pinned to the same CPU.
    SharesCpuWithPeer {
        /// That CPU.
        cpu: usize,
    },
    /// Other pairs' loops are pinned to the same CPU.
    SharesCpuWithOtherLoops {
        /// That CPU.
        cpu: usize,
        /// How many other loops.
        loops: usize,
    },
}

impl fmt::Display for SpinDropped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotPinned { allowed_cpus } => write!(f, "not pinned: {allowed_cpus} CPUs allowed"),
            Self::OneCpu => f.write_str("one CPU, shared with the peer"),
            Self::PeerCpuUnknown => f.write_str("peer's CPU unknown"),
            Self::SharesCpuWithPeer { cpu } => write!(f, "shares cpu {cpu} with its peer"),
            Self::SharesCpuWithOtherLoops { cpu, loops } => write!(f, "shares cpu {cpu} with {loops} other loop(s)"),
        }
    }
}

/// The wait a process runs with: the strategy asked for (given or the default), and the one in
/// effect after [`place`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlacedWait {
    /// The strategy asked for.
    pub asked: WaitStrategy,
    /// The strategy the loop uses.
    pub effective: WaitStrategy,
    /// Why the default's spin was dropped, if it was.
    pub dropped: Option<SpinDropped>,
}

impl PlacedWait {
    /// `strategy`, unchanged.
    pub fn kept(strategy: WaitStrategy) -> Self {
        Self { asked: strategy, effective: strategy, dropped: None }
    }

    /// The short form for the stats files: the strategy's name, or e.g.
    /// `spin-then-sleep → event (not pinned: 2 CPUs allowed)`.
    pub fn summary(&self) -> String {
        match self.dropped {
            None => self.effective.name().to_owned(),
            Some(why) => format!("{} → {} ({why})", self.asked.name(), self.effective.name()),
        }
    }
}

impl fmt::Display for PlacedWait {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.dropped {
            None => write!(f, "{}", self.effective),
            Some(why) => write!(f, "{} → {} ({why})", self.asked, self.effective),
        }
    }
}

/// The wait for `placement`: `strategy` as it is when it was `given` on the command line or does
/// not spin ([`WaitStrategy::Event`]). Otherwise the default's spin is kept only where this
/// process has a CPU to itself (pinned, on a machine of more than one CPU, the peer known to be
/// pinned to another CPU, no other loop on this one). Elsewhere:
///
/// * in real time it becomes event waits. A pinned controller beside an unpinned Python plant
///   whose CPU nobody gave still missed more with its spin than with event waits, with SCHED_FIFO
///   or without (`docs/performance.md`, "Against a Python plant"), so an unknown peer CPU counts
///   as a shared one. Event rather than a shorter window: a short window still missed several
///   times as often as event waits (issue 21), since every window takes the CPU at the moment the
///   peer is busiest, publishing;
/// * in lockstep it keeps its window but yields the CPU at each poll
///   ([`WaitStrategy::YieldThenSleep`]). Exactly one side of a lockstep pair has work at any
///   instant; a spin on a shared CPU holds it from the thread that has (another pair's loop, the
///   peer), while a yield hands it over, and sleeping on the event would cost a wake-up per step
///   (`docs/performance.md`, "Lockstep pairs that share CPUs").
pub fn place(strategy: WaitStrategy, given: bool, placement: &Placement) -> PlacedWait {
    if given || strategy == WaitStrategy::Event {
        return PlacedWait::kept(strategy);
    }
    let dropped = match placement.pinned_cpu {
        None => Some(SpinDropped::NotPinned { allowed_cpus: placement.allowed_cpus }),
        Some(_) if placement.online_cpus <= 1 => Some(SpinDropped::OneCpu),
        Some(_) if placement.peer_cpu.is_none() => Some(SpinDropped::PeerCpuUnknown),
        Some(cpu) if placement.peer_cpu == Some(cpu) => Some(SpinDropped::SharesCpuWithPeer { cpu }),
        Some(cpu) if placement.other_loops_on_cpu > 0 => {
            Some(SpinDropped::SharesCpuWithOtherLoops { cpu, loops: placement.other_loops_on_cpu })
        }
        Some(_) => None,
    };
    match dropped {
        None => PlacedWait::kept(strategy),
        Some(why) => {
            let effective = if placement.lockstep { strategy.yielding() } else { WaitStrategy::Event };
            PlacedWait { asked: strategy, effective, dropped: Some(why) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEFAULT: WaitStrategy = WaitStrategy::SpinThenSleep { spin_ns: 100_000 };

    /// Pinned to cpu 1 of 2, the peer on cpu 0, nothing else there: the launcher's placement.
    const OWN_CPU: Placement = Placement {
        pinned_cpu: Some(1),
        allowed_cpus: 1,
        online_cpus: 2,
        peer_cpu: Some(0),
        other_loops_on_cpu: 0,
        lockstep: false,
    };

    fn dropped(p: Placement) -> Option<SpinDropped> {
        let placed = place(DEFAULT, false, &p);
        assert_eq!(placed.effective, if placed.dropped.is_some() { WaitStrategy::Event } else { DEFAULT });
        placed.dropped
    }

    #[test]
    fn the_default_keeps_its_spin_on_a_cpu_of_its_own() {
        assert_eq!(dropped(OWN_CPU), None);
        assert_eq!(place(WaitStrategy::BusyPoll, false, &OWN_CPU), PlacedWait::kept(WaitStrategy::BusyPoll));
    }

    #[test]
    fn an_unpinned_default_spin_that_starved_a_foreign_plant_becomes_event_waits() {
        let unpinned = Placement { pinned_cpu: None, allowed_cpus: 2, peer_cpu: None, ..OWN_CPU };
        assert_eq!(dropped(unpinned), Some(SpinDropped::NotPinned { allowed_cpus: 2 }));
        // Many CPUs allowed is still no CPU of its own.
        assert_eq!(
            dropped(Placement { allowed_cpus: 64, online_cpus: 64, ..unpinned }),
            Some(SpinDropped::NotPinned { allowed_cpus: 64 })
        );
    }

    #[test]
    fn a_pinned_default_spin_beside_a_peer_placed_by_nobody_we_know_becomes_event_waits() {
        // A foreign plant, placed by its own stack: the spin starved it even pinned, at SCHED_FIFO.
        assert_eq!(dropped(Placement { peer_cpu: None, ..OWN_CPU }), Some(SpinDropped::PeerCpuUnknown));
    }

    #[test]
    fn a_default_spin_on_the_peers_cpu_or_beside_other_loops_becomes_event_waits() {
        assert_eq!(
            dropped(Placement { peer_cpu: Some(1), ..OWN_CPU }),
            Some(SpinDropped::SharesCpuWithPeer { cpu: 1 })
        );
        assert_eq!(
            dropped(Placement { other_loops_on_cpu: 1, ..OWN_CPU }),
            Some(SpinDropped::SharesCpuWithOtherLoops { cpu: 1, loops: 1 })
        );
        assert_eq!(
            dropped(Placement { pinned_cpu: Some(0), online_cpus: 1, peer_cpu: None, ..OWN_CPU }),
            Some(SpinDropped::OneCpu)
        );
    }

    #[test]
    fn a_strategy_given_on_the_command_line_is_kept_wherever_it_runs() {
        let worst = Placement { pinned_cpu: None, allowed_cpus: 2, peer_cpu: None, ..OWN_CPU };
        for s in [DEFAULT, WaitStrategy::SpinThenSleep { spin_ns: 20_000 }, WaitStrategy::BusyPoll] {
            assert_eq!(place(s, true, &worst), PlacedWait::kept(s));
        }
        assert_eq!(place(WaitStrategy::Event, false, &worst), PlacedWait::kept(WaitStrategy::Event));
    }

    #[test]
    fn a_lockstep_loop_keeps_its_spin_on_its_own_cpu_and_yields_it_where_it_is_shared() {
        let own = Placement { lockstep: true, ..OWN_CPU };
        assert_eq!(place(DEFAULT, false, &own), PlacedWait::kept(DEFAULT));
        let yielding = DEFAULT.yielding();
        for (p, why) in [
            (Placement { pinned_cpu: None, allowed_cpus: 2, ..own }, SpinDropped::NotPinned { allowed_cpus: 2 }),
            (Placement { peer_cpu: Some(1), ..own }, SpinDropped::SharesCpuWithPeer { cpu: 1 }),
            (Placement { other_loops_on_cpu: 2, ..own }, SpinDropped::SharesCpuWithOtherLoops { cpu: 1, loops: 2 }),
        ] {
            assert_eq!(
                place(DEFAULT, false, &p),
                PlacedWait { asked: DEFAULT, effective: yielding, dropped: Some(why) }
            );
        }
        // Given on the command line, a lockstep strategy is kept too.
        let unpinned = Placement { pinned_cpu: None, allowed_cpus: 2, ..own };
        assert_eq!(place(DEFAULT, true, &unpinned), PlacedWait::kept(DEFAULT));
        assert_eq!(
            place(DEFAULT, false, &unpinned).summary(),
            "spin-then-sleep → yield-then-sleep (not pinned: 2 CPUs allowed)"
        );
    }

    #[test]
    fn the_report_names_both_strategies_and_why() {
        let unpinned = Placement { pinned_cpu: None, allowed_cpus: 2, ..OWN_CPU };
        let placed = place(DEFAULT, false, &unpinned);
        assert_eq!(placed.summary(), "spin-then-sleep → event (not pinned: 2 CPUs allowed)");
        assert_eq!(placed.to_string(), "spin-then-sleep (100 µs window) → event (not pinned: 2 CPUs allowed)");
        assert_eq!(place(DEFAULT, false, &OWN_CPU).summary(), "spin-then-sleep");
        assert_eq!(place(DEFAULT, false, &OWN_CPU).to_string(), "spin-then-sleep (100 µs window)");
    }

    #[test]
    fn observing_a_thread_pinned_by_someone_else_finds_its_cpu() {
        // Pin this test's own thread (as `taskset` would) to the CPU it runs on.
        // SAFETY: sched_getcpu takes no arguments and has no preconditions.
        let cpu = unsafe { libc::sched_getcpu() } as usize;
        // SAFETY: `set` is a live local, zeroed (a valid empty set); CPU_SET writes within it
        // (`cpu` is below CPU_SETSIZE, being a CPU this thread runs on); pid 0 is the calling
        // thread and the size passed is the set's.
        let pinned = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu, &mut set);
            libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set) == 0
        };
        assert!(pinned, "cannot pin the test thread to cpu {cpu}");
        let p = Placement::observe(Some(cpu), 2, false);
        assert_eq!((p.pinned_cpu, p.allowed_cpus), (Some(cpu), 1));
        assert!(p.online_cpus >= 1);
        assert_eq!((p.peer_cpu, p.other_loops_on_cpu, p.lockstep), (Some(cpu), 2, false));
        assert_eq!(
            dropped(p),
            Some(if p.online_cpus == 1 { SpinDropped::OneCpu } else { SpinDropped::SharesCpuWithPeer { cpu } })
        );
    }
}
