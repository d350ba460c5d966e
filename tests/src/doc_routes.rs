//! The copy-paste routes of the documentation, run exactly as written.
//!
//! A shell block that a page promises will work is marked with an HTML comment on the line before
//! it, `<!-- tested: NAME -->`, which renders as nothing. A test takes the block by its name
//! ([`block`]) and runs it with bash in a [`Sandbox`]: from the workspace root, with `HOME` a fresh
//! folder outside the repository, so that what the block installs or writes under `~` lands there,
//! and the toolchain still found where it is.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::workspace_root;

/// The marker before a tested block.
const MARKER: &str = "<!-- tested: ";

/// The text of `page` (a path from the workspace root).
fn page_text(page: &str) -> String {
    std::fs::read_to_string(workspace_root().join(page)).unwrap_or_else(|e| panic!("cannot read {page}: {e}"))
}

/// The names of the tested blocks of `page`, in order.
pub fn names(page: &str) -> Vec<String> {
    page_text(page)
        .lines()
        .filter_map(|l| l.trim().strip_prefix(MARKER)?.strip_suffix("-->").map(|n| n.trim().to_owned()))
        .collect()
}

/// The lines that open a fenced shell block (```sh or ```bash) in `page` and have no marker
/// before them: commands shown to a user that no test runs.
pub fn unmarked_shell_blocks(page: &str) -> Vec<(usize, String)> {
    let text = page_text(page);
    let lines: Vec<&str> = text.lines().collect();
    let mut open = false;
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let fence = line.trim_start().starts_with("```");
        if fence && !open {
            open = true;
            let language = line.trim_start().trim_start_matches('`').trim();
            let marked = i > 0 && lines[i - 1].trim().starts_with(MARKER);
            if matches!(language, "sh" | "bash" | "shell" | "console") && !marked {
                found.push((i + 1, line.to_string()));
            }
        } else if fence {
            open = false;
        }
    }
    found
}

/// The fenced block of `page` marked `<!-- tested: name -->` (a ```sh block, or ```python for a
/// snippet), without its fences.
pub fn block(page: &str, name: &str) -> String {
    let text = page_text(page);
    let marker = format!("{MARKER}{name} -->");
    let after = text.split_once(&marker).unwrap_or_else(|| panic!("{page} has no block marked {marker}")).1;
    let fenced = after
        .trim_start()
        .strip_prefix("```")
        .unwrap_or_else(|| panic!("{marker} in {page} is not before a fenced block"));
    let body = fenced.split_once('\n').map_or("", |(_language, body)| body);
    body.split_once("\n```").unwrap_or_else(|| panic!("the block after {marker} in {page} is not closed")).0.to_owned()
}

/// A home folder for running routes: `HOME` is a fresh folder under the system's temporary folder,
/// outside the repository; cargo and rustup keep their own folders.
pub struct Sandbox {
    /// The `HOME` the blocks see.
    pub home: PathBuf,
    cargo_home: PathBuf,
    rustup_home: PathBuf,
}

impl Sandbox {
    /// A fresh sandbox named `name` (a previous one of the name is removed).
    pub fn new(name: &str) -> Self {
        let home = std::env::temp_dir().join(format!("space-arm-routes-{name}"));
        let _ = std::fs::remove_dir_all(&home);
        std::fs::create_dir_all(&home).expect("create the sandbox's home");
        let real_home = PathBuf::from(std::env::var_os("HOME").unwrap_or_else(|| "/root".into()));
        let from_env =
            |var: &str, default: &str| std::env::var_os(var).map_or_else(|| real_home.join(default), PathBuf::from);
        Sandbox { home, cargo_home: from_env("CARGO_HOME", ".cargo"), rustup_home: from_env("RUSTUP_HOME", ".rustup") }
    }

    /// A bash running `script` (with `-euo pipefail`) from the workspace root in this sandbox.
    pub fn command(&self, script: &str) -> Command {
        let mut cmd = Command::new("bash");
        cmd.args(["-euo", "pipefail", "-c", script])
            .current_dir(workspace_root())
            .env("HOME", &self.home)
            .env("CARGO_HOME", &self.cargo_home)
            .env("RUSTUP_HOME", &self.rustup_home)
            // A route runs as a user's shell would, not as a child of `cargo test`.
            .env_remove("CARGO")
            .env_remove("CARGO_TARGET_DIR")
            .env_remove("RUSTFLAGS")
            // cargo test puts target/<profile>/deps first here; a program built by a route must
            // find the library its build chose.
            .env_remove("LD_LIBRARY_PATH");
        cmd
    }

    /// The same, with no cargo, rustc or rustup on `PATH` and no Rust variables: a machine
    /// without the toolchain. A `PATH` folder that holds one of them is replaced by a folder of
    /// links to everything else in it (so a system folder with a distribution's cargo keeps its
    /// `python3`).
    pub fn command_without_rust(&self, script: &str) -> Command {
        const RUST_TOOLS: [&str; 3] = ["cargo", "rustc", "rustup"];
        let mut cmd = self.command(script);
        let path = std::env::var_os("PATH").unwrap_or_default();
        let mut kept = Vec::new();
        for (i, dir) in std::env::split_paths(&path).enumerate() {
            if !RUST_TOOLS.iter().any(|tool| dir.join(tool).exists()) {
                kept.push(dir);
                continue;
            }
            let shadow = self.home.join(format!(".no-rust-path/{i}"));
            if !shadow.exists() {
                std::fs::create_dir_all(&shadow).expect("create a PATH folder without Rust");
                for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
                    let name = entry.file_name();
                    let is_rust = name.to_str().is_some_and(|n| RUST_TOOLS.iter().any(|t| n.starts_with(t)));
                    if !is_rust {
                        let _ = std::os::unix::fs::symlink(entry.path(), shadow.join(&name));
                    }
                }
            }
            kept.push(shadow);
        }
        cmd.env("PATH", std::env::join_paths(kept).expect("PATH entries"));
        cmd.env_remove("CARGO_HOME").env_remove("RUSTUP_HOME").env_remove("RUSTUP_TOOLCHAIN");
        cmd
    }

    /// A path under the sandbox's home.
    pub fn path(&self, relative: impl AsRef<Path>) -> PathBuf {
        self.home.join(relative)
    }
}

/// Runs `cmd`, failing the test with the block and both outputs if it does not succeed.
pub fn run_block(cmd: &mut Command, what: &str) -> Output {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: cannot start bash: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}
