//! `bridge certs`: a throwaway certificate authority for one pair and a certificate per side, for
//! a lab. Production sites use their own CA; the bridge needs only the files [`TlsFiles`] names.
//!
//! The CA's key is not written: it exists only while the command runs, so no file can sign more
//! certificates later (run the command again for new hosts, and copy the new folder to both).
//! Private keys are written readable by their owner only.

use crate::link::Side;
use crate::security::{TlsFiles, common_name};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair, KeyUsagePurpose,
};
use std::io::Write;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

/// Options of `bridge certs`.
#[derive(clap::Args, Debug, Clone)]
pub struct CertsArgs {
    /// Folder to write ca.pem, plant.pem, plant.key, controller.pem and controller.key into
    /// (created if missing; existing files are not overwritten).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Pair name, the same as both hosts' --pair: it goes into each certificate's name, which
    /// the other side checks.
    #[arg(long, default_value = ipc_types::service::DEFAULT_PAIR)]
    pub pair: String,
    /// Name or address the controller's host connects to (repeatable): the plant's certificate is
    /// valid for these [default: localhost and 127.0.0.1].
    #[arg(long, value_name = "HOST")]
    pub plant_host: Vec<String>,
    /// Days the certificates are valid (1-3650).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=3650))]
    pub days: u32,
}

