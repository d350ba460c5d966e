//! iceoryx2 domains: which shared directory and file-name prefix a pair's processes use, and the
//! check that this user may use them.
//!
//! iceoryx2 keeps its node and service records under one root directory (default
//! `/tmp/iceoryx2/`) and names its shared-memory files with one prefix (default `iox2_`).
//! Processes see each other only when both agree. The default domain is iceoryx2's own default,
//! so outside peers with a default iceoryx2 configuration find the pair. A named domain `D` uses
//! the root `/tmp/iceoryx2-D/` and the prefix `iox2_D_`: a group of processes of its own, for a
//! user who cannot write the default directory (it was created by another user, e.g. root, and
//! iceoryx2 creates it `rwxr-x---`) or who wants a pair invisible to default-configured peers.

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, Path, SemanticString};
use std::fmt;
use std::os::unix::fs::MetadataExt;

/// Head and tail of a named domain's root directory: `/tmp/iceoryx2-<name>/`.
const ROOT_HEAD: &str = "/tmp/iceoryx2-";
const ROOT_TAIL: &str = "/";
/// Head and tail of a named domain's file-name prefix: `iox2_<name>_`.
const PREFIX_HEAD: &str = "iox2_";
const PREFIX_TAIL: &str = "_";

/// The longest path a Unix datagram socket can be bound to: `sun_path` of `sockaddr_un`
/// (108 bytes on Linux). iceoryx2 refuses a longer one (`SocketNameTooLong`, reported as the
/// listener's `ResourceCreationFailed`).
pub const UNIX_SOCKET_PATH_MAX: usize =
    std::mem::size_of::<libc::sockaddr_un>() - std::mem::size_of::<libc::sa_family_t>();

/// Decimal digits of the longest listener id: iceoryx2 names a listener's socket after its
/// `u128` id in decimal, and `u128::MAX` has 39 digits. (Ids in practice have about 30: the
/// counter in their top 32 bits is small; the limit takes the worst case.)
const LISTENER_ID_DIGITS_MAX: usize = 39;

/// iceoryx2's suffix of an event listener's socket (`global.service.event_connection_suffix`).
const EVENT_SOCKET_SUFFIX: &str = ".event";

/// Longest domain name accepted: 21 characters.
///
/// Of every path iceoryx2 0.10 derives from the domain, the tightest is an event listener's
/// socket, `<root><prefix><listener id><suffix>` =
/// `/tmp/iceoryx2-<name>/iox2_<name>_<up to 39 digits>.event`, which must fit
/// [`UNIX_SOCKET_PATH_MAX`]: 66 + 2 × len ≤ 108. The other paths are held to 255 bytes
/// (`iceoryx2_pal_configuration::{FILENAME_LENGTH, PATH_LENGTH}`) and bind much later: the
/// longest, a node's service tag `/tmp/iceoryx2-<name>/nodes/<node id>/iox2_<name>_<SHA-1 in
/// base64url>.service_tag`, at about 74 characters. Names of 26 to 64 characters were once
/// accepted and failed in both processes ("cannot create the listener …:
/// ResourceCreationFailed").
pub const MAX_DOMAIN_LEN: usize = (UNIX_SOCKET_PATH_MAX
    - ROOT_HEAD.len()
    - ROOT_TAIL.len()
    - PREFIX_HEAD.len()
    - PREFIX_TAIL.len()
    - LISTENER_ID_DIGITS_MAX
    - EVENT_SOCKET_SUFFIX.len())
    / 2;

/// The iceoryx2 domain a process joins.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Domain {
    name: Option<String>,
}

