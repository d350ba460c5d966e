//! Who may join a pair across two hosts: mutual TLS by default, plain TCP only when asked for.
//!
//! With mutual TLS each bridge holds a certificate of the pair's certificate authority (made by
//! `bridge certs`, [`crate::certs`]) and refuses a peer without one. Its certificate's common name
//! is `<pair>.plant` or `<pair>.controller` ([`common_name`]), and zenoh's access control lets
//! only the other side's name of this pair put, subscribe or declare anything under the pair's
//! keys, so a certificate of another pair (or of this side) reaches nothing. `--insecure-tcp`
//! turns all of it off, with a warning: anyone who reaches the port can then join.
//!
//! Mutual TLS runs over QUIC (`quic/HOST:PORT`, TLS 1.3) by default. `tls/HOST:PORT` (TLS over
//! TCP) is accepted with a warning: zenoh 1.10's TLS link shares one rustls stream between its
//! reading and its writing task without a lock between them, and drops when they meet
//! ([`TLS_OVER_TCP_WARNING`], docs/decisions/0022-mutual-tls-over-quic.md).

use crate::link::Side;
use rustls_pki_types::pem::PemObject;
use rustls_pki_types::{CertificateDer, PrivateKeyDer};
use std::path::{Path, PathBuf};

/// Largest certificate or key file read, bytes (64 KiB): PEM files are a few kilobytes.
pub const MAX_PEM_FILE_BYTES: u64 = 64 << 10;

/// Largest `--zenoh-config` file read, bytes (1 MiB).
pub const MAX_ZENOH_CONFIG_BYTES: u64 = 1 << 20;

/// How the link between the two hosts is secured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Security {
    /// Mutual TLS with these files (`quic/…`, or `tls/…` endpoints).
    MutualTls(TlsFiles),
    /// Plain TCP (`tcp/…` endpoints): anyone who reaches the port can join.
    InsecureTcp,
}

/// The three files of one side's mutual TLS.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    /// The pair's certificate authority (PEM), which both sides trust.
    pub ca: PathBuf,
    /// This side's certificate (PEM), signed by the CA.
    pub cert: PathBuf,
    /// This side's private key (PEM).
    pub key: PathBuf,
}

/// The common name of `side`'s certificate for `pair`: what the other side's access control
/// admits.
pub fn common_name(pair: &str, side: Side) -> String {
    format!("{pair}.{}", side.word())
}

/// Why a TLS file or the zenoh configuration was refused ([`TlsFiles::check`],
/// [`read_zenoh_config`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FileError {
    /// The file cannot be read: missing, not a regular file, too large, not UTF-8.
    #[error("{what} {}: {reason}", path.display())]
    Read {
        /// What the file is for, e.g. "--tls-cert".
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// Why, with what is allowed.
        reason: String,
    },
    /// The file holds no PEM object of the expected kind.
    #[error("{what} {}: {reason}; allowed: a PEM file with {expected} (as `bridge certs` writes)", path.display())]
    NotPem {
        /// What the file is for.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The parser's reason.
        reason: String,
        /// The PEM object expected, e.g. "a CERTIFICATE".
        expected: &'static str,
    },
    /// The certificate names another pair or side than this bridge's: the other host's access
    /// control would refuse everything it sends, and the run would end in a timeout.
    #[error(
        "--tls-cert {}: its common name is {found:?}, but this is the {side} side of pair {pair:?}, which needs {expected:?}; give both hosts the --pair that `bridge certs --pair` was given, or make this pair's certificates (`bridge certs --out DIR --pair {pair}`)",
        path.display()
    )]
    WrongName {
        /// The certificate file.
        path: PathBuf,
        /// The common name it holds (empty when it holds none).
        found: String,
        /// The common name this side of this pair needs ([`common_name`]).
        expected: String,
        /// This bridge's pair.
        pair: String,
        /// This bridge's side.
        side: &'static str,
    },
    /// The certificate is not signed by the CA given: the other host would refuse it.
    #[error(
        "--tls-cert {}: it is not signed by --tls-ca {}; both sides' certificates must come from the pair's CA (one `bridge certs` run, copied to both hosts)",
        cert.display(),
        ca.display()
    )]
    NotSignedByCa {
        /// The certificate file.
        cert: PathBuf,
        /// The CA file.
        ca: PathBuf,
    },
    /// The zenoh configuration is not valid JSON5 or not zenoh's.
    #[error("--zenoh-config {}: {reason}", path.display())]
    ZenohConfig {
        /// The file.
        path: PathBuf,
        /// zenoh's reason.
        reason: String,
    },
}

