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
//!
//! The link is mutual TLS unless `--insecure-tcp` is given ([`security`]); `bridge certs` makes a
//! lab's certificates ([`certs`]), and `--check` validates every option and file and exits
//! without opening anything, which the launcher runs before it starts a process.

mod certs;
mod forward;
mod link;
mod payload;
mod security;

use clap::Parser;
use link::{KeyPrefixError, LinkOptions, Side};
use pair_runtime::console_line;
use pair_runtime::process::options::{ServiceArgs, WaitArgs};
use security::{EndpointError, FileError, Security, TlsFiles};
use std::path::PathBuf;
use std::process::ExitCode;

/// Command line: the bridge's options, or `bridge certs …`.
#[derive(Parser, Debug)]
#[command(
    name = "bridge",
    version,
    about = "Carry a plant/controller pair across two hosts over zenoh (mutual TLS unless --insecure-tcp)",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    bridge: Args,
}

#[derive(clap::Subcommand, Debug)]
enum Command {
    /// Make a throwaway certificate authority for one pair and a certificate per side, for a lab.
    Certs(certs::CertsArgs),
}

/// Options of the bridge.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which side of the pair runs on this host.
    #[arg(long, value_enum, required = true)]
    pub side: Option<Side>,
    /// Pair name (the same on both hosts).
    #[arg(long, default_value = ipc_types::service::DEFAULT_PAIR)]
    pub pair: String,
    /// iceoryx2 service prefix and domain on this host.
    #[command(flatten)]
    pub service: ServiceArgs,
    /// How to wait for the local process's samples.
    #[command(flatten)]
    pub wait: WaitArgs,
    /// zenoh endpoint to listen on (repeatable), e.g. quic/0.0.0.0:7447 (tcp/… with --insecure-tcp).
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable), e.g. quic/192.0.2.10:7447.
    #[arg(long)]
    pub connect: Vec<String>,
    /// Folder with this side's mutual-TLS files as `bridge certs` writes them: ca.pem,
    /// <side>.pem, <side>.key.
    #[arg(long, value_name = "DIR")]
    pub tls_dir: Option<PathBuf>,
    /// The pair's certificate authority (PEM); overrides DIR/ca.pem.
    #[arg(long, value_name = "FILE")]
    pub tls_ca: Option<PathBuf>,
    /// This side's certificate (PEM); overrides DIR/<side>.pem.
    #[arg(long, value_name = "FILE")]
    pub tls_cert: Option<PathBuf>,
    /// This side's private key (PEM); overrides DIR/<side>.key.
    #[arg(long, value_name = "FILE")]
    pub tls_key: Option<PathBuf>,
    /// Plain TCP without authentication: anyone who reaches the port can join the pair. Prints
    /// a warning; for a closed lab network only.
    #[arg(long, conflicts_with_all = ["tls_dir", "tls_ca", "tls_cert", "tls_key"])]
    pub insecure_tcp: bool,
    /// Check every option and file, print what the link would be, and exit (0, or 2 with the
    /// problem) without opening anything.
    #[arg(long)]
    pub check: bool,
    /// Turn zenoh's multicast scouting on (off by default: only the given endpoints are used).
    #[arg(long)]
    pub scouting: bool,
    /// zenoh JSON5 configuration read first (TLS certificates and keys, timeouts); --listen,
    /// --connect and --scouting override its endpoints and scouting.
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Key-expression prefix on zenoh: keys are PREFIX/PAIR/sensor and PREFIX/PAIR/torque
    /// (non-empty '/'-separated chunks without '*', '$', '?', '#' or a leading '@'; at most
    /// 65 367 bytes).
    #[arg(long, default_value = ipc_types::service::DEFAULT_PREFIX)]
    pub key_prefix: String,
    /// Write what the bridge carried and refused to this JSON file at the end (`launch` gives
    /// `RUN_DIR/bridge_stats.json`); its folder must exist.
    #[arg(long, value_name = "FILE")]
    pub stats_out: Option<PathBuf>,
    /// Seconds to wait for the other side's bridge and then for the local process.
    #[arg(long, default_value_t = 30.0)]
    pub connect_timeout_s: f64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(Command::Certs(certs)) = &cli.command {
        return match certs::make(certs) {
            Ok(files) => {
                for file in files {
                    console_line!("bridge certs: wrote {}", file.display());
                }
                console_line!(
                    "bridge certs: copy the folder to both hosts; the plant's host runs --tls-dir with plant.*, the controller's with controller.* (each needs ca.pem)"
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                console_line!("bridge certs: error: {e}");
                pair_runtime::process::exit::ProcessExit::InvalidInput.into()
            }
        };
    }
    let args = cli.bridge;
    match forward::run(&args) {
        Ok(exit) => exit.into(),
        Err(error) => {
            console_line!("bridge {} ({:?} side): error: {error}", args.pair, args.side());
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
    /// Neither TLS files nor `--insecure-tcp`.
    #[error(
        "no TLS files: give --tls-dir DIR (make one with `bridge certs --out DIR --pair PAIR`) or --tls-ca, --tls-cert and --tls-key; or pass --insecure-tcp to run without authentication"
    )]
    NoTls,
    /// An endpoint was refused.
    #[error(transparent)]
    Endpoint(#[from] EndpointError),
    /// `--stats-out` names a file in a folder that does not exist.
    #[error("--stats-out {}: its folder does not exist; give a file in an existing folder", .0.display())]
    StatsFolder(PathBuf),
    /// A TLS file or the zenoh configuration was refused.
    #[error(transparent)]
    File(#[from] FileError),
}

impl Args {
    /// The side (clap requires it unless `bridge certs` is run).
    pub fn side(&self) -> Side {
        self.side.unwrap_or(Side::Plant)
    }

    /// The link's security: mutual TLS with the files given (or in `--tls-dir`), checked to
    /// load, or plain TCP with `--insecure-tcp`.
    fn security(&self) -> Result<Security, LinkOptionsError> {
        if self.insecure_tcp {
            return Ok(Security::InsecureTcp);
        }
        let in_dir = self.tls_dir.as_deref().map(|dir| TlsFiles::in_dir(dir, self.side()));
        let pick = |given: &Option<PathBuf>, from_dir: Option<&PathBuf>| given.clone().or_else(|| from_dir.cloned());
        let files = match (
            pick(&self.tls_ca, in_dir.as_ref().map(|f| &f.ca)),
            pick(&self.tls_cert, in_dir.as_ref().map(|f| &f.cert)),
            pick(&self.tls_key, in_dir.as_ref().map(|f| &f.key)),
        ) {
            (Some(ca), Some(cert), Some(key)) => TlsFiles { ca, cert, key },
            _ => return Err(LinkOptionsError::NoTls),
        };
        files.check(&self.pair, self.side())?;
        Ok(Security::MutualTls(files))
    }

    /// The link options these arguments give, checked: at least one endpoint, each of the link's
    /// protocol, TLS files that load, a zenoh configuration that parses, an allowed key prefix
    /// and connect timeout.
    fn link_options(&self) -> Result<LinkOptions, LinkOptionsError> {
        if self.listen.is_empty() && self.connect.is_empty() && !self.scouting && self.zenoh_config.is_none() {
            return Err(LinkOptionsError::NoEndpoint);
        }
        link::check_key_prefix(&self.key_prefix)?;
        if !(0.0..=3600.0).contains(&self.connect_timeout_s) {
            return Err(LinkOptionsError::ConnectTimeout(self.connect_timeout_s));
        }
        if let Some(path) = &self.stats_out {
            let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
            if !folder.is_dir() {
                return Err(LinkOptionsError::StatsFolder(path.clone()));
            }
        }
        let security = self.security()?;
        for endpoint in self.listen.iter().chain(&self.connect) {
            security::check_endpoint(endpoint, &security)?;
        }
        let base_config = self.zenoh_config.as_deref().map(security::read_zenoh_config).transpose()?;
        Ok(LinkOptions {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            scouting: self.scouting,
            base_config,
            security,
        })
    }
}