/// Why a domain cannot be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DomainError {
    /// The name is empty, too long, or has a character outside `[A-Za-z0-9_-]`.
    InvalidName {
        /// The name as given.
        name: String,
    },
    /// One of the domain's directories exists and belongs to another user who did not give this
    /// one write access: iceoryx2 would fail with an opaque `InternalError`.
    ForeignDirectory {
        /// The directory.
        path: String,
        /// Its owner's user name (or uid when it has none).
        owner: String,
        /// Its permission bits.
        mode: u32,
        /// This process's effective uid.
        uid: u32,
        /// The domain's name (`None`: iceoryx2's default domain).
        domain: Option<String>,
    },
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidName { name } => {
                let length = if name.len() > MAX_DOMAIN_LEN {
                    format!(
                        " ({} characters is too long: iceoryx2 binds sockets under /tmp/iceoryx2-NAME/ whose paths must fit {UNIX_SOCKET_PATH_MAX} bytes)",
                        name.chars().count()
                    )
                } else {
                    String::new()
                };
                write!(
                    f,
                    "domain name {name:?} is not allowed{length}: use 1 to {MAX_DOMAIN_LEN} letters, digits, '_' or '-'"
                )
            }
            Self::ForeignDirectory { path, owner, mode, uid, domain } => {
                let which =
                    domain.as_ref().map_or_else(|| "the default domain".to_owned(), |d| format!("domain {d:?}"));
                write!(
                    f,
                    "iceoryx2's directory {path} (of {which}) belongs to user {owner} (mode {mode:04o}) and this user \
                     (uid {uid}) cannot write to it; choose a domain of your own with `--domain NAME` (or \
                     SPACE_ARM_DOMAIN=NAME), which uses /tmp/iceoryx2-NAME/, or ask {owner} to remove {path}"
                )
            }
        }
    }
}

impl std::error::Error for DomainError {}

impl Domain {
    /// iceoryx2's default domain (its global configuration as loaded from its config files).
    pub fn iceoryx2_default() -> Self {
        Self { name: None }
    }

    /// The domain named `name`, or the default one for `None` or an empty name.
    pub fn from_option(name: Option<&str>) -> Result<Self, DomainError> {
        match name {
            None | Some("") => Ok(Self::iceoryx2_default()),
            Some(n) => Self::named(n),
        }
    }

    /// The domain `name`: root `/tmp/iceoryx2-<name>/`, file prefix `iox2_<name>_`.
    pub fn named(name: &str) -> Result<Self, DomainError> {
        let ok = !name.is_empty()
            && name.len() <= MAX_DOMAIN_LEN
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if ok {
            Ok(Self { name: Some(name.to_owned()) })
        } else {
            Err(DomainError::InvalidName { name: name.to_owned() })
        }
    }

    /// The name, `None` for iceoryx2's default domain.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The iceoryx2 configuration of this domain: the global one, with root path and prefix
    /// replaced for a named domain.
    pub fn config(&self) -> Config {
        // iceoryx2 warns on stderr when no config file exists and it uses its built-in defaults;
        // that is the intended setup here, so only its errors are shown.
        iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
        let mut config = Config::global_config().clone();
        if let Some(name) = &self.name {
            // The name was validated to path- and file-name-safe characters of bounded length.
            let root = format!("{ROOT_HEAD}{name}{ROOT_TAIL}");
            let prefix = format!("{PREFIX_HEAD}{name}{PREFIX_TAIL}");
            if let (Ok(root), Ok(prefix)) = (Path::new(root.as_bytes()), FileName::new(prefix.as_bytes())) {
                config.global.set_root_path(&root);
                config.global.prefix = prefix;
            }
        }
        config
    }

    /// Checks that this user may create or use the domain's directories (the root, its services
    /// and nodes folders), so a foreign one is reported in one clear line rather than as
    /// iceoryx2's `InternalError`.
    pub fn check_access(&self) -> Result<(), DomainError> {
        let config = self.config();
        let dirs = [
            config.global.root_path().to_string(),
            config.global.service_dir().to_string(),
            config.global.node_dir().to_string(),
        ];
        for dir in dirs {
            let Ok(meta) = std::fs::metadata(&dir) else { continue };
            if writable(&dir) {
                continue;
            }
            return Err(DomainError::ForeignDirectory {
                owner: user_name(meta.uid()),
                path: dir,
                mode: meta.mode() & 0o7777,
                // SAFETY: geteuid has no preconditions.
                uid: unsafe { libc::geteuid() },
                domain: self.name.clone(),
            });
        }
        Ok(())
    }
}

impl fmt::Display for Domain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.name {
            None => f.write_str("default"),
            Some(n) => f.write_str(n),
        }
    }
}

/// Whether this process may create entries in `dir` (write and search permission).
fn writable(dir: &str) -> bool {
    let Ok(c_path) = std::ffi::CString::new(dir) else { return false };
    // SAFETY: `c_path.as_ptr()` is a NUL-terminated string that lives through the call, and
    // faccessat only reads it.
    unsafe { libc::faccessat(libc::AT_FDCWD, c_path.as_ptr(), libc::W_OK | libc::X_OK, libc::AT_EACCESS) == 0 }
}