/// Reads a text file of at most `limit` bytes, regular files only (so `/dev/zero` or a FIFO
/// never block or exhaust memory), with an error that names it.
fn read_text(what: &'static str, path: &Path, limit: u64) -> Result<String, FileError> {
    use scenario_file::BoundedReadError;
    scenario_file::read_bounded_file(path, limit).map_err(|e| FileError::Read {
        what,
        path: path.to_owned(),
        reason: match e {
            BoundedReadError::Io(reason) => reason,
            BoundedReadError::NotARegularFile(kind) => {
                format!("it is {kind}, not a regular file; allowed: a regular file of at most {limit} bytes")
            }
            BoundedReadError::TooLarge(size) => format!("it is {size} bytes; allowed: at most {limit} bytes"),
        },
    })
}

impl TlsFiles {
    /// The files `bridge certs` writes into `dir` for `side`: `ca.pem`, `<side>.pem`, `<side>.key`.
    pub fn in_dir(dir: &Path, side: Side) -> Self {
        Self {
            ca: dir.join("ca.pem"),
            cert: dir.join(format!("{}.pem", side.word())),
            key: dir.join(format!("{}.key", side.word())),
        }
    }

    /// Checks that the three files exist and load (a certificate in `ca` and `cert`, a private
    /// key in `key`), that the certificate is signed by the CA, and that its common name is the
    /// one `side` of `pair` needs ([`common_name`]). Run before anything starts, so a wrong path,
    /// or certificates of another pair, are named at once rather than ending in a timeout.
    pub fn check(&self, pair: &str, side: Side) -> Result<(), FileError> {
        let not_pem = |what, path: &Path, expected, reason: String| FileError::NotPem {
            what,
            path: path.to_owned(),
            reason,
            expected,
        };
        let mut certificates = Vec::new();
        for (what, path) in [("--tls-ca", &self.ca), ("--tls-cert", &self.cert)] {
            let text = read_text(what, path, MAX_PEM_FILE_BYTES)?;
            let der = CertificateDer::from_pem_slice(text.as_bytes())
                .map_err(|e| not_pem(what, path, "a CERTIFICATE", e.to_string()))?;
            certificates.push(der);
        }
        let text = read_text("--tls-key", &self.key, MAX_PEM_FILE_BYTES)?;
        PrivateKeyDer::from_pem_slice(text.as_bytes())
            .map_err(|e| not_pem("--tls-key", &self.key, "a PRIVATE KEY", e.to_string()))?;
        fn parse<'a>(der: &'a [u8]) -> Result<x509_parser::certificate::X509Certificate<'a>, String> {
            x509_parser::parse_x509_certificate(der).map(|(_, certificate)| certificate).map_err(|e| e.to_string())
        }
        let ca = parse(&certificates[0]).map_err(|e| not_pem("--tls-ca", &self.ca, "an X.509 CERTIFICATE", e))?;
        let cert = parse(&certificates[1]).map_err(|e| not_pem("--tls-cert", &self.cert, "an X.509 CERTIFICATE", e))?;
        if cert.verify_signature(Some(ca.public_key())).is_err() {
            return Err(FileError::NotSignedByCa { cert: self.cert.clone(), ca: self.ca.clone() });
        }
        let found = cert.subject().iter_common_name().next().and_then(|cn| cn.as_str().ok()).unwrap_or_default();
        let expected = common_name(pair, side);
        if found != expected {
            return Err(FileError::WrongName {
                path: self.cert.clone(),
                found: found.to_owned(),
                expected,
                pair: pair.to_owned(),
                side: side.word(),
            });
        }
        Ok(())
    }
}

/// Reads `--zenoh-config` with the bounded, regular-file-only reader and parses it.
pub fn read_zenoh_config(path: &Path) -> Result<zenoh::Config, FileError> {
    let text = read_text("--zenoh-config", path, MAX_ZENOH_CONFIG_BYTES)?;
    zenoh::Config::from_json5(&text)
        .map_err(|e| FileError::ZenohConfig { path: path.to_owned(), reason: e.to_string() })
}

