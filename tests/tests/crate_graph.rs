//! The map ARCHITECTURE.md draws, enforced: which workspace crate depends on
//! which (read from `cargo metadata`), and which crates may name the
//! protobuf types `trivolve_proto::v1` in their sources (read from `src/`).
//!
//! A new crate is one line in [`CRATES`]; a new edge is a change of one line
//! there and of ARCHITECTURE.md's code map, reviewed together.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Whether a crate's sources may name `trivolve_proto::v1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Wire {
    /// A gRPC edge: it converts between protobuf messages and its own types.
    Edge,
    /// Never: it sees only domain types.
    Never,
}

/// Every workspace crate: its workspace dependencies (normal and build; dev
/// dependencies are free) and whether it may name the protobuf types. The
/// code map of ARCHITECTURE.md, one line per crate.
const CRATES: &[(&str, &[&str], Wire)] = &[
    ("trivolve-geom", &[], Wire::Never),
    ("trivolve-criteria", &["trivolve-geom"], Wire::Never),
    ("trivolve-local", &["trivolve-geom", "trivolve-criteria"], Wire::Never),
    ("trivolve-evolve", &["trivolve-geom", "trivolve-criteria", "trivolve-local"], Wire::Never),
    ("trivolve-baselines", &["trivolve-geom", "trivolve-criteria", "trivolve-local"], Wire::Never),
    ("trivolve-proto", &["trivolve-geom", "trivolve-criteria", "trivolve-evolve", "trivolve-baselines"], Wire::Edge),
    (
        "trivolve-cluster",
        &["trivolve-geom", "trivolve-criteria", "trivolve-evolve", "trivolve-baselines", "trivolve-proto"],
        Wire::Edge,
    ),
    ("trivolve-run", &["trivolve-geom", "trivolve-criteria", "trivolve-evolve", "trivolve-baselines"], Wire::Never),
    // A web front of the Jobs API: its calls are gRPC calls.
    (
        "trivolve-dashboard",
        &["trivolve-geom", "trivolve-criteria", "trivolve-evolve", "trivolve-proto", "trivolve-run"],
        Wire::Edge,
    ),
    // The cluster commands speak `trivolve_cluster::Client`'s domain types.
    (
        "trivolve-cli",
        &[
            "trivolve-geom",
            "trivolve-criteria",
            "trivolve-evolve",
            "trivolve-baselines",
            "trivolve-cluster",
            "trivolve-dashboard",
            "trivolve-run",
        ],
        Wire::Never,
    ),
    ("trivolve-tests", &[], Wire::Never),
];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ is inside the workspace").to_path_buf()
}

/// `cargo metadata`'s packages of the workspace: name, manifest directory,
/// and the names of their normal and build dependencies.
fn workspace_packages() -> Vec<(String, PathBuf, BTreeSet<String>)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--offline", "--no-deps"])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&out.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let members: BTreeSet<&str> =
        meta["workspace_members"].as_array().expect("workspace_members").iter().filter_map(|m| m.as_str()).collect();
    let mut packages = Vec::new();
    for p in meta["packages"].as_array().expect("packages") {
        if !p["id"].as_str().is_some_and(|id| members.contains(id)) {
            continue;
        }
        let name = p["name"].as_str().expect("a package name").to_string();
        let manifest = PathBuf::from(p["manifest_path"].as_str().expect("a manifest path"));
        let deps = p["dependencies"]
            .as_array()
            .expect("dependencies")
            .iter()
            .filter(|d| d["kind"].is_null() || d["kind"] == "build")
            .filter_map(|d| d["name"].as_str())
            .filter(|n| n.starts_with("trivolve"))
            .map(str::to_string)
            .collect();
        packages.push((name, manifest.parent().expect("a manifest's directory").to_path_buf(), deps));
    }
    packages
}

#[test]
fn the_workspace_crates_depend_on_each_other_as_architecture_md_draws() {
    let drawn: BTreeMap<&str, BTreeSet<String>> =
        CRATES.iter().map(|(name, deps, _)| (*name, deps.iter().map(|d| d.to_string()).collect())).collect();
    let actual: BTreeMap<String, BTreeSet<String>> =
        workspace_packages().into_iter().map(|(name, _, deps)| (name, deps)).collect();
    for (name, deps) in &actual {
        let Some(expected) = drawn.get(name.as_str()) else {
            panic!("{name} is not on the map: add its line to CRATES here and its paragraph to ARCHITECTURE.md");
        };
        assert_eq!(
            deps, expected,
            "{name}'s workspace dependencies differ from the map (CRATES here, and ARCHITECTURE.md's code map)"
        );
    }
    for name in drawn.keys() {
        assert!(actual.contains_key(*name), "{name} is on the map but not in the workspace");
    }
}

/// Whether `text` names `trivolve_proto::v1` (a path, or inside a `use`
/// group: `trivolve_proto::{v1, ...}`).
fn names_v1(text: &str) -> bool {
    text.match_indices("trivolve_proto::").any(|(at, prefix)| {
        let rest = &text[at + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            group.split(|c: char| !(c.is_alphanumeric() || c == '_')).any(|word| word == "v1")
        } else {
            rest.starts_with("v1") && !rest[2..].starts_with(|c: char| c.is_alphanumeric() || c == '_')
        }
    })
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn only_grpc_edges_name_the_protobuf_types() {
    let wire: BTreeMap<&str, Wire> = CRATES.iter().map(|(name, _, w)| (*name, *w)).collect();
    for (name, dir, _) in workspace_packages() {
        if wire.get(name.as_str()) == Some(&Wire::Edge) {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        for file in files {
            let text = std::fs::read_to_string(&file).expect("a readable source file");
            assert!(
                !names_v1(&text),
                "{} names trivolve_proto::v1, but {name} is not a gRPC edge (CRATES here, ARCHITECTURE.md)",
                file.display()
            );
        }
    }
}

#[test]
fn the_v1_check_sees_paths_and_use_groups() {
    assert!(names_v1("use trivolve_proto::v1::JobState;"));
    assert!(names_v1("fn f(j: &trivolve_proto::v1::Job) {}"));
    assert!(names_v1("use trivolve_proto::{mesh_to_proto, v1};"));
    assert!(names_v1("use trivolve_proto::{\n    v1::{self, Job},\n    points_to_proto,\n};"));
    assert!(!names_v1("use trivolve_proto::{mesh_to_proto, points_to_proto};"));
    assert!(!names_v1("use trivolve_proto::v1x;"));
    assert!(!names_v1("use trivolve_evolve::v1;"));
}
