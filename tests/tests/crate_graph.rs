//! The README's crate graph is the one `cargo metadata` reports: every workspace crate, the
//! workspace crates it depends on, and which of those are optional (behind a feature such as
//! `process` or `scenario`).

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;
use tests::workspace_root;

/// crate → {(dependency, optional)}.
type Graph = BTreeMap<String, BTreeSet<(String, bool)>>;

/// The graph as the README's `crate → dep, dep (optional)` block states it.
fn readme_graph() -> Graph {
    let readme = std::fs::read_to_string(workspace_root().join("README.md")).expect("README.md");
    let after = readme.split("`tests/tests/crate_graph.rs` checks it").nth(1).expect("the crate graph paragraph");
    let block = after.split("```text").nth(1).and_then(|b| b.split("```").next()).expect("a ```text block");
    block
        .lines()
        .filter(|l| l.contains('→'))
        .map(|line| {
            let (name, deps) = line.split_once('→').expect("crate → deps");
            let deps = deps
                .split(',')
                .map(str::trim)
                .filter(|d| !d.is_empty())
                .map(|d| match d.strip_suffix("(optional)") {
                    Some(dep) => (dep.trim().to_owned(), true),
                    None => (d.to_owned(), false),
                })
                .collect();
            (name.trim().to_owned(), deps)
        })
        .collect()
}

/// The graph as `cargo metadata` reports it.
fn metadata_graph() -> Graph {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(workspace_root())
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .output()
        .expect("run cargo metadata");
    assert!(output.status.success(), "cargo metadata failed: {}", String::from_utf8_lossy(&output.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&output.stdout).expect("metadata JSON");
    let packages = meta["packages"].as_array().expect("packages");
    let members: BTreeSet<String> = packages.iter().map(|p| p["name"].as_str().unwrap().to_owned()).collect();
    packages
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["kind"].is_null()) // normal dependencies only
                .filter(|d| members.contains(d["name"].as_str().unwrap()))
                .map(|d| (d["name"].as_str().unwrap().to_owned(), d["optional"].as_bool().unwrap()))
                .collect();
            (p["name"].as_str().unwrap().to_owned(), deps)
        })
        .collect()
}

#[test]
fn the_readme_crate_graph_matches_cargo_metadata() {
    let readme = readme_graph();
    assert!(readme.len() >= 6, "the README block lists every crate: {readme:?}");
    assert_eq!(readme, metadata_graph(), "README crate graph (left) vs cargo metadata (right)");
}

/// `cargo tree` of `package` with `args`, normal dependencies only.
fn tree(package: &str, args: &[&str]) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(workspace_root())
        .args(["tree", "--offline", "-e", "normal", "-p", package])
        .args(args)
        .output()
        .expect("run cargo tree");
    assert!(output.status.success(), "cargo tree failed: {}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8(output.stdout).expect("UTF-8")
}

#[test]
fn the_law_alone_and_the_contract_pull_in_no_transport() {
    let law = tree("controller", &["--no-default-features"]);
    for crate_name in ["iceoryx2", "serde", "toml", "libc"] {
        assert!(!law.lines().any(|l| l.contains(&format!(" {crate_name} v"))), "controller lists {crate_name}:\n{law}");
    }
    let contract = tree("ipc-types", &[]);
    assert!(!contract.contains("iceoryx2"), "ipc-types lists iceoryx2:\n{contract}");
    assert_eq!(contract.lines().count(), 1, "the contract has no dependency:\n{contract}");
}
