//! The crates depend one way (docs/architecture.md): read from `cargo metadata`, each workspace
//! crate's library dependencies on other workspace crates point only downwards in [`LAYERS`], the C ABI
//! crate is a dependency of tests alone, and the core's dependency tree — its tests' included — holds
//! no Vulkan (ash), OpenCV or Aravis.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

/// Workspace crates by layer, lowest first: a crate's (non-dev) dependencies are in lower layers.
const LAYERS: &[&[&str]] = &[
    &["abtf-core", "abtf-rig"],
    &["abtf-ffi", "abtf-model"],
    &["abtf-capture", "abtf-testkit"],
    &["abtf-cli"],
    // Test crates: they may use anything below.
    &["abtf-shader-tests", "abtf-unity-standin"],
    // The README's commands: they run everything.
    &["xtask"],
];

/// Crates that may depend on the C ABI crate (tests of what Unity loads).
const FFI_USERS: &[&str] = &["abtf-shader-tests", "abtf-unity-standin"];

/// What the rig protocol crate may pull in (beyond what these pull in themselves): its fuzz target
/// (capture/fuzz) builds this tree instrumented in the test command, so it stays the protocol's.
const RIG_DIRECT: &[&str] = &["thiserror", "serialport", "ctrlc", "crc"];

/// System-library and GPU crates the core must never pull in.
const NOT_IN_CORE: &[&str] = &[
    "ash",
    "opencv",
    "aravis",
    "aravis-sys",
    "opencv-binding-generator",
];

fn metadata() -> Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--all-features"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("running cargo metadata");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON")
}

fn layer(name: &str) -> usize {
    LAYERS
        .iter()
        .position(|l| l.contains(&name))
        .unwrap_or_else(|| panic!("workspace crate {name} is in no layer of LAYERS: add it"))
}

/// Package id → (name, [(dependency id, kinds)]) from the resolve graph.
type Graph = BTreeMap<String, (String, Vec<(String, Vec<Option<String>>)>)>;

fn graph(meta: &Value) -> Graph {
    let names: BTreeMap<&str, &str> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    meta["resolve"]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let id = n["id"].as_str().unwrap().to_owned();
            let deps = n["deps"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| {
                    let kinds = d["dep_kinds"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|k| k["kind"].as_str().map(str::to_owned))
                        .collect();
                    (d["pkg"].as_str().unwrap().to_owned(), kinds)
                })
                .collect();
            (id.clone(), (names[id.as_str()].to_owned(), deps))
        })
        .collect()
}

/// Every crate reachable from `start` through normal and build dependencies.
fn closure(g: &Graph, start: &[String]) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut stack: Vec<String> = start.to_vec();
    while let Some(id) = stack.pop() {
        if !seen.insert(id.clone()) {
            continue;
        }
        for (dep, kinds) in &g[&id].1 {
            if kinds.iter().any(|k| k.as_deref() != Some("dev")) {
                stack.push(dep.clone());
            }
        }
    }
    seen
}

#[test]
fn workspace_crates_depend_only_downwards() {
    let meta = metadata();
    let g = graph(&meta);
    let members: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    let mut checked = 0;
    for id in &members {
        let (name, deps) = &g[*id];
        for (dep, kinds) in deps {
            let Some(dep_name) = members.contains(dep.as_str()).then(|| &g[dep].0) else {
                continue;
            };
            if dep_name == name || kinds.iter().all(|k| k.as_deref() == Some("dev")) {
                continue;
            }
            assert!(
                layer(dep_name) < layer(name),
                "{name} depends on {dep_name}, which is not below it (LAYERS, docs/architecture.md)"
            );
            if dep_name == "abtf-ffi" {
                assert!(
                    FFI_USERS.contains(&name.as_str()),
                    "{name} depends on the C ABI crate: use the core (abtf-core) instead"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} workspace dependencies found");
}

#[test]
fn the_core_and_its_tests_link_no_vulkan_opencv_or_aravis() {
    let meta = metadata();
    let g = graph(&meta);
    let core = g
        .iter()
        .find(|(_, (name, _))| name == "abtf-core")
        .map(|(id, _)| id.clone())
        .expect("abtf-core in the resolve graph");
    // The library, then its tests: every dev-dependency and what it pulls in.
    let mut roots = vec![core.clone()];
    roots.extend(g[&core].1.iter().map(|(d, _)| d.clone()));
    let reach = closure(&g, &roots);
    let names: BTreeSet<&str> = reach.iter().map(|id| g[id].0.as_str()).collect();
    for bad in NOT_IN_CORE {
        assert!(
            !names.contains(bad),
            "the core's dependency tree (its tests' included) holds {bad}"
        );
    }
    // The check sees the tree: the core's own dependencies are in it.
    for needed in ["lz4", "zstd", "half", "abtf-testkit"] {
        assert!(names.contains(needed), "{needed} missing from {names:?}");
    }
}

#[test]
fn the_rig_protocol_crate_depends_on_no_workspace_crate_and_only_its_own_few() {
    let meta = metadata();
    let g = graph(&meta);
    let rig = g
        .iter()
        .find(|(_, (name, _))| name == "abtf-rig")
        .map(|(id, _)| id.clone())
        .expect("abtf-rig in the resolve graph");
    let direct: BTreeSet<&str> = g[&rig]
        .1
        .iter()
        .filter(|(_, kinds)| kinds.iter().any(|k| k.as_deref() != Some("dev")))
        .map(|(d, _)| g[d].0.as_str())
        .collect();
    let allowed: BTreeSet<&str> = RIG_DIRECT.iter().copied().collect();
    assert_eq!(
        direct, allowed,
        "abtf-rig's dependencies changed: its fuzz target builds them all instrumented"
    );
    let reach = closure(&g, std::slice::from_ref(&rig));
    let names: BTreeSet<&str> = reach.iter().map(|id| g[id].0.as_str()).collect();
    for heavy in [
        "abtf-core",
        "abtf-model",
        "image",
        "nalgebra",
        "glam",
        "rayon",
        "opencv",
    ] {
        assert!(!names.contains(heavy), "abtf-rig's tree holds {heavy}");
    }
}