/// Why an endpoint was refused ([`check_endpoint`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EndpointError {
    /// Not `PROTOCOL/HOST:PORT`.
    #[error(
        "endpoint {endpoint:?} is not PROTOCOL/HOST:PORT; allowed: quic/HOST:PORT or tls/HOST:PORT (or tcp/HOST:PORT with --insecure-tcp), e.g. quic/192.0.2.10:7447"
    )]
    Malformed {
        /// The endpoint given.
        endpoint: String,
    },
    /// A protocol the bridge does not carry.
    #[error(
        "endpoint {endpoint:?} uses {protocol}/, which the bridge does not carry; allowed: quic/HOST:PORT or tls/HOST:PORT (or tcp/HOST:PORT with --insecure-tcp)"
    )]
    Protocol {
        /// The endpoint given.
        endpoint: String,
        /// Its protocol.
        protocol: String,
    },
    /// A `tcp/` endpoint without `--insecure-tcp`.
    #[error(
        "endpoint {endpoint:?} is plain TCP: anyone who can reach the port could join the pair; use quic/HOST:PORT with --tls-dir DIR (make one with `bridge certs --out DIR --pair PAIR`), or pass --insecure-tcp to run without authentication"
    )]
    PlainTcp {
        /// The endpoint given.
        endpoint: String,
    },
    /// A `quic/` or `tls/` endpoint with `--insecure-tcp`.
    #[error(
        "endpoint {endpoint:?} is TLS but --insecure-tcp was given; use tcp/HOST:PORT with --insecure-tcp, or quic/ with --tls-dir"
    )]
    TlsWithoutFiles {
        /// The endpoint given.
        endpoint: String,
    },
    /// The port is not a number from 1 to 65535.
    #[error("endpoint {endpoint:?} has port {port:?}; allowed: 1 to 65535")]
    Port {
        /// The endpoint given.
        endpoint: String,
        /// The port as written.
        port: String,
    },
}

/// What the bridge prints at start for a `tls/` endpoint.
pub const TLS_OVER_TCP_WARNING: &str = "zenoh 1.10's TLS-over-TCP link reads and writes one TLS stream from two threads without a lock between them and has been seen to drop within a second under 1 kHz traffic both ways, ending the run; quic/HOST:PORT carries the same mutual TLS without it (docs/two-hosts.md)";

/// Whether `endpoint` is TLS over TCP (`tls/…`), which the bridge warns about.
pub fn is_tls_over_tcp(endpoint: &str) -> bool {
    endpoint.starts_with("tls/")
}

/// Checks one `--listen`/`--connect` endpoint against the link's security: `quic/HOST:PORT` or
/// `tls/HOST:PORT` with mutual TLS, `tcp/HOST:PORT` only with `--insecure-tcp`.
pub fn check_endpoint(endpoint: &str, security: &Security) -> Result<(), EndpointError> {
    let malformed = || EndpointError::Malformed { endpoint: endpoint.to_owned() };
    let (protocol, address) = endpoint.split_once('/').ok_or_else(malformed)?;
    let (host, port) = address.rsplit_once(':').ok_or_else(malformed)?;
    if host.is_empty() || host.contains('/') {
        return Err(malformed());
    }
    match (protocol, security) {
        ("quic" | "tls", Security::MutualTls(_)) | ("tcp", Security::InsecureTcp) => {}
        ("tcp", Security::MutualTls(_)) => return Err(EndpointError::PlainTcp { endpoint: endpoint.to_owned() }),
        ("quic" | "tls", Security::InsecureTcp) => {
            return Err(EndpointError::TlsWithoutFiles { endpoint: endpoint.to_owned() });
        }
        _ => return Err(EndpointError::Protocol { endpoint: endpoint.to_owned(), protocol: protocol.to_owned() }),
    }
    // zenoh allows `#` and `?` suffixes for link options; the bridge needs none.
    match port.parse::<u16>() {
        Ok(p) if p > 0 => Ok(()),
        _ => Err(EndpointError::Port { endpoint: endpoint.to_owned(), port: port.to_owned() }),
    }
}

