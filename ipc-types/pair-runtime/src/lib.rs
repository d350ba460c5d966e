//! The process runtime of a plant/controller pair: everything a process at either end of the
//! wire contract ([`ipc_types`]) needs besides its own law or physics.
//!
//! * [`transport`]: one process's iceoryx2 endpoint (publish-subscribe plus an event service per
//!   direction), peer liveness, and [`wait`]: how a process waits for its next sample;
//! * [`clock`]: the one clock both processes stamp samples with;
//! * [`realtime`]: memory locking, core pinning and SCHED_FIFO, applied where permitted;
//! * [`live`]: a decimated copy of the records as JSON datagrams while the run goes on;
//! * [`records`]: records written while the loop runs, so a crash or a full disk loses little;
//! * [`shutdown`]: SIGINT/SIGTERM as a flag the loops poll;
//! * [`domain`]: which iceoryx2 directory and file prefix a pair uses;
//! * [`process`]: the skeleton both process programs share (command-line options, exit codes,
//!   the stats files they write and the launcher reads);
//! * [`console`]: whole lines to stderr.
//!
//! The control law (`controller`) and the simulator (`plant`) are plain libraries that never see
//! any of this; only their binaries and the launcher depend on this crate.

pub mod clock;
pub mod console;
pub mod domain;
pub mod live;
pub mod process;
pub mod realtime;
pub mod records;
pub mod shutdown;
pub mod transport;
pub mod wait;
pub mod wire;