/// The user name of `uid` from the password database, or `uid N` when it has none.
fn user_name(uid: u32) -> String {
    // SAFETY: `passwd` is plain C data (integers and pointers), for which all zeros (null
    // pointers) is a valid value; getpwuid_r overwrites it.
    let mut pwd: libc::passwd = unsafe { std::mem::zeroed() };
    let mut buf = vec![0 as libc::c_char; 4096];
    let mut result: *mut libc::passwd = std::ptr::null_mut();
    // SAFETY: `&mut pwd` and `&mut result` are live, writable locals, and `buf.as_mut_ptr()` is
    // valid for `buf.len()` bytes, where getpwuid_r writes the entry's strings; `buf` outlives
    // every use of the pointers in `pwd`.
    let rc = unsafe { libc::getpwuid_r(uid, &mut pwd, buf.as_mut_ptr(), buf.len(), &mut result) };
    if rc == 0 && !result.is_null() {
        // SAFETY: on success (rc 0, `result` non-null) `pwd.pw_name` points to a NUL-terminated
        // string inside `buf`, which is still alive.
        let name = unsafe { std::ffi::CStr::from_ptr(pwd.pw_name) }.to_string_lossy().into_owned();
        format!("{name} (uid {uid})")
    } else {
        format!("uid {uid}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_named_domain_has_a_root_and_prefix_of_its_own() {
        let config = Domain::named("lab-1").unwrap().config();
        assert_eq!(config.global.root_path().to_string(), "/tmp/iceoryx2-lab-1/");
        assert_eq!(config.global.prefix.to_string(), "iox2_lab-1_");
        let default = Domain::from_option(None).unwrap().config();
        assert_eq!(&default, Config::global_config(), "the default domain is iceoryx2's own configuration");
    }

    #[test]
    fn domain_names_that_are_not_path_safe_are_refused_with_what_is_allowed() {
        for bad in ["a/b", "..", "x y", &"d".repeat(MAX_DOMAIN_LEN + 1)] {
            let err = Domain::named(bad).unwrap_err();
            assert!(err.to_string().contains("letters, digits, '_' or '-'"), "{err}");
        }
    }

    /// The path of the socket iceoryx2 binds for a listener with the longest id in `config`.
    fn longest_listener_socket(config: &Config) -> String {
        format!(
            "{}{}{}{}",
            config.global.root_path(),
            config.global.prefix,
            u128::MAX,
            config.global.service.event_connection_suffix
        )
    }

    #[test]
    fn the_longest_domain_name_fits_iceoryx2_s_listener_socket_path_and_one_more_does_not() {
        assert_eq!(u128::MAX.to_string().len(), LISTENER_ID_DIGITS_MAX);
        assert_eq!(Config::default().global.service.event_connection_suffix.to_string(), EVENT_SOCKET_SUFFIX);
        assert_eq!(UNIX_SOCKET_PATH_MAX, 108);
        assert_eq!(MAX_DOMAIN_LEN, 21);
        let longest = "d".repeat(MAX_DOMAIN_LEN);
        let socket = longest_listener_socket(&Domain::named(&longest).unwrap().config());
        assert!(socket.len() <= UNIX_SOCKET_PATH_MAX, "{socket} has {} bytes", socket.len());
        // One more character: the name is refused, and its socket path would not have fitted.
        let one_more = "d".repeat(MAX_DOMAIN_LEN + 1);
        let err = Domain::named(&one_more).unwrap_err().to_string();
        assert!(err.contains("22 characters is too long") && err.contains("use 1 to 21 letters"), "{err}");
        let socket = longest_listener_socket(&Domain { name: Some(one_more) }.config());
        assert!(socket.len() > UNIX_SOCKET_PATH_MAX, "{socket} has {} bytes", socket.len());
    }

    #[test]
    fn the_foreign_directory_message_names_owner_mode_and_the_fix() {
        let err = DomainError::ForeignDirectory {
            path: "/tmp/iceoryx2/".into(),
            owner: "root (uid 0)".into(),
            mode: 0o750,
            uid: 1000,
            domain: None,
        };
        let text = err.to_string();
        assert!(
            text.contains("/tmp/iceoryx2/ (of the default domain) belongs to user root (uid 0) (mode 0750)"),
            "{text}"
        );
        assert!(text.contains("`--domain NAME`") && text.contains("/tmp/iceoryx2-NAME/"), "{text}");
        assert_eq!(text.lines().count(), 1);
    }

    #[test]
    fn the_owner_of_uid_0_is_named() {
        assert_eq!(user_name(0), "root (uid 0)");
    }
}