/// Why the certificates could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CertsError {
    /// The pair name is not allowed.
    #[error(transparent)]
    Pair(#[from] ipc_types::ServiceNameError),
    /// A `--plant-host` rcgen cannot put into a certificate.
    #[error("--plant-host {host:?} is neither an IP address nor a DNS name: {reason}")]
    Host {
        /// The host given.
        host: String,
        /// rcgen's reason.
        reason: String,
    },
    /// rcgen failed to make a key or a certificate.
    #[error("cannot make the {what}: {reason}")]
    Make {
        /// What was being made.
        what: &'static str,
        /// rcgen's reason.
        reason: String,
    },
    /// A file of that name exists already.
    #[error("{} exists; certificates are never overwritten: remove the folder's files or give another --out", path.display())]
    Exists {
        /// The file.
        path: PathBuf,
    },
    /// The folder or a file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

/// Makes the CA and both sides' certificates into `args.out`; returns the files written.
pub fn make(args: &CertsArgs) -> Result<Vec<PathBuf>, CertsError> {
    ipc_types::ServiceNames::new(ipc_types::service::DEFAULT_PREFIX, &args.pair)?;
    let make_error = |what| move |e: rcgen::Error| CertsError::Make { what, reason: e.to_string() };
    let hosts = if args.plant_host.is_empty() {
        vec!["localhost".to_owned(), "127.0.0.1".to_owned()]
    } else {
        args.plant_host.clone()
    };
    let plant = TlsFiles::in_dir(&args.out, Side::Plant);
    let controller = TlsFiles::in_dir(&args.out, Side::Controller);
    let files = [&plant.ca, &plant.cert, &plant.key, &controller.cert, &controller.key];
    if let Some(existing) = files.iter().find(|f| f.exists()) {
        return Err(CertsError::Exists { path: existing.to_path_buf() });
    }

    let ca_key = KeyPair::generate().map_err(make_error("CA key"))?;
    let mut ca_params = CertificateParams::new(Vec::<String>::new()).map_err(make_error("CA"))?;
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    ca_params.distinguished_name.push(DnType::CommonName, format!("space-arm pair {} CA", args.pair));
    ca_params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    set_validity(&mut ca_params, args.days);
    let ca_cert = ca_params.self_signed(&ca_key).map_err(make_error("CA certificate"))?;
    let issuer = Issuer::new(ca_params, ca_key);

    let leaf = |side: Side, names: Vec<String>| -> Result<(String, String), CertsError> {
        let mut params = CertificateParams::new(names.clone())
            .map_err(|e| CertsError::Host { host: names.join(", "), reason: e.to_string() })?;
        params.distinguished_name.push(DnType::CommonName, common_name(&args.pair, side));
        params.extended_key_usages = vec![ExtendedKeyUsagePurpose::ServerAuth, ExtendedKeyUsagePurpose::ClientAuth];
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
        set_validity(&mut params, args.days);
        let key = KeyPair::generate().map_err(make_error("key"))?;
        let cert = params.signed_by(&key, &issuer).map_err(make_error("certificate"))?;
        Ok((cert.pem(), key.serialize_pem()))
    };
    // The controller's host only connects: its certificate needs no host name, only its own.
    let (plant_pem, plant_key) = leaf(Side::Plant, hosts)?;
    let (controller_pem, controller_key) = leaf(Side::Controller, vec![common_name(&args.pair, Side::Controller)])?;

    std::fs::create_dir_all(&args.out).map_err(|source| CertsError::Write { path: args.out.clone(), source })?;
    write_file(&plant.ca, ca_cert.pem().as_bytes(), 0o644)?;
    write_file(&plant.cert, plant_pem.as_bytes(), 0o644)?;
    write_file(&plant.key, plant_key.as_bytes(), 0o600)?;
    write_file(&controller.cert, controller_pem.as_bytes(), 0o644)?;
    write_file(&controller.key, controller_key.as_bytes(), 0o600)?;
    Ok(files.iter().map(|f| f.to_path_buf()).collect())
}

/// Valid from a day ago (clocks of two lab hosts differ) for `days` days.
fn set_validity(params: &mut CertificateParams, days: u32) {
    let now = time::OffsetDateTime::now_utc();
    params.not_before = now - time::Duration::days(1);
    params.not_after = now + time::Duration::days(i64::from(days));
}

/// Writes a new file (never over an existing one) with `mode`.
fn write_file(path: &Path, bytes: &[u8], mode: u32) -> Result<(), CertsError> {
    let write_error = |source| CertsError::Write { path: path.to_owned(), source };
    let mut file =
        std::fs::OpenOptions::new().write(true).create_new(true).mode(mode).open(path).map_err(write_error)?;
    file.write_all(bytes).and_then(|()| file.sync_all()).map_err(write_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_files_load_as_the_bridge_checks_them_and_are_never_overwritten() {
        let out = std::env::temp_dir().join(format!("bridge-certs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let args = CertsArgs { out: out.clone(), pair: "arm1".into(), plant_host: Vec::new(), days: 2 };
        let written = make(&args).unwrap();
        assert_eq!(written.len(), 5);
        TlsFiles::in_dir(&out, Side::Plant).check("arm1", Side::Plant).unwrap();
        TlsFiles::in_dir(&out, Side::Controller).check("arm1", Side::Controller).unwrap();
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(out.join("plant.key")).unwrap().permissions().mode();
        assert_eq!(mode & 0o077, 0, "a private key readable by others: {mode:o}");
        let err = make(&args).unwrap_err().to_string();
        assert!(err.contains("exists") && err.contains("never overwritten"), "{err}");
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn certificates_of_another_pair_side_or_ca_are_refused_naming_what_they_are() {
        let root = std::env::temp_dir().join(format!("bridge-certs-names-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for (pair, dir) in [("arm1", "one"), ("arm2", "two")] {
            make(&CertsArgs { out: root.join(dir), pair: pair.into(), plant_host: Vec::new(), days: 2 }).unwrap();
        }
        let plant = TlsFiles::in_dir(&root.join("one"), Side::Plant);
        let err = plant.check("arm9", Side::Plant).unwrap_err().to_string();
        assert!(err.contains(r#"common name is "arm1.plant""#) && err.contains(r#"needs "arm9.plant""#), "{err}");
        assert!(err.contains("--pair"), "{err}");
        let err = plant.check("arm1", Side::Controller).unwrap_err().to_string();
        assert!(err.contains(r#"needs "arm1.controller""#), "{err}");
        let mixed = TlsFiles { ca: root.join("two/ca.pem"), ..plant.clone() };
        let err = mixed.check("arm1", Side::Plant).unwrap_err().to_string();
        assert!(err.contains("not signed by --tls-ca") && err.contains("two/ca.pem"), "{err}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