/// The zenoh configuration entries (path, JSON5 value) of `security` for `side` of `pair`
/// under `key_prefix`: the TLS files, mutual authentication, the host name checked on connect,
/// and the access control that admits only the other side's certificate of this pair.
pub fn zenoh_entries(security: &Security, side: Side, key_prefix: &str, pair: &str) -> Vec<(&'static str, String)> {
    let Security::MutualTls(files) = security else { return Vec::new() };
    let path = |p: &Path| format!("{:?}", p.display().to_string());
    let peer = common_name(pair, side.other());
    let acl = format!(
        r#"{{
            enabled: true,
            default_permission: "deny",
            rules: [{{
                id: "pair",
                messages: ["put", "delete", "declare_subscriber", "query", "declare_queryable", "reply",
                           "liveliness_token", "declare_liveliness_subscriber", "liveliness_query"],
                flows: ["ingress", "egress"],
                permission: "allow",
                key_exprs: [{keys:?}],
            }}],
            subjects: [{{ id: "peer", cert_common_names: [{peer:?}] }}],
            policies: [{{ rules: ["pair"], subjects: ["peer"] }}],
        }}"#,
        keys = format!("{key_prefix}/{pair}/**"),
    );
    vec![
        ("transport/link/tls/root_ca_certificate", path(&files.ca)),
        ("transport/link/tls/listen_certificate", path(&files.cert)),
        ("transport/link/tls/listen_private_key", path(&files.key)),
        ("transport/link/tls/connect_certificate", path(&files.cert)),
        ("transport/link/tls/connect_private_key", path(&files.key)),
        ("transport/link/tls/enable_mtls", "true".into()),
        ("transport/link/tls/verify_name_on_connect", "true".into()),
        ("access_control", acl),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tls() -> Security {
        Security::MutualTls(TlsFiles::in_dir(Path::new("/nonexistent"), Side::Plant))
    }

    #[test]
    fn endpoints_follow_the_links_security_and_say_what_is_allowed() {
        assert_eq!(check_endpoint("quic/127.0.0.1:7447", &tls()), Ok(()));
        assert_eq!(check_endpoint("tls/127.0.0.1:7447", &tls()), Ok(()));
        assert_eq!(check_endpoint("tcp/0.0.0.0:7447", &Security::InsecureTcp), Ok(()));
        assert_eq!(check_endpoint("quic/[::1]:7447", &tls()), Ok(()));
        assert!(is_tls_over_tcp("tls/127.0.0.1:7447") && !is_tls_over_tcp("quic/127.0.0.1:7447"));
        for (endpoint, security, says) in [
            ("tcp/127.0.0.1:7447", tls(), "--insecure-tcp"),
            ("tls/127.0.0.1:7447", Security::InsecureTcp, "--tls-dir"),
            ("quic/127.0.0.1:7447", Security::InsecureTcp, "--tls-dir"),
            ("udp/127.0.0.1:7447", tls(), "does not carry"),
            ("ws/127.0.0.1:7447", Security::InsecureTcp, "does not carry"),
            ("tcp/nonsense", Security::InsecureTcp, "PROTOCOL/HOST:PORT"),
            ("nonsense", tls(), "PROTOCOL/HOST:PORT"),
            ("tls/:7447", tls(), "PROTOCOL/HOST:PORT"),
            ("tls/host:0", tls(), "1 to 65535"),
            ("tls/host:65536", tls(), "1 to 65535"),
        ] {
            let err = check_endpoint(endpoint, &security).unwrap_err().to_string();
            assert!(err.contains(says), "{endpoint}: {err}");
        }
    }

    #[test]
    fn missing_unreadable_and_non_pem_tls_files_are_named() {
        let dir = std::env::temp_dir().join(format!("bridge-tls-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = TlsFiles::in_dir(&dir, Side::Controller);
        let check = |files: &TlsFiles| files.check("arm1", Side::Controller).unwrap_err().to_string();
        let err = check(&files);
        assert!(err.contains("--tls-ca") && err.contains("ca.pem"), "{err}");
        std::fs::write(&files.ca, "not a certificate").unwrap();
        let err = check(&files);
        assert!(err.contains("--tls-ca") && err.contains("a CERTIFICATE"), "{err}");
        let err = check(&TlsFiles { ca: "/dev/zero".into(), ..files.clone() });
        assert!(err.contains("not a regular file"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_access_control_admits_only_the_other_sides_name_of_this_pair() {
        let entries = zenoh_entries(&tls(), Side::Plant, "space_arm", "arm1");
        let acl = &entries.iter().find(|(k, _)| *k == "access_control").unwrap().1;
        assert!(acl.contains(r#"cert_common_names: ["arm1.controller"]"#), "{acl}");
        assert!(acl.contains(r#"key_exprs: ["space_arm/arm1/**"]"#), "{acl}");
        let mut config = zenoh::Config::default();
        for (key, value) in &entries {
            config.insert_json5(key, value).unwrap_or_else(|e| panic!("{key} = {value}: {e}"));
        }
        assert!(zenoh_entries(&Security::InsecureTcp, Side::Plant, "p", "q").is_empty());
    }
}
