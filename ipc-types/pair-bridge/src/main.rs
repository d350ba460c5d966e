//! `bridge`: carries one plant/controller pair across two hosts over zenoh.
//!
//! On the plant's host, `bridge --side plant` stands in for the controller: it subscribes to the
//! pair's `sensor` service and puts each sample's bytes on zenoh, and publishes into `torque`
//! (with the event notification the contract requires) the commands that come back. On the
//! controller's host, `bridge --side controller` stands in for the plant, the mirror image. Each
//! takes the local role's node name, so the local process's liveness rules apply to it: a dead
//! bridge is a dead peer. Each bridge also declares a zenoh liveliness token and watches the
//! other's, and leaves (exit 3, "the other side is gone") when it disappears, so a cut link or a
//! dead remote bridge ends the run like a dead peer rather than hanging it.

mod forward;
mod link;
mod payload;

use clap::Parser;
use link::{KeyPrefixError, LinkOptions, Side};
use pair_runtime::console_line;
use pair_runtime::process::options::{ServiceArgs, WaitArgs};
use std::path::PathBuf;
use std::process::ExitCode;

/// Command-line options.
#[derive(Parser, Debug)]
#[command(name = "bridge", version, about = "Carry a plant/controller pair across two hosts over zenoh")]
pub struct Args {
    /// Which side of the pair runs on this host.
    #[arg(long, value_enum)]
    pub side: Side,
    /// Pair name (the same on both hosts).
    #[arg(long, default_value = ipc_types::service::DEFAULT_PAIR)]
    pub pair: String,
    /// iceoryx2 service prefix and domain on this host.
    #[command(flatten)]
    pub service: ServiceArgs,
    /// How to wait for the local process's samples.
    #[command(flatten)]
    pub wait: WaitArgs,
    /// zenoh endpoint to listen on (repeatable), e.g. tcp/0.0.0.0:7447 or tls/0.0.0.0:7447.
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable), e.g. tcp/192.0.2.10:7447.
    #[arg(long)]
    pub connect: Vec<String>,
    /// Turn zenoh's multicast scouting on (off by default: only the given endpoints are used).
    #[arg(long)]
    pub scouting: bool,
    /// zenoh JSON5 configuration read first (TLS certificates and keys, timeouts); --listen,
    /// --connect and --scouting override its endpoints and scouting.
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Key-expression prefix on zenoh: keys are PREFIX/PAIR/sensor and PREFIX/PAIR/torque
    /// (non-empty '/'-separated chunks without '*', '$', '?', '#' or a leading '@'; at most
    /// 65 400 bytes).
    #[arg(long, default_value = ipc_types::service::DEFAULT_PREFIX)]
    pub key_prefix: String,
    /// Seconds to wait for the other side's bridge and then for the local process.
    #[arg(long, default_value_t = 30.0)]
    pub connect_timeout_s: f64,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match forward::run(&args) {
        Ok(exit) => exit.into(),
        Err(error) => {
            console_line!("bridge {} ({:?} side): error: {error}", args.pair, args.side);
            error.exit().into()
        }
    }
}

/// Why the link options were refused ([`Args::link_options`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkOptionsError {
    /// No endpoint, no scouting and no configuration file: the bridge could reach nobody.
    #[error(
        "no zenoh endpoint: give --listen tcp/ADDR:PORT on one host and --connect tcp/ADDR:PORT on the other (or --zenoh-config FILE)"
    )]
    NoEndpoint,
    /// `--key-prefix` is not allowed.
    #[error(transparent)]
    KeyPrefix(#[from] KeyPrefixError),
    /// `--connect-timeout-s` is not a number from 0 to 3600.
    #[error("--connect-timeout-s {0} is out of range: allowed 0 to 3600 s")]
    ConnectTimeout(f64),
}

impl Args {
    /// The link options these arguments give, checked: at least one endpoint, an allowed key
    /// prefix and connect timeout.
    fn link_options(&self) -> Result<LinkOptions, LinkOptionsError> {
        if self.listen.is_empty() && self.connect.is_empty() && !self.scouting && self.zenoh_config.is_none() {
            return Err(LinkOptionsError::NoEndpoint);
        }
        link::check_key_prefix(&self.key_prefix)?;
        if !(0.0..=3600.0).contains(&self.connect_timeout_s) {
            return Err(LinkOptionsError::ConnectTimeout(self.connect_timeout_s));
        }
        Ok(LinkOptions {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            scouting: self.scouting,
            config_file: self.zenoh_config.clone(),
        })
    }
}
